//! The search of `soller solve --process`: every free dimension within the process's limits,
//! each candidate judged by the caller's verdict.
//!
//! # Design
//!
//! `solve` sits below the evaluation layer, so it never judges a design itself: [`search`]
//! takes the verdict as a closure (`soller solve` passes one that builds the candidate's
//! collimator and optics and calls `crate::verdict::assess`) and only ranks what it is told.
//!
//! * α fixes the hole at every height: a = H·tan(α/2) flat, the inverse of Eq. 1 when bent.
//!   A given pitch fixes the wall g = w − a, a given wall fixes g; otherwise g is free.
//! * At one height, every process check that involves the wall is a lower bound on g (the
//!   minimum wall, H/g, the mask's space and aspect ratio, the two-photon collapse
//!   min(H, a)/g) or grows with g (the two-photon write time, while the holes are wider than
//!   four hatch distances); the wave figures depend on H and a only; and L = (NA·f)² with
//!   f = a/(2(a + g)) falls as g grows. So the best free wall at a height is the thinnest the
//!   limits allow, [`thinnest_wall`], and it is the one candidate judged there. The verdict
//!   still decides: a limit this rule does not know makes the candidate fail, never pass.
//! * Heights, when free: a log grid of [`PER_DECADE`] points per decade from half the height
//!   at which the hole reaches the process's smallest hole up to the maximum height. Between
//!   neighbours that both fail for different reasons (the collimation unverified below, the
//!   write time too long above), bisection looks for a window where both are met. Then the
//!   best point is refined between its neighbours: bisection down to the edge where
//!   candidates start to pass (or reach the best light), bisection up to the edge where they
//!   stop passing while the light still grows, golden-section search when the best lies
//!   between two passing, darker neighbours. Deterministic: the same input judges the same
//!   candidates.
//! * The grid runs top down, and a candidate whose Eq. 6 L (an upper bound of the effective
//!   light: the wave factor is at most 1) cannot beat the best so far, nor tie it at a smaller
//!   height, is not judged: the wave model, the expensive part of a verdict, runs only where
//!   it can matter.
//! * A candidate counts when the verdict passes and no check of the process leans on the
//!   at-limit tolerance, which exists for rounded inputs (smallest margin at least
//!   1 − [`REL_TOL`]). Candidates are ranked by the verdict's effective light gathering (L
//!   times the wave model's T(0) where the regime is not geometric); within [`TIE_REL`] the
//!   thinner plate wins.
//! * When nothing counts, the error names, per range of heights, the checks that failed and
//!   the limits among them.

use crate::fab::{Check, Limits, ProcessCheck, REL_TOL};
use crate::units::{format_length, format_sig, round_sig};

use super::solver::validate;
use super::{Problem, Solution, SolveError, height_for_alpha, hole_for_alpha, infeasible, solve};

/// Grid points per decade of height.
pub const PER_DECADE: f64 = 3.0;

/// Relative difference in effective light below which two candidates count as equal (then
/// the thinner plate wins).
pub const TIE_REL: f64 = 1e-6;

/// Relative width of a height bracket at which bisection stops.
const BISECT_REL: f64 = 1e-6;

/// Most bisection steps per edge.
const BISECT_STEPS: usize = 24;

/// Golden-section steps (the bracket shrinks to 0.618¹² ≈ 0.3 % of two grid steps).
const GOLDEN_STEPS: usize = 12;

/// One candidate design, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// H.
    pub height: f64,
    /// w = a + g.
    pub pitch: f64,
    /// g.
    pub wall: f64,
}

/// Whether a candidate collimates, as the caller's verdict says (the evaluation layer's
/// `Collimation`, which `solve` cannot name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveVerdict {
    /// Geometric at every wavelength.
    Geometric,
    /// Not geometric, but the wave model shows it collimates.
    Wave,
    /// The wave model shows it does not collimate.
    Fails,
    /// Not geometric and not simulated.
    Unverified,
}

impl WaveVerdict {
    /// `geometric`, `wave`, `fails` or `unverified`.
    pub fn as_str(self) -> &'static str {
        match self {
            WaveVerdict::Geometric => "geometric",
            WaveVerdict::Wave => "wave",
            WaveVerdict::Fails => "fails",
            WaveVerdict::Unverified => "unverified",
        }
    }
}

