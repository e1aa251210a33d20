//! The checks every request to the studio passes before its handler runs, in this order:
//!
//! 1. `Host` must be the bound address or `localhost` with the bound port, else 421: a page
//!    on another site that rebinds its DNS name to 127.0.0.1 sends its own name.
//! 2. With a token (`--token`), every `/api/` request must carry `Authorization: Bearer
//!    TOKEN`, else 401. The page and its assets are public (the page reads the token from
//!    its URL's `#token=` fragment).
//! 3. A POST or DELETE whose `Origin` is set and is not ours is refused with 403 (a form or
//!    script on another site).
//! 4. A POST must say `Content-Type: application/json`, else 415 (which also keeps plain
//!    HTML forms, which cannot send it, out).
//!
//! The body limit (413) is axum's [`axum::extract::DefaultBodyLimit`], set by the router. No
//! request string ever becomes a file path: assets are a fixed table, job files are looked
//! up by exact name in the job's own manifest (see [`super::jobs`]).

use std::net::SocketAddr;
use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{HeaderMap, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::api::error_response;

/// `host:port` as it appears in a URL (IPv6 in brackets).
pub fn authority(addr: SocketAddr) -> String {
    match addr {
        SocketAddr::V4(a) => format!("{}:{}", a.ip(), a.port()),
        SocketAddr::V6(a) => format!("[{}]:{}", a.ip(), a.port()),
    }
}

/// The allowed `Host` values and origins of one server, and its token.
#[derive(Debug, Clone)]
pub struct Guard {
    hosts: Vec<String>,
    token: Option<String>,
}

impl Guard {
    /// The guard of a server bound to `addr`, requiring `token` when given.
    pub fn new(addr: SocketAddr, token: Option<String>) -> Guard {
        let port = addr.port();
        let mut hosts = vec![authority(addr), format!("localhost:{port}")];
        if addr.ip().is_unspecified() || addr.ip().is_loopback() {
            hosts.push(format!("127.0.0.1:{port}"));
            hosts.push(format!("[::1]:{port}"));
        }
        hosts.sort();
        hosts.dedup();
        Guard { hosts, token }
    }

    /// Whether `host` (a `Host` header) names this server.
    pub fn host_ok(&self, host: &str) -> bool {
        let host = host.trim().to_ascii_lowercase();
        self.hosts.contains(&host)
    }

    /// Whether `origin` (an `Origin` header) is this server's.
    pub fn origin_ok(&self, origin: &str) -> bool {
        let origin = origin.trim().to_ascii_lowercase();
        origin
            .strip_prefix("http://")
            .is_some_and(|rest| self.hosts.iter().any(|h| h == rest))
    }

    /// Whether the headers carry the token (always true without one). Compared in constant
    /// time over the token's length.
    pub fn token_ok(&self, headers: &HeaderMap) -> bool {
        let Some(token) = &self.token else {
            return true;
        };
        let given = headers
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer "))
            .unwrap_or("");
        given.len() == token.len()
            && given
                .bytes()
                .zip(token.bytes())
                .fold(0u8, |acc, (a, b)| acc | (a ^ b))
                == 0
    }

    /// The refusal of a request with these parts, or `None` when it may pass.
    pub fn refuse(&self, method: &Method, path: &str, headers: &HeaderMap) -> Option<Response> {
        let text = |name| headers.get(name).and_then(|v| v.to_str().ok());
        let host = text(header::HOST).unwrap_or("");
        if !self.host_ok(host) {
            return Some(error_response(
                StatusCode::MISDIRECTED_REQUEST,
                format!(
                    "Host: {:?} is not this server (expected one of {})",
                    crate::units::one_line(host),
                    self.hosts.join(", ")
                ),
            ));
        }
        if path.starts_with("/api/") && !self.token_ok(headers) {
            return Some(error_response(
                StatusCode::UNAUTHORIZED,
                "Authorization: missing or wrong bearer token (this server was started with --token)",
            ));
        }
        let writes = *method == Method::POST || *method == Method::DELETE;
        if writes
            && let Some(origin) = text(header::ORIGIN)
            && !self.origin_ok(origin)
        {
            return Some(error_response(
                StatusCode::FORBIDDEN,
                format!(
                    "Origin: {:?} is not this server; cross-origin requests are refused",
                    crate::units::one_line(origin)
                ),
            ));
        }
        if *method == Method::POST {
            let json = text(header::CONTENT_TYPE).is_some_and(|c| {
                c.split(';')
                    .next()
                    .is_some_and(|m| m.trim().eq_ignore_ascii_case("application/json"))
            });
            if !json {
                return Some(error_response(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    "Content-Type: must be application/json",
                ));
            }
        }
        None
    }
}

/// The middleware running [`Guard::refuse`] on every request.
pub async fn check(State(state): State<Arc<AppState>>, req: Request, next: Next) -> Response {
    if let Some(r) = state
        .guard
        .refuse(req.method(), req.uri().path(), req.headers())
    {
        return r;
    }
    next.run(req).await.into_response()
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn headers(pairs: &[(header::HeaderName, &str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.insert(k.clone(), HeaderValue::from_str(v).unwrap());
        }
        h
    }

    fn guard(token: Option<&str>) -> Guard {
        Guard::new("127.0.0.1:4000".parse().unwrap(), token.map(String::from))
    }

    #[test]
    fn host_must_name_this_server() {
        let g = guard(None);
        assert!(g.host_ok("127.0.0.1:4000") && g.host_ok("localhost:4000"));
        assert!(!g.host_ok("evil.example:4000") && !g.host_ok("localhost:4001"));
        assert!(!g.host_ok(""));
    }

    #[test]
    fn origin_must_be_ours() {
        let g = guard(None);
        assert!(g.origin_ok("http://localhost:4000"));
        assert!(!g.origin_ok("http://evil.example") && !g.origin_ok("null"));
        let ok = headers(&[
            (header::HOST, "localhost:4000"),
            (header::CONTENT_TYPE, "application/json"),
        ]);
        assert!(g.refuse(&Method::POST, "/api/evaluate", &ok).is_none());
        let mut bad = ok.clone();
        bad.insert(
            header::ORIGIN,
            HeaderValue::from_static("http://evil.example"),
        );
        let r = g.refuse(&Method::POST, "/api/evaluate", &bad).unwrap();
        assert_eq!(r.status(), StatusCode::FORBIDDEN);
    }

    #[test]
    fn token_is_checked_exactly() {
        let g = guard(Some("s3cret"));
        let h = |v: &str| headers(&[(header::AUTHORIZATION, v)]);
        assert!(g.token_ok(&h("Bearer s3cret")));
        assert!(!g.token_ok(&h("Bearer s3cre")) && !g.token_ok(&h("Bearer s3cretX")));
        assert!(!g.token_ok(&HeaderMap::new()));
        assert!(guard(None).token_ok(&HeaderMap::new()));
    }
}
