//! The collimator plate as a conforming, indexed triangle stream.
//!
//! # Construction (no booleans)
//!
//! * **Interior cells**: each is an annulus between its cell polygon (corners shared with its
//!   neighbours through [`CornerKey`]s) and its hole: 2·S triangles on top, 2·S on the bottom
//!   and 2·S on the hole wall (S = 4 or 6 sides), so 24 per square hole and 36 per hexagonal
//!   hole.
//! * **Rim**: the region between the outline polygon, the boundary of the union of interior
//!   cells, and the *rim holes* (placed holes whose cell is not wholly inside). It is
//!   triangulated once by a constrained Delaunay triangulation (spade) whose constraint edges
//!   are exactly those boundaries, so it conforms to the cells' corner vertices; its faces are
//!   classified by flood fill, flipping side at every constraint edge. Its size is
//!   O(perimeter), so the whole construction is O(holes).
//! * **Walls**: the outline's side wall and every hole's wall are quads split in two.
//!
//! # Vertex numbering and streaming order
//!
//! Ids are computed, not looked up: the rim block (outline, then rim holes) comes first, then
//! row by row the corner levels the row is the first to touch and the row's hole vertices.
//! Each group is top layer (z = H) then bottom layer (z = 0). [`Plate::emit`] sends vertices in
//! exactly this order and the triangles of each row right after its vertices, so sinks see
//! edges close together and memory stays bounded by one row plus the rim.
//!
//! # Files
//!
//! * this file: the spec, the [`Plate`] and its construction (size checks, placement of the
//!   holes, the bend's counting pass) and accessors;
//! * `numbering`: the corner levels and the computed vertex ids, the exact mesh header;
//! * `rim`: the constrained Delaunay triangulation of the rim and its face classification;
//! * `emit`: the streaming of the mesh, row by row (cell annuli, hole and outline walls).

mod emit;
mod numbering;
mod rim;

use super::GeometryError;
use super::bend::{Bend, BendTable};
use super::lattice::{CellLattice, CornerKey};
use super::layout::Layout;
use super::outline::OutlinePolygon;
use crate::mesh::{Aabb, MeshHeader};
use crate::model::{Collimator, Lattice, MeshSettings, Outline};

/// Everything the mesher needs: a flat plate, millimetres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateSpec {
    /// Lattice and hole shape.
    pub lattice: Lattice,
    /// Pitch w, mm.
    pub pitch: f64,
    /// Wall thickness g, mm.
    pub wall: f64,
    /// Height H, mm.
    pub height: f64,
    /// Outline.
    pub outline: Outline,
    /// Border, mm.
    pub border: f64,
    /// Chord tolerance for curved outlines, mm.
    pub chord_tolerance: f64,
    /// Signed bend radius of the LC side, mm (`None`: flat). See [`super::bend`].
    pub bend_radius: Option<f64>,
    /// Largest distance between a facet of the bent mesh and the true surface, mm.
    pub bend_tolerance: f64,
}

impl PlateSpec {
    /// The plate of a collimator, meshed with `mesh`'s tolerances.
    pub fn new(c: &Collimator, mesh: &MeshSettings) -> Self {
        PlateSpec {
            lattice: c.lattice,
            pitch: c.pitch,
            wall: c.wall,
            height: c.height,
            outline: c.outline,
            border: c.border,
            chord_tolerance: mesh.chord_tolerance,
            bend_radius: c.bend_radius,
            bend_tolerance: mesh.bend_tolerance,
        }
    }
}

/// A vertex of the plate before numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum VRef {
    Outline(usize),
    RimHole(usize, usize),
    Corner(CornerKey),
}

/// One corner level: sorted disjoint K intervals with their id offsets.
#[derive(Debug, Clone, Default)]
struct Level {
    /// `(lo, hi, offset)`: K in lo..=hi has offset `offset + K − lo` within the level.
    intervals: Vec<(i64, i64, u64)>,
    count: u64,
    /// Id of the first top-layer vertex; bottom layer starts at `base + count`.
    base: u64,
}

