//! The 2-D pattern of one block, µm relative to its centre: the contours (hole boundaries
//! and the outline, clipped to the block's grown rectangle) and the hatch lines along x and
//! along y, each line the complement of the hole intervals it crosses.
//!
//! Hole centres are computed from integer lattice offsets to the block's anchor site, so
//! blocks with the same surroundings get bit-identical patterns (and so share a file).

use super::UM;
use crate::geometry::layout::Layout;

/// A planar segment or polyline of a block, µm relative to the block centre.
pub(super) type Polyline = Vec<[f64; 2]>;

/// The 2-D pattern of one block file.
#[derive(Debug, Clone, Default)]
pub(super) struct Pattern {
    pub(super) contours: Vec<Polyline>,
    pub(super) hatch_x: Vec<Polyline>,
    pub(super) hatch_y: Vec<Polyline>,
    /// Both hatch families on every slice (square lattice: each family only along its own
    /// wall bands), instead of x and y on alternate slices.
    pub(super) both: bool,
}

pub(super) fn length(lines: &[Polyline]) -> f64 {
    lines
        .iter()
        .map(|l| {
            l.windows(2)
                .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
                .sum::<f64>()
        })
        .sum()
}

impl Pattern {
    pub(super) fn slice_length(&self, k: usize) -> f64 {
        let fam = [&self.contours, &self.hatch_x, &self.hatch_y];
        self.order(k).iter().map(|&f| length(fam[f])).sum()
    }

    /// The families written on slice k (0 contours, 1 x hatch, 2 y hatch): contours first,
    /// then the hatch, whose family (hexagonal) or order (square) alternates per slice.
    pub(super) fn order(&self, k: usize) -> &'static [usize] {
        match (self.both, k.is_multiple_of(2)) {
            (true, true) => &[0, 1, 2],
            (true, false) => &[0, 2, 1],
            (false, true) => &[0, 1],
            (false, false) => &[0, 2],
        }
    }

    /// The pattern on a 0.1 nm grid (with its structure): equal vectors, identical files.
    pub(super) fn quantized(&self) -> Vec<i64> {
        let mut q = vec![i64::from(self.both)];
        for family in [&self.contours, &self.hatch_x, &self.hatch_y] {
            q.push(family.len() as i64);
            for line in family {
                q.push(line.len() as i64);
                for p in line {
                    q.push((p[0] * 1e4).round() as i64);
                    q.push((p[1] * 1e4).round() as i64);
                }
            }
        }
        q
    }
}

/// The x range of a convex polygon (µm) at height y, if it meets the line.
pub(super) fn x_range(poly: &[[f64; 2]], y: f64) -> Option<(f64, f64)> {
    span(poly, y, 1, 0)
}

fn y_range(poly: &[[f64; 2]], x: f64) -> Option<(f64, f64)> {
    span(poly, x, 0, 1)
}

/// Range of coordinate `out` of a convex polygon on the line `coord[along] = v`.
fn span(poly: &[[f64; 2]], v: f64, along: usize, out: usize) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (a, b) = (p[along], q[along]);
        if (a <= v && v <= b) || (b <= v && v <= a) {
            let t = if (b - a).abs() > 0.0 {
                (v - a) / (b - a)
            } else {
                0.0
            };
            let t = t.clamp(0.0, 1.0);
            let x = p[out] + t * (q[out] - p[out]);
            lo = lo.min(x);
            hi = hi.max(x);
            if (b - a).abs() == 0.0 {
                lo = lo.min(p[out].min(q[out]));
                hi = hi.max(p[out].max(q[out]));
            }
        }
    }
    (lo < hi).then_some((lo, hi))
}

