//! The plate outline as the polygon the mesh uses.
//!
//! A rectangle keeps its exact corners; its sides are split into segments about one pitch
//! long so that the rim triangulation between the outline and the outermost cells has
//! well-shaped triangles instead of long fans. A circle becomes the inscribed regular polygon
//! whose sagitta R·(1 − cos(π/N)) does not exceed the chord tolerance.

use std::f64::consts::PI;

/// The outline polygon, counter-clockwise, centred on the origin.
#[derive(Debug, Clone, PartialEq)]
pub enum OutlinePolygon {
    /// A rectangle `width` × `depth`.
    Rectangle {
        /// Along x, mm.
        width: f64,
        /// Along y, mm.
        depth: f64,
        /// Polygon vertices (corners and side subdivisions), counter-clockwise.
        vertices: Vec<[f64; 2]>,
    },
    /// A regular N-gon inscribed in a circle.
    Circle {
        /// Circle radius, mm.
        radius: f64,
        /// Inradius of the polygon, R·cos(π/N), mm.
        inradius: f64,
        /// Sagitta actually achieved, R·(1 − cos(π/N)), mm.
        sagitta: f64,
        /// Polygon vertices, counter-clockwise, the first on the +x axis.
        vertices: Vec<[f64; 2]>,
    },
}

/// Fewest segments of a circle outline.
pub const MIN_CIRCLE_SEGMENTS: usize = 16;

impl OutlinePolygon {
    /// A rectangle whose sides are split into segments of about `spacing`.
    pub fn rectangle(width: f64, depth: f64, spacing: f64) -> Self {
        let (hx, hy) = (width / 2.0, depth / 2.0);
        let nx = ((width / spacing).round() as usize).max(1);
        let ny = ((depth / spacing).round() as usize).max(1);
        let corners = [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]];
        let counts = [nx, ny, nx, ny];
        let mut vertices = Vec::with_capacity(2 * (nx + ny));
        for side in 0..4 {
            let (p, q) = (corners[side], corners[(side + 1) % 4]);
            let n = counts[side];
            for k in 0..n {
                let t = k as f64 / n as f64;
                // Exact corners at t = 0; interior points by interpolation.
                vertices.push([p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t]);
            }
        }
        OutlinePolygon::Rectangle {
            width,
            depth,
            vertices,
        }
    }

    /// The inscribed polygon of a circle of `diameter` with sagitta at most `chord_tolerance`.
    pub fn circle(diameter: f64, chord_tolerance: f64) -> Self {
        let r = diameter / 2.0;
        let n = segments_for(r, chord_tolerance);
        let vertices = (0..n)
            .map(|k| {
                let t = 2.0 * PI * k as f64 / n as f64;
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        let c = (PI / n as f64).cos();
        OutlinePolygon::Circle {
            radius: r,
            inradius: r * c,
            sagitta: r * (1.0 - c),
            vertices,
        }
    }

    /// Vertices, counter-clockwise.
    pub fn vertices(&self) -> &[[f64; 2]] {
        match self {
            OutlinePolygon::Rectangle { vertices, .. }
            | OutlinePolygon::Circle { vertices, .. } => vertices,
        }
    }

    /// Area of the polygon (exact for the polygon, not the circle), mm².
    pub fn area(&self) -> f64 {
        match self {
            OutlinePolygon::Rectangle { width, depth, .. } => width * depth,
            OutlinePolygon::Circle {
                radius, vertices, ..
            } => {
                let n = vertices.len() as f64;
                0.5 * n * radius * radius * (2.0 * PI / n).sin()
            }
        }
    }
}

/// Segments N of a circle of radius `r` so that R·(1 − cos(π/N)) ≤ `tol`.
pub fn segments_for(r: f64, tol: f64) -> usize {
    let x = (1.0 - tol / r).clamp(-1.0, 1.0);
    let n = (PI / x.acos()).ceil();
    if n.is_finite() {
        (n as usize).max(MIN_CIRCLE_SEGMENTS)
    } else {
        MIN_CIRCLE_SEGMENTS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_sagitta_respects_tolerance() {
        for (d, tol) in [(50.0, 0.01), (2.0, 1e-4), (100.0, 0.001)] {
            let o = OutlinePolygon::circle(d, tol);
            let OutlinePolygon::Circle {
                sagitta, vertices, ..
            } = &o
            else {
                unreachable!()
            };
            assert!(*sagitta <= tol * (1.0 + 1e-12));
            // One segment fewer would break the tolerance (N is the least that works).
            let n = vertices.len();
            if n > MIN_CIRCLE_SEGMENTS {
                let r = d / 2.0;
                assert!(r * (1.0 - (PI / (n - 1) as f64).cos()) > tol);
            }
            // Shoelace area equals the closed form.
            let v = o.vertices();
            let a: f64 = (0..n)
                .map(|k| v[k][0] * v[(k + 1) % n][1] - v[(k + 1) % n][0] * v[k][1])
                .sum::<f64>()
                / 2.0;
            assert!((a - o.area()).abs() < 1e-9 * a);
        }
    }

    #[test]
    fn rectangle_keeps_corners_and_area() {
        let o = OutlinePolygon::rectangle(10.0, 4.0, 1.6);
        let v = o.vertices();
        assert_eq!(v[0], [-5.0, -2.0]);
        assert!(v.contains(&[5.0, -2.0]) && v.contains(&[5.0, 2.0]) && v.contains(&[-5.0, 2.0]));
        assert_eq!(v.len(), 2 * (6 + 3));
        assert_eq!(o.area(), 40.0);
    }
}