impl Level {
    fn offset(&self, k: i64) -> Option<u64> {
        self.intervals
            .iter()
            .find(|(lo, hi, _)| *lo <= k && k <= *hi)
            .map(|(lo, _, off)| off + (k - lo) as u64)
    }
}

/// Per row: the first level it emits, how many, and the id of its first hole vertex.
#[derive(Debug, Clone, Copy)]
struct RowIds {
    levels: (i64, i64),
    holes_base: u64,
}

/// A plate ready to stream. Construction does the placement and the rim triangulation;
/// [`Plate::emit`] can then be called any number of times, from several threads at once.
///
/// ```
/// use soller::model::{Lattice, Outline};
/// use soller::geometry::{Plate, PlateSpec};
/// use soller::mesh::Counter;
///
/// let plate = Plate::new(PlateSpec {
///     lattice: Lattice::Square,
///     pitch: 1.6,
///     wall: 0.8,
///     height: 6.0,
///     outline: Outline::Rectangle { width: 20.0, depth: 12.0 },
///     border: 1.0,
///     chord_tolerance: 0.01,
///     bend_radius: None,
///     bend_tolerance: 0.001,
/// })
/// .unwrap();
/// // floor((20 − 2 − 0.8)/1.6) + 1 = 11 columns, floor((12 − 2 − 0.8)/1.6) + 1 = 6 rows.
/// assert_eq!(plate.holes(), 66);
/// let mut count = Counter::default();
/// plate.emit(&mut count).unwrap();
/// assert_eq!(count.triangles, plate.header().triangles);
/// assert!((plate.analytic_volume() - (240.0 - 66.0 * 0.64) * 6.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct Plate {
    spec: PlateSpec,
    /// The outline polygon the mesh uses.
    pub outline: OutlinePolygon,
    /// The placed holes.
    pub layout: Layout,
    /// The chord tolerance actually used (the design's, capped at half the border).
    pub chord_tolerance: f64,
    rim_holes: Vec<(i64, i64)>,
    level_min: i64,
    levels: Vec<Level>,
    row_ids: Vec<RowIds>,
    rim_faces: Vec<[VRef; 3]>,
    header: MeshHeader,
    bend: Option<(Bend, BendTable)>,
}

/// Counts of a plate's mesh by part, for the summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct PartCounts {
    /// Holes whose cell is meshed as an annulus.
    pub interior_cells: u64,
    /// Holes surrounded by the rim triangulation.
    pub rim_holes: u64,
    /// Triangles of the rim triangulation (one face; top and bottom each have this many).
    pub rim_triangles: u64,
    /// Vertices of the outline polygon.
    pub outline_vertices: u64,
}

fn invalid(field: &str, value: f64, limit: impl Into<String>) -> GeometryError {
    GeometryError::Input {
        field: field.to_string(),
        value: format!("{value} mm"),
        limit: limit.into(),
    }
}

/// The most lattice cells the mesher lays out (10¹⁰: 2.4·10¹¹ triangles, past every mesh
/// format's limit; GDSII and GWL, which instance cells, go that far).
pub const MAX_CELLS: f64 = 1e10;
/// The most vertices of the outline polygon (a circle within its chord tolerance).
pub const MAX_OUTLINE_VERTICES: f64 = 1e7;

