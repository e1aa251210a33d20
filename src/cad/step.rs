//! STEP (ISO 10303-21 exchange structure, AP214 `AUTOMOTIVE_DESIGN` schema), millimetres.
//!
//! # What is written
//!
//! * [`write_step`]: the flat plate as an **exact B-rep** prism. Its profile is one planar face
//!   whose outer wire is the outline and whose inner wires are the holes (one per placed hole,
//!   from [`crate::geometry::Plate::layout`], the same polygons the mesh uses, bit for bit),
//!   swept along +z by H — the solid truck's `builder::tsweep` makes from the same face, which
//!   the tests check. A rectangle outline is its exact polygon; a **circle outline is a true
//!   circle** (`CIRCLE` edges and one `CYLINDRICAL_SURFACE` face with a seam), not the
//!   chord-tolerance polygon of the mesh, so CAD tools see the design's cylinder and its
//!   volume is π·R²·H less the holes.
//! * [`write_faceted_step`]: any closed, consistently oriented triangle mesh (a bent plate) as a
//!   **faceted B-rep**: one planar `ADVANCED_FACE` per triangle, one `EDGE_CURVE` per mesh edge
//!   shared by its two triangles, one `VERTEX_POINT` per mesh vertex. Coplanar triangles are
//!   not merged.
//!
//! Both are an `ADVANCED_BREP_SHAPE_REPRESENTATION` holding one `MANIFOLD_SOLID_BREP` whose
//! `CLOSED_SHELL` lists the faces, in a representation context whose length unit is
//! `SI_UNIT(.MILLI.,.METRE.)`, attached to a minimal AP214 product structure
//! (`PRODUCT` → `PRODUCT_DEFINITION` → `PRODUCT_DEFINITION_SHAPE` →
//! `SHAPE_DEFINITION_REPRESENTATION`).
//!
//! # Orientation
//!
//! Wires are given in the order they bound the top face (normal +z): the outer wire
//! counter-clockwise, every inner wire clockwise. From that one convention everything follows:
//! the side face of the edge `p_k → p_{k+1}` has outward normal `(d_y, −d_x, 0)` (right of the
//! direction of travel — outward for the outline, into the hole for an inner wire) and loop
//! `bottom_k, vertical_{k+1}, top_k reversed, vertical_k reversed`; the top face uses the top
//! edges forward, the bottom face (normal −z) the bottom edges reversed. Every edge is then used
//! once in each direction. An inner wire wound the wrong way is *still* a consistent, closed
//! shell — of the plate with the hole's prism added instead of removed — so the writer refuses
//! wires by the sign of their shoelace area ([`CadError::Orientation`]), and afterwards checks
//! that the volume enclosed by the written faces (divergence theorem, each planar face
//! contributing `(p − o)·n·area`) equals H × the profile's area ([`CadError::Volume`]).
//!
//! # Streaming
//!
//! Entity ids are assigned sequentially and every block of a hole has the same size, so the
//! long lists at the end (the top and bottom faces' bounds, the shell's faces) are computed,
//! not stored: memory does not grow with the hole count. Lists are broken over lines (end of
//! line is insignificant in Part 21 outside strings). Reals are the shortest representation
//! that reads back to the same f64, so STEP vertices coincide with mesh vertices. The header
//! carries no time stamp: the same design gives the same bytes.

use std::fmt;
use std::io::{BufWriter, Write};
use std::path::Path;

use serde::Serialize;

use super::CadError;
use crate::build::stage::{AtomicFile, HashingWriter};
use crate::geometry::Plate;
use crate::mesh::{IndexedMesh, Point3};
use crate::model::Outline;

/// The `FILE_SCHEMA` of every file: AP214 (automotive design), IS edition.
pub const SCHEMA: &str = "AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }";

/// Relative tolerance of the writer's own volume check.
pub const VOLUME_REL_TOL: f64 = 1e-9;

/// The kind of solid written for a flat plate.
pub const EXACT_BREP: &str = "exact B-rep";
/// The kind of solid written from a triangle mesh.
pub const FACETED_BREP: &str = "faceted B-rep";

const WRITE_BUFFER: usize = 1 << 20;
/// References per line in long lists.
const REFS_PER_LINE: usize = 16;

/// What a STEP file holds, for `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepInfo {
    /// Always `"STEP AP214 (ISO 10303-21)"`.
    pub format: &'static str,
    /// [`EXACT_BREP`] or [`FACETED_BREP`].
    pub solid_kind: &'static str,
    /// Length unit of the file: `"mm"`.
    pub unit: &'static str,
    /// How the outline is represented: `"polygon"`, `"circle (exact)"`, or `"triangles"`.
    pub outline: &'static str,
    /// Solids (`MANIFOLD_SOLID_BREP`): 1.
    pub solids: u64,
    /// Shells (`CLOSED_SHELL`): 1.
    pub shells: u64,
    /// Faces (`ADVANCED_FACE`).
    pub faces: u64,
    /// Edges (`EDGE_CURVE`).
    pub edges: u64,
    /// Vertices (`VERTEX_POINT`).
    pub vertices: u64,
    /// Entity instances in the DATA section.
    pub entities: u64,
    /// Volume enclosed by the written faces (divergence theorem), mm³.
    pub volume_mm3: f64,
    /// File size in bytes.
    pub bytes: u64,
    /// SHA-256 of the file, lower-case hex.
    pub sha256: String,
}

/// Writes the exact B-rep of a flat plate to `path` (atomically). See the module docs.
pub fn write_step(plate: &Plate, path: &Path) -> Result<StepInfo, crate::Error> {
    let file = AtomicFile::create(path)?;
    let name = file_name(path);
    let w = BufWriter::with_capacity(WRITE_BUFFER, file.file());
    let (info, w) = write_step_into(plate, w, &name, &path.display().to_string())?;
    finish_file(w, path)?;
    file.commit()?;
    Ok(info)
}

