//! The routes (documented in `docs/http-api.md`):
//!
//! | route | answers |
//! |---|---|
//! | `GET /` and `GET /assets/{path}` | the page ([`super::assets`]) |
//! | `POST /api/meshes?name=FILE` | reads the body as a mesh file, keeps it: `{"id", "name", "vertices", "faces"}` |
//! | `POST /api/meshes/{id}/rig` | rigs with the JSON options ([`super::options`]): the JSON of `rig --json` plus `seconds` and `stages` |
//! | `GET /api/meshes/{id}/rig.glb`, `rig.json`, `rig.bvh`, `rig.txt` | the last rig as a download |
//! | `GET /api/meshes/{id}/field` | the harmonic field at each vertex, little-endian float32 |
//! | `GET /api/meshes/{id}/features` | the feature points found: `{"features": [vertex, ...]}` |
//!
//! Every error is `{"error": "..."}` with the library's message: 400 for
//! a body that is not a mesh or not JSON, 422 for a mesh the pipeline
//! cannot use or a refused option, 404 for an unknown id, route or a rig
//! not made yet, 413 for an upload over `--max-upload` (answered from the
//! declared length before the body is read).

use super::assets;
use super::options::{self, Refused};
use super::store::{CAPACITY, Entry, Last, Store};
use axum::Router;
use axum::body::Body;
use axum::extract::rejection::QueryRejection;
use axum::extract::{Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use reebrig::export::{Rig as ExportRig, bvh, glb};
use reebrig::io::rignet::{SkeletonRig, rig_text_string};
use reebrig::rig::{RigOptions, Stage};
use reebrig::skin::SkinWeights;
use reebrig::{Rigger, io};
use serde_json::json;
use std::sync::{Arc, MutexGuard, PoisonError};
use std::time::Instant;

/// The largest options body read (a list of a few thousand vertex ids).
const OPTIONS_LIMIT: usize = 1 << 20;

/// What the server is started with.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// The largest mesh file accepted, in bytes.
    pub max_upload: u64,
}

#[derive(Clone)]
struct AppState {
    store: Arc<Store<Entry>>,
    config: Config,
}

/// The server's routes on a fresh store.
pub fn router(config: Config) -> Router {
    let state = AppState {
        store: Arc::new(Store::new(CAPACITY)),
        config,
    };
    Router::new()
        .route("/", get(|| async { assets::serve("index.html") }))
        .route(
            "/favicon.ico",
            get(|| async { assets::serve("favicon.svg") }),
        )
        .route(
            "/assets/{*path}",
            get(|Path(path): Path<String>| async move { assets::serve(&path) }),
        )
        .route("/api/meshes", post(upload))
        .route("/api/meshes/{id}/rig", post(rig))
        .route("/api/meshes/{id}/{file}", get(download))
        .fallback(|| async { ApiError::not_found("no such route (see docs/http-api.md)") })
        .with_state(state)
}

/// An error answered as `{"error": message}`.
#[derive(Debug)]
pub struct ApiError {
    status: StatusCode,
    message: String,
}

impl ApiError {
    fn new(status: StatusCode, message: impl Into<String>) -> Self {
        ApiError {
            status,
            message: message.into(),
        }
    }
    fn bad(message: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, message)
    }
    fn unusable(message: impl Into<String>) -> Self {
        Self::new(StatusCode::UNPROCESSABLE_ENTITY, message)
    }
    fn not_found(message: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, message)
    }
    fn internal(message: impl std::fmt::Display) -> Self {
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("internal error (a bug, please report it): {message}"),
        )
    }
    fn unknown_id(id: &str) -> Self {
        Self::not_found(format!(
            "no mesh {id:?}: upload it with POST /api/meshes (the server keeps the last {CAPACITY})"
        ))
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = json!({ "error": self.message }).to_string();
        (
            self.status,
            [(header::CONTENT_TYPE, "application/json")],
            body,
        )
            .into_response()
    }
}

impl From<Refused> for ApiError {
    fn from(r: Refused) -> Self {
        match r {
            Refused::NotJson(m) => ApiError::bad(m),
            Refused::Option(m) => ApiError::unusable(m),
        }
    }
}

