//! The exact cell-averaged PSF of a flat plate: the hole's autocorrelation.
//!
//! # Model
//!
//! Averaged over the emitter's position across one lattice period (equivalently: over the
//! landing point's position in the lattice), a ray that lands at lateral offset x from the
//! emitter's foot point crosses the scene side of a flat plate shifted by s = −x·H/d. It passes
//! when both its ends lie in the *same* hole A, so the fraction of positions that pass is
//!
//! ```text
//! V(x) = |A ∩ (A + s)| / A_cell,    s = x·H/d
//! ```
//!
//! the aperture's autocorrelation over the cell area (A_cell = w² square, (√3/2)·w²
//! hexagonal). The irradiance is V·cos³θ/d². No sampling: V is exact at every point.
//!
//! # Design
//!
//! [`ConvexPolygon`] clips one convex polygon by another (Sutherland–Hodgman against each edge
//! of the clip polygon, on fixed-size stack arrays, no allocation) and takes the shoelace area,
//! so any convex hole works; [`hole_polygon`] gives the square and hexagonal holes of the
//! lattice as [`crate::psf`]'s scene lays them out (hexagons flat across x). The square
//! hole also has the closed form (a − |sx|)₊·(a − |sy|)₊, which `simulate` uses per axis; the
//! polygon clipping is the reference the tests hold it to.

use crate::model::Lattice;

/// √3.
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// Vertices a clipped polygon can reach: n + m for convex n- and m-gons (hexagons: 12).
const MAX_VERTS: usize = 32;

/// A convex polygon, counter-clockwise, at most 16 vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexPolygon {
    verts: Vec<[f64; 2]>,
}

impl ConvexPolygon {
    /// The polygon of the counter-clockwise `verts`, or `None` when there are fewer than
    /// three, more than 16, a non-finite one, or they do not turn left at every vertex.
    pub fn new(verts: Vec<[f64; 2]>) -> Option<Self> {
        let n = verts.len();
        if !(3..=MAX_VERTS / 2).contains(&n) || verts.iter().flatten().any(|v| !v.is_finite()) {
            return None;
        }
        let convex = (0..n).all(|i| {
            let (a, b, c) = (verts[i], verts[(i + 1) % n], verts[(i + 2) % n]);
            (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) > 0.0
        });
        convex.then_some(ConvexPolygon { verts })
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.verts
    }

    /// Width along x (max x − min x), mm.
    pub fn width_x(&self) -> f64 {
        let b = self.bbox();
        b[2] - b[0]
    }

    /// Bounding box [x min, y min, x max, y max], mm.
    fn bbox(&self) -> [f64; 4] {
        self.verts.iter().fold(
            [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ],
            |b, v| {
                [
                    b[0].min(v[0]),
                    b[1].min(v[1]),
                    b[2].max(v[0]),
                    b[3].max(v[1]),
                ]
            },
        )
    }

    /// Area (shoelace), mm².
    pub fn area(&self) -> f64 {
        shoelace(&self.verts)
    }

    /// Area of the overlap of this polygon with itself shifted by `s`: the autocorrelation
    /// |A ∩ (A + s)|, mm².
    pub fn overlap_shifted(&self, s: [f64; 2]) -> f64 {
        self.overlap_with(self, s)
    }

    /// Area of the overlap of this polygon with `other` shifted by `s`: |A ∩ (B + s)|, mm².
    /// `other` is clipped by each edge of `self` in turn (Sutherland–Hodgman).
    pub fn overlap_with(&self, other: &ConvexPolygon, s: [f64; 2]) -> f64 {
        // Disjoint bounding boxes: nothing to clip (most of a PSF window's corners).
        let (p, q) = (self.bbox(), other.bbox());
        if p[0] >= q[2] + s[0] || q[0] + s[0] >= p[2] || p[1] >= q[3] + s[1] || q[1] + s[1] >= p[3]
        {
            return 0.0;
        }
        let mut a = [[0.0; 2]; MAX_VERTS];
        let mut b = [[0.0; 2]; MAX_VERTS];
        let mut n = other.verts.len();
        for (k, v) in other.verts.iter().enumerate() {
            a[k] = [v[0] + s[0], v[1] + s[1]];
        }
        let m = self.verts.len();
        for e in 0..m {
            let p = self.verts[e];
            let q = self.verts[(e + 1) % m];
            // Inside: left of p → q.
            let side = |v: [f64; 2]| (q[0] - p[0]) * (v[1] - p[1]) - (q[1] - p[1]) * (v[0] - p[0]);
            let mut k = 0;
            for i in 0..n {
                let cur = a[i];
                let nxt = a[(i + 1) % n];
                let (sc, sn) = (side(cur), side(nxt));
                if sc >= 0.0 {
                    b[k] = cur;
                    k += 1;
                }
                if (sc >= 0.0) != (sn >= 0.0) {
                    let t = sc / (sc - sn);
                    b[k] = [
                        cur[0] + t * (nxt[0] - cur[0]),
                        cur[1] + t * (nxt[1] - cur[1]),
                    ];
                    k += 1;
                }
            }
            n = k;
            if n < 3 {
                return 0.0;
            }
            std::mem::swap(&mut a, &mut b);
        }
        shoelace(&a[..n]).max(0.0)
    }
}

