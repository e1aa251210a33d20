//! The field-dependent PSF of a bent plate: the exact overlap of each tilted hole's entry
//! aperture with its exit aperture projected along the ray.
//!
//! # Model
//!
//! The plate is bent about the y axis (module doc of [`crate::psf`]): the film (LC side) lies
//! on the cylinder of signed radius r, the scene side at r + H, the walls are radial and the
//! lattice is laid out in arc length u along x and v = y on the film. The hole at arc u is
//! tilted by φ = u/r from the z axis. The scene is the flat plane z = d, parallel to the
//! film's tangent plane at the apex (the camera's scene); an emitter sits at (X, Y, d).
//!
//! In the film's coordinates (u = r × the polar angle about the bend axis, and y) the radial
//! walls and the planes y = const make every hole the same convex polygon A (the lattice's
//! hole of width a) at every radius between r and r + H. Averaged over the lattice phase (the
//! hole lattice slid under a fixed film point P), the ray from P to the emitter passes when P
//! lies in the hole's entry aperture and the ray's crossing Q of the scene side (radius r + H)
//! lies in the same hole's exit aperture. Carried back along the ray onto the film, the exit
//! aperture is A shifted by s = (r·(∠Q − ∠P), y_Q − y_P), so
//!
//! ```text
//! V(P) = |A ∩ (A − s)| / A_cell,   irradiance = V · cos θ / R²
//! ```
//!
//! with θ the angle of incidence to the local normal and R the distance. Q is the exact
//! intersection of the ray with the cylinder r + H; the overlap is
//! [`ConvexPolygon::overlap_shifted`], exact polygon clipping; nothing is sampled. For
//! r → ∞, s → H·(tan θx, tan θy) and V is the flat exact PSF ([`super::exact`]).
//!
//! **Exact for the square lattice** (its walls are radial planes and planes y = const, so
//! testing the ray's two ends is exact). **Approximation for the hexagonal lattice**: its
//! slanted walls are slightly twisted surfaces when bent, and the hole is taken as the region
//! between its two end polygons.
//!
//! # Why the support differs from Eq. 3
//!
//! Eq. 3's b = 2·tan(α/2)·d assumes every hole under the PSF is parallel to the line to the
//! emitter. On a bent plate the hole at arc u is tilted by u/r: on a convex plate away from
//! the emitter, so the ray's angle to the local hole axis grows faster with u than on a flat
//! plate and the support along the bend ends sooner (concave: the holes tilt towards the
//! emitter and the support is wider). The support ends where the ray's angular travel between
//! the film and the scene side reaches the hole's angular width a/r: with p the distance from
//! the bend axis to the ray's line, acos(p/r) − acos(p/(r + H)) = a/r, and the end sits at the
//! polar angle acos(p/r) − acos(p/L) from the emitter's direction (L its distance from the
//! axis). As r → ∞ that tends to b/2. That difference is geometry, not sampling error.

use serde::Serialize;

use super::exact::{ConvexPolygon, cell_area, hole_polygon};
use crate::model::{Collimator, Lattice};

/// The entry and exit apertures of a bent plate's hole and the lattice cell.
#[derive(Debug, Clone, PartialEq)]
pub struct BentApertures {
    aperture: ConvexPolygon,
    height: f64,
    radius: f64,
    cell: f64,
}

impl BentApertures {
    /// The apertures of a plate of `lattice`, `pitch`, hole width `hole`, height `height`
    /// bent to the signed radius `radius` (positive convex); `None` when the hole is not
    /// positive or the exit side would pass the axis (|r| ≤ H on a concave plate).
    pub fn new(lattice: Lattice, pitch: f64, hole: f64, height: f64, radius: f64) -> Option<Self> {
        if !(radius.is_finite() && radius != 0.0 && height > 0.0 && pitch > 0.0) {
            return None;
        }
        if radius < 0.0 && radius + height >= 0.0 {
            return None;
        }
        Some(BentApertures {
            aperture: hole_polygon(lattice, hole)?,
            height,
            radius,
            cell: cell_area(lattice, pitch),
        })
    }

    /// The apertures of the bent collimator `c`; `None` when it is flat or degenerate.
    pub fn of(c: &Collimator) -> Option<Self> {
        BentApertures::new(c.lattice, c.pitch, c.hole_width(), c.height, c.bend_radius?)
    }