/// The part of segment p→q inside the rectangle (Liang–Barsky).
pub(super) fn clip_segment(p: [f64; 2], q: [f64; 2], r: [f64; 4]) -> Option<([f64; 2], [f64; 2])> {
    let d = [q[0] - p[0], q[1] - p[1]];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (num, den) in [
        (p[0] - r[0], -d[0]),
        (r[1] - p[0], d[0]),
        (p[1] - r[2], -d[1]),
        (r[3] - p[1], d[1]),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then(|| {
        (
            [p[0] + t0 * d[0], p[1] + t0 * d[1]],
            [p[0] + t1 * d[0], p[1] + t1 * d[1]],
        )
    })
}

/// A closed polygon's boundary inside the rectangle, as chains.
fn clip_boundary(poly: &[[f64; 2]], r: [f64; 4], out: &mut Vec<Polyline>) {
    let mut chains: Vec<Polyline> = Vec::new();
    for k in 0..poly.len() {
        let Some((a, b)) = clip_segment(poly[k], poly[(k + 1) % poly.len()], r) else {
            continue;
        };
        match chains.last_mut() {
            Some(c)
                if c.last()
                    .is_some_and(|l| (l[0] - a[0]).hypot(l[1] - a[1]) < 1e-9) =>
            {
                c.push(b)
            }
            _ => chains.push(vec![a, b]),
        }
    }
    // Join the last chain to the first when the boundary wraps around vertex 0.
    if chains.len() > 1 {
        let first0 = chains[0][0];
        let joins = chains
            .last()
            .and_then(|c| c.last())
            .is_some_and(|l| (l[0] - first0[0]).hypot(l[1] - first0[1]) < 1e-9);
        if joins && let Some(mut last) = chains.pop() {
            last.extend_from_slice(&chains[0][1..]);
            chains[0] = last;
        }
    }
    out.extend(chains);
}

/// A wall segment on a hatch line, and whether each end stops at a hole (rather than at the
/// outline or the block's edge).
type Span = (f64, f64, bool, bool);

/// The complement of the `holes` intervals within [lo, hi].
pub(super) fn complement(lo: f64, hi: f64, holes: &mut [(f64, f64)], min_len: f64) -> Vec<Span> {
    holes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let (mut x, mut at_hole) = (lo, false);
    for &(a, b) in holes.iter() {
        if a > x + min_len {
            out.push((x, a.min(hi), at_hole, a < hi));
        }
        if b > x {
            x = b;
            at_hole = true;
        }
        if x >= hi {
            break;
        }
    }
    if hi > x + min_len {
        out.push((x, hi, at_hole, false));
    }
    out.retain(|s| s.1 - s.0 > min_len);
    out
}

/// A block's placement: its grown rectangle (absolute and relative to its centre, µm), its
/// centre, the lattice site at its low corner seam, and the offset from that site to the
/// centre (the same for every block).
pub(super) struct Frame {
    pub(super) r_abs: [f64; 4],
    pub(super) r_local: [f64; 4],
    pub(super) centre: [f64; 2],
    pub(super) anchor: (i64, i64),
    pub(super) shift: [f64; 2],
}

pub(super) struct Geometry<'a> {
    pub(super) layout: &'a Layout,
    pub(super) outline: Vec<[f64; 2]>,
    /// Hole polygon offsets, µm.
    pub(super) hole: Vec<[f64; 2]>,
    /// Largest |dy| of the hole, µm.
    pub(super) hole_half_h: f64,
    /// Pitch, row spacing, µm.
    pub(super) w: f64,
    pub(super) s: f64,
    pub(super) origin: [f64; 2],
    pub(super) hex: bool,
}