/// Writes the exact B-rep of a flat plate into `out`, whose `FILE_NAME` is `file_name`; I/O
/// errors name `path`. Returns what was written and the writer (not flushed).
pub fn write_step_into<W: Write>(
    plate: &Plate,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), CadError> {
    let prism = Prism::of_plate(plate);
    let lat = plate.layout.lattice;
    let centres = plate
        .layout
        .rows
        .iter()
        .flat_map(move |r| (r.holes.0..=r.holes.1).map(move |i| lat.centre(i, r.j)));
    write_prism(&prism, centres, out, file_name, path)
}

/// The volume of the exact solid [`write_step`] writes: the outline's true area (π·R² for a
/// circle, not the mesh's inscribed polygon) less the holes, times H, mm³.
pub fn exact_volume(plate: &Plate) -> f64 {
    let outline = match plate.spec().outline {
        Outline::Circle { diameter } => std::f64::consts::PI * diameter * diameter / 4.0,
        Outline::Rectangle { .. } => plate.outline.area(),
    };
    (outline - plate.holes() as f64 * plate.layout.lattice.hole_area()) * plate.spec().height
}

/// Writes a closed, outward-oriented triangle mesh to `path` (atomically) as a faceted B-rep.
pub fn write_faceted_step(mesh: &IndexedMesh, path: &Path) -> Result<StepInfo, crate::Error> {
    let file = AtomicFile::create(path)?;
    let name = file_name(path);
    let w = BufWriter::with_capacity(WRITE_BUFFER, file.file());
    let (info, w) = write_faceted_step_into(mesh, w, &name, &path.display().to_string())?;
    finish_file(w, path)?;
    file.commit()?;
    Ok(info)
}

fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || "collimator.step".into(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn finish_file<W: Write>(mut w: W, path: &Path) -> Result<(), CadError> {
    w.flush().map_err(CadError::io(&path.display().to_string()))
}

// ---------------------------------------------------------------------------------------------
// Part 21 text

/// A REAL in Part 21 syntax: shortest round-trip digits, always a decimal point, upper-case
/// exponent (`1.5`, `-0.25`, `1.E-07` style).
struct R(f64);

impl fmt::Display for R {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        struct Adapter<'a, 'b> {
            f: &'a mut fmt::Formatter<'b>,
            dot: bool,
        }
        impl fmt::Write for Adapter<'_, '_> {
            fn write_str(&mut self, s: &str) -> fmt::Result {
                for part in s.split_inclusive(['.', 'e']) {
                    if let Some(head) = part.strip_suffix('e') {
                        self.f.write_str(head)?;
                        if !self.dot {
                            self.f.write_str(".")?;
                            self.dot = true;
                        }
                        self.f.write_str("E")?;
                    } else {
                        self.dot |= part.ends_with('.');
                        self.f.write_str(part)?;
                    }
                }
                Ok(())
            }
        }
        let v = if self.0 == 0.0 { 0.0 } else { self.0 };
        let mut a = Adapter { f, dot: false };
        fmt::write(&mut a, format_args!("{v:?}"))
    }
}

/// A point or direction `(x,y,z)`.
struct P3([f64; 3]);

impl fmt::Display for P3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({},{},{})", R(self.0[0]), R(self.0[1]), R(self.0[2]))
    }
}

/// `.T.` or `.F.`.
fn b(v: bool) -> &'static str {
    if v { ".T." } else { ".F." }
}

/// The streaming Part 21 writer: sequential ids, hashing the bytes on the way out.
struct P21<W: Write> {
    w: HashingWriter<W>,
    next: u64,
    path: String,
}

impl<W: Write> P21<W> {
    fn new(out: W, path: &str) -> Self {
        P21 {
            w: HashingWriter::new(out),
            next: 1,
            path: path.to_string(),
        }
    }

    /// Writes `#id=<args>;` and returns the id.
    fn ent(&mut self, args: fmt::Arguments<'_>) -> Result<u64, CadError> {
        let id = self.next;
        self.next += 1;
        let r = write!(self.w, "#{id}=").and_then(|()| self.w.write_fmt(args));
        r.and_then(|()| self.w.write_all(b";\n"))
            .map_err(CadError::io(&self.path))?;
        Ok(id)
    }

    /// Writes `#id=<head>(#a,#b,…)<tail>;` and returns the id.
    fn ent_list(
        &mut self,
        head: fmt::Arguments<'_>,
        ids: impl Iterator<Item = u64>,
        tail: &str,
    ) -> Result<u64, CadError> {
        let id = self.next;
        self.next += 1;
        let path = self.path.clone();
        let e = CadError::io(&path);
        let go = || -> std::io::Result<()> {
            write!(self.w, "#{id}=")?;
            self.w.write_fmt(head)?;
            self.w.write_all(b"(")?;
            for (n, r) in ids.enumerate() {
                match n {
                    0 => {}
                    n if n % REFS_PER_LINE == 0 => self.w.write_all(b",\n")?,
                    _ => self.w.write_all(b",")?,
                }
                write!(self.w, "#{r}")?;
            }
            self.w.write_all(b")")?;
            self.w.write_all(tail.as_bytes())?;
            self.w.write_all(b";\n")
        };
        go().map_err(e)?;
        Ok(id)
    }

    fn raw(&mut self, s: &str) -> Result<(), CadError> {
        let path = self.path.clone();
        self.w.write_all(s.as_bytes()).map_err(CadError::io(&path))
    }

    fn point(&mut self, p: [f64; 3]) -> Result<u64, CadError> {
        self.ent(format_args!("CARTESIAN_POINT('',{})", P3(p)))
    }

    fn direction(&mut self, d: [f64; 3]) -> Result<u64, CadError> {
        self.ent(format_args!("DIRECTION('',{})", P3(d)))
    }

