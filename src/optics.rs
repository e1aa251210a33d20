//! The paper's optics as pure functions (Koppelhuber & Bimber 2017, Eq. 1–6, the diffraction
//! criterion and the pinhole comparison), and the report that `soller optics` prints.
//!
//! # Design
//!
//! * No I/O and no global state: every function takes lengths in **millimetres** and angles
//!   in **radians** (names ending in `_rad`/`_deg` say which), and returns a value or an
//!   [`OpticsError`]. Degrees appear only in [`OpticsReport`].
//! * Symbols follow the paper: H height, w pitch, g wall, a = w − g hole width, κ = 1/r the
//!   signed curvature of the LC side (κ > 0 convex, holes widen toward the scene), W the width
//!   along the bend, d the distance of a point emitter from the LC plane, λ the wavelength.
//! * Eq. 4 is implemented independently of its closed form (Eq. 5) by an exact 1D ray count
//!   ([`ray_count_1d`]): interval arithmetic over the holes under the PSF support, no sampling
//!   and no randomness. [`ray_count_1d_sampled`] is a brute-force cross-check.
//! * The report never contains NaN or infinity: non-finite results are errors.

use serde::{Serialize, Serializer};
use thiserror::Error;

use crate::model::{Collimator, OpticsSettings, Outline};
use crate::units::{format_length, format_number, round_sig};
use crate::wave::{self, Regime, WallIndex};

/// Errors when the optics of a geometry are undefined.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OpticsError {
    /// The bend is too tight for the hole: |a·κ/2| ≥ 1 (Eq. 1's square root is undefined).
    #[error(
        "bend radius {radius}: |a·κ/2| = {value} must be < 1 for hole width {hole} (Eq. 1); use a radius larger than {min_radius} in magnitude"
    )]
    HoleTooWideForBend {
        /// The bend radius, formatted.
        radius: String,
        /// |a·κ/2|.
        value: String,
        /// The hole width, formatted.
        hole: String,
        /// The smallest |r| allowed (a/2), formatted.
        min_radius: String,
    },
    /// a² + a²·H·κ + H² ≤ 0 (Eq. 1's denominator), or the concave radius is not larger than H.
    #[error("bend radius {radius}: {reason}")]
    BadBend {
        /// The bend radius, formatted.
        radius: String,
        /// What is wrong.
        reason: String,
    },
    /// A dimension is not a positive finite number, or wall ≥ pitch.
    #[error("{field} = {value}: {limit}")]
    InvalidInput {
        /// The quantity, e.g. `wall`.
        field: String,
        /// Its value, formatted.
        value: String,
        /// The rule it breaks.
        limit: String,
    },
    /// A result came out non-finite (reported rather than printed as null).
    #[error("{what} is not finite for this geometry")]
    NotFinite {
        /// The quantity.
        what: String,
    },
}

pub use crate::model::{DEFAULT_DISTANCES, DEFAULT_WAVELENGTHS, HoleShape};

fn positive(field: &str, v: f64) -> Result<(), OpticsError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(OpticsError::InvalidInput {
            field: field.into(),
            value: format!("{v}"),
            limit: "must be a positive finite length".into(),
        })
    }
}

/// Hole width a = w − g, mm; errors unless 0 < g < w.
pub fn hole_width(pitch: f64, wall: f64) -> Result<f64, OpticsError> {
    positive("pitch", pitch)?;
    positive("wall", wall)?;
    if wall >= pitch {
        return Err(OpticsError::InvalidInput {
            field: "wall".into(),
            value: format_length(wall),
            limit: format!("must be less than the pitch {}", format_length(pitch)),
        });
    }
    Ok(pitch - wall)
}

/// Checks that curvature κ (1/mm, signed) is admissible for hole `hole` and height `height`:
/// a² + a²·H·κ + H² > 0, |a·κ/2| < 1 and, for κ < 0, |r| > H (checked in that order). Returns κ.
///
/// Note: a non-positive denominator implies |a·κ/2| ≥ 1 (it needs |κ| > (a² + H²)/(a²H) ≥ 2/a
/// because (a − H)² ≥ 0), and |r| > H implies a positive denominator, so the three rules
/// overlap; each is reported with its own message.
pub fn check_bend(height: f64, hole: f64, curvature: f64) -> Result<f64, OpticsError> {
    if curvature == 0.0 {
        return Ok(0.0);
    }
    let radius = format_length(1.0 / curvature);
    if !curvature.is_finite() {
        return Err(OpticsError::BadBend {
            radius,
            reason: "curvature is not finite".into(),
        });
    }
    let den = hole * hole + hole * hole * height * curvature + height * height;
    if den <= 0.0 {
        return Err(OpticsError::BadBend {
            radius,
            reason: format!(
                "a² + a²·H·κ + H² = {} mm² must be > 0 (Eq. 1)",
                round_sig(den, 6)
            ),
        });
    }
    let s = (hole * curvature / 2.0).abs();
    if s >= 1.0 {
        return Err(OpticsError::HoleTooWideForBend {
            radius,
            value: format!("{}", round_sig(s, 6)),
            hole: format_length(hole),
            min_radius: format_length(hole / 2.0),
        });
    }
    if curvature < 0.0 && 1.0 / curvature.abs() <= height {
        return Err(OpticsError::BadBend {
            radius,
            reason: format!(
                "a concave bend needs |r| > H = {} (the scene side would pass through the centre of curvature)",
                format_length(height)
            ),
        });
    }
    Ok(curvature)
}

/// **Eq. 1**, collimation angle with curvature, in radians:
/// α = 2·arccos( H·sqrt(1 − (a·κ/2)²) / sqrt(a² + a²·H·κ + H²) ), κ = 1/r signed
/// (κ = 0 gives the flat α = 2·atan(a/H)).
///
/// Errors when |a·κ/2| ≥ 1, a² + a²·H·κ + H² ≤ 0, or κ < 0 with |r| ≤ H.
///
/// ```
/// // The paper's printed prototype: H = 6 mm, a = 1.6 − 0.8 mm gives α = 15.19°.
/// let a = soller::optics::alpha_rad(6.0, 0.8, 0.0).unwrap();
/// assert!((a.to_degrees() - 15.19).abs() < 0.005);
/// // Bent convex (r = 100 mm), the angle opens up a little (Fig. 9).
/// assert!(soller::optics::alpha_rad(6.0, 0.8, 0.01).unwrap() > a);
/// ```
pub fn alpha_rad(height: f64, hole: f64, curvature: f64) -> Result<f64, OpticsError> {
    positive("height", height)?;
    positive("hole width", hole)?;
    let k = check_bend(height, hole, curvature)?;
    if k == 0.0 {
        return Ok(alpha_flat_rad(height, hole));
    }
    let num = height * (1.0 - (hole * k / 2.0).powi(2)).sqrt();
    let den = (hole * hole + hole * hole * height * k + height * height).sqrt();
    let c = (num / den).clamp(-1.0, 1.0);
    let a = 2.0 * c.acos();
    if a.is_finite() {
        Ok(a)
    } else {
        Err(OpticsError::NotFinite {
            what: "alpha".into(),
        })
    }
}

