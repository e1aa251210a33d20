//! The figures of a simulated PSF, as `psf.json` carries them.
//!
//! # Design
//!
//! Plain serialisable records: [`PsfStats`] holds the measured support and transmitted
//! fractions next to the closed forms they are checked against (Eq. 3–6), the light gathered,
//! the angular response used and the notes; [`PsfUnits`] names the units. `simulate` fills
//! them; nothing here computes.

use serde::Serialize;

/// Figures of a simulated PSF (lengths mm; irradiance in W/mm² for a 1 W/sr emitter).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsfStats {
    /// The design's name.
    pub design: String,
    /// `single emitter` or `cell average`.
    pub mode: String,
    /// Emitter positions per axis averaged (1 for a single emitter, 0 for the exact cell
    /// average, which samples none).
    pub phases_per_axis: usize,
    /// How the image was computed: `exact: …` (the hole's autocorrelation), `sampled: N × N
    /// emitter phases …`, or `single emitter: …`.
    pub method: String,
    /// Emitter distance from the LC, mm.
    pub distance_mm: f64,
    /// Offset of the foot point from a hole centre, mm.
    pub offset_mm: [f64; 2],
    /// Image size, pixels per side.
    pub pixels: usize,
    /// Pixel size, mm.
    pub pixel_mm: f64,
    /// Image width, mm.
    pub window_mm: f64,
    /// Collimation angle α used for Eq. 3 (with curvature when bent), degrees.
    pub alpha_deg: f64,
    /// Measured width of the lit region along x, mm (pixel count × pixel size).
    pub support_x_mm: f64,
    /// Measured width of the lit region along y, mm.
    pub support_y_mm: f64,
    /// Eq. 3: b = 2·tan(α/2)·d, mm.
    pub eq3_blur_diameter_mm: f64,
    /// (support_x − b) / pixel.
    pub support_error_pixels: f64,
    /// Transmitted fraction along x: lit length (unweighted) over b (Eq. 4).
    pub transmitted_fraction_x: f64,
    /// Transmitted fraction along y.
    pub transmitted_fraction_y: f64,
    /// Lit area (unweighted) over b² (2D analogue of Eq. 4).
    pub transmitted_fraction_2d: f64,
    /// Eq. 5: f = (w − g)/(2w).
    pub eq5_transmission_1d: f64,
    /// How the per-axis fractions were measured.
    pub fraction_method: String,
    /// Power reaching the LC through the collimator, W (1 W/sr emitter).
    pub gathered_w: f64,
    /// Gathered power over 2π W, the power an open flat LC plane receives from the emitter.
    pub light_gathered_vs_open_plane: f64,
    /// Gathered power over the power an open square of side b under the emitter receives.
    pub light_gathered_vs_open_support: f64,
    /// Eq. 6: L = (NA·f)², a figure of merit.
    pub eq6_light_gathering: f64,
    /// Peak irradiance, W/mm² (the PNG's white).
    pub peak_irradiance_w_per_mm2: f64,
    /// True when the lit region touches the image border (enlarge the window).
    pub clipped: bool,
    /// `geometric` (exact ray visibility), `wave` (the wave angular response; see
    /// `approximation`) or `geometric-fallback` (not geometric, but the wave table was too
    /// costly: ray visibility, the notes say why).
    pub angular_response: &'static str,
    /// The approximation of the wave PSF, stated; absent for the geometric one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub approximation: Option<String>,
    /// The wave acceptance mapped to the distance, 2·d·tan(FWHM/2), mm (the FWHM of the
    /// visibility profile); absent for the geometric PSF.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wave_fwhm_at_distance_mm: Option<f64>,
    /// A bent plate's field-dependent PSF (geometric response): the apex, the field's edge
    /// and the blur map across the film, with why they differ from Eq. 3; absent when flat.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<super::field::FieldPsf>,
    /// Remarks.
    pub notes: Vec<String>,
    /// Units of the fields.
    pub units: PsfUnits,
}

/// The units of [`PsfStats`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsfUnits {
    /// "mm".
    pub length: &'static str,
    /// "W/mm² for a 1 W/sr isotropic emitter".
    pub irradiance: &'static str,
    /// "deg".
    pub angle: &'static str,
}
