//! Scalar wave optics of one collimator hole: where the paper's geometric model (Eq. 1–6)
//! stops holding.
//!
//! # Model
//!
//! One slit-like hole of width a and length H (one transverse axis x, propagation along z),
//! in walls of complex refractive index n + iκ, in air. A unit plane wave at angle θ to the
//! hole axis falls on the entrance. The field is propagated through the hole by the
//! **split-step angular-spectrum beam-propagation method**:
//!
//! * diffraction step: in the spatial-frequency domain every component kx is multiplied by
//!   exp(i(k_z − k₀)·dz) with the exact k_z = sqrt(k₀² − kx²) (not the paraxial one), and
//!   evanescent components (|kx| > k₀) by exp(−sqrt(kx² − k₀²)·dz);
//! * medium step: inside the wall the field is multiplied by exp(i·k₀·(n − 1 + iκ)·dz), a phase
//!   and an amplitude decay exp(−k₀κ·dz) (intensity absorption coefficient 4πκ/λ). The wall is a
//!   *medium*, never a hard mask: zeroing the field in the wall at every step turns into a
//!   Dirichlet mirror as dz → 0 and gives far too wide an acceptance.
//! * symmetric (Strang) splitting: half medium step, diffraction step, half medium step, so
//!   the error is second order in dz.
//!
//! Outside the hole the walls fill the grid up to a smooth **absorbing layer** at both grid
//! edges (an extra amplitude decay σ(s) = σ_max·s², s the depth into the layer), which keeps
//! light that entered a wall from wrapping round the periodic FFT window. Neighbouring holes
//! are not modelled: light that crosses a wall is lost, as if absorbed (in a real array part of
//! it would leave a neighbour's exit: crosstalk, not counted here).
//!
//! **Entrance (Kirchhoff).** The incident field is the plane wave inside the entrance aperture
//! and zero on the top face of the walls (light striking the wall top is absorbed or reflected
//! and does not reach the hole). The incident power is the plane wave's flux through the
//! aperture, a·cos θ (unit amplitude, power per unit length along the slit).
//!
//! **Exit.** The power leaving the exit aperture is the flux the aperture field radiates into
//! the half-space below: (dx/N)·Σ_{|kx|<k₀} |Û(kx)|²·k_z/k₀ over the zero-padded spectrum of the
//! field inside the aperture. T(θ) = exit power / incident power; the geometric reference is
//! T_geo(θ) = max(0, 1 − H·tan θ/a), which this model reproduces at large Fresnel numbers with a
//! non-reflecting wall (tests/wave.rs). The far-field angular intensity of the exit aperture,
//! I(φ) ∝ cos²φ·|Û(k₀ sin φ)|², is available from [`Propagation::far_field`].
//!
//! Scalar field: the wall reflection is that of s-polarised (TE) light, the stronger of the two.
//! The medium step assumes propagation along z inside the wall, so for high index contrast at
//! steep angles the wall phase is approximate; reflections at grazing incidence, which dominate
//! the acceptance, are reproduced (convergence in dz is tested).
//!
//! # Grid and step (chosen automatically, see [`Grid::auto`])
//!
//! * transverse: dx = a / m with m even and m ≥ a / min(λ/4, a/16), so the aperture edges lie on
//!   cell boundaries and kx reaches ±2k₀ (all propagating components plus the evanescent ones
//!   that matter);
//! * window: each side holds a wall margin max(2λ, a/4) and an absorbing layer max(4λ, a/4)
//!   (σ_max·width = 45); the point count is rounded up to an FFT-friendly 2ᵃ3ᵇ5ᶜ;
//! * step: dz = λ/4 / max(1, 4|n − 1|, 4κ), then H/dz rounded up to whole steps.
//!
//! Accuracy (tests/wave.rs `convergence`, figures in docs/wave.md): for index-matched walls
//! (|n − 1| small) halving dx or dz, or doubling the window, changes T by < 0.005. For a
//! high-contrast wall (n = 1.5) T converges in dz (< 0.01) but moves by up to ≈ 0.03 absolute
//! (≈ 40 % relative) with dx and window in the diffraction-limited 1 µm hole: the medium step
//! propagates light inside the wall with air's k_z, so light that enters a high-index wall and
//! returns is modelled only qualitatively. Grids larger than [`MAX_POINTS`] points or
//! [`MAX_WORK`] point-steps are refused with the field named.
//!
//! # Regime
//!
//! [`regime`] classifies by the Fresnel number N_F = a²/(λH) with thresholds
//! [`NF_GEOMETRIC`] = 25 and [`NF_DIFFRACTION`] = 0.7, derived from this simulation with an
//! index-matched, loss-free wall (n + iκ = 1, light that leaves the hole is lost and nothing is
//! reflected), so that they measure diffraction alone, at the paper's aspect ratio a/H = 2/15
//! (α = 15.19°):
//!
//! | N_F | 0.25 | 0.5 | 1 | 2 | 5 | 10 | 20 | 30 | 50 |
//! |---|---|---|---|---|---|---|---|---|---|
//! | T(0) | 0.22 | 0.44 | 0.77 | 0.80 | 0.89 | 0.92 | 0.947 | 0.957 | 0.967 |
//! | FWHM / geometric | 3.69 | 1.93 | 1.07 | 1.04 | 1.07 | 1.05 | 1.04 | 1.04 | 1.03 |
//!
//! * `geometric` (N_F ≥ 25): T(0) ≥ 0.95 and the FWHM within 5 % of 2·atan(a/(2H)) — Eq. 1–6
//!   hold to a few per cent (T(0) crosses 0.95 between N_F = 20 and 30);
//! * `diffraction-limited` (N_F < 0.7): FWHM ≥ 1.5× the geometric or T(0) < 0.6 (both cross
//!   between N_F = 0.5 and 1);
//! * `transitional` in between: losses of 5–40 % at normal incidence and a FWHM a few per cent
//!   wider than geometry (Fresnel ripples).
//!
//! tests/wave.rs (`regime_thresholds`) re-derives both crossings. Reflecting walls (high
//! index contrast or strong absorption) widen the acceptance beyond geometry at any Fresnel
//! number; that is a wall effect, reported by the simulated acceptance (and a warning in
//! `optics`), not by the regime.
//!
//! # Default wall: black resin
//!
//! [`WallIndex::BLACK_RESIN`] = 1.5 + 0.05i. Real part: the acrylate/epoxy host of printing
//! resins, n ≈ 1.49–1.50 in the visible (PMMA, 1.49 at 550 nm: Tran et al., "Complex refractive
//! index measurements of PMMA over the UV-VIS-NIR region", arXiv:2305.06551). Imaginary part: no
//! datasheet of a black printing resin gives n and k, so κ is estimated from the pigment: carbon
//! has κ ≈ 0.6 at 450–600 nm (Astronomy & Astrophysics 2006, aa1783-04, Table 2), and at low
//! loading the extinction of a carbon-black composite grows linearly with the volume fraction
//! (Carmona & Prudhon, Physica A 157, 328, 1989), so ≈ 8 vol-% carbon black gives κ ≈ 0.05:
//! an absorption coefficient 4πκ/λ = 1.1 µm⁻¹ at 550 nm (1/e depth 0.9 µm). Use `--wall-index`
//! or `optics.wall_index` for a measured value.
//!
//! # Why hand-written
//!
//! The FFT is rustfft's; there is no Rust crate for beam propagation through absorbing
//! structures, and the method is a few lines on top of the FFT. Pure layer: imports only
//! [`crate::units`]; lengths are millimetres, angles radians unless named `_deg`.

