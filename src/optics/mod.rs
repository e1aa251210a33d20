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
//!
//! The equations are here; [`report`](mod@report) assembles them into the [`OpticsReport`] that
//! `soller optics --json` prints (with the wave-optics rows), [`table`] renders it as the
//! readable table, and [`sweep`] tabulates α against curvature (Fig. 9).

use serde::{Serialize, Serializer};
use thiserror::Error;

use crate::model::{Collimator, OpticsSettings, Outline};
use crate::units::{format_length, format_number, round_sig};
use crate::wave::{self, Regime, WallIndex};

pub mod report;
pub mod sweep;
pub mod table;

pub use report::*;
pub use sweep::*;
pub use table::render_table;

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

impl From<wave::WaveError> for OpticsError {
    /// A wave-model refusal is an input error of the optics (same field, value and limit).
    fn from(e: wave::WaveError) -> Self {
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
