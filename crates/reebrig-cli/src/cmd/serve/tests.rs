//! The API through the router itself (tower's `oneshot`, no network), on
//! procedural meshes written as files in memory.

use super::api::{Config, router};
use super::assets::ASSETS;
use super::store::Store;
use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use reebrig::io::rignet::parse_rig_text;
use reebrig::mesh::RawMesh;
use reebrig::rig::named::NamedOptions;
use reebrig::shapes::{CreatureParams, quadruped};
use serde_json::Value;
use std::fmt::Write as _;
use tower::ServiceExt;

const LIMIT: u64 = 4 << 20;

fn app() -> Router {
    router(Config { max_upload: LIMIT })
}

/// A small quadruped as an OBJ file, and the mesh it reads as.
fn quadruped_obj() -> (String, RawMesh) {
    let c = quadruped(&CreatureParams {
        resolution: 28,
        ..CreatureParams::default()
    });
    let mut obj = String::new();
    for p in c.mesh.positions() {
        let _ = writeln!(obj, "v {} {} {}", p[0], p[1], p[2]);
    }
    for f in c.mesh.faces() {
        let _ = writeln!(obj, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    let raw = reebrig::io::read_mesh_in_memory(obj.as_bytes(), "q.obj").unwrap();
    (obj, raw)
}

/// Status, content type and body of one request.
async fn send(app: &Router, req: Request<Body>) -> (StatusCode, String, Vec<u8>) {
    let res = app.clone().oneshot(req).await.unwrap();
    let status = res.status();
    let mime = res
        .headers()
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let body = axum::body::to_bytes(res.into_body(), usize::MAX)
        .await
        .unwrap();
    (status, mime, body.to_vec())
}

fn post(uri: &str, body: impl Into<Body>) -> Request<Body> {
    Request::post(uri).body(body.into()).unwrap()
}

fn get(uri: &str) -> Request<Body> {
    Request::get(uri).body(Body::empty()).unwrap()
}

fn json(body: &[u8]) -> Value {
    serde_json::from_slice(body)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(body)))
}

/// The error message of a JSON error answer, checking its status.
async fn error(app: &Router, req: Request<Body>, status: StatusCode) -> String {
    let (s, mime, body) = send(app, req).await;
    assert_eq!(s, status, "{}", String::from_utf8_lossy(&body));
    assert_eq!(mime, "application/json");
    json(&body)["error"].as_str().unwrap().to_string()
}

/// The JSON answer of a POST that must succeed.
async fn ok_json(app: &Router, uri: &str, body: &str) -> Value {
    let (s, mime, answer) = send(app, post(uri, body.to_string())).await;
    let text = String::from_utf8_lossy(&answer);
    assert_eq!(s, StatusCode::OK, "{uri} {body:.80}: {text:.300}");
    assert_eq!(mime, "application/json");
    json(&answer)
}

async fn upload(app: &Router, name: &str, bytes: &str) -> String {
    let answer = ok_json(app, &format!("/api/meshes?name={name}"), bytes).await;
    answer["id"].as_str().unwrap().to_string()
}

async fn rig(app: &Router, id: &str, options: &str) -> Value {
    ok_json(app, &format!("/api/meshes/{id}/rig"), options).await
}

