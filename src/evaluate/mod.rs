//! One evaluation per design: every figure, every verdict and the output plan, computed once
//! and read by every command and front end.
//!
//! # Design
//!
//! Users trust a CAD tool only if its verdicts agree everywhere, so no command derives a
//! verdict of its own. This layer sits between the design file ([`crate::design`]) and the
//! orchestrator ([`crate::build`]) and is pure: it writes nothing.
//!
//! * [`figures`] gives a design's [`Figures`]: the optics (Eq. 1–6, the wave regime and the
//!   wave figures per wavelength, [`crate::optics::OpticsReport`]), the [`Assessment`] (every
//!   fabrication check of every process with its binding limit and margin, whether the design
//!   collimates, the effective light gathering; [`crate::verdict`]) and every warning. `soller
//!   optics --design`, the report, `explore`'s points and `solve`'s candidates read it.
//! * [`evaluate`] adds the output plan of a [`Request`] (the files with their exact or
//!   estimated sizes and the counts, [`plan`]) and runs **every** check the build runs before
//!   it writes: the geometry (a hole must fit, the lattice must be layable), the formats'
//!   limits (STL's u32 triangles, glTF's u32 vertex ids, GDSII's i32 nanometres), the
//!   lithography plans (write field, block, overlap, the process's minimum feature), the camera
//!   options and the output limit. `soller build` and `soller build --dry-run` both call it,
//!   so they refuse alike, with the same message and exit code.
//! * The mesh is built only when a mesh format is asked: a GDSII or GWL build places the
//!   lattice ([`Placement`]) and never numbers a vertex, so mesh limits cannot refuse it.
//!
//! # Files
//!
//! * [`crate::verdict`] (a pure layer below, so that `explore` can judge its points too): the
//!   one pass/fail ([`assess`], [`Assessment`], [`Collimation`]), re-exported here.
//! * `format`: the output formats `--format` names ([`Format`], [`Kind`]).
//! * `plan`: the files and sizes before writing, the format and output limits.
//! * `litho`: the GDSII and two-photon plans ([`litho::LithoPlan`]).
//! * `camera`: the camera options' check and its planned files.
//! * `radiation`: the radiation inverse design (`solve --penetration`, `--resolution`).
//! * `exports`: the simulation exports' files (GATE, NeXus, McStas), planned exactly.

pub mod camera;
pub mod exports;
pub mod format;
pub mod litho;
pub mod plan;
pub mod radiation;

use serde::Serialize;
use thiserror::Error;

use crate::camera::{CameraError, CameraOptions};
use crate::design::{Design, DesignError};
use crate::geometry::{GeometryError, Placement, Plate, PlateSpec};
use crate::model::InputError;
use crate::optics::{OpticsError, OpticsReport};
use crate::radiation::{Geometry, RadiationError, RadiationReport, Settings, TraceSettings};

pub use crate::verdict::{
    Assessment, Collimation, MIN_WAVE_TRANSMISSION, ProcessVerdict, Verdicts, WaveSample, assess,
    collimation,
};
pub use format::{DEFAULT_FORMATS, Format, Kind};
pub use plan::{Plan, PlannedFile};

