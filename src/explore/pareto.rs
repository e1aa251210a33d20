//! The Pareto front of light gathering against blur.
//!
//! # Design
//!
//! L and b are compared with a relative tolerance, [`REL_TOL`]: two values within it of each
//! other count as equal, so a blur of 5.999999999999998 mm (rounding in Eq. 3) ties with 6 mm
//! instead of beating it. A point is dominated when another eligible point is at least as
//! good in both (within the tolerance) and better beyond the tolerance in one; points equal
//! within the tolerance in both do not dominate each other.
//!
//! Sort the eligible points by b ascending and keep the running maximum of L over the sorted
//! prefix. A point p is dominated exactly when
//!
//! * some point with b ≤ b_p (within the tolerance) has L > L_p beyond it, or
//! * some point with b < b_p beyond the tolerance has L ≥ L_p (within it).
//!
//! Each is "the maximum L of a prefix of the sorted points" against L_p: the prefixes end where
//! the monotone tests b_q ≤≈ b_p and b_q <≉ b_p stop holding (a binary search each), and both
//! L tests are monotone in L_q, so the prefix maximum decides them. O(n log n).

/// The relative tolerance of the front's comparisons: `x` and `y` are equal when
/// |x − y| ≤ `REL_TOL`·max(|x|, |y|). 1e-9 is far above the rounding of Eq. 3 and Eq. 6
/// (~1e-15 relative) and far below any difference a design choice makes.
const REL_TOL: f64 = 1e-9;

/// The tolerance of a comparison of `x` with `y`: [`REL_TOL`]·max(|x|, |y|).
fn tol(x: f64, y: f64) -> f64 {
    REL_TOL * x.abs().max(y.abs())
}

/// `x ≤ y` within the tolerance.
fn le(x: f64, y: f64) -> bool {
    x <= y + tol(x, y)
}

/// `x < y` beyond the tolerance.
fn lt(x: f64, y: f64) -> bool {
    x + tol(x, y) < y
}

/// Marks the Pareto-optimal points of `(eligible, L, b)`: eligible, and no other eligible
/// point has L ≥ and b ≤ with one strict, where values within 1e-9 relative of each other
/// count as equal (so b = 5.999999999999998 ties with b = 6). Points equal within that
/// tolerance do not dominate each other.
pub fn pareto_front(points: &[(bool, f64, f64)]) -> Vec<bool> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| points[i].0).collect();
    // b ascending, then L descending.
    idx.sort_by(|&i, &j| {
        points[i]
            .2
            .total_cmp(&points[j].2)
            .then(points[j].1.total_cmp(&points[i].1))
    });
    // prefix_max[k]: the largest L among the first k sorted points.
    let mut prefix_max = Vec::with_capacity(idx.len() + 1);
    prefix_max.push(f64::NEG_INFINITY);
    for &i in &idx {
        let last = prefix_max.last().copied().unwrap_or(f64::NEG_INFINITY);
        prefix_max.push(last.max(points[i].1));
    }
    let mut out = vec![false; points.len()];
    for &i in &idx {
        let (l, b) = (points[i].1, points[i].2);
        // Points with b_q ≤≈ b_p, and those with b_q clearly below b_p: sorted prefixes.
        let near = idx.partition_point(|&q| le(points[q].2, b));
        let below = idx.partition_point(|&q| lt(points[q].2, b));
        let more_light = prefix_max[near];
        let as_much_light = prefix_max[below];
        let dominated = lt(l, more_light) || (below > 0 && le(l, as_much_light));
        out[i] = !dominated;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_ties() {
        let p = [
            (true, 1.0, 1.0),
            (true, 1.0, 1.0),
            (true, 0.5, 0.5),
            (true, 0.5, 1.0),
            (false, 2.0, 0.1),
        ];
        assert_eq!(pareto_front(&p), vec![true, true, true, false, false]);
    }

    /// Issue 19: a blur of 5.999999999999998 (Eq. 3's rounding) against 6.0 ties, so the
    /// point with less light there is dominated instead of kept for its "smaller" blur.
    #[test]
    fn near_ties_in_blur_do_not_keep_a_dominated_point() {
        let p = [(true, 0.02, 6.0), (true, 0.01, 5.999999999999998)];
        assert_eq!(pareto_front(&p), vec![true, false]);
        // The same in the other order of the input.
        let q = [(true, 0.01, 5.999999999999998), (true, 0.02, 6.0)];
        assert_eq!(pareto_front(&q), vec![false, true]);
    }

    /// Near-ties in L: a point with the same blur and L one rounding below is no better, and
    /// the two tie; a point with clearly less light at the same blur is dominated.
    #[test]
    fn near_ties_in_light_tie_and_real_differences_still_count() {
        let l = 0.0123;
        let p = [
            (true, l, 6.0),
            (true, l * (1.0 - 1e-15), 6.0),
            (true, l * (1.0 - 1e-6), 6.0),
            // Clearly smaller blur and L within the tolerance of the first: dominates all
            // three (it is as good in L, within the tolerance, and better in b).
            (true, l * (1.0 - 1e-12), 5.0),
        ];
        assert_eq!(pareto_front(&p), vec![false, false, false, true]);
        // A real trade-off survives: less blur for less light.
        let q = [(true, 0.02, 6.0), (true, 0.01, 5.0)];
        assert_eq!(pareto_front(&q), vec![true, true]);
    }

    /// The sweep agrees with the pairwise definition on a grid full of exact and near ties.
    #[test]
    fn matches_the_pairwise_definition() {
        let vals = [1.0, 1.0 + 1e-13, 1.5, 2.0 - 1e-14, 2.0, 3.0];
        let mut p = Vec::new();
        for (k, &l) in vals.iter().enumerate() {
            for (m, &b) in vals.iter().enumerate() {
                if (k * 7 + m * 3) % 4 != 0 {
                    p.push(((k + m) % 5 != 0, l, b));
                }
            }
        }
        let dominates = |q: (bool, f64, f64), r: (bool, f64, f64)| {
            q.0 && le(r.1, q.1) && le(q.2, r.2) && (lt(r.1, q.1) || lt(q.2, r.2))
        };
        let want: Vec<bool> = p
            .iter()
            .map(|&r| r.0 && !p.iter().any(|&q| dominates(q, r)))
            .collect();
        assert_eq!(pareto_front(&p), want);
        assert!(want.iter().any(|&w| w) && want.iter().any(|&w| !w));
    }
}
