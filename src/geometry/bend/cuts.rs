//! Where the cuts go: the distinct vertex x-coordinates of the flat mesh (one flat pass,
//! [`XSink`]) and the choice of each cut in its window (the farthest position whose
//! clearance from every vertex column reaches the wanted one, else the largest clearance).

use crate::mesh::{MeshError, MeshHeader, MeshSink, Point3};

/// Sorts and removes repeats (the coordinates are finite).
pub(super) fn distinct(xs: &mut Vec<f64>) {
    xs.sort_unstable_by(f64::total_cmp);
    xs.dedup();
}

/// Distance from `c` to the nearest of the sorted `xs` farther than `snap` from it
/// (infinite if there is none).
pub(super) fn clearance(xs: &[f64], c: f64, snap: f64) -> f64 {
    let i = xs.partition_point(|&x| x < c - snap);
    let j = xs.partition_point(|&x| x <= c + snap);
    let left = i.checked_sub(1).map_or(f64::INFINITY, |i| c - xs[i]);
    let right = xs.get(j).map_or(f64::INFINITY, |&x| x - c);
    left.min(right)
}

/// The cut in `[lo, hi]` (module docs): the farthest position with clearance ≥ `want`, else
/// the largest clearance (the farther on ties). Returns the position and its clearance.
pub(super) fn place(xs: &[f64], lo: f64, hi: f64, snap: f64, want: f64) -> (f64, f64) {
    let a = xs.partition_point(|&x| x < lo);
    let b = xs.partition_point(|&x| x <= hi + want);
    // Candidates for the farthest acceptable position: hi, each vertex x in the window (cut
    // through it), and the left edge x − want of each vertex's forbidden band.
    let near = &xs[a..b];
    let ok = |c: f64| clearance(xs, c, snap) >= want * (1.0 - 1e-9);
    let mut best: Option<f64> = ok(hi).then_some(hi);
    for &x in near.iter().rev() {
        if best.is_some_and(|c| c >= x) {
            break;
        }
        for c in [x, x - want] {
            if (lo..=hi).contains(&c) && best.is_none_or(|b| c > b) && ok(c) {
                best = Some(c);
            }
        }
    }
    if let Some(c) = best {
        return (c, clearance(xs, c, snap));
    }
    // Nothing reaches `want`: the largest clearance among the window's ends, its vertex
    // coordinates and the midpoints of the gaps around them (clipped to the window).
    let from = a.saturating_sub(1);
    let upto = (b + 1).min(xs.len());
    let mut cands = vec![lo, hi];
    for k in from..upto {
        let x = xs[k];
        if (lo..=hi).contains(&x) {
            cands.push(x);
        }
        if let Some(&y) = xs.get(k + 1) {
            cands.push((0.5 * (x + y)).clamp(lo, hi));
        }
    }
    let mut pick = (hi, clearance(xs, hi, snap));
    for c in cands {
        let d = clearance(xs, c, snap);
        if d > pick.1 || (d == pick.1 && c > pick.0) {
            pick = (c, d);
        }
    }
    pick
}

/// Keeps the distinct vertex x-coordinates of a flat stream (sorting and removing repeats
/// whenever the list doubles, so memory follows the distinct count, not the vertex count).
#[derive(Debug)]
pub(super) struct XSink {
    pub(super) xs: Vec<f64>,
    pub(super) compact_at: usize,
}

impl XSink {
    /// Length of the list at its first compaction.
    pub(super) const FIRST_COMPACTION: usize = 1 << 16;
}

impl MeshSink for XSink {
    fn begin(&mut self, _h: &MeshHeader) -> Result<(), MeshError> {
        self.xs.clear();
        self.compact_at = XSink::FIRST_COMPACTION;
        Ok(())
    }
    fn vertex(&mut self, _id: u32, p: Point3) -> Result<(), MeshError> {
        self.xs.push(p[0]);
        if self.xs.len() >= self.compact_at {
            if let Some(x) = self.xs.iter().find(|x| !x.is_finite()) {
                return Err(MeshError::Protocol(format!(
                    "bend: vertex x-coordinate {x} is not finite"
                )));
            }
            distinct(&mut self.xs);
            self.compact_at = (2 * self.xs.len()).max(XSink::FIRST_COMPACTION);
        }
        Ok(())
    }
    fn triangle(&mut self, _ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}
