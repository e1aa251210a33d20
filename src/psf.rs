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
//!   (flat) and its transmitted fraction is exactly Eq. 5 at every distance. On the square
//!   flat lattice the average is separable and uses enough emitter positions that the
//!   support is resolved to a pixel.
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

use std::sync::Arc;

use serde::Serialize;
use thiserror::Error;

use crate::model::{Collimator, Lattice, OpticsSettings, WallIndex};
use crate::optics;
use crate::units::format_length;
use crate::wave::{self, Regime};

/// √3.
const SQRT3: f64 = 1.732_050_807_568_877_2;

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
    /// Average over emitter positions across one lattice period: `phases` positions per axis,
    /// or `None` for an automatic count (enough to resolve the support to a pixel on the
    /// square flat lattice, 8 otherwise).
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

/// The angular response the PSF uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Angular {
    /// Exact ray visibility (Eq. 1–6 hold).
    #[default]
    Geometric,
    /// Ray visibility although the design is not geometric, because the wave table would be
    /// too costly; the reason goes into the notes.
    GeometricFallback(String),
    /// The tabulated wave transmission T(θ).
    Wave(Arc<WaveResponse>),
}

/// Budget of [`angular_response`]: transverse points × steps summed over every propagation.
pub const WAVE_WORK: f64 = 2.0e7;

/// The wave transmission of one hole, tabulated for the PSF (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveResponse {
    /// Wavelengths averaged, nm.
    pub wavelengths_nm: Vec<f64>,
    /// Hole width of the 1D model (across flats for a hexagon), mm.
    pub hole_mm: f64,
    /// Hole length H, mm.
    pub height_mm: f64,
    /// Wall index of the model.
    pub wall_index: WallIndex,
    /// Smallest Fresnel number a²/(λH) over the wavelengths.
    pub fresnel_number: f64,
    /// Regime at that Fresnel number.
    pub regime: Regime,
    /// Table step, degrees.
    pub step_deg: f64,
    /// Mean T(θ) over the wavelengths at θ = k·step (T beyond the last entry: 0).
    pub transmission: Vec<f64>,
    /// T(0) of the table.
    pub transmission_normal: f64,
    /// FWHM of the tabulated T(θ), degrees (linear interpolation); `None` when it stays above
    /// half to the end of the table.
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub acceptance_fwhm_geometric_deg: f64,
}

impl WaveResponse {
    /// T at incidence `theta` (radians, either sign): linear interpolation in the table, 0
    /// beyond it.
    pub fn t(&self, theta: f64) -> f64 {
        let u = theta.abs() / self.step_deg.to_radians();
        let i = u.floor() as usize;
        if i + 1 >= self.transmission.len() {
            return if i + 1 == self.transmission.len() && u == i as f64 {
                self.transmission[i]
            } else {
                0.0
            };
        }
        let f = u - i as f64;
        self.transmission[i] * (1.0 - f) + self.transmission[i + 1] * f
    }

    /// The largest angle of the table, radians.
    pub fn max_angle(&self) -> f64 {
        (self.transmission.len().saturating_sub(1)) as f64 * self.step_deg.to_radians()
    }

    /// The angle where T first falls below `fraction`·T(0), radians (the table's end if never).
    pub fn angle_below(&self, fraction: f64) -> f64 {
        let lim = fraction * self.transmission_normal;
        let step = self.step_deg.to_radians();
        self.transmission
            .iter()
            .position(|&v| v < lim)
            .map_or(self.max_angle(), |k| k as f64 * step)
    }

    /// The one-sentence statement of the approximation, for the JSON, the table and the report.
    pub fn approximation(&self) -> String {
        format!(
            "wave angular response: the far-field PSF is the hole's wave transmission T(θ) mapped to the distance (θ = atan(offset/d) per axis, T(θx)·T(θy), exit-aperture diffraction and the lattice comb averaged out); T from the split-step BPM of a {} × {} slit, walls {}, mean over λ = {} nm ({}, Fresnel number {}); T(0) = {}, acceptance FWHM {} against the geometric {}°",
            format_length(self.hole_mm),
            format_length(self.height_mm),
            self.wall_index,
            self.wavelengths_nm
                .iter()
                .map(|l| crate::units::round_sig(*l, 6).to_string())
                .collect::<Vec<_>>()
                .join(", "),
            self.regime.as_str(),
            crate::units::round_sig(self.fresnel_number, 3),
            crate::units::round_sig(self.transmission_normal, 3),
            self.acceptance_fwhm_deg
                .map_or("above the table".to_string(), |f| format!(
                    "{}°",
                    crate::units::round_sig(f, 4)
                )),
            crate::units::round_sig(self.acceptance_fwhm_geometric_deg, 4)
        )
    }
}