    /// The aperture in the film's coordinates (arc length along the bend, y across): the
    /// entry, and the exit's image carried back along the radial walls, mm.
    pub fn aperture(&self) -> &ConvexPolygon {
        &self.aperture
    }

    /// The film point at arc `u`, `v`: its position and normal.
    fn frame(&self, u: f64, v: f64) -> ([f64; 3], [f64; 3]) {
        let r = self.radius;
        let (s, c) = (u / r).sin_cos();
        ([r * s, v, r * c - r], [s, 0.0, c])
    }

    /// Cell-averaged visibility and irradiance (W/mm² for a 1 W/sr isotropic emitter) at the
    /// film point (u, v) for the emitter at `e` (x, y, z; the apex at the origin).
    pub fn at(&self, e: [f64; 3], u: f64, v: f64) -> (f64, f64) {
        let (p, n) = self.frame(u, v);
        let dv = [e[0] - p[0], e[1] - p[1], e[2] - p[2]];
        let along = dv[0] * n[0] + dv[2] * n[2];
        if along <= 0.0 {
            return (0.0, 0.0);
        }
        let Some(s) = self.exit_shift(p, dv) else {
            return (0.0, 0.0);
        };
        // P in the hole and P + s in the same hole's exit: |A ∩ (A − s)|.
        let vis = self.aperture.overlap_shifted([-s[0], -s[1]]) / self.cell;
        let len2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
        (vis, vis * along / (len2 * len2.sqrt()))
    }

    /// Where the ray from the film point `p` along `dv` (reaching the emitter at `dv`'s
    /// end) crosses the scene side, r + H from the axis, relative to `p` in the film's
    /// coordinates: (r·Δangle, Δy); `None` when it misses the scene side before the emitter.
    fn exit_shift(&self, p: [f64; 3], dv: [f64; 3]) -> Option<[f64; 2]> {
        let (r, h) = (self.radius, self.height);
        // P − C with the centre of curvature C = (0, ·, −r), |P − C| = |r|.
        let (ax, az) = (p[0], p[2] + r);
        let dd = dv[0] * dv[0] + dv[2] * dv[2];
        let ad = ax * dv[0] + az * dv[2];
        // |A + t·D|² = (r + H)²: dd·t² + 2·ad·t + c = 0, c = r² − (r + H)².
        let c = -h * (2.0 * r + h);
        let disc = ad * ad - dd * c;
        if disc < 0.0 || dd == 0.0 {
            return None;
        }
        // The crossing nearest P on the way to the emitter, in the cancellation-free form.
        let t = if r > 0.0 {
            -c / (ad + disc.sqrt())
        } else {
            c / (-ad + disc.sqrt())
        };
        if !(t > 0.0 && t <= 1.0) {
            return None;
        }
        let (qx, qz) = (ax + t * dv[0], az + t * dv[2]);
        // Angle of Q from the axis relative to P's, both on the film's sense of u.
        let dphi = (az * qx - ax * qz).atan2(ax * qx + az * qz);
        Some([r * dphi, t * dv[1]])
    }

    /// Arc position of the hole whose axis points at an emitter at lateral `x`, height `d`:
    /// r·atan(x / (d + r)) (the axis passes through the centre of curvature).
    pub fn centre(&self, x: f64, d: f64) -> f64 {
        self.radius * (x / (d + self.radius)).atan()
    }

    /// The signed bend radius, mm.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Tilt of the hole at arc `u` from the z axis, degrees.
    pub fn tilt_deg(&self, u: f64) -> f64 {
        (u / self.radius).to_degrees()
    }

    /// The lit interval of `f` along a line from `c` (where it is lit), to 1e-9 relative:
    /// marched out in steps of `step`, then bisected.
    fn lit_interval(f: impl Fn(f64) -> f64, c: f64, step: f64) -> (f64, f64) {
        let end = |dir: f64| {
            let mut lit = c;
            let mut dark = c;
            for k in 1..=100_000 {
                let x = c + dir * step * k as f64;
                if f(x) > 0.0 {
                    lit = x;
                } else {
                    dark = x;
                    break;
                }
            }
            if dark == c {
                return lit;
            }
            for _ in 0..80 {
                let m = 0.5 * (lit + dark);
                if f(m) > 0.0 {
                    lit = m;
                } else {
                    dark = m;
                }
                if (dark - lit).abs() <= 1e-12 * (1.0 + c.abs() + step) {
                    break;
                }
            }
            0.5 * (lit + dark)
        };
        (end(-1.0), end(1.0))
    }