/// Refuses, before any allocation, a plate whose lattice or outline polygon would be too large
/// to lay out: the cell count is the outline's area over one cell's, the polygon's vertex count
/// that of [`super::outline::segments_for`] (circle) or one per pitch along the sides.
fn check_size(spec: &PlateSpec, chord_tolerance: f64) -> Result<(), GeometryError> {
    let w = spec.pitch;
    let cell_area = match spec.lattice {
        Lattice::Square => w * w,
        Lattice::Hexagonal => w * w * 3f64.sqrt() / 2.0,
    };
    let (area, polygon) = match spec.outline {
        Outline::Rectangle { width, depth } => (width * depth, 2.0 * (width + depth) / w + 4.0),
        Outline::Circle { diameter } => {
            let r = diameter / 2.0;
            let n = std::f64::consts::PI / (1.0 - (chord_tolerance / r).min(1.0)).acos();
            (std::f64::consts::PI * r * r, n)
        }
    };
    let cells = area / cell_area;
    let cells_u64 = if cells.is_finite() {
        cells as u64
    } else {
        u64::MAX
    };
    if cells.is_nan() || cells > MAX_CELLS {
        return Err(GeometryError::TooLarge {
            what: "lattice cells (outline area / cell area)",
            value: cells_u64,
            limit: MAX_CELLS as u64,
            holes: cells_u64,
        });
    }
    if polygon.is_nan() || polygon > MAX_OUTLINE_VERTICES {
        return Err(GeometryError::TooLarge {
            what: "outline polygon vertices",
            value: if polygon.is_finite() {
                polygon as u64
            } else {
                u64::MAX
            },
            limit: MAX_OUTLINE_VERTICES as u64,
            holes: cells_u64,
        });
    }
    Ok(())
}

/// The holes of a plate placed in its outline, without the mesh: what the lithography
/// formats (GDSII, GWL), which instance the lattice, and the preflight need. [`Plate::new`]
/// starts from it; building it costs one pass over the rows, not over the holes.
#[derive(Debug, Clone)]
pub struct Placement {
    /// The spec placed.
    pub spec: PlateSpec,
    /// The outline polygon.
    pub outline: OutlinePolygon,
    /// The placed holes.
    pub layout: Layout,
    /// The chord tolerance actually used (the design's, capped at half the border).
    pub chord_tolerance: f64,
}

impl Placement {
    /// Validates the spec and places the holes (no vertex numbering, no rim triangulation).
    pub fn new(spec: PlateSpec) -> Result<Placement, GeometryError> {
        let PlateSpec {
            pitch: w,
            wall: g,
            height: h,
            border: b,
            ..
        } = spec;
        for (field, v) in [
            ("collimator.pitch", w),
            ("collimator.wall", g),
            ("collimator.height", h),
            ("collimator.border", b),
            ("mesh.chord_tolerance", spec.chord_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be a positive, finite length"));
            }
        }
        if g >= w {
            return Err(invalid(
                "collimator.wall",
                g,
                format!("must be less than the pitch ({w} mm)"),
            ));
        }
        let half_min = match spec.outline {
            Outline::Rectangle { width, depth } => {
                for (f, v) in [
                    ("collimator.outline.rectangle.width", width),
                    ("collimator.outline.rectangle.depth", depth),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(invalid(f, v, "must be a positive, finite length"));
                    }
                }
                width.min(depth) / 2.0
            }
            Outline::Circle { diameter } => {
                if !(diameter.is_finite() && diameter > 0.0) {
                    return Err(invalid(
                        "collimator.outline.circle.diameter",
                        diameter,
                        "must be a positive, finite length",
                    ));
                }
                diameter / 2.0
            }
        };
        if b >= half_min {
            return Err(invalid(
                "collimator.border",
                b,
                format!("must be less than half the outline's smaller side ({half_min} mm)"),
            ));
        }
        let chord_tolerance = spec.chord_tolerance.min(b / 2.0);
        check_size(&spec, chord_tolerance)?;
        let outline = match spec.outline {
            Outline::Rectangle { width, depth } => OutlinePolygon::rectangle(width, depth, w),
            Outline::Circle { diameter } => OutlinePolygon::circle(diameter, chord_tolerance),
        };
        let lattice = CellLattice {
            kind: spec.lattice,
            pitch: w,
            hole: w - g,
            origin: [0.0, 0.0],
        };
        let layout = Layout::place(lattice, &outline, b);
        if layout.holes == 0 {
            return Err(GeometryError::NoHoleFits {
                explanation: layout.explain(b),
            });
        }
        Ok(Placement {
            spec,
            outline,
            layout,
            chord_tolerance,
        })
    }

    /// Flat volume: (outline polygon area − holes × hole area) × H, mm³ (the same as
    /// [`Plate::flat_volume`]).
    pub fn flat_volume(&self) -> f64 {
        (self.outline.area() - self.layout.holes as f64 * self.layout.lattice.hole_area())
            * self.spec.height
    }

    /// The flat plate's bounding box, mm: the outline polygon from z = 0 to z = H.
    pub fn flat_bbox(&self) -> [[f64; 3]; 2] {
        let v = self.outline.vertices();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in v {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        [[lo[0], lo[1], 0.0], [hi[0], hi[1], self.spec.height]]
    }
}