fn stages(v: &Value) -> Vec<&str> {
    v["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect()
}

/// The answer less the keys the server adds.
fn without_added(v: &Value) -> Value {
    let mut v = v.clone();
    let o = v.as_object_mut().unwrap();
    assert!(o.remove("seconds").unwrap().as_f64().unwrap() >= 0.0);
    o.remove("stages").unwrap();
    v
}

/// Whether two rig JSONs are equal but for the keys that hold seconds
/// (the morphology's `first_pass_seconds`); says where they differ.
fn same_rig(a: &Value, b: &Value) -> bool {
    let strip = |v: &Value| {
        let mut v = v.clone();
        v["morphology"]
            .as_object_mut()
            .unwrap()
            .remove("first_pass_seconds");
        v
    };
    let (a, b) = (strip(a), strip(b));
    for key in ["joints", "symmetry", "morphology", "weights"] {
        if a[key] != b[key] {
            eprintln!("the rigs differ under {key}");
            return false;
        }
    }
    a == b
}

#[tokio::test]
async fn a_mesh_is_rigged_steered_and_downloaded() {
    let app = app();
    let (obj, raw) = quadruped_obj();
    let (s, _, body) = send(&app, post("/api/meshes?name=q.obj", obj.clone())).await;
    assert_eq!(s, StatusCode::OK);
    let up = json(&body);
    assert_eq!(up["vertices"], raw.positions.len());
    assert_eq!(up["faces"], raw.faces.len());
    let id = up["id"].as_str().unwrap().to_string();
    // Nothing to download before the first rig.
    let e = error(
        &app,
        get(&format!("/api/meshes/{id}/rig.glb")),
        StatusCode::NOT_FOUND,
    )
    .await;
    assert!(e.contains("not rigged yet"), "{e}");

    // The defaults: the library's rig JSON, the one `rig --json` writes.
    let first = rig(&app, &id, "{}").await;
    let named = NamedOptions::default();
    let lib = reebrig::rig(&raw, &named.rig, &mut |_| {}).unwrap();
    let w = reebrig::Weights::from_sparse(&lib.weights, lib.skeleton().len()).unwrap();
    let er = reebrig::export::Rig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: lib.skeleton(),
        weights: &w,
    };
    let expected: Value = serde_json::from_str(&lib.json_string(&er).unwrap()).unwrap();
    assert!(same_rig(&without_added(&first), &expected));
    for st in ["features", "field", "reeb", "simplify", "skin"] {
        assert!(stages(&first).contains(&st), "{st} in {:?}", stages(&first));
    }
    let joints = first["joints"].as_array().unwrap().len();
    assert!(joints >= 5, "{joints} joints");
    assert_eq!(
        first["weights"]["indices"].as_array().unwrap().len(),
        raw.positions.len()
    );

    // A late option: the field and Reeb graph are kept.
    let later = rig(
        &app,
        &id,
        r#"{"beta": 0.05, "template": "none", "subdivide": "joints=8"}"#,
    )
    .await;
    let st = stages(&later);
    assert!(st.contains(&"simplify") && st.contains(&"skin"), "{st:?}");
    for kept in ["condition", "features", "field", "reeb"] {
        assert!(!st.contains(&kept), "{kept} computed again: {st:?}");
    }
    // The same as the library with the same named options.
    let named = NamedOptions::from_pairs([
        ("beta", "0.05"),
        ("template", "none"),
        ("subdivide", "joints=8"),
    ])
    .unwrap();
    let lib = reebrig::rig(&raw, &named.rig, &mut |_| {}).unwrap();
    assert_eq!(
        later["joints"].as_array().unwrap().len(),
        lib.skeleton().len()
    );

    // Tips given as vertex ids: the field is solved again.
    let tips: Vec<u32> = lib.features_as_read(&raw);
    let body = serde_json::json!({ "features": tips, "template": "none" }).to_string();
    let given = rig(&app, &id, &body).await;
    assert!(stages(&given).contains(&"field"), "{:?}", stages(&given));

    // The downloads of the last rig.
    let (s, mime, glb) = send(&app, get(&format!("/api/meshes/{id}/rig.glb"))).await;
    assert_eq!(
        (s, mime.as_str(), &glb[..4]),
        (StatusCode::OK, "model/gltf-binary", &b"glTF"[..])
    );
    let (_, _, txt) = send(&app, get(&format!("/api/meshes/{id}/rig.txt"))).await;
    let parsed = parse_rig_text(
        std::str::from_utf8(&txt).unwrap(),
        Some(raw.positions.len()),
    )
    .unwrap();
    assert_eq!(parsed.weights().map(|w| w.len()), Some(raw.positions.len()));
    assert_eq!(parsed.len(), given["joints"].as_array().unwrap().len());
    let (_, _, bvh) = send(&app, get(&format!("/api/meshes/{id}/rig.bvh"))).await;
    assert!(bvh.starts_with(b"HIERARCHY"));
    let (_, _, js) = send(&app, get(&format!("/api/meshes/{id}/rig.json"))).await;
    assert!(
        json(&js) == without_added(&given),
        "rig.json is the last answer"
    );
    let (_, mime, field) = send(&app, get(&format!("/api/meshes/{id}/field"))).await;
    assert_eq!(mime, "application/octet-stream");
    assert_eq!(field.len(), 4 * raw.positions.len());
    let values: Vec<f32> = field
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert!(values.iter().all(|v| v.is_finite()));
    let (lo, hi) = values
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(hi > lo, "a constant field");
    let (_, _, found) = send(&app, get(&format!("/api/meshes/{id}/features"))).await;
    let found = json(&found)["features"].as_array().unwrap().len();
    assert!(found >= 2, "{found} features");
}