impl Geometry<'_> {
    fn column(&self, x: f64, j: i64) -> f64 {
        self.layout.lattice.column_of(x / UM, j)
    }

    /// Placed holes whose polygon may meet the rectangle r (µm), as (i, j).
    fn holes_in(&self, r: [f64; 4]) -> Vec<(i64, i64)> {
        let mut v = Vec::new();
        let j0 = ((r[2] - self.hole_half_h - self.origin[1]) / self.s).floor() as i64;
        let j1 = ((r[3] + self.hole_half_h - self.origin[1]) / self.s).ceil() as i64;
        for j in j0..=j1 {
            let Some(row) = self.layout.row(j) else {
                continue;
            };
            let i0 = (self.column(r[0] - self.w, j).floor() as i64).max(row.holes.0);
            let i1 = (self.column(r[1] + self.w, j).ceil() as i64).min(row.holes.1);
            for i in i0..=i1 {
                v.push((i, j));
            }
        }
        v
    }

    /// Centre of hole (i, j) relative to lattice site `anchor`, from integers only, so that
    /// blocks with the same surroundings get bit-identical coordinates.
    fn local(&self, i: i64, j: i64, anchor: (i64, i64)) -> [f64; 2] {
        let (di, dj) = ((i - anchor.0) as f64, (j - anchor.1) as f64);
        if self.hex {
            let dp = (j.rem_euclid(2) - anchor.1.rem_euclid(2)) as f64;
            [(di + dp / 2.0) * self.w, dj * self.s]
        } else {
            [di * self.w, dj * self.w]
        }
    }

    /// The pattern of a block (see [`Frame`]), in µm relative to the block's centre.
    pub(super) fn pattern(&self, f: &Frame, hatch: f64) -> Pattern {
        let mut pat = Pattern {
            both: !self.hex,
            ..Pattern::default()
        };
        let holes = self.holes_in(f.r_abs);
        let r = f.r_local;
        let polys: Vec<Vec<[f64; 2]>> = holes
            .iter()
            .map(|&(i, j)| {
                let c = self.local(i, j, f.anchor);
                self.hole
                    .iter()
                    .map(|o| [c[0] - f.shift[0] + o[0], c[1] - f.shift[1] + o[1]])
                    .collect()
            })
            .collect();
        let outline: Vec<[f64; 2]> = self
            .outline
            .iter()
            .map(|p| [p[0] - f.centre[0], p[1] - f.centre[1]])
            .collect();
        let bbox: Vec<[f64; 4]> = polys
            .iter()
            .map(|p| {
                p.iter().fold(
                    [
                        f64::INFINITY,
                        f64::NEG_INFINITY,
                        f64::INFINITY,
                        f64::NEG_INFINITY,
                    ],
                    |b, q| {
                        [
                            b[0].min(q[0]),
                            b[1].max(q[0]),
                            b[2].min(q[1]),
                            b[3].max(q[1]),
                        ]
                    },
                )
            })
            .collect();
        // Square lattice: a span between two holes along x lies in a vertical wall band,
        // which the y family hatches end to end (and vice versa); drop it.
        let both = pat.both;
        let keep = |s: &Span| !(both && s.2 && s.3);
        let mut contours = Vec::new();
        for p in &polys {
            clip_boundary(p, r, &mut contours);
        }
        clip_boundary(&outline, r, &mut contours);
        pat.contours = contours;
        let min_len = 1e-6;
        // Hatch along x.
        let ny = ((r[3] - r[2]) / hatch).floor() as i64;
        for k in 0..ny.max(0) {
            let y = r[2] + (k as f64 + 0.5) * hatch;
            let Some((ol, oh)) = x_range(&outline, y) else {
                continue;
            };
            let (lo, hi) = (ol.max(r[0]), oh.min(r[1]));
            if hi <= lo {
                continue;
            }
            let mut iv: Vec<(f64, f64)> = polys
                .iter()
                .zip(&bbox)
                .filter(|(_, b)| b[2] < y && y < b[3])
                .filter_map(|(p, _)| x_range(p, y))
                .collect();
            for (a, b, _, _) in complement(lo, hi, &mut iv, min_len)
                .into_iter()
                .filter(keep)
            {
                let line = if k % 2 == 0 {
                    vec![[a, y], [b, y]]
                } else {
                    vec![[b, y], [a, y]]
                };
                pat.hatch_x.push(line);
            }
        }
        // Hatch along y.
        let nx = ((r[1] - r[0]) / hatch).floor() as i64;
        for k in 0..nx.max(0) {
            let x = r[0] + (k as f64 + 0.5) * hatch;
            let Some((ol, oh)) = y_range(&outline, x) else {
                continue;
            };
            let (lo, hi) = (ol.max(r[2]), oh.min(r[3]));
            if hi <= lo {
                continue;
            }
            let mut iv: Vec<(f64, f64)> = polys
                .iter()
                .zip(&bbox)
                .filter(|(_, b)| b[0] < x && x < b[1])
                .filter_map(|(p, _)| y_range(p, x))
                .collect();
            for (a, b, _, _) in complement(lo, hi, &mut iv, min_len)
                .into_iter()
                .filter(keep)
            {
                let line = if k % 2 == 0 {
                    vec![[x, a], [x, b]]
                } else {
                    vec![[x, b], [x, a]]
                };
                pat.hatch_y.push(line);
            }
        }
        pat
    }

    /// True when every lattice site near the rectangle holds a placed hole.
    pub(super) fn is_interior(&self, r: [f64; 4]) -> bool {
        let j0 = ((r[2] - 2.0 * self.w - self.origin[1]) / self.s).floor() as i64;
        let j1 = ((r[3] + 2.0 * self.w - self.origin[1]) / self.s).ceil() as i64;
        (j0..=j1).all(|j| {
            self.layout.row(j).is_some_and(|row| {
                let i0 = self.column(r[0] - 2.0 * self.w, j).floor() as i64;
                let i1 = self.column(r[1] + 2.0 * self.w, j).ceil() as i64;
                row.holes.0 <= i0 && i1 <= row.holes.1
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complement_leaves_the_walls() {
        let mut h = vec![(3.0, 4.0), (1.0, 2.0)];
        let c = complement(0.0, 5.0, &mut h, 1e-9);
        // Each span says whether it ends at a hole or at the line's limits.
        assert_eq!(
            c,
            vec![
                (0.0, 1.0, false, true),
                (2.0, 3.0, true, true),
                (4.0, 5.0, true, false)
            ]
        );
    }
}