fn shoelace(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (p, q) = (v[i], v[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        / 2.0
}

/// The hole of `lattice` with width `a` (side of the square; across flats of the hexagon,
/// flats normal to x, corners on the y axis), centred on the origin.
pub fn hole_polygon(lattice: Lattice, a: f64) -> Option<ConvexPolygon> {
    let h = a / 2.0;
    match lattice {
        Lattice::Square => ConvexPolygon::new(vec![[-h, -h], [h, -h], [h, h], [-h, h]]),
        Lattice::Hexagonal => {
            let c = a / SQRT3; // centre to corner
            ConvexPolygon::new(vec![
                [0.0, -c],
                [h, -c / 2.0],
                [h, c / 2.0],
                [0.0, c],
                [-h, c / 2.0],
                [-h, -c / 2.0],
            ])
        }
    }
}

/// Area of one lattice cell (one hole per cell) at pitch `w`, mm².
pub fn cell_area(lattice: Lattice, w: f64) -> f64 {
    match lattice {
        Lattice::Square => w * w,
        Lattice::Hexagonal => SQRT3 / 2.0 * w * w,
    }
}

/// The exact cell-averaged visibility of a flat plate of height `height` at lateral offset
/// (x, y) from the foot point of an emitter at distance `d`: |A ∩ (A + (x, y)·H/d)| / A_cell.
pub fn cell_visibility(
    hole: &ConvexPolygon,
    cell: f64,
    height: f64,
    d: f64,
    x: f64,
    y: f64,
) -> f64 {
    let k = height / d;
    hole.overlap_shifted([x * k, y * k]) / cell
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_overlap_is_the_closed_form() {
        let a = 0.8;
        let sq = hole_polygon(Lattice::Square, a).unwrap();
        assert!((sq.area() - 0.64).abs() < 1e-15);
        for s in [
            [0.0f64, 0.0],
            [0.3, -0.1],
            [-0.79, 0.5],
            [0.8, 0.0],
            [1.0, 1.0],
        ] {
            let want = (a - s[0].abs()).max(0.0) * (a - s[1].abs()).max(0.0);
            assert!((sq.overlap_shifted(s) - want).abs() < 1e-12, "{s:?}");
        }
    }

    #[test]
    fn hexagon_area_and_reach() {
        let a = 1.0;
        let hx = hole_polygon(Lattice::Hexagonal, a).unwrap();
        assert!((hx.area() - SQRT3 / 2.0).abs() < 1e-12);
        // Across flats the overlap vanishes at |sx| = a, across corners at |sy| = 2a/√3.
        assert!(hx.overlap_shifted([0.999, 0.0]) > 0.0);
        assert_eq!(hx.overlap_shifted([1.0 + 1e-9, 0.0]), 0.0);
        assert!(hx.overlap_shifted([0.0, 2.0 / SQRT3 - 1e-6]) > 0.0);
        assert_eq!(hx.overlap_shifted([0.0, 2.0 / SQRT3 + 1e-9]), 0.0);
        // A shift across the flats against an independent count: the midpoints of a fine
        // grid that lie in both hexagons (the inside test of the scene's hole lookup).
        let t = 0.37;
        let n = 1200;
        let (xmin, ymax) = (-0.5, 1.0 / SQRT3);
        let step_x = 1.0 / n as f64;
        let step_y = 2.0 * ymax / n as f64;
        let inside = |x: f64, y: f64| {
            x.abs() < 0.5
                && (x / 2.0 + y * SQRT3 / 2.0).abs() < 0.5
                && (x / 2.0 - y * SQRT3 / 2.0).abs() < 0.5
        };
        let mut count = 0usize;
        for j in 0..n {
            for i in 0..n {
                let x = xmin + (i as f64 + 0.5) * step_x;
                let y = -ymax + (j as f64 + 0.5) * step_y;
                if inside(x, y) && inside(x - t, y) {
                    count += 1;
                }
            }
        }
        let grid = count as f64 * step_x * step_y;
        assert!((hx.overlap_shifted([t, 0.0]) - grid).abs() < 2e-3, "{grid}");
    }

    #[test]
    fn overlap_of_two_rectangles_and_disjoint_boxes() {
        // A 2 × 1 rectangle against a 1 × 3 one shifted by (s, t): (overlap in x)·(in y).
        let a =
            ConvexPolygon::new(vec![[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]]).unwrap();
        let b =
            ConvexPolygon::new(vec![[-0.5, -1.5], [0.5, -1.5], [0.5, 1.5], [-0.5, 1.5]]).unwrap();
        let len = |c1: f64, h1: f64, c2: f64, h2: f64| {
            ((c1 + h1).min(c2 + h2) - (c1 - h1).max(c2 - h2)).max(0.0)
        };
        for s in [[0.0, 0.0], [0.8, 0.3], [-1.2, -1.0], [1.6, 0.0], [0.0, 2.1]] {
            let want = len(0.0, 1.0, s[0], 0.5) * len(0.0, 0.5, s[1], 1.5);
            assert!((a.overlap_with(&b, s) - want).abs() < 1e-12, "{s:?}");
        }
        assert_eq!(a.width_x(), 2.0);
    }

    #[test]
    fn rejects_clockwise_and_degenerate() {
        assert!(ConvexPolygon::new(vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]).is_none());
        assert!(ConvexPolygon::new(vec![[0.0, 0.0], [1.0, 0.0]]).is_none());
        assert!(ConvexPolygon::new(vec![[0.0, 0.0], [1.0, 0.0], [f64::NAN, 1.0]]).is_none());
    }
}
