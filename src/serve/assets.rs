//! The studio's page and everything it loads, embedded in the binary: the page, its script
//! and style (assets/studio/), and three.js 0.171.0 from npm with its MIT licence
//! (assets/studio/vendor/three/, see the README there). Nothing is fetched from the network.
//!
//! Assets are a fixed table: a request names one of its keys exactly or gets a 404, so no
//! request string reaches the file system.

use axum::extract::Path;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::api::error_response;

macro_rules! asset {
    ($name:literal, $type:literal) => {
        (
            $name,
            $type,
            include_bytes!(concat!("../../assets/studio/", $name)) as &[u8],
        )
    };
}

/// Every asset: (path under `/assets/`, media type, bytes).
pub const ASSETS: &[(&str, &str, &[u8])] = &[
    asset!("studio.js", "text/javascript; charset=utf-8"),
    asset!("studio.css", "text/css; charset=utf-8"),
    asset!("favicon.svg", "image/svg+xml"),
    asset!(
        "vendor/three/build/three.module.min.js",
        "text/javascript; charset=utf-8"
    ),
    asset!(
        "vendor/three/build/three.core.min.js",
        "text/javascript; charset=utf-8"
    ),
    asset!(
        "vendor/three/examples/jsm/controls/OrbitControls.js",
        "text/javascript; charset=utf-8"
    ),
    asset!(
        "vendor/three/examples/jsm/loaders/GLTFLoader.js",
        "text/javascript; charset=utf-8"
    ),
    asset!(
        "vendor/three/examples/jsm/utils/BufferGeometryUtils.js",
        "text/javascript; charset=utf-8"
    ),
    asset!("vendor/three/LICENSE", "text/plain; charset=utf-8"),
    asset!("vendor/three/README.md", "text/plain; charset=utf-8"),
];

/// The page.
pub const INDEX: &str = include_str!("../../assets/studio/index.html");

/// The response headers every asset and the page carry: no framing by other sites, no
/// sniffing, and a content security policy that allows only this server.
fn headers(content_type: &'static str) -> [(header::HeaderName, &'static str); 4] {
    [
        (header::CONTENT_TYPE, content_type),
        (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        (header::X_FRAME_OPTIONS, "DENY"),
        (
            header::CONTENT_SECURITY_POLICY,
            "default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; \
             script-src 'self' 'sha256-IG7i7y2iDfT1/76z+zu4wJ9OhGbpxo4uXfAOT2xh9bo='; \
             style-src 'self'; frame-ancestors 'none'",
        ),
    ]
}

/// `GET /`: the page.
pub async fn index() -> Response {
    (headers("text/html; charset=utf-8"), INDEX).into_response()
}

/// `GET /assets/{*name}`: one asset of [`ASSETS`], or 404.
pub async fn asset(Path(name): Path<String>) -> Response {
    match ASSETS.iter().find(|(n, _, _)| *n == name) {
        Some((_, t, bytes)) => (headers(t), *bytes).into_response(),
        None => error_response(StatusCode::NOT_FOUND, "no such asset"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use base64::Engine;
    use sha2::Digest;

    #[test]
    fn the_policy_allows_exactly_the_pages_import_map() {
        let start = INDEX.find(r#"<script type="importmap">"#).unwrap() + 25;
        let len = INDEX[start..].find("</script>").unwrap();
        let hash = sha2::Sha256::digest(&INDEX.as_bytes()[start..start + len]);
        let b64 = base64::engine::general_purpose::STANDARD.encode(hash);
        let csp = headers("text/html")[3].1;
        assert!(csp.contains(&format!("'sha256-{b64}'")), "{csp}");
    }

    #[test]
    fn every_asset_the_page_names_is_embedded() {
        for name in [
            "studio.js",
            "studio.css",
            "favicon.svg",
            "vendor/three/LICENSE",
        ] {
            assert!(INDEX.contains(&format!("/assets/{name}")), "{name}");
            assert!(ASSETS.iter().any(|(n, _, b)| *n == name && !b.is_empty()));
        }
    }
}