#[tokio::test]
async fn bad_requests_are_answered_with_the_librarys_words() {
    let app = app();
    let (obj, _) = quadruped_obj();
    let id = upload(&app, "q.obj", &obj).await;
    let rig_uri = format!("/api/meshes/{id}/rig");
    let beta = NamedOptions::from_pairs([("beta", "2")])
        .unwrap_err()
        .to_string();
    // A glTF whose buffer is a file: never looked up on the disk.
    let gltf = r#"{"asset":{"version":"2.0"},"buffers":[{"uri":"Cargo.toml","byteLength":36}],
        "bufferViews":[{"buffer":0,"byteLength":36}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#;
    use StatusCode as S;
    // (uri, body: None for a GET, status, what the message says)
    let cases: &[(&str, Option<&str>, StatusCode, &[&str])] = &[
        (&rig_uri, Some("{alpha"), S::BAD_REQUEST, &["not JSON"]),
        (&rig_uri, Some("[1, 2]"), S::BAD_REQUEST, &["JSON object"]),
        (
            &rig_uri,
            Some(r#"{"alpah": 0.1}"#),
            S::UNPROCESSABLE_ENTITY,
            &["unknown option \"alpah\"", "alpha"],
        ),
        (
            &rig_uri,
            Some(r#"{"beta": 2}"#),
            S::UNPROCESSABLE_ENTITY,
            &[&beta],
        ),
        (
            &rig_uri,
            Some(r#"{"template": true}"#),
            S::UNPROCESSABLE_ENTITY,
            &["template: "],
        ),
        (
            &rig_uri,
            Some(r#"{"head": 1, "source": 2}"#),
            S::UNPROCESSABLE_ENTITY,
            &["not both"],
        ),
        (
            &rig_uri,
            Some(r#"{"features": [1, 999999999]}"#),
            S::UNPROCESSABLE_ENTITY,
            &["q.obj"],
        ),
        // Unknown ids and routes.
        ("/api/meshes/m999/rig", Some("{}"), S::NOT_FOUND, &["m999"]),
        ("/api/meshes/m999/rig.glb", None, S::NOT_FOUND, &["m999"]),
        (
            &format!("/api/meshes/{id}/secrets"),
            None,
            S::NOT_FOUND,
            &["secrets"],
        ),
        ("/api/nothing", None, S::NOT_FOUND, &["no such route"]),
        // Files that are not meshes, or meshes the pipeline cannot use.
        (
            "/api/meshes?name=junk.bin",
            Some("\u{1}\u{2}garbage"),
            S::BAD_REQUEST,
            &["junk.bin"],
        ),
        (
            "/api/meshes?name=bad.obj",
            Some("v 0 0 0\nf 1 2 x\n"),
            S::BAD_REQUEST,
            &["bad.obj", "line 2"],
        ),
        (
            "/api/meshes?name=dots.obj",
            Some("v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
            S::UNPROCESSABLE_ENTITY,
            &["dots.obj"],
        ),
        (
            "/api/meshes?name=x.gltf",
            Some(gltf),
            S::BAD_REQUEST,
            &["external buffer"],
        ),
    ];
    for &(uri, body, status, says) in cases {
        let req = match body {
            Some(b) => post(uri, b.to_string()),
            None => get(uri),
        };
        let e = error(&app, req, status).await;
        assert!(says.iter().all(|w| e.contains(w)), "{uri} {body:?}: {e}");
    }
    // The server is unaffected: the mesh still rigs.
    rig(&app, &id, "{}").await;
}

#[tokio::test]
async fn uploads_over_the_limit_are_refused_with_413() {
    let app = router(Config { max_upload: 100 });
    // Declared too long: refused before the body is read.
    let req = Request::post("/api/meshes?name=big.obj")
        .header(header::CONTENT_LENGTH, "1000000")
        .body(Body::empty())
        .unwrap();
    let e = error(&app, req, StatusCode::PAYLOAD_TOO_LARGE).await;
    assert!(e.contains("1000000") && e.contains("100 bytes"), "{e}");
    // No length declared (a request made in code has no Content-Length
    // header): the bytes over the limit.
    let req = post("/api/meshes?name=big.obj", "v 0 0 0\n".repeat(50));
    assert!(req.headers().get(header::CONTENT_LENGTH).is_none());
    let e = error(&app, req, StatusCode::PAYLOAD_TOO_LARGE).await;
    assert!(e.contains("100 bytes"), "{e}");
}

#[tokio::test]
async fn the_page_and_its_assets_are_served() {
    let app = app();
    let (s, mime, page) = send(&app, get("/")).await;
    assert_eq!(
        (s, mime.as_str()),
        (StatusCode::OK, "text/html; charset=utf-8")
    );
    let page = String::from_utf8(page).unwrap();
    for id in [
        "file-input",
        "joint-count",
        "status",
        "alpha",
        "beta",
        "download-glb",
    ] {
        assert!(page.contains(&format!("data-testid=\"{id}\"")), "{id}");
    }
    // Every asset the page or a script names is served.
    for a in ASSETS {
        let (s, mime, body) = send(&app, get(&format!("/assets/{}", a.path))).await;
        assert_eq!(
            (s, mime.as_str(), body.len()),
            (StatusCode::OK, a.mime, a.bytes.len()),
            "{}",
            a.path
        );
    }
    let (s, mime, _) = send(&app, get("/favicon.ico")).await;
    assert_eq!((s, mime.as_str()), (StatusCode::OK, "image/svg+xml"));
    for missing in [
        "/assets/nothing.js",
        "/assets/../Cargo.toml",
        "/assets/%2e%2e/Cargo.toml",
    ] {
        let (s, _, _) = send(&app, get(missing)).await;
        assert_eq!(s, StatusCode::NOT_FOUND, "{missing}");
    }
}

#[test]
fn the_store_keeps_the_most_recently_used() {
    let store = Store::new(2);
    let a = store.insert(1);
    let b = store.insert(2);
    assert!(store.get(&a).is_some());
    let c = store.insert(3);
    // b was used longest ago.
    assert!(store.get(&b).is_none());
    assert_eq!(*store.get(&a).unwrap().lock().unwrap(), 1);
    assert_eq!(*store.get(&c).unwrap().lock().unwrap(), 3);
    assert_ne!(a, c);
}

#[test]
fn sizes_parse_with_their_units() {
    use super::parse_size;
    assert_eq!(parse_size("256MB"), Ok(256_000_000));
    assert_eq!(parse_size("1KiB"), Ok(1024));
    assert_eq!(parse_size("1.5 GB"), Ok(1_500_000_000));
    assert_eq!(parse_size("12"), Ok(12));
    for bad in ["", "MB", "-1MB", "0", "3 parsecs"] {
        assert!(parse_size(bad).is_err(), "{bad}");
    }
}
