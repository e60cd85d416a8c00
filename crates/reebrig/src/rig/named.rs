//! The pipeline's options by name and text value, spelled as the command
//! line spells them (`--alpha 0.02`, `--template biped`): the parsers the
//! CLI's flags use, and [`NamedOptions`], which front ends without a
//! command line (the Python package) fill from `name = value` pairs with
//! the same names, values, checks and messages.
//!
//! [`OPTIONS`] lists every name with its default and a line of help; a
//! name is accepted with `-` or `_` between its words (`spatial-beta`,
//! `spatial_beta`). Setting an option to its default leaves the
//! [`NamedOptions::default`] unchanged.
//!
//! ```
//! use reebrig::rig::named::NamedOptions;
//! let o = NamedOptions::from_pairs([("template", "none"), ("alpha", "0.02")]).unwrap();
//! assert_eq!(o.rig.simplify.alpha, Some(0.02));
//! let e = NamedOptions::from_pairs([("beta", "2")]).unwrap_err();
//! assert_eq!(e.to_string(), "beta: \"2\": use a number in [0, 1]");
//! ```

use super::{Features, RigOptions, Source, WeightMethod};
use crate::embed::{RootChoice, Subdivide};
use crate::export::{ExportOptions, Z_UP_TO_Y_UP};
use crate::field::laplacian::LaplacianKind;
use crate::morphology::{HeadChoice, Morphology, NameStyle, Template};
use crate::proxy::{Pieces, ProxyPolicy};

/// One option: its name (the CLI's flag without `--`), its default as
/// text, what it does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OptionInfo {
    /// The name, words joined by `-`.
    pub name: &'static str,
    /// The default, as the CLI writes it (`None`: automatic, no value).
    pub default: Option<&'static str>,
    /// The values taken and what the option does.
    pub help: &'static str,
}

/// Every option [`NamedOptions::set`] takes, in the CLI's order.
pub const OPTIONS: &[OptionInfo] = &[
    OptionInfo {
        name: "features",
        default: Some("auto"),
        help: "the limb tips: auto, vertex ids of the file 12,40,7, or points x:y:z,...",
    },
    OptionInfo {
        name: "source",
        default: None,
        help: "the field's source: a vertex id or a point x:y:z (default: automatic)",
    },
    OptionInfo {
        name: "laplacian",
        default: Some("robust"),
        help: "edge weights of the harmonic field: robust, cotan, delaunay",
    },
    OptionInfo {
        name: "alpha",
        default: Some("auto"),
        help: "remove branches lighter than this (0..1 of the field range), or auto",
    },
    OptionInfo {
        name: "beta",
        default: Some("0.01"),
        help: "merge saddles closer than this (0..1 of the field range): pairs of legs come out as twins",
    },
    OptionInfo {
        name: "spatial-beta",
        default: Some("1"),
        help: "also merge saddles nearer in space than this many body radii (0: off)",
    },
    OptionInfo {
        name: "accessory-length",
        default: Some("0.003"),
        help: "a tip branch shorter than this fraction of the diagonal, or a small one beyond the five longest at its junction, is left out (0: keep all)",
    },
    OptionInfo {
        name: "sigma",
        default: Some("0.05"),
        help: "tip joints this far into their limb (fraction of the limb's range, in [0, 0.5))",
    },
    OptionInfo {
        name: "subdivide",
        default: Some("untemplated"),
        help: "extra joints: untemplated (auto where no template applies), none, auto, gamma=G, joints=N or arcs=I,J,...",
    },
    OptionInfo {
        name: "root",
        default: None,
        help: "the root joint: the joint nearest this point x:y:z (default: the axis joint nearest the centre of mass)",
    },
    OptionInfo {
        name: "proxy",
        default: Some("auto"),
        help: "build the skeleton on a volumetric proxy: auto, always, never",
    },
    OptionInfo {
        name: "pieces",
        default: Some("attach"),
        help: "small separate pieces on the proxy path: attach, ignore",
    },
    OptionInfo {
        name: "proxy-resolution",
        default: Some("128"),
        help: "proxy grid cells along the longest side (8..=1024)",
    },
    OptionInfo {
        name: "vertex-budget",
        default: Some("100000"),
        help: "a mesh with more vertices takes the proxy path (0: no budget)",
    },
    OptionInfo {
        name: "head",
        default: None,
        help: "the head (the field's source): a vertex id or a point x:y:z (default: found automatically; not with source)",
    },
    OptionInfo {
        name: "template",
        default: Some("auto"),
        help: "template skeleton: auto (by the class found), quadruped, biped, none",
    },
    OptionInfo {
        name: "names",
        default: Some("semantic"),
        help: "joint names: semantic (pelvis, hip.L), mixamo (mixamorig:Hips, bipeds)",
    },
    OptionInfo {
        name: "weights",
        default: Some("bone-heat"),
        help: "skin weights: bone-heat (as reebrig skin on the rig's own skeleton), heat (seeded by the sweep), blend, rigid",
    },
    OptionInfo {
        name: "up",
        default: Some("auto"),
        help: "the mesh's up axis: auto (the up the biped or quadruped template found, snapped to an axis; +Y without a template), y, or z (rotated to +Y up in the GLB, BVH and PLY written; the JSON and RigNet text stay as read)",
    },
    OptionInfo {
        name: "scale",
        default: Some("1"),
        help: "scale applied to the GLB, BVH and PLY written (0.01 turns centimetres into metres; the JSON and RigNet text stay in the mesh's units)",
    },
];