use crate::model::InputError;
use std::f64::consts::PI;

use rayon::prelude::*;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use serde::Serialize;
use thiserror::Error;

use crate::units::format_length;

/// Errors of the wave model. Input errors name the field (`hole`, `height`, `wavelength`,
/// `wall_index`, `angle`); callers map them to a flag or a design path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WaveError {
    /// A value is out of its range.
    #[error("{field} = {value}: {limit}")]
    Input {
        /// The quantity, e.g. `wall_index`.
        field: String,
        /// The value as written or formatted.
        value: String,
        /// The rule it breaks.
        limit: String,
    },
    /// The grid the model needs is larger than allowed (hole too wide or too long for λ).
    #[error("{field} = {value}: {limit}")]
    GridTooLarge {
        /// `hole` (too many transverse points) or `height` (too many point-steps).
        field: String,
        /// The value, formatted.
        value: String,
        /// The limit and how far it is exceeded.
        limit: String,
    },
    /// A result came out non-finite (a bug, reported rather than printed).
    #[error("wave simulation gave a non-finite {what}")]
    NotFinite {
        /// The quantity.
        what: String,
    },
}

impl WaveError {
    fn input(field: &str, value: impl Into<String>, limit: impl Into<String>) -> Self {
        WaveError::Input {
            field: field.into(),
            value: value.into(),
            limit: limit.into(),
        }
    }

