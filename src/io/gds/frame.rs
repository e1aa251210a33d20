//! The walls layer outside the placed cells (the *frame*): the outline less the cells, as
//! non-overlapping convex pieces.
//!
//! The outline is cut into horizontal slabs at the cell-corner levels; each slab is clipped
//! (Sutherland–Hodgman, the outline is convex) into the pieces left and right of the row's
//! cells, and a hexagonal row adds its zigzag slab with the open triangles (`GAP_UP` /
//! `GAP_DN` arrays). Rows whose frame is a translation copy of the row `dj` below are grouped
//! into one `FRAME_k` cell arrayed along y.

use super::LayerSpec;
use super::cells::{Array, Cell, GAP_DN, GAP_UP};
use crate::geometry::lattice::CellLattice;
use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::model::{InputError, Lattice};

/// Keeps the part of a convex polygon with `n·p ≤ c`.
fn clip(poly: &[[f64; 2]], n: [f64; 2], c: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    let f = |p: &[f64; 2]| n[0] * p[0] + n[1] * p[1] - c;
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (fp, fq) = (f(&p), f(&q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// Keeps the part of `poly` left (`left = true`) or right of the upward line through
/// `(xb, y0)` and `(xt, y1)`.
fn clip_side(poly: &[[f64; 2]], xb: f64, y0: f64, xt: f64, y1: f64, left: bool) -> Vec<[f64; 2]> {
    let (dx, dy) = (xt - xb, y1 - y0);
    let (n, c) = ([dy, -dx], dy * xb - dx * y0);
    if left {
        clip(poly, n, c)
    } else {
        clip(poly, [-n[0], -n[1]], -c)
    }
}

fn slab(poly: &[[f64; 2]], y0: f64, y1: f64) -> Vec<[f64; 2]> {
    clip(&clip(poly, [0.0, -1.0], -y0), [0.0, 1.0], y1)
}

/// Frame content of one row unit: convex pieces and runs of open triangles (absolute, mm).
#[derive(Debug, Default)]
struct Unit {
    pieces: Vec<Vec<[f64; 2]>>,
    gaps: Vec<Array>,
}

/// A row's holes as half-pitch indices of the first and last centre.
type Run = Option<(i64, i64)>;
/// The frame (outline less the placed cells) as convex pieces and open triangles.
pub(super) fn frame(
    lat: &CellLattice,
    layout: &Layout,
    shape: &OutlinePolygon,
    outline: &[[f64; 2]],
    walls: LayerSpec,
    cells: &mut Vec<Cell>,
    top: &mut Cell,
) -> Result<(), InputError> {
    let Some((j0, j1)) = layout
        .rows
        .first()
        .zip(layout.rows.last())
        .map(|(f, l)| (f.j, l.j))
    else {
        top.add_convex(walls, outline, [0.0, 0.0])?;
        return Ok(());
    };
    let w = lat.pitch;
    let hex = lat.kind == Lattice::Hexagonal;
    let r = w / 3f64.sqrt();
    let yc = |j: i64| lat.centre(0, j)[1];
    // Abscissa of half-pitch index X (X = 2i + row parity on the hexagonal lattice, 2i on
    // the square one).
    let x_of = |x: i64| lat.origin[0] + x as f64 * w / 2.0;
    let run = |j: i64| -> Run {
        layout.row(j).map(|row| {
            let p = if hex { j.rem_euclid(2) } else { 0 };
            (2 * row.holes.0 + p, 2 * row.holes.1 + p)
        })
    };
    let half = if hex { r } else { w / 2.0 };
    let (y_lo, y_hi) = (yc(j0) - half, yc(j1) + half);
    top.add_convex(walls, &clip(outline, [0.0, 1.0], y_lo), [0.0, 0.0])?;
    top.add_convex(walls, &clip(outline, [0.0, -1.0], -y_hi), [0.0, 0.0])?;

    let rect_slab = |unit: &mut Unit, j: i64, y0: f64, y1: f64| {
        let band = slab(outline, y0, y1);
        match run(j) {
            Some((x0, x1)) => {
                let (l, rr) = (x_of(x0 - 1), x_of(x1 + 1));
                unit.pieces.push(clip_side(&band, l, y0, l, y1, true));
                unit.pieces.push(clip_side(&band, rr, y0, rr, y1, false));
            }
            None => unit.pieces.push(band),
        }
    };
    let unit_of = |j: i64| -> Unit {
        let mut unit = Unit::default();
        if !hex {
            rect_slab(&mut unit, j, yc(j) - w / 2.0, yc(j) + w / 2.0);
            return unit;
        }
        if j >= j0 {
            rect_slab(&mut unit, j, yc(j) - r / 2.0, yc(j) + r / 2.0);
        }
        let here = if j >= j0 { run(j) } else { None };
        zigzag(&mut unit, here, run(j + 1), yc(j), r, w, &x_of, outline);
        unit
    };
    let key = |j: i64| -> (Run, Run, Option<i64>) {
        let next = if hex { run(j + 1) } else { None };
        let here = if j >= j0 { run(j) } else { None };
        let at = match shape {
            OutlinePolygon::Rectangle { .. } => None,
            OutlinePolygon::Circle { .. } => Some(j),
        };
        (here, next, at)
    };
    let dj: i64 = if hex { 2 } else { 1 };
    let first = if hex { j0 - 1 } else { j0 };
    // Group units j, j + dj, … with the same key (translation copies on a rectangle).
    let mut groups: Vec<(i64, u64)> = Vec::new();
    let mut open: Vec<Option<(i64, u64)>> = vec![None; dj as usize];
    for j in first..=j1 {
        let class = (j - first).rem_euclid(dj) as usize;
        let extends = open[class].is_some_and(|(s, n)| s + n as i64 * dj == j && key(s) == key(j));
        if extends {
            if let Some((_, n)) = open[class].as_mut() {
                *n += 1;
            }
        } else {
            if let Some(g) = open[class].take() {
                groups.push(g);
            }
            open[class] = Some((j, 1));
        }
    }
    groups.extend(open.into_iter().flatten());
    groups.sort();
    for (start, n) in groups {
        let unit = unit_of(start);
        if n == 1 {
            for p in &unit.pieces {
                top.add_convex(walls, p, [0.0, 0.0])?;
            }
            top.arrays.extend(unit.gaps);
            continue;
        }
        let reference = [0.0, yc(start)];
        let mut cell = Cell::named(&format!("FRAME_{}", cells.len() - GAP_DN));
        for p in &unit.pieces {
            cell.add_convex(walls, p, reference)?;
        }
        for g in unit.gaps {
            cell.arrays.push(Array {
                origin: [g.origin[0] - reference[0], g.origin[1] - reference[1]],
                ..g
            });
        }
        cells.push(cell);
        top.arrays.push(Array {
            cell: cells.len() - 1,
            origin: reference,
            col_step: w,
            cols: 1,
            row_step: dj as f64 * lat.row_spacing(),
            rows: n,
        });
    }
    Ok(())
}

/// The zigzag slab between hexagonal row j (below, centres `a`) and row j + 1 (above,
/// centres `b`), in half-pitch indices: pieces left and right of the cells, the open
/// triangles of each row where the other has no cell, and the trapezoid between two
/// disjoint runs.
#[allow(clippy::too_many_arguments)]
fn zigzag(
    unit: &mut Unit,
    a: Run,
    b: Run,
    ycj: f64,
    r: f64,
    w: f64,
    x_of: &dyn Fn(i64) -> f64,
    outline: &[[f64; 2]],
) {
    let (y0, y1) = (ycj + r / 2.0, ycj + r);
    let band = slab(outline, y0, y1);
    // Leftmost and rightmost cell edges (bottom x, top x): a row-j cell X spans
    // [X − 1, X + 1] at the bottom and X at the top, a row-(j+1) cell the reverse.
    let (left, right) = match (a, b) {
        (None, None) => {
            unit.pieces.push(band);
            return;
        }
        (Some((a0, a1)), None) => ((x_of(a0 - 1), x_of(a0)), (x_of(a1 + 1), x_of(a1))),
        (None, Some((b0, b1))) => ((x_of(b0), x_of(b0 - 1)), (x_of(b1), x_of(b1 + 1))),
        (Some((a0, a1)), Some((b0, b1))) => (
            if b0 < a0 {
                (x_of(b0), x_of(b0 - 1))
            } else {
                (x_of(a0 - 1), x_of(a0))
            },
            if b1 > a1 {
                (x_of(b1), x_of(b1 + 1))
            } else {
                (x_of(a1 + 1), x_of(a1))
            },
        ),
    };
    unit.pieces
        .push(clip_side(&band, left.0, y0, left.1, y1, true));
    unit.pieces
        .push(clip_side(&band, right.0, y0, right.1, y1, false));
    let yc_next = ycj + 1.5 * r;
    // Open triangles of run `own` (between centres X and X + 2) where X + 1 is not in `other`.
    let mut open_runs = |own: (i64, i64), other: Run, cell: usize, yref: f64| {
        let (o0, o1) = own;
        let mut push = |from: i64, to: i64| {
            if to >= from {
                unit.gaps.push(Array {
                    cell,
                    origin: [x_of(from), yref],
                    col_step: w,
                    cols: ((to - from) / 2 + 1) as u64,
                    row_step: 3.0 * r,
                    rows: 1,
                });
            }
        };
        match other {
            None => push(o0, o1 - 2),
            Some((p0, p1)) => {
                // X + 1 < p0, X of own parity.
                push(o0, (o1 - 2).min(p0 - 3));
                // X + 1 > p1: the first X ≥ p1 + 1 of own parity.
                let mut s = (p1 + 1).max(o0);
                if (s - o0).rem_euclid(2) != 0 {
                    s += 1;
                }
                push(s, o1 - 2);
            }
        }
    };
    if let Some(ra) = a {
        open_runs(ra, b, GAP_DN, ycj);
    }
    if let Some(rb) = b {
        open_runs(rb, a, GAP_UP, yc_next);
    }
    if let (Some((a0, a1)), Some((b0, b1))) = (a, b) {
        if a1 + 1 < b0 {
            unit.pieces.push(vec![
                [x_of(a1 + 1), y0],
                [x_of(b0), y0],
                [x_of(b0 - 1), y1],
                [x_of(a1), y1],
            ]);
        } else if b1 + 1 < a0 {
            unit.pieces.push(vec![
                [x_of(b1), y0],
                [x_of(a0 - 1), y0],
                [x_of(a0), y1],
                [x_of(b1 + 1), y1],
            ]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_keeps_the_half_plane() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let left = clip_side(&sq, 1.0, 0.0, 1.0, 2.0, true);
        let area: f64 = (0..left.len())
            .map(|k| {
                let (p, q) = (left[k], left[(k + 1) % left.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 2.0).abs() < 1e-12);
        assert!(left.iter().all(|p| p[0] <= 1.0 + 1e-12));
    }
}