    fn oriented_edge(&mut self, edge: u64, sense: bool) -> Result<u64, CadError> {
        self.ent(format_args!("ORIENTED_EDGE('',*,*,#{edge},{})", b(sense)))
    }
}

/// Ids of the shared entities every file has.
struct Context {
    pds: u64,
    ctx: u64,
    world: u64,
    origin: u64,
    dz: u64,
    dz_neg: u64,
    dx: u64,
    vz: u64,
}

fn escape(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .replace('\'', "''")
}

fn write_header<W: Write>(
    p: &mut P21<W>,
    description: &str,
    file_name: &str,
) -> Result<Context, CadError> {
    let generator = format!("soller {}", env!("CARGO_PKG_VERSION"));
    p.raw(&format!(
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION(('{}'),'2;1');\n\
         FILE_NAME('{}','',(''),(''),'{generator}','{generator}','');\n\
         FILE_SCHEMA(('{SCHEMA}'));\nENDSEC;\nDATA;\n",
        escape(description),
        escape(file_name),
    ))?;
    let ac = p.ent(format_args!(
        "APPLICATION_CONTEXT('core data for automotive mechanical design processes')"
    ))?;
    p.ent(format_args!(
        "APPLICATION_PROTOCOL_DEFINITION('international standard','automotive_design',2000,#{ac})"
    ))?;
    let pc = p.ent(format_args!("PRODUCT_CONTEXT('',#{ac},'mechanical')"))?;
    let prod = p.ent(format_args!(
        "PRODUCT('collimator','collimator','Soller collimator, lengths in mm',(#{pc}))"
    ))?;
    p.ent(format_args!(
        "PRODUCT_RELATED_PRODUCT_CATEGORY('part',$,(#{prod}))"
    ))?;
    let pdf = p.ent(format_args!("PRODUCT_DEFINITION_FORMATION('','',#{prod})"))?;
    let pdc = p.ent(format_args!(
        "PRODUCT_DEFINITION_CONTEXT('part definition',#{ac},'design')"
    ))?;
    let pd = p.ent(format_args!(
        "PRODUCT_DEFINITION('design','',#{pdf},#{pdc})"
    ))?;
    let pds = p.ent(format_args!("PRODUCT_DEFINITION_SHAPE('','',#{pd})"))?;
    let mm = p.ent(format_args!(
        "(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.))"
    ))?;
    let rad = p.ent(format_args!(
        "(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.))"
    ))?;
    let sr = p.ent(format_args!(
        "(NAMED_UNIT(*)SI_UNIT($,.STERADIAN.)SOLID_ANGLE_UNIT())"
    ))?;
    let unc = p.ent(format_args!(
        "UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07),#{mm},'distance_accuracy_value',\
         'confusion accuracy')"
    ))?;
    let ctx = p.ent(format_args!(
        "(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT((#{unc}))\
         GLOBAL_UNIT_ASSIGNED_CONTEXT((#{mm},#{rad},#{sr}))\
         REPRESENTATION_CONTEXT('collimator','3D, lengths in millimetres'))"
    ))?;
    let origin = p.point([0.0, 0.0, 0.0])?;
    let dz = p.direction([0.0, 0.0, 1.0])?;
    let dz_neg = p.direction([0.0, 0.0, -1.0])?;
    let dx = p.direction([1.0, 0.0, 0.0])?;
    let vz = p.ent(format_args!("VECTOR('',#{dz},1.)"))?;
    let world = p.ent(format_args!("AXIS2_PLACEMENT_3D('',#{origin},#{dz},#{dx})"))?;
    Ok(Context {
        pds,
        ctx,
        world,
        origin,
        dz,
        dz_neg,
        dx,
        vz,
    })
}

/// Writes the shell, the solid, the representation and the trailer; returns the entity count.
fn write_tail<W: Write>(
    p: &mut P21<W>,
    c: &Context,
    faces: impl Iterator<Item = u64>,
) -> Result<u64, CadError> {
    let shell = p.ent_list(format_args!("CLOSED_SHELL('',"), faces, ")")?;
    let solid = p.ent(format_args!("MANIFOLD_SOLID_BREP('collimator',#{shell})"))?;
    let rep = p.ent(format_args!(
        "ADVANCED_BREP_SHAPE_REPRESENTATION('collimator',(#{},#{solid}),#{})",
        c.world, c.ctx
    ))?;
    p.ent(format_args!(
        "SHAPE_DEFINITION_REPRESENTATION(#{},#{rep})",
        c.pds
    ))?;
    p.raw("ENDSEC;\nEND-ISO-10303-21;\n")?;
    Ok(p.next - 1)
}

// ---------------------------------------------------------------------------------------------
// Exact prism

/// The outer wire of a prism.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outer {
    /// A polygon, counter-clockwise seen from +z.
    Polygon(Vec<[f64; 2]>),
    /// A circle of this radius about the origin.
    Circle(f64),
}

/// A prism: a planar profile (outer wire, translates of one inner wire) swept by `height`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Prism {
    pub height: f64,
    pub outer: Outer,
    /// The inner wire relative to each hole centre, in top-face order (clockwise from +z).
    pub hole: Vec<[f64; 2]>,
}

impl Prism {
    fn of_plate(plate: &Plate) -> Prism {
        let lat = plate.layout.lattice;
        let s = lat.sides();
        let outer = match plate.spec().outline {
            Outline::Circle { diameter } => Outer::Circle(diameter / 2.0),
            Outline::Rectangle { .. } => Outer::Polygon(plate.outline.vertices().to_vec()),
        };
        // polygon_vertex is counter-clockwise; the top face's inner wire runs clockwise.
        let hole = (0..s)
            .map(|k| lat.polygon_vertex([0.0, 0.0], lat.hole, (s - k) % s))
            .collect();
        Prism {
            height: plate.spec().height,
            outer,
            hole,
        }
    }
}

