//! Bending the flat plate about an axis parallel to y (paper, Eq. 1 and Fig. 3).
//!
//! # The map
//!
//! The LC side (z = 0) lies on a cylinder of signed radius r, the scene side on r + H, and
//! walls stay radial: a flat point (x, y, z) goes to
//!
//! ```text
//! θ = x / r,   (x, y, z) ↦ ((r + z)·sin θ, y, (r + z)·cos θ − r)
//! ```
//!
//! so x is arc length on the LC side, planes x = const become radial planes, and planes
//! y = const stay planes. The Jacobian determinant is (r + z)/r > 0 (for r < 0 this needs
//! H < |r|), so orientation is kept. The exact volume of the bent solid is
//! V_flat·(1 + H/(2r)).
//!
//! [`Bend::map`] evaluates it as x·sinc θ + z·sin θ and z·cos θ − x·(θ/2)·sinc²(θ/2), which
//! is the same map written without r + z and r·(1 − cos θ): for a huge radius (10¹² mm and
//! beyond, up to the largest f64) those lose z, or all of the sagitta, to rounding, and the
//! top and bottom of the plate would collapse into degenerate triangles. Written this way a
//! nearly flat bend is a nearly flat plate, to the last bit.
//!
//! # Subdivision without T-junctions
//!
//! Before the map, every triangle is sliced by the planes x = x_k of one global set of cuts
//! whose spacing keeps the sagitta ρ·(1 − cos(Δ/(2|r|))) of every facet within the
//! tolerance. A crossing vertex is keyed by the *original* edge and the cut, so the two
//! triangles sharing an edge create and find the same vertex; a vertex closer to a cut than
//! [`Bend::snap`] counts as lying on it (both neighbours of the cut take it, no crossing is
//! made on its edges). Pieces are convex and fanned.
//!
//! # Where the cuts go (no slivers)
//!
//! A cut that passes a distance d beside a vertex cuts the corner off every triangle at that
//! vertex: the new edges along the flat edges are ≥ d long, but the chord across the corner
//! is only d·|e₁/e₁ₓ − e₂/e₂ₓ| (e₁, e₂ the triangle's edges at the vertex), which for the
//! long thin facets of a plate (a wall face a × H, a cell's top between hole and cell edge)
//! is d times H/a or g/(2w). Uniform cuts put d anywhere above snap = 10⁻³·min(g, Δ), so
//! random plates got edges down to 3·10⁻⁴·g (29.6 nm on the 10.4 µm walls of the example in
//! issue 14), close to the 10 nm weld distance of a GLB in metres. So the cuts are not
//! uniform: they are placed from left to right, [`Bend::new`] being given every vertex
//! x-coordinate of the flat mesh.
//!
//! * Δ is the largest spacing the tolerance allows (above), Δ′ = Δ − 2·snap, so that a facet
//!   between two cuts, vertices snapped onto either cut included, spans at most Δ.
//! * Cut k + 1 lies in the window [x_k + 0.8·Δ′, x_k + Δ′] (x₀ the plate's left end), and
//!   the plate's right end lies within Δ′ of the last cut: no facet spans more than Δ, and
//!   the reported [`Bend::sagitta`] (computed from the largest gap actually made) stays
//!   within the tolerance.
//! * Its *clearance* is its distance to the nearest vertex x-coordinate farther than snap
//!   from it. In the window the cut takes the **farthest** position whose clearance is at
//!   least `want` = min(g, Δ′)/4 (g the wall, the smallest in-plane feature): either a gap
//!   between vertex columns, or exactly a vertex x-coordinate (the cut then passes *through*
//!   those vertices and makes no corner at all). Farthest keeps the number of cuts within a
//!   few per cent of the uniform count. If no position in the window reaches `want`, the
//!   cut takes the one with the largest clearance.
//!
//! So every cut keeps d ≥ min(want, achievable), recorded as [`Bend::clearance`]; with the
//! plate's shape factors above this keeps edges at or above 10⁻³·min(g, Δ′) (tests/slivers.rs
//! checks it over random plates, and the build passes 10⁻³·g to the validator's sliver
//! warning). A general remesher (e.g. an isotropic one from a geometry crate) would remove
//! slivers too, but it moves vertices, breaks the streaming order and knows nothing of the
//! flat plate's structure; choosing the planes keeps every flat vertex exactly where it was.
//!
//! # Streaming
//!
//! [`BendSink`] sits between the flat generator and any [`MeshSink`]. The flat stream comes in
//! *blocks* (vertices of a block, then its triangles); crossing vertices created by a block's
//! triangles get ids right after that block's own vertices. A first, counting pass
//! ([`BendTable::measure`]) records each block's crossing count, the exact totals and the
//! bounding box, so the second pass can number forward references and announce exact counts.
//! Memory: one entry per block plus the crossings whose second triangle has not come yet.
//! Placing the cuts needs one more flat pass before those two ([`Bend::fit`]), which keeps
//! only the distinct x-coordinates.
//!
//! # Files
//!
//! * this file: [`Bend`] (the parameters, the cut planes, the map);
//! * `cuts`: the placement of one cut in its window and the flat pass that collects the
//!   distinct vertex x-coordinates;
//! * `sink`: [`BendSink`], which slices and bends a flat stream, and its counting pass
//!   [`BendTable`].

