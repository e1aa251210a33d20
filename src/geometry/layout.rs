//! Hole placement: which lattice cells get a hole, and which of them are *interior*.
//!
//! A hole is placed where its polygon lies wholly inside the outline shrunk by the border.
//! Both the shrunk outline and the hole are convex, so the placed holes of a row form one
//! contiguous run of columns, found in closed form per row (an interval of admissible centre
//! abscissae, intersected over the hole's vertices).
//!
//! The lattice is centred by putting one of its two-fold symmetry centres on the outline's
//! centre: the placed pattern is then point-symmetric, so its bounding box is centred. Every
//! symmetry centre of one cell is tried and the one that places the most holes is kept (ties
//! go to the first in a fixed order), which is how the hole count is reached.
//!
//! A placed hole is *interior* when its whole cell also lies inside the outline shrunk by half
//! the border; interior cells are meshed as annuli sharing corners. The rest are *rim holes*,
//! which the rim triangulation surrounds.

use super::lattice::CellLattice;
use super::outline::OutlinePolygon;
use crate::model::Lattice;

/// Slack, in pitches, granted to the fit tests against floating-point round-off, so that a
/// design whose holes fit exactly on paper keeps them. A hole may overlap the border by at
/// most this fraction of a pitch.
pub const FIT_SLACK: f64 = 1e-9;

/// One row of cells with holes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Row {
    /// Row index j.
    pub j: i64,
    /// First and last column with a hole (inclusive).
    pub holes: (i64, i64),
    /// First and last interior column (inclusive); `None` when the row has no interior cell.
    pub interior: Option<(i64, i64)>,
}

impl Row {
    /// Number of holes in this row.
    pub fn hole_count(&self) -> u64 {
        (self.holes.1 - self.holes.0 + 1) as u64
    }

    /// Number of interior cells in this row.
    pub fn interior_count(&self) -> u64 {
        self.interior.map_or(0, |(a, b)| (b - a + 1) as u64)
    }

    /// True when column `i` is an interior cell.
    pub fn is_interior(&self, i: i64) -> bool {
        self.interior.is_some_and(|(a, b)| a <= i && i <= b)
    }
}

/// The placed holes.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The lattice, with the chosen origin.
    pub lattice: CellLattice,
    /// Rows with at least one hole, by increasing j.
    pub rows: Vec<Row>,
    /// Total holes.
    pub holes: u64,
    /// Origins tried and the holes each placed, in the order tried.
    pub candidates: Vec<([f64; 2], u64)>,
}

impl Layout {
    /// Places holes for `lattice` (origin ignored) in `outline` with `border`.
    pub fn place(lattice: CellLattice, outline: &OutlinePolygon, border: f64) -> Layout {
        let mut best: Option<Layout> = None;
        let mut candidates = Vec::new();
        for origin in lattice.symmetric_offsets() {
            let lat = CellLattice { origin, ..lattice };
            let rows = place_rows(&lat, outline, border);
            let holes: u64 = rows.iter().map(Row::hole_count).sum();
            candidates.push((origin, holes));
            if best.as_ref().is_none_or(|b| holes > b.holes) {
                best = Some(Layout {
                    lattice: lat,
                    rows,
                    holes,
                    candidates: Vec::new(),
                });
            }
        }
        let mut best = best.unwrap_or(Layout {
            lattice,
            rows: Vec::new(),
            holes: 0,
            candidates: Vec::new(),
        });
        best.candidates = candidates;
        best
    }

    /// The row with index `j`, if it has holes.
    pub fn row(&self, j: i64) -> Option<&Row> {
        let first = self.rows.first()?.j;
        let idx = usize::try_from(j - first).ok()?;
        self.rows.get(idx).filter(|r| r.j == j)
    }

    /// True when cell `(i, j)` is interior.
    pub fn is_interior(&self, i: i64, j: i64) -> bool {
        self.row(j).is_some_and(|r| r.is_interior(i))
    }

    /// Number of interior cells.
    pub fn interior_count(&self) -> u64 {
        self.rows.iter().map(Row::interior_count).sum()
    }

