//! The film's cut geometry: outline, slits and apertures, in the film plane (mm).
//!
//! # Frame and numbering
//!
//! The sensing area is the square `[−A/2, A/2]²` centred on the origin, x right, y up (the
//! same frame as the collimator; the film's top face looks at the collimator). The film is the
//! square of side A + 2h. Edge k ∈ 0..4 has outward normal `n_k = R^k·(0, −1)` and tangent
//! `t_k = R^k·(1, 0)`, R the rotation by +90° about z: edge 0 is the bottom (−y), 1 the right
//! (+x), 2 the top (+y), 3 the left (−x), so rotating the sheet by 90° maps edge k onto edge
//! k + 1. A point of edge k is given by local coordinates `(u, v)`: u along `t_k` from the
//! edge's midpoint, v outward from the centre (v = A/2 on the sensing boundary, A/2 + h on
//! the outer film edge); `p = u·t_k + v·n_k`, which only permutes and negates coordinates, so
//! the four edges are exact images of one another.
//!
//! # Apertures and slits (the reconstruction in `lc-edge-apertures.md`)
//!
//! Aperture i of edge k is centred at `u_i = −A/2 + (i + ½)·p`, p = A/N_a. Its **neck** is the
//! segment `u_i ± w_p/2` on the sensing boundary; its **chamber base** is `u_i ± p/2` on the
//! outer edge. Between the necks of apertures i and i+1 a triangular **slit** is cut: base
//! `[u_i + w_p/2, u_{i+1} − w_p/2]` on the sensing boundary, apex at `(u_i + p/2, A/2 + h − b)`,
//! a bridge b short of the outer edge. At each corner the two half-slits beyond the first and
//! last necks are joined through the corner square into one **corner slit** (a pentagon: the
//! two half-slits and the right triangle between their apexes and the sensing-area corner),
//! so that every chamber is bounded by a slit on both sides and the four corner squares carry
//! no aperture. That gives N_a − 1 slits per edge plus 4 corner slits: 4·N_a closed slits.
//!
//! Every polygon here is counter-clockwise (positive area) in the film frame.

use super::design::Lc;

/// A point in the film plane, mm.
pub type P2 = [f64; 2];

/// Maps edge-local `(u, v)` to the film frame for edge `k` (see the module docs).
#[inline]
pub fn to_film(k: usize, u: f64, v: f64) -> P2 {
    match k % 4 {
        0 => [u, -v],
        1 => [v, u],
        2 => [-u, v],
        _ => [-v, -u],
    }
}

/// The unit tangent `t_k` of edge k.
pub fn tangent(k: usize) -> P2 {
    to_film(k, 1.0, 0.0)
}

/// The unit outward normal `n_k` of edge k.
pub fn outward(k: usize) -> P2 {
    to_film(k, 0.0, 1.0)
}

/// Edge names, by index.
pub const EDGE_NAMES: [&str; 4] = ["bottom", "right", "top", "left"];

/// What a slit is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlitKind {
    /// Between apertures `after` and `after + 1` of `edge`.
    Between {
        /// Edge index.
        edge: usize,
        /// The aperture before it along the edge.
        after: usize,
    },
    /// At the corner where edge `corner` ends and edge `corner + 1` begins.
    Corner {
        /// Corner index (= the edge that ends there).
        corner: usize,
    },
}

/// A closed slit: a simple polygon, counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Slit {
    /// Which slit.
    pub kind: SlitKind,
    /// Vertices, counter-clockwise, mm.
    pub polygon: Vec<P2>,
}

/// One aperture: its neck and its chamber base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aperture {
    /// Edge index.
    pub edge: usize,
    /// Index along the edge (along its tangent).
    pub index: usize,
    /// Position along the edge, `u_i`, mm.
    pub u: f64,
    /// Neck end points, in tangent order, on the sensing boundary.
    pub neck: [P2; 2],
    /// Neck centre.
    pub neck_centre: P2,
    /// Chamber base end points, in tangent order, on the outer edge.
    pub base: [P2; 2],
}

/// The whole cut: outline, slits, apertures.
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    /// The film's outline, counter-clockwise from the bottom-left corner.
    pub outline: [P2; 4],
    /// The 4·N_a slits: per edge k the N_a − 1 slits between its apertures, then corner k.
    pub slits: Vec<Slit>,
    /// The 4·N_a apertures, edge by edge, each edge in tangent order.
    pub apertures: Vec<Aperture>,
}

