//! The collimator as the PSF simulation sees it: an unbounded lattice of convex holes,
//! flat or bent about the y axis, and the exact test whether one ray passes it.
//!
//! # Design
//!
//! A [`Scene`] carries the lattice, pitch, hole, height and bend radius and nothing else (the
//! outline and border are ignored). Holes are looked up in (u, v) on the LC side: separably
//! per axis on the square lattice, by the nearest of the candidate centres on the hexagonal
//! one. A ray passes when its two end points (LC side and scene side) lie in the same hole;
//! bent hexagonal lattices test interior points too. [`Scene::wave_ray`] is the wave
//! analogue: nothing on a wall, else the tabulated T(θx)·T(θy).

use crate::model::Lattice;

use super::WaveResponse;

/// √3.
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// The collimator as the simulation sees it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Scene {
    pub(super) lattice: Lattice,
    pub(super) pitch: f64,
    pub(super) hole: f64,
    pub(super) height: f64,
    pub(super) bend: Option<f64>,
}

impl Scene {
    /// Index of the hole containing coordinate `x` on one axis of the square lattice (holes
    /// centred on multiples of the pitch), or `None` on a wall.
    pub(super) fn axis_hole(&self, x: f64) -> Option<i64> {
        let i = (x / self.pitch).round();
        ((x - i * self.pitch).abs() < self.hole / 2.0).then_some(i as i64)
    }

    /// The hole containing (u, v), or `None` on a wall.
    pub(super) fn hole_at(&self, u: f64, v: f64) -> Option<(i64, i64)> {
        match self.lattice {
            Lattice::Square => Some((self.axis_hole(u)?, self.axis_hole(v)?)),
            Lattice::Hexagonal => {
                let w = self.pitch;
                let s = w * SQRT3 / 2.0;
                let j0 = (v / s).floor() as i64;
                let mut best = (f64::INFINITY, 0i64, 0i64, 0.0, 0.0);
                for j in [j0, j0 + 1] {
                    let p = j.rem_euclid(2) as f64;
                    let i = (u / w - p / 2.0).round();
                    for di in [-1.0, 0.0, 1.0] {
                        let cx = (i + di + p / 2.0) * w;
                        let cy = j as f64 * s;
                        let d2 = (u - cx).powi(2) + (v - cy).powi(2);
                        if d2 < best.0 {
                            best = (d2, (i + di) as i64, j, u - cx, v - cy);
                        }
                    }
                }
                let (_, i, j, dx, dy) = best;
                let h = self.hole / 2.0;
                let inside = dx.abs() < h
                    && (dx / 2.0 + dy * SQRT3 / 2.0).abs() < h
                    && (dx / 2.0 - dy * SQRT3 / 2.0).abs() < h;
                inside.then_some((i, j))
            }
        }
    }

    /// The lattice period used for the cell average: (x, y), mm.
    pub(super) fn period(&self) -> (f64, f64) {
        match self.lattice {
            Lattice::Square => (self.pitch, self.pitch),
            Lattice::Hexagonal => (self.pitch, self.pitch * SQRT3),
        }
    }

    /// Position of (u, v, z) in space (flat: the identity).
    pub(super) fn map(&self, u: f64, v: f64, z: f64) -> [f64; 3] {
        match self.bend {
            None => [u, v, z],
            Some(r) => {
                let phi = u / r;
                [(r + z) * phi.sin(), v, (r + z) * phi.cos() - r]
            }
        }
    }