    /// Rim holes (placed, not interior), row by row, left to right: per row the columns
    /// left and right of the interior run, so O(rim holes + rows), not O(holes).
    pub fn rim_holes(&self) -> impl Iterator<Item = (i64, i64)> + '_ {
        self.rows.iter().flat_map(|r| {
            let (h0, h1) = r.holes;
            let (left, right) = match r.interior {
                Some((a, b)) => (h0..a, b + 1..h1 + 1),
                None => (h0..h1 + 1, 0..0),
            };
            left.chain(right).map(move |i| (i, r.j))
        })
    }

    /// A one-paragraph account of how the hole count was reached.
    pub fn explain(&self, border: f64) -> String {
        let kind = match self.lattice.kind {
            Lattice::Square => "square lattice of square holes",
            Lattice::Hexagonal => "hexagonal lattice of hexagonal holes",
        };
        let tried: Vec<String> = self
            .candidates
            .iter()
            .map(|(o, n)| format!("{} → {n}", crate::units::format_lengths(&[o[0], o[1]])))
            .collect();
        let widths: Vec<u64> = self.rows.iter().map(Row::hole_count).collect();
        let (lo, hi) = (
            widths.iter().copied().min().unwrap_or(0),
            widths.iter().copied().max().unwrap_or(0),
        );
        format!(
            "{kind}, pitch {}, hole {}: a hole is placed where its polygon lies \
             wholly inside the outline shrunk by the {} border. The lattice origin is \
             put on one of the cell's two-fold symmetry centres so that the pattern is centred; \
             origins tried (offset → holes): {}. Kept {} holes in {} rows of {lo} to {hi}.",
            crate::units::format_length(self.lattice.pitch),
            crate::units::format_length(self.lattice.hole),
            crate::units::format_length(border),
            tried.join(", "),
            self.holes,
            self.rows.len()
        )
    }
}

/// The instanced layout of a plate: which cells an assembly writer places as copies of one
/// cell solid, grouped into rows, and which rows are alike.
///
/// A cell is instanced when it is interior ([`Row::interior`]), except in a row whose
/// interior run would touch its neighbour row's only at a corner (a square lattice's
/// diagonal pinch, where the rim left around them would not be a manifold solid): such a row,
/// and every row beyond it from the middle outward, keeps its cells in the rim. Two rows are
/// alike when their runs start at the same abscissa and hold as many cells, so they are one
/// row product placed twice. Building it costs O(rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Instancing {
    /// The distinct rows, in order of first use.
    pub kinds: Vec<RowKind>,
    /// Every instanced row, by increasing j.
    pub rows: Vec<InstancedRow>,
}

/// One distinct row of instanced cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowKind {
    /// A row of this kind (the first) and its first instanced column: the cells are
    /// `(first + k, j)` for `k < cells`, centred at [`RowKind::cell_x`].
    pub j: i64,
    /// First instanced column of row `j`.
    pub first: i64,
    /// Cells in the row.
    pub cells: u64,
}

impl RowKind {
    /// The centre abscissa of the row's `k`-th cell, mm (the same in every row of the kind).
    pub fn cell_x(&self, lattice: &CellLattice, k: u64) -> f64 {
        lattice.centre(self.first + k as i64, self.j)[0]
    }
}

/// One row of instanced cells: its index, its kind, its columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstancedRow {
    /// Row index.
    pub j: i64,
    /// Index into [`Instancing::kinds`].
    pub kind: usize,
    /// First and last instanced column (inclusive).
    pub columns: (i64, i64),
    /// The ordinate of the row's cell centres, mm.
    pub y: f64,
}

impl Instancing {
    /// Instanced cells in all.
    pub fn cells(&self) -> u64 {
        self.rows
            .iter()
            .map(|r| (r.columns.1 - r.columns.0 + 1) as u64)
            .sum()
    }

    fn row(&self, j: i64) -> Option<&InstancedRow> {
        let first = self.rows.first()?;
        usize::try_from(j - first.j)
            .ok()
            .and_then(|k| self.rows.get(k))
            .filter(|r| r.j == j)
    }

    /// True when cell `(i, j)` is instanced.
    pub fn contains(&self, i: i64, j: i64) -> bool {
        self.row(j)
            .is_some_and(|r| r.columns.0 <= i && i <= r.columns.1)
    }

    /// The columns of row `j` deep inside the instanced cells (first and last, inclusive):
    /// every neighbour of theirs, and every neighbour's neighbour, is instanced, so a writer
    /// of the rest (the rim) can skip them. `None` when there is none.
    pub fn deep(&self, j: i64) -> Option<(i64, i64)> {
        let (mut a, mut b) = self.row(j)?.columns;
        for jj in [j - 2, j - 1, j + 1, j + 2] {
            let (a1, b1) = self.row(jj)?.columns;
            a = a.max(a1);
            b = b.min(b1);
        }
        // Hexagonal neighbours in the next rows sit up to one column away, twice.
        (a + 3 <= b - 3).then_some((a + 3, b - 3))
    }
}