/// Why an option was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum OptionError {
    /// No option has this name.
    #[error("unknown option {name:?}; the options are: {}", option_list())]
    Unknown {
        /// The name given.
        name: String,
    },
    /// The value does not parse or is out of range.
    #[error("{name}: {message}")]
    Invalid {
        /// The option.
        name: &'static str,
        /// What is wrong and what is expected.
        message: String,
    },
    /// `source` and `head` both given (each sets the field's source).
    #[error("give source or head, not both (each sets the field's source)")]
    SourceAndHead,
}

fn option_list() -> String {
    OPTIONS
        .iter()
        .map(|o| o.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The options of [`super::rig()`] and of the files written, set by name.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedOptions {
    /// The pipeline's options. Default: [`RigOptions::default`].
    pub rig: RigOptions,
    /// The frame of the files written (`up` given as `y` or `z`, `scale`).
    /// Default: [`ExportOptions::default`].
    pub export: ExportOptions,
    /// `up auto`: the files written are turned so that the up the
    /// template found is +Y ([`NamedOptions::export_for`]). Default: true.
    pub up_auto: bool,
    /// Which of `source` and `head` was set. Default: neither.
    given: (bool, bool),
}

impl Default for NamedOptions {
    fn default() -> Self {
        NamedOptions {
            rig: RigOptions::default(),
            export: ExportOptions::default(),
            up_auto: true,
            given: (false, false),
        }
    }
}

/// `export` with its transform turning the up axis the template found
/// ([`Morphology::up_axis`]) to +Y; `export` itself when no template
/// applied (the mesh is taken as +Y up) or the axis is +Y already.
pub fn with_found_up(export: &ExportOptions, morphology: &Morphology) -> ExportOptions {
    ExportOptions {
        transform: morphology.up_axis.and_then(crate::export::up_to_y),
        ..export.clone()
    }
}

impl NamedOptions {
    /// The defaults with each pair applied in turn ([`NamedOptions::set`]).
    ///
    /// # Errors
    /// The first pair refused.
    pub fn from_pairs<'a>(
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<NamedOptions, OptionError> {
        let mut o = NamedOptions::default();
        for (name, value) in pairs {
            o.set(name, value)?;
        }
        Ok(o)
    }

    /// Sets the option `name` (`-` or `_` between words) from its text
    /// `value`, as the CLI's flag `--name value` does.
    ///
    /// # Errors
    /// [`OptionError::Unknown`] for a name not in [`OPTIONS`],
    /// [`OptionError::Invalid`] for a bad value (the CLI's message),
    /// [`OptionError::SourceAndHead`] for both.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), OptionError> {
        let canonical = name.replace('_', "-");
        let info = OPTIONS
            .iter()
            .find(|o| o.name == canonical)
            .ok_or_else(|| OptionError::Unknown { name: name.into() })?;
        let invalid = |message: String| OptionError::Invalid {
            name: info.name,
            message,
        };
        self.apply(info.name, value).map_err(invalid)?;
        if self.given == (true, true) {
            return Err(OptionError::SourceAndHead);
        }
        Ok(())
    }

    /// The frame of the files written for a rig whose morphology is
    /// `morphology`: with `up auto`, [`with_found_up`]; else `export`.
    pub fn export_for(&self, morphology: &Morphology) -> ExportOptions {
        if self.up_auto {
            with_found_up(&self.export, morphology)
        } else {
            self.export.clone()
        }
    }

    /// Applies one known option.
    fn apply(&mut self, name: &str, v: &str) -> Result<(), String> {
        let o = &mut self.rig;
        match name {
            "features" => o.features = parse_features(v)?,
            "source" | "head" => {
                o.source = parse_source(v)?;
                if name == "head" {
                    o.morphology.head = HeadChoice::Source;
                    self.given.1 = true;
                } else {
                    self.given.0 = true;
                }
            }
            "laplacian" => o.harmonic.laplacian = parse_laplacian(v)?,
            "alpha" => o.simplify.alpha = parse_alpha(v)?,
            "beta" => o.simplify.beta = parse_unit(v)?,
            "spatial-beta" => o.simplify.spatial_beta = parse_non_negative(v)?,
            "accessory-length" => o.accessory_length = parse_non_negative(v)?,
            "sigma" => o.embed.sigma = parse_sigma(v)?,
            "subdivide" => o.embed.subdivide = parse_subdivide(v)?,
            "root" => o.embed.root = RootChoice::Near(parse_point(v)?),
            "proxy" => o.proxy = parse_proxy(v)?,
            "pieces" => {
                o.pieces = choice(v, &[("attach", Pieces::Attach), ("ignore", Pieces::Ignore)])?
            }
            "proxy-resolution" => o.proxy_options.resolution = parse_resolution(v)?,
            "vertex-budget" => o.proxy_options.vertex_budget = parse_count(v)?,
            "template" => o.morphology.template = parse_template(v)?,
            "names" => {
                o.morphology.names = choice(
                    v,
                    &[
                        ("semantic", NameStyle::Semantic),
                        ("mixamo", NameStyle::Mixamo),
                    ],
                )?
            }
            "weights" => o.weights = parse_weights(v)?,
            "up" => {
                let up = [("auto", None), ("y", None), ("z", Some(Z_UP_TO_Y_UP))];
                self.export.transform = choice(v, &up)?;
                self.up_auto = v == "auto";
            }
            "scale" => self.export.scale = parse_scale(v)?,
            _ => return Err(format!("{name}: not an option")),
        }
        Ok(())
    }
}

/// One of the keywords of `choices`, mapped to its value.
fn choice<T: Clone>(s: &str, choices: &[(&str, T)]) -> Result<T, String> {
    choices
        .iter()
        .find(|(k, _)| *k == s)
        .map(|(_, v)| v.clone())
        .ok_or_else(|| {
            let keys: Vec<&str> = choices.iter().map(|(k, _)| *k).collect();
            format!("{s:?}: use {}", keys.join(", "))
        })
}

/// `robust`, `cotan` or `delaunay` (alias `idt`).
pub fn parse_laplacian(s: &str) -> Result<LaplacianKind, String> {
    let k = if s == "idt" { "delaunay" } else { s };
    choice(
        k,
        &[
            ("robust", LaplacianKind::ROBUST),
            ("cotan", LaplacianKind::Cotan),
            ("delaunay", LaplacianKind::IntrinsicDelaunay),
        ],
    )
}

/// `auto`, `always` or `never`.
pub fn parse_proxy(s: &str) -> Result<ProxyPolicy, String> {
    choice(
        s,
        &[
            ("auto", ProxyPolicy::Auto),
            ("always", ProxyPolicy::Always),
            ("never", ProxyPolicy::Never),
        ],
    )
}

/// `auto`, `quadruped`, `biped` or `none`.
pub fn parse_template(s: &str) -> Result<Template, String> {
    choice(
        s,
        &[
            ("auto", Template::Auto),
            ("quadruped", Template::Quadruped),
            ("biped", Template::Biped),
            ("none", Template::None),
        ],
    )
}

/// `bone-heat`, `heat`, `blend` or `rigid`.
pub fn parse_weights(s: &str) -> Result<WeightMethod, String> {
    choice(
        s,
        &[
            ("bone-heat", WeightMethod::BoneHeat),
            ("heat", WeightMethod::Heat),
            ("blend", WeightMethod::Blend),
            ("rigid", WeightMethod::Rigid),
        ],
    )
}

/// A whole number in 8..=1024 (proxy grid cells).
fn parse_resolution(s: &str) -> Result<u32, String> {
    s.trim()
        .parse::<u32>()
        .ok()
        .filter(|r| (8..=1024).contains(r))
        .ok_or_else(|| format!("{s:?}: use a whole number in 8..=1024"))
}

/// A whole number >= 0.
fn parse_count(s: &str) -> Result<usize, String> {
    s.trim()
        .parse()
        .map_err(|_| format!("{s:?}: use a whole number >= 0"))
}

/// A point `x:y:z` of three finite numbers.
pub fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let v: Option<Vec<f64>> = s.split(':').map(|x| x.trim().parse().ok()).collect();
    match v.as_deref() {
        Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("{s:?} is not a point x:y:z")),
    }
}