/// The body, refused with 413 when its declared length or its bytes pass
/// `limit` (the declared length is checked before anything is read).
async fn read_body(
    headers: &HeaderMap,
    body: Body,
    limit: u64,
    what: &str,
) -> Result<Vec<u8>, ApiError> {
    // `size`: the declared length, when known.
    let too_large = |size: Option<u64>| {
        let is = size.map_or("passes".to_string(), |n| format!("is {n} bytes,"));
        ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("{what} {is} over the limit of {limit} bytes (reebrig serve --max-upload)"),
        )
    };
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if let Some(n) = declared.filter(|&n| n > limit) {
        return Err(too_large(Some(n)));
    }
    let cap = usize::try_from(limit).unwrap_or(usize::MAX);
    match axum::body::to_bytes(body, cap).await {
        Ok(b) => Ok(b.to_vec()),
        Err(e) if is_length_limit(&e) => Err(too_large(None)),
        Err(e) => Err(ApiError::bad(format!(
            "{what}: the body could not be read: {e}"
        ))),
    }
}

/// Whether a body error is the length limit's.
fn is_length_limit(e: &axum::Error) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(s) = source {
        if s.is::<http_body_util::LengthLimitError>() {
            return true;
        }
        source = s.source();
    }
    false
}

/// Runs `f` on the blocking pool (the pipeline is CPU-bound).
async fn blocking<T: Send + 'static>(
    f: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f)
        .await
        .unwrap_or_else(|e| Err(ApiError::internal(e)))
}

#[derive(serde::Deserialize)]
struct UploadQuery {
    name: Option<String>,
}

/// `POST /api/meshes?name=FILE`: reads and conditions the mesh.
async fn upload(
    State(s): State<AppState>,
    query: Result<Query<UploadQuery>, QueryRejection>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let Query(q) = query.map_err(|e| ApiError::bad(e.body_text()))?;
    let name = q.name.unwrap_or_else(|| "upload".into());
    let bytes = read_body(&headers, body, s.config.max_upload, &name).await?;
    let entry = blocking(move || {
        let raw =
            io::read_mesh_in_memory(&bytes, &name).map_err(|e| ApiError::bad(e.to_string()))?;
        let rigger = Rigger::from_owned(raw.clone(), &RigOptions::default(), &mut |_| {})
            .map_err(|e| ApiError::unusable(format!("{name}: {e}")))?;
        Ok(Entry {
            name,
            raw,
            rigger,
            last: None,
        })
    })
    .await?;
    let answer = json!({
        "name": entry.name,
        "vertices": entry.raw.positions.len(),
        "faces": entry.raw.faces.len(),
        "non_triangle_faces": entry.raw.non_triangle_faces,
    });
    let id = s.store.insert(entry);
    let mut answer = answer;
    answer["id"] = json!(id);
    Ok(json_response(answer.to_string()))
}

fn json_response(text: String) -> Response {
    ([(header::CONTENT_TYPE, "application/json")], text).into_response()
}

fn lock(entry: &std::sync::Mutex<Entry>) -> MutexGuard<'_, Entry> {
    entry.lock().unwrap_or_else(PoisonError::into_inner)
}

/// `POST /api/meshes/{id}/rig`: rigs again from the first stage whose
/// options changed since the mesh's last rig.
async fn rig(
    State(s): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let entry = s.store.get(&id).ok_or_else(|| ApiError::unknown_id(&id))?;
    let bytes = read_body(&headers, body, OPTIONS_LIMIT as u64, "the options").await?;
    let named = options::from_json(&bytes)?;
    let text = blocking(move || {
        let mut e = lock(&entry);
        let e = &mut *e;
        let start = Instant::now();
        let mut stages: Vec<Stage> = Vec::new();
        let r = e
            .rigger
            .run_from(Stage::Skin, &named.rig, &mut |st| stages.push(st))
            .map_err(|err| ApiError::unusable(format!("{}: {err}", e.name)))?;
        let weights =
            SkinWeights::from_sparse(&r.weights, r.skeleton().len()).map_err(ApiError::internal)?;
        let er = ExportRig {
            positions: &e.raw.positions,
            faces: &e.raw.faces,
            skeleton: r.skeleton(),
            weights: &weights,
        };
        let json = r.json_string(&er).map_err(ApiError::internal)?;
        let answer = with_seconds(&json, start.elapsed().as_secs_f64(), &stages);
        // The downloads' frame: with `up` auto (the default), the up found.
        let export = named.export_for(&r.morphology);
        e.last = Some(Last {
            rig: r,
            weights,
            export,
            json,
        });
        Ok(answer)
    })
    .await?;
    Ok(json_response(text))
}