    /// The figures of the PSF of an emitter at lateral `x` (y = 0) on the scene plane at
    /// distance `d`.
    pub fn point(&self, x: f64, d: f64) -> FieldPoint {
        let e = [x, 0.0, d];
        let u0 = self.centre(x, d);
        let step = d * self.aperture.width_x() / self.height / 16.0;
        let (u_lo, u_hi) = Self::lit_interval(|u| self.at(e, u, 0.0).0, u0, step);
        let (v_lo, v_hi) = Self::lit_interval(|v| self.at(e, u0, v).0, 0.0, step);
        FieldPoint {
            field_x_mm: x,
            centre_u_mm: u0,
            hole_tilt_deg: self.tilt_deg(u0),
            support_u_from_mm: u_lo,
            support_u_to_mm: u_hi,
            support_u_mm: u_hi - u_lo,
            support_v_mm: v_hi - v_lo,
        }
    }

    /// The PSF image of an emitter at lateral `x` on the scene plane at distance `d`:
    /// `pixels` per side over `window` (mm, arc length), centred on the lit interval along u
    /// and on v = 0.
    pub fn image(&self, x: f64, d: f64, pixels: usize, window: f64) -> FieldImage {
        use rayon::prelude::*;
        let fp = self.point(x, d);
        let cu = 0.5 * (fp.support_u_from_mm + fp.support_u_to_mm);
        let n = pixels;
        let pixel = window / n as f64;
        let coord = |i: usize| (i as f64 + 0.5) * pixel - window / 2.0;
        let e = [x, 0.0, d];
        let rows: Vec<Vec<(f64, f64)>> = (0..n)
            .into_par_iter()
            .map(|j| {
                let v = -coord(j);
                (0..n).map(|i| self.at(e, cu + coord(i), v)).collect()
            })
            .collect();
        let (visibility, irradiance): (Vec<f64>, Vec<f64>) = rows.into_iter().flatten().unzip();
        FieldImage {
            n,
            pixel_mm: pixel,
            window_mm: window,
            centre_u_mm: cu,
            point: fp,
            irradiance,
            visibility,
        }
    }
}

/// The PSF figures of one emitter position across the field.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldPoint {
    /// The emitter's lateral position on the scene plane, mm.
    pub field_x_mm: f64,
    /// Arc position on the film of the hole whose axis points at the emitter, mm.
    pub centre_u_mm: f64,
    /// That hole's tilt from the z axis, degrees.
    pub hole_tilt_deg: f64,
    /// Where the support along the bend starts (arc length on the film), mm.
    pub support_u_from_mm: f64,
    /// Where it ends, mm.
    pub support_u_to_mm: f64,
    /// The blur diameter along the bend: the support's full width in arc length, mm.
    pub support_u_mm: f64,
    /// The blur diameter across the bend (along y, through the centre hole), mm.
    pub support_v_mm: f64,
}

/// The PSF image of one emitter position (row 0 at +v), on a window centred on its support.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldImage {
    /// Pixels per side.
    pub n: usize,
    /// Pixel size, mm.
    pub pixel_mm: f64,
    /// Image width, mm.
    pub window_mm: f64,
    /// Arc position of the image centre on the film, mm.
    pub centre_u_mm: f64,
    /// The figures of this emitter position.
    pub point: FieldPoint,
    /// Irradiance, W/mm² for a 1 W/sr isotropic emitter, row-major.
    pub irradiance: Vec<f64>,
    /// Cell-averaged visibility, same layout.
    pub visibility: Vec<f64>,
}

