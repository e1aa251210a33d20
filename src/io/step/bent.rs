//! The exact B-rep of a **bent** plate: the flat prism of [`super::prism`] carried through
//! the bend map of [`crate::geometry::bend`].
//!
//! # The surfaces
//!
//! The bend map is θ = x/r, (x, y, z) ↦ ((r + z)·sin θ, y, (r + z)·cos θ − r): the axis is
//! the line x = 0, z = −r parallel to y, and arc length is kept on the LC side (z = 0). So,
//! exactly:
//!
//! * the LC side z = 0 is the `CYLINDRICAL_SURFACE` of radius |r| about that axis and the scene
//!   side z = H the one of radius |r + H| (convex r > 0: r + H; concave r < 0: |r| − H);
//! * a flat plane x = c (walls and rim sides along y) is the **radial plane** through the
//!   axis at θ = c/r; a flat plane y = c (walls and rim sides along x) stays the plane
//!   y = c, perpendicular to the axis;
//! * an edge along y on either side is a `LINE` parallel to the axis, an edge along x a
//!   `CIRCLE` arc about the axis (in the plane y = const), and a vertical edge a `LINE` along
//!   the radius.
//!
//! That is every face and edge of a **square lattice in a rectangle outline**, which is what
//! this writer covers. Anything else is not exact in these entities, and is left to the
//! faceted writer ([`super::faceted`]):
//!
//! * a wall along a direction (cos φ, sin φ) with sin φ·cos φ ≠ 0 — four of a hexagon's six
//!   walls (φ = 30°, 150°) — maps to a piece of a **right helicoid** (radial lines at angle
//!   θ = x/r and height y = y₀ + x·tan φ: the height is linear in the angle), and its edges on
//!   the two cylinders are **helices**. Neither is a plane or a cylinder, and neither is
//!   rational, so no `B_SPLINE_*` with rational weights represents it exactly either;
//! * a circle outline's side wall maps to a ruled surface of radial segments over the curve
//!   (r·sin(R cos φ / r), R sin φ, r·cos(R cos φ / r) − r), again not rational.
//!
//! [`exact_bend`] tells the two apart; the build asks [`super::has_exact_brep`] which writer
//! a plate needs.
//!
//! # Volume
//!
//! The writer's volume check uses the divergence theorem about a point o on the axis: radial
//! planes contain o and contribute nothing; a plane y = c with normal ±y contributes
//! ±c·(its area) and its area is its flat area times 1 + H/(2r) (the area element of the map
//! is (r + z)/r); a cylinder contributes (±distance to the axis)·(area): the scene side
//! A·(r + H)²/r and the LC side −A·r, for the flat net area A of the face, whatever the
//! sign of r. Summed, the faces enclose V_flat·(1 + H/(2r)) — the same factor
//! [`crate::geometry::bend`] states for the bent mesh, which is the chord approximation of
//! this solid.

use rustc_hash::FxHashMap as HashMap;
use std::io::Write;

use super::StepError;
use super::cells::geometry;
use super::part21::{Part21Writer, Real};
use crate::geometry::Plate;
use crate::geometry::bend::Bend;
use crate::model::{Lattice, Outline};

/// Relative size of the cross component under which an in-plane direction counts as along
/// x or along y (rim crossings are interpolated, so their coordinates carry rounding).
const AXIS_ALIGNED: f64 = 1e-9;

/// The bend of `plate` when its exact B-rep can be written (a bent square lattice in a
/// rectangle outline; module docs), else `None` (flat, or not exact in STEP's elementary
/// surfaces).
pub fn exact_bend(plate: &Plate) -> Option<&Bend> {
    let s = plate.spec();
    let square = matches!(s.lattice, Lattice::Square);
    let rectangle = matches!(s.outline, Outline::Rectangle { .. });
    plate.bend().filter(|_| square && rectangle)
}

/// Which way an in-plane direction runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Along {
    /// Along ±x (sign of the x component).
    X(f64),
    /// Along ±y (sign of the y component).
    Y(f64),
}

/// Classifies the unit in-plane direction `d`; an oblique one is an error (a helix).
pub(super) fn along(d: [f64; 2]) -> Result<Along, StepError> {
    if d[1].abs() <= AXIS_ALIGNED {
        Ok(Along::X(d[0].signum()))
    } else if d[0].abs() <= AXIS_ALIGNED {
        Ok(Along::Y(d[1].signum()))
    } else {
        Err(geometry(format!(
            "direction {d:?} is neither along x nor along y: bent, it would be a helix, which \
             the exact bent writer does not write (a bug: such plates get the faceted writer)"
        )))
    }
}

