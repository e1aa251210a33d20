//! Hole runs: the placed holes as a few rectangular arrays, for the instancing writers
//! (GDSII AREFs, two-photon write blocks) that must not materialise one record per hole.
//!
//! # Design
//!
//! [`Layout`] already stores, per lattice row, the one contiguous run of columns that holds
//! holes (the outline less the border and the hole are convex, so a row's holes are
//! contiguous). That run *is* the maximal run of the row: origin = centre of its first hole,
//! count = its length, step = the pitch w along x.
//!
//! [`HoleRuns::from_layout`] then merges runs of consecutive rows into rectangular arrays:
//! rows `j, j + dj, j + 2·dj, …` whose runs have the same first column and length become one
//! [`HoleArray`]. `dj` is 1 on the square lattice and 2 on the hexagonal one, where rows of the
//! same parity share their abscissae (row `j` is shifted by `(j mod 2)·w/2`); the hexagonal
//! lattice is therefore two families of *rectangular* arrays offset by half a pitch (step
//! `(w, 0)` and `(0, 2·s)`, s = w·√3/2), never a skewed array.
//!
//! A rectangle gives one array (square lattice) or two (hexagonal), whatever the hole count;
//! a circle gives about one array per row. The arrays are derived from the very rows the mesh
//! uses, so they place exactly the mesh's holes (tested by expanding them). Memory: the
//! arrays, O(1) for a rectangle; the placement itself holds one small record per row.
//!
//! Pure: imports only geometry and model.

use super::lattice::CellLattice;
use super::layout::Layout;
use crate::model::Lattice;

/// A rectangular array of holes: centres `lattice.centre(i0 + c, j0 + r·dj)` for
/// `c < cols`, `r < rows`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct HoleArray {
    /// Lattice row of the first row of the array.
    pub j0: i64,
    /// Lattice column of the first hole of every row.
    pub i0: i64,
    /// Holes per row.
    pub cols: u64,
    /// Rows.
    pub rows: u64,
    /// Lattice rows between two rows of the array (1 square, 2 hexagonal).
    pub dj: i64,
}

impl HoleArray {
    /// Holes in the array.
    pub fn holes(&self) -> u64 {
        self.cols * self.rows
    }

    /// The lattice sites `(i, j)` of the array, row by row.
    pub fn sites(&self) -> impl Iterator<Item = (i64, i64)> + '_ {
        (0..self.rows as i64).flat_map(move |r| {
            (0..self.cols as i64).map(move |c| (self.i0 + c, self.j0 + r * self.dj))
        })
    }

    /// The sub-array of rows `r0..r0 + rows` and columns `c0..c0 + cols`.
    pub fn sub(&self, c0: u64, cols: u64, r0: u64, rows: u64) -> HoleArray {
        HoleArray {
            j0: self.j0 + r0 as i64 * self.dj,
            i0: self.i0 + c0 as i64,
            cols,
            rows,
            dj: self.dj,
        }
    }
}

/// One row's maximal run of consecutive holes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowRun {
    /// Lattice row.
    pub j: i64,
    /// First column.
    pub i0: i64,
    /// Holes.
    pub count: u64,
    /// Centre of the first hole, mm.
    pub origin: [f64; 2],
    /// Step between holes along x, mm (the pitch).
    pub pitch: f64,
}

/// The placed holes as rectangular arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct HoleRuns {
    /// The lattice with the origin the placement chose.
    pub lattice: CellLattice,
    /// The arrays, sorted by (j0, i0).
    pub arrays: Vec<HoleArray>,
    /// Holes in all arrays (= the layout's count).
    pub holes: u64,
}

/// Lattice rows between two rows of an array: 1 (square), 2 (hexagonal).
pub fn row_stride(kind: Lattice) -> i64 {
    match kind {
        Lattice::Square => 1,
        Lattice::Hexagonal => 2,
    }
}

/// Every row's maximal run, by increasing j.
pub fn row_runs(layout: &Layout) -> impl Iterator<Item = RowRun> + '_ {
    let lat = layout.lattice;
    layout.rows.iter().map(move |r| RowRun {
        j: r.j,
        i0: r.holes.0,
        count: r.hole_count(),
        origin: lat.centre(r.holes.0, r.j),
        pitch: lat.pitch,
    })
}

impl HoleRuns {
    /// Merges the layout's row runs into arrays (see the module doc).
    pub fn from_layout(layout: &Layout) -> HoleRuns {
        let dj = row_stride(layout.lattice.kind);
        let mut open: Vec<Option<HoleArray>> = vec![None; dj as usize];
        let mut arrays = Vec::new();
        for run in row_runs(layout) {
            let class = run.j.rem_euclid(dj) as usize;
            let extends = open[class].as_ref().is_some_and(|a| {
                a.j0 + a.rows as i64 * dj == run.j && a.i0 == run.i0 && a.cols == run.count
            });
            if extends {
                if let Some(a) = open[class].as_mut() {
                    a.rows += 1;
                }
            } else {
                if let Some(a) = open[class].take() {
                    arrays.push(a);
                }
                open[class] = Some(HoleArray {
                    j0: run.j,
                    i0: run.i0,
                    cols: run.count,
                    rows: 1,
                    dj,
                });
            }
        }
        arrays.extend(open.into_iter().flatten());
        arrays.sort();
        let holes = arrays.iter().map(HoleArray::holes).sum();
        HoleRuns {
            lattice: layout.lattice,
            arrays,
            holes,
        }
    }