/// A comma-separated list of items parsed by `item`.
fn parse_list<T>(s: &str, item: impl Fn(&str) -> Result<T, String>) -> Result<Vec<T>, String> {
    s.split(',').map(|p| item(p.trim())).collect()
}

/// A vertex id.
fn parse_vertex(s: &str) -> Result<u32, String> {
    s.trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a vertex id"))
}

/// `auto`, a list of vertex ids, or a list of points `x:y:z`.
pub fn parse_features(s: &str) -> Result<Features, String> {
    match s.trim() {
        "auto" => Ok(Features::Auto),
        list if list.contains(':') => parse_list(list, parse_point).map(Features::Points),
        list => parse_list(list, parse_vertex).map(Features::Vertices),
    }
}

/// A vertex id or a point `x:y:z`.
pub fn parse_source(s: &str) -> Result<Source, String> {
    if s.contains(':') {
        parse_point(s).map(Source::Point)
    } else {
        parse_vertex(s)
            .map(Source::Vertex)
            .map_err(|_| format!("{s:?} is not a vertex id or a point x:y:z"))
    }
}

/// `auto` (`None`) or a number in [0, 1].
pub fn parse_alpha(s: &str) -> Result<Option<f64>, String> {
    if s == "auto" {
        return Ok(None);
    }
    number(
        s,
        |x| (0.0..=1.0).contains(&x),
        "auto or a number in [0, 1]",
    )
    .map(Some)
}

