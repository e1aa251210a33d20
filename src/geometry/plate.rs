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

use std::collections::{BTreeMap, HashMap};

use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::GeometryError;
use super::bend::{Bend, BendSink, BendTable};
use super::lattice::{CellLattice, CornerKey};
use super::layout::{Layout, Row};
use super::outline::OutlinePolygon;
use crate::mesh::{Aabb, MeshError, MeshHeader, MeshSink, Point3, VertexId};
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
    if cells.is_nan() || cells > MAX_CELLS {
        return Err(GeometryError::TooLarge {
            what: "lattice cells (outline area / cell area)",
            value: if cells.is_finite() {
                cells as u64
            } else {
                u64::MAX
            },
            limit: MAX_CELLS as u64,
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
        });
    }
    Ok(())
}

impl Plate {
    /// Places the holes and triangulates the rim.
    pub fn new(spec: PlateSpec) -> Result<Plate, GeometryError> {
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
        plate.rim_holes = plate.layout.rim_holes().collect();
        plate.number_vertices()?;
        plate.triangulate_rim()?;
        plate.header = plate.compute_header()?;
        if let Some(r) = spec.bend_radius {
            plate.bend = Some(plate.prepare_bend(r)?);
        }
        Ok(plate)
    }

    /// Checks the bend and runs the counting pass of [`BendSink`].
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
                });
            }
            self.header = hd;
        }
        Ok((bend, table))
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

    /// Builds the corner levels and assigns every id range.
    fn number_vertices(&mut self) -> Result<(), GeometryError> {
        let lat = self.layout.lattice;
        let s = self.sides();
        let mut spans: BTreeMap<i64, Vec<(i64, i64)>> = BTreeMap::new();
        for row in &self.layout.rows {
            let Some((c0, c1)) = row.interior else {
                continue;
            };
            for k in 0..s {
                let (l, k0) = lat.corner_key(c0, row.j, k);
                let (_, k1) = lat.corner_key(c1, row.j, k);
                spans.entry(l).or_default().push((k0, k1));
            }
        }
        let (Some(&lmin), Some(&lmax)) = (spans.keys().next(), spans.keys().next_back()) else {
            // No interior cell: everything is rim.
            self.row_ids = Vec::new();
            return Ok(());
        };
        self.level_min = lmin;
        self.levels = vec![Level::default(); (lmax - lmin + 1) as usize];
        for (l, mut iv) in spans {
            iv.sort_unstable();
            let level = &mut self.levels[(l - lmin) as usize];
            for (lo, hi) in iv {
                match level.intervals.last_mut() {
                    Some(last) if lo <= last.1 + 1 => last.1 = last.1.max(hi),
                    _ => level.intervals.push((lo, hi, 0)),
                }
            }
            let mut off = 0;
            for iv in &mut level.intervals {
                iv.2 = off;
                off += (iv.1 - iv.0 + 1) as u64;
            }
            level.count = off;
        }
        let mut next_id = self.rim_block_len();
        let mut next_level = lmin;
        let mut row_ids = Vec::with_capacity(self.layout.rows.len());
        for row in &self.layout.rows {
            let first = next_level;
            if row.interior.is_some() {
                let top = *lat.levels_of_row(row.j).end();
                while next_level <= top {
                    let level = &mut self.levels[(next_level - lmin) as usize];
                    level.base = next_id;
                    next_id += 2 * level.count;
                    next_level += 1;
                }
            }
            row_ids.push(RowIds {
                levels: (first, next_level - 1),
                holes_base: next_id,
            });
            next_id += 2 * s as u64 * row.interior_count();
        }
        self.row_ids = row_ids;
        if next_id > u64::from(u32::MAX) {
            return Err(GeometryError::TooLarge {
                what: "vertex count (u32 indices)",
                value: next_id,
                limit: u64::from(u32::MAX),
            });
        }
        Ok(())
    }

    fn level(&self, l: i64) -> Option<&Level> {
        self.levels.get(usize::try_from(l - self.level_min).ok()?)
    }

    /// Id of a vertex reference on the top (`bottom = false`) or bottom layer; a corner
    /// outside the numbered levels is [`MeshError::UnknownCorner`] (never vertex 0).
    fn id(&self, v: VRef, bottom: bool) -> Result<u32, MeshError> {
        let s = self.sides() as u64;
        let n_o = self.outline.vertices().len() as u64;
        let id = match v {
            VRef::Outline(k) => k as u64 + if bottom { n_o } else { 0 },
            VRef::RimHole(r, k) => {
                2 * n_o + r as u64 * 2 * s + k as u64 + if bottom { s } else { 0 }
            }
            VRef::Corner(key) => {
                let unknown = || MeshError::UnknownCorner {
                    level: key.0,
                    index: key.1,
                };
                let level = self.level(key.0).ok_or_else(unknown)?;
                let off = level.offset(key.1).ok_or_else(unknown)?;
                level.base + off + if bottom { level.count } else { 0 }
            }
        };
        Ok(VertexId::new(id)?.get())
    }

    /// Ids of three vertex references on one layer.
    fn ids3(&self, f: [VRef; 3], bottom: bool) -> Result<[u32; 3], MeshError> {
        Ok([
            self.id(f[0], bottom)?,
            self.id(f[1], bottom)?,
            self.id(f[2], bottom)?,
        ])
    }

    /// Position of a vertex reference in the plane.
    fn pos2(&self, v: VRef) -> [f64; 2] {
        let lat = &self.layout.lattice;
        match v {
            VRef::Outline(k) => self.outline.vertices()[k],
            VRef::RimHole(r, k) => {
                let (i, j) = self.rim_holes[r];
                lat.polygon_vertex(lat.centre(i, j), lat.hole, k)
            }
            VRef::Corner(key) => lat.corner_position(key),
        }
    }

    /// Triangulates the rim with a constrained Delaunay triangulation and keeps its faces.
    fn triangulate_rim(&mut self) -> Result<(), GeometryError> {
        let lat = self.layout.lattice;
        let s = self.sides();
        let mut index: HashMap<VRef, usize> = HashMap::new();
        let mut refs: Vec<VRef> = Vec::new();
        let mut points: Vec<Point2<f64>> = Vec::new();
        let mut edges: Vec<(VRef, VRef)> = Vec::new();
        let n_o = self.outline.vertices().len();
        for k in 0..n_o {
            edges.push((VRef::Outline(k), VRef::Outline((k + 1) % n_o)));
        }
        for r in 0..self.rim_holes.len() {
            for k in 0..s {
                edges.push((VRef::RimHole(r, k), VRef::RimHole(r, (k + 1) % s)));
            }
        }
        for row in &self.layout.rows {
            let Some((c0, c1)) = row.interior else {
                continue;
            };
            for i in c0..=c1 {
                for k in 0..s {
                    let (ni, nj) = lat.neighbour(i, row.j, k);
                    if !self.layout.is_interior(ni, nj) {
                        edges.push((
                            VRef::Corner(lat.corner_key(i, row.j, k)),
                            VRef::Corner(lat.corner_key(i, row.j, (k + 1) % s)),
                        ));
                    }
                }
            }
        }
        let mut constraints = Vec::with_capacity(edges.len());
        for &(a, b) in &edges {
            let mut id = |v: VRef| {
                *index.entry(v).or_insert_with(|| {
                    let p = self.pos2(v);
                    points.push(Point2::new(p[0], p[1]));
                    refs.push(v);
                    refs.len() - 1
                })
            };
            constraints.push([id(a), id(b)]);
        }
        // Bulk loading sorts the points spatially before inserting them: inserting the
        // boundaries one after the other (the outline first, then the cell block's ends,
        // alternating between the far left and the far right of every row) made the rim
        // O(rows × columns) through long walks and cascades of flips.
        let n_points = points.len();
        let mut conflict = None;
        let cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
            ConstrainedDelaunayTriangulation::try_bulk_load_cdt(points, constraints, |e| {
                conflict.get_or_insert(e);
            })
            .map_err(|e| GeometryError::Triangulation(format!("{e:?}")))?;
        if cdt.num_vertices() != n_points {
            return Err(GeometryError::Triangulation(format!(
                "{} of the {n_points} rim vertices coincide with others",
                n_points - cdt.num_vertices()
            )));
        }
        if let Some([a, b]) = conflict {
            return Err(GeometryError::Triangulation(format!(
                "rim constraint {:?}–{:?} crosses another boundary",
                refs[a], refs[b]
            )));
        }
        // Faces touching the convex hull (the outline) are rim; crossing a constraint edge
        // flips between rim and not-rim.
        let rim = super::cdt::inside_faces(&cdt)
            .map_err(|e| GeometryError::Triangulation(format!("rim: {e}")))?;
        let mut faces = Vec::new();
        for face in cdt.inner_faces() {
            if rim[face.fix().index()] {
                let v = face.vertices().map(|v| refs[v.fix().index()]);
                faces.push(v);
            }
        }
        self.rim_faces = faces;
        Ok(())
    }

    fn compute_header(&self) -> Result<MeshHeader, GeometryError> {
        let s = self.sides() as u64;
        let n_o = self.outline.vertices().len() as u64;
        let interior = self.layout.interior_count();
        let holes = self.layout.holes;
        let corner_vertices: u64 = self.levels.iter().map(|l| 2 * l.count).sum();
        let vertices = self.rim_block_len() + corner_vertices + interior * 2 * s;
        let triangles =
            2 * self.rim_faces.len() as u64 + 2 * n_o + holes * 2 * s + interior * 4 * s;
        let mut bbox = Aabb::empty();
        for v in self.outline.vertices() {
            bbox.extend([v[0], v[1], 0.0]);
            bbox.extend([v[0], v[1], self.spec.height]);
        }
        if vertices > u64::from(u32::MAX) {
            return Err(GeometryError::TooLarge {
                what: "vertex count (u32 indices)",
                value: vertices,
                limit: u64::from(u32::MAX),
            });
        }
        Ok(MeshHeader {
            vertices,
            triangles,
            bbox,
        })
    }

    /// Streams the mesh into `sink`.
    pub fn emit<S: MeshSink + ?Sized>(&self, sink: &mut S) -> Result<(), MeshError> {
        self.emit_with_progress(sink, &mut |_| {})
    }

    /// Streams the mesh into `sink`, calling `progress(rows_done)` after each row.
    pub fn emit_with_progress<S: MeshSink + ?Sized>(
        &self,
        sink: &mut S,
        progress: &mut dyn FnMut(usize),
    ) -> Result<(), MeshError> {
        match &self.bend {
            None => self.emit_flat(sink, progress),
            Some((bend, table)) => {
                let mut bent = BendSink::new(bend, Some(table), sink);
                self.emit_flat(&mut bent, progress)
            }
        }
    }

    /// Streams the flat mesh.
    fn emit_flat<S: MeshSink + ?Sized>(
        &self,
        sink: &mut S,
        progress: &mut dyn FnMut(usize),
    ) -> Result<(), MeshError> {
        let h = self.spec.height;
        let s = self.sides();
        let lat = &self.layout.lattice;
        let at = |p: [f64; 2], z: f64| [p[0], p[1], z];
        sink.begin(&self.header)?;

        // Rim block vertices: outline top, outline bottom, rim holes (top then bottom each).
        let ov = self.outline.vertices();
        let mut id = 0u64;
        for z in [h, 0.0] {
            for &p in ov {
                sink.vertex(VertexId::new(id)?.get(), at(p, z))?;
                id += 1;
            }
        }
        for &(i, j) in &self.rim_holes {
            let c = lat.centre(i, j);
            for z in [h, 0.0] {
                for k in 0..s {
                    sink.vertex(
                        VertexId::new(id)?.get(),
                        at(lat.polygon_vertex(c, lat.hole, k), z),
                    )?;
                    id += 1;
                }
            }
        }
        // Rim faces, top and bottom.
        for f in &self.rim_faces {
            let p = f.map(|v| self.pos2(v));
            let top = self.ids3(*f, false)?;
            let bot = self.ids3(*f, true)?;
            sink.triangle(top, [at(p[0], h), at(p[1], h), at(p[2], h)])?;
            sink.triangle(
                [bot[0], bot[2], bot[1]],
                [at(p[0], 0.0), at(p[2], 0.0), at(p[1], 0.0)],
            )?;
        }
        // Outline wall.
        let n_o = ov.len();
        for k in 0..n_o {
            let k1 = (k + 1) % n_o;
            let (a, b) = (VRef::Outline(k), VRef::Outline(k1));
            wall_quad(
                sink,
                [self.id(a, true)?, self.id(b, true)?],
                [self.id(a, false)?, self.id(b, false)?],
                [ov[k], ov[k1]],
                h,
            )?;
        }
        // Rim hole walls: the hole boundary runs counter-clockwise, so the wall faces into
        // the hole when walked in reverse.
        for r in 0..self.rim_holes.len() {
            let (i, j) = self.rim_holes[r];
            let c = lat.centre(i, j);
            for k in 0..s {
                let k1 = (k + 1) % s;
                let (a, b) = (VRef::RimHole(r, k), VRef::RimHole(r, k1));
                let (pa, pb) = (
                    lat.polygon_vertex(c, lat.hole, k),
                    lat.polygon_vertex(c, lat.hole, k1),
                );
                wall_quad(
                    sink,
                    [self.id(b, true)?, self.id(a, true)?],
                    [self.id(b, false)?, self.id(a, false)?],
                    [pb, pa],
                    h,
                )?;
            }
        }

        // Rows.
        for (ri, row) in self.layout.rows.iter().enumerate() {
            if let Some(ids) = self.row_ids.get(ri) {
                self.emit_row(sink, row, ids)?;
            }
            progress(ri + 1);
        }
        sink.finish()
    }

    fn emit_row<S: MeshSink + ?Sized>(
        &self,
        sink: &mut S,
        row: &Row,
        ids: &RowIds,
    ) -> Result<(), MeshError> {
        let Some((c0, c1)) = row.interior else {
            return Ok(());
        };
        let h = self.spec.height;
        let s = self.sides();
        let lat = &self.layout.lattice;
        // Corner levels first touched by this row.
        for l in ids.levels.0..=ids.levels.1 {
            let Some(level) = self.level(l) else {
                continue;
            };
            let mut id = level.base;
            for z in [h, 0.0] {
                for &(lo, hi, _) in &level.intervals {
                    for k in lo..=hi {
                        let p = lat.corner_position((l, k));
                        sink.vertex(VertexId::new(id)?.get(), [p[0], p[1], z])?;
                        id += 1;
                    }
                }
            }
        }
        let mut hole = [[0.0; 2]; 6];
        let mut corner = [[0.0; 2]; 6];
        let mut cid = [[0u32; 6]; 2];
        for i in c0..=c1 {
            let c = lat.centre(i, row.j);
            let base = VertexId::new(ids.holes_base + (i - c0) as u64 * 2 * s as u64)?;
            // The hole's 2·S ids `base ..= base + 2S − 1` all fit u32 (checked here once),
            // so the u32 sums below cannot wrap.
            base.offset(2 * s as u64 - 1)?;
            let base = base.get();
            for k in 0..s {
                hole[k] = lat.polygon_vertex(c, lat.hole, k);
                let key = lat.corner_key(i, row.j, k);
                corner[k] = lat.corner_position(key);
                cid[0][k] = self.id(VRef::Corner(key), false)?;
                cid[1][k] = self.id(VRef::Corner(key), true)?;
            }
            for (layer, z) in [(0u32, h), (1u32, 0.0)] {
                for (k, p) in hole.iter().enumerate().take(s) {
                    sink.vertex(base + layer * s as u32 + k as u32, [p[0], p[1], z])?;
                }
            }
            let ht = |k: usize| base + k as u32;
            let hb = |k: usize| base + (s + k) as u32;
            for k in 0..s {
                let k1 = (k + 1) % s;
                let (o0, o1, i0, i1) = (corner[k], corner[k1], hole[k], hole[k1]);
                // Top annulus trapezoid, counter-clockwise seen from +z.
                sink.triangle(
                    [cid[0][k], cid[0][k1], ht(k1)],
                    [[o0[0], o0[1], h], [o1[0], o1[1], h], [i1[0], i1[1], h]],
                )?;
                sink.triangle(
                    [cid[0][k], ht(k1), ht(k)],
                    [[o0[0], o0[1], h], [i1[0], i1[1], h], [i0[0], i0[1], h]],
                )?;
                // Bottom, reversed.
                sink.triangle(
                    [cid[1][k], hb(k1), cid[1][k1]],
                    [
                        [o0[0], o0[1], 0.0],
                        [i1[0], i1[1], 0.0],
                        [o1[0], o1[1], 0.0],
                    ],
                )?;
                sink.triangle(
                    [cid[1][k], hb(k), hb(k1)],
                    [
                        [o0[0], o0[1], 0.0],
                        [i0[0], i0[1], 0.0],
                        [i1[0], i1[1], 0.0],
                    ],
                )?;
                // Hole wall, facing into the hole.
                wall_quad(sink, [hb(k1), hb(k)], [ht(k1), ht(k)], [i1, i0], h)?;
            }
        }
        Ok(())
    }
}

/// A vertical quad over the segment `p[0] → p[1]`, facing to the right of that direction
/// (outward for a counter-clockwise outer boundary). `bottom`/`top` are the ids at z = 0 and
/// z = h.
fn wall_quad<S: MeshSink + ?Sized>(
    sink: &mut S,
    bottom: [u32; 2],
    top: [u32; 2],
    p: [[f64; 2]; 2],
    h: f64,
) -> Result<(), MeshError> {
    let b0: Point3 = [p[0][0], p[0][1], 0.0];
    let b1: Point3 = [p[1][0], p[1][1], 0.0];
    let t0: Point3 = [p[0][0], p[0][1], h];
    let t1: Point3 = [p[1][0], p[1][1], h];
    sink.triangle([bottom[0], bottom[1], top[1]], [b0, b1, t1])?;
    sink.triangle([bottom[0], top[1], top[0]], [b0, t1, t0])
}

#[cfg(test)]
mod tests {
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