    /// Centre of an array's first hole, mm.
    pub fn origin(&self, a: &HoleArray) -> [f64; 2] {
        self.lattice.centre(a.i0, a.j0)
    }

    /// Step between the rows of an array, mm (along +y).
    pub fn row_step(&self) -> f64 {
        row_stride(self.lattice.kind) as f64 * self.lattice.row_spacing()
    }

    /// Every hole's lattice site, array by array.
    pub fn sites(&self) -> impl Iterator<Item = (i64, i64)> + '_ {
        self.arrays.iter().flat_map(HoleArray::sites)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::layout::FIT_SLACK;
    use crate::geometry::outline::OutlinePolygon;
    use std::collections::BTreeSet;

    type Sites = BTreeSet<(i64, i64)>;

    fn layout(kind: Lattice, outline: &OutlinePolygon, w: f64, a: f64, b: f64) -> Layout {
        let lat = CellLattice {
            kind,
            pitch: w,
            hole: a,
            origin: [0.0, 0.0],
        };
        Layout::place(lat, outline, b)
    }

    /// Brute force, independent of the row arithmetic: every site whose hole polygon lies
    /// inside the outline less the border. Sites within 1e-7 mm of the limit are reported
    /// separately (round-off may legitimately go either way).
    fn brute(l: &Layout, outline: &OutlinePolygon, b: f64) -> (Sites, Sites) {
        let lat = l.lattice;
        let offs = lat.polygon_offsets(lat.hole);
        let (mut sure, mut near) = (BTreeSet::new(), BTreeSet::new());
        let n = 400;
        for j in -n..=n {
            for i in -n..=n {
                let c = lat.centre(i, j);
                // Signed margin: > 0 inside.
                let margin = offs
                    .iter()
                    .map(|o| {
                        let (x, y) = (c[0] + o[0], c[1] + o[1]);
                        match *outline {
                            OutlinePolygon::Rectangle { width, depth, .. } => {
                                (width / 2.0 - b - x.abs()).min(depth / 2.0 - b - y.abs())
                            }
                            OutlinePolygon::Circle { radius, .. } => {
                                radius - b - (x * x + y * y).sqrt()
                            }
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                if margin.abs() <= 1e-7 + FIT_SLACK * lat.pitch {
                    near.insert((i, j));
                } else if margin > 0.0 {
                    sure.insert((i, j));
                }
            }
        }
        (sure, near)
    }

    #[test]
    fn runs_expand_to_exactly_the_placed_holes() {
        let outlines = [
            OutlinePolygon::rectangle(20.0, 12.0, 1.0),
            OutlinePolygon::rectangle(9.3, 17.1, 1.0),
            OutlinePolygon::circle(21.0, 0.001),
            OutlinePolygon::circle(14.3, 0.01),
        ];
        for kind in [Lattice::Square, Lattice::Hexagonal] {
            for outline in &outlines {
                for (w, a, b) in [(1.0, 0.8, 0.5), (0.7, 0.45, 1.1)] {
                    let l = layout(kind, outline, w, a, b);
                    let runs = HoleRuns::from_layout(&l);
                    let from_runs: Vec<(i64, i64)> = runs.sites().collect();
                    let set: BTreeSet<_> = from_runs.iter().copied().collect();
                    assert_eq!(set.len(), from_runs.len(), "a site listed twice");
                    assert_eq!(runs.holes, l.holes);
                    assert_eq!(set.len() as u64, l.holes);
                    // The layout's own list.
                    let listed: BTreeSet<_> = l
                        .rows
                        .iter()
                        .flat_map(|r| (r.holes.0..=r.holes.1).map(move |i| (i, r.j)))
                        .collect();
                    assert_eq!(set, listed, "{kind:?}");
                    // The brute-force placement, up to sites on the limit.
                    let (sure, near) = brute(&l, outline, b);
                    assert!(sure.is_subset(&set), "{kind:?}: a fitting hole is missing");
                    assert!(
                        set.iter().all(|s| sure.contains(s) || near.contains(s)),
                        "{kind:?}: a hole that does not fit was placed"
                    );
                    // Array geometry: origin + steps give the lattice centres.
                    for arr in &runs.arrays {
                        let o = runs.origin(arr);
                        for (r, c) in [(0, 0), (arr.rows - 1, arr.cols - 1)] {
                            let (i, j) = (arr.i0 + c as i64, arr.j0 + r as i64 * arr.dj);
                            let p = l.lattice.centre(i, j);
                            let q = [o[0] + c as f64 * w, o[1] + r as f64 * runs.row_step()];
                            assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_rectangle_is_one_or_two_arrays_whatever_the_count() {
        for (kind, n) in [(Lattice::Square, 1), (Lattice::Hexagonal, 2)] {
            let outline = OutlinePolygon::rectangle(10.0, 10.0, 1.0);
            // 10 mm plate at 2 µm pitch: about 25 M holes.
            let l = layout(kind, &outline, 0.002, 0.0015, 0.1);
            let runs = HoleRuns::from_layout(&l);
            assert_eq!(runs.arrays.len(), n, "{kind:?}");
            assert_eq!(runs.holes, l.holes);
            assert!(runs.holes > 20_000_000, "{}", runs.holes);
        }
    }
}