/// Signed area of a polygon (positive when counter-clockwise), by the shoelace formula taken
/// relative to the first vertex.
pub fn signed_area(poly: &[P2]) -> f64 {
    let Some(&o) = poly.first() else {
        return 0.0;
    };
    let mut s = 0.0;
    for i in 1..poly.len().saturating_sub(1) {
        let a = [poly[i][0] - o[0], poly[i][1] - o[1]];
        let b = [poly[i + 1][0] - o[0], poly[i + 1][1] - o[1]];
        s += a[0] * b[1] - a[1] * b[0];
    }
    0.5 * s
}

fn ccw(mut poly: Vec<P2>) -> Vec<P2> {
    if signed_area(&poly) < 0.0 {
        poly.reverse();
    }
    poly
}

impl Sheet {
    /// Lays out the cut of a validated film (`design::resolve_lc` in the design layer).
    pub fn new(lc: &Lc) -> Sheet {
        let half = lc.sensing_side / 2.0;
        let h = lc.chamber_depth;
        let p = lc.pitch();
        let w = lc.neck_width;
        let outer = half + h;
        let apex_v = outer - lc.bridge_width;
        // A validated film has at least one aperture per edge; never index below zero.
        let n = lc.apertures_per_edge.max(1);
        let u = |i: usize| -half + (i as f64 + 0.5) * p;
        let mut apertures = Vec::with_capacity(4 * n);
        let mut slits = Vec::with_capacity(4 * n);
        for k in 0..4 {
            for i in 0..n {
                let ui = u(i);
                apertures.push(Aperture {
                    edge: k,
                    index: i,
                    u: ui,
                    neck: [
                        to_film(k, ui - w / 2.0, half),
                        to_film(k, ui + w / 2.0, half),
                    ],
                    neck_centre: to_film(k, ui, half),
                    base: [
                        to_film(k, ui - p / 2.0, outer),
                        to_film(k, ui + p / 2.0, outer),
                    ],
                });
            }
            for i in 0..n.saturating_sub(1) {
                slits.push(Slit {
                    kind: SlitKind::Between { edge: k, after: i },
                    polygon: ccw(vec![
                        to_film(k, u(i) + w / 2.0, half),
                        to_film(k, u(i + 1) - w / 2.0, half),
                        to_film(k, u(i) + p / 2.0, apex_v),
                    ]),
                });
            }
            let next = (k + 1) % 4;
            slits.push(Slit {
                kind: SlitKind::Corner { corner: k },
                polygon: ccw(vec![
                    to_film(k, u(n - 1) + w / 2.0, half),
                    to_film(k, half, apex_v),
                    to_film(next, -half, apex_v),
                    to_film(next, u(0) - w / 2.0, half),
                    to_film(k, half, half),
                ]),
            });
        }
        Sheet {
            outline: [
                [-outer, -outer],
                [outer, -outer],
                [outer, outer],
                [-outer, outer],
            ],
            slits,
            apertures,
        }
    }

    /// Area of the film face from the polygons, mm² (outline less slits).
    pub fn polygon_area(&self) -> f64 {
        signed_area(&self.outline)
            - self
                .slits
                .iter()
                .map(|s| signed_area(&s.polygon))
                .sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_rotations() {
        for k in 0..4 {
            let p = to_film(k, 0.3, 0.7);
            let q = to_film(k + 1, 0.3, 0.7);
            // R(x, y) = (−y, x).
            assert_eq!(q, [-p[1], p[0]]);
        }
        assert_eq!(outward(0), [0.0, -1.0]);
        assert_eq!(tangent(1), [0.0, 1.0]);
    }

    #[test]
    fn polygon_area_matches_formula() {
        let lc = Lc::default();
        let s = Sheet::new(&lc);
        assert_eq!(s.slits.len(), 128);
        assert_eq!(s.apertures.len(), 128);
        let rel = (s.polygon_area() - lc.film_area()).abs() / lc.film_area();
        assert!(rel < 1e-13, "{rel}");
        assert!(s.slits.iter().all(|s| signed_area(&s.polygon) > 0.0));
    }
}
