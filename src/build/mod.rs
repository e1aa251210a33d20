//! `soller build`, the only orchestrator: from a design to validated files on disk.
//!
//! # Pipeline
//!
//! 1. Evaluate the design ([`crate::evaluate::evaluate`]): the figures and verdicts, the
//!    placement, the mesh's exact counts (only when a mesh format is asked), the plan of every
//!    file and every refusal, exactly as `--dry-run` does.
//! 2. Stream the mesh once per requested format and once into the bounded-memory
//!    [`StreamValidator`], the passes running in parallel threads (the plate is shared
//!    read-only; generating it again costs far less than encoding or writing it).
//! 3. Check the validator's report against the design (genus = holes, volume = analytic to
//!    1e-9 relative).
//! 4. Stage `design.json`, the LC outputs ([`lc`]), the attachments (the design report, which
//!    takes the typed [`Summary`] and the LC figures in memory) and `summary.json`, which
//!    lists every other file with its size and SHA-256.
//! 5. Commit the [`Stage`]: every file is renamed into place only now, so a failed or
//!    interrupted build leaves the previous outputs untouched.
//!
//! Nothing written depends on time or on the machine, so the same design gives byte-identical
//! files.
//!
//! # Modules
//!
//! * [`stage`]: the one atomic staging transaction every file goes through;
//! * [`summary`]: the typed `summary.json`;
//! * [`format`](mod@format): the mesh formats `--format` names;
//! * [`preflight`] (the evaluation's plan): counts and sizes before anything is written, and
//!   the output limit;
//! * [`lc`]: the LC film's outputs;
//! * [`litho`]: the GDSII mask and the two-photon job (no mesh needed);
//! * [`assembly`]: the camera stack `assembly.glb`;
//! * [`camera`]: the camera simulation's outputs `camera/` ([`build_with_camera`]);
//! * `meshes` (private): the parallel streaming of the plate into the mesh writers and the
//!   validator;
//! * `plate_summary` (private): the typed [`Summary`] of a built plate and the build's
//!   warnings.
//!
//! [`StreamValidator`]: crate::validate::StreamValidator

pub mod assembly;
pub mod camera;
pub mod lc;
pub mod litho;
mod meshes;
mod plate_summary;
pub mod progress;
pub mod stage;
pub mod summary;

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::design::{Design, DesignError, LcDesign};
use crate::geometry::GeometryError;
use crate::io::step::StepError;
use crate::lc::LcError;
use crate::mesh::MeshError;
use crate::model::InputError;
use crate::optics::OpticsError;
use crate::psf::PsfError;
use crate::validate::{Expect, MeshReport, ValidationError};

/// The output formats live with the evaluation, which plans them.
pub use crate::evaluate::format;
/// The plan of a build (counts and sizes before writing) lives with the evaluation.
pub use crate::evaluate::plan as preflight;
pub use crate::evaluate::{DEFAULT_FORMATS, EvaluateError, Format, Request};
pub use lc::{LC_PIXELS, LcFigures, LcOutputs};
pub use stage::{FileEntry, Kind, Stage, StageError};
pub use summary::{LcSummary, Summary};

use meshes::write_meshes;
use plate_summary::summary_of;
pub use progress::Progress;

/// Relative tolerance of the build-time volume check.
pub const VOLUME_REL_TOL: f64 = 1e-9;

