//! The lattice's acceptance by RCWA, bounded for summaries: T(0) and the acceptance FWHM of
//! one lattice from the fewest angles that find the half-maximum crossing.
//!
//! This is what the optics summary's wave rows (and through them the verdicts, explore, the
//! report and the front ends) compute for a square lattice of square holes; `soller wave`
//! gives the full curve. Both solvers are the public ones ([`super::curve_2d`],
//! [`super::curve_1d`]), every point at N and ≈ 1.5 N orders, so each figure carries its
//! convergence estimate.
//!
//! # The search
//!
//! T(0) first; when it has not converged the search stops (no FWHM). Then the half-maximum
//! T(0)/2 is bracketed from a first guess, the larger of the geometric half-width
//! atan(a/(2H)) and half the diffraction angle asin(λ/a)/2, stepping up by
//! [`SEARCH_STEP`] (down by the same factor when the guess is already below half), to at most
//! [`SEARCH_MAX_DEG`]; then the bracket is closed by solving a pair of angles around its
//! linear interpolation, ± [`BRACKET_REL`]/2 of it, in parallel, until its width is within
//! [`BRACKET_REL`] of the crossing angle. At most [`SEARCH_ANGLES`] angles besides θ = 0. The
//! FWHM is then [`super::acceptance_fwhm_deg`] of the sampled points (the same rule as
//! `soller wave`'s curve: the first sampled crossing, interpolated linearly), `None` when a
//! point has not converged or when T stays above half up to [`SEARCH_MAX_DEG`].
//!
//! # Cost
//!
//! One solve's dense eigenproblems cost ∝ dim³: the 2-D RCWA solves one mirror class of
//! (2M + 1)² orders at θ = 0 and two off normal incidence, the 1-D RCWA one problem of
//! 2M + 1 orders per polarisation; each angle is solved at M and at the refined count.
//! [`work`] is the sum of dim³ over the solves of T(0) and [`SEARCH_ANGLES`] search angles,
//! an upper bound of the search's work, known before it runs; callers compare it with their
//! budget (the optics summary's [`RCWA_SUMMARY_WORK`]).
//!
//! # Orders
//!
//! Each solver's default (2-D: 2·(⌈Λ/λ⌉ + 3) + 1 per axis; 1-D: 2·(⌈2Λ/λ⌉ + 10) + 1), so a
//! summary row's T(0) is the figure `soller wave --method rcwa` (or `rcwa-1d`) prints for the
//! same lattice. Fewer 1-D orders were tried for the 300 µm plate: T(0) converges with
//! 2·(⌈Λ/λ⌉ + 10) + 1, but the oblique angles do not (a change of 0.13 at 450 nm).
//!
//! # The bound
//!
//! [`RCWA_SUMMARY_WORK`] = 10⁸ admits the 2-D lattices of Λ ≤ λ; the shipped micrometre
//! designs (Λ/λ of 3–4.4 in 2-D, 63–91 in 1-D) are above it, and their rows say so and quote
//! the command. A unit of work costs ≈ 1.1·10⁻⁸ s of one core in release, so a row at the
//! bound costs at most ≈ 1 s. The eigendecompositions and LU solves are in the
//! `soller-kernels` crate, optimised in every profile, so a debug build runs a solve ≈ 3.5×
//! slower than release, not ≈ 47× as when faer's generic code was compiled here at
//! opt-level 0.
//!
//! Measured with the bound at 2·10⁹ (release): the 7.5 µm design's three rows are the RCWA in
//! 1.9 s of CPU (work 1.87·10⁹ at 450 nm, 0.99·10⁹ at 550 and 650 nm), none converged at every
//! point solved; the 300 µm design's 650 nm row (1.64·10⁹) is simulated and the 450 and
//! 550 nm ones (4.6·10⁹, 2.6·10⁹) are not. The rows themselves are affordable at that bound;
//! what is not yet is every caller that evaluates many designs (`solve`'s candidates,
//! `explore`'s grid, the verdict property tests: more than 11 CPU minutes of the debug test
//! suite for the latter alone), which needs a budget of its own before the bound can rise.

use super::rcwa1d::CurvePoint;
use super::{Lamellar, Method, SquareLattice, WallIndex, WaveError};

/// Most angles besides θ = 0 one search solves.
pub const SEARCH_ANGLES: usize = 8;
/// Factor between successive angles while bracketing the half maximum.
pub const SEARCH_STEP: f64 = 1.6;
/// Largest angle the search tries, degrees.
pub const SEARCH_MAX_DEG: f64 = 85.0;
/// Relative width (of the crossing angle) at which the bracket is closed.
pub const BRACKET_REL: f64 = 0.04;

