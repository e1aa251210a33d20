//! Inverse design: the dimensions that give a target collimation angle α (Eq. 1), optionally
//! a target light gathering L or transmitted fraction f (Eq. 5–6), or the most light under a
//! minimum wall thickness.
//!
//! # Design
//!
//! * Flat plates have closed forms: a = H·tan(α/2), H = a/tan(α/2).
//! * With curvature κ ≠ 0, Eq. 1 is inverted numerically by bisection on a bracket that is
//!   proven to contain the root: α grows monotonically with a on (0, 2/|κ|) from 0 to 180°,
//!   and falls monotonically with H from 180° towards 2·asin(a·|κ|/2) (reached as H → ∞ for
//!   κ > 0, and at H → |r| for κ < 0, where the plate would reach the centre of curvature).
//!   Bisection runs until the bracket cannot shrink in `f64`, so the result reproduces α to
//!   rounding error.
//! * L → f: f = sqrt(L)/NA with NA = sin(α/2); a design exists only for L < NA²/4 (f < 1/2).
//!   f → a: a = 2·f·g/(1 − 2f) (from f = a/(2(a + g))).
//! * "Most light" for fixed α and H: a = H·tan(α/2) (or its bent inverse) is fixed, NA is
//!   fixed by α, and f = a/(2(a + g)) decreases as g grows, so L = (NA·f)² is largest at the
//!   thinnest allowed wall: g = min-wall, w = a + min-wall.
//! * All four of α, H, w, g given: accepted when Eq. 1 reproduces α within
//!   [`ALPHA_TOLERANCE_DEG`]; the geometry then wins (α is recomputed from H, w, g).

use thiserror::Error;

use crate::fab::{Limits, ProcessCheck};
use crate::optics::{self, OpticsError};
use crate::units::{format_length, round_sig};

/// Tolerance on α when α, H, w and g are all given: 0.01°, enough for the paper's printed
/// 15.19° (exact 15.1893°) and tight enough to catch a real contradiction.
pub const ALPHA_TOLERANCE_DEG: f64 = 0.01;

/// Errors when an inverse-design problem has no solution.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolveError {
    /// The targets cannot be met by any geometry.
    #[error("no design: {0}")]
    NoSolution(String),
    /// Over-determined input that contradicts itself.
    #[error("inconsistent input: {0}")]
    Inconsistent(String),
    /// Not enough (or an unsupported set of) quantities.
    #[error("{0}")]
    Underdetermined(String),
    /// The geometry found or given has undefined optics.
    #[error(transparent)]
    Optics(#[from] OpticsError),
}

/// Names used for the quantities in messages: flags on the command line, field paths in a
/// design file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Labels {
    /// α.
    pub alpha: &'static str,
    /// H.
    pub height: &'static str,
    /// w.
    pub pitch: &'static str,
    /// g.
    pub wall: &'static str,
    /// L.
    pub light_gathering: &'static str,
    /// f.
    pub transmission: &'static str,
    /// Minimum wall.
    pub min_wall: &'static str,
    /// Bend radius.
    pub bend_radius: &'static str,
}

impl Labels {
    /// Command-line flag names.
    pub const CLI: Labels = Labels {
        alpha: "--alpha",
        height: "--height",
        pitch: "--pitch",
        wall: "--wall",
        light_gathering: "--light-gathering",
        transmission: "--transmission",
        min_wall: "--min-wall",
        bend_radius: "--bend-radius",
    };
    /// Design-file field paths.
    pub const DESIGN: Labels = Labels {
        alpha: "collimator.alpha",
        height: "collimator.height",
        pitch: "collimator.pitch",
        wall: "collimator.wall",
        light_gathering: "light_gathering",
        transmission: "transmission",
        min_wall: "min_wall",
        bend_radius: "collimator.bend_radius",
    };
}

/// An inverse-design problem; `None` means "not given". Lengths in mm, α in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Target collimation angle, degrees.
    pub alpha_deg: Option<f64>,
    /// Height H.
    pub height: Option<f64>,
    /// Pitch w.
    pub pitch: Option<f64>,
    /// Wall g.
    pub wall: Option<f64>,
    /// Target light gathering L = (NA·f)² (exact convention, no rounding).
    pub light_gathering: Option<f64>,
    /// Target transmitted fraction f (Eq. 5).
    pub transmission: Option<f64>,
    /// Smallest wall allowed (with α and H: the design with the most light).
    pub min_wall: Option<f64>,
    /// Signed bend radius r; `None` when flat.
    pub bend_radius: Option<f64>,
    /// Names for messages.
    pub labels: Labels,
}

