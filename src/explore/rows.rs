//! The result of an exploration as it is serialised: one [`Row`] per computed point, the
//! skipped points, the varied dimensions and the units.
//!
//! # Design
//!
//! Plain records in output units (mm, degrees, nm), serialised unchanged to the `--json`
//! `rows[]` and read by the CSV writer; `evaluate` fills them.

use serde::{Deserialize, Serialize};

use super::WaveCell;

/// The fabrication verdict of one point for one process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FabCell {
    /// Process key, e.g. `polyjet`.
    pub process: String,
    /// All checks pass.
    pub pass: bool,
    /// The check with the smallest margin (e.g. `aspect_wall`).
    pub binding_limit: String,
    /// Its margin (value/limit for minima, limit/value for maxima; ≥ 1 passes).
    pub margin: f64,
}

/// Blur at one distance (Eq. 3), as in `optics --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Blur {
    /// Emitter distance d, mm.
    pub distance_mm: f64,
    /// Base width b = 2·tan(α/2)·d, mm.
    pub diameter_mm: f64,
    /// FWHM ≈ b/2, mm.
    pub fwhm_mm: f64,
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Index in the grid (last varied dimension fastest).
    pub index: usize,
    /// H, mm.
    pub height_mm: f64,
    /// w, mm.
    pub pitch_mm: f64,
    /// g, mm.
    pub wall_mm: f64,
    /// a = w − g, mm.
    pub hole_mm: f64,
    /// Signed bend radius, mm, or none (flat).
    pub bend_radius_mm: Option<f64>,
    /// α by Eq. 1 with curvature, degrees.
    pub alpha_deg: f64,
    /// Flat α₀ = 2·atan(a/H), degrees.
    pub alpha_flat_deg: f64,
    /// Field of view α + |β|, degrees.
    pub fov_deg: f64,
    /// Light gathering L = NA²·f.
    pub light_gathering: f64,
    /// Blur at each of the design's distances.
    pub blur: Vec<Blur>,
    /// The wavelength checked (the varied one, else the design's longest), nm.
    pub wavelength_nm: f64,
    /// a exceeds both diffraction cut-offs at that wavelength.
    pub diffraction_ok: bool,
    /// Wave-optics figures at `wavelength_nm` ([`WaveCell`]); `null` when the design has no
    /// wavelength.
    pub wave: Option<WaveCell>,
    /// Holes placed in the outline (as `soller build` places them).
    pub holes: u64,
    /// Fabrication per process (the design's, or every preset when it names none).
    pub fabrication: Vec<FabCell>,
    /// Passes the design's process (or at least one preset when it names none).
    pub fabricable: bool,
    /// Whether the point collimates, and by which model (`geometric`, `wave`, `fails`,
    /// `unverified`).
    pub collimation: crate::verdict::Collimation,
    /// L times the smallest simulated T(0) where the regime is not geometric; `null` when
    /// unverified.
    pub light_gathering_effective: Option<f64>,
    /// Fabricable and collimating: the evaluation's `passes`.
    pub passes: bool,
    /// Pareto-optimal in (max effective L, min blur at the first distance) among passing
    /// points.
    pub pareto: bool,
}

/// A grid point left out, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Skipped {
    /// Index in the grid.
    pub index: usize,
    /// The varied values, in the order of the ranges (output units).
    pub values: Vec<f64>,
    /// Why no row could be computed.
    pub reason: String,
}

/// A varied dimension as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Varied {
    /// Name.
    pub name: &'static str,
    /// The row column carrying it.
    pub column: &'static str,
    /// Unit of its values.
    pub unit: &'static str,
    /// The values (output units).
    pub values: Vec<f64>,
    /// Logarithmic spacing.
    pub log: bool,
}

/// The result of an exploration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exploration {
    /// The varied dimensions.
    pub varied: Vec<Varied>,
    /// The dimension solved from α at each point, if any.
    pub solved: Option<&'static str>,
    /// The processes checked (the design's, or every preset).
    pub processes: Vec<&'static str>,
    /// The distance the Pareto front uses (the design's first), mm.
    pub pareto_distance_mm: f64,
    /// The computed points.
    pub rows: Vec<Row>,
    /// Points with no row.
    pub skipped: Vec<Skipped>,
    /// Units of the columns.
    pub units: Units,
}

/// Units of the outputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Units {
    /// Lengths.
    pub length: &'static str,
    /// Angles.
    pub angle: &'static str,
    /// Wavelengths.
    pub wavelength: &'static str,
}
