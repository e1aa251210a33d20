//! The studio's jobs: a build, a camera simulation or an exploration, each run as the
//! `soller` command itself in a child process.
//!
//! # Design
//!
//! A job is the command the user would type (`soller build DESIGN --out DIR`, `soller camera
//! …`, `soller explore … --vary …`), so it writes through the build's one atomic stage and
//! refuses exactly what the command refuses. The design is written (atomically) next to the
//! job's folder `OUT/job-N/` as `OUT/job-N.design.json`; the server chooses every path, no
//! client string reaches one. Options become flags in the `--flag=value` form, so a value can
//! never be read as another flag.
//!
//! Progress: the child runs with [`crate::build::progress::LINES_ENV`] set and prints one
//! `progress: <stage>` line on stderr per stage; each becomes an event. Cancelling sends the
//! child SIGTERM: its interrupt handler removes its `.part` files and it exits 143; nothing
//! was renamed into place. At most [`MAX_RUNNING`] jobs run at once; more get 429.
//!
//! A finished job's manifest is the list of the files in its folder; `/files/{name}` serves
//! only a name in that list (exact match), so every other name, `..` included, is a 404.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::body::Bytes;
use axum::extract::{Path as UrlPath, State};
use axum::http::{StatusCode, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use tokio::io::AsyncBufReadExt;
use tokio::sync::watch;

use super::AppState;
use super::api::{error_response, json_response, library_error, parse_body, parse_design};
use crate::build::progress::{LINE_PREFIX, LINES_ENV};

/// Most jobs running at once; one more gets 429 with `Retry-After`.
pub const MAX_RUNNING: usize = 2;

/// Seconds a refused client is told to wait (`Retry-After`).
pub const RETRY_AFTER_S: u32 = 5;

/// How long a cancel waits for the child to exit.
const CANCEL_WAIT: Duration = Duration::from_secs(10);

/// What a job runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JobKind {
    /// `soller build` (without the camera simulation).
    Build,
    /// `soller camera` (the design needs an `lc` section).
    Camera,
    /// `soller explore`.
    Explore,
}

/// The options of a job; which apply depends on its kind (others are refused).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobOptions {
    /// build: `--format` (e.g. `"stl,glb"`) [default: the command's].
    pub formats: Option<String>,
    /// build: write the design report [default: true].
    pub report: Option<bool>,
    /// explore: the `--vary` ranges (one to three), e.g. `"height=3 mm:9 mm:7"`.
    pub vary: Option<Vec<String>>,
    /// explore: `--solve`.
    pub solve: Option<String>,
    /// camera: `--train`.
    pub train: Option<u32>,
    /// camera: `--pixels`.
    pub pixels: Option<u32>,
}

/// The body of `POST /api/jobs`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobBody {
    /// What to run.
    pub kind: JobKind,
    /// The design, as in a design file.
    pub design: serde_json::Value,
    /// The options.
    #[serde(default)]
    pub options: JobOptions,
}

/// Where a job is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    /// The child process runs.
    Running,
    /// It exited 0; its files are listed.
    Done,
    /// It exited with an error (`error` says which).
    Failed,
    /// It was cancelled (DELETE, or the server stopped).
    Cancelled,
}

/// A job's status, as `GET /api/jobs/{id}` and every event give it.
#[derive(Debug, Clone, Serialize)]
pub struct JobStatus {
    /// The job's id.
    pub id: String,
    /// What it runs.
    pub kind: JobKind,
    /// Where it is.
    pub state: JobState,
    /// The stages announced so far, in order.
    pub stages: Vec<String>,
    /// The command's error line, when it failed.
    pub error: Option<String>,
    /// The files it wrote (relative to its folder), once done: its manifest.
    pub files: Vec<String>,
}

/// One job.
#[derive(Debug)]
struct Job {
    dir: PathBuf,
    status: watch::Sender<JobStatus>,
    pid: Option<u32>,
    cancelled: AtomicBool,
}

/// The job table.
#[derive(Debug)]
pub struct Jobs {
    root: PathBuf,
    next: AtomicU64,
    active: AtomicUsize,
    table: Mutex<HashMap<u64, Arc<Job>>>,
}

/// One of the [`MAX_RUNNING`] slots, held from the request until the job's command has
/// exited (or the request failed before starting it).
struct Slot(Arc<AppState>);

impl Slot {
    /// Takes a slot, or `None` when every slot is taken.
    fn take(state: &Arc<AppState>) -> Option<Slot> {
        let a = &state.jobs.active;
        a.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
            (n < MAX_RUNNING).then_some(n + 1)
        })
        .ok()?;
        Some(Slot(state.clone()))
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.jobs.active.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Jobs {
    /// An empty table whose jobs write under `root`.
    pub fn new(root: PathBuf) -> Jobs {
        Jobs {
            root,
            next: AtomicU64::new(1),
            active: AtomicUsize::new(0),
            table: Mutex::new(HashMap::new()),
        }
    }

    fn get(&self, id: &str) -> Option<Arc<Job>> {
        let n: u64 = id.parse().ok()?;
        self.table.lock().ok()?.get(&n).cloned()
    }
}