/// Largest [`work`] (Σ dim³ over the eigenproblems) one wave row of the optics summary runs:
/// at the worst ≈ 1 s of one core in a release build, ≈ 4 s in a debug build (see the
/// module doc; the search usually stops well before its [`SEARCH_ANGLES`]). It admits the 2-D
/// lattices of Λ ≤ λ. Beyond it the row is `not-simulated` and says so.
pub const RCWA_SUMMARY_WORK: f64 = 1.0e8;

/// The acceptance of one lattice by RCWA.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeAcceptance {
    /// The solver, [`Method::Rcwa`] or [`Method::Rcwa1d`].
    pub method: Method,
    /// Open fraction in that solver's geometry ([`Method::open_fraction`]).
    pub open_fraction: f64,
    /// T(0) per unit cell (includes the open fraction), unpolarised: the refined estimate
    /// (see `converged`).
    pub transmission_cell: f64,
    /// T(0) per hole: `transmission_cell` / `open_fraction`.
    pub transmission_hole: f64,
    /// The acceptance FWHM, degrees (`None`: not converged, or T above half to
    /// [`SEARCH_MAX_DEG`]).
    pub fwhm_deg: Option<f64>,
    /// Coarse order count N (all (m, n) for the 2-D RCWA).
    pub orders_coarse: usize,
    /// Refined order count (≈ 1.5 N) the values come from.
    pub orders: usize,
    /// The largest change between N and the refined count over every point solved.
    pub delta: f64,
    /// Whether T(0) and every angle the FWHM rests on converged.
    pub converged: bool,
    /// Every point solved, θ = 0 first, then in the order of the search.
    pub points: Vec<CurvePoint>,
}

/// The half-order counts (M, M_hi) of a summary row: the solvers' defaults and refinements.
fn half_orders(method: Method, pitch: f64, wavelength: f64) -> (usize, usize) {
    match method {
        Method::Rcwa => {
            let m = (pitch / wavelength).ceil() as usize + 3;
            (m, super::refined_half_orders(m))
        }
        Method::Rcwa1d | Method::Bpm => {
            let m = (2.0 * pitch / wavelength).ceil() as usize + 10;
            (m, (3 * m).div_ceil(2))
        }
    }
}

/// The upper bound of a search's work (Σ dim³ over its eigenproblems, see the module doc),
/// 0 for the BPM.
pub fn work(method: Method, pitch: f64, wavelength: f64) -> f64 {
    let (m, hi) = half_orders(method, pitch, wavelength);
    let cube = |k: usize| ((2 * k + 1) as f64).powi(3);
    let angles = SEARCH_ANGLES as f64;
    match method {
        Method::Rcwa => {
            let sq = |k: usize| ((2 * k + 1) as f64).powi(2).powi(3);
            let one = sq(m) + sq(hi);
            one + angles * 2.0 * one
        }
        Method::Rcwa1d => (1.0 + angles) * 2.0 * (cube(m) + cube(hi)),
        Method::Bpm => 0.0,
    }
}

/// One lattice's T(0) and acceptance FWHM by `method` ([`Method::Rcwa`] or
/// [`Method::Rcwa1d`]; the BPM is refused, naming `method`), by the search of the module doc.
/// Deterministic: the angles depend only on the inputs.
pub fn lattice_acceptance(
    method: Method,
    pitch: f64,
    hole: f64,
    height: f64,
    wavelength: f64,
    wall: WallIndex,
) -> Result<LatticeAcceptance, WaveError> {
    let orders = None;
    let solve: Box<Solver> = match method {
        Method::Rcwa => {
            let g = SquareLattice::new(pitch, hole, height, wavelength, wall)?;
            Box::new(move |a: &[f64]| super::curve_2d(&g, a, orders))
        }
        Method::Rcwa1d => {
            let g = Lamellar::new(pitch, hole, height, wavelength, wall)?;
            Box::new(move |a: &[f64]| super::curve_1d(&g, a, orders))
        }
        Method::Bpm => {
            return Err(WaveError::input(
                "method",
                "bpm",
                "the lattice acceptance needs rcwa or rcwa-1d",
            ));
        }
    };
    let first = solve(&[0.0])?;
    let normal = *first.points.first().ok_or(WaveError::NotFinite {
        what: "empty RCWA curve".into(),
    })?;
    let open_fraction = method.open_fraction(hole, pitch);
    let mut points = vec![normal];
    let mut converged = normal.converged;
    if converged {
        converged = search(&solve, &normal, hole, height, wavelength, &mut points)?;
    }
    let fwhm_deg = if converged {
        super::acceptance_fwhm_deg(&normal, &points[1..])
    } else {
        None
    };
    let t = normal.transmission;
    if !t.is_finite() {
        return Err(WaveError::NotFinite {
            what: "RCWA transmission".into(),
        });
    }
    Ok(LatticeAcceptance {
        method,
        open_fraction,
        transmission_cell: t,
        transmission_hole: t / open_fraction,
        fwhm_deg,
        orders_coarse: first.orders_coarse,
        orders: first.orders,
        delta: points.iter().map(|p| p.delta).fold(0.0, f64::max),
        converged,
        points,
    })
}

