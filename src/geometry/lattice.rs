//! Hole lattices and their cell complexes.
//!
//! Every hole sits at the centre of a *cell*: a square of side w (square lattice) or a
//! regular hexagon of flat-to-flat width w (hexagonal lattice), so the cells tile the plane.
//! The hole is the same polygon scaled by a / w (a = w − g), so the wall between a hole and
//! its cell boundary is an annulus of constant width g/2, and two neighbouring annuli meet
//! along a shared cell edge. Cell corners are shared by 4 (square) or 3 (hexagonal) cells,
//! which is what makes the mesh conforming without any merging step.
//!
//! Cells are indexed by row `j` and column `i`. Corner vertices are indexed by a *level* `L`
//! (a horizontal line of corners) and an integer `K` along it; both are affine in `(i, j)`, so
//! a corner's key is computed, never searched for.
//!
//! Square lattice: centre `(ox + i·w, oy + j·w)`; corners of cell `(i, j)` lie on levels `j`
//! and `j + 1`.
//!
//! Hexagonal lattice (pointy-top hexagons, rows along x): centre
//! `(ox + (i + p/2)·w, oy + j·s)` with `p = j mod 2` and row spacing `s = w·√3/2`. Writing
//! `X = 2i + p` for a centre's abscissa in half-pitch units, the six corners lie on four levels
//! `2j − 1 … 2j + 2` at abscissae `X`, `X ± 1`.

use crate::model::Lattice;

/// √3.
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// A lattice with its origin offset, pitch and hole width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellLattice {
    /// Square or hexagonal.
    pub kind: Lattice,
    /// Pitch w, mm (centre distance of neighbouring holes).
    pub pitch: f64,
    /// Hole width a = w − g (side of a square hole, flat-to-flat of a hexagon), mm.
    pub hole: f64,
    /// Origin offset: the centre of cell (0, 0), mm.
    pub origin: [f64; 2],
}

/// Key of a cell corner: level and index along the level.
pub type CornerKey = (i64, i64);

impl CellLattice {
    /// Number of polygon sides: 4 or 6.
    pub fn sides(&self) -> usize {
        match self.kind {
            Lattice::Square => 4,
            Lattice::Hexagonal => 6,
        }
    }

    /// Distance between rows of cells, mm.
    pub fn row_spacing(&self) -> f64 {
        match self.kind {
            Lattice::Square => self.pitch,
            Lattice::Hexagonal => self.pitch * SQRT3 / 2.0,
        }
    }

    /// Row parity (0 or 1) for the hexagonal half-pitch shift.
    fn parity(j: i64) -> i64 {
        j.rem_euclid(2)
    }

    /// Centre of cell `(i, j)`.
    pub fn centre(&self, i: i64, j: i64) -> [f64; 2] {
        let w = self.pitch;
        match self.kind {
            Lattice::Square => [self.origin[0] + i as f64 * w, self.origin[1] + j as f64 * w],
            Lattice::Hexagonal => [
                self.origin[0] + (i as f64 + Self::parity(j) as f64 / 2.0) * w,
                self.origin[1] + j as f64 * self.row_spacing(),
            ],
        }
    }

    /// Abscissa of cell `(i, j)`'s centre for row `j`, inverse of [`CellLattice::centre`]:
    /// returns `t` with `centre(t, j).x = x` (not rounded).
    pub fn column_of(&self, x: f64, j: i64) -> f64 {
        let t = (x - self.origin[0]) / self.pitch;
        match self.kind {
            Lattice::Square => t,
            Lattice::Hexagonal => t - Self::parity(j) as f64 / 2.0,
        }
    }