/// The angular response of the collimator `c` for the wavelengths and wall index of
/// `optics`: [`Angular::Geometric`] when every wavelength is in the `geometric` regime, else
/// the tabulated wave transmission (or [`Angular::GeometricFallback`] when the table would
/// cost more than [`WAVE_WORK`]).
pub fn angular_response(c: &Collimator, optics: &OpticsSettings) -> Result<Angular, PsfError> {
    let a = c.hole_width();
    let h = c.height;
    let nf_min = wave::min_fresnel_number(a, h, &optics.wavelengths);
    if optics.wavelengths.is_empty() || wave::regime(nf_min) == Regime::Geometric {
        return Ok(Angular::Geometric);
    }
    let werr = |e: wave::WaveError| bad("wave model", e.to_string(), "the hole's wave model");
    let mut holes = Vec::new();
    let mut per_angle = 0.0;
    for &l in &optics.wavelengths {
        let hole = wave::Hole::new(a, h, l, optics.wall_index).map_err(werr)?;
        match wave::Grid::auto(&hole) {
            Ok(g) => {
                per_angle += (g.points * g.steps) as f64;
                holes.push((hole, g));
            }
            Err(e @ wave::WaveError::GridTooLarge { .. }) => {
                return Ok(Angular::GeometricFallback(format!(
                    "not geometric (Fresnel number {}), but the wave grid is too large for the PSF ({e}): the geometric PSF is shown; `soller wave` gives T(θ)",
                    crate::units::round_sig(nf_min, 3)
                )));
            }
            Err(e) => return Err(werr(e)),
        }
    }
    let geo = wave::geometric_fwhm_rad(a, h);
    let step = (geo / 16.0).max(89f64.to_radians() / 400.0);
    let limit = 89f64.to_radians();
    let fallback = |done: f64| {
        Angular::GeometricFallback(format!(
            "not geometric (Fresnel number {}), but the wave table for the PSF would exceed {} point-steps ({} so far): the geometric PSF is shown; `soller wave` gives T(θ)",
            crate::units::format_sig(nf_min, 3),
            crate::units::format_sig(WAVE_WORK, 3),
            crate::units::format_sig(done, 3)
        ))
    };
    if per_angle * 16.0 > WAVE_WORK {
        return Ok(fallback(per_angle * 16.0));
    }
    use rayon::prelude::*;
    let nl = holes.len() as f64;
    let mut table: Vec<f64> = Vec::new();
    let mut done = 0.0;
    let batch = 16usize;
    let mut k = 0usize;
    loop {
        let ks: Vec<usize> = (k..k + batch)
            .filter(|&i| i as f64 * step <= limit)
            .collect();
        if ks.is_empty() {
            break;
        }
        let jobs: Vec<(usize, usize)> = ks
            .iter()
            .flat_map(|&i| (0..holes.len()).map(move |j| (i, j)))
            .collect();
        let ts: Vec<f64> = jobs
            .par_iter()
            .map(|&(i, j)| {
                wave::propagate(&holes[j].0, &holes[j].1, i as f64 * step).map(|p| p.transmission)
            })
            .collect::<Result<_, _>>()
            .map_err(werr)?;
        done += per_angle * ks.len() as f64;
        let mut stop = false;
        for (m, _) in ks.iter().enumerate() {
            let mean = ts[m * holes.len()..(m + 1) * holes.len()]
                .iter()
                .sum::<f64>()
                / nl;
            table.push(mean);
            if mean < 0.005 * table[0] {
                stop = true;
                break;
            }
        }
        if stop {
            break;
        }
        if done > WAVE_WORK {
            return Ok(fallback(done));
        }
        k += batch;
    }
    let t0 = table[0];
    if !(t0.is_finite() && t0 > 0.0) {
        return Err(bad(
            "wave model",
            format!("T(0) = {t0}"),
            "must be positive and finite",
        ));
    }
    let fwhm = table.iter().position(|&v| v < t0 / 2.0).map(|i| {
        let (t1, t2) = (table[i - 1], table[i]);
        let f = (t1 - t0 / 2.0) / (t1 - t2);
        2.0 * ((i - 1) as f64 + f) * step.to_degrees()
    });
    Ok(Angular::Wave(Arc::new(WaveResponse {
        wavelengths_nm: optics.wavelengths.iter().map(|l| l * 1e6).collect(),
        hole_mm: a,
        height_mm: h,
        wall_index: optics.wall_index,
        fresnel_number: nf_min,
        regime: wave::regime(nf_min),
        step_deg: step.to_degrees(),
        transmission_normal: t0,
        transmission: table,
        acceptance_fwhm_deg: fwhm,
        acceptance_fwhm_geometric_deg: geo.to_degrees(),
    })))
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

/// Figures of a simulated PSF (lengths mm; irradiance in W/mm² for a 1 W/sr emitter).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsfStats {
    /// The design's name.
    pub design: String,
    /// `single emitter` or `cell average`.
    pub mode: String,
    /// Emitter positions per axis averaged (1 for a single emitter).
    pub phases_per_axis: usize,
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

/// A simulated PSF.
#[derive(Debug, Clone, PartialEq)]
pub struct Psf {
    /// Pixels per side.
    pub n: usize,
    /// Pixel size, mm.
    pub pixel: f64,
    /// Irradiance, row-major, row 0 at +v (top of the image), W/mm².
    pub irradiance: Vec<f64>,
    /// Visibility (fraction of emitter positions whose ray passes), same layout.
    pub visibility: Vec<f64>,
    /// Line profile along x through the foot point: (x mm, irradiance W/mm², visibility).
    pub profile: Vec<(f64, f64, f64)>,
    /// The figures.
    pub stats: PsfStats,
}

/// The collimator as the simulation sees it.
#[derive(Debug, Clone, Copy)]
struct Scene {
    lattice: Lattice,
    pitch: f64,
    hole: f64,
    height: f64,
    bend: Option<f64>,
}

impl Scene {
    /// Index of the hole containing coordinate `x` on one axis of the square lattice (holes
    /// centred on multiples of the pitch), or `None` on a wall.
    fn axis_hole(&self, x: f64) -> Option<i64> {
        let i = (x / self.pitch).round();
        ((x - i * self.pitch).abs() < self.hole / 2.0).then_some(i as i64)
    }

    /// The hole containing (u, v), or `None` on a wall.
    fn hole_at(&self, u: f64, v: f64) -> Option<(i64, i64)> {
        match self.lattice {
            Lattice::Square => Some((self.axis_hole(u)?, self.axis_hole(v)?)),
            Lattice::Hexagonal => {
                let w = self.pitch;
                let s = w * SQRT3 / 2.0;
                let j0 = (v / s).floor() as i64;
                let mut best = (f64::INFINITY, 0i64, 0i64, 0.0, 0.0);
                for j in [j0, j0 + 1] {
                    let p = j.rem_euclid(2) as f64;
                    let i = (u / w - p / 2.0).round();
                    for di in [-1.0, 0.0, 1.0] {
                        let cx = (i + di + p / 2.0) * w;
                        let cy = j as f64 * s;
                        let d2 = (u - cx).powi(2) + (v - cy).powi(2);
                        if d2 < best.0 {
                            best = (d2, (i + di) as i64, j, u - cx, v - cy);
                        }
                    }
                }
                let (_, i, j, dx, dy) = best;
                let h = self.hole / 2.0;
                let inside = dx.abs() < h
                    && (dx / 2.0 + dy * SQRT3 / 2.0).abs() < h
                    && (dx / 2.0 - dy * SQRT3 / 2.0).abs() < h;
                inside.then_some((i, j))
            }
        }
    }

    /// The lattice period used for the cell average: (x, y), mm.
    fn period(&self) -> (f64, f64) {
        match self.lattice {
            Lattice::Square => (self.pitch, self.pitch),
            Lattice::Hexagonal => (self.pitch, self.pitch * SQRT3),
        }
    }

    /// Position of (u, v, z) in space (flat: the identity).
    fn map(&self, u: f64, v: f64, z: f64) -> [f64; 3] {
        match self.bend {
            None => [u, v, z],
            Some(r) => {
                let phi = u / r;
                [(r + z) * phi.sin(), v, (r + z) * phi.cos() - r]
            }
        }
    }

    /// Irradiance weight of the ray from emitter `e` to the LC point (u, v) if it passes
    /// the collimator, else `None`. `samples` interior points are tested too (bent
    /// hexagonal lattices).
    fn ray(&self, e: [f64; 3], u: f64, v: f64, samples: usize) -> Option<f64> {
        let h0 = self.hole_at(u, v)?;
        match self.bend {
            None => {
                let d = e[2];
                let t = self.height / d;
                let (qu, qv) = (u + (e[0] - u) * t, v + (e[1] - v) * t);
                if self.hole_at(qu, qv)? != h0 {
                    return None;
                }
                for k in 1..=samples {
                    let s = t * k as f64 / (samples + 1) as f64;
                    if self.hole_at(u + (e[0] - u) * s, v + (e[1] - v) * s) != Some(h0) {
                        return None;
                    }
                }
                let r2 = (e[0] - u).powi(2) + (e[1] - v).powi(2) + d * d;
                Some(d / (r2 * r2.sqrt()))
            }
            Some(r) => {
                let p = self.map(u, v, 0.0);
                let phi = u / r;
                let n = [phi.sin(), 0.0, phi.cos()];
                let dv = [e[0] - p[0], e[1] - p[1], e[2] - p[2]];
                let len2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
                let len = len2.sqrt();
                let cos_inc = (dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2]) / len;
                if cos_inc <= 0.0 {
                    return None;
                }
                // Centre of curvature (0, ·, −r); A = P − C in the xz plane, |A| = |r|.
                let ax = p[0];
                let az = p[2] + r;
                let rs = (r + self.height).abs();
                let dd = dv[0] * dv[0] + dv[2] * dv[2];
                let ad = ax * dv[0] + az * dv[2];
                let c = r * r - rs * rs;
                let disc = ad * ad - dd * c;
                if disc < 0.0 || dd == 0.0 {
                    return None;
                }
                let t = if r > 0.0 {
                    (-ad + disc.sqrt()) / dd
                } else {
                    (-ad - disc.sqrt()) / dd
                };
                if !(t > 0.0 && t <= 1.0) {
                    return None;
                }
                let uv_at = |s: f64| {
                    let q = [p[0] + dv[0] * s, p[1] + dv[1] * s, p[2] + dv[2] * s];
                    let ang = (q[0] / r).atan2((q[2] + r) / r);
                    (r * ang, q[1])
                };
                let (qu, qv) = uv_at(t);
                if self.hole_at(qu, qv)? != h0 {
                    return None;
                }
                for k in 1..=samples {
                    let (su, sv) = uv_at(t * k as f64 / (samples + 1) as f64);
                    if self.hole_at(su, sv) != Some(h0) {
                        return None;
                    }
                }
                Some(cos_inc / len2)
            }
        }
    }

    /// Wave weight of the ray from emitter `e` to the LC point (u, v): nothing on a wall,
    /// else T(θx)·T(θy) with the angles to the local plate normal, times the irradiance
    /// factor cos θ / R²: (transmission weight, irradiance).
    fn wave_ray(&self, e: [f64; 3], u: f64, v: f64, resp: &WaveResponse) -> Option<(f64, f64)> {
        self.hole_at(u, v)?;
        let p = self.map(u, v, 0.0);
        let phi = self.bend.map_or(0.0, |r| u / r);
        let (n, t) = ([phi.sin(), 0.0, phi.cos()], [phi.cos(), 0.0, -phi.sin()]);
        let dv = [e[0] - p[0], e[1] - p[1], e[2] - p[2]];
        let len2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
        let along = dv[0] * n[0] + dv[2] * n[2];
        if along <= 0.0 {
            return None;
        }
        let across = dv[0] * t[0] + dv[2] * t[2];
        let w = resp.t((across / along).atan()) * resp.t((dv[1] / along).atan());
        Some((w, w * along / (len2 * len2.sqrt())))
    }

    /// 1D visibility on the flat square lattice: does the ray from an emitter at x0 (height
    /// d) to landing point x pass along this axis?
    fn pass_1d(&self, x: f64, x0: f64, d: f64) -> bool {
        let xt = x + (x0 - x) * self.height / d;
        match (self.axis_hole(x), self.axis_hole(xt)) {
            (Some(a), Some(b)) => a == b,
            _ => false,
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

/// Phase offsets across one period: `n` evenly spaced midpoints of [−p/2, p/2).
fn phases(n: usize, period: f64) -> Vec<f64> {
    (0..n)
        .map(|k| ((k as f64 + 0.5) / n as f64 - 0.5) * period)
        .collect()
}

/// Simulates the PSF of the collimator `c` (of the design called `name`, which the statistics
/// and the CSV header carry) for `opts`.
pub fn simulate(name: &str, c: &Collimator, opts: &PsfOptions) -> Result<Psf, PsfError> {
    let d = opts.distance;
    if !(d.is_finite() && d > c.height) {
        return Err(bad(
            "distance",
            format_length(d),
            format!(
                "must exceed the collimator height {} (the emitter is above the plate)",
                format_length(c.height)
            ),
        ));
    }
    if let Some(r) = c.bend_radius
        && r < 0.0
        && (r + d).abs() < 1e-12
    {
        return Err(bad(
            "distance",
            format_length(d),
            "an emitter at the centre of curvature of a concave plate sees every hole edge-on",
        ));
    }
    if !(3..=8193).contains(&opts.pixels) {
        return Err(bad("pixels", opts.pixels.to_string(), "must be 3 to 8193"));
    }
    if !(3..=1_000_001).contains(&opts.profile_samples) {
        return Err(bad(
            "profile samples",
            opts.profile_samples.to_string(),
            "must be 3 to 1000001",
        ));
    }
    let scene = Scene {
        lattice: c.lattice,
        pitch: c.pitch,
        hole: c.hole_width(),
        height: c.height,
        bend: c.bend_radius,
    };
    let alpha = c.alpha_deg.to_radians();
    let b = optics::blur_diameter(alpha, d);
    let resp = match &opts.angular {
        Angular::Wave(r) => Some(r.as_ref()),
        _ => None,
    };
    let window = match opts.window {
        Some(w) if w.is_finite() && w > 0.0 => w,
        Some(w) => return Err(bad("window", format!("{w}"), "must be a positive length")),
        // Wave: out to where T falls to 5 % of T(0) (capped at 80°).
        None => match resp {
            Some(r) => 1.4 * b.max(2.0 * d * r.angle_below(0.05).min(80f64.to_radians()).tan()),
            None => 1.4 * b,
        },
    };
    let n = opts.pixels;
    let pixel = window / n as f64;
    let coord = |i: usize, m: usize, width: f64| (i as f64 + 0.5) / m as f64 * width - width / 2.0;
    let separable = c.lattice == Lattice::Square && c.bend_radius.is_none();
    let interior = if c.lattice == Lattice::Hexagonal && c.bend_radius.is_some() {
        6
    } else {
        0
    };
    let (px, py) = scene.period();
    let nph = match opts.mode {
        Mode::Single => 1,
        Mode::CellAverage { phases: Some(k) } => {
            if !(1..=65536).contains(&k) {
                return Err(bad("phases", k.to_string(), "must be 1 to 65536"));
            }
            k
        }
        Mode::CellAverage { phases: None } if separable => {
            // Missing support at each edge ≤ (w / N)·(d / H): keep it under 1/50 pixel, so
            // that pixel quantisation (±½ pixel per edge) dominates.
            let k = (50.0 * c.pitch * d / (c.height * pixel)).ceil();
            k.clamp(16.0, 16384.0) as usize
        }
        Mode::CellAverage { phases: None } => {
            // Non-separable: every pixel tests N² emitter positions; spend about 1.5·10⁶ rays.
            let k = (1.5e6 / (n * n) as f64).sqrt().floor();
            k.clamp(8.0, 64.0) as usize
        }
    };
    let (ph_x, ph_y) = match opts.mode {
        Mode::Single => (vec![0.0], vec![0.0]),
        Mode::CellAverage { .. } => (phases(nph, px), phases(nph, py)),
    };
    let [ou, ov] = opts.offset;

    let mut irr = vec![0.0; n * n];
    let mut vis = vec![0.0; n * n];
    let mut profile = Vec::with_capacity(opts.profile_samples);
    let m = opts.profile_samples;
    let fx;
    let fy;
    let fraction_method;
    if separable {
        let single = opts.mode == Mode::Single;
        let open = scene.hole / scene.pitch;
        let axis = |xs: &[f64], ph: &[f64], o: f64| -> Vec<f64> {
            xs.iter()
                .map(|&xi| match resp {
                    // Wave: on a hole (single) or the open fraction a/w (cell average, exact
                    // over a uniform period), times T at the incidence angle.
                    Some(r) => {
                        let on = if single {
                            f64::from(u8::from(scene.axis_hole(o + xi).is_some()))
                        } else {
                            open
                        };
                        on * r.t((xi.abs() / d).atan())
                    }
                    None => {
                        let k = ph
                            .iter()
                            .filter(|&&p| scene.pass_1d(o + p + xi, o + p, d))
                            .count();
                        k as f64 / ph.len() as f64
                    }
                })
                .collect()
        };
        let xs: Vec<f64> = (0..n).map(|i| coord(i, n, window)).collect();
        let vx = axis(&xs, &ph_x, ou);
        // Row 0 is +v: y decreases down the image.
        let ys: Vec<f64> = xs.iter().rev().copied().collect();
        let vy = axis(&ys, &ph_y, ov);
        for (j, &y) in ys.iter().enumerate() {
            for (i, &x) in xs.iter().enumerate() {
                let v = vx[i] * vy[j];
                let r2 = x * x + y * y + d * d;
                vis[j * n + i] = v;
                irr[j * n + i] = v * d / (r2 * r2.sqrt());
            }
        }
        let pxs: Vec<f64> = (0..m).map(|i| coord(i, m, window)).collect();
        let pv = axis(&pxs, &ph_x, ou);
        let v0 = axis(&[0.0], &ph_y, ov)[0];
        for (i, &x) in pxs.iter().enumerate() {
            let r2 = x * x + d * d;
            let v = pv[i] * v0;
            profile.push((x, v * d / (r2 * r2.sqrt()), v));
        }
        // Per-axis fractions from the fine profile (Eq. 4's lit length over b).
        let step = window / m as f64;
        fx = pv.iter().sum::<f64>() * step / b;
        let pys: Vec<f64> = (0..m).map(|i| coord(i, m, window)).collect();
        fy = axis(&pys, &ph_y, ov).iter().sum::<f64>() * step / b;
        fraction_method = format!(
            "separable square lattice: lit length along each axis over b, from {m} samples"
        );
    } else {
        let emitters: Vec<[f64; 3]> = ph_y
            .iter()
            .flat_map(|&py| ph_x.iter().map(move |&px| (px, py)))
            .map(|(px, py)| scene.map(ou + px, ov + py, d))
            .collect();
        let feet: Vec<(f64, f64)> = ph_y
            .iter()
            .flat_map(|&py| ph_x.iter().map(move |&px| (ou + px, ov + py)))
            .collect();
        let count = emitters.len() as f64;
        let eval = |x: f64, y: f64| -> (f64, f64) {
            let mut w = 0.0;
            let mut k = 0.0;
            for (e, &(fu, fv)) in emitters.iter().zip(&feet) {
                let hit = match resp {
                    Some(r) => scene.wave_ray(*e, fu + x, fv + y, r),
                    None => scene.ray(*e, fu + x, fv + y, interior).map(|wt| (1.0, wt)),
                };
                if let Some((tv, wt)) = hit {
                    w += wt;
                    k += tv;
                }
            }
            (w / count, k / count)
        };
        use rayon::prelude::*;
        let rows: Vec<Vec<(f64, f64)>> = (0..n)
            .into_par_iter()
            .map(|j| {
                let y = -coord(j, n, window);
                (0..n).map(|i| eval(coord(i, n, window), y)).collect()
            })
            .collect();
        for (j, row) in rows.iter().enumerate() {
            for (i, &(w, v)) in row.iter().enumerate() {
                irr[j * n + i] = w;
                vis[j * n + i] = v;
            }
        }
        let pts: Vec<(f64, f64, f64)> = (0..m)
            .into_par_iter()
            .map(|i| {
                let x = coord(i, m, window);
                let (w, v) = eval(x, 0.0);
                (x, w, v)
            })
            .collect();
        profile = pts;
        let f2: f64 = vis.iter().sum::<f64>() * pixel * pixel / (b * b);
        fx = f2.sqrt();
        fy = fx;
        fraction_method = "non-separable lattice or bend: square root of the lit area over b², from the image pixels".into();
    }

    // Support: bounding box of lit pixels (wave: above 5 % of the peak visibility, since T(θ)
    // has no hard edge).
    let lit_min = if resp.is_some() {
        0.05 * vis.iter().copied().fold(0.0, f64::max)
    } else {
        0.0
    };
    let (mut imin, mut imax, mut jmin, mut jmax) = (usize::MAX, 0usize, usize::MAX, 0usize);
    for j in 0..n {
        for i in 0..n {
            if vis[j * n + i] > lit_min {
                imin = imin.min(i);
                imax = imax.max(i);
                jmin = jmin.min(j);
                jmax = jmax.max(j);
            }
        }
    }
    let lit = imin != usize::MAX;
    let (sx, sy) = if lit {
        (
            (imax - imin + 1) as f64 * pixel,
            (jmax - jmin + 1) as f64 * pixel,
        )
    } else {
        (0.0, 0.0)
    };
    let clipped = lit && (imin == 0 || jmin == 0 || imax == n - 1 || jmax == n - 1);
    let gathered: f64 = irr.iter().sum::<f64>() * pixel * pixel;
    let f2 = vis.iter().sum::<f64>() * pixel * pixel / (b * b);
    let half = b / 2.0;
    let omega_support = 4.0 * (half * half / (d * (d * d + 2.0 * half * half).sqrt())).atan();
    let f = optics::transmission_1d(c.pitch, c.wall);
    let na = optics::numerical_aperture(alpha);
    let peak = irr.iter().copied().fold(0.0, f64::max);
    let mut notes = Vec::new();
    match &opts.angular {
        Angular::GeometricFallback(reason) => notes.push(reason.clone()),
        Angular::Wave(r) => {
            notes.push(r.approximation());
            notes.push("wave PSF: visibility is the transmission-weighted open fraction, the support is where it exceeds 5 % of its peak, and the transmitted fractions are the wave analogue of Eq. 4 (T-weighted lit length over Eq. 3's b)".into());
            if separable && matches!(opts.mode, Mode::CellAverage { .. }) {
                notes.push("wave cell average on the flat square lattice: the open fraction a/w per axis is exact, so phases_per_axis is not used".into());
            }
            notes.extend(wave::caveats(r.wall_index).into_iter().skip(1));
            if c.lattice == Lattice::Hexagonal {
                notes.push("hexagonal holes: the wave response of the across-flats width is used along both axes".into());
            }
        }
        Angular::Geometric => {}
    }
    if c.bend_radius.is_some() {
        notes.push(format!(
            "bent plate (r = {}): image coordinates are arc lengths on the LC; Eq. 3 uses the bent α, which the flat-LC formula only approximates",
            format_length(c.bend_radius.unwrap_or(0.0))
        ));
        notes.push(
            "light_gathered_vs_open_plane divides by 2π W, the power an open flat plane receives"
                .into(),
        );
    }
    if interior > 0 {
        notes.push(format!(
            "bent hexagonal lattice: walls are not planes, so each ray is tested at its end points and {interior} interior points"
        ));
    }
    if b > c.outline.smaller_dimension() {
        notes.push(format!(
            "the PSF support b = {} is larger than the plate ({}): the lattice is simulated as unbounded",
            format_length(b),
            format_length(c.outline.smaller_dimension())
        ));
    }
    if !separable && matches!(opts.mode, Mode::CellAverage { .. }) {
        let short = px.max(py) / nph as f64 * d / c.height;
        if short > pixel {
            notes.push(format!(
                "cell average over {nph} × {nph} emitter positions: the support may come out up to {} short at each edge (period / N · d / H); raise --phases to resolve it",
                format_length(short)
            ));
        }
    }
    if clipped {
        notes.push("the lit region touches the image border: enlarge the window".into());
    }
    let stats = PsfStats {
        design: name.to_string(),
        mode: match opts.mode {
            Mode::Single => "single emitter".into(),
            Mode::CellAverage { .. } => "cell average".into(),
        },
        phases_per_axis: nph,
        distance_mm: d,
        offset_mm: opts.offset,
        pixels: n,
        pixel_mm: pixel,
        window_mm: window,
        alpha_deg: c.alpha_deg,
        support_x_mm: sx,
        support_y_mm: sy,
        eq3_blur_diameter_mm: b,
        support_error_pixels: (sx - b) / pixel,
        transmitted_fraction_x: fx,
        transmitted_fraction_y: fy,
        transmitted_fraction_2d: f2,
        eq5_transmission_1d: f,
        fraction_method,
        gathered_w: gathered,
        light_gathered_vs_open_plane: gathered / (2.0 * std::f64::consts::PI),
        light_gathered_vs_open_support: gathered / omega_support,
        eq6_light_gathering: optics::light_gathering(na, f),
        peak_irradiance_w_per_mm2: peak,
        clipped,
        angular_response: match &opts.angular {
            Angular::Wave(_) => "wave",
            Angular::GeometricFallback(_) => "geometric-fallback",
            Angular::Geometric => "geometric",
        },
        approximation: resp.map(WaveResponse::approximation),
        wave_fwhm_at_distance_mm: resp
            .and_then(|r| r.acceptance_fwhm_deg)
            .map(|f| 2.0 * d * (f.to_radians() / 2.0).tan()),
        notes,
        units: PsfUnits {
            length: "mm",
            irradiance: "W/mm² for a 1 W/sr isotropic emitter",
            angle: "deg",
        },
    };
    Ok(Psf {
        n,
        pixel,
        irradiance: irr,
        visibility: vis,
        profile,
        stats,
    })
}

impl Psf {
    /// The image as a PNG, grey, `bits` = 8 or 16 per pixel, white = the peak irradiance,
    /// linear. Deterministic (no time chunks).
    pub fn png(&self, bits: u8) -> Result<Vec<u8>, PsfError> {
        let peak = self.stats.peak_irradiance_w_per_mm2;
        let scale = |v: f64, max: f64| {
            if peak > 0.0 {
                (v / peak * max).round().clamp(0.0, max)
            } else {
                0.0
            }
        };
        let mut data = Vec::with_capacity(self.n * self.n * 2);
        let depth = if bits == 16 {
            for &v in &self.irradiance {
                data.extend_from_slice(&(scale(v, 65535.0) as u16).to_be_bytes());
            }
            png::BitDepth::Sixteen
        } else {
            for &v in &self.irradiance {
                data.push(scale(v, 255.0) as u8);
            }
            png::BitDepth::Eight
        };
        let mut out = Vec::new();
        {
            let side = u32::try_from(self.n).map_err(|e| PsfError::Png(e.to_string()))?;
            let mut enc = png::Encoder::new(&mut out, side, side);
            enc.set_color(png::ColorType::Grayscale);
            enc.set_depth(depth);
            let mut w = enc
                .write_header()
                .map_err(|e| PsfError::Png(e.to_string()))?;
            w.write_image_data(&data)
                .map_err(|e| PsfError::Png(e.to_string()))?;
            w.finish().map_err(|e| PsfError::Png(e.to_string()))?;
        }
        Ok(out)
    }

    /// The line profile as CSV: a comment line with the units, a header, one row per sample.
    pub fn profile_csv(&self) -> String {
        use std::fmt::Write;
        let s = &self.stats;
        let mut out = format!(
            "# soller PSF line profile along x through the emitter's foot point; design {}, d = {} mm, {}; irradiance in W/mm2 for a 1 W/sr emitter\nx_mm,irradiance_w_per_mm2,visibility\n",
            s.design, s.distance_mm, s.mode
        );
        for &(x, w, v) in &self.profile {
            let _ = writeln!(out, "{x:.9e},{w:.9e},{v:.9e}");
        }
        out
    }

    /// The three output files in memory, by file name: `psf.png` (16-bit grey),
    /// `psf-profile.csv` and `psf.json`. The caller stages them.
    pub fn files(&self) -> Result<Vec<(&'static str, Vec<u8>)>, PsfError> {
        let mut j =
            serde_json::to_string_pretty(&self.stats).map_err(|e| PsfError::Json(e.to_string()))?;
        j.push('\n');
        Ok(vec![
            ("psf.png", self.png(16)?),
            ("psf-profile.csv", self.profile_csv().into_bytes()),
            ("psf.json", j.into_bytes()),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_hole_lookup() {
        let s = Scene {
            lattice: Lattice::Hexagonal,
            pitch: 1.0,
            hole: 0.8,
            height: 1.0,
            bend: None,
        };
        assert_eq!(s.hole_at(0.0, 0.0), Some((0, 0)));
        assert_eq!(s.hole_at(0.39, 0.0), Some((0, 0)));
        assert_eq!(s.hole_at(0.41, 0.0), None); // past the flat
        assert_eq!(s.hole_at(1.0, 0.0), Some((1, 0)));
        // Row 1 is shifted by half a pitch.
        assert_eq!(s.hole_at(0.5, SQRT3 / 2.0), Some((0, 1)));
        assert_eq!(s.hole_at(0.0, SQRT3 / 2.0), None);
    }

    #[test]
    fn bent_map_is_flat_at_apex() {
        let s = Scene {
            lattice: Lattice::Square,
            pitch: 1.0,
            hole: 0.5,
            height: 1.0,
            bend: Some(-100.0),
        };
        let p = s.map(0.0, 0.0, 3.0);
        assert!((p[2] - 3.0).abs() < 1e-12 && p[0].abs() < 1e-12);
        // Concave: the LC rises away from the apex.
        assert!(s.map(10.0, 0.0, 0.0)[2] > 0.0);
    }
}
