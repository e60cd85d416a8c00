//! The options of `POST /api/meshes/{id}/rig`: a JSON object of the CLI's
//! option names and values, each set through
//! [`NamedOptions::set`] (the same names, checks and messages as the
//! command's flags and the Python package).
//!
//! A value is the flag's text, or JSON that reads as it: a number
//! (`"alpha": 0.02`), a list of vertex ids (`"features": [12, 40, 7]`,
//! the flag's `12,40,7`), a point as a list of three numbers for `head`,
//! `source` and `root` (`[0, 1.5, 0]`, the flag's `0:1.5:0`), a list of
//! points for `features` (`[[0, 1, 2], [3, 4, 5]]`). `null` leaves the
//! option at its default.

use reebrig::rig::named::{NamedOptions, OPTIONS, OptionError};
use serde_json::Value;

/// Why options were refused: not JSON (400) or a refused option (422).
#[derive(Debug)]
pub enum Refused {
    /// The body is not a JSON object.
    NotJson(String),
    /// An option's name or value, with the library's message.
    Option(String),
}

/// The named options of a request body (empty: the defaults).
pub fn from_json(body: &[u8]) -> Result<NamedOptions, Refused> {
    let mut named = NamedOptions::default();
    if body.iter().all(u8::is_ascii_whitespace) {
        return Ok(named);
    }
    let value: Value = serde_json::from_slice(body)
        .map_err(|e| Refused::NotJson(format!("the options are not JSON: {e}")))?;
    let Value::Object(map) = value else {
        return Err(Refused::NotJson(
            "the options are a JSON object of name: value pairs, such as {\"alpha\": 0.02}".into(),
        ));
    };
    for (name, value) in &map {
        let canonical = name.replace('_', "-");
        if !OPTIONS.iter().any(|o| o.name == canonical) {
            let e = OptionError::Unknown { name: name.clone() };
            return Err(Refused::Option(e.to_string()));
        }
        let Some(text) = option_text(&canonical, value)? else {
            continue;
        };
        named
            .set(name, &text)
            .map_err(|e| Refused::Option(e.to_string()))?;
    }
    Ok(named)
}

/// The flag's text for a JSON value; `None` for `null`.
fn option_text(name: &str, value: &Value) -> Result<Option<String>, Refused> {
    let point_valued = matches!(name, "head" | "source" | "root");
    let text = match value {
        Value::Null => return Ok(None),
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Array(items) => {
            let parts: Result<Vec<String>, Refused> =
                items.iter().map(|v| scalar_or_point(name, v)).collect();
            parts?.join(if point_valued { ":" } else { "," })
        }
        Value::Bool(_) | Value::Object(_) => return Err(bad_value(name, value)),
    };
    Ok(Some(text))
}

/// One item of a list: a number or text as is, a point `[x, y, z]` as
/// `x:y:z`.
fn scalar_or_point(name: &str, v: &Value) -> Result<String, Refused> {
    match v {
        Value::Number(n) => Ok(n.to_string()),
        Value::String(s) => Ok(s.clone()),
        Value::Array(xs) if xs.iter().all(Value::is_number) => Ok(xs
            .iter()
            .map(Value::to_string)
            .collect::<Vec<_>>()
            .join(":")),
        _ => Err(bad_value(name, v)),
    }
}

fn bad_value(name: &str, v: &Value) -> Refused {
    Refused::Option(format!(
        "{name}: {v}: use the option's text, a number, or a list (see docs/http-api.md)"
    ))
}