/// Shoelace area seen from +z (positive when counter-clockwise).
fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let m = pts.len();
    (0..m)
        .map(|k| {
            let (p, q) = (pts[k], pts[(k + 1) % m]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        / 2.0
}

fn unit(v: [f64; 2]) -> Option<[f64; 2]> {
    let l = v[0].hypot(v[1]);
    (l.is_finite() && l > 0.0).then(|| [v[0] / l, v[1] / l])
}

/// Direction, vector and side-face normal entities of one wire edge.
#[derive(Debug, Clone, Copy)]
struct EdgeDir {
    d: u64,
    v: u64,
    n: u64,
    /// The outward normal of the side face, (d_y, −d_x).
    normal: [f64; 2],
}

fn write_edge_dirs<W: Write>(p: &mut P21<W>, pts: &[[f64; 2]]) -> Result<Vec<EdgeDir>, CadError> {
    let m = pts.len();
    let mut out = Vec::with_capacity(m);
    for k in 0..m {
        let (a, c) = (pts[k], pts[(k + 1) % m]);
        let d = unit([c[0] - a[0], c[1] - a[1]]).ok_or_else(|| CadError::Geometry {
            format: "STEP",
            reason: format!("wire edge {k} from {a:?} to {c:?} has no length"),
        })?;
        let did = p.direction([d[0], d[1], 0.0])?;
        let v = p.ent(format_args!("VECTOR('',#{did},1.)"))?;
        let n = p.direction([d[1], -d[0], 0.0])?;
        out.push(EdgeDir {
            d: did,
            v,
            n,
            normal: [d[1], -d[0]],
        });
    }
    Ok(out)
}

/// The ids of a written wire that the top and bottom faces and the shell refer to.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WireIds {
    /// First side face; side face k is `first_face + FACE_STRIDE·k`.
    first_face: u64,
    top_bound: u64,
    bottom_bound: u64,
    /// Entities in the block.
    len: u64,
}

/// Entities written per side face (4 oriented edges, loop, bound, placement, plane, face).
const FACE_STRIDE: u64 = 9;

/// Running totals of a solid being written.
#[derive(Debug, Default)]
struct Acc {
    faces: u64,
    edges: u64,
    vertices: u64,
    /// Σ over faces of ∫ (x − o)·n dA, mm³ (three times the enclosed volume).
    flux: f64,
}

/// Reference point of the divergence-theorem volume: below the bottom face, so that every
/// face, the bottom one included, contributes.
fn reference_point(height: f64) -> [f64; 3] {
    [0.0, 0.0, -height]
}

/// Writes the vertices, edges and side faces of one polygon wire (top-face order), translated
/// by `c`, and its top and bottom loops.
#[allow(clippy::too_many_arguments)]
fn write_polygon_wire<W: Write>(
    p: &mut P21<W>,
    ctx: &Context,
    pts: &[[f64; 2]],
    c: [f64; 2],
    dirs: &[EdgeDir],
    h: f64,
    outer: bool,
    acc: &mut Acc,
    scratch: &mut Vec<[u64; 5]>,
) -> Result<WireIds, CadError> {
    let start = p.next;
    let m = pts.len();
    let o = reference_point(h);
    // [point bottom, point top, vertex bottom, vertex top, _]
    scratch.clear();
    for q in pts {
        let (x, y) = (c[0] + q[0], c[1] + q[1]);
        let pb = p.point([x, y, 0.0])?;
        let pt = p.point([x, y, h])?;
        let vb = p.ent(format_args!("VERTEX_POINT('',#{pb})"))?;
        let vt = p.ent(format_args!("VERTEX_POINT('',#{pt})"))?;
        scratch.push([pb, pt, vb, vt, 0]);
    }
    // Edges: [bottom, top, vertical] per k, stored in a second pass over scratch.
    let mut edges = Vec::with_capacity(m);
    for k in 0..m {
        let [pb, pt, vb, vt, _] = scratch[k];
        let [_, _, vb1, vt1, _] = scratch[(k + 1) % m];
        let v = dirs[k].v;
        let lb = p.ent(format_args!("LINE('',#{pb},#{v})"))?;
        let eb = p.ent(format_args!("EDGE_CURVE('',#{vb},#{vb1},#{lb},.T.)"))?;
        let lt = p.ent(format_args!("LINE('',#{pt},#{v})"))?;
        let et = p.ent(format_args!("EDGE_CURVE('',#{vt},#{vt1},#{lt},.T.)"))?;
        let lv = p.ent(format_args!("LINE('',#{pb},#{})", ctx.vz))?;
        let ev = p.ent(format_args!("EDGE_CURVE('',#{vb},#{vt},#{lv},.T.)"))?;
        edges.push([eb, et, ev]);
    }
    // Side face k is the last of its FACE_STRIDE entities.
    let first_face = p.next + FACE_STRIDE - 1;
    for k in 0..m {
        let [eb, et, ev] = edges[k];
        let ev1 = edges[(k + 1) % m][2];
        let a = p.oriented_edge(eb, true)?;
        let bb = p.oriented_edge(ev1, true)?;
        let cc = p.oriented_edge(et, false)?;
        let d = p.oriented_edge(ev, false)?;
        let lp = p.ent(format_args!("EDGE_LOOP('',(#{a},#{bb},#{cc},#{d}))"))?;
        let bound = p.ent(format_args!("FACE_OUTER_BOUND('',#{lp},.T.)"))?;
        let ax = p.ent(format_args!(
            "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
            scratch[k][0], dirs[k].n, dirs[k].d
        ))?;
        let pl = p.ent(format_args!("PLANE('',#{ax})"))?;
        let face = p.ent(format_args!("ADVANCED_FACE('',(#{bound}),#{pl},.T.)"))?;
        if face != first_face + FACE_STRIDE * k as u64 {
            return Err(CadError::Geometry {
                format: "STEP",
                reason: format!("side face {k} has id {face}, not as laid out (a bug)"),
            });
        }
        let (q0, q1) = (pts[k], pts[(k + 1) % m]);
        let len = (q1[0] - q0[0]).hypot(q1[1] - q0[1]);
        let n = dirs[k].normal;
        let rel = [c[0] + q0[0] - o[0], c[1] + q0[1] - o[1]];
        acc.flux += (rel[0] * n[0] + rel[1] * n[1]) * len * h;
    }
    let top = (0..m)
        .map(|k| p.oriented_edge(edges[k][1], true))
        .collect::<Result<Vec<_>, _>>()?;
    let top_loop = p.ent_list(format_args!("EDGE_LOOP('',"), top.into_iter(), ")")?;
    let kind = if outer {
        "FACE_OUTER_BOUND"
    } else {
        "FACE_BOUND"
    };
    let top_bound = p.ent(format_args!("{kind}('',#{top_loop},.T.)"))?;
    let bottom = (0..m)
        .rev()
        .map(|k| p.oriented_edge(edges[k][0], false))
        .collect::<Result<Vec<_>, _>>()?;
    let bottom_loop = p.ent_list(format_args!("EDGE_LOOP('',"), bottom.into_iter(), ")")?;
    let bottom_bound = p.ent(format_args!("{kind}('',#{bottom_loop},.T.)"))?;
    acc.faces += m as u64;
    acc.edges += 3 * m as u64;
    acc.vertices += 2 * m as u64;
    Ok(WireIds {
        first_face,
        top_bound,
        bottom_bound,
        len: p.next - start,
    })
}

/// Writes a circular outer wire: two closed circle edges, a seam, one cylindrical face.
fn write_circle_wire<W: Write>(
    p: &mut P21<W>,
    ctx: &Context,
    r: f64,
    h: f64,
    acc: &mut Acc,
) -> Result<WireIds, CadError> {
    let start = p.next;
    let pb = p.point([r, 0.0, 0.0])?;
    let pt = p.point([r, 0.0, h])?;
    let vb = p.ent(format_args!("VERTEX_POINT('',#{pb})"))?;
    let vt = p.ent(format_args!("VERTEX_POINT('',#{pt})"))?;
    let ot = p.point([0.0, 0.0, h])?;
    let axb = p.ent(format_args!(
        "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
        ctx.origin, ctx.dz, ctx.dx
    ))?;
    let cb = p.ent(format_args!("CIRCLE('',#{axb},{})", R(r)))?;
    let eb = p.ent(format_args!("EDGE_CURVE('',#{vb},#{vb},#{cb},.T.)"))?;
    let axt = p.ent(format_args!(
        "AXIS2_PLACEMENT_3D('',#{ot},#{},#{})",
        ctx.dz, ctx.dx
    ))?;
    let ct = p.ent(format_args!("CIRCLE('',#{axt},{})", R(r)))?;
    let et = p.ent(format_args!("EDGE_CURVE('',#{vt},#{vt},#{ct},.T.)"))?;
    let lv = p.ent(format_args!("LINE('',#{pb},#{})", ctx.vz))?;
    let ev = p.ent(format_args!("EDGE_CURVE('',#{vb},#{vt},#{lv},.T.)"))?;
    let a = p.oriented_edge(eb, true)?;
    let bb = p.oriented_edge(ev, true)?;
    let cc = p.oriented_edge(et, false)?;
    let d = p.oriented_edge(ev, false)?;
    let lp = p.ent(format_args!("EDGE_LOOP('',(#{a},#{bb},#{cc},#{d}))"))?;
    let bound = p.ent(format_args!("FACE_OUTER_BOUND('',#{lp},.T.)"))?;
    let cyl = p.ent(format_args!("CYLINDRICAL_SURFACE('',#{axb},{})", R(r)))?;
    let first_face = p.ent(format_args!("ADVANCED_FACE('',(#{bound}),#{cyl},.T.)"))?;
    let top = p.oriented_edge(et, true)?;
    let top_loop = p.ent(format_args!("EDGE_LOOP('',(#{top}))"))?;
    let top_bound = p.ent(format_args!("FACE_OUTER_BOUND('',#{top_loop},.T.)"))?;
    let bottom = p.oriented_edge(eb, false)?;
    let bottom_loop = p.ent(format_args!("EDGE_LOOP('',(#{bottom}))"))?;
    let bottom_bound = p.ent(format_args!("FACE_OUTER_BOUND('',#{bottom_loop},.T.)"))?;
    // ∫ (x − o)·n dA over the lateral surface: R · 2πRH (∫ n dA = 0 over a full turn).
    acc.flux += r * 2.0 * std::f64::consts::PI * r * h;
    acc.faces += 1;
    acc.edges += 3;
    acc.vertices += 2;
    Ok(WireIds {
        first_face,
        top_bound,
        bottom_bound,
        len: p.next - start,
    })
}

fn check_finite(what: &str, v: f64) -> Result<(), CadError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(CadError::Geometry {
            format: "STEP",
            reason: format!("{what} is {v}"),
        })
    }
}

