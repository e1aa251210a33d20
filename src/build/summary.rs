//! The typed build summary, serialised to `summary.json` (and `lc_summary.json` for the LC).
//!
//! # Design
//!
//! Every figure the build learns is a field here, with its unit in its name (`_mm`, `_mm3`,
//! `_deg`); the report takes this struct, never the file on disk nor an untyped JSON value.
//! `summary.json` is written through [`to_json_bytes`], which serialises through a
//! `serde_json::Value` so that keys come out sorted: the file's layout does not depend on the
//! order of the fields in the source.

use serde::Serialize;

use crate::fab::FabReport;
use crate::io::step::StepInfo;
use crate::model::Outline;
use crate::optics::OpticsReport;
use crate::validate::MeshReport;

use super::stage::FileEntry;

/// Units of the summary's fields.
#[derive(Debug, Clone, Serialize)]
pub struct Units {
    /// Lengths.
    pub length: &'static str,
    /// Volumes.
    pub volume: &'static str,
    /// Areas.
    pub area: &'static str,
    /// Angles.
    pub angle: &'static str,
}

/// The outline as built: the polygon the mesh uses (and the chord tolerance it was built to).
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum OutlineSummary {
    /// A rectangle.
    Rectangle {
        /// Along x, mm.
        width_mm: f64,
        /// Along y, mm.
        depth_mm: f64,
        /// Vertices of the outline polygon.
        polygon_vertices: usize,
    },
    /// A disc, meshed as a polygon within the chord tolerance.
    Circle {
        /// Diameter, mm.
        diameter_mm: f64,
        /// Vertices of the outline polygon.
        polygon_vertices: usize,
        /// The chord tolerance the polygon meets, mm.
        chord_tolerance_mm: f64,
        /// The chord tolerance asked for, mm.
        chord_tolerance_requested_mm: f64,
    },
}

/// A lattice origin tried while centring the holes, and the holes it fits.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// Lattice origin, mm.
    pub origin_mm: [f64; 2],
    /// Holes placed with that origin.
    pub holes: u64,
}

/// How the holes were placed.
#[derive(Debug, Clone, Serialize)]
pub struct LayoutSummary {
    /// How the hole count was reached, in words.
    pub explanation: String,
    /// Rows of holes.
    pub rows: usize,
    /// The lattice origin kept, mm.
    pub origin_mm: [f64; 2],
    /// Every origin tried.
    pub candidates: Vec<Candidate>,
    /// Holes meshed as annular cells.
    pub interior_cells: u64,
    /// Holes inside the rim triangulation.
    pub rim_holes: u64,
    /// Triangles of the rim on one face (`null` when no mesh was built).
    pub rim_triangles_per_face: Option<u64>,
}

/// The bend of a bent plate.
#[derive(Debug, Clone, Serialize)]
pub struct BendSummary {
    /// Signed bend radius of the LC side, mm.
    pub radius_mm: f64,
    /// Signed curvature κ = 1/r, 1/mm.
    pub curvature_per_mm: f64,
    /// Angle the plate's width subtends, degrees.
    pub angle_deg: f64,
    /// The bend axis, in words.
    pub axis: &'static str,
    /// Slicing planes x = const.
    pub cuts: usize,
    /// The largest gap between consecutive cuts, or between a cut and an end of the plate, mm
    /// (the cuts are placed clear of vertex columns, not uniformly: geometry/bend.rs).
    pub cut_spacing_mm: f64,
    /// The bend tolerance asked for, mm.
    pub tolerance_mm: f64,
    /// The largest gap between a facet and the true cylinder, mm.
    pub max_sagitta_mm: f64,
    /// Volume of the flat plate, mm³.
    pub flat_volume_mm3: f64,
    /// Bound on the faceted mesh's volume error, mm³.
    pub volume_error_bound_mm3: f64,
    /// How the analytic volume is reached, in words.
    pub note: &'static str,
}

