//! Plane geometry of a flat plate's profile: small 2D vector helpers and the outline's
//! signed distance, segment clipping and parameter along the rim, which the cell complex
//! ([`super::cells`]) uses to clip every cell edge once.

use std::f64::consts::PI;

use super::prism::Boundary;

pub(super) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

pub(super) fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

pub(super) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

pub(super) fn unit(v: [f64; 2]) -> Option<[f64; 2]> {
    let l = v[0].hypot(v[1]);
    (l.is_finite() && l > 0.0).then(|| [v[0] / l, v[1] / l])
}

/// Shoelace area seen from +z (positive when counter-clockwise).
pub(super) fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let m = pts.len();
    (0..m).map(|k| cross(pts[k], pts[(k + 1) % m])).sum::<f64>() / 2.0
}

impl Boundary {
    /// Signed distance to the outline, positive inside.
    pub(super) fn inside(&self, p: [f64; 2]) -> f64 {
        match self {
            Boundary::Circle(r) => r - p[0].hypot(p[1]),
            Boundary::Polygon(v) => (0..v.len())
                .map(|k| {
                    let (a, b) = (v[k], v[(k + 1) % v.len()]);
                    cross(sub(b, a), sub(p, a)) / dist(a, b)
                })
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// The parameter interval `[t0, t1]` of `a + t (b − a)`, `t ∈ [0, 1]`, inside the outline,
    /// or `None`.
    pub(super) fn clip(&self, a: [f64; 2], b: [f64; 2], tol: f64) -> Option<(f64, f64)> {
        let d = sub(b, a);
        match self {
            Boundary::Circle(r) => {
                // |a + t d|² = r²
                let (qa, qb, qc) = (
                    d[0] * d[0] + d[1] * d[1],
                    2.0 * (a[0] * d[0] + a[1] * d[1]),
                    a[0] * a[0] + a[1] * a[1] - r * r,
                );
                let disc = qb * qb - 4.0 * qa * qc;
                if disc <= 0.0 {
                    return None;
                }
                // Penetration depth of the line into the disc: r − distance of the line.
                let line_dist = cross(d, a).abs() / qa.sqrt();
                if r - line_dist <= tol {
                    return None;
                }
                let s = disc.sqrt();
                let (t0, t1) = ((-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa));
                let (t0, t1) = (t0.max(0.0), t1.min(1.0));
                (t0 < t1).then_some((t0, t1))
            }
            Boundary::Polygon(v) => {
                let (mut t0, mut t1) = (0.0f64, 1.0f64);
                for k in 0..v.len() {
                    let (p, q) = (v[k], v[(k + 1) % v.len()]);
                    let e = sub(q, p);
                    // f(t) = cross(e, a + t d − p) ≥ 0 inside.
                    let f0 = cross(e, sub(a, p));
                    let fd = cross(e, d);
                    if fd == 0.0 {
                        if f0 < 0.0 {
                            return None;
                        }
                    } else {
                        let t = -f0 / fd;
                        if fd > 0.0 {
                            t0 = t0.max(t);
                        } else {
                            t1 = t1.min(t);
                        }
                    }
                }
                (t0 < t1).then_some((t0, t1))
            }
        }
    }

    /// Position along the outline of a point on it: the angle in [0, 2π) for a circle, side
    /// index + fraction for a polygon.
    pub(super) fn param(&self, p: [f64; 2]) -> f64 {
        match self {
            Boundary::Circle(_) => {
                let a = p[1].atan2(p[0]);
                if a < 0.0 { a + 2.0 * PI } else { a }
            }
            Boundary::Polygon(v) => {
                let n = v.len();
                let mut best = (f64::INFINITY, 0.0);
                for k in 0..n {
                    let (a, b) = (v[k], v[(k + 1) % n]);
                    let e = sub(b, a);
                    let len2 = e[0] * e[0] + e[1] * e[1];
                    let t = ((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2;
                    let t = t.clamp(0.0, 1.0);
                    let q = [a[0] + t * e[0], a[1] + t * e[1]];
                    let dd = dist(p, q);
                    if dd < best.0 {
                        best = (dd, k as f64 + t.min(1.0 - 1e-15));
                    }
                }
                best.1
            }
        }
    }
}