/// The caller's verdict on one candidate; the search combines none of these itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Fabricable and collimating.
    pub passes: bool,
    /// Passes the process's checks.
    pub fabricable: bool,
    /// Whether it collimates.
    pub collimation: WaveVerdict,
    /// The effective light gathering (`None` when unverified).
    pub light_effective: Option<f64>,
    /// The check of the process searched in.
    pub fabrication: ProcessCheck,
    /// One phrase on the wave figures, e.g. `T(0) = 0.00314 at 650 nm`; empty when
    /// geometric.
    pub wave_note: String,
}

/// A verdict and whatever else the caller keeps of the candidate (its optics, its
/// assessment), handed back with the winner.
#[derive(Debug, Clone)]
pub struct Judged<T> {
    /// The verdict.
    pub verdict: Verdict,
    /// The caller's data.
    pub extra: T,
}

/// The design the search found.
#[derive(Debug, Clone)]
pub struct Found<T> {
    /// The dimensions, how they were found.
    pub solution: Solution,
    /// Its verdict and the caller's data.
    pub judged: Judged<T>,
    /// One line per thing the user should know about the search.
    pub notes: Vec<String>,
}

/// The thinnest wall the limits allow at height `height` (mm): the largest of the minimum
/// wall, H/(max H/g), the mask's minimum space and H/(max mask aspect), and `min_wall`
/// when given. The two-photon collapse min(H, a)/g uses the H/g limit and so is implied.
pub fn thinnest_wall(height: f64, limits: &Limits, min_wall: Option<f64>) -> f64 {
    let mut g = limits
        .min_wall
        .value
        .max(height / limits.max_aspect_wall.value);
    if let Some(m) = &limits.mask {
        g = g.max(m.min_space.value).max(height / m.max_aspect.value);
    }
    if let Some(u) = min_wall {
        g = g.max(u);
    }
    g
}

/// One judged height.
struct Point<T> {
    height: f64,
    /// `None` when no wall is left at this height (a given pitch narrower than the hole),
    /// Eq. 1 cannot be inverted there, or the candidate was pruned.
    judged: Option<(Candidate, Judged<T>)>,
    /// Not judged: its Eq. 6 L cannot beat the best so far.
    pruned: bool,
    /// Eq. 6's L of the candidate, an upper bound of its effective light.
    bound: Option<f64>,
}

impl<T> Point<T> {
    /// The effective light when the candidate counts.
    fn light(&self) -> Option<f64> {
        let (_, j) = self.judged.as_ref()?;
        let v = &j.verdict;
        let strict = v
            .fabrication
            .checks
            .iter()
            .all(|c| c.margin >= 1.0 - REL_TOL);
        if v.passes && strict {
            v.light_effective
        } else {
            None
        }
    }
}

/// True when (light `a` at height `ha`) beats (light `b` at height `hb`).
fn better(a: f64, ha: f64, b: f64, hb: f64) -> bool {
    a > b * (1.0 + TIE_REL) || (a >= b * (1.0 - TIE_REL) && ha < hb)
}

fn curvature(r: Option<f64>) -> f64 {
    match r {
        Some(r) if r != 0.0 => 1.0 / r,
        _ => 0.0,
    }
}

/// The search's state: the problem, the judge and every point judged.
struct Run<'a, T, F> {
    alpha: f64,
    curvature: f64,
    problem: &'a Problem,
    limits: &'a Limits,
    judge: F,
    points: Vec<Point<T>>,
}