/// A number for which `ok` holds; else "use `expected`".
fn number(s: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64, String> {
    s.parse::<f64>()
        .ok()
        .filter(|x| ok(*x))
        .ok_or_else(|| format!("{s:?}: use {expected}"))
}

/// A number in [0, 1].
pub fn parse_unit(s: &str) -> Result<f64, String> {
    number(s, |x| (0.0..=1.0).contains(&x), "a number in [0, 1]")
}

/// A finite number >= 0.
pub fn parse_non_negative(s: &str) -> Result<f64, String> {
    number(s, |x| x >= 0.0 && x.is_finite(), "a number >= 0")
}

/// A number in [0, 0.5).
pub fn parse_sigma(s: &str) -> Result<f64, String> {
    number(s, |x| (0.0..0.5).contains(&x), "a number in [0, 0.5)")
}

/// A finite number > 0.
pub fn parse_scale(s: &str) -> Result<f64, String> {
    number(s, |x| x.is_finite() && x > 0.0, "a positive number")
}

/// `untemplated`, `none`, `auto`, `gamma=G` (G in (0, 1]), `joints=N` (N
/// up to 10000) or `arcs=I,J,...`.
pub fn parse_subdivide(s: &str) -> Result<Subdivide, String> {
    let sub = s.trim();
    if sub == "none" {
        Ok(Subdivide::None)
    } else if sub == "untemplated" {
        Ok(Subdivide::Untemplated)
    } else if sub == "auto" {
        Ok(Subdivide::Auto)
    } else if let Some(g) = sub.strip_prefix("gamma=") {
        g.parse::<f64>()
            .ok()
            .filter(|x| *x > 0.0 && *x <= 1.0)
            .map(Subdivide::Gamma)
            .ok_or_else(|| format!("gamma={g}: use a number in (0, 1]"))
    } else if let Some(n) = sub.strip_prefix("joints=") {
        n.parse()
            .ok()
            .filter(|&x: &usize| x <= 10_000)
            .map(Subdivide::Joints)
            .ok_or_else(|| format!("joints={n}: use a count up to 10000"))
    } else if let Some(list) = sub.strip_prefix("arcs=") {
        parse_list(list, |a| {
            a.parse()
                .map_err(|_| format!("arcs: {a:?} is not an arc id"))
        })
        .map(Subdivide::Arcs)
    } else {
        Err(format!(
            "{sub:?}: use untemplated, none, auto, gamma=G, joints=N or arcs=I,J"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::proxy::ProxyOptions;

    #[test]
    fn every_default_leaves_the_defaults_unchanged() {
        for o in OPTIONS {
            let Some(d) = o.default else { continue };
            let got = NamedOptions::from_pairs([(o.name, d)]).unwrap();
            assert_eq!(got, NamedOptions::default(), "{} = {d}", o.name);
        }
    }

    #[test]
    fn each_option_sets_its_field() {
        let o = NamedOptions::from_pairs([
            ("features", "1,2,3"),
            ("head", "0:1:2"),
            ("laplacian", "idt"),
            ("alpha", "0.5"),
            ("beta", "0"),
            ("spatial_beta", "2.5"),
            ("sigma", "0.1"),
            ("accessory_length", "0.005"),
            ("subdivide", "joints=12"),
            ("root", "1:2:3"),
            ("proxy", "never"),
            ("pieces", "ignore"),
            ("proxy-resolution", "64"),
            ("vertex_budget", "0"),
            ("template", "biped"),
            ("names", "mixamo"),
            ("weights", "rigid"),
            ("up", "z"),
            ("scale", "0.01"),
        ])
        .unwrap();
        let r = &o.rig;
        assert_eq!(r.features, Features::Vertices(vec![1, 2, 3]));
        assert_eq!(r.source, Source::Point([0.0, 1.0, 2.0]));
        assert_eq!(r.morphology.head, HeadChoice::Source);
        assert_eq!(r.harmonic.laplacian, LaplacianKind::IntrinsicDelaunay);
        assert_eq!(
            (r.simplify.alpha, r.simplify.beta, r.simplify.spatial_beta),
            (Some(0.5), 0.0, 2.5)
        );
        assert_eq!(r.embed.sigma, 0.1);
        assert_eq!(r.embed.subdivide, Subdivide::Joints(12));
        assert_eq!(r.embed.root, RootChoice::Near([1.0, 2.0, 3.0]));
        assert_eq!((r.proxy, r.pieces), (ProxyPolicy::Never, Pieces::Ignore));
        assert_eq!(
            (r.proxy_options.resolution, r.proxy_options.vertex_budget),
            (64, 0)
        );
        assert_eq!(r.morphology.template, Template::Biped);
        assert_eq!(r.morphology.names, NameStyle::Mixamo);
        assert_eq!(r.weights, WeightMethod::Rigid);
        assert_eq!(o.export.transform, Some(Z_UP_TO_Y_UP));
        assert_eq!(o.export.scale, 0.01);
        assert_eq!(
            NamedOptions::from_pairs([("source", "7")])
                .unwrap()
                .rig
                .source,
            Source::Vertex(7)
        );
    }

    #[test]
    fn bad_names_and_values_are_refused_saying_why() {
        let unknown = NamedOptions::from_pairs([("alpah", "0.1")]).unwrap_err();
        assert_eq!(
            unknown,
            OptionError::Unknown {
                name: "alpah".into()
            }
        );
        assert!(unknown.to_string().contains("alpha"), "{unknown}");
        for (name, value, expected) in [
            ("template", "dragon", "auto, quadruped, biped, none"),
            ("alpha", "2", "auto or a number in [0, 1]"),
            ("sigma", "0.5", "[0, 0.5)"),
            ("root", "1:2", "x:y:z"),
            ("features", "1,x", "vertex id"),
            ("proxy-resolution", "4", "8..=1024"),
            ("scale", "0", "positive"),
            ("up", "w", "y, z"),
            ("vertex-budget", "-1", ">= 0"),
        ] {
            let e = NamedOptions::from_pairs([(name, value)]).unwrap_err();
            let text = e.to_string();
            assert!(
                text.starts_with(&format!("{name}: ")) && text.contains(expected),
                "{name}={value}: {text}"
            );
        }
        assert_eq!(
            NamedOptions::from_pairs([("source", "1"), ("head", "2")]).unwrap_err(),
            OptionError::SourceAndHead
        );
    }

    #[test]
    fn the_numeric_defaults_are_the_libraries() {
        let d = |name: &str| {
            OPTIONS
                .iter()
                .find(|o| o.name == name)
                .and_then(|o| o.default)
                .unwrap()
        };
        let p = ProxyOptions::default();
        assert_eq!(d("proxy-resolution").parse::<u32>().unwrap(), p.resolution);
        assert_eq!(
            d("vertex-budget").parse::<usize>().unwrap(),
            p.vertex_budget
        );
        let r = RigOptions::default();
        assert_eq!(d("beta").parse::<f64>().unwrap(), r.simplify.beta);
        assert_eq!(d("sigma").parse::<f64>().unwrap(), r.embed.sigma);
    }
}