/// The command-line arguments of a job (after the binary), every value in `--flag=value`
/// form; refuses options that do not apply to the kind.
pub fn job_args(
    kind: JobKind,
    o: &JobOptions,
    design: &Path,
    out: &Path,
) -> Result<Vec<String>, crate::model::InputError> {
    let not_for = |field: &str, given: bool| -> Result<(), crate::model::InputError> {
        if given {
            return Err(crate::model::InputError::new(
                format!("options.{field}"),
                "given",
                format!("does not apply to a {kind:?} job").to_lowercase(),
            ));
        }
        Ok(())
    };
    let (cmd, mut args) = match kind {
        JobKind::Build => ("build", vec!["--quiet".to_string(), "--no-camera".into()]),
        JobKind::Camera => ("camera", Vec::new()),
        JobKind::Explore => ("explore", Vec::new()),
    };
    if kind != JobKind::Build {
        not_for("formats", o.formats.is_some())?;
        not_for("report", o.report.is_some())?;
    }
    if kind != JobKind::Explore {
        not_for("vary", o.vary.is_some())?;
        not_for("solve", o.solve.is_some())?;
    }
    if kind != JobKind::Camera {
        not_for("train", o.train.is_some())?;
        not_for("pixels", o.pixels.is_some())?;
    }
    if let Some(f) = &o.formats {
        args.push(format!("--format={f}"));
    }
    if o.report == Some(false) {
        args.push("--no-report".into());
    }
    if kind == JobKind::Explore {
        let vary = o.vary.as_deref().unwrap_or_default();
        if vary.is_empty() || vary.len() > 3 {
            return Err(crate::model::InputError::new(
                "options.vary",
                format!("{} ranges", vary.len()),
                "an explore job needs one to three ranges, e.g. \"height=3 mm:9 mm:7\"",
            ));
        }
        args.extend(vary.iter().map(|v| format!("--vary={v}")));
    }
    if let Some(s) = &o.solve {
        args.push(format!("--solve={s}"));
    }
    if let Some(n) = o.train {
        args.push(format!("--train={n}"));
    }
    if let Some(n) = o.pixels {
        args.push(format!("--pixels={n}"));
    }
    let mut all = vec![cmd.to_string(), design.display().to_string()];
    all.push(format!("--out={}", out.display()));
    all.extend(args);
    Ok(all)
}