impl<T, E, F> Run<'_, T, F>
where
    F: FnMut(&Candidate) -> Result<Judged<T>, E>,
{
    /// Judges height `h` (with its wall) and returns the point's index.
    fn eval(&mut self, h: f64) -> Result<usize, E> {
        if let Some(i) = self.points.iter().position(|p| p.height == h) {
            return Ok(i);
        }
        let cand = hole_for_alpha(self.alpha, h, self.curvature)
            .ok()
            .and_then(|a| {
                let g = match (self.problem.pitch, self.problem.wall) {
                    (Some(w), _) => w - a,
                    (None, Some(g)) => g,
                    (None, None) => thinnest_wall(h, self.limits, self.problem.min_wall),
                };
                (g > 0.0 && g.is_finite()).then_some(Candidate {
                    height: h,
                    pitch: a + g,
                    wall: g,
                })
            });
        // Eq. 6's L bounds the effective light from above (the wave factor is at most 1): a
        // candidate that cannot beat the best so far, nor tie it lower down, is not judged.
        let bound = cand.map(|c| {
            let na = (self.alpha / 2.0).sin();
            (na * (c.pitch - c.wall) / (2.0 * c.pitch)).powi(2)
        });
        let pruned = match (bound, self.best()) {
            (Some(ub), Some(b)) => {
                let lb = self.light(b).unwrap_or(0.0);
                !better(ub, h, lb, self.points[b].height)
            }
            _ => false,
        };
        let judged = match cand {
            Some(c) if !pruned => Some((c, (self.judge)(&c)?)),
            _ => None,
        };
        self.points.push(Point {
            height: h,
            judged,
            pruned,
            bound,
        });
        Ok(self.points.len() - 1)
    }

    fn light(&self, i: usize) -> Option<f64> {
        self.points[i].light()
    }

    /// Every point's index, by height.
    fn sorted(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.points.len()).collect();
        v.sort_by(|&a, &b| self.points[a].height.total_cmp(&self.points[b].height));
        v
    }

    /// Bisection on log H between `fail` (predicate false) and `pass` (true); returns the
    /// index of the judged point nearest `fail` for which the predicate holds.
    fn bisect(
        &mut self,
        mut fail: f64,
        mut pass: usize,
        pred: &dyn Fn(&Point<T>) -> bool,
    ) -> Result<usize, E> {
        for _ in 0..BISECT_STEPS {
            let hp = self.points[pass].height;
            if (hp / fail).ln().abs() < BISECT_REL {
                break;
            }
            let mid = (hp * fail).sqrt();
            let i = self.eval(mid)?;
            if pred(&self.points[i]) {
                pass = i;
            } else {
                fail = mid;
            }
        }
        Ok(pass)
    }

    /// Golden-section search for the most light on log H in [lo, hi].
    fn golden(&mut self, lo: f64, hi: f64) -> Result<(), E> {
        let r = (5f64.sqrt() - 1.0) / 2.0;
        let (mut a, mut b) = (lo.ln(), hi.ln());
        let score = |run: &Self, i: usize| run.light(i).unwrap_or(f64::NEG_INFINITY);
        let mut c = b - r * (b - a);
        let mut d = a + r * (b - a);
        let mut fc = {
            let i = self.eval(c.exp())?;
            score(self, i)
        };
        let mut fd = {
            let i = self.eval(d.exp())?;
            score(self, i)
        };
        for _ in 0..GOLDEN_STEPS {
            if fc >= fd {
                b = d;
                d = c;
                fd = fc;
                c = b - r * (b - a);
                let i = self.eval(c.exp())?;
                fc = score(self, i);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + r * (b - a);
                let i = self.eval(d.exp())?;
                fd = score(self, i);
            }
        }
        Ok(())
    }

    /// The best counting point so far.
    fn best(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, p) in self.points.iter().enumerate() {
            let Some(l) = p.light() else { continue };
            let wins = best.is_none_or(|(b, lb)| better(l, p.height, lb, self.points[b].height));
            if wins {
                best = Some((i, l));
            }
        }
        best.map(|(i, _)| i)
    }
}