impl Problem {
    /// A problem with nothing given, labelled with command-line flag names.
    pub fn new() -> Self {
        Problem {
            alpha_deg: None,
            height: None,
            pitch: None,
            wall: None,
            light_gathering: None,
            transmission: None,
            min_wall: None,
            bend_radius: None,
            labels: Labels::CLI,
        }
    }
}

impl Default for Problem {
    fn default() -> Self {
        Self::new()
    }
}

/// A solved geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// H, mm.
    pub height: f64,
    /// w, mm.
    pub pitch: f64,
    /// g, mm.
    pub wall: f64,
    /// α of the result by Eq. 1 (with curvature), degrees.
    pub alpha_deg: f64,
    /// Which of `height`, `pitch`, `wall` were computed.
    pub solved: Vec<&'static str>,
    /// How the result was found, one sentence.
    pub method: String,
}

fn curvature(r: Option<f64>) -> f64 {
    match r {
        Some(r) if r != 0.0 => 1.0 / r,
        _ => 0.0,
    }
}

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

fn given(p: &Problem) -> Vec<&'static str> {
    let l = &p.labels;
    let mut v = Vec::new();
    for (name, set) in [
        (l.alpha, p.alpha_deg.is_some()),
        (l.height, p.height.is_some()),
        (l.pitch, p.pitch.is_some()),
        (l.wall, p.wall.is_some()),
        (l.light_gathering, p.light_gathering.is_some()),
        (l.transmission, p.transmission.is_some()),
        (l.min_wall, p.min_wall.is_some()),
    ] {
        if set {
            v.push(name);
        }
    }
    v
}

fn supported(l: &Labels) -> String {
    format!(
        "supported: {a} with two of {h}/{p}/{w}; {a} + {w} + {lg} or {t}; {a} + {h} + {m}; or {h} + {p} + {w}",
        a = l.alpha,
        h = l.height,
        p = l.pitch,
        w = l.wall,
        lg = l.light_gathering,
        t = l.transmission,
        m = l.min_wall
    )
}

fn check_len(label: &str, v: Option<f64>) -> Result<(), SolveError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(SolveError::NoSolution(format!(
            "{label} = {x}: must be a positive finite length"
        ))),
        _ => Ok(()),
    }
}