    /// The field the error names (`hole`, `height`, …), if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            WaveError::Input { field, .. } | WaveError::GridTooLarge { field, .. } => Some(field),
            WaveError::NotFinite { .. } => None,
        }
    }

    /// The same error with the field renamed (a flag such as `--hole`, or a design path).
    pub fn with_field(self, rename: impl Fn(&str) -> String) -> Self {
        match self {
            WaveError::Input {
                field,
                value,
                limit,
            } => WaveError::Input {
                field: rename(&field),
                value,
                limit,
            },
            WaveError::GridTooLarge {
                field,
                value,
                limit,
            } => WaveError::GridTooLarge {
                field: rename(&field),
                value,
                limit,
            },
            e => e,
        }
    }

    /// True for errors the user can fix by changing the input.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, WaveError::NotFinite { .. })
    }
}

/// Largest transverse grid, points.
pub const MAX_POINTS: usize = 1 << 16;
/// Largest simulation, transverse points × steps along the hole.
pub const MAX_WORK: f64 = 1.0e9;
/// Fresnel number at and above which a design is `geometric` (see the module doc).
pub const NF_GEOMETRIC: f64 = 25.0;
/// Fresnel number below which a design is `diffraction-limited` (see the module doc).
pub const NF_DIFFRACTION: f64 = 0.7;
/// Fresnel number below which `optics` runs the simulation (above it, geometric values).
pub const NF_SIMULATE: f64 = 50.0;

pub use crate::model::WallIndex;

impl From<InputError> for WaveError {
    fn from(e: InputError) -> Self {
        WaveError::Input {
            field: e.field,
            value: e.value,
            limit: e.limit,
        }
    }
}

/// One hole to simulate: width a, length H, wavelength λ (all mm) and the wall index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hole {
    /// Hole width a, mm.
    pub width: f64,
    /// Hole length (plate height) H, mm.
    pub height: f64,
    /// Vacuum wavelength λ, mm.
    pub wavelength: f64,
    /// Wall index.
    pub wall: WallIndex,
}

impl Hole {
    /// Checks the dimensions: positive and finite.
    pub fn new(
        width: f64,
        height: f64,
        wavelength: f64,
        wall: WallIndex,
    ) -> Result<Self, WaveError> {
        for (field, v) in [
            ("hole", width),
            ("height", height),
            ("wavelength", wavelength),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(WaveError::input(
                    field,
                    format!("{v} mm"),
                    "must be a positive finite length",
                ));
            }
        }
        let wall = WallIndex::new("wall_index", wall.n, wall.kappa)?;
        Ok(Hole {
            width,
            height,
            wavelength,
            wall,
        })
    }

    /// Fresnel number a²/(λH).
    pub fn fresnel_number(&self) -> f64 {
        fresnel_number(self.width, self.height, self.wavelength)
    }
}

/// Fresnel number N_F = a²/(λ·H) (any one length unit).
pub fn fresnel_number(hole: f64, height: f64, wavelength: f64) -> f64 {
    hole * hole / (wavelength * height)
}

/// The smallest Fresnel number a²/(λH) over `wavelengths` (the least geometric one);
/// infinity when there is none.
pub fn min_fresnel_number(hole: f64, height: f64, wavelengths: &[f64]) -> f64 {
    wavelengths
        .iter()
        .map(|&l| fresnel_number(hole, height, l))
        .fold(f64::INFINITY, f64::min)
}

/// Diffraction half-angle λ/a, radians (the small-angle spread of a slit of width a).
pub fn diffraction_half_angle_rad(hole: f64, wavelength: f64) -> f64 {
    wavelength / hole
}

/// Geometric acceptance FWHM 2·atan(a/(2H)), radians (where T_geo falls to 1/2).
pub fn geometric_fwhm_rad(hole: f64, height: f64) -> f64 {
    2.0 * (hole / (2.0 * height)).atan()
}

/// Geometric transmission of one slit at incidence θ: max(0, 1 − H·tan θ/a).
pub fn transmission_geometric(hole: f64, height: f64, theta_rad: f64) -> f64 {
    (1.0 - height * theta_rad.abs().tan() / hole).max(0.0)
}

/// The two widths of a regular hexagon of across-flats width a: (a, 2a/√3 across corners).
/// The 1D model along each direction treats the hole as a slit of that width (an upper and a
/// lower bracket of the true 2D response; the hexagon is not separable).
pub fn hexagon_widths(across_flats: f64) -> (f64, f64) {
    (across_flats, 2.0 * across_flats / 3f64.sqrt())
}

