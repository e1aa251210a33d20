//! The rows and sections of the report context: plain serialisable records of preformatted
//! strings (numbers already carry their unit), in the order the templates show them.

use serde::Serialize;

use crate::build::summary::LcCounts;
use crate::fab::FabReport;

/// A row of the design table.
#[derive(Debug, Clone, Serialize)]
pub struct DesignRow {
    /// Quantity.
    pub quantity: String,
    /// Symbol.
    pub symbol: String,
    /// Value with unit.
    pub value: String,
    /// Given or solved, and other remarks.
    pub note: String,
}

/// A row of the optics table.
#[derive(Debug, Clone, Serialize)]
pub struct OpticsRow {
    /// Quantity.
    pub quantity: String,
    /// Symbol.
    pub symbol: String,
    /// Value.
    pub value: String,
    /// Unit.
    pub unit: String,
    /// Equation number and form.
    pub equation: String,
}

/// A row of the diffraction table.
#[derive(Debug, Clone, Serialize)]
pub struct DiffractionRow {
    /// λ, nm.
    pub wavelength_nm: String,
    /// Hole a, µm.
    pub hole_um: String,
    /// Paper's cut-off 3.68λ/(2π), µm.
    pub paper_cutoff_um: String,
    /// Lowest-mode cut-off of the hole shape, µm.
    pub mode_cutoff_um: String,
    /// a / max(cut-offs).
    pub margin: String,
    /// PASS or FAIL.
    pub verdict: &'static str,
    /// True when passing.
    pub pass: bool,
}

/// A row of the PSF table.
#[derive(Debug, Clone, Serialize)]
pub struct PsfRow {
    /// Distance.
    pub distance: String,
    /// Eq. 3 b.
    pub eq3_b: String,
    /// Measured support along x (cell average).
    pub support: String,
    /// Pixel size.
    pub pixel: String,
    /// Transmitted fraction per axis, measured.
    pub fraction: String,
    /// Eq. 5 f.
    pub eq5_f: String,
    /// Light gathered vs an open plane.
    pub vs_open_plane: String,
    /// Light gathered vs an open support square.
    pub vs_open_support: String,
}

/// A figure.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Element id (`fig-…`).
    pub id: String,
    /// Figure number.
    pub number: usize,
    /// Title.
    pub title: String,
    /// Caption.
    pub caption: String,
    /// The SVG element.
    pub svg: String,
    /// File name under `figures/`.
    pub file: String,
}

/// A row of the fabrication table.
#[derive(Debug, Clone, Serialize)]
pub struct FabRow {
    /// Process title.
    pub process: String,
    /// True for the design's own process.
    pub selected: bool,
    /// PASS or FAIL.
    pub verdict: &'static str,
    /// True when passing.
    pub pass: bool,
    /// The binding check's field.
    pub binding: String,
    /// Summary sentence.
    pub summary: String,
    /// Check lines.
    pub checks: Vec<FabCheckRow>,
    /// Notes.
    pub notes: Vec<String>,
}

/// One fabrication check.
#[derive(Debug, Clone, Serialize)]
pub struct FabCheckRow {
    /// What.
    pub what: String,
    /// Value.
    pub value: String,
    /// Limit.
    pub limit: String,
    /// Source of the limit.
    pub source: String,
    /// PASS or FAIL.
    pub verdict: &'static str,
    /// True when passing.
    pub pass: bool,
    /// True for the binding check.
    pub binding: bool,
}

/// Mesh and file statistics from a build summary.
#[derive(Debug, Clone, Serialize)]
pub struct MeshStats {
    /// Rows: (quantity, value).
    pub rows: Vec<(String, String)>,
    /// Validation rows: (check, value).
    pub validation: Vec<(String, String)>,
    /// The layout explanation.
    pub layout: String,
    /// Files.
    pub files: Vec<FileRow>,
}

/// A built file.
#[derive(Debug, Clone, Serialize)]
pub struct FileRow {
    /// Path relative to the output folder.
    pub path: String,
    /// Size in bytes.
    pub bytes: String,
    /// SHA-256.
    pub sha256: String,
    /// Format.
    pub format: String,
    /// Unit.
    pub unit: String,
}

