//! The solver: which combination of given quantities is solved how.
//!
//! # Design
//!
//! [`solve`] validates the lengths, then dispatches on what is given: the forward case (H, w,
//! g), α with the minimum wall (most light), α with L or f and the wall, or α with two of H,
//! w, g (all four: a consistency check within [`super::ALPHA_TOLERANCE_DEG`]). Unsupported
//! combinations name what was given and list the supported ones.

use crate::optics;
use crate::units::{format_length, round_sig};

use super::{
    ALPHA_TOLERANCE_DEG, Labels, Problem, Solution, SolveError, height_for_alpha, hole_for_alpha,
    hole_for_transmission, transmission_for_light_gathering,
};

fn curvature(r: Option<f64>) -> f64 {
    match r {
        Some(r) if r != 0.0 => 1.0 / r,
        _ => 0.0,
    }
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

/// The checks of the given lengths, bend radius and α that every solve runs first (the
/// process search too): each a one-line error naming the quantity and the rule.
pub(super) fn validate(p: &Problem) -> Result<(), SolveError> {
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
    if let Some(alpha_deg) = p.alpha_deg
        && !(alpha_deg.is_finite() && alpha_deg > 0.0 && alpha_deg < 180.0)
    {
        return Err(SolveError::NoSolution(format!(
            "{} = {alpha_deg}°: a collimation angle must lie strictly between 0° and 180°",
            l.alpha
        )));
    }
    Ok(())
}

/// Solves `p`; see the module docs for the supported combinations and the rules.
pub fn solve(p: &Problem) -> Result<Solution, SolveError> {
    let l = p.labels;
    validate(p)?;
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