/// Index contrast |n − 1| above which [`caveats`] flags the wall as high-contrast.
pub const HIGH_CONTRAST_INDEX: f64 = 0.1;
/// Extinction κ above which [`caveats`] flags the wall as strongly absorbing (metal-like).
pub const HIGH_CONTRAST_KAPPA: f64 = 0.5;

/// The accuracy caveats of a run with walls `wall`: always the scalar model's limits; for a
/// high real-index contrast (|n − 1| > [`HIGH_CONTRAST_INDEX`]) or a strongly absorbing,
/// metal-like wall (κ > [`HIGH_CONTRAST_KAPPA`]) the BPM's reduced accuracy, in numbers from
/// the convergence study (tests/wave.rs `convergence`, docs/wave.md).
pub fn caveats(wall: WallIndex) -> Vec<String> {
    let mut v = vec![
        "scalar model of a slit (TE wall reflection), one hole: light that crosses a wall is counted as lost (no crosstalk to neighbouring holes), wall roughness is not modelled".to_string(),
    ];
    if (wall.n - 1.0).abs() > HIGH_CONTRAST_INDEX {
        v.push(format!(
            "high-contrast wall (|n − 1| = {}): the split-step medium step propagates light inside the wall with air's k_z, so light that enters the wall and returns is modelled only qualitatively; in the convergence study (1 µm × 7.5 µm, 1.5+0.05i) halving dx or doubling the window moved T by 30–46 % relative (index-matched walls: < 3 %). Treat T and the acceptance as ±40 %; the trend (more grazing reflection, wider acceptance) is robust",
            crate::units::round_sig((wall.n - 1.0).abs(), 3)
        ));
    }
    if wall.kappa > HIGH_CONTRAST_KAPPA {
        v.push(format!(
            "strongly absorbing, metal-like wall (κ = {}): the large impedance contrast makes the wall a reflector at grazing incidence, which the BPM resolves less accurately than a weak absorber (as for high real-index contrast, up to tens of per cent); treat T and the acceptance as qualitative",
            crate::units::round_sig(wall.kappa, 3)
        ));
    }
    v
}

/// Validity regime of the geometric model (Eq. 1–6) for one hole and wavelength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// N_F ≥ [`NF_GEOMETRIC`]: Eq. 1–6 hold to a few per cent.
    Geometric,
    /// Between the two thresholds: geometry is a rough guide.
    Transitional,
    /// N_F < [`NF_DIFFRACTION`]: diffraction sets the acceptance and the transmission.
    DiffractionLimited,
}

impl Regime {
    /// `geometric`, `transitional` or `diffraction-limited`.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::Geometric => "geometric",
            Regime::Transitional => "transitional",
            Regime::DiffractionLimited => "diffraction-limited",
        }
    }
}

/// The regime of Fresnel number `nf` (thresholds in the module doc).
pub fn regime(nf: f64) -> Regime {
    if nf >= NF_GEOMETRIC {
        Regime::Geometric
    } else if nf >= NF_DIFFRACTION {
        Regime::Transitional
    } else {
        Regime::DiffractionLimited
    }
}

/// Multipliers on the automatic grid, for convergence studies (1 = the default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Transverse points per length (2 halves dx).
    pub transverse: f64,
    /// Steps per length (2 halves dz).
    pub step: f64,
    /// Wall margin and absorbing layer widths (2 doubles them).
    pub window: f64,
    /// The absorbing layer at the grid edge (off only for conservation checks).
    pub absorbing_boundary: bool,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            transverse: 1.0,
            step: 1.0,
            window: 1.0,
            absorbing_boundary: true,
        }
    }
}

/// The simulation grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    /// Transverse points.
    pub points: usize,
    /// Cell width, mm.
    pub dx: f64,
    /// Cells inside the hole (a = hole_cells·dx exactly).
    pub hole_cells: usize,
    /// Cells of the absorbing layer on each side.
    pub absorber_cells: usize,
    /// Steps along the hole.
    pub steps: usize,
    /// Step length, mm (steps·dz = H).
    pub dz: f64,
}

/// The smallest 2ᵃ3ᵇ5ᶜ ≥ n that is even.
fn smooth_size(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        let mut k = m;
        for p in [2, 3, 5] {
            while k.is_multiple_of(p) {
                k /= p;
            }
        }
        if k == 1 && m.is_multiple_of(2) {
            return m;
        }
        m += 1;
    }
}

impl Grid {
    /// The grid for `hole` at the default accuracy (module doc).
    pub fn auto(hole: &Hole) -> Result<Grid, WaveError> {
        Grid::with_resolution(hole, Resolution::default())
    }

