//! Point-spread-function simulation by exact visibility through the hole lattice.
//!
//! # Model
//!
//! A point emitter of unit intensity (1 W/sr, isotropic) sits at distance d above the LC,
//! measured along the LC's normal from its *foot point*. For every landing point P on the LC
//! (a pixel centre) the ray from the emitter to P either passes the collimator or hits a
//! wall. It passes when it stays inside one hole over the whole height H. Holes are convex
//! prisms, so it is enough to test the ray's two end points (on the LC side and on the scene
//! side) against the *same* hole; for the square lattice the test is separable (x and y
//! independently). No sampling of rays, no randomness: each pixel is one exact test.
//!
//! A passing ray deposits the irradiance cos θ / R² (θ the angle of incidence on the LC, R
//! the distance), which on a flat LC is cos³θ / d².
//!
//! Bent designs: the plate is bent about the y axis; the LC side lies at radius r (signed:
//! positive convex, negative concave), the scene side at r + H, and the walls are radial. A point at
//! arc length u along x, y = v and height z above the LC is at
//! `(x, y, z) = ((r + z)·sin(u/r), v, (r + z)·cos(u/r) − r)`; the lattice is laid out in
//! (u, v) on the LC side. The square lattice's walls are then planes (radial planes and
//! planes y = const), the holes are convex, and the two-end-point test stays exact. A
//! hexagonal lattice's slanted walls become slightly twisted surfaces when bent; for it the
//! ray is also tested at six interior points (an approximation, documented in the stats).
//!
//! The lattice is unbounded: the plate's outline and border are ignored, so the PSF is the
//! collimator's, not the part's.
//!
//! # Two PSFs
//!
//! * **Single emitter** ([`Mode::Single`]): the emitter's foot point above a hole centre
//!   (plus an optional offset). The pattern shows the lattice; its support is up to a pitch
//!   narrower than Eq. 3's b, depending on where the last hole falls.
//! * **Cell average** ([`Mode::CellAverage`]): the average over emitter positions spread
//!   evenly over one lattice period. This is the shift-invariant PSF of the imaging model
//!   (the Toeplitz matrix of the paper's Eq. 7); its support is exactly b = 2·tan(α/2)·d
//!   (flat) and its transmitted fraction is exactly Eq. 5 at every distance.
//!
//!   **Exact by default on flat plates** (`exact`): averaged over the period, the fraction of
//!   rays that pass at lateral offset x is the hole's autocorrelation |A ∩ (A + x·H/d)| over
//!   the cell area, computed by convex polygon clipping (the square's is the closed form
//!   (a − |sx|)₊(a − |sy|)₊/w², used per axis). **Exact on bent plates too** (`field`): the
//!   hole's entry aperture against its exit aperture carried back along the ray, by the same
//!   clipping. Asking for a phase count (`phases: Some(N)`) or the wave response takes the
//!   **sampled** path instead: N × N emitter positions, each pixel an exact ray test, which
//!   converges to the exact one as N grows (its support falls short by up to period/N·d/H at
//!   each edge). `psf.json`'s `method` says which one drew the image.
//!
//! # Field dependence (bent plates)
//!
//! A bent plate's PSF depends on where on the film it is measured: the holes tilt radially,
//! so an emitter on the flat scene plane z = d sees differently tilted holes at the apex and
//! at the field's edge. [`field::field_psf`] gives the PSF's support at the apex, at the edge
//! (half the plate's width along the bend) and a map across the film, exactly; `psf.json`
//! carries it as `field`, with why it differs from Eq. 3's b (the holes' tilt, not sampling),
//! and [`Psf::field`] holds the apex and edge images.
//!
//! # Angular response: geometric or wave
//!
//! Where the geometric model holds (every wavelength of the design in the `geometric` regime
//! of [`crate::wave`], Fresnel number a²/(λH) ≥ [`wave::NF_GEOMETRIC`]) the PSF is the exact
//! ray visibility above, unchanged. Otherwise [`angular_response`] tabulates the hole's wave
//! transmission T(θ) (the split-step BPM of [`crate::wave`], the mean over the design's
//! wavelengths, a flat spectrum over them) and the PSF uses it instead of the ray test:
//!
//! **Approximation: the far-field PSF is the angular response mapped to the distance.** A
//! landing point at lateral offset (x, y) from the emitter's foot point sees the emitter under
//! the incidence angles θx = atan(|x|/d), θy = atan(|y|/d) (local to the plate's normal when
//! bent), and the hole passes T(θx)·T(θy) of the light (square holes are separable; a hexagon
//! uses its across-flats width on both axes). A landing point on a wall gets nothing. The cell
//! average is then exactly (a/w)²·T(θx)·T(θy)·cos³θ/d² on the flat square lattice, the wave
//! analogue of the geometric (a/w)²·T_geo(θx)·T_geo(θy)·cos³θ/d² (T_geo = 1 − H·tan θ/a, which
//! is what the ray count gives). The exit aperture's own diffraction pattern and the lattice's
//! comb are averaged out (d ≫ H, d ≫ a²/λ); crosstalk through the walls is not modelled.
//! The table's step is 1/16 of the geometric FWHM (at least 89°/400); it ends where T falls
//! below 0.5 % of T(0) (or at 89°) and T is taken as 0 beyond. A design whose wave grid would
//! cost more than [`WAVE_WORK`] point-steps keeps the geometric PSF and says so in the notes.
//!
//! # Files
//!
//! * `angular`: the choice between the geometric and the wave angular response, and the wave
//!   table T(θ) ([`angular_response`], [`WaveResponse`]).
//! * `exact`: the exact cell average of a flat plate, the aperture autocorrelation by polygon
//!   clipping ([`exact::ConvexPolygon`]).
//! * `field`: the exact cell average of a bent plate and its field dependence
//!   ([`field::BentApertures`], [`field::FieldPsf`]).
//! * `scene`: the collimator as the simulation sees it, and the exact ray visibility test.
//! * `simulate`: the image, the profile and the figures of one PSF ([`simulate`]).
//! * `stats`: the figures ([`PsfStats`]), serialised as `psf.json`.
//! * `output`: the result ([`Psf`]) and its files (PNG, CSV, JSON), in memory.
//!
//! [`wave::NF_GEOMETRIC`]: crate::wave::NF_GEOMETRIC