/// Solves `p`; see the module docs for the supported combinations and the rules.
pub fn solve(p: &Problem) -> Result<Solution, SolveError> {
    let l = p.labels;
    check_len(l.height, p.height)?;
    check_len(l.pitch, p.pitch)?;
    check_len(l.wall, p.wall)?;
    check_len(l.min_wall, p.min_wall)?;
    if let Some(r) = p.bend_radius
        && !(r.is_finite() && r != 0.0)
    {
        return Err(SolveError::NoSolution(format!(
            "{} = {r}: must be finite and nonzero",
            l.bend_radius
        )));
    }
    let k = curvature(p.bend_radius);
    let names = given(p);
    let over = |extra: &str| {
        SolveError::Underdetermined(format!(
            "cannot combine {} ({extra}); {}",
            names.join(", "),
            supported(&l)
        ))
    };

    let Some(alpha_deg) = p.alpha_deg else {
        // Forward case: all of H, w, g.
        return match (p.height, p.pitch, p.wall) {
            (Some(h), Some(w), Some(g))
                if p.light_gathering.is_none()
                    && p.transmission.is_none()
                    && p.min_wall.is_none() =>
            {
                let a = optics::hole_width(w, g)?;
                let alpha = optics::alpha_rad(h, a, k)?;
                Ok(Solution {
                    height: h,
                    pitch: w,
                    wall: g,
                    alpha_deg: alpha.to_degrees(),
                    solved: vec![],
                    method: "nothing to solve: α from Eq. 1".into(),
                })
            }
            _ => Err(SolveError::Underdetermined(format!(
                "{} is needed (given: {}); {}",
                l.alpha,
                if names.is_empty() {
                    "nothing".to_string()
                } else {
                    names.join(", ")
                },
                supported(&l)
            ))),
        };
    };
    let alpha = alpha_deg.to_radians();
    if !(alpha_deg.is_finite() && alpha_deg > 0.0 && alpha_deg < 180.0) {
        return Err(SolveError::NoSolution(format!(
            "{} = {alpha_deg}°: a collimation angle must lie strictly between 0° and 180°",
            l.alpha
        )));
    }

    let finish = |h: f64, w: f64, g: f64, solved: Vec<&'static str>, method: String| {
        let a = optics::hole_width(w, g)?;
        let alpha = optics::alpha_rad(h, a, k)?;
        Ok::<_, SolveError>(Solution {
            height: h,
            pitch: w,
            wall: g,
            alpha_deg: alpha.to_degrees(),
            solved,
            method,
        })
    };

    if p.light_gathering.is_some() && p.transmission.is_some() {
        return Err(over("give one of light gathering and transmission"));
    }

    if let Some(gmin) = p.min_wall {
        let (Some(h), None, None, None, None) =
            (p.height, p.pitch, p.wall, p.light_gathering, p.transmission)
        else {
            return Err(over(&format!(
                "{} needs {} and {} only",
                l.min_wall, l.alpha, l.height
            )));
        };
        let a = hole_for_alpha(alpha, h, k)?;
        return finish(
            h,
            a + gmin,
            gmin,
            vec!["pitch", "wall"],
            format!(
                "most light: α and H fix the hole a = {}; L = (NA·f)² with f = a/(2(a + g)) falls as g grows, so g = {} (the minimum) and w = a + g",
                format_length(a),
                format_length(gmin)
            ),
        );
    }

    if p.light_gathering.is_some() || p.transmission.is_some() {
        let (Some(g), None, None) = (p.wall, p.height, p.pitch) else {
            return Err(over(&format!(
                "{} or {} needs {} and {} only",
                l.light_gathering, l.transmission, l.alpha, l.wall
            )));
        };
        let (f, from) = match (p.light_gathering, p.transmission) {
            (Some(lg), _) => (
                transmission_for_light_gathering(lg, alpha, l.light_gathering)?,
                format!("L = {lg} ⇒ f = sqrt(L)/sin(α/2)"),
            ),
            (None, Some(f)) => (f, format!("f = {f}")),
            (None, None) => return Err(over("internal: no target")),
        };
        let label = if p.light_gathering.is_some() {
            l.light_gathering
        } else {
            l.transmission
        };
        let a = hole_for_transmission(f, g, label)?;
        let h = height_for_alpha(alpha, a, k)?;
        return finish(
            h,
            a + g,
            g,
            vec!["height", "pitch"],
            format!("{from} ⇒ a = 2fg/(1 − 2f) (Eq. 5), w = a + g, H from α (Eq. 1)"),
        );
    }

    match (p.height, p.pitch, p.wall) {
        (Some(h), Some(w), Some(g)) => {
            let a = optics::hole_width(w, g)?;
            let got = optics::alpha_rad(h, a, k)?.to_degrees();
            if (got - alpha_deg).abs() > ALPHA_TOLERANCE_DEG {
                return Err(SolveError::Inconsistent(format!(
                    "{} = {}° but {} = {}, {} = {}, {} = {} give α = {}° (Eq. 1); tolerance {}°; give only three of them",
                    l.alpha,
                    round_sig(alpha_deg, 10),
                    l.height,
                    format_length(h),
                    l.pitch,
                    format_length(w),
                    l.wall,
                    format_length(g),
                    round_sig(got, 8),
                    ALPHA_TOLERANCE_DEG
                )));
            }
            finish(
                h,
                w,
                g,
                vec![],
                format!(
                    "all four given and consistent within {ALPHA_TOLERANCE_DEG}°; α recomputed from H, w, g"
                ),
            )
        }
        (Some(h), Some(w), None) => {
            let a = hole_for_alpha(alpha, h, k)?;
            if a >= w {
                return Err(SolveError::NoSolution(format!(
                    "{} = {}° at {} = {} needs a hole of {}, which leaves no wall within {} = {}",
                    l.alpha,
                    round_sig(alpha_deg, 10),
                    l.height,
                    format_length(h),
                    format_length(a),
                    l.pitch,
                    format_length(w)
                )));
            }
            finish(
                h,
                w,
                w - a,
                vec!["wall"],
                "a from α and H (Eq. 1), g = w − a".into(),
            )
        }
        (Some(h), None, Some(g)) => {
            let a = hole_for_alpha(alpha, h, k)?;
            finish(
                h,
                a + g,
                g,
                vec!["pitch"],
                "a from α and H (Eq. 1), w = a + g".into(),
            )
        }
        (None, Some(w), Some(g)) => {
            let a = optics::hole_width(w, g)?;
            let h = height_for_alpha(alpha, a, k)?;
            finish(
                h,
                w,
                g,
                vec!["height"],
                "a = w − g, H from α (Eq. 1)".into(),
            )
        }
        _ => Err(SolveError::Underdetermined(format!(
            "not enough to solve (given: {}); {}",
            names.join(", "),
            supported(&l)
        ))),
    }
}