impl Plate {
    /// Places the holes and triangulates the rim.
    pub fn new(spec: PlateSpec) -> Result<Plate, GeometryError> {
        Plate::from_placement(Placement::new(spec)?)
    }

    /// Numbers the vertices and triangulates the rim of placed holes.
    pub fn from_placement(p: Placement) -> Result<Plate, GeometryError> {
        let Placement {
            spec,
            outline,
            layout,
            chord_tolerance,
        } = p;
        let mut plate = Plate {
            spec,
            outline,
            layout,
            chord_tolerance,
            rim_holes: Vec::new(),
            level_min: 0,
            levels: Vec::new(),
            row_ids: Vec::new(),
            rim_faces: Vec::new(),
            header: MeshHeader {
                vertices: 0,
                triangles: 0,
                bbox: Aabb::empty(),
            },
            bend: None,
        };
        plate.check_vertex_bound()?;
        plate.rim_holes = plate.layout.rim_holes().collect();
        plate.number_vertices()?;
        plate.triangulate_rim()?;
        plate.header = plate.compute_header()?;
        if let Some(r) = spec.bend_radius {
            plate.bend = Some(plate.prepare_bend(r)?);
        }
        Ok(plate)
    }

    /// Refuses, in closed form from the row counts (O(rows), before any per-hole work), a
    /// plate whose vertices cannot have u32 ids: every hole has 2·S vertices of its own and
    /// the outline 2 per polygon vertex, a lower bound of the exact count (which adds the
    /// shared cell corners, and for a bent plate the cut vertices).
    fn check_vertex_bound(&self) -> Result<(), GeometryError> {
        let s = self.sides() as u64;
        let bound = self
            .layout
            .holes
            .saturating_mul(2 * s)
            .saturating_add(2 * self.outline.vertices().len() as u64);
        if bound > u64::from(u32::MAX) {
            return Err(GeometryError::TooLarge {
                what: "vertex count (u32 indices), at least",
                value: bound,
                limit: u64::from(u32::MAX),
                holes: self.layout.holes,
            });
        }
        Ok(())
    }

    /// Checks the bend and runs the counting pass of [`BendSink`](super::bend::BendSink).
    fn prepare_bend(&mut self, r: f64) -> Result<(Bend, BendTable), GeometryError> {
        let h = self.spec.height;
        let tol = self.spec.bend_tolerance;
        if !(r.is_finite() && r != 0.0) {
            return Err(invalid(
                "collimator.bend_radius",
                r,
                "must be a finite, nonzero length",
            ));
        }
        if !(tol.is_finite() && tol > 0.0) {
            return Err(invalid(
                "mesh.bend_tolerance",
                tol,
                "must be a positive, finite length",
            ));
        }
        if r < 0.0 && -r <= h {
            return Err(invalid(
                "collimator.bend_radius",
                r,
                format!("a concave bend needs |r| > H = {h} mm"),
            ));
        }
        let bb = self.header.bbox;
        let width = bb.max[0] - bb.min[0];
        if width / r.abs() >= 2.0 * std::f64::consts::PI {
            return Err(invalid(
                "collimator.bend_radius",
                r,
                format!("bends the {width} mm wide plate by 360° or more"),
            ));
        }
        let bend = Bend::fit(r, h, tol, self.spec.wall, |sink| {
            self.emit_flat(sink, &mut |_| {})
        })
        .map_err(|e| GeometryError::Triangulation(format!("bend cut placement: {e}")))?;
        let table = BendTable::measure(&bend, |sink| self.emit_flat(sink, &mut |_| {}))
            .map_err(|e| GeometryError::Triangulation(format!("bend counting pass: {e}")))?;
        if let Some(hd) = table.header {
            if hd.vertices > u64::from(u32::MAX) {
                return Err(GeometryError::TooLarge {
                    what: "vertex count (u32 indices)",
                    value: hd.vertices,
                    limit: u64::from(u32::MAX),
                    holes: self.layout.holes,
                });
            }
            self.header = hd;
        }
        Ok((bend, table))
    }