    /// The grid for `hole` with the automatic rules scaled by `res`.
    pub fn with_resolution(hole: &Hole, res: Resolution) -> Result<Grid, WaveError> {
        let a = hole.width;
        let l = hole.wavelength;
        let dx_max = (l / 4.0).min(a / 16.0) / res.transverse;
        let cells = (a / dx_max).ceil();
        let limit_points = MAX_POINTS as f64;
        if cells > limit_points / 2.0 {
            return Err(WaveError::GridTooLarge {
                field: "hole".into(),
                value: format_length(a),
                limit: format!(
                    "the wave model needs {cells} cells across it at λ = {} and allows {} (a hole of at most {} at this wavelength; geometry holds there)",
                    format_length(l),
                    MAX_POINTS / 2,
                    format_length(limit_points / 2.0 * l / 4.0 * res.transverse.recip())
                ),
            });
        }
        let mut hole_cells = cells as usize;
        hole_cells += hole_cells % 2;
        let dx = a / hole_cells as f64;
        let margin = ((2.0 * l).max(a / 4.0) * res.window / dx).ceil() as usize;
        let absorber = ((4.0 * l).max(a / 4.0) * res.window / dx).ceil() as usize;
        let minimum = hole_cells + 2 * (margin + absorber);
        let points = smooth_size(minimum);
        if points > MAX_POINTS {
            return Err(WaveError::GridTooLarge {
                field: "hole".into(),
                value: format_length(a),
                limit: format!(
                    "the wave model needs {points} grid points at λ = {} and allows {MAX_POINTS}",
                    format_length(l)
                ),
            });
        }
        let contrast = (4.0 * (hole.wall.n - 1.0).abs())
            .max(4.0 * hole.wall.kappa)
            .max(1.0);
        let dz_max = l / 4.0 / contrast / res.step;
        let steps = (hole.height / dz_max).ceil().max(1.0);
        if steps * points as f64 > MAX_WORK {
            return Err(WaveError::GridTooLarge {
                field: "height".into(),
                value: format_length(hole.height),
                limit: format!(
                    "the wave model needs {steps} steps × {points} points at λ = {} and allows {MAX_WORK:e} (N_F = {:.3}: geometry holds there)",
                    format_length(l),
                    hole.fresnel_number()
                ),
            });
        }
        let steps = steps as usize;
        Ok(Grid {
            points,
            dx,
            hole_cells,
            absorber_cells: absorber,
            steps,
            dz: hole.height / steps as f64,
        })
    }

    /// x of cell j (cell centres, hole centred on 0), mm.
    pub fn x(&self, j: usize) -> f64 {
        (j as f64 - self.points as f64 / 2.0 + 0.5) * self.dx
    }

    /// The cell range of the hole.
    pub fn hole_range(&self) -> std::ops::Range<usize> {
        let start = self.points / 2 - self.hole_cells / 2;
        start..start + self.hole_cells
    }

    /// Angular wavenumber of FFT bin k for `n` points of width dx, 1/mm.
    fn kx(k: usize, n: usize, dx: f64) -> f64 {
        let ki = if k <= n / 2 {
            k as f64
        } else {
            k as f64 - n as f64
        };
        2.0 * PI * ki / (n as f64 * dx)
    }
}

/// Checks an incidence angle: finite and |θ| < 90°.
pub fn check_angle(theta_rad: f64) -> Result<f64, WaveError> {
    if theta_rad.is_finite() && theta_rad.abs() < PI / 2.0 {
        Ok(theta_rad)
    } else {
        Err(WaveError::input(
            "angle",
            format!("{} deg", theta_rad.to_degrees()),
            "must be finite and |θ| < 90°",
        ))
    }
}

/// The outcome of one propagation.
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    /// T = exit power / incident power.
    pub transmission: f64,
    /// Plane-wave flux through the entrance aperture, a·cos θ (unit amplitude).
    pub incident_power: f64,
    /// Flux radiated by the exit aperture.
    pub exit_power: f64,
    /// Propagating power (|kx| < k₀) of the whole grid at the entrance, Σ|Û|²·dx/N.
    pub grid_power_entrance: f64,
    /// The same at the exit (before truncation to the aperture).
    pub grid_power_exit: f64,
    /// The field in the exit aperture, one sample per hole cell.
    pub exit_field: Vec<Complex64>,
    /// x of each exit-field sample, mm.
    pub exit_x: Vec<f64>,
    /// Cell width, mm.
    pub dx: f64,
    /// Vacuum wavenumber k₀, 1/mm.
    pub k0: f64,
}