mod cuts;
mod sink;

use crate::mesh::{MeshError, MeshSink, Point3};

use cuts::{XSink, distinct, place};
pub use sink::{BendSink, BendTable};

/// Window of the next cut, as a fraction of Δ′ back from the farthest position.
const WINDOW: f64 = 0.2;

/// Bend parameters and the cut planes.
#[derive(Debug, Clone, PartialEq)]
pub struct Bend {
    /// Signed radius of the LC side, mm.
    pub radius: f64,
    /// Plate height, mm.
    pub height: f64,
    /// Sorted cut positions x_k, mm.
    pub cuts: Vec<f64>,
    /// Largest distance between consecutive cuts, or between a cut and an end of the plate,
    /// mm (the plate's width when there are no cuts).
    pub spacing: f64,
    /// A vertex within this distance of a cut lies on it, mm.
    pub snap: f64,
    /// Smallest distance between a cut and a vertex x-coordinate not on it, mm (infinite
    /// without cuts).
    pub clearance: f64,
    /// Largest distance between a facet and the true surface, mm (≤ the tolerance).
    pub sagitta: f64,
}

impl Bend {
    /// Cuts for a flat mesh whose vertex x-coordinates are `xs` (any order, repeats allowed),
    /// so that no facet strays more than `tolerance` from the true cylinder and no cut passes
    /// close beside a vertex (module docs). `feature` is the smallest in-plane feature (the
    /// wall). A non-finite coordinate is a [`MeshError::Protocol`] error.
    pub fn new(
        radius: f64,
        height: f64,
        mut xs: Vec<f64>,
        tolerance: f64,
        feature: f64,
    ) -> Result<Bend, MeshError> {
        if let Some(x) = xs.iter().find(|x| !x.is_finite()) {
            return Err(MeshError::Protocol(format!(
                "bend: vertex x-coordinate {x} is not finite"
            )));
        }
        distinct(&mut xs);
        let (x0, x1) = match (xs.first(), xs.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => (0.0, 0.0),
        };
        let r = radius.abs();
        let rho_max = if radius > 0.0 { r + height } else { r };
        let width = x1 - x0;
        // Largest chord (arc length Δ on the LC side) with sagitta 2ρ·sin²(Δ/(4r)) ≤ tolerance;
        // written with asin, not acos(1 − tol/ρ), so that a huge ρ does not round it to 0.
        // (0.5·tol/ρ, not tol/(2ρ): 2ρ overflows for ρ near the largest f64.) The factor
        // 1 − 1e-9 keeps the computed sagitta below the tolerance despite rounding.
        let max_spacing =
            4.0 * (r * (0.5 * tolerance / rho_max).sqrt().min(1.0).asin()) * (1.0 - 1e-9);
        let sagitta_of = |span: f64| rho_max * (2.0 * (span / (4.0 * r)).sin().powi(2));
        if max_spacing.is_nan() || max_spacing <= 0.0 {
            return Err(MeshError::Protocol(format!(
                "bend: no cut spacing meets the tolerance {tolerance} mm at radius {radius} mm"
            )));
        }
        if !(max_spacing.is_finite() && max_spacing < width) {
            return Ok(Bend {
                radius,
                height,
                cuts: Vec::new(),
                spacing: width,
                snap: 0.0,
                clearance: f64::INFINITY,
                sagitta: sagitta_of(width),
            });
        }
        let snap = 1e-3 * max_spacing.min(feature);
        let reach = max_spacing - 2.0 * snap;
        let want = 0.25 * feature.min(reach);
        let mut cuts = Vec::new();
        let (mut prev, mut spacing, mut clearance) = (x0, 0.0f64, f64::INFINITY);
        while x1 - prev > reach {
            let (c, d) = place(&xs, prev + (1.0 - WINDOW) * reach, prev + reach, snap, want);
            if c.is_nan() || c <= prev {
                // Only when reach is below the spacing of f64 at x (absurd inputs).
                return Err(MeshError::Protocol(format!(
                    "bend: cut spacing {reach} mm does not advance past x = {prev} mm"
                )));
            }
            spacing = spacing.max(c - prev);
            clearance = clearance.min(d);
            cuts.push(c);
            prev = c;
        }
        spacing = spacing.max(x1 - prev);
        Ok(Bend {
            radius,
            height,
            cuts,
            spacing,
            snap,
            clearance,
            sagitta: sagitta_of(spacing + 2.0 * snap),
        })
    }

    /// [`Bend::new`] for the flat mesh `emit_flat` streams: one pass that keeps only the
    /// distinct vertex x-coordinates.
    pub fn fit(
        radius: f64,
        height: f64,
        tolerance: f64,
        feature: f64,
        emit_flat: impl FnOnce(&mut dyn MeshSink) -> Result<(), MeshError>,
    ) -> Result<Bend, MeshError> {
        let mut sink = XSink {
            xs: Vec::new(),
            compact_at: XSink::FIRST_COMPACTION,
        };
        emit_flat(&mut sink)?;
        Bend::new(radius, height, sink.xs, tolerance, feature)
    }