/// Errors of an evaluation: the reasons a design cannot be built, each lower layer's error
/// kept whole (exit code 2 for input, as the build's).
#[derive(Debug, Error)]
pub enum EvaluateError {
    /// A value is out of range (a flag, or a limit of a format).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The design is invalid.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The optics of the design are undefined.
    #[error(transparent)]
    Optics(#[from] OpticsError),
    /// The plate cannot be laid out or meshed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The camera options cannot be planned.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// The radiation figures are undefined (refused when the design was read; a bug here).
    #[error("radiation: {0}")]
    Radiation(#[from] RadiationError),
    /// A planner failed where it cannot fail on valid input (a bug in soller).
    #[error("planning {what}: {message}")]
    Planner {
        /// The output planned.
        what: &'static str,
        /// What went wrong.
        message: String,
    },
}

/// What a build is asked to write.
#[derive(Debug, Clone)]
pub struct Request {
    /// The formats (`--format`).
    pub formats: Vec<Format>,
    /// Whether the design report is written.
    pub report: bool,
    /// The camera simulation, when it runs (and the design has an `lc` section).
    pub camera: Option<CameraOptions>,
    /// Refuse a build larger than this many bytes (`None`: `--allow-large`).
    pub limit_bytes: Option<u64>,
}

/// Every figure and verdict of a design, without the output plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    /// The design's name.
    pub name: String,
    /// Every optical figure, with the wave rows (`soller optics --design F --json`).
    pub optics: OpticsReport,
    /// The verdicts: fabrication per process, collimation, effective light gathering.
    pub assessment: Assessment,
    /// The gamma, X-ray or neutron figures, when the design has a `radiation` section
    /// (`soller optics --design F --json` prints them as its `radiation` block).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radiation: Option<RadiationReport>,
    /// Everything the user should know that does not stop a build.
    pub warnings: Vec<String>,
}

/// One design's evaluation for one [`Request`]: its [`Figures`] and the plan of what the
/// build writes, every check passed.
pub struct Evaluation {
    /// The figures and verdicts.
    pub figures: Figures,
    /// The files, their sizes and the counts.
    pub plan: Plan,
    /// The placed lattice.
    pub placement: Placement,
    /// The mesh, when a mesh format is asked.
    pub plate: Option<Plate>,
    /// The GDSII and two-photon plans.
    pub litho: litho::LithoPlan,
}

impl std::fmt::Debug for Evaluation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evaluation")
            .field("figures", &self.figures)
            .field("plan", &self.plan)
            .field("holes", &self.placement.layout.holes)
            .field("mesh", &self.plate.as_ref().map(Plate::header))
            .finish_non_exhaustive()
    }
}

/// The design's wave samples (one per wavelength and direction).
pub fn wave_samples(optics: &OpticsReport) -> Vec<WaveSample> {
    optics.wave.iter().map(WaveSample::of_row).collect()
}

/// The warning for a bend past a half cylinder, when the design has one.
fn bend_warning(design: &Design) -> Option<String> {
    let c = &design.collimator;
    let r = c.bend_radius?;
    let deg = (c.outline.bend_width() / r).abs().to_degrees();
    (deg > 180.0).then(|| {
        format!(
            "collimator.bend_radius = {} mm folds the plate by {deg:.1}°, more than 180°: \
             the part wraps past a half cylinder and a printer cannot support it \
             without internal supports",
            r
        )
    })
}

/// Every figure and verdict of `design` (no plan, no geometry): what `optics`, the report,
/// the studio and the Python API show.
pub fn figures(design: &Design) -> Result<Figures, EvaluateError> {
    let optics = design.optics_report()?;
    let mut assessment = assess(
        &design.collimator,
        design.process.as_ref(),
        &design.two_photon.unwrap_or_default(),
        optics.light_gathering,
        &wave_samples(&optics),
    );
    assessment.fabrication = assessment.fabrication.with_wave(&optics);
    let mut warnings: Vec<String> = bend_warning(design).into_iter().collect();
    warnings.extend(assessment.fabrication.wave_warnings.iter().cloned());
    let radiation = design
        .radiation
        .as_ref()
        .map(|r| {
            radiation(
                r,
                &crate::design::resolve::radiation::geometry(&design.collimator),
            )
        })
        .transpose()?;
    if let Some(r) = &radiation {
        warnings.extend(
            r.notes
                .iter()
                .filter(|n| n.contains("exceeds the 5 % criterion") || n.contains("assumption"))
                .cloned(),
        );
    }
    Ok(Figures {
        name: design.name.clone(),
        optics,
        assessment,
        radiation,
        warnings,
    })
}

impl Figures {
    /// The figures as `soller optics --design F --json` prints them: the optics report, with
    /// the `radiation` block when the design has a radiation section.
    pub fn optics_json(&self) -> Result<serde_json::Value, serde_json::Error> {
        optics_json(&self.optics, self.radiation.as_ref())
    }
}

