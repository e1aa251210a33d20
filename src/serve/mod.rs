//! `soller serve`: the design studio, a local web page where a design is edited, seen and
//! built live.
//!
//! # Design
//!
//! A front end, like [`crate::cli`]: it parses a request, calls the library and renders the
//! answer; it holds no figure and no verdict of its own. `/api/evaluate` serialises
//! [`crate::evaluate::figures`] (the optics object is the one `soller optics --design F
//! --json` prints, the verdicts the ones `summary.json` carries), `/api/preview` is
//! [`crate::report::preview::preview_glb`], `/api/psf` is [`crate::design::Design::psf`].
//! Jobs (build, camera, explore) run the `soller` binary itself as a child process
//! ([`jobs`]), so that a job is exactly the command the user would run, its files go through
//! the build's one atomic stage, and cancelling it is the command's own SIGTERM handling
//! (which removes its `.part` files).
//!
//! * [`security`]: the checks every request passes (Host, token, Origin, Content-Type, body
//!   size), so that a page on another site cannot drive the server (docs/studio.md);
//! * [`assets`]: the page, its script and style, and the vendored three.js, embedded in the
//!   binary (nothing is fetched from the network);
//! * [`api`]: the JSON handlers;
//! * [`jobs`]: the job table, the child processes, their progress events and files.
//!
//! The server runs on a tokio runtime; CPU-bound library calls run on its blocking pool.
//! SIGINT and SIGTERM go through the build's interrupt handler
//! ([`crate::build::stage::install_interrupt_handler`]), which stops the running jobs'
//! child processes first and waits for them to remove their temporary files.

pub mod api;
pub mod assets;
pub mod jobs;
pub mod security;

use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::routing::{get, post};
use thiserror::Error;

/// The port `soller serve` listens on unless `--port` says otherwise.
pub const DEFAULT_PORT: u16 = 8717;

/// Largest request body, bytes (1 MiB); a larger one is refused with 413.
pub const MAX_BODY: usize = 1 << 20;

/// Errors of the server itself (not of a request: those are HTTP answers).
#[derive(Debug, Error)]
pub enum ServeError {
    /// A flag is out of range (a non-loopback host without a token, a bad host).
    #[error(transparent)]
    Input(#[from] crate::model::InputError),
    /// The design given on the command line is invalid.
    #[error(transparent)]
    Design(#[from] crate::design::DesignError),
    /// Binding, accepting or the runtime failed.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// How the server is started.
#[derive(Debug, Clone)]
pub struct Config {
    /// The design the page opens with (its JSON text); the embedded example otherwise.
    pub design: Option<String>,
    /// The address to bind (127.0.0.1 unless `--host`).
    pub host: IpAddr,
    /// The port (0: any free one).
    pub port: u16,
    /// Where jobs write their outputs, one folder per job.
    pub out_dir: PathBuf,
    /// The bearer token the API requires (mandatory for a non-loopback host).
    pub token: Option<String>,
}

/// What every handler shares.
#[derive(Debug)]
pub struct AppState {
    /// The design the page opens with (JSON text).
    pub design: String,
    /// The checks of [`security`], with the bound address.
    pub guard: security::Guard,
    /// The job table.
    pub jobs: jobs::Jobs,
}

/// The design the page opens with when none is given: `examples/prototype.json`.
pub const DEFAULT_DESIGN: &str = include_str!("../../examples/prototype.json");

/// The router of the studio over `state`.
pub fn router(state: Arc<AppState>) -> Router {
    Router::new()
        .route("/", get(assets::index))
        .route("/assets/{*name}", get(assets::asset))
        .route("/api/health", get(api::health))
        .route("/api/design", get(api::design))
        .route("/api/schema", get(api::schema))
        .route("/api/evaluate", post(api::evaluate))
        .route("/api/preview", post(api::preview))
        .route("/api/psf", post(api::psf))
        .route("/api/jobs", post(jobs::create))
        .route("/api/jobs/{id}", get(jobs::status).delete(jobs::cancel))
        .route("/api/jobs/{id}/events", get(jobs::events))
        .route("/api/jobs/{id}/files/{*name}", get(jobs::file))
        .fallback(api::not_found)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            security::check,
        ))
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .with_state(state)
}

/// Binds, prints `serving http://HOST:PORT/` as the first line on stdout, and serves until
/// the process is interrupted. `on_bound` is called with the URL once listening (`--open`).
pub fn run(config: Config, on_bound: impl FnOnce(&str)) -> Result<(), ServeError> {
    if !config.host.is_loopback() && config.token.is_none() {
        return Err(crate::model::InputError::new(
            "--host",
            config.host.to_string(),
            "is not a loopback address: give --token to require it as a bearer token",
        )
        .into());
    }
    if let Some(d) = &config.design {
        crate::design::parse_str(d)?;
    }
    let io = |what: &str| {
        let what = what.to_string();
        move |source| ServeError::Io { what, source }
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(io("starting the runtime"))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(SocketAddr::new(config.host, config.port))
            .await
            .map_err(io(&format!("binding {}:{}", config.host, config.port)))?;
        let addr = listener
            .local_addr()
            .map_err(io("reading the bound address"))?;
        let url = format!("http://{}/", security::authority(addr));
        let state = Arc::new(AppState {
            design: config.design.unwrap_or_else(|| DEFAULT_DESIGN.to_string()),
            guard: security::Guard::new(addr, config.token),
            jobs: jobs::Jobs::new(config.out_dir),
        });
        {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            // The first line is the contract with scripts and tests; flush it at once.
            let _ = writeln!(out, "serving {url}");
            let _ = out.flush();
        }
        on_bound(&url);
        axum::serve(listener, router(state))
            .await
            .map_err(io("serving"))
    })
}