impl Propagation {
    /// Far-field radiant intensity of the exit aperture at angle φ (radians from the axis),
    /// power per radian: k₀·cos²φ·|Û(k₀ sin φ)|²/(2π), Û the aperture field's Fourier
    /// transform. Integrates over φ ∈ (−90°, 90°) to [`Propagation::exit_power`].
    pub fn far_field(&self, phi_rad: f64) -> f64 {
        let kx = self.k0 * phi_rad.sin();
        let mut s = Complex64::new(0.0, 0.0);
        for (u, &x) in self.exit_field.iter().zip(&self.exit_x) {
            s += u * Complex64::from_polar(1.0, -kx * x);
        }
        let s = s * self.dx;
        self.k0 * phi_rad.cos().powi(2) * s.norm_sqr() / (2.0 * PI)
    }
}

/// Propagates a unit plane wave at incidence `theta_rad` through `hole` on `grid` (one
/// BPM run). See the module doc for the model and the definition of T.
pub fn propagate(hole: &Hole, grid: &Grid, theta_rad: f64) -> Result<Propagation, WaveError> {
    propagate_with(hole, grid, theta_rad, true)
}

/// [`propagate`] with the absorbing boundary optionally off (for conservation checks).
pub fn propagate_with(
    hole: &Hole,
    grid: &Grid,
    theta_rad: f64,
    absorbing_boundary: bool,
) -> Result<Propagation, WaveError> {
    let theta = check_angle(theta_rad)?;
    let n = grid.points;
    let k0 = 2.0 * PI / hole.wavelength;
    let dz = grid.dz;
    let dx = grid.dx;
    let range = grid.hole_range();
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let mut scratch = vec![
        Complex64::new(0.0, 0.0);
        fwd.get_inplace_scratch_len()
            .max(inv.get_inplace_scratch_len())
    ];

    // Half medium step per cell: wall phase and absorption, absorbing layer at the edges.
    let w = hole.wall;
    let wall_half = Complex64::from_polar(
        (-k0 * w.kappa * dz / 2.0).exp(),
        k0 * (w.n - 1.0) * dz / 2.0,
    );
    let layer = grid.absorber_cells as f64 * dx;
    let sigma_max = if layer > 0.0 { 45.0 / layer } else { 0.0 };
    let half: Vec<Complex64> = (0..n)
        .map(|j| {
            if range.contains(&j) {
                return Complex64::new(1.0, 0.0);
            }
            let mut h = wall_half;
            if absorbing_boundary {
                let depth = if j < grid.absorber_cells {
                    (grid.absorber_cells - j) as f64 - 0.5
                } else if j >= n - grid.absorber_cells {
                    (j - (n - grid.absorber_cells)) as f64 + 0.5
                } else {
                    0.0
                };
                if depth > 0.0 {
                    let s = depth / grid.absorber_cells as f64;
                    h *= (-sigma_max * s * s * dz / 2.0).exp();
                }
            }
            h
        })
        .collect();
    let full: Vec<Complex64> = half.iter().map(|h| h * h).collect();
    // Diffraction step, with the 1/N of the inverse FFT folded in.
    let inv_n = 1.0 / n as f64;
    let prop: Vec<Complex64> = (0..n)
        .map(|k| {
            let kx = Grid::kx(k, n, dx);
            let q = k0 * k0 - kx * kx;
            if q >= 0.0 {
                Complex64::from_polar(inv_n, (q.sqrt() - k0) * dz)
            } else {
                Complex64::new(inv_n * (-(-q).sqrt() * dz).exp(), 0.0)
            }
        })
        .collect();

    let kx0 = k0 * theta.sin();
    let mut u: Vec<Complex64> = (0..n)
        .map(|j| {
            if range.contains(&j) {
                Complex64::from_polar(1.0, kx0 * grid.x(j))
            } else {
                Complex64::new(0.0, 0.0)
            }
        })
        .collect();
    let propagating_power = |v: &[Complex64], scratch: &mut [Complex64]| -> f64 {
        let mut s = v.to_vec();
        fwd.process_with_scratch(&mut s, scratch);
        (0..n)
            .filter(|&k| Grid::kx(k, n, dx).abs() < k0)
            .map(|k| s[k].norm_sqr())
            .sum::<f64>()
            * dx
            / n as f64
    };
    let grid_power_entrance = propagating_power(&u, &mut scratch);

    for (v, h) in u.iter_mut().zip(&half) {
        *v *= h;
    }
    for step in 0..grid.steps {
        fwd.process_with_scratch(&mut u, &mut scratch);
        for (v, p) in u.iter_mut().zip(&prop) {
            *v *= p;
        }
        inv.process_with_scratch(&mut u, &mut scratch);
        let screen = if step + 1 == grid.steps { &half } else { &full };
        for (v, h) in u.iter_mut().zip(screen) {
            *v *= h;
        }
    }
    let grid_power_exit = propagating_power(&u, &mut scratch);

    // Exit aperture: zero-padded spectrum of the aperture field, flux of the propagating part.
    let exit_field: Vec<Complex64> = u[range.clone()].to_vec();
    let exit_x: Vec<f64> = range.clone().map(|j| grid.x(j)).collect();
    let m = smooth_size(4 * n);
    let mut padded = vec![Complex64::new(0.0, 0.0); m];
    padded[..exit_field.len()].copy_from_slice(&exit_field);
    let fwd_m = planner.plan_fft_forward(m);
    let mut scratch_m = vec![Complex64::new(0.0, 0.0); fwd_m.get_inplace_scratch_len()];
    fwd_m.process_with_scratch(&mut padded, &mut scratch_m);
    let exit_power = (0..m)
        .map(|k| {
            let kx = Grid::kx(k, m, dx);
            let q = 1.0 - (kx / k0).powi(2);
            if q > 0.0 {
                padded[k].norm_sqr() * q.sqrt()
            } else {
                0.0
            }
        })
        .sum::<f64>()
        * dx
        / m as f64;
    let incident_power = grid.hole_cells as f64 * dx * theta.cos();
    let transmission = exit_power / incident_power;
    if !transmission.is_finite() {
        return Err(WaveError::NotFinite {
            what: "transmission".into(),
        });
    }
    Ok(Propagation {
        transmission,
        incident_power,
        exit_power,
        grid_power_entrance,
        grid_power_exit,
        exit_field,
        exit_x,
        dx,
        k0,
    })
}

