//! The JSON handlers: each parses its body, calls the library and serialises the answer.
//!
//! A request body is one JSON object `{"design": {...}, ...}`, the design exactly as in a
//! design file. Bad input is a 400 `{"error": "..."}` with the one-line message the command
//! line prints (naming the field, the value and the limit); any other failure is a 500 with
//! its message.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde::de::DeserializeOwned;

use super::AppState;
use crate::design::Design;

/// A JSON error answer `{"error": message}` with `status`.
pub fn error_response(status: StatusCode, message: impl Into<String>) -> Response {
    let body = serde_json::json!({ "error": crate::units::one_line(&message.into()) });
    (status, axum::Json(body)).into_response()
}

/// The answer for a library error: 400 for bad input (exit code 2), 500 otherwise.
pub fn library_error(e: impl Into<crate::Error>) -> Response {
    let e: crate::Error = e.into();
    let status = if e.exit_code() == 2 {
        StatusCode::BAD_REQUEST
    } else {
        StatusCode::INTERNAL_SERVER_ERROR
    };
    error_response(status, e.to_string())
}

/// A JSON answer of any serialisable value (500 if it cannot be serialised, e.g. a NaN).
pub fn json_response<T: serde::Serialize>(v: &T) -> Response {
    match serde_json::to_vec(v) {
        Ok(b) => ([(header::CONTENT_TYPE, "application/json")], b).into_response(),
        Err(e) => error_response(StatusCode::INTERNAL_SERVER_ERROR, format!("answer: {e}")),
    }
}

/// Parses a request body as `T`; a malformed one is a 400 naming the key path (or the line
/// and column of a syntax error).
pub fn parse_body<T: DeserializeOwned>(body: &[u8]) -> Result<T, Response> {
    let text = std::str::from_utf8(body)
        .map_err(|e| error_response(StatusCode::BAD_REQUEST, format!("request body: {e}")))?;
    crate::design::parse_json(text, "request body").map_err(library_error)
}

/// Resolves the `design` member of a request (as a design file would be).
pub fn parse_design(v: &serde_json::Value) -> Result<Design, Response> {
    let text = serde_json::to_string(v)
        .map_err(|e| error_response(StatusCode::BAD_REQUEST, format!("design: {e}")))?;
    crate::design::parse_file(&text, "design")
        .and_then(|f| crate::design::resolve(&f))
        .map_err(library_error)
}

/// Runs CPU-bound library work on the blocking pool.
pub async fn blocking(f: impl FnOnce() -> Response + Send + 'static) -> Response {
    match tokio::task::spawn_blocking(f).await {
        Ok(r) => r,
        Err(e) => error_response(StatusCode::INTERNAL_SERVER_ERROR, format!("worker: {e}")),
    }
}

/// A body with only a design.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignBody {
    /// The design, as in a design file.
    pub design: serde_json::Value,
}

/// `GET /api/health`.
pub async fn health() -> Response {
    json_response(&serde_json::json!({
        "status": "ok",
        "version": env!("CARGO_PKG_VERSION"),
    }))
}

/// `GET /api/design`: the design the page opens with.
pub async fn design(State(state): State<Arc<AppState>>) -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        state.design.clone(),
    )
        .into_response()
}

/// `GET /api/schema`: the design file's JSON Schema (`soller schema`), from which the page
/// builds its form.
pub async fn schema() -> Response {
    match crate::design::schema() {
        Ok(s) => json_response(&s),
        Err(e) => error_response(StatusCode::INTERNAL_SERVER_ERROR, format!("schema: {e}")),
    }
}