/// Checks the winding of the profile's wires; returns (outer area, hole area), both signed.
fn check_profile(prism: &Prism) -> Result<(f64, f64), CadError> {
    check_finite("height", prism.height)?;
    if prism.height <= 0.0 {
        return Err(CadError::Geometry {
            format: "STEP",
            reason: format!("height {} mm is not positive", prism.height),
        });
    }
    let outer_area = match &prism.outer {
        Outer::Polygon(v) => {
            for q in v {
                check_finite("an outline vertex coordinate", q[0] + q[1])?;
            }
            signed_area(v)
        }
        Outer::Circle(r) => {
            check_finite("the outline radius", *r)?;
            std::f64::consts::PI * r * r
        }
    };
    if outer_area.is_nan() || outer_area <= 0.0 {
        return Err(CadError::Orientation {
            wire: "outer wire (outline)".into(),
            signed_area_mm2: outer_area,
            expected: "positive (counter-clockwise)",
        });
    }
    for q in &prism.hole {
        check_finite("a hole vertex offset", q[0] + q[1])?;
    }
    let hole_area = signed_area(&prism.hole);
    if hole_area.is_nan() || hole_area >= 0.0 {
        return Err(CadError::Orientation {
            wire: "inner wire (the hole polygon every hole is a translate of)".into(),
            signed_area_mm2: hole_area,
            expected: "negative (clockwise): the top face's inner wires run clockwise",
        });
    }
    Ok((outer_area, hole_area))
}

