//! The inverses of the paper's equations: the hole or the height for a collimation angle
//! (Eq. 1), the transmitted fraction for a light gathering (Eq. 6) and the hole for a
//! transmitted fraction (Eq. 5).
//!
//! # Design
//!
//! Flat plates use the closed forms. Bent plates invert Eq. 1 by bisection on a bracket that
//! is proven to contain the root (α is monotonic in a and in H, see the `solve` module doc);
//! the bisection runs until the bracket cannot shrink in `f64`, and the result is checked by
//! evaluating Eq. 1 once more.

use crate::optics;
use crate::units::{format_length, round_sig};

use super::SolveError;

/// Bisection for an increasing function `g` with g(lo) < 0 < g(hi) (the ends need not be
/// evaluable). Runs until the bracket stops shrinking in `f64`.
fn bisect_increasing(mut lo: f64, mut hi: f64, g: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..4000 {
        let mid = lo + (hi - lo) / 2.0;
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo + (hi - lo) / 2.0
}

fn check_alpha(alpha: f64, label: &str) -> Result<(), SolveError> {
    if alpha.is_finite() && alpha > 0.0 && alpha < std::f64::consts::PI {
        Ok(())
    } else {
        Err(SolveError::NoSolution(format!(
            "{label} = {}°: a collimation angle must lie strictly between 0° and 180°",
            round_sig(alpha.to_degrees(), 8)
        )))
    }
}

/// Inverse of Eq. 1 for the hole width: the a (mm) that gives α (radians) at height H and
/// curvature κ. Flat: a = H·tan(α/2); bent: bisection on (0, 2/|κ|).
pub fn hole_for_alpha(alpha: f64, height: f64, curvature: f64) -> Result<f64, SolveError> {
    check_alpha(alpha, "alpha")?;
    if !(height.is_finite() && height > 0.0) {
        return Err(SolveError::NoSolution(format!(
            "height {} must be positive",
            format_length(height)
        )));
    }
    if curvature == 0.0 {
        return Ok(height * (alpha / 2.0).tan());
    }
    if curvature < 0.0 && 1.0 / curvature.abs() <= height {
        // Same rule as Eq. 1's domain; report it through optics for one message.
        optics::check_bend(height, 1e-9 * height, curvature)?;
    }
    let amax = 2.0 / curvature.abs();
    let a = bisect_increasing(0.0, amax, |a| {
        match optics::alpha_rad(height, a, curvature) {
            Ok(v) => v - alpha,
            Err(_) => 1.0, // beyond the domain: α would be 180°, too large
        }
    });
    optics::alpha_rad(height, a, curvature)?;
    Ok(a)
}

/// Inverse of Eq. 1 for the height: the H (mm) that gives α (radians) for hole width a and
/// curvature κ. Flat: H = a/tan(α/2). Bent: α falls with H towards 2·asin(a·|κ|/2), so a
/// solution needs α above that; bisection on (0, ∞) for κ > 0 and on (0, |r|) for κ < 0.
pub fn height_for_alpha(alpha: f64, hole: f64, curvature: f64) -> Result<f64, SolveError> {
    check_alpha(alpha, "alpha")?;
    if !(hole.is_finite() && hole > 0.0) {
        return Err(SolveError::NoSolution(format!(
            "hole width {} must be positive",
            format_length(hole)
        )));
    }
    if curvature == 0.0 {
        return Ok(hole / (alpha / 2.0).tan());
    }
    let s = (hole * curvature / 2.0).abs();
    if s >= 1.0 {
        // Eq. 1 undefined at any height.
        optics::check_bend(1.0, hole, curvature)?;
    }
    let alpha_min = 2.0 * s.asin();
    if alpha <= alpha_min {
        let why = if curvature > 0.0 {
            "reached only as H → ∞"
        } else {
            "reached as H → |r|, and a concave plate needs H < |r|"
        };
        return Err(SolveError::NoSolution(format!(
            "with bend radius {} and hole width {}, α cannot go below 2·asin(a·|κ|/2) = {}° ({why}); asked for {}°",
            format_length(1.0 / curvature),
            format_length(hole),
            round_sig(alpha_min.to_degrees(), 8),
            round_sig(alpha.to_degrees(), 8)
        )));
    }
    // g(H) = target − α(H) is increasing in H.
    let g = |h: f64| match optics::alpha_rad(h, hole, curvature) {
        Ok(v) => alpha - v,
        Err(_) => 1.0, // κ < 0 and H ≥ |r|: beyond the domain, treat as "too tall"
    };
    let hi = if curvature < 0.0 {
        1.0 / curvature.abs()
    } else {
        let mut hi = hole / (alpha / 2.0).tan();
        let mut n = 0;
        while g(hi) < 0.0 {
            hi *= 2.0;
            n += 1;
            if n > 2000 || !hi.is_finite() {
                return Err(SolveError::NoSolution(format!(
                    "no finite height gives {}° with hole width {} and bend radius {}",
                    round_sig(alpha.to_degrees(), 8),
                    format_length(hole),
                    format_length(1.0 / curvature)
                )));
            }
        }
        hi
    };
    let h = bisect_increasing(0.0, hi, g);
    optics::alpha_rad(h, hole, curvature)?;
    Ok(h)
}

/// Eq. 6 inverted: the f that gives light gathering L at angle α (radians), f = sqrt(L)/NA,
/// NA = sin(α/2). Needs 0 < L < NA²/4 (f < 1/2).
pub fn transmission_for_light_gathering(
    light_gathering: f64,
    alpha: f64,
    label: &str,
) -> Result<f64, SolveError> {
    let na = optics::numerical_aperture(alpha);
    let bound = optics::light_gathering_bound(na);
    if !(light_gathering.is_finite() && light_gathering > 0.0) {
        return Err(SolveError::NoSolution(format!(
            "{label} = {light_gathering} must be a positive number"
        )));
    }
    if light_gathering >= bound {
        return Err(SolveError::NoSolution(format!(
            "{label} = {light_gathering} is not below the bound NA²/4 = {} at α = {}° (Eq. 6: f < 1/2 even with zero walls)",
            round_sig(bound, 6),
            round_sig(alpha.to_degrees(), 8)
        )));
    }
    Ok(light_gathering.sqrt() / na)
}

/// Eq. 5 inverted for the hole: f = a/(2(a + g)) ⇒ a = 2·f·g/(1 − 2f). Needs 0 < f < 1/2.
pub fn hole_for_transmission(f: f64, wall: f64, label: &str) -> Result<f64, SolveError> {
    if !(f.is_finite() && f > 0.0 && f < 0.5) {
        return Err(SolveError::NoSolution(format!(
            "{label} = {f} must lie strictly between 0 and 0.5 (Eq. 5: f → 1/2 only as the wall → 0)"
        )));
    }
    Ok(2.0 * f * wall / (1.0 - 2.0 * f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_closed_forms() {
        let a = hole_for_alpha(15.19f64.to_radians(), 0.3, 0.0).unwrap();
        assert!((a - 0.0400019).abs() < 1e-6, "{a}");
        let h = height_for_alpha(2.0 * (0.8f64 / 6.0).atan(), 0.8, 0.0).unwrap();
        assert!((h - 6.0).abs() < 1e-12);
    }

    #[test]
    fn bent_inverse() {
        for k in [0.05, -0.05, 0.5] {
            let alpha = optics::alpha_rad(1.5, 0.3, k).unwrap();
            let h = height_for_alpha(alpha, 0.3, k).unwrap();
            assert!((h - 1.5).abs() < 1e-9, "{k}: {h}");
            let a = hole_for_alpha(alpha, 1.5, k).unwrap();
            assert!((a - 0.3).abs() < 1e-9, "{k}: {a}");
        }
    }
}