/// Searches every free dimension of `problem` within `limits` (the process `title`) and
/// returns the passing design with the most effective light, each candidate judged by
/// `judge`. `height_cap`, when given, is a height the plate must stay below for the caller's
/// other inputs (e.g. the smallest emitter distance) and the phrase that says why. A problem
/// whose dimensions are all fixed (two of H, w, g with α, a target L or f, or no α) is solved
/// as [`solve`] does and judged once. See the module docs for the rules.
pub fn search<T, E, F>(
    problem: &Problem,
    limits: &Limits,
    title: &str,
    height_cap: Option<(f64, &str)>,
    judge: F,
) -> Result<Found<T>, E>
where
    F: FnMut(&Candidate) -> Result<Judged<T>, E>,
    E: From<SolveError>,
{
    let p = problem;
    let fixed = [p.height, p.pitch, p.wall]
        .iter()
        .filter(|v| v.is_some())
        .count();
    let determined = p.alpha_deg.is_none()
        || fixed >= 2
        || p.light_gathering.is_some()
        || p.transmission.is_some();
    if determined {
        return judge_solution(p, judge);
    }
    let alpha_deg = p.alpha_deg.unwrap_or_default();
    validate(p)?;
    let alpha = alpha_deg.to_radians();
    let k = curvature(p.bend_radius);
    let mut run = Run {
        alpha,
        curvature: k,
        problem: p,
        limits,
        judge,
        points: Vec::new(),
    };
    let (lo, hi) = match p.height {
        Some(h) => (h, h),
        None => height_range(alpha, k, p, limits, height_cap.map(|c| c.0)),
    };
    let n = if lo == hi {
        1
    } else {
        ((hi / lo).log10() * PER_DECADE).ceil().max(2.0) as usize + 1
    };
    let grid: Vec<f64> = (0..n)
        .map(|i| {
            if i + 1 == n {
                hi
            } else {
                lo * (hi / lo).powf(i as f64 / (n - 1) as f64)
            }
        })
        .collect();
    // Top down: the tall plates gather the most light, so the best is known early and the
    // bound prunes the short plates that cannot reach it.
    for &h in grid.iter().rev() {
        run.eval(h)?;
    }
    windows(&mut run)?;
    if let Some(b) = run.best() {
        refine(&mut run, b)?;
    }
    let Some(best) = run.best() else {
        let mut m = conflict(&run.points, alpha_deg, title, limits, p);
        if let Some((c, why)) = height_cap
            && p.height.is_none()
            && c < limits.max_height.value
        {
            m.push_str(&format!(
                " (heights searched below {}: {why})",
                format_length(c)
            ));
        }
        return Err(SolveError::NoSolution(m).into());
    };
    let mut notes = search_notes(&run.points, best, lo, hi, n, title, limits, p);
    if let Some((c, why)) = height_cap
        && p.height.is_none()
        && c < limits.max_height.value
    {
        notes.push(format!("heights kept below {}: {why}", format_length(c)));
    }
    let point = run.points.swap_remove(best);
    let Some((c, judged)) = point.judged else {
        return Err(
            SolveError::NoSolution("internal: the best candidate has no design".into()).into(),
        );
    };
    let light = judged.verdict.light_effective.unwrap_or(0.0);
    let method = format!(
        "searched {} within the limits of {title}, the thinnest wall the limits allow at each height, every candidate judged by the full verdict: the most effective light L = {} ({} collimation) at H = {}, g = {}",
        if p.height.is_some() {
            "the wall".to_string()
        } else {
            format!(
                "{} heights from {} to {}",
                run.points.len(),
                format_length(lo),
                format_length(hi)
            )
        },
        format_sig(light, 6),
        judged.verdict.collimation.as_str(),
        format_length(c.height),
        format_length(c.wall)
    );
    let mut solved = Vec::new();
    if p.height.is_none() {
        solved.push("height");
    }
    if p.pitch.is_none() {
        solved.push("pitch");
    }
    if p.wall.is_none() {
        solved.push("wall");
    }
    let alpha_got = crate::optics::alpha_rad(c.height, c.pitch - c.wall, k)
        .map_err(SolveError::from)?
        .to_degrees();
    Ok(Found {
        solution: Solution {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            alpha_deg: alpha_got,
            solved,
            method,
        },
        judged,
        notes,
    })
}

/// The heights the grid spans: from half the height at which the hole reaches the process's
/// smallest hole (so that the edge is bracketed) to the maximum height, below the height at
/// which the hole fills a given pitch and below the caller's cap.
fn height_range(alpha: f64, k: f64, p: &Problem, limits: &Limits, cap: Option<f64>) -> (f64, f64) {
    let mut hi = limits.max_height.value;
    if let Some(c) = cap {
        hi = hi.min(c * (1.0 - 1e-6));
    }
    if let Some(w) = p.pitch
        && let Ok(h) = height_for_alpha(alpha, w, k)
    {
        hi = hi.min(h * (1.0 - 1e-6));
    }
    let hole = limits.mask.as_ref().map_or(limits.min_hole.value, |m| {
        m.min_feature.value.max(limits.min_hole.value)
    });
    let lo = height_for_alpha(alpha, hole, k).map_or(hi * 1e-6, |h| h / 2.0);
    if lo < hi { (lo, hi) } else { (hi / 2.0, hi) }
}