/// Everything a collimator build learned, as written to `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Design name.
    pub name: String,
    /// `soller <version>`.
    pub generator: String,
    /// Units of the fields.
    pub units: Units,
    /// Holes placed (= genus).
    pub holes: u64,
    /// Triangles of the mesh (`null` when no mesh was built: GDSII/GWL only).
    pub triangles: Option<u64>,
    /// Vertices of the mesh (`null` when no mesh was built).
    pub vertices: Option<u64>,
    /// Genus measured by the validator (`null` when no mesh was built: GDSII/GWL only).
    pub genus: Option<i64>,
    /// Euler characteristic measured by the validator.
    pub euler_characteristic: Option<i64>,
    /// Volume measured on the mesh, mm³.
    pub volume_mm3: Option<f64>,
    /// Analytic volume, mm³.
    pub analytic_volume_mm3: f64,
    /// |measured − analytic| / analytic.
    pub volume_rel_error: Option<f64>,
    /// Bounding box of the mesh (of the flat plate when no mesh was built), mm.
    pub bbox_mm: [[f64; 3]; 2],
    /// The bend, when bent.
    pub bend: Option<BendSummary>,
    /// The outline as built.
    pub outline: OutlineSummary,
    /// Area of the outline polygon, mm².
    pub outline_area_mm2: f64,
    /// Area of one hole, mm².
    pub hole_area_mm2: f64,
    /// How the holes were placed.
    pub layout: LayoutSummary,
    /// The streaming validator's report (`null` when no mesh was built).
    pub validation: Option<MeshReport>,
    /// Every file written, with size and SHA-256.
    pub files: Vec<FileEntry>,
    /// Every optical figure (as `soller optics --json`).
    pub optics: OpticsReport,
    /// Things the user should know that did not stop the build.
    pub warnings: Vec<String>,
    /// The STEP writer's account of what it wrote, when STEP was written: of
    /// `collimator.step` (the assembly), else of `collimator-solid.step`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<StepInfo>,
    /// The design checked against every fabrication preset.
    pub fabrication: FabReport,
    /// The evaluation's verdicts (fabrication per process, collimation, effective light
    /// gathering): the same as `build --dry-run --json`, `solve --json` and `explore` give.
    pub verdicts: crate::evaluate::Verdicts,
    /// The LC outputs, when the design has an `lc` section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lc: Option<LcSummary>,
    /// The radiation figures, when the design has a `radiation` section (the evaluation's,
    /// as `soller optics --json` prints them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radiation: Option<crate::radiation::RadiationReport>,
    /// The GDSII mask's figures (with `--format gds` or `gwl`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub litho: Option<serde_json::Value>,
    /// The two-photon job's figures (with `--format gwl`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub two_photon: Option<serde_json::Value>,
    /// The camera simulation, when the design has an `lc` section and it was run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraSummary>,
}

/// Wall times of the camera simulation's stages, s.
pub type CameraTimings = crate::camera::Timings;

/// What the camera simulation (`camera/`) learned, as written into `summary.json`'s `camera`.
#[derive(Debug, Clone, Serialize)]
pub struct CameraSummary {
    /// Reconstruction grid, pixels per side.
    pub pixels: usize,
    /// Pixel side on the scene plane, mm.
    pub pixel_mm: f64,
    /// Measurements (rows of T).
    pub measurements: usize,
    /// Fraction of Radon angles θ ∈ [0°, 180°) the film's wedges cover.
    pub radon_coverage: f64,
    /// Scene distances, mm.
    pub distances_mm: Vec<f64>,
    /// Training images n.
    pub training_images: usize,
    /// How the training images are generated.
    pub training_model: String,
    /// The fixed SNR of the measurements, dB (`null`: the photon budget, or noise-free).
    pub snr_db: Option<f64>,
    /// The noise model in words.
    pub noise_model: String,
    /// The learned inverse the run used: `dense` or `structured` (camera.json's
    /// `inverse_method`).
    pub inverse: String,
    /// The exposure sweep (camera.json's `exposure_sweep`).
    pub exposure_sweep: Vec<crate::camera::SweepPoint>,
    /// The crossover light level per distance.
    pub crossover: Vec<crate::camera::Crossover>,
    /// Seed of the training images and the noise.
    pub seed: u64,
    /// Uncalibrated ambient offset, fraction of the mean measurement.
    pub ambient: f64,
    /// One row per test image, distance and optics; PNG paths relative to `camera/camera.json`.
    pub rows: Vec<crate::camera::Row>,
    /// The simulation's assumptions, in words.
    pub assumptions: Vec<String>,
    /// Warnings (low Radon coverage).
    pub warnings: Vec<String>,
    /// Stage timings, only when asked for (`soller camera --timings`): they differ between
    /// runs, and every file of a build is otherwise the same bytes for the same design.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timings: Option<CameraTimings>,
    /// Every camera file written, with size and SHA-256 (paths relative to the output folder).
    pub files: Vec<FileEntry>,
}