    /// Unit-circumradius direction of polygon vertex `k`, counter-clockwise.
    ///
    /// Square: 45° + 90°·k scaled by √2 (so the polygon of "radius" r has half-side r);
    /// hexagon: 30° + 60°·k (circumradius 1).
    fn direction(&self, k: usize) -> [f64; 2] {
        match self.kind {
            Lattice::Square => {
                const D: [[f64; 2]; 4] = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]];
                D[k]
            }
            Lattice::Hexagonal => {
                const H: f64 = SQRT3 / 2.0;
                const D: [[f64; 2]; 6] = [
                    [H, 0.5],
                    [0.0, 1.0],
                    [-H, 0.5],
                    [-H, -0.5],
                    [0.0, -1.0],
                    [H, -0.5],
                ];
                D[k]
            }
        }
    }

    /// Polygon "radius" for a flat-to-flat width: half-side for squares, circumradius for
    /// hexagons.
    fn radius_for_width(&self, width: f64) -> f64 {
        match self.kind {
            Lattice::Square => width / 2.0,
            Lattice::Hexagonal => width / SQRT3,
        }
    }

    /// Vertex `k` (counter-clockwise) of a polygon of flat-to-flat `width` centred at `c`.
    pub fn polygon_vertex(&self, c: [f64; 2], width: f64, k: usize) -> [f64; 2] {
        let r = self.radius_for_width(width);
        let d = self.direction(k);
        [c[0] + r * d[0], c[1] + r * d[1]]
    }

    /// Offsets of the vertices of a polygon of flat-to-flat `width` centred at the origin.
    pub fn polygon_offsets(&self, width: f64) -> Vec<[f64; 2]> {
        (0..self.sides())
            .map(|k| self.polygon_vertex([0.0, 0.0], width, k))
            .collect()
    }

    /// Area of one hole, mm².
    pub fn hole_area(&self) -> f64 {
        let a = self.hole;
        match self.kind {
            Lattice::Square => a * a,
            Lattice::Hexagonal => SQRT3 / 2.0 * a * a,
        }
    }

    /// Key of corner `k` of cell `(i, j)`; `k` follows [`CellLattice::polygon_vertex`] order.
    pub fn corner_key(&self, i: i64, j: i64, k: usize) -> CornerKey {
        match self.kind {
            Lattice::Square => match k {
                0 => (j + 1, i + 1),
                1 => (j + 1, i),
                2 => (j, i),
                _ => (j, i + 1),
            },
            Lattice::Hexagonal => {
                let x = 2 * i + Self::parity(j);
                let (level, xx) = match k {
                    0 => (2 * j + 1, x + 1),
                    1 => (2 * j + 2, x),
                    2 => (2 * j + 1, x - 1),
                    3 => (2 * j, x - 1),
                    4 => (2 * j - 1, x),
                    _ => (2 * j, x + 1),
                };
                (level, xx.div_euclid(2))
            }
        }
    }

    /// Position of a corner.
    pub fn corner_position(&self, (level, k): CornerKey) -> [f64; 2] {
        let w = self.pitch;
        match self.kind {
            Lattice::Square => [
                self.origin[0] + (k as f64 - 0.5) * w,
                self.origin[1] + (level as f64 - 0.5) * w,
            ],
            Lattice::Hexagonal => {
                let m = level.div_euclid(2);
                let parity = (m + 1).rem_euclid(2);
                let x = 2 * k + parity;
                let r = w / SQRT3;
                let s = self.row_spacing();
                let y = if level.rem_euclid(2) == 1 {
                    m as f64 * s + r / 2.0
                } else {
                    m as f64 * s - r / 2.0
                };
                [self.origin[0] + x as f64 * w / 2.0, self.origin[1] + y]
            }
        }
    }

    /// The levels touched by cells of row `j`, lowest first.
    pub fn levels_of_row(&self, j: i64) -> std::ops::RangeInclusive<i64> {
        match self.kind {
            Lattice::Square => j..=j + 1,
            Lattice::Hexagonal => 2 * j - 1..=2 * j + 2,
        }
    }

    /// The neighbour of cell `(i, j)` across its edge from corner `k` to corner `k + 1`.
    pub fn neighbour(&self, i: i64, j: i64, k: usize) -> (i64, i64) {
        match self.kind {
            Lattice::Square => match k {
                0 => (i, j + 1),
                1 => (i - 1, j),
                2 => (i, j - 1),
                _ => (i + 1, j),
            },
            Lattice::Hexagonal => {
                let p = Self::parity(j);
                match k {
                    0 => (i + p, j + 1),
                    1 => (i - 1 + p, j + 1),
                    2 => (i - 1, j),
                    3 => (i - 1 + p, j - 1),
                    4 => (i + p, j - 1),
                    _ => (i + 1, j),
                }
            }
        }
    }

    /// The lattice's two-fold symmetry centres within one cell, as origin offsets: placing one
    /// of them on the outline's centre makes the hole pattern point-symmetric, hence centred.
    pub fn symmetric_offsets(&self) -> Vec<[f64; 2]> {
        let w = self.pitch;
        match self.kind {
            Lattice::Square => vec![
                [0.0, 0.0],
                [w / 2.0, 0.0],
                [0.0, w / 2.0],
                [w / 2.0, w / 2.0],
            ],
            Lattice::Hexagonal => {
                let s = self.row_spacing();
                vec![
                    [0.0, 0.0],
                    [w / 2.0, 0.0],
                    [w / 4.0, s / 2.0],
                    [-w / 4.0, s / 2.0],
                ]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lat(kind: Lattice) -> CellLattice {
        CellLattice {
            kind,
            pitch: 2.0,
            hole: 1.5,
            origin: [0.3, -0.7],
        }
    }

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12
    }

    /// Corner keys must map to the geometric cell vertices, and neighbours must share the
    /// keys of the edge between them (reversed): the property that makes the mesh conforming.
    #[test]
    fn corner_keys_agree_with_geometry_and_neighbours() {
        for kind in [Lattice::Square, Lattice::Hexagonal] {
            let l = lat(kind);
            let n = l.sides();
            for j in -3..4 {
                for i in -3..4 {
                    let c = l.centre(i, j);
                    for k in 0..n {
                        let key = l.corner_key(i, j, k);
                        let p = l.corner_position(key);
                        assert!(
                            close(p, l.polygon_vertex(c, l.pitch, k)),
                            "{kind:?} {i} {j} {k}"
                        );
                        assert!(l.levels_of_row(j).contains(&key.0));
                        let (ni, nj) = l.neighbour(i, j, k);
                        let a = key;
                        let b = l.corner_key(i, j, (k + 1) % n);
                        let nn: Vec<_> = (0..n).map(|m| l.corner_key(ni, nj, m)).collect();
                        let shared = (0..n).any(|m| nn[m] == b && nn[(m + 1) % n] == a);
                        assert!(
                            shared,
                            "{kind:?}: ({i},{j}) edge {k} not shared with ({ni},{nj})"
                        );
                        let nc = l.centre(ni, nj);
                        let d = ((nc[0] - c[0]).powi(2) + (nc[1] - c[1]).powi(2)).sqrt();
                        assert!((d - l.pitch).abs() < 1e-12, "neighbour at distance {d}");
                    }
                }
            }
        }
    }

    #[test]
    fn column_of_inverts_centre() {
        for kind in [Lattice::Square, Lattice::Hexagonal] {
            let l = lat(kind);
            for j in -3..4 {
                for i in -3..4 {
                    let c = l.centre(i, j);
                    assert!((l.column_of(c[0], j) - i as f64).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn hexagon_hole_has_flat_to_flat_width() {
        let l = lat(Lattice::Hexagonal);
        let v = l.polygon_offsets(l.hole);
        // Flats face ±x: vertices 0 and 5 share x = a/2.
        assert!((v[0][0] - 0.75).abs() < 1e-12 && (v[5][0] - 0.75).abs() < 1e-12);
        // Shoelace area equals √3/2·a².
        let area: f64 = (0..6)
            .map(|k| {
                let (p, q) = (v[k], v[(k + 1) % 6]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - l.hole_area()).abs() < 1e-12);
    }
}