/// Looks between neighbouring heights that both fail, for different reasons (say, the
/// collimation unverified below and the write time too long above): a window where both are
/// met may lie between them. Bisection keeps each side whose ends still fail differently.
fn windows<T, E, F>(run: &mut Run<'_, T, F>) -> Result<(), E>
where
    F: FnMut(&Candidate) -> Result<Judged<T>, E>,
{
    let order = run.sorted();
    for pair in order.windows(2) {
        let (i, j) = (pair[0], pair[1]);
        let judged = |run: &Run<'_, T, F>, k: usize| {
            run.points[k].judged.is_some() && run.light(k).is_none()
        };
        if !judged(run, i) || !judged(run, j) {
            continue;
        }
        let (ki, kj) = (reasons(&run.points[i]).0, reasons(&run.points[j]).0);
        if ki == kj {
            continue;
        }
        // Eq. 6's L grows with H at the thinnest wall: the upper end bounds the window.
        if let (Some(b), Some(ub)) = (run.best(), run.points[j].bound) {
            let lb = run.light(b).unwrap_or(0.0);
            if !better(ub, run.points[i].height, lb, run.points[b].height) {
                continue;
            }
        }
        // Split while the ends fail for different reasons; a midpoint that fails for a third
        // reason leaves two such brackets. Stops at the first candidate that counts.
        let mut stack = vec![(i, j)];
        let mut budget = 2 * BISECT_STEPS;
        while let Some((a, b)) = stack.pop() {
            let (ha, hb) = (run.points[a].height, run.points[b].height);
            if budget == 0 || (hb / ha).ln() < BISECT_REL {
                continue;
            }
            budget -= 1;
            let m = run.eval((ha * hb).sqrt())?;
            if run.light(m).is_some() {
                break;
            }
            if run.points[m].pruned || run.points[m].judged.is_none() {
                continue;
            }
            let (ka, kb, km) = (
                reasons(&run.points[a]).0,
                reasons(&run.points[b]).0,
                reasons(&run.points[m]).0,
            );
            if km != kb {
                stack.push((m, b));
            }
            if km != ka {
                stack.push((a, m));
            }
        }
    }
    Ok(())
}

/// Refines around the best point: between its nearest judged neighbours below and above.
fn refine<T, E, F>(run: &mut Run<'_, T, F>, best_i: usize) -> Result<(), E>
where
    F: FnMut(&Candidate) -> Result<Judged<T>, E>,
{
    let best_l = run.light(best_i).unwrap_or(0.0);
    let order = run.sorted();
    let Some(pos) = order.iter().position(|&i| i == best_i) else {
        return Ok(());
    };
    let left = pos.checked_sub(1).map(|j| order[j]);
    let right = order.get(pos + 1).copied();
    let lower = |run: &Run<'_, T, F>, i: usize| {
        run.points[i].pruned || run.light(i).is_some_and(|l| l < best_l * (1.0 - TIE_REL))
    };
    let fails = |run: &Run<'_, T, F>, i: usize| !run.points[i].pruned && run.light(i).is_none();
    match (left, right) {
        (Some(l), Some(r)) if lower(run, l) && lower(run, r) => {
            let (hl, hr) = (run.points[l].height, run.points[r].height);
            run.golden(hl, hr)?;
        }
        _ => {
            if let Some(l) = left {
                // Down to where candidates start to pass, or to reach the best light.
                let hl = run.points[l].height;
                let pred =
                    move |pt: &Point<T>| pt.light().is_some_and(|x| x >= best_l * (1.0 - TIE_REL));
                run.bisect(hl, best_i, &pred)?;
            }
            if let Some(r) = right
                && fails(run, r)
                && left.is_none_or(|l| lower(run, l) || fails(run, l))
            {
                // Up to where candidates stop passing, while the light still grows.
                let hr = run.points[r].height;
                let pred = |pt: &Point<T>| pt.light().is_some();
                run.bisect(hr, best_i, &pred)?;
            }
        }
    }
    Ok(())
}

/// Why a judged point does not count: one key per failing check (or the collimation), and
/// the lines that say so.
fn reasons<T>(p: &Point<T>) -> (Vec<&'static str>, Vec<String>) {
    let Some((_, j)) = &p.judged else {
        return (vec!["geometry"], vec!["no design at this height (no wall is left within the pitch, or Eq. 1 gives no hole for α)".into()]);
    };
    let v = &j.verdict;
    let mut keys = Vec::new();
    let mut lines = Vec::new();
    for c in v
        .fabrication
        .checks
        .iter()
        .filter(|c| !c.pass || c.margin < 1.0 - REL_TOL)
    {
        keys.push(c.id);
        lines.push(format!("{}: {}", c.field, c.message));
    }
    match v.collimation {
        WaveVerdict::Fails => {
            keys.push("collimation");
            lines.push(format!("does not collimate ({})", v.wave_note));
        }
        WaveVerdict::Unverified => {
            keys.push("unverified");
            lines.push(format!(
                "collimation unverified: the wave model did not run ({})",
                v.wave_note
            ));
        }
        WaveVerdict::Geometric | WaveVerdict::Wave => {}
    }
    (keys, lines)
}