/// `POST /api/evaluate`: the design's one evaluation ([`crate::evaluate::figures`]): the
/// optics (as `soller optics --design F --json`), the assessment, the verdicts (as
/// `summary.json`), the verdict sentence (as `soller build` prints it) and the warnings.
pub async fn evaluate(body: Bytes) -> Response {
    blocking(move || {
        let b: DesignBody = match parse_body(&body) {
            Ok(b) => b,
            Err(r) => return r,
        };
        let d = match parse_design(&b.design) {
            Ok(d) => d,
            Err(r) => return r,
        };
        match crate::evaluate::figures(&d) {
            Ok(f) => {
                let verdicts = f.assessment.verdicts();
                json_response(&serde_json::json!({
                    "name": f.name,
                    "optics": f.optics,
                    "assessment": f.assessment,
                    "verdicts": verdicts,
                    "sentence": verdicts.sentence(),
                    "warnings": f.warnings,
                }))
            }
            Err(e) => library_error(e),
        }
    })
    .await
}

/// `POST /api/preview`: the plate as a GLB ([`crate::report::preview::preview_glb`]); the
/// headers `X-Soller-Preview` (`whole` or `region`) and `X-Soller-Note` say what it shows.
pub async fn preview(body: Bytes) -> Response {
    use crate::report::preview::{GLB_TRIANGLE_BUDGET, preview_glb};
    blocking(move || {
        let b: DesignBody = match parse_body(&body) {
            Ok(b) => b,
            Err(r) => return r,
        };
        let d = match parse_design(&b.design) {
            Ok(d) => d,
            Err(r) => return r,
        };
        match preview_glb(&d.collimator, &d.mesh, GLB_TRIANGLE_BUDGET) {
            Ok(p) => (
                [
                    (header::CONTENT_TYPE, "model/gltf-binary".to_string()),
                    (
                        header::HeaderName::from_static("x-soller-preview"),
                        if p.region { "region" } else { "whole" }.to_string(),
                    ),
                    (header::HeaderName::from_static("x-soller-note"), p.note),
                    (
                        header::HeaderName::from_static("x-soller-triangles"),
                        p.triangles.to_string(),
                    ),
                ],
                p.bytes,
            )
                .into_response(),
            Err(e) => error_response(StatusCode::BAD_REQUEST, format!("preview: {e}")),
        }
    })
    .await
}

/// The body of `POST /api/psf`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PsfBody {
    /// The design.
    pub design: serde_json::Value,
    /// Emitter distance with unit [default: the design's first optics.distances].
    pub distance: Option<String>,
    /// Pixels per side [default: 129].
    pub pixels: Option<usize>,
}

/// Pixels per side of the studio's PSF unless the request says otherwise (fast enough to
/// redraw while typing).
pub const PSF_PIXELS: usize = 129;

/// `POST /api/psf`: the PSF ([`crate::design::Design::psf`], cell average, geometric) as an
/// 8-bit PNG in base64 (`png_base64`) and its stats (as `soller psf`'s psf.json).
pub async fn psf(body: Bytes) -> Response {
    blocking(move || {
        let b: PsfBody = match parse_body(&body) {
            Ok(b) => b,
            Err(r) => return r,
        };
        let d = match parse_design(&b.design) {
            Ok(d) => d,
            Err(r) => return r,
        };
        let distance = match &b.distance {
            Some(s) => match crate::units::parse_positive_length("distance", s) {
                Ok(v) => v,
                Err(e) => return library_error(e),
            },
            None => d.optics.distances.first().copied().unwrap_or(30.0),
        };
        let mut o = crate::psf::PsfOptions::new(distance);
        o.pixels = b.pixels.unwrap_or(PSF_PIXELS);
        let psf = match d.psf(&o) {
            Ok(p) => p,
            Err(e) => return library_error(e),
        };
        match psf.png(8) {
            Ok(png) => {
                use base64::Engine;
                let b64 = base64::engine::general_purpose::STANDARD.encode(png);
                json_response(&serde_json::json!({ "stats": psf.stats, "png_base64": b64 }))
            }
            Err(e) => library_error(e),
        }
    })
    .await
}

/// Every other path: 404.
pub async fn not_found() -> Response {
    error_response(StatusCode::NOT_FOUND, "no such resource")
}