/// **Eq. 1 with κ = 0**, flat collimation angle in radians: α₀ = 2·atan(a/H).
pub fn alpha_flat_rad(height: f64, hole: f64) -> f64 {
    2.0 * (hole / height).atan()
}

/// **Eq. 2**, bend angle in radians: β = W·κ (W the width along the bend, mm; κ in 1/mm).
pub fn beta_rad(width: f64, curvature: f64) -> f64 {
    width * curvature
}

/// **Eq. 2**, field of view in radians: FOV = α + |β|.
///
/// The paper writes α + β for a convex bend (β > 0). A hole at arc position s along the bend
/// looks along s·κ and accepts ±α/2 about it, so the directions seen span |W·κ| + α for
/// either sign of κ; for a concave bend (β < 0) the cone axes converge towards the centre of
/// curvature and cross there, but the angular range is the same. Using |β| keeps the FOV
/// positive (α + β would go negative for a strongly concave plate).
pub fn fov_rad(alpha: f64, beta: f64) -> f64 {
    alpha + beta.abs()
}

/// **Eq. 3**, blur diameter b = 2·tan(α/2)·d (mm): the *full base width* of the PSF support of
/// a point at distance d from the LC plane.
pub fn blur_diameter(alpha: f64, distance: f64) -> f64 {
    2.0 * (alpha / 2.0).tan() * distance
}

/// Full width at half maximum of the 1D PSF, ≈ b/2 (the profile is about triangular; Eq. 3
/// gives the base width b).
pub fn blur_fwhm(alpha: f64, distance: f64) -> f64 {
    blur_diameter(alpha, distance) / 2.0
}

/// **Eq. 5**, transmitted fraction in 1D: f = (w − g)/(2·w).
pub fn transmission_1d(pitch: f64, wall: f64) -> f64 {
    (pitch - wall) / (2.0 * pitch)
}

/// **Eq. 4** by an exact 1D ray count: the fraction of the PSF support (width b, Eq. 3) on the
/// LC plane that a point emitter reaches through the holes without touching a wall.
///
/// Model: a flat plate occupies 0 ≤ z ≤ H above the LC plane z = 0; walls of thickness g are
/// centred on x = k·w, holes span [k·w + g/2, (k+1)·w − g/2]. The emitter sits at
/// (`emitter_x`, d), d > H. The ray to a landing point x crosses the top at
/// x_H = x₀ + (x − x₀)·(d − H)/d; it passes iff x and x_H lie in the same hole (holes are
/// convex slabs). For each hole the passing landing points form an interval, so the measure
/// is a sum of interval intersections — exact, no sampling. Returns that measure / b.
///
/// Far from the plate this is (w − g)/(2w) (Eq. 5); close to it, it depends on where the
/// emitter sits relative to the lattice. Averaged over `emitter_x` across one pitch it equals
/// Eq. 5 for every d > H.
pub fn ray_count_1d(
    height: f64,
    pitch: f64,
    wall: f64,
    distance: f64,
    emitter_x: f64,
) -> Result<f64, OpticsError> {
    let (s, b, lo, hi) = ray_setup(height, pitch, wall, distance, emitter_x)?;
    let x0 = emitter_x;
    // The support spans b/w holes, which grows without bound as H → 0 (α → 180°): past
    // `RAY_COUNT_LOOP_MAX` holes the sum is taken in closed form (same model, same value).
    if (hi - lo) / pitch > RAY_COUNT_LOOP_MAX {
        return Ok(ray_count_1d_closed(height, pitch, wall, distance, x0) / b);
    }
    let k0 = (lo / pitch).floor() as i64 - 1;
    let k1 = (hi / pitch).floor() as i64 + 1;
    let mut passed = 0.0;
    for k in k0..=k1 {
        let l = k as f64 * pitch + wall / 2.0;
        let r = (k + 1) as f64 * pitch - wall / 2.0;
        // Landing points whose crossing of the top (x_H) lies in [l, r].
        let l_top = x0 + (l - x0) / s;
        let r_top = x0 + (r - x0) / s;
        let from = l.max(l_top).max(lo);
        let to = r.min(r_top).min(hi);
        if to > from {
            passed += to - from;
        }
    }
    Ok(passed / b)
}

/// Holes in the PSF support past which [`ray_count_1d`] sums in closed form.
const RAY_COUNT_LOOP_MAX: f64 = 10_000.0;

/// The passing measure of [`ray_count_1d`] (not yet divided by b) as arithmetic series.
///
/// With t = H/(d − H), a hole whose near edge lies u beyond the emitter's foot x₀ passes the
/// landing points [l + u·t, r], of length max(0, a − u·t) (mirrored on the left); the hole
/// over x₀, if any, passes all of its width a. Every passing interval lies inside the
/// support (u·t < a implies r − x₀ < a·d/H = b/2), so no clipping is needed. The near edges
/// are u₀, u₀ + w, …, so each side is n·a − t·(n·u₀ + w·n(n − 1)/2) over the n holes with
/// u < a/t.
fn ray_count_1d_closed(height: f64, pitch: f64, wall: f64, distance: f64, x0: f64) -> f64 {
    let a = pitch - wall;
    let t = height / (distance - height);
    let reach = a / t;
    let side = |u0: f64| -> f64 {
        if u0 >= reach {
            return 0.0;
        }
        let n = ((reach - u0) / pitch).floor() + 1.0;
        n * a - t * (n * u0 + pitch * n * (n - 1.0) / 2.0)
    };
    // Right: the first hole whose left edge l = k·w + g/2 lies beyond x₀.
    let k_right = ((x0 - wall / 2.0) / pitch).floor() + 1.0;
    let u_right = k_right * pitch + wall / 2.0 - x0;
    // Left: the last hole whose right edge r = (m + 1)·w − g/2 lies before x₀.
    let m_left = ((x0 + wall / 2.0) / pitch).ceil() - 2.0;
    let u_left = x0 - ((m_left + 1.0) * pitch - wall / 2.0);
    // The hole k_right − 1 lies over x₀ when its right edge is at or past x₀.
    let over = (k_right * pitch - wall / 2.0 >= x0) as u8 as f64 * a;
    side(u_right) + side(u_left) + over
}