    /// The placement this plate was built from (a copy: O(rows)), for the writers that
    /// instance the lattice.
    pub fn placement(&self) -> Placement {
        Placement {
            spec: self.spec,
            outline: self.outline.clone(),
            layout: self.layout.clone(),
            chord_tolerance: self.chord_tolerance,
        }
    }

    /// The bend, when the plate is bent.
    pub fn bend(&self) -> Option<&Bend> {
        self.bend.as_ref().map(|(b, _)| b)
    }

    /// Flat volume: (outline polygon area − holes × hole area) × H, mm³.
    pub fn flat_volume(&self) -> f64 {
        (self.outline.area() - self.layout.holes as f64 * self.layout.lattice.hole_area())
            * self.spec.height
    }

    /// Bound on |mesh volume − analytic volume| from the facets' chord error, mm³ (0 when
    /// flat): the sagitta times the area of the two curved faces.
    pub fn volume_error_bound(&self) -> f64 {
        match &self.bend {
            None => 0.0,
            Some((b, _)) => {
                let face = self.flat_volume() / self.spec.height;
                let top = face * ((b.radius + self.spec.height) / b.radius).abs();
                b.sagitta * (face + top)
            }
        }
    }

    /// The spec this plate was built from.
    pub fn spec(&self) -> &PlateSpec {
        &self.spec
    }

    /// Exact counts and bounding box of the mesh.
    pub fn header(&self) -> MeshHeader {
        self.header
    }

    /// Number of holes (the mesh's genus).
    pub fn holes(&self) -> u64 {
        self.layout.holes
    }

    /// Number of rows, the unit of progress reported by [`Plate::emit_with_progress`].
    pub fn rows(&self) -> usize {
        self.layout.rows.len()
    }

    /// Counts by part.
    pub fn part_counts(&self) -> PartCounts {
        PartCounts {
            interior_cells: self.layout.interior_count(),
            rim_holes: self.rim_holes.len() as u64,
            rim_triangles: self.rim_faces.len() as u64,
            outline_vertices: self.outline.vertices().len() as u64,
        }
    }

    /// Analytic volume, mm³: flat, (outline polygon area − holes × hole area) × H; bent,
    /// that times (1 + H/(2r)), the exact volume of the bent solid.
    pub fn analytic_volume(&self) -> f64 {
        match &self.bend {
            None => self.flat_volume(),
            Some((b, _)) => self.flat_volume() * (1.0 + self.spec.height / (2.0 * b.radius)),
        }
    }

    fn sides(&self) -> usize {
        self.layout.lattice.sides()
    }

    fn rim_block_len(&self) -> u64 {
        2 * self.outline.vertices().len() as u64 + 2 * (self.sides() * self.rim_holes.len()) as u64
    }
}

#[cfg(test)]
mod tests {
    //! Unit tests of the plate: closedness, genus and volume on every lattice and outline, the
    //! closed-form counts of a square plate, the one-hole plate, and the input errors.

    use super::*;
    use crate::mesh::{Counter, IndexedMesh};
    use std::collections::HashSet;