/// Writes the prism with one inner wire per centre. See the module docs.
pub(crate) fn write_prism<W: Write>(
    prism: &Prism,
    centres: impl Iterator<Item = [f64; 2]>,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), CadError> {
    let (outer_area, hole_area) = check_profile(prism)?;
    let h = prism.height;
    let mut p = P21::new(out, path);
    let c = write_header(
        &mut p,
        "Soller collimator, exact B-rep, lengths in millimetres",
        file_name,
    )?;
    let mut acc = Acc::default();
    let mut scratch = Vec::new();
    let (outer_ids, outer_faces, outline) = match &prism.outer {
        Outer::Polygon(v) => {
            let dirs = write_edge_dirs(&mut p, v)?;
            let ids = write_polygon_wire(
                &mut p,
                &c,
                v,
                [0.0, 0.0],
                &dirs,
                h,
                true,
                &mut acc,
                &mut scratch,
            )?;
            (ids, v.len() as u64, "polygon")
        }
        Outer::Circle(r) => (
            write_circle_wire(&mut p, &c, *r, h, &mut acc)?,
            1,
            "circle (exact)",
        ),
    };
    let hole_dirs = write_edge_dirs(&mut p, &prism.hole)?;
    let mut first: Option<WireIds> = None;
    let mut holes = 0u64;
    for centre in centres {
        check_finite("a hole centre coordinate", centre[0] + centre[1])?;
        let ids = write_polygon_wire(
            &mut p,
            &c,
            &prism.hole,
            centre,
            &hole_dirs,
            h,
            false,
            &mut acc,
            &mut scratch,
        )?;
        let f = *first.get_or_insert(ids);
        let shift = holes * f.len;
        if ids.first_face != f.first_face + shift || ids.top_bound != f.top_bound + shift {
            return Err(CadError::Geometry {
                format: "STEP",
                reason: format!("hole block {holes} is not laid out like the first (a bug)"),
            });
        }
        holes += 1;
    }
    let stride = first.map_or(0, |f| f.len);
    let nth = |i: u64, id: u64| id + i * stride;
    let f = first.unwrap_or(outer_ids);
    let n_holes = if first.is_some() { holes } else { 0 };
    let profile_area = outer_area + n_holes as f64 * hole_area;
    let o = reference_point(h);

    let ot = p.point([0.0, 0.0, h])?;
    let axt = p.ent(format_args!(
        "AXIS2_PLACEMENT_3D('',#{ot},#{},#{})",
        c.dz, c.dx
    ))?;
    let plt = p.ent(format_args!("PLANE('',#{axt})"))?;
    let top = p.ent_list(
        format_args!("ADVANCED_FACE('',"),
        std::iter::once(outer_ids.top_bound).chain((0..n_holes).map(|i| nth(i, f.top_bound))),
        &format!(",#{plt},.T.)"),
    )?;
    let axb = p.ent(format_args!(
        "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
        c.origin, c.dz_neg, c.dx
    ))?;
    let plb = p.ent(format_args!("PLANE('',#{axb})"))?;
    let bottom = p.ent_list(
        format_args!("ADVANCED_FACE('',"),
        std::iter::once(outer_ids.bottom_bound).chain((0..n_holes).map(|i| nth(i, f.bottom_bound))),
        &format!(",#{plb},.T.)"),
    )?;
    // Top: (h − o_z)·A along +z; bottom: (0 − o_z)·(−1)·A along −z.
    acc.flux += (h - o[2]) * profile_area + o[2] * profile_area;
    acc.faces += 2;
    let s = prism.hole.len() as u64;
    let faces = (0..outer_faces)
        .map(|k| outer_ids.first_face + FACE_STRIDE * k)
        .chain(
            (0..n_holes).flat_map(|i| (0..s).map(move |k| nth(i, f.first_face) + FACE_STRIDE * k)),
        )
        .chain([top, bottom]);
    let entities = write_tail(&mut p, &c, faces)?;

    let volume = acc.flux / 3.0;
    let expected = h * (outer_area - n_holes as f64 * hole_area.abs());
    let rel = (volume - expected).abs() / expected.abs();
    if rel.is_nan() || rel > VOLUME_REL_TOL {
        return Err(CadError::Volume {
            brep_mm3: volume,
            profile_mm3: expected,
            rel,
        });
    }
    let (w, bytes, sha256) = p.w.finish();
    Ok((
        StepInfo {
            format: "STEP AP214 (ISO 10303-21)",
            solid_kind: EXACT_BREP,
            unit: "mm",
            outline,
            solids: 1,
            shells: 1,
            faces: acc.faces,
            edges: acc.edges,
            vertices: acc.vertices,
            entities,
            volume_mm3: volume,
            bytes,
            sha256,
        },
        w,
    ))
}