/// Everything a report template can show.
#[derive(Debug, Clone, Serialize)]
pub struct ReportContext {
    /// Design name.
    pub name: String,
    /// `soller x.y.z`.
    pub generator: String,
    /// One-line description of the collimator.
    pub headline: String,
    /// Design table.
    pub design_rows: Vec<DesignRow>,
    /// Optics table.
    pub optics_rows: Vec<OpticsRow>,
    /// Diffraction table.
    pub diffraction_rows: Vec<DiffractionRow>,
    /// True when every wavelength passes.
    pub diffraction_pass: bool,
    /// The evaluation's verdict in one sentence (the same `soller build` prints).
    pub verdict: String,
    /// The evaluation's `passes`.
    pub verdict_pass: bool,
    /// True when the wave model finds the design geometric at every wavelength.
    pub wave_geometric: bool,
    /// The wave-optics verdicts: one warning per non-geometric row, or one sentence saying
    /// the wave model agrees with Eq. 1–6.
    pub wave_verdicts: Vec<String>,
    /// PSF table (cell average at each distance).
    pub psf_rows: Vec<PsfRow>,
    /// Fabrication table.
    pub fab_rows: Vec<FabRow>,
    /// Processes that can make the design.
    pub fab_feasible: String,
    /// Fabrication notes that apply to every process (said once).
    pub fab_notes: Vec<String>,
    /// The raw fabrication report.
    pub fab: FabReport,
    /// Figures.
    pub figures: Vec<Figure>,
    /// Mesh statistics, when a build summary was given.
    pub mesh: Option<MeshStats>,
    /// The radiation section (gamma, X-ray or neutron figures), when the design has one.
    pub radiation: Option<RadiationSection>,
    /// The LC section (layout drawing, Radon sampling), when the design has an LC and its
    /// files are in the output folder.
    pub lc: Option<LcSection>,
    /// The Camera section, when the build ran the camera simulation (set by
    /// [`crate::report::render_files_with_camera`]).
    pub camera: Option<crate::report::camera::CameraSection>,
    /// Assumptions and approximations.
    pub assumptions: Vec<String>,
    /// The resolved design file, pretty JSON.
    pub design_json: String,
}

/// The LC section: the Radon sampling plot, inlined so the report stays self-contained,
/// with the film's counts (the cut layout is the figure `fig-lc-cut`).
#[derive(Debug, Clone, Serialize)]
pub struct LcSection {
    /// The Radon sampling plot as an inline `<figure>` element.
    pub svg: String,
    /// The film's counts.
    pub counts: LcCounts,
    /// The LC files, by name.
    pub files: Vec<&'static str>,
}

/// One row of the radiation table, formatted.
#[derive(Debug, Clone, Serialize)]
pub struct RadiationRow {
    /// The quantity.
    pub quantity: String,
    /// The value.
    pub value: String,
    /// The unit.
    pub unit: &'static str,
    /// The formula or source.
    pub source: String,
}

/// The radiation section: the rows `soller optics --design F` prints, and the notes.
#[derive(Debug, Clone, Serialize)]
pub struct RadiationSection {
    /// `gamma`, `xray-soller` or `neutron`.
    pub kind: &'static str,
    /// The table.
    pub rows: Vec<RadiationRow>,
    /// The PSF, geometric against penetrating (per emitted photon and mm², 3 significant
    /// digits), at the first distance.
    pub psf: Vec<[String; 3]>,
    /// Where the figures stop holding.
    pub notes: Vec<String>,
}

impl RadiationSection {
    /// The section of the evaluation's radiation figures.
    pub fn of(r: &crate::radiation::RadiationReport) -> RadiationSection {
        let sig = |x: f64| crate::units::format_sig(x, 3);
        RadiationSection {
            kind: r.kind.key(),
            rows: crate::radiation::table::rows(r)
                .into_iter()
                .map(|row| RadiationRow {
                    quantity: row.quantity,
                    value: row.value,
                    unit: row.unit,
                    source: row.source,
                })
                .collect(),
            psf: r
                .penetration
                .traced
                .psf
                .iter()
                .step_by(4)
                .map(|b| {
                    [
                        sig(b.radius_mm),
                        sig(b.geometric_per_mm2),
                        sig(b.penetrating_per_mm2),
                    ]
                })
                .collect(),
            notes: r.notes.clone(),
        }
    }
}