/// T(θ) of the lattice at the given angles (radians), N and ≈ 1.5 N orders.
type Solver = dyn Fn(&[f64]) -> Result<super::Curve, WaveError> + Sync;

/// The bracketing search after a converged T(0); appends every point solved and returns
/// whether all of them converged (it stops at the first that did not).
fn search(
    solve: &Solver,
    normal: &CurvePoint,
    hole: f64,
    height: f64,
    wavelength: f64,
    points: &mut Vec<CurvePoint>,
) -> Result<bool, WaveError> {
    let half = normal.transmission / 2.0;
    let max = SEARCH_MAX_DEG.to_radians();
    let geo = (hole / (2.0 * height)).atan();
    let diffraction = (wavelength / hole).min(1.0).asin() / 2.0;
    let mut theta = geo.max(diffraction).clamp(0.1f64.to_radians(), max);
    // (angle, T) of the highest sample above half and the lowest below it.
    let mut lo: (f64, f64) = (0.0, normal.transmission);
    let mut hi: Option<(f64, f64)> = None;
    let mut used = 0;
    // Bracketing, one angle at a time.
    while hi.is_none() && used < SEARCH_ANGLES {
        let p = one(solve, theta)?;
        points.push(p);
        used += 1;
        if !p.converged {
            return Ok(false);
        }
        if p.transmission < half {
            hi = Some((theta, p.transmission));
            // A first guess already below half: step down while there is room.
            if lo.0 == 0.0 && used == 1 {
                let mut down = theta / SEARCH_STEP;
                while used < SEARCH_ANGLES && down > 0.05f64.to_radians() {
                    let q = one(solve, down)?;
                    points.push(q);
                    used += 1;
                    if !q.converged {
                        return Ok(false);
                    }
                    if q.transmission < half {
                        hi = Some((down, q.transmission));
                        down /= SEARCH_STEP;
                    } else {
                        lo = (down, q.transmission);
                        break;
                    }
                }
            }
        } else {
            lo = (theta, p.transmission);
            if theta >= max {
                // T stays above half up to the largest angle: no FWHM.
                return Ok(true);
            }
            theta = (theta * SEARCH_STEP).min(max);
        }
    }
    // Closing the bracket, a pair of angles at a time.
    while let Some(h) = hi {
        if h.0 - lo.0 <= BRACKET_REL * h.0 || used + 2 > SEARCH_ANGLES {
            break;
        }
        let mid = lo.0 + (lo.1 - half) / (lo.1 - h.1) * (h.0 - lo.0);
        let d = BRACKET_REL / 2.0 * mid;
        let pair = [(mid - d).max(lo.0 + 1e-6), (mid + d).min(h.0 - 1e-6)];
        let c = solve(&pair)?;
        used += 2;
        for p in &c.points {
            points.push(*p);
            if !p.converged {
                return Ok(false);
            }
        }
        for p in &c.points {
            if p.transmission < half {
                if p.theta < hi.map_or(f64::INFINITY, |x| x.0) {
                    hi = Some((p.theta, p.transmission));
                }
            } else if p.theta > lo.0 && p.theta < h.0 {
                lo = (p.theta, p.transmission);
            }
        }
    }
    Ok(true)
}

fn one(solve: &Solver, theta: f64) -> Result<CurvePoint, WaveError> {
    solve(&[theta])?
        .points
        .first()
        .copied()
        .ok_or(WaveError::NotFinite {
            what: "empty RCWA curve".into(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_grows_with_the_period() {
        let um = 1e-3;
        assert!(work(Method::Rcwa, 2.0 * um, 0.65 * um) > RCWA_SUMMARY_WORK);
        assert!(work(Method::Rcwa, 0.6 * um, 0.65 * um) <= RCWA_SUMMARY_WORK);
        assert!(work(Method::Rcwa1d, 41.0 * um, 0.65 * um) > RCWA_SUMMARY_WORK);
        assert_eq!(work(Method::Bpm, 41.0 * um, 0.45 * um), 0.0);
        // The bound is the solver's own default orders, as `soller wave` runs them.
        let g =
            SquareLattice::new(2.0 * um, um, 7.5 * um, 0.65 * um, WallIndex::BLACK_RESIN).unwrap();
        assert_eq!(
            half_orders(Method::Rcwa, 2.0 * um, 0.65 * um).0,
            g.default_half_orders()
        );
        let l =
            Lamellar::new(41.0 * um, 40.0 * um, 0.3, 0.65 * um, WallIndex::BLACK_RESIN).unwrap();
        assert_eq!(
            half_orders(Method::Rcwa1d, 41.0 * um, 0.65 * um).0,
            l.default_half_orders()
        );
    }
}