mod angular;
pub mod exact;
pub mod field;
mod output;
mod scene;
mod simulate;
mod stats;

use thiserror::Error;

pub use angular::{Angular, WAVE_WORK, WaveResponse, angular_response};
pub use output::Psf;
pub use simulate::simulate;
pub use stats::{PsfStats, PsfUnits};

/// Errors of the PSF simulation.
#[derive(Debug, Error)]
pub enum PsfError {
    /// An option is out of range.
    #[error("{field} = {value}: {limit}")]
    OutOfRange {
        /// The option, e.g. `--distance`.
        field: String,
        /// Its value.
        value: String,
        /// The limit.
        limit: String,
    },
    /// Encoding the PNG failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// Serialising the statistics failed.
    #[error("psf.json: {0}")]
    Json(String),
}

/// Which PSF to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// One emitter, foot point above a hole centre plus the offset.
    Single,
    /// Average over emitter positions across one lattice period: `phases` positions per axis
    /// (the sampled path), or `None` for the exact cell average (flat or bent) with the
    /// geometric response, and otherwise (the wave response) an automatic count.
    CellAverage {
        /// Emitter positions per axis.
        phases: Option<usize>,
    },
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct PsfOptions {
    /// Emitter distance d from the LC, mm (must exceed H).
    pub distance: f64,
    /// Image size in pixels per side (the image is square and centred on the foot point).
    pub pixels: usize,
    /// Full width of the image, mm; `None` for 1.4 × Eq. 3's b.
    pub window: Option<f64>,
    /// Offset of the emitter's foot point from a hole centre, mm (u along x, v along y).
    pub offset: [f64; 2],
    /// Single emitter or cell average.
    pub mode: Mode,
    /// Samples of the line profile along x through the foot point.
    pub profile_samples: usize,
    /// Ray visibility (geometric) or the wave angular response ([`angular_response`]).
    pub angular: Angular,
}

impl PsfOptions {
    /// Defaults for distance `d`: 255 × 255 pixels, window 1.4·b, cell average, 2001
    /// profile samples.
    pub fn new(distance: f64) -> Self {
        PsfOptions {
            distance,
            pixels: 255,
            window: None,
            offset: [0.0, 0.0],
            mode: Mode::CellAverage { phases: None },
            profile_samples: 2001,
            angular: Angular::Geometric,
        }
    }
}

fn bad(field: &str, value: String, limit: impl Into<String>) -> PsfError {
    PsfError::OutOfRange {
        field: field.into(),
        value,
        limit: limit.into(),
    }
}