/// `soller optics --json`'s object: the optics report, with the `radiation` block when there
/// is one. The one place that shape is made (the CLI, with its flag overrides, and
/// [`Figures::optics_json`] both call it).
pub fn optics_json(
    optics: &OpticsReport,
    radiation: Option<&RadiationReport>,
) -> Result<serde_json::Value, serde_json::Error> {
    let mut v = serde_json::to_value(optics)?;
    if let Some(rad) = radiation {
        v["radiation"] = serde_json::to_value(rad)?;
    }
    Ok(v)
}

/// What an evaluation states, as `soller build --dry-run --json` prints it: the plan
/// (summary.json's keys, without digests), the verdicts and the warnings, as the build's
/// summary.json carries them. The Python package's `Design.evaluate()["plan"]` is this.
#[derive(Debug, Clone, Serialize)]
pub struct Statement<'a> {
    /// The plan.
    #[serde(flatten)]
    pub plan: &'a Plan,
    /// The one verdict.
    pub verdicts: Verdicts,
    /// The warnings.
    pub warnings: &'a [String],
}

impl Evaluation {
    /// The evaluation as `build --dry-run --json` prints it.
    pub fn statement(&self) -> Statement<'_> {
        Statement {
            plan: &self.plan,
            verdicts: self.figures.assessment.verdicts(),
            warnings: &self.figures.warnings,
        }
    }
}

/// The radiation figures of the collimator `g` under `settings`: the one computation that
/// `optics`, the report and the build read (the penetration traced with the default
/// quadrature, [`TraceSettings::default`]).
pub fn radiation(settings: &Settings, g: &Geometry) -> Result<RadiationReport, RadiationError> {
    crate::radiation::report(settings, g, &TraceSettings::default())
}

/// Evaluates `design` for `request`: the figures, then the plan, and every check a build
/// runs before writing. An `Err` is exactly what `soller build` would refuse with.
pub fn evaluate(design: &Design, request: &Request) -> Result<Evaluation, EvaluateError> {
    let ev = prepare(design, request)?;
    ev.check(request)?;
    Ok(ev)
}

/// The first half of [`evaluate`]: the figures, the placement, the mesh counts, the plan and
/// the lithography plans, refusing what cannot be planned at all (no hole fits, a lattice too
/// large to lay out, a write field smaller than one period) but not yet the plan's limits.
/// `build --dry-run` prints this plan and then runs [`Evaluation::check`], so a refused
/// build's dry run still shows its sizes, and exits as the build does.
pub fn prepare(design: &Design, request: &Request) -> Result<Evaluation, EvaluateError> {
    let figures = figures(design)?;
    let spec = PlateSpec::new(&design.collimator, &design.mesh);
    let placement = Placement::new(spec)?;
    let mesh = request.formats.iter().any(|f| f.is_mesh());
    let plate = if mesh {
        Some(Plate::from_placement(placement.clone())?)
    } else {
        None
    };
    let camera = request.camera.as_ref().filter(|_| design.lc.is_some());
    let mut plan = plan::plan(
        design,
        &placement,
        plate.as_ref(),
        &request.formats,
        request.report,
    )?;
    if let Some(o) = camera {
        camera::plan(&mut plan, design, o)?;
    }
    exports::plan(
        &mut plan,
        design,
        &placement,
        figures.radiation.as_ref(),
        &request.formats,
    )?;
    let litho = litho::plan(
        design,
        &placement.layout,
        &placement.outline,
        request.formats.contains(&Format::Gds),
        request.formats.contains(&Format::Gwl),
    )?;
    Ok(Evaluation {
        figures,
        plan,
        placement,
        plate,
        litho,
    })
}

impl Evaluation {
    /// The plan's refusals: a file its format cannot hold, a total over the request's output
    /// limit. [`evaluate`] runs them; so does `build --dry-run` after printing the plan.
    pub fn check(&self, request: &Request) -> Result<(), EvaluateError> {
        plan::check_formats(&self.plan)?;
        if let Some(limit) = request.limit_bytes {
            plan::check_limit(&self.plan, limit)?;
        }
        Ok(())
    }
}