/// The rig JSON with `"seconds"` (the request's time in the pipeline) and
/// `"stages"` (the stages it computed, in order) added at the end.
fn with_seconds(json: &str, seconds: f64, stages: &[Stage]) -> String {
    let body = json.trim_end();
    let body = body.strip_suffix('}').unwrap_or(body).trim_end();
    let names: Vec<&str> = stages.iter().map(|s| s.name()).collect();
    format!(
        "{body},\n  \"seconds\": {},\n  \"stages\": {}\n}}\n",
        json!(seconds),
        json!(names)
    )
}

/// `GET /api/meshes/{id}/{file}`: the last rig's files, field and feature
/// points.
async fn download(
    State(s): State<AppState>,
    Path((id, file)): Path<(String, String)>,
) -> Result<Response, ApiError> {
    let entry = s.store.get(&id).ok_or_else(|| ApiError::unknown_id(&id))?;
    if !matches!(
        file.as_str(),
        "rig.glb" | "rig.json" | "rig.bvh" | "rig.txt" | "field" | "features"
    ) {
        return Err(ApiError::not_found(format!(
            "no file {file:?}: rig.glb, rig.json, rig.bvh, rig.txt, field, features"
        )));
    }
    blocking(move || {
        let e = lock(&entry);
        let last = e.last.as_ref().ok_or_else(|| {
            ApiError::not_found(format!(
                "{}: not rigged yet: POST /api/meshes/{id}/rig first",
                e.name
            ))
        })?;
        file_response(&e, last, &file)
    })
    .await
}

/// The bytes of one download of `last`.
fn file_response(e: &Entry, last: &Last, file: &str) -> Result<Response, ApiError> {
    let er = ExportRig {
        positions: &e.raw.positions,
        faces: &e.raw.faces,
        skeleton: last.rig.skeleton(),
        weights: &last.weights,
    };
    let (mime, bytes): (&str, Vec<u8>) = match file {
        "rig.glb" => (
            "model/gltf-binary",
            glb::glb_bytes(&er, &last.export).map_err(ApiError::internal)?,
        ),
        "rig.json" => ("application/json", last.json.clone().into_bytes()),
        "rig.bvh" => (
            "text/plain; charset=utf-8",
            bvh::bvh_string(&er, &last.export, &bvh::BvhOptions::default())
                .map_err(ApiError::internal)?
                .into_bytes(),
        ),
        "rig.txt" => {
            let text = SkeletonRig::from_skeleton(last.rig.skeleton(), Some(&last.rig.weights))
                .map_err(|err| ApiError::unusable(format!("{}: {err}", e.name)))?;
            (
                "text/plain; charset=utf-8",
                rig_text_string(&text).into_bytes(),
            )
        }
        "field" => {
            let values = last.rig.field_as_read(&e.raw);
            let bytes: Vec<u8> = values
                .iter()
                .flat_map(|&v| (v as f32).to_le_bytes())
                .collect();
            return Ok(
                ([(header::CONTENT_TYPE, "application/octet-stream")], bytes).into_response(),
            );
        }
        _ => {
            let answer = json!({ "features": last.rig.features_as_read(&e.raw) });
            return Ok(json_response(answer.to_string()));
        }
    };
    let disposition = format!("attachment; filename=\"{}\"", download_name(&e.name, file));
    let mut response = ([(header::CONTENT_TYPE, mime)], bytes).into_response();
    if let Ok(v) = HeaderValue::from_str(&disposition) {
        response
            .headers_mut()
            .insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(response)
}

/// `fox.obj` and `rig.glb` -> `fox.glb` (`fox_rig.txt` for the RigNet
/// text); characters other than letters, digits, `-`, `_` and `.` become
/// `_`.
fn download_name(mesh: &str, file: &str) -> String {
    let stem = std::path::Path::new(mesh)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    let stem = if stem.is_empty() {
        "rig".to_string()
    } else {
        stem
    };
    match file {
        "rig.txt" => format!("{stem}_rig.txt"),
        other => format!("{stem}{}", &other[3..]),
    }
}