/// T(θ) of `hole` at each angle (radians), on the automatic grid, in parallel over angles.
pub fn transmission_curve(hole: &Hole, angles_rad: &[f64]) -> Result<Vec<f64>, WaveError> {
    let grid = Grid::auto(hole)?;
    transmission_curve_on(hole, &grid, angles_rad)
}

/// T(θ) at each angle on a given grid, in parallel over angles.
pub fn transmission_curve_on(
    hole: &Hole,
    grid: &Grid,
    angles_rad: &[f64],
) -> Result<Vec<f64>, WaveError> {
    for &t in angles_rad {
        check_angle(t)?;
    }
    angles_rad
        .par_iter()
        .map(|&t| propagate(hole, grid, t).map(|p| p.transmission))
        .collect()
}

/// The wave acceptance of one hole.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Acceptance {
    /// T at normal incidence.
    pub transmission_normal: f64,
    /// Full width at half maximum of T(θ), degrees; `None` when T stays above T(0)/2 up to
    /// 89° (the hole hardly collimates).
    pub fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub fwhm_geometric_deg: f64,
}

/// FWHM of T(θ): T(0), then a parallel scan outward in steps of 1/8 of the geometric FWHM
/// (at least 0.02°), then a
/// regula-falsi refinement of the first half-maximum crossing to 0.001°.
pub fn acceptance(hole: &Hole) -> Result<Acceptance, WaveError> {
    let grid = Grid::auto(hole)?;
    acceptance_on(hole, &grid)
}