/// **Eq. 4** by brute force: `rays` landing points evenly spaced (midpoints) over the PSF
/// support; each ray is tested against the lattice at the bottom and the top of the plate.
/// Same model as [`ray_count_1d`]; converges to it as `rays` grows.
pub fn ray_count_1d_sampled(
    height: f64,
    pitch: f64,
    wall: f64,
    distance: f64,
    emitter_x: f64,
    rays: usize,
) -> Result<f64, OpticsError> {
    let (s, _b, lo, hi) = ray_setup(height, pitch, wall, distance, emitter_x)?;
    let rays = rays.max(1);
    let hole = |x: f64| -> Option<i64> {
        // Shift so that holes start at g/2 past a wall centre.
        let k = (x / pitch).floor();
        let u = x - k * pitch;
        (u > wall / 2.0 && u < pitch - wall / 2.0).then_some(k as i64)
    };
    let mut hit = 0usize;
    for i in 0..rays {
        let x = lo + (hi - lo) * (i as f64 + 0.5) / rays as f64;
        let x_top = emitter_x + (x - emitter_x) * s;
        if let (Some(k), Some(k_top)) = (hole(x), hole(x_top))
            && k == k_top
        {
            hit += 1;
        }
    }
    Ok(hit as f64 / rays as f64)
}

fn ray_setup(
    height: f64,
    pitch: f64,
    wall: f64,
    distance: f64,
    emitter_x: f64,
) -> Result<(f64, f64, f64, f64), OpticsError> {
    positive("height", height)?;
    let a = hole_width(pitch, wall)?;
    if !(distance.is_finite() && distance > height) {
        return Err(OpticsError::InvalidInput {
            field: "distance".into(),
            value: format_length(distance),
            limit: format!(
                "must exceed the height {} (the emitter is above the plate)",
                format_length(height)
            ),
        });
    }
    if !emitter_x.is_finite() {
        return Err(OpticsError::NotFinite {
            what: "emitter position".into(),
        });
    }
    let s = (distance - height) / distance;
    let b = blur_diameter(alpha_flat_rad(height, a), distance);
    Ok((s, b, emitter_x - b / 2.0, emitter_x + b / 2.0))
}

/// x position of the centre of a hole in the lattice used by [`ray_count_1d`] (the hole
/// between the walls at 0 and w): w/2.
pub fn hole_centre_x(pitch: f64) -> f64 {
    pitch / 2.0
}

/// **Eq. 6**, numerical aperture NA = η·sin(α/2) with η = 1 (air).
pub fn numerical_aperture(alpha: f64) -> f64 {
    (alpha / 2.0).sin()
}

/// **Eq. 6**, light-gathering ability L ≈ (NA·f)², exact (no rounding).
pub fn light_gathering(na: f64, f: f64) -> f64 {
    (na * f).powi(2)
}

/// **Eq. 6** as the paper prints it: NA·f rounded to three decimals, then squared
/// (prototype: 0.03304 → 0.033² = 0.001089).
pub fn light_gathering_paper(na: f64, f: f64) -> f64 {
    let nf = (na * f * 1000.0).round() / 1000.0;
    nf * nf
}

/// Upper bound of Eq. 6 as g → 0 (f → 1/2): L < NA²/4.
pub fn light_gathering_bound(na: f64) -> f64 {
    na * na / 4.0
}

/// 2D open-area fraction of the plate (area of holes / area of plate), a different quantity
/// from f: square holes in a square lattice and hexagonal holes in a hexagonal lattice are
/// both similar to their unit cell (the Voronoi cell of a triangular lattice of pitch w is a
/// regular hexagon w across flats, the hole is a hexagon a across flats), so both give
/// (a/w)²; round holes of diameter a in a square lattice give (π/4)·(a/w)².
pub fn open_area_fraction(pitch: f64, wall: f64, shape: HoleShape) -> f64 {
    let r = ((pitch - wall) / pitch).powi(2);
    match shape {
        HoleShape::Square | HoleShape::Hexagon => r,
        HoleShape::Circle => std::f64::consts::FRAC_PI_4 * r,
    }
}

/// The paper's diffraction cut-off (lowest mode of a round waveguide, TE11): the hole must be
/// wider than 3.68·λ/(2π) ≈ 0.586·λ. Returns that width (same unit as λ).
pub fn paper_cutoff(wavelength: f64) -> f64 {
    3.68 * wavelength / (2.0 * std::f64::consts::PI)
}

/// Lowest-mode cut-off width for the hole shape: square holes (TE10 of a square guide) need
/// a > λ/2; round and hexagonal holes use the paper's round-guide criterion 3.68·λ/(2π)
/// (for a hexagon, a is its width across flats, i.e. its inscribed circle: conservative).
pub fn mode_cutoff(wavelength: f64, shape: HoleShape) -> f64 {
    match shape {
        HoleShape::Square => wavelength / 2.0,
        HoleShape::Hexagon | HoleShape::Circle => paper_cutoff(wavelength),
    }
}

/// Optimal pinhole diameter at distance d (Section 2): sqrt(2.44·λ·d), for comparison.
pub fn pinhole_diameter(wavelength: f64, distance: f64) -> f64 {
    (2.44 * wavelength * distance).sqrt()
}

/// What the report is computed from (millimetres).
#[derive(Debug, Clone, PartialEq)]
pub struct OpticsInput {
    /// Height H.
    pub height: f64,
    /// Pitch w.
    pub pitch: f64,
    /// Wall g.
    pub wall: f64,
    /// Signed bend radius r of the LC side; `None` when flat.
    pub bend_radius: Option<f64>,
    /// Width W along the bend (for β, Eq. 2); `None` when not given (then β = 0).
    pub width: Option<f64>,
    /// Hole shape.
    pub hole: HoleShape,
    /// Wavelengths for the diffraction check.
    pub wavelengths: Vec<f64>,
    /// Emitter distances from the LC plane for the blur, ray-count and pinhole tables.
    pub distances: Vec<f64>,
}