/// The files under `dir`, relative, `/`-separated, sorted; temporary (dot) files left out.
pub fn manifest(dir: &Path) -> Vec<String> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            let p = e.path();
            if p.is_dir() {
                walk(base, &p, out);
            } else if let Ok(rel) = p.strip_prefix(base) {
                let parts: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.push(parts.join("/"));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn too_many() -> Response {
    let mut r = error_response(
        StatusCode::TOO_MANY_REQUESTS,
        format!("jobs: {MAX_RUNNING} are running already; retry in {RETRY_AFTER_S} s"),
    );
    if let Ok(v) = header::HeaderValue::from_str(&RETRY_AFTER_S.to_string()) {
        r.headers_mut().insert(header::RETRY_AFTER, v);
    }
    r
}

/// `POST /api/jobs`: starts a job, answers `{"id": "N"}` (201).
pub async fn create(State(state): State<Arc<AppState>>, body: Bytes) -> Response {
    let b: JobBody = match parse_body(&body) {
        Ok(b) => b,
        Err(r) => return r,
    };
    let design = match parse_design(&b.design) {
        Ok(d) => d,
        Err(r) => return r,
    };
    let jobs = &state.jobs;
    if let Err(e) = crate::build::stage::create_dir(&jobs.root) {
        return library_error(e);
    }
    if b.kind == JobKind::Build {
        // The build's own refusals (formats, limits), before anything runs: a 400 now.
        let formats = match &b.options.formats {
            Some(f) => match crate::evaluate::Format::parse_list(f) {
                Ok(f) => f,
                Err(e) => return library_error(e),
            },
            None => match crate::evaluate::Format::parse_list(crate::evaluate::DEFAULT_FORMATS) {
                Ok(f) => f,
                Err(e) => return library_error(e),
            },
        };
        let request = crate::evaluate::Request {
            formats,
            report: b.options.report != Some(false),
            camera: None,
            limit_bytes: Some(crate::evaluate::plan::output_limit(&jobs.root)),
        };
        let check = tokio::task::spawn_blocking(move || {
            crate::evaluate::evaluate(&design, &request).map(|_| ())
        })
        .await;
        match check {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return library_error(e),
            Err(e) => {
                return error_response(StatusCode::INTERNAL_SERVER_ERROR, format!("worker: {e}"));
            }
        }
    }
    let Some(slot) = Slot::take(&state) else {
        return too_many();
    };
    let n = jobs.next.fetch_add(1, Ordering::SeqCst);
    let dir = jobs.root.join(format!("job-{n}"));
    let input = jobs.root.join(format!("job-{n}.design.json"));
    let args = match job_args(b.kind, &b.options, &input, &dir) {
        Ok(a) => a,
        Err(e) => return library_error(e),
    };
    let text = match serde_json::to_vec_pretty(&b.design) {
        Ok(t) => t,
        Err(e) => return error_response(StatusCode::BAD_REQUEST, format!("design: {e}")),
    };
    if let Err(e) = crate::build::stage::write_atomic(&input, &text) {
        return library_error(e);
    }
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => return error_response(StatusCode::INTERNAL_SERVER_ERROR, format!("soller: {e}")),
    };
    let mut child = match tokio::process::Command::new(exe)
        .args(&args)
        .env(LINES_ENV, "1")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => return error_response(StatusCode::INTERNAL_SERVER_ERROR, format!("soller: {e}")),
    };
    let pid = child.id();
    let guard = pid.map(crate::build::stage::ChildGuard::new);
    let (tx, _) = watch::channel(JobStatus {
        id: n.to_string(),
        kind: b.kind,
        state: JobState::Running,
        stages: Vec::new(),
        error: None,
        files: Vec::new(),
    });
    let job = Arc::new(Job {
        dir,
        status: tx,
        pid,
        cancelled: AtomicBool::new(false),
    });
    {
        let Ok(mut t) = jobs.table.lock() else {
            return error_response(StatusCode::INTERNAL_SERVER_ERROR, "job table poisoned");
        };
        t.insert(n, job.clone());
    }
    let stderr = child.stderr.take();
    tokio::spawn(async move {
        let mut last_error = None;
        if let Some(err) = stderr {
            let mut lines = tokio::io::BufReader::new(err).lines();
            while let Ok(Some(line)) = lines.next_line().await {
                if let Some(stage) = line.strip_prefix(LINE_PREFIX) {
                    let stage = stage.to_string();
                    job.status.send_modify(|s| s.stages.push(stage));
                } else if let Some(e) = line.strip_prefix("error: ") {
                    last_error = Some(e.to_string());
                }
            }
        }
        let exit = child.wait().await;
        drop(guard);
        drop(slot);
        let (state, error) = match exit {
            _ if job.cancelled.load(Ordering::SeqCst) => (JobState::Cancelled, None),
            Ok(s) if s.success() => (JobState::Done, None),
            Ok(s) => (
                JobState::Failed,
                Some(last_error.unwrap_or_else(|| format!("the command exited with {s}"))),
            ),
            Err(e) => (
                JobState::Failed,
                Some(format!("waiting for the command: {e}")),
            ),
        };
        let files = if state == JobState::Done {
            manifest(&job.dir)
        } else {
            Vec::new()
        };
        job.status.send_modify(|s| {
            s.state = state;
            s.error = error;
            s.files = files;
        });
    });
    (
        StatusCode::CREATED,
        axum::Json(serde_json::json!({ "id": n.to_string() })),
    )
        .into_response()
}

fn no_job(id: &str) -> Response {
    error_response(
        StatusCode::NOT_FOUND,
        format!("job {:?}: no such job", crate::units::one_line(id)),
    )
}

/// `GET /api/jobs/{id}`: the job's [`JobStatus`].
pub async fn status(State(state): State<Arc<AppState>>, UrlPath(id): UrlPath<String>) -> Response {
    match state.jobs.get(&id) {
        Some(j) => json_response(&*j.status.borrow()),
        None => no_job(&id),
    }
}

/// `GET /api/jobs/{id}/events`: server-sent events, one `status` event (the [`JobStatus`])
/// per change, then one `end` event when the job has finished.
pub async fn events(State(state): State<Arc<AppState>>, UrlPath(id): UrlPath<String>) -> Response {
    let Some(job) = state.jobs.get(&id) else {
        return no_job(&id);
    };
    let rx = job.status.subscribe();
    // (receiver, first, ended): the current status first, then every change.
    let stream =
        futures_util::stream::unfold((rx, true, false), |(mut rx, first, ended)| async move {
            if ended {
                return None;
            }
            if !first && rx.changed().await.is_err() {
                return None;
            }
            let s = rx.borrow_and_update().clone();
            let done = s.state != JobState::Running;
            let data = serde_json::to_string(&s).unwrap_or_default();
            let event = Event::default()
                .event(if done { "end" } else { "status" })
                .data(data);
            Some((Ok::<_, std::convert::Infallible>(event), (rx, false, done)))
        });
    Sse::new(stream)
        .keep_alive(KeepAlive::default())
        .into_response()
}