/// What `soller solve --json` prints: the solved dimensions at top level, which of them were
/// computed and how, and the full optics report of the result (its keys flattened in).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SolveReport {
    /// H, mm.
    pub height_mm: f64,
    /// w, mm.
    pub pitch_mm: f64,
    /// g, mm.
    pub wall_mm: f64,
    /// Which of height, pitch, wall were computed.
    pub solved: Vec<&'static str>,
    /// How, in one sentence.
    pub method: String,
    /// The fabrication check of the result when solved with `--process`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fabrication: Option<ProcessCheck>,
    /// The optics of the result.
    #[serde(flatten)]
    pub optics: optics::OpticsReport,
}

impl SolveReport {
    /// Combines a solution and the optics report of its geometry.
    pub fn new(s: &Solution, optics: optics::OpticsReport) -> Self {
        SolveReport {
            height_mm: s.height,
            pitch_mm: s.pitch,
            wall_mm: s.wall,
            solved: s.solved.clone(),
            method: s.method.clone(),
            fabrication: None,
            optics,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Inverse design within a fabrication process
// ---------------------------------------------------------------------------------------

/// Applies a process's limits to an inverse-design problem, before solving:
///
/// * no wall, pitch or minimum wall given: the minimum wall becomes the process's
///   (with α and H, that is the design with the most light: thinnest wall);
/// * only α given (no H, w, g): H becomes the tallest the process allows,
///   min(max H/g × minimum wall, maximum height), which maximises light at that wall
///   (f = a/(2(a + g)) grows with a = H·tan(α/2)).
///
/// Returns one line per change made. The solution must still pass [`crate::fab::check_dimensions`].
pub fn constrain(problem: &mut Problem, limits: &Limits) -> Vec<String> {
    let mut notes = Vec::new();
    if problem.wall.is_none() && problem.pitch.is_none() && problem.min_wall.is_none() {
        if problem.alpha_deg.is_some() && problem.height.is_none() {
            let h =
                (limits.max_aspect_wall.value * limits.min_wall.value).min(limits.max_height.value);
            problem.height = Some(h);
            notes.push(format!(
                "height H = {} = min(max H/g {} × minimum wall {}, maximum height {}): the tallest plate, hence the widest hole and the most light, the process allows",
                format_length(h),
                round_sig(limits.max_aspect_wall.value, 4),
                format_length(limits.min_wall.value),
                format_length(limits.max_height.value)
            ));
        }
        if problem.alpha_deg.is_some() && problem.height.is_some() {
            problem.min_wall = Some(limits.min_wall.value);
            notes.push(format!(
                "minimum wall {} from the process",
                format_length(limits.min_wall.value)
            ));
        }
    }
    notes
}

/// The error `soller solve --process` reports when the solution breaks a limit.
pub fn infeasible(check: &ProcessCheck) -> SolveError {
    let failed: Vec<String> = check
        .checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{}: {}", c.field, c.message))
        .collect();
    SolveError::NoSolution(format!(
        "the solution breaks the limits of {}: {}",
        check.title,
        failed.join("; ")
    ))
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