    /// A self-contained check (the real validator lives in `crate::validate`): every directed
    /// edge once, its twin once; Euler characteristic; signed volume; no zero-area triangle.
    fn check(plate: &Plate) -> (i64, f64) {
        let mut m = IndexedMesh::default();
        plate.emit(&mut m).unwrap();
        let mut c = Counter::default();
        plate.emit(&mut c).unwrap();
        let mut directed = HashSet::new();
        for t in &m.triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                assert_ne!(a, b, "repeated vertex in {t:?}");
                assert!(directed.insert((a, b)), "directed edge {a}->{b} twice");
            }
        }
        for &(a, b) in &directed {
            assert!(directed.contains(&(b, a)), "open edge {a}->{b}");
        }
        let mut used = vec![false; m.positions.len()];
        let mut vol = 0.0;
        for t in &m.triangles {
            let [p, q, r] = t.map(|i| m.positions[i as usize]);
            for &i in t {
                used[i as usize] = true;
            }
            let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let area2 = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!(area2 > 1e-12, "degenerate triangle {t:?}");
            vol += (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0])
                + p[2] * (q[0] * r[1] - q[1] * r[0]))
                / 6.0;
        }
        assert!(used.iter().all(|&u| u), "unreferenced vertex");
        let chi = m.positions.len() as i64 - (directed.len() / 2) as i64 + m.triangles.len() as i64;
        (chi, vol)
    }

    fn spec(lattice: Lattice, outline: Outline, w: f64, g: f64, b: f64) -> PlateSpec {
        PlateSpec {
            lattice,
            pitch: w,
            wall: g,
            height: 6.0,
            outline,
            border: b,
            chord_tolerance: 0.01,
            bend_radius: None,
            bend_tolerance: 0.001,
        }
    }

    #[test]
    fn plates_are_closed_with_genus_and_volume() {
        let rect = Outline::Rectangle {
            width: 20.0,
            depth: 12.0,
        };
        let disc = Outline::Circle { diameter: 17.0 };
        let tiny = Outline::Rectangle {
            width: 2.0,
            depth: 2.0,
        };
        for lattice in [Lattice::Square, Lattice::Hexagonal] {
            for (outline, b) in [(rect, 1.0), (disc, 0.7), (tiny, 0.5), (rect, 0.05)] {
                let p = Plate::new(spec(lattice, outline, 1.6, 0.8, b)).unwrap();
                let (chi, vol) = check(&p);
                assert_eq!(chi, 2 - 2 * p.holes() as i64, "{lattice:?} {outline:?}");
                let rel = (vol - p.analytic_volume()).abs() / p.analytic_volume();
                assert!(
                    rel < 1e-12,
                    "{lattice:?} {outline:?}: volume {vol} vs {}",
                    p.analytic_volume()
                );
            }
        }
    }

    #[test]
    fn square_rectangle_counts_follow_closed_form() {
        // 20 × 12 mm, border 1, w 1.6, a 0.8: nx = floor(17.2/1.6)+1 = 11, ny = floor(9.2/1.6)+1 = 6.
        let p = Plate::new(spec(
            Lattice::Square,
            Outline::Rectangle {
                width: 20.0,
                depth: 12.0,
            },
            1.6,
            0.8,
            1.0,
        ))
        .unwrap();
        assert_eq!(p.holes(), 66);
        let parts = p.part_counts();
        assert_eq!(parts.interior_cells, 66);
        // 24 triangles per interior hole, plus the rim and the outline wall.
        let rim = 2 * parts.rim_triangles + 2 * parts.outline_vertices;
        assert_eq!(p.header().triangles, 66 * 24 + rim);
    }

    #[test]
    fn one_hole_plate() {
        for lattice in [Lattice::Square, Lattice::Hexagonal] {
            let p = Plate::new(spec(
                lattice,
                Outline::Rectangle {
                    width: 3.0,
                    depth: 3.0,
                },
                1.6,
                0.8,
                1.0,
            ))
            .unwrap();
            assert_eq!(p.holes(), 1);
            let (chi, _) = check(&p);
            assert_eq!(chi, 0);
        }
    }

    #[test]
    fn no_hole_fits_is_an_input_error() {
        let e = Plate::new(spec(
            Lattice::Square,
            Outline::Rectangle {
                width: 2.5,
                depth: 2.5,
            },
            1.6,
            0.8,
            0.9,
        ))
        .unwrap_err();
        assert!(matches!(e, GeometryError::NoHoleFits { .. }) && e.is_input_error());
        let e = Plate::new(spec(
            Lattice::Square,
            Outline::Rectangle {
                width: 10.0,
                depth: 4.0,
            },
            1.6,
            0.8,
            2.0,
        ))
        .unwrap_err();
        assert!(e.to_string().contains("collimator.border"), "{e}");
    }
}