    /// The bend map (module docs), in a form that stays exact for a huge radius.
    #[inline]
    pub fn map(&self, p: Point3) -> Point3 {
        let (x, z) = (p[0], p[2]);
        let t = x / self.radius;
        let (s, c) = t.sin_cos();
        let h = sinc(0.5 * t);
        [x * sinc(t) + z * s, p[1], z * c - x * (0.5 * t) * h * h]
    }

    /// Bend angle of a plate `width` long, radians (signed like the radius).
    pub fn angle(&self, width: f64) -> f64 {
        width / self.radius
    }

    /// The cuts strictly inside (lo + snap, hi − snap), as an index range into `cuts`.
    fn cuts_between(&self, lo: f64, hi: f64) -> std::ops::Range<usize> {
        let a = self.cuts.partition_point(|&c| c <= lo + self.snap);
        let b = self.cuts.partition_point(|&c| c < hi - self.snap);
        a..b.max(a)
    }
}

/// sin t / t, with its series where the quotient would lose digits.
#[inline]
fn sinc(t: f64) -> f64 {
    if t.abs() < 1e-4 {
        1.0 - t * t / 6.0
    } else {
        t.sin() / t
    }
}

#[cfg(test)]
mod tests {
    //! Unit tests of the bend: the cuts keep the tolerance and clear every vertex column, a huge
    //! radius is flat, and non-finite coordinates are refused.

    use super::*;

    /// Vertex columns of a square lattice (pitch 1, wall 0.1: cell edges at k, hole edges
    /// at k ± 0.45 around centres k + 0.5) plus a few stray outline coordinates.
    fn columns() -> Vec<f64> {
        let mut xs = Vec::new();
        for k in 0..20 {
            let c = k as f64 + 0.5;
            xs.extend([c - 0.5, c - 0.45, c + 0.45, c + 0.5]);
        }
        xs.extend([3.2, 7.77, 12.0004]);
        xs
    }

    #[test]
    fn cuts_keep_the_tolerance_and_clear_every_vertex() {
        let (r, h, tol, g) = (10.0, 0.5, 1e-3, 0.1);
        let b = Bend::new(r, h, columns(), tol, g).expect("bend");
        assert!(b.cuts.len() > 20, "{}", b.cuts.len());
        assert!(b.sagitta <= tol, "{b:?}");
        // Independent: the largest gap, ends included, within the chord of the tolerance.
        let mut ends = vec![0.0];
        ends.extend(&b.cuts);
        ends.push(20.0);
        let widest = ends.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        let rho = r + h;
        assert!(rho * (1.0 - ((widest + 2.0 * b.snap) / (2.0 * r)).cos()) <= tol * (1.0 + 1e-9));
        // No cut closer than g/4 to a vertex column it does not pass through.
        let mut xs = columns();
        distinct(&mut xs);
        for &c in &b.cuts {
            for &x in &xs {
                let d = (x - c).abs();
                assert!(
                    d <= b.snap || d >= 0.25 * g * (1.0 - 1e-6),
                    "cut {c}, vertex {x}"
                );
            }
        }
        assert!(b.clearance >= 0.25 * g * (1.0 - 1e-6), "{}", b.clearance);
    }

    #[test]
    fn a_huge_radius_is_flat_and_the_map_keeps_z() {
        for r in [1e12, 1e308, -1e308, f64::MAX] {
            let b = Bend::new(r, 2.0, vec![0.0, 8.0], 1e-3, 0.3).expect("bend");
            assert!(b.cuts.is_empty(), "r = {r:e}");
            let q = b.map([4.0, 1.0, 2.0]);
            // Series of the map to first order in 1/r: x(1 + z/r), z − x²/(2r) − z·x²/(2r²).
            let (x, z) = (4.0, 2.0);
            assert!((q[0] - x * (1.0 + z / r)).abs() < 1e-14, "r = {r:e}: {q:?}");
            assert!(
                (q[2] - (z - x * x / (2.0 * r))).abs() < 1e-14,
                "r = {r:e}: {q:?}"
            );
        }
        // An ordinary radius: the map equals the textbook form.
        let b = Bend::new(-7.0, 0.5, vec![0.0, 1.0], 1.0, 0.3).expect("bend");
        let (x, z, r) = (1.3f64, 0.4, -7.0f64);
        let t = x / r;
        let q = b.map([x, 0.0, z]);
        assert!(((r + z) * t.sin() - q[0]).abs() < 1e-14);
        assert!(((r + z) * t.cos() - r - q[2]).abs() < 1e-14);
    }

    #[test]
    fn non_finite_coordinates_are_refused() {
        assert!(Bend::new(10.0, 1.0, vec![0.0, f64::NAN], 1e-3, 0.1).is_err());
    }
}