impl Layout {
    /// The instanced layout (see [`Instancing`]).
    pub fn instancing(&self) -> Instancing {
        let lat = &self.lattice;
        let w = lat.pitch;
        // The x extent of a run of whole cells.
        let span = |j: i64, (a, b): (i64, i64)| {
            (lat.centre(a, j)[0] - w / 2.0, lat.centre(b, j)[0] + w / 2.0)
        };
        let runs: Vec<(i64, (i64, i64))> = self
            .rows
            .iter()
            .filter_map(|r| r.interior.map(|run| (r.j, run)))
            .collect();
        // From the middle row outward, keep a row only while it shares an edge (an x overlap
        // of at least half a pitch; a corner contact overlaps by 0) with the kept row before.
        let mut keep = vec![false; runs.len()];
        if !runs.is_empty() {
            let mid = runs.len() / 2;
            keep[mid] = true;
            for dir in [-1i64, 1] {
                let mut k = mid as i64;
                loop {
                    let next = k + dir;
                    let Some(&(j1, run1)) = usize::try_from(next).ok().and_then(|n| runs.get(n))
                    else {
                        break;
                    };
                    let (j0, run0) = runs[k as usize];
                    let (a0, b0) = span(j0, run0);
                    let (a1, b1) = span(j1, run1);
                    if (j1 - j0).abs() != 1 || b0.min(b1) - a0.max(a1) < w / 4.0 {
                        break;
                    }
                    keep[next as usize] = true;
                    k = next;
                }
            }
        }
        let mut kinds: Vec<RowKind> = Vec::new();
        let mut index: std::collections::HashMap<(u64, u64), usize> = Default::default();
        let mut rows = Vec::new();
        for (&(j, (a, b)), _) in runs.iter().zip(&keep).filter(|(_, k)| **k) {
            let x0 = lat.centre(a, j)[0];
            let cells = (b - a + 1) as u64;
            let kind = *index.entry((cells, x0.to_bits())).or_insert_with(|| {
                kinds.push(RowKind { j, first: a, cells });
                kinds.len() - 1
            });
            rows.push(InstancedRow {
                j,
                kind,
                columns: (a, b),
                y: lat.centre(a, j)[1],
            });
        }
        Instancing { kinds, rows }
    }
}

/// The admissible range of centre abscissae on the horizontal line `y = cy` for a convex
/// polygon with vertex `offsets` to lie inside `region`, or `None`.
fn admissible_x(region: &Region, offsets: &[[f64; 2]], cy: f64) -> Option<(f64, f64)> {
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    for o in offsets {
        let (a, b) = region.x_range(cy + o[1])?;
        lo = lo.max(a - o[0]);
        hi = hi.min(b - o[0]);
    }
    (lo <= hi).then_some((lo, hi))
}

/// A convex region centred on the origin: a rectangle of half-sizes or a disc.
#[derive(Debug, Clone, Copy)]
enum Region {
    Rect { hx: f64, hy: f64 },
    Disc { r: f64 },
}

impl Region {
    /// The x range of the region at height y.
    fn x_range(&self, y: f64) -> Option<(f64, f64)> {
        match *self {
            Region::Rect { hx, hy } => (y.abs() <= hy && hx >= 0.0).then_some((-hx, hx)),
            Region::Disc { r } => {
                let q = r * r - y * y;
                (r >= 0.0 && q >= 0.0).then(|| (-q.sqrt(), q.sqrt()))
            }
        }
    }

    fn half_height(&self) -> f64 {
        match *self {
            Region::Rect { hy, .. } => hy,
            Region::Disc { r } => r,
        }
    }
}