/// Errors of a build: each lower layer's error, kept whole.
#[derive(Debug, Error)]
pub enum BuildError {
    /// A value is out of range (a flag, or a limit of a format).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The design is invalid.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The optics of the design are undefined.
    #[error(transparent)]
    Optics(#[from] OpticsError),
    /// The plate cannot be meshed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Writing a mesh failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A mesh failed one of the named invariant checks (a bug in soller).
    #[error("mesh validation failed: {0}")]
    Validation(#[from] ValidationError),
    /// Staging or committing a file failed.
    #[error(transparent)]
    Stage(#[from] StageError),
    /// Writing a CAD file failed.
    #[error(transparent)]
    Cad(#[from] StepError),
    /// An LC output could not be produced.
    #[error(transparent)]
    Lc(#[from] LcError),
    /// A PSF could not be produced.
    #[error(transparent)]
    Psf(#[from] PsfError),
    /// The camera simulation failed.
    #[error(transparent)]
    Camera(#[from] crate::camera::CameraError),
    /// A JSON output could not be serialised.
    #[error("{what}: {source}")]
    Json {
        /// The file.
        what: &'static str,
        /// serde's error.
        #[source]
        source: serde_json::Error,
    },
    /// The evaluation refused the design (the same refusal `--dry-run` gives).
    #[error(transparent)]
    Evaluate(#[from] EvaluateError),
    /// An attachment (the design report) failed; its own error, boxed because the report
    /// sits above the build.
    #[error(transparent)]
    Attachment(Box<dyn std::error::Error + Send + Sync>),
}

/// What to build and where.
#[derive(Debug, Clone)]
pub struct BuildOptions {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Mesh formats to write.
    pub formats: Vec<Format>,
    /// Show a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
    /// Refuse the build, before writing, when its files would exceed this many bytes
    /// (`None`: no limit, `--allow-large`).
    pub limit_bytes: Option<u64>,
}

/// What an attachment is given: the design, the build's summary so far (every mesh file and
/// `design.json` listed) and the LC figures in memory.
pub struct AttachInput<'a> {
    /// The design.
    pub design: &'a Design,
    /// The summary, before the attachment's own files are listed.
    pub summary: &'a Summary,
    /// The LC's drawings and counts, when the design has an `lc` section.
    pub lc: Option<&'a LcFigures>,
    /// The camera simulation's outputs, when it ran.
    pub camera: Option<&'a camera::CameraOutputs>,
}

/// A file an attachment adds to the build.
#[derive(Debug, Clone)]
pub struct Attached {
    /// Path relative to the output folder (may contain folders, e.g. `figures/a.svg`).
    pub path: String,
    /// The content.
    pub bytes: Vec<u8>,
    /// Format and unit, for the summary.
    pub kind: Kind,
}

/// Files rendered from a finished build (the design report), staged and listed with the
/// rest. Defined here and implemented above (by the report), so that the build stays the
/// only orchestrator without depending on what it attaches.
pub trait Attachment {
    /// The files to add.
    fn render(
        &self,
        input: &AttachInput<'_>,
    ) -> Result<Vec<Attached>, Box<dyn std::error::Error + Send + Sync>>;
}

/// The result of a build.
#[derive(Debug, Clone)]
pub struct BuildOutcome {
    /// The streaming validator's report (`None` when only GDSII/GWL were written: no mesh is
    /// built then).
    pub report: Option<MeshReport>,
    /// The summary as written to `summary.json`.
    pub summary: Summary,
    /// The output folder.
    pub out_dir: PathBuf,
}

/// `v` as pretty JSON with sorted keys and a final newline; `what` names it in the error.
pub fn json_bytes<T: serde::Serialize>(what: &'static str, v: &T) -> Result<Vec<u8>, BuildError> {
    summary::to_json_bytes(v).map_err(|source| BuildError::Json { what, source })
}

/// Builds every output of `design` into `opts.out_dir`, with `attachment`'s files (the
/// report) when given; nothing is renamed into place unless everything succeeded. Does not
/// run the camera simulation (see [`build_with_camera`]).
pub fn build(
    design: &Design,
    opts: &BuildOptions,
    attachment: Option<&dyn Attachment>,
) -> Result<BuildOutcome, BuildError> {
    build_with(
        design,
        opts,
        attachment,
        None,
        &Progress::new(opts.progress),
    )
}

/// [`build`], and with `camera_opts` given and an `lc` section in the design, the camera
/// simulation too (`camera/`, `summary.json`'s `camera`, the report's Camera section), as
/// `soller build` does unless `--no-camera`.
pub fn build_with_camera(
    design: &Design,
    opts: &BuildOptions,
    attachment: Option<&dyn Attachment>,
    camera_opts: Option<&crate::camera::CameraOptions>,
) -> Result<BuildOutcome, BuildError> {
    build_with(
        design,
        opts,
        attachment,
        camera_opts,
        &Progress::new(opts.progress),
    )
}

/// The whole build: [`build_with_camera`] with the progress display given (see
/// [`progress`]: one line per stage).
pub fn build_with(
    design: &Design,
    opts: &BuildOptions,
    attachment: Option<&dyn Attachment>,
    camera_opts: Option<&crate::camera::CameraOptions>,
    progress: &Progress,
) -> Result<BuildOutcome, BuildError> {
    let camera_opts = camera_opts.filter(|_| design.lc.is_some());
    let ev = crate::evaluate::evaluate(design, &opts.request(attachment.is_some(), camera_opts))?;
    let optics = ev.figures.optics.clone();
    let mesh_formats: Vec<Format> = opts
        .formats
        .iter()
        .copied()
        .filter(|f| f.is_mesh())
        .collect();
    let mut stage = Stage::new(&opts.out_dir)?;

    let mut files = Vec::new();
    let mut step = None;
    let mut sliver_warnings: Vec<String> = Vec::new();
    // GDSII and GWL instance the lattice: without a mesh format, no mesh is built.
    let report = match (&ev.plate, mesh_formats.is_empty()) {
        (None, _) | (_, true) => None,
        (Some(plate), false) => {
            let (report, meshes) = write_meshes(plate, &stage, &mesh_formats, progress)?;
            let expect = Expect {
                genus: Some(plate.holes() as i64),
                volume_mm3: Some(plate.analytic_volume()),
                volume_rel_tol: VOLUME_REL_TOL
                    + plate.volume_error_bound() / plate.analytic_volume(),
                // Edges under 1e-3 of the wall are slivers (geometry/bend.rs keeps bent plates clear).
                min_edge_mm: Some(1e-3 * plate.spec().wall),
            };
            report.verify(&expect)?;
            sliver_warnings = report
                .warnings(&expect)
                .iter()
                .map(ToString::to_string)
                .collect();
            for (format, (file, written)) in mesh_formats.iter().zip(meshes) {
                // `step` sorts before `step-solid`: the summary describes collimator.step.
                if step.is_none() {
                    step = written.step;
                }
                files.push(stage.add(format.file_name(), file, written.digest, format.kind())?);
            }
            Some(report)
        }
    };
    let litho_written = if opts.formats.iter().any(|f| f.is_litho()) {
        let _line = progress.stage("writing the lithography files (GDSII, GWL)");
        let w = litho::write(&ev.litho, design, &ev.placement.outline, &mut stage)?;
        files.extend(w.files.iter().cloned());
        Some(w)
    } else {
        None
    };
    for (path, bytes, kind) in crate::evaluate::exports::files(
        design,
        &ev.placement,
        ev.figures.radiation.as_ref(),
        &opts.formats,
    )? {
        files.push(stage.write_bytes(&path, kind, &bytes)?);
    }
    let resolved = design.resolved_json().map_err(|source| BuildError::Json {
        what: "design.json",
        source,
    })?;
    files.push(stage.write_bytes(
        "design.json",
        Kind {
            format: "soller design (JSON)",
            unit: "quantities carry units",
        },
        &json_bytes("design.json", &resolved)?,
    )?);

    let mut warnings = ev.figures.warnings.clone();
    warnings.extend(sliver_warnings);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let lc = match &design.lc {
        Some(_) => Some({
            let _line = progress.stage("LC film: light transport, cut, figures");
            lc::stage_lc(&mut stage, &LcDesign::from_design(design)?, LC_PIXELS)?
        }),
        None => None,
    };
    let cam = match (&design.lc, camera_opts) {
        (Some(film), Some(o)) => Some(camera::stage_camera(&mut stage, design, film, o, progress)?),
        _ => None,
    };
    let mut summary = summary_of(design, &ev, report.as_ref(), files, optics);
    if let Some(w) = litho_written {
        summary.litho = Some(w.litho);
        summary.two_photon = (!w.two_photon.is_null()).then_some(w.two_photon);
    }
    summary.warnings = warnings;
    summary.step = step;
    summary.lc = lc.as_ref().map(|o| o.summary.clone());
    if let Some(c) = &cam {
        let cw = c.summary.warnings.iter().map(|w| format!("camera: {w}"));
        summary.warnings.extend(cw);
        summary.camera = Some(c.summary.clone());
    }

    if let Some(a) = attachment {
        let _line = progress.stage("report");
        let attached = a
            .render(&AttachInput {
                design,
                summary: &summary,
                lc: lc.as_ref().map(|o| &o.figures),
                camera: cam.as_ref(),
            })
            .map_err(BuildError::Attachment)?;
        for f in attached {
            let entry = stage.write_bytes(&f.path, f.kind, &f.bytes)?;
            summary.files.push(entry);
        }
    }
    stage.write_bytes(
        "summary.json",
        Kind {
            format: "JSON",
            unit: "as named in each key",
        },
        &json_bytes("summary.json", &summary)?,
    )?;
    let _line = progress.stage("moving the files into place");
    stage.commit()?;
    Ok(BuildOutcome {
        report,
        summary,
        out_dir: opts.out_dir.clone(),
    })
}

/// What [`build`] would write, without writing anything (`soller build --dry-run`): the same
/// evaluation, so it refuses exactly what the build refuses.
pub fn plan(
    design: &Design,
    opts: &BuildOptions,
    report: bool,
) -> Result<preflight::Plan, BuildError> {
    plan_with_camera(design, opts, report, None)
}

/// [`plan`] with the camera files of [`build_with_camera`] (when `camera_opts` is given and the
/// design has an `lc` section).
pub fn plan_with_camera(
    design: &Design,
    opts: &BuildOptions,
    report: bool,
    camera_opts: Option<&crate::camera::CameraOptions>,
) -> Result<preflight::Plan, BuildError> {
    Ok(crate::evaluate::evaluate(design, &opts.request(report, camera_opts))?.plan)
}

impl BuildOptions {
    /// The evaluation's request for these options.
    pub fn request(&self, report: bool, camera: Option<&crate::camera::CameraOptions>) -> Request {
        Request {
            formats: self.formats.clone(),
            report,
            camera: camera.cloned(),
            limit_bytes: self.limit_bytes,
        }
    }
}

/// Stages the LC outputs of `d` and `lc_summary.json` into `out_dir` and commits them
/// (`soller lc`).
pub fn build_lc(d: &LcDesign, out_dir: &Path, pixels: usize) -> Result<LcOutputs, BuildError> {
    let mut stage = Stage::new(out_dir)?;
    let out = lc::stage_lc(&mut stage, d, pixels)?;
    stage.write_bytes(
        "lc_summary.json",
        Kind {
            format: "JSON",
            unit: "as named in each key",
        },
        &json_bytes("lc_summary.json", &out.summary)?,
    )?;
    stage.commit()?;
    Ok(out)
}

/// Stages files given in memory (`(relative path, bytes, kind)`) into `out_dir` and commits
/// them together; returns their entries. For the commands that write a few files (`psf`,
/// `report`).
pub fn write_files(
    out_dir: &Path,
    files: &[(String, Vec<u8>, Kind)],
) -> Result<Vec<FileEntry>, StageError> {
    let mut stage = Stage::new(out_dir)?;
    for (path, bytes, kind) in files {
        stage.write_bytes(path, *kind, bytes)?;
    }
    stage.commit()
}