/// [`acceptance`] on a given grid.
pub fn acceptance_on(hole: &Hole, grid: &Grid) -> Result<Acceptance, WaveError> {
    let t = |theta: f64| propagate(hole, grid, theta).map(|p| p.transmission);
    let t0 = t(0.0)?;
    let half = t0 / 2.0;
    let geo = geometric_fwhm_rad(hole.width, hole.height);
    let step = (geo / 8.0).max(0.02f64.to_radians());
    let limit = 89f64.to_radians();
    let batch = rayon::current_num_threads().clamp(2, 8);
    let mut lo = (0.0, t0);
    let mut bracket = None;
    let mut k = 1usize;
    'scan: while (k as f64) * step < limit {
        let thetas: Vec<f64> = (k..k + batch)
            .map(|i| (i as f64 * step).min(limit))
            .collect();
        let ts: Vec<f64> = thetas
            .par_iter()
            .map(|&th| t(th))
            .collect::<Result<_, _>>()?;
        for (&th, &tv) in thetas.iter().zip(&ts) {
            if tv < half {
                bracket = Some(((lo.0, lo.1), (th, tv)));
                break 'scan;
            }
            lo = (th, tv);
        }
        k += batch;
    }
    let fwhm_geometric_deg = geo.to_degrees();
    let Some(((mut a, mut fa), (mut b, mut fb))) = bracket else {
        return Ok(Acceptance {
            transmission_normal: t0,
            fwhm_deg: None,
            fwhm_geometric_deg,
        });
    };
    // Illinois regula falsi on T(θ) − T(0)/2.
    fa -= half;
    fb -= half;
    let mut side = 0i32;
    for _ in 0..40 {
        if (b - a).abs() < 1e-3f64.to_radians() {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = t(c)? - half;
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
            b = c;
            fb = fc;
            if side == -1 {
                fa /= 2.0;
            }
            side = -1;
        } else {
            b = c;
            fb = fc;
            if side == 1 {
                fa /= 2.0;
            }
            side = 1;
        }
        if fc == 0.0 {
            a = c;
            b = c;
        }
    }
    let crossing = (a * fb - b * fa) / (fb - fa);
    let crossing = if crossing.is_finite() {
        crossing
    } else {
        (a + b) / 2.0
    };
    Ok(Acceptance {
        transmission_normal: t0,
        fwhm_deg: Some(2.0 * crossing.to_degrees()),
        fwhm_geometric_deg,
    })
}

/// The 1D far-field PSF of one hole for a point emitter at `distance` (mm) above the plate,
/// sampled at lateral offsets `xs` (mm) on the LC plane: T(atan(|x|/d)), the wave angular
/// response mapped to the distance, normalised to 1 at x = 0.
///
/// Approximation: the emitter is far (d ≫ H and d ≫ a²/λ) so that each point of the LC plane
/// sees the hole under one incidence angle; the lattice's comb and the exit diffraction
/// pattern are averaged out over many holes. For a geometric design it reduces to the
/// triangle 1 − H·|x|/(a·d) of Eq. 3 (base width b = 2·a·d/H).
pub fn psf_profile(hole: &Hole, distance: f64, xs: &[f64]) -> Result<Vec<f64>, WaveError> {
    if !(distance.is_finite() && distance > 0.0) {
        return Err(WaveError::input(
            "distance",
            format_length(distance),
            "must be a positive finite length",
        ));
    }
    let angles: Vec<f64> = xs.iter().map(|x| (x.abs() / distance).atan()).collect();
    let mut all = vec![0.0];
    all.extend(&angles);
    let t = transmission_curve(hole, &all)?;
    let peak = t[0];
    if !(peak.is_finite() && peak > 0.0) {
        return Err(WaveError::NotFinite {
            what: "PSF peak".into(),
        });
    }
    Ok(t[1..].iter().map(|v| v / peak).collect())
}

/// Full width at half maximum of a function on (−90°, 90°) that peaks at 0 and falls off:
/// the first half-maximum crossing found by a scan in steps of `step_rad`, refined by
/// bisection; radians. `None` when it does not fall to half before 90°.
pub fn half_max_width(f: impl Fn(f64) -> f64, step_rad: f64) -> Option<f64> {
    let peak = f(0.0);
    let mut lo = 0.0;
    let mut th = step_rad;
    while th < PI / 2.0 {
        if f(th) < peak / 2.0 {
            let mut hi = th;
            for _ in 0..60 {
                let mid = (lo + hi) / 2.0;
                if f(mid) < peak / 2.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(lo + hi);
        }
        lo = th;
        th += step_rad;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_wall_index() {
        assert_eq!(
            WallIndex::parse("w", "1.5+0.05i").unwrap(),
            WallIndex {
                n: 1.5,
                kappa: 0.05
            }
        );
        assert_eq!(
            WallIndex::parse("w", " 1 + 2e-3 j").unwrap(),
            WallIndex {
                n: 1.0,
                kappa: 0.002
            }
        );
        assert_eq!(WallIndex::parse("w", "1.33").unwrap().kappa, 0.0);
        assert!(WallIndex::parse("w", "1.5-0.05i").is_err());
        assert!(WallIndex::parse("w", "nan+0.1i").is_err());
        assert!(WallIndex::parse("w", "inf").is_err());
        assert!(WallIndex::parse("w", "x").is_err());
    }

    #[test]
    fn smooth_sizes() {
        assert_eq!(smooth_size(7), 8);
        assert_eq!(smooth_size(97), 100);
        assert_eq!(smooth_size(1), 2);
    }
}