fn place_rows(lat: &CellLattice, outline: &OutlinePolygon, border: f64) -> Vec<Row> {
    // Holes must lie in the true outline less the border; cells (interior test) in the
    // polygon's inscribed region less half the border, so no cell can touch the outline.
    let (hole_region, cell_region) = match *outline {
        OutlinePolygon::Rectangle { width, depth, .. } => (
            Region::Rect {
                hx: width / 2.0 - border,
                hy: depth / 2.0 - border,
            },
            Region::Rect {
                hx: width / 2.0 - border / 2.0,
                hy: depth / 2.0 - border / 2.0,
            },
        ),
        OutlinePolygon::Circle {
            radius, inradius, ..
        } => (
            Region::Disc { r: radius - border },
            Region::Disc {
                r: inradius - border / 2.0,
            },
        ),
    };
    let hole_offsets = lat.polygon_offsets(lat.hole);
    let cell_offsets = lat.polygon_offsets(lat.pitch);
    let s = lat.row_spacing();
    let slack = FIT_SLACK * lat.pitch;
    let reach = hole_region.half_height() + lat.pitch;
    let j_lo = ((-reach - lat.origin[1]) / s).floor() as i64 - 1;
    let j_hi = ((reach - lat.origin[1]) / s).ceil() as i64 + 1;
    let widen = |(a, b): (f64, f64)| (a - slack, b + slack);
    let mut rows = Vec::new();
    for j in j_lo..=j_hi {
        let cy = lat.centre(0, j)[1];
        // Vertical slack: test at the centre height nudged towards the outline's centre.
        let cy_test = if cy > 0.0 {
            (cy - slack).max(0.0)
        } else {
            (cy + slack).min(0.0)
        };
        let Some((xlo, xhi)) = admissible_x(&hole_region, &hole_offsets, cy_test).map(widen) else {
            continue;
        };
        let i0 = lat.column_of(xlo, j).ceil() as i64;
        let i1 = lat.column_of(xhi, j).floor() as i64;
        if i0 > i1 {
            continue;
        }
        let interior = admissible_x(&cell_region, &cell_offsets, cy_test)
            .map(widen)
            .and_then(|(a, b)| {
                let c0 = (lat.column_of(a, j).ceil() as i64).max(i0);
                let c1 = (lat.column_of(b, j).floor() as i64).min(i1);
                (c0 <= c1).then_some((c0, c1))
            });
        rows.push(Row {
            j,
            holes: (i0, i1),
            interior,
        });
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(w: f64, a: f64) -> CellLattice {
        CellLattice {
            kind: Lattice::Square,
            pitch: w,
            hole: a,
            origin: [0.0, 0.0],
        }
    }

    /// Rectangle + square lattice: count per axis = floor((L − 2b − a)/w) + 1, derived by hand.
    #[test]
    fn rectangle_square_counts_match_closed_form() {
        let cases = [
            (20.0, 12.0, 1.0, 1.6, 0.8),
            (322.0, 322.0, 1.0, 1.6, 0.8),
            (3.0, 3.0, 0.5, 1.6, 0.8),
            (10.0, 7.3, 0.25, 0.9, 0.1),
        ];
        for (wd, dp, b, w, g) in cases {
            let a = w - g;
            let outline = OutlinePolygon::rectangle(wd, dp, w);
            let l = Layout::place(square(w, a), &outline, b);
            let nx = ((wd - 2.0 * b - a) / w).floor() as u64 + 1;
            let ny = ((dp - 2.0 * b - a) / w).floor() as u64 + 1;
            assert_eq!(l.holes, nx * ny, "{wd}x{dp}");
            assert_eq!(l.rows.len() as u64, ny);
            // Centred: the hole centres' bounding box is centred on the origin.
            let first = l.lattice.centre(l.rows[0].holes.0, l.rows[0].j);
            let last_row = l.rows[l.rows.len() - 1];
            let last = l.lattice.centre(last_row.holes.1, last_row.j);
            assert!((first[0] + last[0]).abs() < 1e-9 && (first[1] + last[1]).abs() < 1e-9);
        }
    }

    /// The rim holes, listed from the rows' ends, are exactly the placed holes that are not
    /// interior, in row order.
    #[test]
    fn rim_holes_are_the_placed_holes_not_interior() {
        for kind in [Lattice::Square, Lattice::Hexagonal] {
            let lat = CellLattice {
                kind,
                pitch: 1.0,
                hole: 0.8,
                origin: [0.0, 0.0],
            };
            for outline in [
                OutlinePolygon::circle(23.0, 0.001),
                OutlinePolygon::rectangle(17.0, 9.5, 1.0),
                OutlinePolygon::rectangle(2.4, 2.4, 1.0),
            ] {
                let l = Layout::place(lat, &outline, 0.5);
                let slow: Vec<(i64, i64)> = l
                    .rows
                    .iter()
                    .flat_map(|r| {
                        (r.holes.0..=r.holes.1)
                            .filter(move |&i| !r.is_interior(i))
                            .map(move |i| (i, r.j))
                    })
                    .collect();
                let fast: Vec<(i64, i64)> = l.rim_holes().collect();
                assert_eq!(fast, slow, "{kind:?} {outline:?}");
                assert_eq!(fast.len() as u64, l.holes - l.interior_count());
            }
        }
    }

    /// The instancing, against counts derived by hand: a square lattice in a rectangle is
    /// one row kind of nx cells placed ny times; in a disc, rows j and −j are alike (the
    /// pattern is point-symmetric), so there are at most ⌈rows/2⌉ + 1 kinds; every
    /// instanced cell is interior, and `deep` cells have every neighbour instanced.
    #[test]
    fn instancing_groups_alike_rows() {
        let outline = OutlinePolygon::rectangle(20.7, 17.5, 1.6);
        let l = Layout::place(square(1.6, 0.8), &outline, 1.0);
        let n = l.instancing();
        // nx = floor((20.7 − 2.8)/1.6) + 1 = 12, ny = floor((17.5 − 2.8)/1.6) + 1 = 10.
        assert_eq!((n.kinds.len(), n.rows.len(), n.cells()), (1, 10, 120));
        assert_eq!(n.kinds[0].cells, 12);
        for kind in [Lattice::Square, Lattice::Hexagonal] {
            let lat = CellLattice {
                kind,
                pitch: 1.0,
                hole: 0.8,
                origin: [0.0, 0.0],
            };
            let l = Layout::place(lat, &OutlinePolygon::circle(30.0, 0.001), 0.5);
            let n = l.instancing();
            assert!(n.kinds.len() <= n.rows.len().div_ceil(2) + 1, "{kind:?}");
            assert!(n.kinds.len() >= 2, "{kind:?}");
            for r in &n.rows {
                for i in r.columns.0..=r.columns.1 {
                    assert!(l.is_interior(i, r.j));
                }
                if let Some((a, b)) = n.deep(r.j) {
                    for i in a..=b {
                        for k in 0..lat.sides() {
                            let (ni, nj) = lat.neighbour(i, r.j, k);
                            assert!(n.contains(ni, nj), "{kind:?} ({i}, {})", r.j);
                        }
                    }
                }
            }
            assert!(!n.contains(r_outside(&n), 0));
        }
    }

    /// A column left of every instanced run.
    fn r_outside(n: &Instancing) -> i64 {
        n.rows.iter().map(|r| r.columns.0).min().unwrap_or(0) - 1
    }

    #[test]
    fn barely_fitting_holes_are_kept_and_one_more_is_not() {
        // 5 holes need exactly 4·w + a + 2·b = 4·1.6 + 0.8 + 2 = 9.2 mm.
        let outline = OutlinePolygon::rectangle(9.2 + 1e-6, 9.2 + 1e-6, 1.6);
        let l = Layout::place(square(1.6, 0.8), &outline, 1.0);
        assert_eq!(l.holes, 25);
        let outline = OutlinePolygon::rectangle(9.2 - 1e-6, 9.2 - 1e-6, 1.6);
        let l = Layout::place(square(1.6, 0.8), &outline, 1.0);
        assert_eq!(l.holes, 16);
    }

    #[test]
    fn circle_holes_lie_inside_and_pattern_is_symmetric() {
        for kind in [Lattice::Square, Lattice::Hexagonal] {
            let lat = CellLattice {
                kind,
                pitch: 1.0,
                hole: 0.8,
                origin: [0.0, 0.0],
            };
            let outline = OutlinePolygon::circle(40.0, 0.001);
            let b = 0.5;
            let l = Layout::place(lat, &outline, b);
            // Independent bounds: centres of fitting holes lie within ρ − r_in of the centre
            // and every centre within ρ − r_out fits (r_in, r_out: hole in- and circumradius).
            let rho = 20.0 - b;
            let cell_area = match kind {
                Lattice::Square => 1.0,
                Lattice::Hexagonal => 3f64.sqrt() / 2.0,
            };
            let r_out = 0.6; // ≥ circumradius of both holes (0.566 square, 0.462 hexagon)
            let lo = std::f64::consts::PI * (rho - r_out - 1.0).powi(2) / cell_area;
            let hi = std::f64::consts::PI * (rho - 0.4 + 1.0).powi(2) / cell_area;
            assert!(
                (l.holes as f64) > lo && (l.holes as f64) < hi,
                "{kind:?}: {} holes not in ({lo}, {hi})",
                l.holes
            );
            let mut sum = [0.0, 0.0];
            for r in &l.rows {
                for i in r.holes.0..=r.holes.1 {
                    let c = l.lattice.centre(i, r.j);
                    sum[0] += c[0];
                    sum[1] += c[1];
                    for o in l.lattice.polygon_offsets(l.lattice.hole) {
                        let rr = ((c[0] + o[0]).powi(2) + (c[1] + o[1]).powi(2)).sqrt();
                        assert!(rr <= rho + 1e-9);
                    }
                }
            }
            assert!(
                sum[0].abs() < 1e-9 && sum[1].abs() < 1e-9,
                "{kind:?} not centred"
            );
        }
    }
}