/// The counts of the LC film.
#[derive(Debug, Clone, Serialize)]
pub struct LcCounts {
    /// Edges with apertures (4).
    pub edges: u64,
    /// Apertures on all edges.
    pub apertures: usize,
    /// Fibres on all apertures.
    pub fibres: usize,
    /// Measurements (rows of T).
    pub measurements: usize,
    /// Slits cut in the film (its genus).
    pub slits: usize,
    /// Layers of the stack.
    pub layers: usize,
}

/// The LC film's mesh, as checked.
#[derive(Debug, Clone, Serialize)]
pub struct FilmMeshSummary {
    /// Triangles.
    pub triangles: u64,
    /// Vertices.
    pub vertices: u64,
    /// Genus (= slits).
    pub genus: Option<i64>,
    /// Measured volume, mm³.
    pub volume_mm3: f64,
    /// Film area × thickness, mm³.
    pub analytic_volume_mm3: f64,
    /// |measured − analytic| / analytic.
    pub volume_rel_error: f64,
    /// The checks passed, in words.
    pub checks: &'static str,
}

/// The light-transport matrix T.
#[derive(Debug, Clone, Serialize)]
pub struct TransportSummary {
    /// Rows (measurements) × columns (pixels).
    pub shape: [usize; 2],
    /// Nonzero entries.
    pub nnz: usize,
    /// Pixels per side of the image grid.
    pub pixels: usize,
    /// Pixel size, mm.
    pub pixel_size_mm: f64,
    /// Smallest row sum.
    pub row_sum_min: f64,
    /// Largest row sum.
    pub row_sum_max: f64,
}

/// Units of the LC summary's fields.
#[derive(Debug, Clone, Serialize)]
pub struct LcUnits {
    /// Lengths.
    pub length: &'static str,
    /// Areas.
    pub area: &'static str,
    /// Volumes.
    pub volume: &'static str,
    /// Angles.
    pub angle: &'static str,
    /// The attenuation coefficient.
    pub attenuation: &'static str,
}

/// The camera stack's nodes.
#[derive(Debug, Clone, Serialize)]
pub struct AssemblySummary {
    /// Node names, in order.
    pub nodes: Vec<String>,
}

/// Everything the LC outputs learned, as written to `lc_summary.json` and into
/// `summary.json`'s `lc`.
#[derive(Debug, Clone, Serialize)]
pub struct LcSummary {
    /// Design name.
    pub name: String,
    /// `soller <version>`.
    pub generator: String,
    /// What the model is.
    pub model: &'static str,
    /// Units of the fields.
    pub units: LcUnits,
    /// The film in the file format, every key filled in.
    pub lc: crate::design::LcFile,
    /// Aperture pitch, mm.
    pub pitch_mm: f64,
    /// Side of the film, mm.
    pub film_side_mm: f64,
    /// Area of the film less its slits, mm².
    pub film_area_mm2: f64,
    /// Counts.
    pub counts: LcCounts,
    /// The film's mesh.
    pub film_mesh: FilmMeshSummary,
    /// The light-transport matrix.
    pub transport: TransportSummary,
    /// The camera stack.
    pub assembly: AssemblySummary,
    /// Every LC file written, with size and SHA-256.
    pub files: Vec<FileEntry>,
}

/// `value` as pretty JSON with sorted keys and a final newline.
pub fn to_json_bytes<T: Serialize>(value: &T) -> Result<Vec<u8>, serde_json::Error> {
    let v = serde_json::to_value(value)?;
    let mut s = serde_json::to_string_pretty(&v)?;
    s.push('\n');
    Ok(s.into_bytes())
}

/// The outline summary of a plate.
pub fn outline_summary(plate: &crate::geometry::Placement) -> OutlineSummary {
    let spec = &plate.spec;
    let polygon_vertices = plate.outline.vertices().len();
    match spec.outline {
        Outline::Rectangle { width, depth } => OutlineSummary::Rectangle {
            width_mm: width,
            depth_mm: depth,
            polygon_vertices,
        },
        Outline::Circle { diameter } => OutlineSummary::Circle {
            diameter_mm: diameter,
            polygon_vertices,
            chord_tolerance_mm: plate.chord_tolerance,
            chord_tolerance_requested_mm: spec.chord_tolerance,
        },
    }
}