/// Entities and formulas of the bent solid.
pub(super) struct Bent<'b> {
    map: &'b Bend,
    r: f64,
    h: f64,
    /// `DIRECTION`s sign(r)·y and sign(r)·z: the axis and the reference direction of every
    /// circle and cylinder, so that the curve parameter grows with flat x.
    axis_dir: u64,
    ref_dir: u64,
    /// Circle centres' placements by y (bits).
    centres: HashMap<u64, u64>,
    /// `CIRCLE`s by (y bits, scene side).
    circles: HashMap<(u64, bool), u64>,
    /// Radial `VECTOR`s by flat x (bits).
    radial: HashMap<u64, u64>,
    /// `CYLINDRICAL_SURFACE` of the LC side (radius |r|).
    pub(super) lc: u64,
    /// `CYLINDRICAL_SURFACE` of the scene side (radius |r + H|).
    pub(super) scene: u64,
}

impl<'b> Bent<'b> {
    pub(super) fn new<W: Write>(
        p: &mut Part21Writer<W>,
        map: &'b Bend,
        h: f64,
    ) -> Result<Bent<'b>, StepError> {
        let r = map.radius;
        if !(r.is_finite() && r != 0.0 && (r > 0.0 || -r > h)) {
            return Err(geometry(format!(
                "bend radius {r} mm with H = {h} mm has no exact solid"
            )));
        }
        let s = r.signum();
        let axis_dir = p.direction([0.0, s, 0.0])?;
        let ref_dir = p.direction([0.0, 0.0, s])?;
        let on_axis = p.point([0.0, 0.0, -r])?;
        let axis = p.entity(format_args!(
            "AXIS2_PLACEMENT_3D('',#{on_axis},#{axis_dir},#{ref_dir})"
        ))?;
        let lc = p.entity(format_args!(
            "CYLINDRICAL_SURFACE('',#{axis},{})",
            Real(r.abs())
        ))?;
        let scene = p.entity(format_args!(
            "CYLINDRICAL_SURFACE('',#{axis},{})",
            Real((r + h).abs())
        ))?;
        Ok(Bent {
            map,
            r,
            h,
            axis_dir,
            ref_dir,
            centres: HashMap::default(),
            circles: HashMap::default(),
            radial: HashMap::default(),
            lc,
            scene,
        })
    }

    /// The bent position of flat point `at` at height `z` (the mesh's own map, so STEP vertices
    /// are the bent mesh's vertices).
    pub(super) fn point(&self, at: [f64; 2], z: f64) -> [f64; 3] {
        self.map.map([at[0], at[1], z])
    }

    /// Whether the scene side's face normal agrees with its cylinder's (outward from the axis):
    /// true when convex. The LC side is the opposite.
    pub(super) fn scene_sense(&self) -> bool {
        self.r > 0.0
    }

    /// The `CIRCLE` about the axis in the plane y = `y`, on the scene side or the LC side.
    pub(super) fn circle<W: Write>(
        &mut self,
        p: &mut Part21Writer<W>,
        y: f64,
        scene: bool,
    ) -> Result<u64, StepError> {
        if let Some(&id) = self.circles.get(&(y.to_bits(), scene)) {
            return Ok(id);
        }
        let centre = match self.centres.get(&y.to_bits()) {
            Some(&c) => c,
            None => {
                let pt = p.point([0.0, y, -self.r])?;
                let c = p.entity(format_args!(
                    "AXIS2_PLACEMENT_3D('',#{pt},#{},#{})",
                    self.axis_dir, self.ref_dir
                ))?;
                self.centres.insert(y.to_bits(), c);
                c
            }
        };
        let rho = if scene { self.r + self.h } else { self.r };
        let id = p.entity(format_args!("CIRCLE('',#{centre},{})", Real(rho.abs())))?;
        self.circles.insert((y.to_bits(), scene), id);
        Ok(id)
    }

    /// The unit `VECTOR` along the radius at flat x, from the LC side to the scene side.
    pub(super) fn radial<W: Write>(
        &mut self,
        p: &mut Part21Writer<W>,
        x: f64,
    ) -> Result<u64, StepError> {
        if let Some(&id) = self.radial.get(&x.to_bits()) {
            return Ok(id);
        }
        let (s, c) = (x / self.r).sin_cos();
        let d = p.direction([s, 0.0, c])?;
        let v = p.entity(format_args!("VECTOR('',#{d},1.)"))?;
        self.radial.insert(x.to_bits(), v);
        Ok(v)
    }

    /// The bent normal of a flat wall with outward normal `n` at flat x.
    pub(super) fn normal(&self, n: [f64; 2], x: f64) -> Result<[f64; 3], StepError> {
        // The wall runs perpendicular to its normal.
        Ok(match along([n[1], -n[0]])? {
            Along::X(_) => [0.0, n[1].signum(), 0.0],
            Along::Y(_) => {
                let (s, c) = (x / self.r).sin_cos();
                let sx = n[0].signum();
                [sx * c, 0.0, -sx * s]
            }
        })
    }

    /// ∫ (x − o)·n dA over the bent wall of flat outward normal `n` through flat point `a`,
    /// `len` long (o on the axis, module docs).
    pub(super) fn wall_flux(&self, n: [f64; 2], a: [f64; 2], len: f64) -> f64 {
        if n[1].abs() > n[0].abs() {
            n[1].signum() * a[1] * len * self.h * (1.0 + self.h / (2.0 * self.r))
        } else {
            0.0 // a radial plane contains o
        }
    }

    /// ∫ (x − o)·n dA over the scene-side and LC-side faces of flat net area `area`.
    pub(super) fn sides_flux(&self, area: f64) -> f64 {
        let (r, h) = (self.r, self.h);
        area * (r + h) * (r + h) / r - area * r
    }

    /// The exact volume factor 1 + H/(2r).
    pub(super) fn volume_factor(&self) -> f64 {
        1.0 + self.h / (2.0 * self.r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }

    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    /// The entities agree with the mesh's bend map, checked by finite differences of the map
    /// itself: the circle about the axis through a point, the radial direction, and the wall
    /// normals (the image of the flat normal must be normal to the bent wall and point the
    /// same way as the map's x-derivative).
    #[test]
    fn entities_follow_the_bend_map() {
        for r in [40.0, -40.0, 7.0] {
            let map = Bend::new(r, 6.0, vec![-10.0, 10.0], 0.001, 0.8).unwrap();
            let mut p = Part21Writer::new(Vec::new(), "<t>");
            let b = Bent::new(&mut p, &map, 6.0).unwrap();
            for (x, y, z) in [(3.0, 1.5, 0.0), (-7.25, -2.0, 6.0), (0.5, 0.0, 2.0)] {
                let q = b.point([x, y], z);
                // Distance to the axis (x = 0, z = −r) is |r + z|; y is kept.
                let rho = q[0].hypot(q[2] + r);
                assert!((rho - (r + z).abs()).abs() < 1e-12, "{r} {x}: {rho}");
                assert_eq!(q[1], y);
                // The circle parameterisation with axis sign(r)·y, reference sign(r)·z and
                // t = x/|r| gives the same point.
                let (s, c) = (x / r.abs()).sin_cos();
                let sg = r.signum();
                let circ = [rho * s, y, -r + rho * sg * c];
                assert!(
                    dot(sub3(circ, q), sub3(circ, q)).sqrt() < 1e-12,
                    "{circ:?} {q:?}"
                );
                // d/dz of the map is the radial direction.
                let e = 1e-6;
                let dz = sub3(b.point([x, y], z + e), b.point([x, y], z - e));
                let (s, c) = (x / r).sin_cos();
                assert!((dot(dz, [s, 0.0, c]) / (2.0 * e) - 1.0).abs() < 1e-6);
                // Flat normal +x (a wall along y): the bent normal is ⊥ to the wall's two
                // tangents (y and the radius) and along the map's x-derivative.
                let dx = sub3(b.point([x + e, y], z), b.point([x - e, y], z));
                let n = b.normal([1.0, 0.0], x).unwrap();
                assert!(dot(n, [s, 0.0, c]).abs() < 1e-12 && n[1] == 0.0);
                assert!(dot(n, dx) > 0.0, "{r}: {n:?} against {dx:?}");
                let n = b.normal([0.0, -1.0], x).unwrap();
                assert_eq!(n, [0.0, -1.0, 0.0]);
            }
            assert_eq!(b.scene_sense(), r > 0.0);
            // V_flat (1 + H/2r) from the faces of a 1 × 1 × 6 block at x ∈ [0, 1]: two radial
            // ends (no flux), two y-walls and the two cylinders.
            let walls = b.wall_flux([0.0, 1.0], [0.0, 1.0], 1.0)
                + b.wall_flux([0.0, -1.0], [0.0, 0.0], 1.0);
            let v = (walls + b.sides_flux(1.0)) / 3.0;
            assert!((v - 6.0 * b.volume_factor()).abs() < 1e-12, "{v}");
            assert!((b.volume_factor() - (1.0 + 3.0 / r)).abs() < 1e-15);
        }
        assert!(along([0.6, 0.8]).is_err());
        assert_eq!(along([-1.0, 1e-12]).unwrap(), Along::X(-1.0));
    }
}