    /// Irradiance weight of the ray from emitter `e` to the LC point (u, v) if it passes
    /// the collimator, else `None`. `samples` interior points are tested too (bent
    /// hexagonal lattices).
    pub(super) fn ray(&self, e: [f64; 3], u: f64, v: f64, samples: usize) -> Option<f64> {
        let h0 = self.hole_at(u, v)?;
        match self.bend {
            None => {
                let d = e[2];
                let t = self.height / d;
                let (qu, qv) = (u + (e[0] - u) * t, v + (e[1] - v) * t);
                if self.hole_at(qu, qv)? != h0 {
                    return None;
                }
                for k in 1..=samples {
                    let s = t * k as f64 / (samples + 1) as f64;
                    if self.hole_at(u + (e[0] - u) * s, v + (e[1] - v) * s) != Some(h0) {
                        return None;
                    }
                }
                let r2 = (e[0] - u).powi(2) + (e[1] - v).powi(2) + d * d;
                Some(d / (r2 * r2.sqrt()))
            }
            Some(r) => {
                let p = self.map(u, v, 0.0);
                let phi = u / r;
                let n = [phi.sin(), 0.0, phi.cos()];
                let dv = [e[0] - p[0], e[1] - p[1], e[2] - p[2]];
                let len2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
                let len = len2.sqrt();
                let cos_inc = (dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2]) / len;
                if cos_inc <= 0.0 {
                    return None;
                }
                // Centre of curvature (0, ·, −r); A = P − C in the xz plane, |A| = |r|.
                let ax = p[0];
                let az = p[2] + r;
                let rs = (r + self.height).abs();
                let dd = dv[0] * dv[0] + dv[2] * dv[2];
                let ad = ax * dv[0] + az * dv[2];
                let c = r * r - rs * rs;
                let disc = ad * ad - dd * c;
                if disc < 0.0 || dd == 0.0 {
                    return None;
                }
                let t = if r > 0.0 {
                    (-ad + disc.sqrt()) / dd
                } else {
                    (-ad - disc.sqrt()) / dd
                };
                if !(t > 0.0 && t <= 1.0) {
                    return None;
                }
                let uv_at = |s: f64| {
                    let q = [p[0] + dv[0] * s, p[1] + dv[1] * s, p[2] + dv[2] * s];
                    let ang = (q[0] / r).atan2((q[2] + r) / r);
                    (r * ang, q[1])
                };
                let (qu, qv) = uv_at(t);
                if self.hole_at(qu, qv)? != h0 {
                    return None;
                }
                for k in 1..=samples {
                    let (su, sv) = uv_at(t * k as f64 / (samples + 1) as f64);
                    if self.hole_at(su, sv) != Some(h0) {
                        return None;
                    }
                }
                Some(cos_inc / len2)
            }
        }
    }

    /// Wave weight of the ray from emitter `e` to the LC point (u, v): nothing on a wall,
    /// else T(θx)·T(θy) with the angles to the local plate normal, times the irradiance
    /// factor cos θ / R²: (transmission weight, irradiance).
    pub(super) fn wave_ray(
        &self,
        e: [f64; 3],
        u: f64,
        v: f64,
        resp: &WaveResponse,
    ) -> Option<(f64, f64)> {
        self.hole_at(u, v)?;
        let p = self.map(u, v, 0.0);
        let phi = self.bend.map_or(0.0, |r| u / r);
        let (n, t) = ([phi.sin(), 0.0, phi.cos()], [phi.cos(), 0.0, -phi.sin()]);
        let dv = [e[0] - p[0], e[1] - p[1], e[2] - p[2]];
        let len2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
        let along = dv[0] * n[0] + dv[2] * n[2];
        if along <= 0.0 {
            return None;
        }
        let across = dv[0] * t[0] + dv[2] * t[2];
        let w = resp.t((across / along).atan()) * resp.t((dv[1] / along).atan());
        Some((w, w * along / (len2 * len2.sqrt())))
    }

    /// 1D visibility on the flat square lattice: does the ray from an emitter at x0 (height
    /// d) to landing point x pass along this axis?
    pub(super) fn pass_1d(&self, x: f64, x0: f64, d: f64) -> bool {
        let xt = x + (x0 - x) * self.height / d;
        match (self.axis_hole(x), self.axis_hole(xt)) {
            (Some(a), Some(b)) => a == b,
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_hole_lookup() {
        let s = Scene {
            lattice: Lattice::Hexagonal,
            pitch: 1.0,
            hole: 0.8,
            height: 1.0,
            bend: None,
        };
        assert_eq!(s.hole_at(0.0, 0.0), Some((0, 0)));
        assert_eq!(s.hole_at(0.39, 0.0), Some((0, 0)));
        assert_eq!(s.hole_at(0.41, 0.0), None); // past the flat
        assert_eq!(s.hole_at(1.0, 0.0), Some((1, 0)));
        // Row 1 is shifted by half a pitch.
        assert_eq!(s.hole_at(0.5, SQRT3 / 2.0), Some((0, 1)));
        assert_eq!(s.hole_at(0.0, SQRT3 / 2.0), None);
    }

    #[test]
    fn bent_map_is_flat_at_apex() {
        let s = Scene {
            lattice: Lattice::Square,
            pitch: 1.0,
            hole: 0.5,
            height: 1.0,
            bend: Some(-100.0),
        };
        let p = s.map(0.0, 0.0, 3.0);
        assert!((p[2] - 3.0).abs() < 1e-12 && p[0].abs() < 1e-12);
        // Concave: the LC rises away from the apex.
        assert!(s.map(10.0, 0.0, 0.0)[2] > 0.0);
    }
}