/// `DELETE /api/jobs/{id}`: cancels a running job (SIGTERM to its command, which removes its
/// temporary files) and answers its status once the command has exited.
pub async fn cancel(State(state): State<Arc<AppState>>, UrlPath(id): UrlPath<String>) -> Response {
    let Some(job) = state.jobs.get(&id) else {
        return no_job(&id);
    };
    let mut rx = job.status.subscribe();
    if rx.borrow().state == JobState::Running {
        job.cancelled.store(true, Ordering::SeqCst);
        if let Some(pid) = job.pid.and_then(|p| libc::pid_t::try_from(p).ok()) {
            // SAFETY: SIGTERM to our own child, still running (not yet waited for).
            unsafe {
                libc::kill(pid, libc::SIGTERM);
            }
        }
        let ended = rx.wait_for(|s| s.state != JobState::Running);
        if tokio::time::timeout(CANCEL_WAIT, ended).await.is_err() {
            return error_response(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("job {id}: the command did not stop within {CANCEL_WAIT:?}"),
            );
        }
    }
    json_response(&*job.status.borrow())
}

/// The media type of a job file, by extension.
fn content_type(name: &str) -> &'static str {
    match name.rsplit('.').next().unwrap_or("") {
        "json" => "application/json",
        "html" => "text/html; charset=utf-8",
        "md" | "csv" | "gwl" | "txt" => "text/plain; charset=utf-8",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "glb" => "model/gltf-binary",
        "stl" => "model/stl",
        "3mf" => "model/3mf",
        _ => "application/octet-stream",
    }
}

/// `GET /api/jobs/{id}/files/{name}`: a file of a finished job, only when `name` is exactly
/// one of its manifest's names.
pub async fn file(
    State(state): State<Arc<AppState>>,
    UrlPath((id, name)): UrlPath<(String, String)>,
) -> Response {
    let Some(job) = state.jobs.get(&id) else {
        return no_job(&id);
    };
    // The path joined is the manifest's own string, never the request's.
    let listed = job
        .status
        .borrow()
        .files
        .iter()
        .find(|f| **f == name)
        .cloned();
    let Some(rel) = listed else {
        return error_response(
            StatusCode::NOT_FOUND,
            format!(
                "job {id}: no file {:?} in its manifest",
                crate::units::one_line(&name)
            ),
        );
    };
    let path = job.dir.join(&rel);
    match tokio::task::spawn_blocking(move || std::fs::read(path))
        .await
        .unwrap_or_else(|e| Err(std::io::Error::other(e)))
    {
        Ok(bytes) => {
            let base = rel.rsplit('/').next().unwrap_or(&rel).to_string();
            (
                [
                    (header::CONTENT_TYPE, content_type(&rel).to_string()),
                    (
                        header::CONTENT_DISPOSITION,
                        format!("attachment; filename=\"{base}\""),
                    ),
                ],
                bytes,
            )
                .into_response()
        }
        Err(e) => error_response(StatusCode::NOT_FOUND, format!("{rel}: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_become_single_flag_values() {
        let o = JobOptions {
            formats: Some("--allow-large".into()),
            ..JobOptions::default()
        };
        let a = job_args(JobKind::Build, &o, Path::new("d.json"), Path::new("o")).unwrap();
        assert!(a.contains(&"--format=--allow-large".to_string()));
        assert!(!a.contains(&"--allow-large".to_string()));
    }

    #[test]
    fn options_of_another_kind_are_refused() {
        let o = JobOptions {
            vary: Some(vec!["height=1 mm:2 mm:3".into()]),
            ..JobOptions::default()
        };
        let e = job_args(JobKind::Build, &o, Path::new("d"), Path::new("o")).unwrap_err();
        assert_eq!(e.field, "options.vary");
        let e = job_args(
            JobKind::Explore,
            &JobOptions::default(),
            Path::new("d"),
            Path::new("o"),
        )
        .unwrap_err();
        assert_eq!(e.field, "options.vary");
    }

    #[test]
    fn the_manifest_lists_files_not_temporaries() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("figures")).unwrap();
        std::fs::write(d.path().join("figures/a.svg"), "x").unwrap();
        std::fs::write(d.path().join("b.stl"), "x").unwrap();
        std::fs::write(d.path().join(".soller-1-x.part"), "x").unwrap();
        assert_eq!(manifest(d.path()), vec!["b.stl", "figures/a.svg"]);
    }
}