/// Serialises an `f64` rounded to 12 significant digits; refuses non-finite values.
fn ser_f64<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if !x.is_finite() {
        return Err(serde::ser::Error::custom("non-finite number in report"));
    }
    s.serialize_f64(round_sig(*x, 12))
}

fn ser_opt_f64<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match x {
        Some(v) => ser_f64(v, s),
        None => s.serialize_none(),
    }
}

/// The inputs as echoed in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportInputs {
    /// H, mm.
    #[serde(serialize_with = "ser_f64")]
    pub height_mm: f64,
    /// w, mm.
    #[serde(serialize_with = "ser_f64")]
    pub pitch_mm: f64,
    /// g, mm.
    #[serde(serialize_with = "ser_f64")]
    pub wall_mm: f64,
    /// a = w − g, mm.
    #[serde(serialize_with = "ser_f64")]
    pub hole_mm: f64,
    /// Signed bend radius, mm; null when flat.
    #[serde(serialize_with = "ser_opt_f64")]
    pub bend_radius_mm: Option<f64>,
    /// Curvature κ = 1/r, 1/mm; 0 when flat.
    #[serde(serialize_with = "ser_f64")]
    pub curvature_per_mm: f64,
    /// Width along the bend, mm; null when not given.
    #[serde(serialize_with = "ser_opt_f64")]
    pub width_mm: Option<f64>,
    /// Hole shape.
    pub hole_shape: HoleShape,
}

/// One row of the blur table (Eq. 3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BlurRow {
    /// Emitter distance from the LC plane, mm.
    #[serde(serialize_with = "ser_f64")]
    pub distance_mm: f64,
    /// PSF base width b = 2·tan(α/2)·d, mm.
    #[serde(serialize_with = "ser_f64")]
    pub diameter_mm: f64,
    /// FWHM ≈ b/2, mm.
    #[serde(serialize_with = "ser_f64")]
    pub fwhm_mm: f64,
}

/// One row of the diffraction check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffractionRow {
    /// λ, nm.
    #[serde(serialize_with = "ser_f64")]
    pub wavelength_nm: f64,
    /// The paper's cut-off width 3.68·λ/(2π), µm.
    #[serde(serialize_with = "ser_f64")]
    pub paper_cutoff_um: f64,
    /// Lowest-mode cut-off width for the hole shape, µm.
    #[serde(serialize_with = "ser_f64")]
    pub mode_cutoff_um: f64,
    /// Hole width a, µm.
    #[serde(serialize_with = "ser_f64")]
    pub hole_um: f64,
    /// True when the hole is wider than both cut-offs.
    pub ok: bool,
}

/// One row of the wave-optics check ([`crate::wave`]): the regime of one wavelength (and, for
/// hexagonal holes, one direction across the hole).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveRow {
    /// λ, nm.
    #[serde(serialize_with = "ser_f64")]
    pub wavelength_nm: f64,
    /// For hexagonal holes `across flats` or `across corners`; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<&'static str>,
    /// The hole width the 1D model uses, µm.
    #[serde(serialize_with = "ser_f64")]
    pub hole_um: f64,
    /// Fresnel number a²/(λH).
    #[serde(serialize_with = "ser_f64")]
    pub fresnel_number: f64,
    /// Diffraction half-angle λ/a, degrees.
    #[serde(serialize_with = "ser_f64")]
    pub diffraction_half_angle_deg: f64,
    /// T(0): power leaving the exit over power incident on the entrance, normal incidence.
    #[serde(serialize_with = "ser_f64")]
    pub transmission_normal: f64,
    /// FWHM of T(θ), degrees; null when T stays above half up to 89°.
    #[serde(serialize_with = "ser_opt_f64")]
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    #[serde(serialize_with = "ser_f64")]
    pub acceptance_fwhm_geometric_deg: f64,
    /// Geometric collimation angle along this direction, 2·atan(a/H) with the row's hole
    /// width (flat Eq. 1): for a hexagon across flats and across corners (2a/√3), degrees.
    #[serde(serialize_with = "ser_f64")]
    pub alpha_geometric_deg: f64,
    /// `geometric`, `transitional` or `diffraction-limited` (by Fresnel number).
    pub regime: Regime,
    /// `simulation` (the wave model ran) or `geometric` (N_F ≥ 50: geometric values).
    pub source: &'static str,
}

/// One row of the ray-count table (Eq. 4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayCountRow {
    /// Emitter distance from the LC plane, mm (emitter above the centre of a hole).
    #[serde(serialize_with = "ser_f64")]
    pub distance_mm: f64,
    /// Transmitted fraction from the exact 1D ray count (flat plate).
    #[serde(serialize_with = "ser_f64")]
    pub transmission_1d: f64,
}

/// One row of the pinhole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PinholeRow {
    /// λ, nm.
    #[serde(serialize_with = "ser_f64")]
    pub wavelength_nm: f64,
    /// Distance, mm.
    #[serde(serialize_with = "ser_f64")]
    pub distance_mm: f64,
    /// Optimal pinhole diameter sqrt(2.44·λ·d), mm.
    #[serde(serialize_with = "ser_f64")]
    pub diameter_mm: f64,
}