fn limit_text(c: &Check) -> String {
    let v = match c.unit {
        "mm" => format_length(c.limit),
        "h" => format!("{} h", format_sig(c.limit, 3)),
        _ => format_sig(c.limit, 4),
    };
    format!("{} {v}", c.what)
}

/// The error when no candidate passes: per range of heights the checks that failed, then
/// the limits among them.
fn conflict<T>(
    points: &[Point<T>],
    alpha_deg: f64,
    title: &str,
    limits: &Limits,
    p: &Problem,
) -> String {
    let mut order: Vec<&Point<T>> = points.iter().collect();
    order.sort_by(|a, b| a.height.total_cmp(&b.height));
    let mut segments: Vec<(f64, f64, Vec<&'static str>, Vec<String>)> = Vec::new();
    for pt in &order {
        let (keys, lines) = reasons(pt);
        match segments.last_mut() {
            Some(s) if s.2 == keys => s.1 = pt.height,
            _ => segments.push((pt.height, pt.height, keys, lines)),
        }
    }
    let mut named: Vec<String> = Vec::new();
    for pt in &order {
        if let Some((_, j)) = &pt.judged {
            for c in j.verdict.fabrication.checks.iter().filter(|c| !c.pass) {
                let t = limit_text(c);
                if !named.contains(&t) {
                    named.push(t);
                }
            }
        }
    }
    let parts: Vec<String> = segments
        .iter()
        .map(|(a, b, _, lines)| {
            let range = if a == b {
                format!("H = {}", format_length(*a))
            } else {
                format!("H = {} to {}", format_length(*a), format_length(*b))
            };
            format!("{range}: {}", lines.join(", "))
        })
        .collect();
    let wall = match (p.pitch, p.wall) {
        (Some(w), _) => format!("the wall g = {} − a", format_length(w)),
        (None, Some(g)) => format!("the wall {}", format_length(g)),
        (None, None) => format!(
            "the thinnest wall the limits allow (minimum wall {}, max H/g {})",
            format_length(limits.min_wall.value),
            round_sig(limits.max_aspect_wall.value, 4)
        ),
    };
    let limits_line = if named.is_empty() {
        String::new()
    } else {
        format!("; the limits in conflict: {}", named.join(" and "))
    };
    format!(
        "no design at α = {}° passes {title}: {} judged with {wall}, and none passes — {}{limits_line}",
        round_sig(alpha_deg, 8),
        if order.len() == 1 {
            "the one candidate was".to_string()
        } else {
            format!(
                "{} heights up to the maximum {} were",
                order.len(),
                format_length(limits.max_height.value)
            )
        },
        parts.join("; ")
    )
}

/// The notes on a successful search: what was searched, what did not count and why.
#[allow(clippy::too_many_arguments)]
fn search_notes<T>(
    points: &[Point<T>],
    best: usize,
    lo: f64,
    hi: f64,
    grid: usize,
    title: &str,
    limits: &Limits,
    p: &Problem,
) -> Vec<String> {
    let mut notes = Vec::new();
    if p.height.is_none() {
        notes.push(format!(
            "searched H from {} to {} (at most the maximum height of {title}): {grid} grid heights and {} refinements ({} not judged: their Eq. 6 L, an upper bound, cannot beat the best), the wall at each the thinnest its limits allow{}",
            format_length(lo),
            format_length(hi),
            points.len().saturating_sub(grid),
            points.iter().filter(|p| p.pruned).count(),
            if p.pitch.is_none() && p.wall.is_none() {
                format!(
                    " (g = max(minimum wall {}, H / max H/g {}{}))",
                    format_length(limits.min_wall.value),
                    round_sig(limits.max_aspect_wall.value, 4),
                    if limits.mask.is_some() { ", the mask's space and aspect ratio" } else { "" }
                )
            } else {
                String::new()
            }
        ));
    }
    let count = |w: WaveVerdict| -> Vec<f64> {
        let mut v: Vec<f64> = points
            .iter()
            .filter_map(|pt| {
                let (_, j) = pt.judged.as_ref()?;
                (j.verdict.fabricable && j.verdict.collimation == w).then_some(pt.height)
            })
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let range = |v: &[f64]| match (v.first(), v.last()) {
        (Some(a), Some(b)) if a != b => {
            format!("H = {} to {}", format_length(*a), format_length(*b))
        }
        (Some(a), _) => format!("H = {}", format_length(*a)),
        _ => String::new(),
    };
    let fails = count(WaveVerdict::Fails);
    if !fails.is_empty() {
        notes.push(format!(
            "rejected {} fabricable height(s) that do not collimate by the wave model ({})",
            fails.len(),
            range(&fails)
        ));
    }
    let unverified = count(WaveVerdict::Unverified);
    if !unverified.is_empty() {
        notes.push(format!(
            "skipped {} fabricable height(s) whose collimation is unverified: the wave model did not run there ({}); `soller wave` simulates one",
            unverified.len(),
            range(&unverified)
        ));
    }
    if let Some((_, j)) = &points[best].judged
        && !j.verdict.wave_note.is_empty()
    {
        notes.push(format!(
            "collimation {} by the wave model: {}",
            j.verdict.collimation.as_str(),
            j.verdict.wave_note
        ));
    }
    notes
}

/// A problem with every dimension fixed: solved as [`solve`] does, then judged once. Refused
/// when it cannot be made in the process or the wave model shows it does not collimate; an
/// unverified collimation is said in the notes.
fn judge_solution<T, E, F>(p: &Problem, mut judge: F) -> Result<Found<T>, E>
where
    F: FnMut(&Candidate) -> Result<Judged<T>, E>,
    E: From<SolveError>,
{
    let s = solve(p)?;
    let judged = judge(&Candidate {
        height: s.height,
        pitch: s.pitch,
        wall: s.wall,
    })?;
    let v = &judged.verdict;
    if !v.fabricable {
        return Err(infeasible(&v.fabrication).into());
    }
    let mut notes = Vec::new();
    match v.collimation {
        WaveVerdict::Fails => {
            return Err(SolveError::NoSolution(format!(
                "the solution (H = {}, w = {}, g = {}) can be made but does not collimate: {}",
                format_length(s.height),
                format_length(s.pitch),
                format_length(s.wall),
                v.wave_note
            ))
            .into());
        }
        WaveVerdict::Unverified => notes.push(format!(
            "collimation unverified: the regime is not geometric and the wave model did not run ({}); no pass is given",
            v.wave_note
        )),
        WaveVerdict::Wave => notes.push(format!("collimation by the wave model: {}", v.wave_note)),
        WaveVerdict::Geometric => {}
    }
    Ok(Found {
        solution: s,
        judged,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fab::{Dimensions, Preset, check_dimensions};
    use crate::optics;

    /// A toy judge: the real checks of `preset` on the dimensions (no outline) and a wave
    /// rule by height: fails below `fails_below`, transmits `t` up to `geometric_from`,
    /// geometric above.
    fn toy(
        preset: Preset,
        fails_below: f64,
        t: f64,
        geometric_from: f64,
    ) -> impl FnMut(&Candidate) -> Result<Judged<()>, SolveError> {
        move |c: &Candidate| {
            let limits = preset.limits();
            let fab = check_dimensions(
                preset,
                &limits,
                &Dimensions {
                    height: c.height,
                    pitch: c.pitch,
                    wall: c.wall,
                    outline: None,
                    bend_radius: None,
                },
            );
            let a = c.pitch - c.wall;
            let na = optics::numerical_aperture(optics::alpha_rad(c.height, a, 0.0)?);
            let l = optics::light_gathering(na, optics::transmission_1d(c.pitch, c.wall));
            let (collimation, factor) = if c.height < fails_below {
                (WaveVerdict::Fails, 0.003)
            } else if c.height < geometric_from {
                (WaveVerdict::Wave, t)
            } else {
                (WaveVerdict::Geometric, 1.0)
            };
            let collimates = matches!(collimation, WaveVerdict::Geometric | WaveVerdict::Wave);
            Ok(Judged {
                verdict: Verdict {
                    passes: fab.pass && collimates,
                    fabricable: fab.pass,
                    collimation,
                    light_effective: Some(l * factor),
                    fabrication: fab,
                    wave_note: String::new(),
                },
                extra: (),
            })
        }
    }

    fn alpha_only(deg: f64) -> Problem {
        Problem {
            alpha_deg: Some(deg),
            ..Problem::new()
        }
    }

    #[test]
    fn sla_takes_the_thinnest_plate_on_the_plateau() {
        // Minimum wall 0.4 mm, H/g ≤ 10: L grows with H until H = 4 mm, then stays.
        let p = alpha_only(15.19);
        let limits = Preset::Sla.limits();
        let found = search(&p, &limits, "SLA", None, toy(Preset::Sla, 0.0, 1.0, 0.0)).unwrap();
        let s = &found.solution;
        assert!((s.height / 4.0 - 1.0).abs() < 1e-5, "{s:?}");
        assert!((s.wall - 0.4).abs() < 1e-12, "{s:?}");
        assert!((s.alpha_deg - 15.19).abs() < 1e-9);
        assert_eq!(s.solved, vec!["height", "pitch", "wall"]);
    }

    #[test]
    fn a_design_that_does_not_collimate_is_never_chosen() {
        // Two-photon: the old rule's 5 µm plate fails; the wave regime transmits 0.9; the
        // geometric regime from 0.9 mm wins with its full light, at its thinnest plate.
        let p = alpha_only(15.19);
        let limits = Preset::TwoPhoton.limits();
        let found = search(
            &p,
            &limits,
            "two-photon",
            None,
            toy(Preset::TwoPhoton, 0.02, 0.9, 0.9),
        )
        .unwrap();
        let s = &found.solution;
        assert_eq!(found.judged.verdict.collimation, WaveVerdict::Geometric);
        assert!((s.height / 0.9 - 1.0).abs() < 1e-5, "{s:?}");
        assert!(
            found.notes.iter().any(|n| n.contains("do not collimate")),
            "{:?}",
            found.notes
        );
        // With no geometric regime within the limits the wave design wins, not the failing one.
        let found = search(
            &p,
            &limits,
            "two-photon",
            None,
            toy(Preset::TwoPhoton, 0.02, 0.9, 100.0),
        )
        .unwrap();
        assert_eq!(found.judged.verdict.collimation, WaveVerdict::Wave);
        assert!(found.solution.height >= 0.02);
    }

    #[test]
    fn a_given_pitch_finds_the_window_between_two_limits() {
        // FDM, w = 4 mm: the hole needs H ≥ 2 mm / tan(α/2) = 15 mm, H/g ≤ 10 with
        // g = w − H·tan(α/2) needs H ≤ 4 mm / (tan(α/2) + 0.1) = 17.14 mm; f = a/(2w) grows
        // with H, so the tallest plate in the window wins. No grid point falls inside it.
        let p = Problem {
            alpha_deg: Some(15.19),
            pitch: Some(4.0),
            ..Problem::new()
        };
        let t = (15.19f64.to_radians() / 2.0).tan();
        let limits = Preset::Fdm.limits();
        let found = search(&p, &limits, "FDM", None, toy(Preset::Fdm, 0.0, 1.0, 0.0)).unwrap();
        let s = &found.solution;
        assert!((s.height / (4.0 / (t + 0.1)) - 1.0).abs() < 1e-5, "{s:?}");
        assert_eq!(s.pitch, 4.0);
        assert_eq!(s.solved, vec!["height", "wall"]);
    }

    #[test]
    fn no_design_names_the_conflicting_limits() {
        let p = alpha_only(5.0);
        let limits = Preset::Fdm.limits();
        let e = search(&p, &limits, "FDM", None, toy(Preset::Fdm, 0.0, 1.0, 0.0)).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("limits in conflict") && m.contains("H/a"), "{m}");
    }

    #[test]
    fn a_fixed_design_that_breaks_a_limit_is_refused() {
        let p = Problem {
            alpha_deg: Some(15.19),
            height: Some(6.0),
            pitch: Some(1.6),
            wall: Some(0.8),
            ..Problem::new()
        };
        let limits = Preset::DeepXray.limits();
        let e = search(
            &p,
            &limits,
            "LIGA",
            None,
            toy(Preset::DeepXray, 0.0, 1.0, 0.0),
        )
        .unwrap_err();
        assert!(e.to_string().contains("collimator.height"), "{e}");
    }
}