/// The volume the faces of a prism enclose, without the winding check: what a writer that
/// trusts its input would produce (used to show what a wrong winding does).
#[cfg(test)]
fn unchecked_prism_volume(prism: &Prism, holes: u64) -> f64 {
    let outer = match &prism.outer {
        Outer::Polygon(v) => signed_area(v),
        Outer::Circle(r) => std::f64::consts::PI * r * r,
    };
    prism.height * (outer + holes as f64 * signed_area(&prism.hole))
}

// ---------------------------------------------------------------------------------------------
// Faceted B-rep

/// Writes a closed, outward-oriented triangle mesh as a faceted B-rep into `out`.
///
/// Refuses a mesh that is not a closed 2-manifold with consistent winding (an edge not used
/// exactly once in each direction), has a degenerate triangle, or encloses a non-positive
/// volume (inside out).
pub fn write_faceted_step_into<W: Write>(
    mesh: &IndexedMesh,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), CadError> {
    let bad = |reason: String| CadError::Geometry {
        format: "STEP",
        reason,
    };
    let n = mesh.positions.len();
    for (i, q) in mesh.positions.iter().enumerate() {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(bad(format!("vertex {i} is {q:?}")));
        }
    }
    // Undirected edges in order of first use; value: (index, uses forward, uses backward).
    let mut edge_of: rustc_hash::FxHashMap<(u32, u32), (u32, u8, u8)> =
        rustc_hash::FxHashMap::default();
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, c) = (tri[k], tri[(k + 1) % 3]);
            if a as usize >= n || c as usize >= n || a == c {
                return Err(bad(format!("triangle {t} {tri:?} has a bad vertex index")));
            }
            let key = (a.min(c), a.max(c));
            let next = edges.len() as u32;
            let e = edge_of.entry(key).or_insert((next, 0, 0));
            if e.0 == next {
                edges.push(key);
            }
            if a < c { e.1 += 1 } else { e.2 += 1 }
        }
    }
    if let Some((k, u)) = edge_of.iter().find(|(_, u)| u.1 != 1 || u.2 != 1) {
        return Err(bad(format!(
            "edge {k:?} is used {} times forward and {} times backward; a faceted B-rep needs \
             a closed, consistently oriented mesh (once each way)",
            u.1, u.2
        )));
    }
    let mut p = P21::new(out, path);
    let c = write_header(
        &mut p,
        "Soller collimator, faceted B-rep (planar triangles), lengths in millimetres",
        file_name,
    )?;
    let sub = |a: Point3, b: Point3| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let mut point = Vec::with_capacity(n);
    let mut vertex = Vec::with_capacity(n);
    for &q in &mesh.positions {
        let pt = p.point(q)?;
        point.push(pt);
        vertex.push(p.ent(format_args!("VERTEX_POINT('',#{pt})"))?);
    }
    // Edge: direction, vector, line, edge curve; keep the curve and direction ids.
    let mut edge_ids = Vec::with_capacity(edges.len());
    for &(a, e) in &edges {
        let d = sub(mesh.positions[e as usize], mesh.positions[a as usize]);
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if l.is_nan() || l <= 0.0 {
            return Err(bad(format!("edge ({a}, {e}) has no length")));
        }
        let dir = p.direction([d[0] / l, d[1] / l, d[2] / l])?;
        let v = p.ent(format_args!("VECTOR('',#{dir},1.)"))?;
        let line = p.ent(format_args!("LINE('',#{},#{v})", point[a as usize]))?;
        let ec = p.ent(format_args!(
            "EDGE_CURVE('',#{},#{},#{line},.T.)",
            vertex[a as usize], vertex[e as usize]
        ))?;
        edge_ids.push((ec, dir));
    }
    let o = [0.0; 3];
    let mut flux = 0.0;
    // Each triangle writes 9 entities, its face last.
    let first_face = p.next + 8;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let q = tri.map(|i| mesh.positions[i as usize]);
        let (u, v) = (sub(q[1], q[0]), sub(q[2], q[0]));
        let cr = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let l = (cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]).sqrt();
        if l.is_nan() || l <= 0.0 {
            return Err(bad(format!("triangle {t} {tri:?} is degenerate")));
        }
        let r = sub(q[0], o);
        flux += (r[0] * cr[0] + r[1] * cr[1] + r[2] * cr[2]) / 2.0;
        let normal = p.direction([cr[0] / l, cr[1] / l, cr[2] / l])?;
        let mut oe = [0u64; 3];
        let mut ref_dir = 0;
        for k in 0..3 {
            let (a, e) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(e), a.max(e));
            let idx = edge_of.get(&key).map_or(0, |x| x.0) as usize;
            let (ec, dir) = edge_ids[idx];
            if k == 0 {
                ref_dir = dir;
            }
            oe[k] = p.oriented_edge(ec, a < e)?;
        }
        let lp = p.ent(format_args!(
            "EDGE_LOOP('',(#{},#{},#{}))",
            oe[0], oe[1], oe[2]
        ))?;
        let bound = p.ent(format_args!("FACE_OUTER_BOUND('',#{lp},.T.)"))?;
        let ax = p.ent(format_args!(
            "AXIS2_PLACEMENT_3D('',#{},#{normal},#{ref_dir})",
            point[tri[0] as usize]
        ))?;
        let pl = p.ent(format_args!("PLANE('',#{ax})"))?;
        let face = p.ent(format_args!("ADVANCED_FACE('',(#{bound}),#{pl},.T.)"))?;
        if face != first_face + 9 * t as u64 {
            return Err(bad(format!(
                "face {t} has id {face}, not as laid out (a bug)"
            )));
        }
    }
    let volume = flux / 3.0;
    if volume.is_nan() || volume <= 0.0 {
        return Err(bad(format!(
            "the mesh encloses {volume} mm³: it is inside out or empty"
        )));
    }
    let nt = mesh.triangles.len() as u64;
    let entities = write_tail(&mut p, &c, (0..nt).map(|t| first_face + 9 * t))?;
    let (w, bytes, sha256) = p.w.finish();
    Ok((
        StepInfo {
            format: "STEP AP214 (ISO 10303-21)",
            solid_kind: FACETED_BREP,
            unit: "mm",
            outline: "triangles",
            solids: 1,
            shells: 1,
            faces: nt,
            edges: edges.len() as u64,
            vertices: n as u64,
            entities,
            volume_mm3: volume,
            bytes,
            sha256,
        },
        w,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(v: f64) -> String {
        R(v).to_string()
    }

    #[test]
    fn reals_follow_part_21() {
        assert_eq!(text(1.0), "1.0");
        assert_eq!(text(-0.25), "-0.25");
        assert_eq!(text(1e-7), "1.E-7");
        assert_eq!(text(1.5e-7), "1.5E-7");
        assert_eq!(text(2e20), "2.E20");
        assert_eq!(text(-0.0), "0.0");
        // Shortest round trip: reads back to the same f64.
        for v in [0.1 + 0.2, 1.6 * 3.0, -123.456_789_012_345_68, 7.5e-3] {
            let s = text(v).replace(".E", "E");
            assert_eq!(s.parse::<f64>().unwrap(), v);
        }
    }

    fn square(c: [f64; 2], half: f64, ccw: bool) -> Vec<[f64; 2]> {
        let mut v = vec![
            [c[0] - half, c[1] - half],
            [c[0] + half, c[1] - half],
            [c[0] + half, c[1] + half],
            [c[0] - half, c[1] + half],
        ];
        if !ccw {
            v.reverse();
        }
        v
    }

    fn write(prism: &Prism, centres: &[[f64; 2]]) -> Result<(StepInfo, Vec<u8>), CadError> {
        write_prism(
            prism,
            centres.iter().copied(),
            Vec::new(),
            "t.step",
            "<test>",
        )
    }

    /// A 10 × 10 × 2 block with two 2 × 2 holes: V = (100 − 8)·2 = 184 mm³ by hand.
    #[test]
    fn prism_counts_and_volume() {
        let prism = Prism {
            height: 2.0,
            outer: Outer::Polygon(square([0.0, 0.0], 5.0, true)),
            hole: square([0.0, 0.0], 1.0, false),
        };
        let (info, bytes) = write(&prism, &[[-2.0, 0.0], [2.5, 1.0]]).unwrap();
        assert_eq!(info.faces, 2 + 4 + 2 * 4);
        assert_eq!(info.edges, 3 * 4 + 2 * 3 * 4);
        assert_eq!(info.vertices, 2 * 4 + 2 * 2 * 4);
        assert!(
            (info.volume_mm3 - 184.0).abs() < 1e-12,
            "{}",
            info.volume_mm3
        );
        let s = String::from_utf8(bytes).unwrap();
        assert_eq!(s.matches("ADVANCED_FACE(").count(), 14);
        assert_eq!(s.matches("EDGE_CURVE(").count(), 36);
        assert!(s.contains("SI_UNIT(.MILLI.,.METRE.)") && s.contains(SCHEMA));
        assert_eq!(info.entities, s.matches(";\n#").count() as u64); // "DATA;\n#1" counts the first
    }

    /// The failure the module guards against: an inner wire wound counter-clockwise still gives
    /// a closed, consistent shell — of the block *plus* the hole's prism (V = (100 + 4)·2 =
    /// 208 mm³, not 192) — and the writer refuses it.
    #[test]
    fn wrong_winding_inner_wire_is_refused() {
        let wrong = Prism {
            height: 2.0,
            outer: Outer::Polygon(square([0.0, 0.0], 5.0, true)),
            hole: square([0.0, 0.0], 1.0, true),
        };
        assert!((unchecked_prism_volume(&wrong, 1) - 208.0).abs() < 1e-12);
        let e = write(&wrong, &[[0.0, 0.0]]).unwrap_err();
        match e {
            CadError::Orientation {
                signed_area_mm2, ..
            } => assert!((signed_area_mm2 - 4.0).abs() < 1e-12),
            other => panic!("expected an orientation error, got {other}"),
        }
        let right = Prism {
            hole: square([0.0, 0.0], 1.0, false),
            ..wrong.clone()
        };
        assert!((unchecked_prism_volume(&right, 1) - 192.0).abs() < 1e-12);
        assert!((write(&right, &[[0.0, 0.0]]).unwrap().0.volume_mm3 - 192.0).abs() < 1e-12);
        // A clockwise outline is refused too.
        let bad_outer = Prism {
            outer: Outer::Polygon(square([0.0, 0.0], 5.0, false)),
            ..right
        };
        assert!(matches!(
            write(&bad_outer, &[]).unwrap_err(),
            CadError::Orientation { .. }
        ));
    }

    /// Unit cube as a triangle mesh: 12 faces, 18 edges, 8 vertices, V = 1.
    #[test]
    fn faceted_cube_and_refusals() {
        let positions: Vec<Point3> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles: Vec<[u32; 3]> = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        let mesh = IndexedMesh {
            positions,
            triangles,
        };
        let (info, _) = write_faceted_step_into(&mesh, Vec::new(), "c.step", "<t>").unwrap();
        assert_eq!((info.faces, info.edges, info.vertices), (12, 18, 8));
        assert!((info.volume_mm3 - 1.0).abs() < 1e-15);
        let mut flipped = mesh.clone();
        for t in &mut flipped.triangles {
            t.swap(1, 2);
        }
        let e = write_faceted_step_into(&flipped, Vec::new(), "c.step", "<t>").unwrap_err();
        assert!(e.to_string().contains("inside out"), "{e}");
        let mut open = mesh.clone();
        open.triangles.pop();
        let e = write_faceted_step_into(&open, Vec::new(), "c.step", "<t>").unwrap_err();
        assert!(e.to_string().contains("0 times backward"), "{e}");
    }
}
