//! The Pareto front of light gathering against blur.
//!
//! # Design
//!
//! Sort the eligible points by b ascending, then L descending, and sweep: a point is on the
//! front when it has the largest L of its b group and beats every point of strictly smaller
//! b. O(n log n); equal points do not dominate each other.

/// Marks the Pareto-optimal points of `(eligible, L, b)`: eligible, and no other eligible
/// point has L ≥ and b ≤ with one strict. Equal points do not dominate each other.
pub fn pareto_front(points: &[(bool, f64, f64)]) -> Vec<bool> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| points[i].0).collect();
    // b ascending, then L descending.
    idx.sort_by(|&i, &j| {
        points[i]
            .2
            .total_cmp(&points[j].2)
            .then(points[j].1.total_cmp(&points[i].1))
    });
    let mut out = vec![false; points.len()];
    let mut best_before = f64::NEG_INFINITY; // best L over strictly smaller b
    let mut k = 0;
    while k < idx.len() {
        let b = points[idx[k]].2;
        let group_max = points[idx[k]].1;
        let mut m = k;
        while m < idx.len() && points[idx[m]].2 == b {
            let i = idx[m];
            out[i] = points[i].1 == group_max && points[i].1 > best_before;
            m += 1;
        }
        best_before = best_before.max(group_max);
        k = m;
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
}
