//! The page and its scripts, compiled into the binary (it works offline):
//! `crates/reebrig-cli/studio/`, with three.js vendored under
//! `vendor/three/` (version and checksums in its `VERSION` file).

use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

/// One embedded file: its path under `/assets/`, its media type, its bytes.
pub struct Asset {
    /// The path after `/assets/`.
    pub path: &'static str,
    /// The `Content-Type`.
    pub mime: &'static str,
    /// The file.
    pub bytes: &'static [u8],
}

macro_rules! asset {
    ($path:literal, $mime:expr) => {
        Asset {
            path: $path,
            mime: $mime,
            bytes: include_bytes!(concat!("../../../studio/", $path)),
        }
    };
}

const JS: &str = "text/javascript; charset=utf-8";

/// Every file the page loads.
pub const ASSETS: &[Asset] = &[
    asset!("index.html", "text/html; charset=utf-8"),
    asset!("studio.css", "text/css; charset=utf-8"),
    asset!("studio.js", JS),
    asset!("view.js", JS),
    asset!("favicon.svg", "image/svg+xml"),
    asset!("vendor/three/three.module.js", JS),
    asset!("vendor/three/three.core.js", JS),
    asset!("vendor/three/addons/loaders/GLTFLoader.js", JS),
    asset!("vendor/three/addons/utils/BufferGeometryUtils.js", JS),
    asset!("vendor/three/addons/utils/SkeletonUtils.js", JS),
    asset!("vendor/three/addons/controls/OrbitControls.js", JS),
    asset!("vendor/three/addons/controls/TransformControls.js", JS),
    asset!("vendor/three/LICENSE", "text/plain; charset=utf-8"),
    asset!("vendor/three/VERSION", "text/plain; charset=utf-8"),
];

/// The embedded file at `path`, or a 404.
pub fn serve(path: &str) -> Response {
    match ASSETS.iter().find(|a| a.path == path) {
        Some(a) => (
            [
                (header::CONTENT_TYPE, a.mime),
                (header::CACHE_CONTROL, "no-cache"),
            ],
            a.bytes,
        )
            .into_response(),
        None => (
            StatusCode::NOT_FOUND,
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            format!("no such file: {path}"),
        )
            .into_response(),
    }
}