/// Every optical figure of a collimator; serialises to the object `soller optics --json`
/// prints. Angles in degrees, lengths in the unit named by the key suffix, fractions bare.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OpticsReport {
    /// The geometry evaluated.
    pub inputs: ReportInputs,
    /// Eq. 1 with curvature, degrees.
    #[serde(serialize_with = "ser_f64")]
    pub alpha_deg: f64,
    /// Eq. 1 with κ = 0, degrees.
    #[serde(serialize_with = "ser_f64")]
    pub alpha_flat_deg: f64,
    /// Hexagonal holes only: Eq. 1 (with the curvature) across the hexagon's corners, the
    /// width a_c = 2a/√3 (a is across flats), degrees; absent for other shapes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_corners_deg: Option<f64>,
    /// Eq. 2 β = W·κ, degrees (0 when flat or when no width was given).
    #[serde(serialize_with = "ser_f64")]
    pub beta_deg: f64,
    /// Eq. 2 FOV = α + |β|, degrees (see [`fov_rad`]).
    #[serde(serialize_with = "ser_f64")]
    pub fov_deg: f64,
    /// Eq. 6 NA = sin(α/2).
    #[serde(serialize_with = "ser_f64")]
    pub numerical_aperture: f64,
    /// Eq. 5 f = (w − g)/(2w).
    #[serde(serialize_with = "ser_f64")]
    pub transmission_1d: f64,
    /// 2D open-area fraction (a/w)² (square, hexagon) or (π/4)(a/w)² (circle).
    #[serde(serialize_with = "ser_f64")]
    pub open_area_fraction: f64,
    /// Eq. 6 L = (NA·f)², exact.
    #[serde(serialize_with = "ser_f64")]
    pub light_gathering: f64,
    /// Eq. 6 as the paper prints it: round(NA·f, 3)².
    #[serde(serialize_with = "ser_f64")]
    pub light_gathering_paper: f64,
    /// NA²/4, the bound of L as g → 0.
    #[serde(serialize_with = "ser_f64")]
    pub light_gathering_bound: f64,
    /// Eq. 3 per distance.
    pub blur: Vec<BlurRow>,
    /// Eq. 4 by exact ray count per distance (flat plate, emitter above a hole centre).
    pub ray_count: Vec<RayCountRow>,
    /// Diffraction check per wavelength: the paper's waveguide cut-off criterion.
    pub diffraction: Vec<DiffractionRow>,
    /// Wall index n + iκ of the wave model.
    pub wall_index: WallIndex,
    /// Wave-optics regime per wavelength (and per direction for hexagons).
    pub wave: Vec<WaveRow>,
    /// One warning per row that is not geometric, or whose simulated acceptance departs
    /// from geometry by more than 10 %; empty when Eq. 1–6 hold.
    pub wave_warnings: Vec<String>,
    /// Optimal pinhole diameters per wavelength and distance.
    pub pinhole: Vec<PinholeRow>,
    /// Units of the keys: always `{"length": "mm", "angle": "deg"}` unless suffixed.
    pub units: ReportUnits,
}

/// The units used in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportUnits {
    /// "mm".
    pub length: &'static str,
    /// "deg".
    pub angle: &'static str,
}

fn finite(what: &str, x: f64) -> Result<f64, OpticsError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(OpticsError::NotFinite { what: what.into() })
    }
}

/// Computes every figure of [`OpticsReport`] for `input`, with black-resin walls
/// ([`WallIndex::BLACK_RESIN`]) for the wave model.
pub fn report(input: &OpticsInput) -> Result<OpticsReport, OpticsError> {
    report_with_wall(input, WallIndex::BLACK_RESIN)
}