/// The field-dependent PSF of a bent plate at one distance, as `psf.json`'s `field` carries
/// it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldPsf {
    /// How it is computed.
    pub method: String,
    /// Where the emitters sit.
    pub scene: String,
    /// Emitter distance (height of the scene plane above the apex), mm.
    pub distance_mm: f64,
    /// Signed bend radius (positive convex), mm.
    pub bend_radius_mm: f64,
    /// The field's edge: half the plate's width along the bend, mm.
    pub field_edge_mm: f64,
    /// Eq. 3: b = 2·tan(α/2)·d, mm.
    pub eq3_blur_diameter_mm: f64,
    /// The emitter above the apex.
    pub apex: FieldPoint,
    /// The emitter above the field's edge.
    pub edge: FieldPoint,
    /// The blur diameter across the film: emitters from the apex to the edge (the plate is
    /// symmetric about the apex, and uniform along y).
    pub map: Vec<FieldPoint>,
    /// Why the support differs from Eq. 3's b.
    pub why_not_eq3: String,
    /// The model's approximations.
    pub approximation: String,
}

/// Emitter positions of the blur map, apex to edge.
pub const MAP_POINTS: usize = 11;

/// The field-dependent PSF of the bent collimator `c` at distance `d` (`None` when `c` is
/// flat, or `d` puts the emitter at a concave plate's centre of curvature).
pub fn field_psf(c: &Collimator, d: f64) -> Option<FieldPsf> {
    let bent = BentApertures::of(c)?;
    let r = bent.radius;
    // An emitter at the centre of curvature of a concave plate sees every hole edge-on.
    if !(d.is_finite() && (d + r).abs() > 1e-9) {
        return None;
    }
    let edge = c.outline.bend_width() / 2.0;
    let b = crate::optics::blur_diameter(c.alpha_deg.to_radians(), d);
    let map: Vec<FieldPoint> = (0..MAP_POINTS)
        .map(|k| bent.point(edge * k as f64 / (MAP_POINTS - 1) as f64, d))
        .collect();
    let apex = map[0].clone();
    let last = map[MAP_POINTS - 1].clone();
    let fmt = crate::units::format_length;
    let why = format!(
        "Eq. 3's b = {} assumes every hole under the PSF is parallel to the line to the emitter; on this plate bent to r = {} the hole at arc u tilts by u/r ({}), so the angle between the emitter's direction and each hole's own axis {} faster than on a flat plate and the support along the bend ends where it reaches the hole's acceptance: {} at the apex, {} at the field's edge (x = {}, hole tilt {:.2}°). Across the bend (y) nothing is tilted: {} at the apex. This is geometry, not sampling error.",
        fmt(b),
        fmt(r),
        if r > 0.0 {
            "convex: away from the emitter"
        } else {
            "concave: towards the emitter"
        },
        if r > 0.0 { "grows" } else { "shrinks" },
        fmt(apex.support_u_mm),
        fmt(last.support_u_mm),
        fmt(edge),
        last.hole_tilt_deg,
        fmt(apex.support_v_mm),
    );
    Some(FieldPsf {
        method: "exact: each tilted hole's entry aperture intersected with its exit aperture projected along the ray, by convex polygon clipping, over the cell area; no sampling".into(),
        scene: "a point emitter on the flat plane z = d, parallel to the film's tangent plane at the apex; film positions are arc lengths".into(),
        distance_mm: d,
        bend_radius_mm: r,
        field_edge_mm: edge,
        eq3_blur_diameter_mm: b,
        apex,
        edge: last,
        map,
        why_not_eq3: why,
        approximation: match c.lattice {
            Lattice::Square => "none for the square lattice beyond the unbounded lattice (its bent walls are radial planes and planes y = const, so the two-end test is exact)".into(),
            Lattice::Hexagonal => "a bent hexagonal hole is taken as the region between its two end polygons (its slanted walls twist slightly when bent); the lattice is unbounded".into(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_radius_is_the_flat_autocorrelation() {
        let (a, w, h, d) = (0.8, 1.6, 6.0, 30.0);
        let bent = BentApertures::new(Lattice::Square, w, a, h, 1e9).unwrap();
        for (x, y) in [(0.0, 0.0), (1.3, -0.7), (3.9, 2.0)] {
            let (v, _) = bent.at([0.0, 0.0, d], x, y);
            let want = (a - x.abs() * h / d).max(0.0) * (a - y.abs() * h / d).max(0.0) / (w * w);
            assert!((v - want).abs() < 1e-6, "{x},{y}: {v} vs {want}");
        }
    }
}
