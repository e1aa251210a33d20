//! The report's figures, each an inline SVG: light gathering against α (the paper's Fig. 8),
//! α against curvature (Fig. 9), blur against distance, simulated PSFs (Fig. 7) and a
//! dimensioned cross-section of three cells; and, for a design with an LC film, its cut at
//! page scale.
//!
//! Each figure is a function of the design (or of the simulated PSF panels) returning the SVG
//! text, drawn with the house chart of `report::svg`, so the report embeds it as is.
//!
//! # Files
//!
//! * `optics`: the analytic charts (Fig. 8 light gathering, Fig. 9 α against curvature, blur
//!   against distance);
//! * `psf`: the PSF simulation of the report's distances and the Fig. 7 panels;
//! * `section`: the dimensioned cross-section of three cells;
//! * `lc`: the LC film's cut, whole and one corner enlarged, with mm axes;
//! * `radiation`: the traced PSF of a radiation collimator, geometric against penetrating.

mod lc;
mod optics;
mod psf;
mod radiation;
mod section;

pub use lc::lc_cut;
pub use optics::{FIG9_ANGLES_DEG, alpha_curvature, blur, light_gathering};
pub use psf::{PsfPanel, psf_field_chart, psf_figure, simulate_panels};
pub use radiation::radiation_psf;
pub use section::cross_section;

/// Pixels per side of the PSF images in the report (odd: a pixel sits on the foot point).
pub const REPORT_PSF_PIXELS: usize = 101;
/// Samples of the PSF line profiles in the report.
pub const REPORT_PROFILE_SAMPLES: usize = 401;