/// The wave rows of a hole: per wavelength (and per direction for hexagons) the Fresnel
/// number, the regime, and T(0) and the acceptance FWHM — simulated where N_F <
/// [`wave::NF_SIMULATE`] and the grid is at most [`SUMMARY_WORK`], geometric (labelled so)
/// beyond. The wave model is the flat hole
/// even for a bent plate; round holes are modelled as a slit of their diameter.
pub fn wave_rows(
    height: f64,
    hole: f64,
    shape: HoleShape,
    wavelengths: &[f64],
    wall: WallIndex,
) -> Result<Vec<WaveRow>, OpticsError> {
    use rayon::prelude::*;
    let widths: Vec<(Option<&'static str>, f64)> = match shape {
        HoleShape::Hexagon => {
            let (f, c) = wave::hexagon_widths(hole);
            vec![(Some("across flats"), f), (Some("across corners"), c)]
        }
        _ => vec![(None, hole)],
    };
    let cases: Vec<(f64, Option<&'static str>, f64)> = wavelengths
        .iter()
        .flat_map(|&l| widths.iter().map(move |&(d, a)| (l, d, a)))
        .collect();
    cases
        .par_iter()
        .map(|&(l, direction, a)| {
            positive("wavelength", l)?;
            let nf = wave::fresnel_number(a, height, l);
            let geo = wave::geometric_fwhm_rad(a, height).to_degrees();
            let simulated = if nf < wave::NF_SIMULATE {
                let h = wave::Hole::new(a, height, l, wall).map_err(wave_error)?;
                match wave::Grid::auto(&h) {
                    Ok(g) if (g.points * g.steps) as f64 <= SUMMARY_WORK => {
                        Some(wave::acceptance_on(&h, &g).map_err(wave_error)?)
                    }
                    Ok(_) | Err(wave::WaveError::GridTooLarge { .. }) => None,
                    Err(e) => return Err(wave_error(e)),
                }
            } else {
                None
            };
            let (t0, fwhm, source) = match simulated {
                Some(acc) => (acc.transmission_normal, acc.fwhm_deg, "simulation"),
                None => (1.0, Some(geo), "geometric"),
            };
            Ok(WaveRow {
                wavelength_nm: l * 1e6,
                direction,
                hole_um: a * 1e3,
                fresnel_number: finite("Fresnel number", nf)?,
                diffraction_half_angle_deg: finite(
                    "diffraction half-angle",
                    wave::diffraction_half_angle_rad(a, l).to_degrees(),
                )?,
                transmission_normal: finite("wave transmission", t0)?,
                acceptance_fwhm_deg: fwhm,
                acceptance_fwhm_geometric_deg: finite("geometric acceptance", geo)?,
                alpha_geometric_deg: finite("geometric α", 2.0 * (a / height).atan().to_degrees())?,
                regime: wave::regime(nf),
                source,
            })
        })
        .collect()
}

/// Largest simulation (grid points × steps per propagation) the optics summary runs; beyond
/// it the wave row carries geometric values, labelled `geometric`, and `soller wave` gives
/// the simulation.
pub const SUMMARY_WORK: f64 = 1.0e6;

fn wave_error(e: wave::WaveError) -> OpticsError {
    match e {
        wave::WaveError::Input {
            field,
            value,
            limit,
        }
        | wave::WaveError::GridTooLarge {
            field,
            value,
            limit,
        } => OpticsError::InvalidInput {
            field,
            value,
            limit,
        },
        wave::WaveError::NotFinite { what } => OpticsError::NotFinite { what },
    }
}

/// The warnings of [`OpticsReport::wave_warnings`]: every row that is not geometric names its
/// regime, the wave acceptance against α and the transmission at normal incidence; a
/// geometric row whose simulated FWHM departs from the geometric one by more than 10 % (wall
/// reflections at grazing incidence) is named too.
pub fn wave_warnings(rows: &[WaveRow], alpha_deg: f64) -> Vec<String> {
    let mut out = Vec::new();
    for w in rows {
        let dir = w.direction.map_or(String::new(), |d| format!(" ({d})"));
        // Across a hexagon's corners the geometric α is that of the wider width 2a/√3.
        let alpha_deg = if w.direction == Some("across corners") {
            w.alpha_geometric_deg
        } else {
            alpha_deg
        };
        let fwhm = w.acceptance_fwhm_deg.map_or("above 178°".to_string(), |f| {
            format!("{}°", round_sig(f, 3))
        });
        let departs = w
            .acceptance_fwhm_deg
            .is_none_or(|f| (f / w.acceptance_fwhm_geometric_deg - 1.0).abs() > 0.10);
        if w.regime != Regime::Geometric {
            out.push(format!(
                "λ = {} nm{dir}: {} (Fresnel number a²/(λH) = {}): wave acceptance FWHM {fwhm} against α = {}° (geometric FWHM {}°), transmission at normal incidence {} ({}); Eq. 1–6 and the paper's cut-off check do not describe this design{}",
                round_sig(w.wavelength_nm, 6),
                w.regime.as_str(),
                round_sig(w.fresnel_number, 3),
                round_sig(alpha_deg, 4),
                round_sig(w.acceptance_fwhm_geometric_deg, 3),
                round_sig(w.transmission_normal, 3),
                w.source,
                if w.source == "geometric" {
                    format!(
                        " (geometric values: run `soller wave --hole {}um --height H` for the simulation)",
                        round_sig(w.hole_um, 6)
                    )
                } else {
                    String::new()
                }
            ));
        } else if w.source == "simulation" && departs {
            out.push(format!(
                "λ = {} nm{dir}: geometric by Fresnel number ({}), but the walls reflect at grazing incidence: wave acceptance FWHM {fwhm} against the geometric {}° (α = {}°)",
                round_sig(w.wavelength_nm, 6),
                round_sig(w.fresnel_number, 3),
                round_sig(w.acceptance_fwhm_geometric_deg, 3),
                round_sig(alpha_deg, 4),
            ));
        }
    }
    out
}

impl OpticsReport {
    /// True when every wave row is `geometric` and no wave warning was raised.
    pub fn is_geometric(&self) -> bool {
        self.wave.iter().all(|w| w.regime == Regime::Geometric) && self.wave_warnings.is_empty()
    }
}

/// Computes every figure of [`OpticsReport`] for `input`, with walls of index `wall` for the
/// wave model.
pub fn report_with_wall(
    input: &OpticsInput,
    wall_index: WallIndex,
) -> Result<OpticsReport, OpticsError> {
    let OpticsInput {
        height,
        pitch,
        wall,
        ..
    } = *input;
    positive("height", height)?;
    let a = hole_width(pitch, wall)?;
    let kappa = match input.bend_radius {
        None => 0.0,
        Some(r) if r.is_finite() && r != 0.0 => 1.0 / r,
        Some(r) => {
            return Err(OpticsError::InvalidInput {
                field: "bend radius".into(),
                value: format!("{r}"),
                limit: "must be finite and nonzero".into(),
            });
        }
    };
    if let Some(w) = input.width {
        positive("width", w)?;
    }
    let alpha = alpha_rad(height, a, kappa)?;
    let alpha0 = alpha_flat_rad(height, a);
    let beta = beta_rad(input.width.unwrap_or(0.0), kappa);
    if beta.abs() >= 2.0 * std::f64::consts::PI {
        return Err(OpticsError::BadBend {
            radius: format_length(1.0 / kappa),
            reason: format!(
                "the width {} wraps more than a full turn (|W·κ| ≥ 360°)",
                format_length(input.width.unwrap_or(0.0))
            ),
        });
    }
    let na = numerical_aperture(alpha);
    let f = transmission_1d(pitch, wall);
    let mut blur = Vec::new();
    let mut ray_count = Vec::new();
    for &d in &input.distances {
        positive("distance", d)?;
        if d <= height {
            return Err(OpticsError::InvalidInput {
                field: "distance".into(),
                value: format_length(d),
                limit: format!(
                    "must exceed the height {} (distances are measured from the LC plane to an emitter above the plate)",
                    format_length(height)
                ),
            });
        }
        blur.push(BlurRow {
            distance_mm: d,
            diameter_mm: finite("blur diameter", blur_diameter(alpha, d))?,
            fwhm_mm: finite("blur FWHM", blur_fwhm(alpha, d))?,
        });
        ray_count.push(RayCountRow {
            distance_mm: d,
            transmission_1d: finite(
                "ray count",
                ray_count_1d(height, pitch, wall, d, hole_centre_x(pitch))?,
            )?,
        });
    }
    let mut diffraction = Vec::new();
    let mut pinhole = Vec::new();
    for &l in &input.wavelengths {
        positive("wavelength", l)?;
        let pc = paper_cutoff(l);
        let mc = mode_cutoff(l, input.hole);
        diffraction.push(DiffractionRow {
            wavelength_nm: l * 1e6,
            paper_cutoff_um: pc * 1e3,
            mode_cutoff_um: mc * 1e3,
            hole_um: a * 1e3,
            ok: a > pc && a > mc,
        });
        for &d in &input.distances {
            pinhole.push(PinholeRow {
                wavelength_nm: l * 1e6,
                distance_mm: d,
                diameter_mm: finite("pinhole diameter", pinhole_diameter(l, d))?,
            });
        }
    }
    let wave = wave_rows(height, a, input.hole, &input.wavelengths, wall_index)?;
    let wave_warnings = wave_warnings(&wave, alpha.to_degrees());
    Ok(OpticsReport {
        inputs: ReportInputs {
            height_mm: height,
            pitch_mm: pitch,
            wall_mm: wall,
            hole_mm: a,
            bend_radius_mm: input.bend_radius,
            curvature_per_mm: kappa,
            width_mm: input.width,
            hole_shape: input.hole,
        },
        alpha_deg: finite("alpha", alpha.to_degrees())?,
        alpha_flat_deg: finite("alpha (flat)", alpha0.to_degrees())?,
        alpha_corners_deg: match input.hole {
            HoleShape::Hexagon => Some(finite(
                "alpha across corners",
                alpha_rad(height, a * 2.0 / 3f64.sqrt(), kappa)?.to_degrees(),
            )?),
            HoleShape::Square | HoleShape::Circle => None,
        },
        beta_deg: finite("beta", beta.to_degrees())?,
        fov_deg: finite("field of view", fov_rad(alpha, beta).to_degrees())?,
        numerical_aperture: finite("numerical aperture", na)?,
        transmission_1d: finite("transmission", f)?,
        open_area_fraction: finite(
            "open-area fraction",
            open_area_fraction(pitch, wall, input.hole),
        )?,
        light_gathering: finite("light gathering", light_gathering(na, f))?,
        light_gathering_paper: finite("light gathering", light_gathering_paper(na, f))?,
        light_gathering_bound: finite("light-gathering bound", light_gathering_bound(na))?,
        blur,
        ray_count,
        diffraction,
        wall_index,
        wave,
        wave_warnings,
        pinhole,
        units: ReportUnits {
            length: "mm",
            angle: "deg",
        },
    })
}

/// The [`OpticsInput`] of a collimator and its optics settings: FOV width = rectangle width or
/// circle diameter, hole shape from the lattice, wavelengths and distances from the settings.
pub fn input_for(c: &Collimator, settings: &OpticsSettings) -> OpticsInput {
    let width = match c.outline {
        Outline::Rectangle { width, .. } => width,
        Outline::Circle { diameter } => diameter,
    };
    OpticsInput {
        height: c.height,
        pitch: c.pitch,
        wall: c.wall,
        bend_radius: c.bend_radius,
        width: Some(width),
        hole: c.lattice.hole_shape(),
        wavelengths: settings.wavelengths.clone(),
        distances: settings.distances.clone(),
    }
}

/// The report of a collimator, identical to `soller optics --design FILE --json`.
pub fn report_for(c: &Collimator, settings: &OpticsSettings) -> Result<OpticsReport, OpticsError> {
    report_with_wall(&input_for(c, settings), settings.wall_index)
}

/// Renders a report as the readable table `soller optics` prints: one row per figure with
/// its value, unit and equation.
pub fn render_table(r: &OpticsReport) -> String {
    use std::fmt::Write;
    let i = &r.inputs;
    let mut s = String::new();
    let bend = match i.bend_radius_mm {
        None => "flat".to_string(),
        Some(rad) => format!(
            "bent, r = {} (κ = {} 1/mm)",
            format_length(rad),
            round_sig(i.curvature_per_mm, 6)
        ),
    };
    let shape = match i.hole_shape {
        HoleShape::Square => "square holes, square lattice",
        HoleShape::Hexagon => "hexagonal holes, hexagonal lattice",
        HoleShape::Circle => "round holes, square lattice",
    };
    let _ = writeln!(
        s,
        "H = {}, w = {}, g = {}, a = w − g = {}; {bend}; {shape}",
        format_length(i.height_mm),
        format_length(i.pitch_mm),
        format_length(i.wall_mm),
        format_length(i.hole_mm)
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<34} {:>14}  {:<5} equation",
        "quantity", "value", "unit"
    );
    let mut row = |name: &str, v: f64, unit: &str, eq: &str| {
        let _ = writeln!(s, "{name:<34} {:>14}  {unit:<5} {eq}", format_number(v));
    };
    row("collimation angle α", r.alpha_deg, "deg", "Eq. 1");
    row(
        "collimation angle α, flat",
        r.alpha_flat_deg,
        "deg",
        "Eq. 1, κ = 0: 2·atan(a/H)",
    );
    if let Some(c) = r.alpha_corners_deg {
        row(
            "collimation angle α, across corners",
            c,
            "deg",
            "Eq. 1 with the hexagon's corner width 2a/√3",
        );
    }
    let beta_note = if i.width_mm.is_none() && i.bend_radius_mm.is_some() {
        "Eq. 2: W·κ (no width given: 0)"
    } else {
        "Eq. 2: W·κ"
    };
    row("bend angle β", r.beta_deg, "deg", beta_note);
    row("field of view", r.fov_deg, "deg", "Eq. 2: α + |β|");
    row(
        "transmitted fraction f (1D)",
        r.transmission_1d,
        "1",
        "Eq. 5: (w − g)/(2w)",
    );
    row(
        "open-area fraction (2D)",
        r.open_area_fraction,
        "1",
        "hole area / cell area",
    );
    row(
        "numerical aperture NA",
        r.numerical_aperture,
        "1",
        "Eq. 6: sin(α/2)",
    );
    row(
        "light gathering L",
        r.light_gathering,
        "1",
        "Eq. 6: (NA·f)²",
    );
    row(
        "light gathering L, paper rounding",
        r.light_gathering_paper,
        "1",
        "Eq. 6: round(NA·f, 3)²",
    );
    row(
        "light-gathering bound",
        r.light_gathering_bound,
        "1",
        "Eq. 6: NA²/4 (g → 0)",
    );
    for b in &r.blur {
        row(
            &format!("blur diameter b at d = {}", format_length(b.distance_mm)),
            b.diameter_mm,
            "mm",
            "Eq. 3: 2·tan(α/2)·d, PSF base width",
        );
        row(
            &format!("blur FWHM at d = {}", format_length(b.distance_mm)),
            b.fwhm_mm,
            "mm",
            "≈ b/2",
        );
    }
    for c in &r.ray_count {
        row(
            &format!("ray-count f at d = {}", format_length(c.distance_mm)),
            c.transmission_1d,
            "1",
            "Eq. 4, exact 1D count, emitter over a hole",
        );
    }
    for d in &r.diffraction {
        let _ = writeln!(
            s,
            "{:<34} {:>14}  {:<5} the paper's criterion: hole {} µm vs 3.68λ/(2π) = {} µm, lowest mode = {} µm",
            format!(
                "paper's cut-off at λ = {} nm",
                round_sig(d.wavelength_nm, 6)
            ),
            if d.ok { "ok" } else { "BELOW CUT-OFF" },
            "",
            round_sig(d.hole_um, 6),
            round_sig(d.paper_cutoff_um, 6),
            round_sig(d.mode_cutoff_um, 6)
        );
    }
    for w in &r.wave {
        let dir = w.direction.map_or(String::new(), |d| {
            format!(
                ", {d}: a = {} µm, α = {}°",
                round_sig(w.hole_um, 4),
                round_sig(w.alpha_geometric_deg, 4)
            )
        });
        let fwhm = w
            .acceptance_fwhm_deg
            .map_or("> 178".to_string(), |f| format!("{}", round_sig(f, 4)));
        let _ = writeln!(
            s,
            "{:<34} {:>14}  {:<5} N_F = a²/(λH) = {}, λ/a = {}°, T(0) = {}, FWHM {}° vs geometric {}° ({}, walls {})",
            format!("wave at λ = {} nm{dir}", round_sig(w.wavelength_nm, 6)),
            w.regime.as_str(),
            "",
            round_sig(w.fresnel_number, 4),
            round_sig(w.diffraction_half_angle_deg, 4),
            round_sig(w.transmission_normal, 4),
            fwhm,
            round_sig(w.acceptance_fwhm_geometric_deg, 4),
            w.source,
            r.wall_index
        );
    }
    for w in &r.wave_warnings {
        let _ = writeln!(s, "WARNING: {w}");
    }
    for p in &r.pinhole {
        let _ = writeln!(
            s,
            "{:<34} {:>14}  {:<5} sqrt(2.44·λ·d), comparison",
            format!(
                "pinhole, λ = {} nm, d = {}",
                round_sig(p.wavelength_nm, 6),
                format_length(p.distance_mm)
            ),
            round_sig(p.diameter_mm, 6),
            "mm"
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_count_closed_form_matches_the_loop() {
        // Deterministic spread of designs and emitter positions, the loop's regime.
        let mut checked = 0;
        for (h, w, g) in [
            (6.0, 1.6, 0.8),
            (0.3, 0.1, 0.01),
            (2.0, 0.5, 0.45),
            (0.05, 1.0, 0.2),
        ] {
            for d in [h * 1.01, h * 1.5, 30.0, 130.0] {
                for j in 0..7 {
                    let x0 = -3.0 * w + j as f64 * 0.37 * w;
                    let (_, b, lo, hi) = ray_setup(h, w, g, d, x0).unwrap();
                    if (hi - lo) / w > RAY_COUNT_LOOP_MAX {
                        continue;
                    }
                    let looped = ray_count_1d(h, w, g, d, x0).unwrap();
                    let closed = ray_count_1d_closed(h, w, g, d, x0) / b;
                    assert!(
                        (looped - closed).abs() < 1e-9,
                        "H {h} w {w} g {g} d {d} x0 {x0}: loop {looped}, closed {closed}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 100);
        // H → 0: 10¹⁰ holes in the support, answered at once, and (far from the plate)
        // Eq. 5's (w − g)/(2w) in the limit.
        let t = std::time::Instant::now();
        let f = ray_count_1d(1e-9, 1.6, 0.8, 130.0, hole_centre_x(1.6)).unwrap();
        assert!(t.elapsed().as_secs_f64() < 1.0);
        assert!((f - 0.25).abs() < 1e-6, "{f}");
    }

    #[test]
    fn prototype_alpha() {
        let a = alpha_rad(6.0, 0.8, 0.0).unwrap().to_degrees();
        assert!((a - 15.18928674).abs() < 1e-6, "{a}");
    }

    #[test]
    fn bend_errors() {
        assert!(matches!(
            alpha_rad(6.0, 0.8, 2.5),
            Err(OpticsError::HoleTooWideForBend { .. })
        ));
        assert!(alpha_rad(6.0, 0.8, -1.0 / 5.0).is_err());
    }
}

/// One curvature of a [`bend_sweep`]: α at that curvature for each height.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// Curvature κ = 1/r, mm⁻¹.
    #[serde(serialize_with = "ser_f64")]
    pub curvature_per_mm: f64,
    /// α(κ) per height, degrees (Eq. 1); `None` where Eq. 1 has no solution.
    pub alpha_deg: Vec<Option<f64>>,
    /// α(κ)/α(0) per height.
    pub ratio: Vec<Option<f64>>,
}

/// α against curvature (the paper's Fig. 9) for several heights at one flat collimation
/// angle: each height gets the hole a = H·tan(α₀/2) that gives α₀ when flat, then Eq. 1 is
/// evaluated at `steps + 1` curvatures from 0 to `kappa_max` (mm⁻¹). The paper's claim is
/// that α changes by < 5 % at H = 6 mm and < 0.3 % at H = 300 µm up to κ = 0.016 mm⁻¹.
pub fn bend_sweep(alpha_flat: f64, heights: &[f64], kappa_max: f64, steps: usize) -> Vec<SweepRow> {
    let steps = steps.max(1);
    (0..=steps)
        .map(|k| {
            let kappa = kappa_max * k as f64 / steps as f64;
            let alpha: Vec<Option<f64>> = heights
                .iter()
                .map(|&h| {
                    let a = h * (alpha_flat / 2.0).tan();
                    alpha_rad(h, a, kappa).ok()
                })
                .collect();
            SweepRow {
                curvature_per_mm: kappa,
                alpha_deg: alpha.iter().map(|a| a.map(f64::to_degrees)).collect(),
                ratio: alpha.iter().map(|a| a.map(|a| a / alpha_flat)).collect(),
            }
        })
        .collect()
}

/// The heights a sweep compares for a design of height `h`: H, H/20 and H/800 (for the
/// 6 mm prototype these are the paper's 6 mm, 300 µm and 7.5 µm).
pub fn sweep_heights(h: f64) -> [f64; 3] {
    [h, h / 20.0, h / 800.0]
}

/// The curvature range of a sweep: up to the larger of the paper's 0.016 mm⁻¹ (a 20 cm
/// collimator bent to 180°), 1.5 × the design's |κ| and, when the width is known, the κ that
/// bends that width to 180°.
pub fn sweep_kappa_max(curvature: f64, width: Option<f64>) -> f64 {
    let mut k = 0.016f64.max(1.5 * curvature.abs());
    if let Some(w) = width {
        k = k.max(std::f64::consts::PI / w);
    }
    k
}
