//! GDSII mask layout (`collimator.gds`): one hole cell instanced by arrays.
//!
//! # Why a hand-written writer
//!
//! The record format (Calma GDSII stream, release 6) is a flat sequence of
//! `length · type · data` records with big-endian integers and excess-64 base-16 reals; the
//! writer needs about twenty record types. The `gds21` crate builds the whole library as an
//! in-memory tree before writing, is a pre-release, and its `GdsUnits::user_unit()` accessor
//! is known to return the inverted ratio — the kind of silent factor-1000 error a mask shop
//! would only find on the wafer. A small streaming writer whose UNITS bytes are checked by
//! KLayout and gdstk in the tests (`tests/py/litho_check.py` reads back `dbu = 0.001 µm`)
//! is shorter than the workarounds, and it never holds more than one record.
//!
//! # Layout
//!
//! * **Units**: UNITS 1e-3 (database unit in user units) and 1e-9 (database unit in metres):
//!   user unit 1 µm, database unit 1 nm. Coordinates are i32 nanometres; a design whose
//!   extent does not fit (|x| > 2.147 m) is refused before anything is written.
//! * **Cells**: `HOLE` (one polygon, square or hexagon, on the holes layer), `WALL` (the
//!   cell polygon less the hole, as S trapezoids on the walls layer), `GAP_UP` / `GAP_DN`
//!   (the triangles a hexagonal row leaves open where its neighbour row has no cell),
//!   `FRAME_k` (the solid frame of one row, for rows that repeat), top cell `COLLIMATOR`.
//! * **Arrays**: every [`HoleArray`] of [`HoleRuns`] becomes AREFs of `HOLE` and of `WALL`
//!   with steps (w, 0) and (0, dj·s): rectangular arrays only; the hexagonal lattice is two
//!   families of arrays offset by half a pitch. An AREF holds at most 32767 columns and rows,
//!   so larger arrays are split. The steps are stored on the 1 nm grid; an array is also split
//!   so that the accumulated rounding of its step stays ≤ 0.5 nm, hence every instance lies
//!   within 1 nm of its exact position (e.g. the hexagonal row step 2·s = 3464.1016 nm at a
//!   2 µm pitch allows 4 rows per AREF).
//! * **Walls** (opposite mask tone) = outline less holes, as non-overlapping pieces: the
//!   `WALL` instances tile the cells of the placed holes; the rest of the outline (the
//!   *frame*) is cut into horizontal slabs at the cell-corner levels, and each slab into convex
//!   pieces left and right of the cells (Sutherland–Hodgman clipping of the convex outline),
//!   plus the open triangles of hexagonal rows. No keyhole polygon; a rectangle's frame is a
//!   handful of cells arrayed along its rows, a circle's a few convex pieces per row.
//! * **Outline**: the outline polygon (a circle within the chord tolerance, the polygon the
//!   mesh uses). Every polygon has < 8190 vertices: larger convex polygons are cut into fans.
//! * **Marks**: four alignment marks in the border (style cross, square or none, settable)
//!   and a TEXT label `name H=… w=… g=… alpha=…` on the marks layer.
//! * **Determinism**: BGNLIB/BGNSTR dates are fixed (1970-01-01 00:00:00) unless a timestamp
//!   (the build passes `SOURCE_DATE_EPOCH`) is given.
//!
//! The writer takes `impl Write` and never touches the file system. Pure: imports geometry,
//! model and units only.

use std::io::Write;

use thiserror::Error;

use crate::geometry::lattice::CellLattice;
use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::geometry::runs::HoleRuns;
use crate::model::{InputError, Lattice};

/// Largest column or row count of one AREF (the COLROW fields are signed 16-bit).
pub const MAX_AREF: u64 = 32767;
/// Largest vertex count of one polygon (the XY record of a BOUNDARY holds 8191 points,
/// the closing point included); soller stays below.
pub const MAX_POLYGON_VERTICES: usize = 8000;
/// Largest accumulated rounding of an array step, nm (each instance is within this plus the
/// 0.5 nm rounding of the array origin of its exact position).
pub const MAX_STEP_DRIFT_NM: f64 = 0.5;
/// Nanometres per millimetre (the database unit is 1 nm).
const NM_PER_MM: f64 = 1e6;

/// Errors of the GDSII writer.
#[derive(Debug, Error)]
pub enum GdsError {
    /// The design cannot be written as GDSII (coordinates do not fit, features below the grid).
    #[error(transparent)]
    Input(#[from] InputError),
    /// Writing failed.
    #[error("writing GDSII: {0}")]
    Io(#[from] std::io::Error),
}

pub use crate::model::{LayerMap, LayerSpec, LithoSettings, MarkStyle};

/// The writer's options for `settings` and a timestamp (seconds since 1970).
pub fn options(settings: &LithoSettings, timestamp: Option<i64>) -> GdsOptions {
    let s = settings;
    GdsOptions {
        layers: s.layers,
        marks: s.marks,
        mark_size: s.mark_size,
        timestamp,
    }
}

/// Options of the writer.
#[derive(Debug, Clone, PartialEq)]
pub struct GdsOptions {
    /// Layer map.
    pub layers: LayerMap,
    /// Mark style.
    pub marks: MarkStyle,
    /// Mark size (span of the cross or side of the square), mm; `None`: min(border/2, 200 µm).
    pub mark_size: Option<f64>,
    /// Timestamp of BGNLIB/BGNSTR, seconds since 1970 (UTC); `None`: 0.
    pub timestamp: Option<i64>,
}

impl Default for GdsOptions {
    fn default() -> Self {
        GdsOptions {
            layers: LayerMap::default(),
            marks: MarkStyle::Cross,
            mark_size: None,
            timestamp: None,
        }
    }
}

/// What the writer needs of the collimator.
#[derive(Debug, Clone, Copy)]
pub struct GdsInput<'a> {
    /// Design name (library name and label).
    pub name: &'a str,
    /// The placed holes.
    pub layout: &'a Layout,
    /// The outline polygon the mesh uses.
    pub outline: &'a OutlinePolygon,
    /// Border, mm.
    pub border: f64,
    /// Height H, mm (label only).
    pub height: f64,
    /// Wall g, mm.
    pub wall: f64,
    /// Collimation angle α, degrees (label only).
    pub alpha_deg: f64,
}

/// Figures of the written file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct GdsStats {
    /// Holes instanced (= the layout's count).
    pub holes: u64,
    /// AREF records.
    pub arefs: u64,
    /// SREF records.
    pub srefs: u64,
    /// BOUNDARY records.
    pub polygons: u64,
    /// Structures (cells).
    pub cells: u64,
    /// Bytes written.
    pub bytes: u64,
}

/// An array of a cell: `cols × rows` instances at `origin + c·(col_step, 0) + r·(0, row_step)`.
#[derive(Debug, Clone, Copy)]
struct Array {
    cell: usize,
    origin: [f64; 2],
    col_step: f64,
    cols: u64,
    row_step: f64,
    rows: u64,
}

#[derive(Debug, Clone)]
struct Poly {
    layer: LayerSpec,
    pts: Vec<[i32; 2]>,
}

#[derive(Debug, Clone, Default)]
struct Cell {
    name: String,
    polys: Vec<Poly>,
    arrays: Vec<Array>,
}

/// A resolved mask layout, every coordinate checked to fit i32 nanometres; [`GdsPlan::write`]
/// streams it.
#[derive(Debug, Clone)]
pub struct GdsPlan {
    libname: String,
    timestamp: [i16; 6],
    /// Children first; the last is the top cell.
    cells: Vec<Cell>,
    holes: u64,
    label: Label,
}

/// The TEXT label: string, position (nm), height (µm), layer.
type Label = (String, [i32; 2], f64, LayerSpec);

const HOLE: usize = 0;
const WALL: usize = 1;
const GAP_UP: usize = 2;
const GAP_DN: usize = 3;

fn nm(v: f64) -> f64 {
    v * NM_PER_MM
}

fn to_i32(field: &str, mm: f64) -> Result<i32, InputError> {
    let v = nm(mm).round();
    if v.is_finite() && v.abs() <= f64::from(i32::MAX) {
        Ok(v as i32)
    } else {
        Err(InputError::new(
            field,
            crate::units::format_length(mm),
            "does not fit the GDSII i32 coordinates at the 1 nm database unit (|x| ≤ 2147.48 mm)",
        ))
    }
}

fn round_pts(field: &str, pts: &[[f64; 2]]) -> Result<Vec<[i32; 2]>, InputError> {
    let mut out: Vec<[i32; 2]> = Vec::with_capacity(pts.len());
    for p in pts {
        let q = [to_i32(field, p[0])?, to_i32(field, p[1])?];
        if out.last() != Some(&q) {
            out.push(q);
        }
    }
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    Ok(out)
}

/// Twice the signed area of an integer polygon.
fn area2(p: &[[i32; 2]]) -> i128 {
    (0..p.len())
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            i128::from(a[0]) * i128::from(b[1]) - i128::from(b[0]) * i128::from(a[1])
        })
        .sum()
}

/// Keeps the part of a convex polygon with `n·p ≤ c`.
fn clip(poly: &[[f64; 2]], n: [f64; 2], c: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    let f = |p: &[f64; 2]| n[0] * p[0] + n[1] * p[1] - c;
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (fp, fq) = (f(&p), f(&q));
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// Keeps the part of `poly` left (`left = true`) or right of the upward line through
/// `(xb, y0)` and `(xt, y1)`.
fn clip_side(poly: &[[f64; 2]], xb: f64, y0: f64, xt: f64, y1: f64, left: bool) -> Vec<[f64; 2]> {
    let (dx, dy) = (xt - xb, y1 - y0);
    let (n, c) = ([dy, -dx], dy * xb - dx * y0);
    if left {
        clip(poly, n, c)
    } else {
        clip(poly, [-n[0], -n[1]], -c)
    }
}

fn slab(poly: &[[f64; 2]], y0: f64, y1: f64) -> Vec<[f64; 2]> {
    clip(&clip(poly, [0.0, -1.0], -y0), [0.0, 1.0], y1)
}

impl Cell {
    fn named(name: &str) -> Cell {
        Cell {
            name: name.to_string(),
            ..Cell::default()
        }
    }

    /// Adds a convex polygon (mm, relative to `reference`), cut into fans of at most
    /// [`MAX_POLYGON_VERTICES`] vertices; slivers that vanish on the 1 nm grid are dropped.
    fn add_convex(
        &mut self,
        layer: LayerSpec,
        pts: &[[f64; 2]],
        reference: [f64; 2],
    ) -> Result<(), InputError> {
        let local: Vec<[f64; 2]> = pts
            .iter()
            .map(|p| [p[0] - reference[0], p[1] - reference[1]])
            .collect();
        let q = round_pts("collimator.outline", &local)?;
        if q.len() < 3 || area2(&q) == 0 {
            return Ok(());
        }
        if q.len() <= MAX_POLYGON_VERTICES {
            self.polys.push(Poly { layer, pts: q });
            return Ok(());
        }
        let step = MAX_POLYGON_VERTICES - 2;
        let mut k = 1;
        while k + 1 < q.len() {
            let end = (k + step).min(q.len() - 1);
            let mut fan = vec![q[0]];
            fan.extend_from_slice(&q[k..=end]);
            self.polys.push(Poly { layer, pts: fan });
            k = end;
        }
        Ok(())
    }
}

/// Frame content of one row unit: convex pieces and runs of open triangles (absolute, mm).
#[derive(Debug, Default)]
struct Unit {
    pieces: Vec<Vec<[f64; 2]>>,
    gaps: Vec<Array>,
}

/// A row's holes as half-pitch indices of the first and last centre.
type Run = Option<(i64, i64)>;

impl GdsPlan {
    /// Resolves the layout: every cell, array and polygon, all coordinates checked.
    pub fn new(input: &GdsInput, opts: &GdsOptions) -> Result<GdsPlan, GdsError> {
        let layout = input.layout;
        let lat = layout.lattice;
        let runs = HoleRuns::from_layout(layout);
        let (w, a, g) = (lat.pitch, lat.hole, input.wall);
        for (field, v) in [("collimator.wall", g), ("collimator.pitch", a)] {
            if nm(v) < 2.0 {
                return Err(InputError::new(
                    field,
                    crate::units::format_length(v),
                    "the GDSII database unit is 1 nm: walls and holes must be at least 2 nm",
                )
                .into());
            }
        }
        // Every placed cell must lie inside the outline polygon for the walls layer to be the
        // outline less the holes: the border must cover the cell's reach beyond its hole.
        let reach = match lat.kind {
            Lattice::Square => g / std::f64::consts::SQRT_2,
            Lattice::Hexagonal => g / 3f64.sqrt(),
        };
        let sagitta = match input.outline {
            OutlinePolygon::Circle { sagitta, .. } => *sagitta,
            OutlinePolygon::Rectangle { .. } => 0.0,
        };
        if input.border < reach + sagitta {
            return Err(InputError::new(
                "collimator.border",
                crate::units::format_length(input.border),
                format!(
                    "the GDSII walls layer needs every cell inside the outline: the border must be at least {} (cell corner beyond its hole{})",
                    crate::units::format_length(reach + sagitta),
                    if sagitta > 0.0 { " plus the outline's sagitta" } else { "" }
                ),
            )
            .into());
        }
        let outline = outline_points(input.outline);
        let extent = outline
            .iter()
            .map(|p| p[0].abs().max(p[1].abs()))
            .fold(0.0, f64::max)
            + 2.0 * w;
        to_i32("collimator.outline", extent)?;

        let layers = opts.layers;
        let mut cells: Vec<Cell> = ["HOLE", "WALL", "GAP_UP", "GAP_DN"]
            .iter()
            .map(|n| Cell::named(n))
            .collect();
        let hole = lat.polygon_offsets(a);
        let cellp = lat.polygon_offsets(w);
        cells[HOLE].add_convex(layers.holes, &hole, [0.0, 0.0])?;
        let sides = hole.len();
        for k in 0..sides {
            let k1 = (k + 1) % sides;
            let trap = [hole[k], cellp[k], cellp[k1], hole[k1]];
            cells[WALL].add_convex(layers.walls, &trap, [0.0, 0.0])?;
        }
        let r = w / 3f64.sqrt();
        if lat.kind == Lattice::Hexagonal {
            cells[GAP_UP].add_convex(
                layers.walls,
                &[[0.0, -r], [w, -r], [w / 2.0, -r / 2.0]],
                [0.0, 0.0],
            )?;
            cells[GAP_DN].add_convex(
                layers.walls,
                &[[w / 2.0, r / 2.0], [w, r], [0.0, r]],
                [0.0, 0.0],
            )?;
        }

        let mut top = Cell::named("COLLIMATOR");
        let row_step = runs.row_step();
        for arr in &runs.arrays {
            for cell in [HOLE, WALL] {
                top.arrays.push(Array {
                    cell,
                    origin: runs.origin(arr),
                    col_step: w,
                    cols: arr.cols,
                    row_step,
                    rows: arr.rows,
                });
            }
        }
        frame(
            &lat,
            layout,
            input.outline,
            &outline,
            layers.walls,
            &mut cells,
            &mut top,
        )?;
        top.add_convex(layers.outline, &outline, [0.0, 0.0])?;
        let label = marks(input, opts, &mut top)?;
        cells.push(top);
        Ok(GdsPlan {
            libname: ascii_name(input.name),
            timestamp: timestamp(opts.timestamp),
            cells,
            holes: runs.holes,
            label,
        })
    }

    /// Holes the file instances.
    pub fn holes(&self) -> u64 {
        self.holes
    }

    /// Streams the library into `out`.
    pub fn write<W: Write>(&self, out: W) -> Result<GdsStats, GdsError> {
        let mut w = Records {
            out,
            bytes: 0,
            buf: Vec::with_capacity(64),
        };
        let mut stats = GdsStats {
            holes: self.holes,
            ..GdsStats::default()
        };
        w.rec(0x0002, &600i16.to_be_bytes())?; // HEADER, release 6
        let mut t = Vec::new();
        for _ in 0..2 {
            for v in self.timestamp {
                t.extend_from_slice(&v.to_be_bytes());
            }
        }
        w.rec(0x0102, &t)?; // BGNLIB
        w.rec(0x0206, &pad(&self.libname))?; // LIBNAME
        let mut u = real8(1e-3).to_vec();
        u.extend_from_slice(&real8(1e-9));
        w.rec(0x0305, &u)?; // UNITS
        let last = self.cells.len() - 1;
        for (ci, cell) in self.cells.iter().enumerate() {
            if cell.polys.is_empty() && cell.arrays.is_empty() && ci != last {
                continue;
            }
            stats.cells += 1;
            w.rec(0x0502, &t)?; // BGNSTR
            w.rec(0x0606, &pad(&cell.name))?; // STRNAME
            for p in &cell.polys {
                w.boundary(p)?;
                stats.polygons += 1;
            }
            for a in &cell.arrays {
                let name = &self.cells[a.cell].name;
                let (arefs, srefs) = w.array(name, a)?;
                stats.arefs += arefs;
                stats.srefs += srefs;
            }
            if ci == last {
                let (text, at, size, layer) = &self.label;
                w.text(text, *at, *size, *layer)?;
            }
            w.rec(0x0700, &[])?; // ENDSTR
        }
        w.rec(0x0400, &[])?; // ENDLIB
        w.out.flush()?;
        stats.bytes = w.bytes;
        Ok(stats)
    }
}

/// Writes `collimator.gds` for `input` into `out` (resolve, then stream).
pub fn write_gds<W: Write>(
    input: &GdsInput,
    opts: &GdsOptions,
    out: W,
) -> Result<GdsStats, GdsError> {
    GdsPlan::new(input, opts)?.write(out)
}

fn outline_points(o: &OutlinePolygon) -> Vec<[f64; 2]> {
    match o {
        OutlinePolygon::Rectangle { width, depth, .. } => {
            let (x, y) = (width / 2.0, depth / 2.0);
            vec![[-x, -y], [x, -y], [x, y], [-x, y]]
        }
        OutlinePolygon::Circle { vertices, .. } => vertices.clone(),
    }
}

/// The frame (outline less the placed cells) as convex pieces and open triangles.
fn frame(
    lat: &CellLattice,
    layout: &Layout,
    shape: &OutlinePolygon,
    outline: &[[f64; 2]],
    walls: LayerSpec,
    cells: &mut Vec<Cell>,
    top: &mut Cell,
) -> Result<(), InputError> {
    let Some((j0, j1)) = layout
        .rows
        .first()
        .zip(layout.rows.last())
        .map(|(f, l)| (f.j, l.j))
    else {
        top.add_convex(walls, outline, [0.0, 0.0])?;
        return Ok(());
    };
    let w = lat.pitch;
    let hex = lat.kind == Lattice::Hexagonal;
    let r = w / 3f64.sqrt();
    let yc = |j: i64| lat.centre(0, j)[1];
    // Abscissa of half-pitch index X (X = 2i + row parity on the hexagonal lattice, 2i on
    // the square one).
    let x_of = |x: i64| lat.origin[0] + x as f64 * w / 2.0;
    let run = |j: i64| -> Run {
        layout.row(j).map(|row| {
            let p = if hex { j.rem_euclid(2) } else { 0 };
            (2 * row.holes.0 + p, 2 * row.holes.1 + p)
        })
    };
    let half = if hex { r } else { w / 2.0 };
    let (y_lo, y_hi) = (yc(j0) - half, yc(j1) + half);
    top.add_convex(walls, &clip(outline, [0.0, 1.0], y_lo), [0.0, 0.0])?;
    top.add_convex(walls, &clip(outline, [0.0, -1.0], -y_hi), [0.0, 0.0])?;

    let rect_slab = |unit: &mut Unit, j: i64, y0: f64, y1: f64| {
        let band = slab(outline, y0, y1);
        match run(j) {
            Some((x0, x1)) => {
                let (l, rr) = (x_of(x0 - 1), x_of(x1 + 1));
                unit.pieces.push(clip_side(&band, l, y0, l, y1, true));
                unit.pieces.push(clip_side(&band, rr, y0, rr, y1, false));
            }
            None => unit.pieces.push(band),
        }
    };
    let unit_of = |j: i64| -> Unit {
        let mut unit = Unit::default();
        if !hex {
            rect_slab(&mut unit, j, yc(j) - w / 2.0, yc(j) + w / 2.0);
            return unit;
        }
        if j >= j0 {
            rect_slab(&mut unit, j, yc(j) - r / 2.0, yc(j) + r / 2.0);
        }
        let here = if j >= j0 { run(j) } else { None };
        zigzag(&mut unit, here, run(j + 1), yc(j), r, w, &x_of, outline);
        unit
    };
    let key = |j: i64| -> (Run, Run, Option<i64>) {
        let next = if hex { run(j + 1) } else { None };
        let here = if j >= j0 { run(j) } else { None };
        let at = match shape {
            OutlinePolygon::Rectangle { .. } => None,
            OutlinePolygon::Circle { .. } => Some(j),
        };
        (here, next, at)
    };
    let dj: i64 = if hex { 2 } else { 1 };
    let first = if hex { j0 - 1 } else { j0 };
    // Group units j, j + dj, … with the same key (translation copies on a rectangle).
    let mut groups: Vec<(i64, u64)> = Vec::new();
    let mut open: Vec<Option<(i64, u64)>> = vec![None; dj as usize];
    for j in first..=j1 {
        let class = (j - first).rem_euclid(dj) as usize;
        let extends = open[class].is_some_and(|(s, n)| s + n as i64 * dj == j && key(s) == key(j));
        if extends {
            if let Some((_, n)) = open[class].as_mut() {
                *n += 1;
            }
        } else {
            if let Some(g) = open[class].take() {
                groups.push(g);
            }
            open[class] = Some((j, 1));
        }
    }
    groups.extend(open.into_iter().flatten());
    groups.sort();
    for (start, n) in groups {
        let unit = unit_of(start);
        if n == 1 {
            for p in &unit.pieces {
                top.add_convex(walls, p, [0.0, 0.0])?;
            }
            top.arrays.extend(unit.gaps);
            continue;
        }
        let reference = [0.0, yc(start)];
        let mut cell = Cell::named(&format!("FRAME_{}", cells.len() - GAP_DN));
        for p in &unit.pieces {
            cell.add_convex(walls, p, reference)?;
        }
        for g in unit.gaps {
            cell.arrays.push(Array {
                origin: [g.origin[0] - reference[0], g.origin[1] - reference[1]],
                ..g
            });
        }
        cells.push(cell);
        top.arrays.push(Array {
            cell: cells.len() - 1,
            origin: reference,
            col_step: w,
            cols: 1,
            row_step: dj as f64 * lat.row_spacing(),
            rows: n,
        });
    }
    Ok(())
}

/// The zigzag slab between hexagonal row j (below, centres `a`) and row j + 1 (above,
/// centres `b`), in half-pitch indices: pieces left and right of the cells, the open
/// triangles of each row where the other has no cell, and the trapezoid between two
/// disjoint runs.
#[allow(clippy::too_many_arguments)]
fn zigzag(
    unit: &mut Unit,
    a: Run,
    b: Run,
    ycj: f64,
    r: f64,
    w: f64,
    x_of: &dyn Fn(i64) -> f64,
    outline: &[[f64; 2]],
) {
    let (y0, y1) = (ycj + r / 2.0, ycj + r);
    let band = slab(outline, y0, y1);
    // Leftmost and rightmost cell edges (bottom x, top x): a row-j cell X spans
    // [X − 1, X + 1] at the bottom and X at the top, a row-(j+1) cell the reverse.
    let (left, right) = match (a, b) {
        (None, None) => {
            unit.pieces.push(band);
            return;
        }
        (Some((a0, a1)), None) => ((x_of(a0 - 1), x_of(a0)), (x_of(a1 + 1), x_of(a1))),
        (None, Some((b0, b1))) => ((x_of(b0), x_of(b0 - 1)), (x_of(b1), x_of(b1 + 1))),
        (Some((a0, a1)), Some((b0, b1))) => (
            if b0 < a0 {
                (x_of(b0), x_of(b0 - 1))
            } else {
                (x_of(a0 - 1), x_of(a0))
            },
            if b1 > a1 {
                (x_of(b1), x_of(b1 + 1))
            } else {
                (x_of(a1 + 1), x_of(a1))
            },
        ),
    };
    unit.pieces
        .push(clip_side(&band, left.0, y0, left.1, y1, true));
    unit.pieces
        .push(clip_side(&band, right.0, y0, right.1, y1, false));
    let yc_next = ycj + 1.5 * r;
    // Open triangles of run `own` (between centres X and X + 2) where X + 1 is not in `other`.
    let mut open_runs = |own: (i64, i64), other: Run, cell: usize, yref: f64| {
        let (o0, o1) = own;
        let mut push = |from: i64, to: i64| {
            if to >= from {
                unit.gaps.push(Array {
                    cell,
                    origin: [x_of(from), yref],
                    col_step: w,
                    cols: ((to - from) / 2 + 1) as u64,
                    row_step: 3.0 * r,
                    rows: 1,
                });
            }
        };
        match other {
            None => push(o0, o1 - 2),
            Some((p0, p1)) => {
                // X + 1 < p0, X of own parity.
                push(o0, (o1 - 2).min(p0 - 3));
                // X + 1 > p1: the first X ≥ p1 + 1 of own parity.
                let mut s = (p1 + 1).max(o0);
                if (s - o0).rem_euclid(2) != 0 {
                    s += 1;
                }
                push(s, o1 - 2);
            }
        }
    };
    if let Some(ra) = a {
        open_runs(ra, b, GAP_DN, ycj);
    }
    if let Some(rb) = b {
        open_runs(rb, a, GAP_UP, yc_next);
    }
    if let (Some((a0, a1)), Some((b0, b1))) = (a, b) {
        if a1 + 1 < b0 {
            unit.pieces.push(vec![
                [x_of(a1 + 1), y0],
                [x_of(b0), y0],
                [x_of(b0 - 1), y1],
                [x_of(a1), y1],
            ]);
        } else if b1 + 1 < a0 {
            unit.pieces.push(vec![
                [x_of(b1), y0],
                [x_of(a0 - 1), y0],
                [x_of(a0), y1],
                [x_of(b1 + 1), y1],
            ]);
        }
    }
}

/// Alignment marks and the label; returns the label record.
fn marks(input: &GdsInput, opts: &GdsOptions, top: &mut Cell) -> Result<Label, InputError> {
    let b = input.border;
    let size = opts.mark_size.unwrap_or((b / 2.0).min(0.2));
    if !(size.is_finite() && size > 0.0 && size <= b) {
        return Err(InputError::new(
            "litho.marks.size",
            crate::units::format_length(size),
            format!(
                "must be positive and at most the border ({})",
                crate::units::format_length(b)
            ),
        ));
    }
    let (centres, label_at): (Vec<[f64; 2]>, [f64; 2]) = match input.outline {
        OutlinePolygon::Rectangle { width, depth, .. } => {
            let (x, y) = (width / 2.0 - b / 2.0, depth / 2.0 - b / 2.0);
            (vec![[-x, -y], [x, -y], [x, y], [-x, y]], [0.0, -y])
        }
        OutlinePolygon::Circle { inradius, .. } => {
            let q = (inradius - b / 2.0) / std::f64::consts::SQRT_2;
            (
                vec![[-q, -q], [q, -q], [q, q], [-q, q]],
                [0.0, -(inradius - b / 2.0)],
            )
        }
    };
    let h = size / 2.0;
    let t = size / 10.0;
    let layer = opts.layers.marks;
    for c in centres {
        match opts.marks {
            MarkStyle::None => {}
            MarkStyle::Square => {
                top.add_convex(layer, &[[-h, -h], [h, -h], [h, h], [-h, h]], [-c[0], -c[1]])?
            }
            MarkStyle::Cross => {
                let cross = [
                    [t, -h],
                    [t, -t],
                    [h, -t],
                    [h, t],
                    [t, t],
                    [t, h],
                    [-t, h],
                    [-t, t],
                    [-h, t],
                    [-h, -t],
                    [-t, -t],
                    [-t, -h],
                ];
                let pts: Vec<[f64; 2]> = cross.iter().map(|p| [p[0] + c[0], p[1] + c[1]]).collect();
                let q = round_pts("litho.marks.size", &pts)?;
                top.polys.push(Poly { layer, pts: q });
            }
        }
    }
    let um = |mm: f64| crate::units::sig(mm * 1e3, 6);
    let text = format!(
        "{} H={}um w={}um g={}um alpha={}deg",
        ascii_name(input.name),
        um(input.height),
        um(input.layout.lattice.pitch),
        um(input.wall),
        crate::units::sig(input.alpha_deg, 6)
    );
    let at = [
        to_i32("litho.label", label_at[0])?,
        to_i32("litho.label", label_at[1])?,
    ];
    // Text height about a third of the border, in µm (MAG is in user units).
    Ok((text, at, (b / 3.0 * 1e3).max(1e-3), layer))
}

fn ascii_name(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_graphic() { c } else { '_' })
        .collect()
}

fn timestamp(epoch: Option<i64>) -> [i16; 6] {
    use chrono::{Datelike, Timelike};
    let t = chrono::DateTime::from_timestamp(epoch.unwrap_or(0), 0)
        .unwrap_or(chrono::DateTime::UNIX_EPOCH);
    let c = |v: u32| i16::try_from(v).unwrap_or(0);
    [
        i16::try_from(t.year()).unwrap_or(1970),
        c(t.month()),
        c(t.day()),
        c(t.hour()),
        c(t.minute()),
        c(t.second()),
    ]
}

/// A string record's payload: ASCII, padded with NUL to an even length.
fn pad(s: &str) -> Vec<u8> {
    let mut v = s.as_bytes().to_vec();
    if v.len() % 2 == 1 {
        v.push(0);
    }
    v
}

/// GDSII 8-byte real: sign, excess-64 base-16 exponent, 56-bit mantissa.
pub fn real8(x: f64) -> [u8; 8] {
    if x == 0.0 || !x.is_finite() {
        return [0; 8];
    }
    let sign = if x < 0.0 { 0x80u8 } else { 0 };
    let mut m = x.abs();
    let mut e: i32 = 64;
    while m >= 1.0 {
        m /= 16.0;
        e += 1;
    }
    while m < 1.0 / 16.0 {
        m *= 16.0;
        e -= 1;
    }
    let mant = (m * 2f64.powi(56)).round() as u64;
    let mut out = [0u8; 8];
    out[0] = sign | (e.clamp(0, 127) as u8);
    out[1..].copy_from_slice(&mant.to_be_bytes()[1..]);
    out
}

/// Decodes a GDSII 8-byte real (for tests and readers).
pub fn real8_value(b: [u8; 8]) -> f64 {
    let sign = if b[0] & 0x80 != 0 { -1.0 } else { 1.0 };
    let e = i32::from(b[0] & 0x7f) - 64;
    let mut m = [0u8; 8];
    m[1..].copy_from_slice(&b[1..]);
    sign * u64::from_be_bytes(m) as f64 / 2f64.powi(56) * 16f64.powi(e)
}

struct Records<W: Write> {
    out: W,
    bytes: u64,
    buf: Vec<u8>,
}

impl<W: Write> Records<W> {
    fn rec(&mut self, kind: u16, data: &[u8]) -> std::io::Result<()> {
        let len = u16::try_from(4 + data.len())
            .map_err(|_| std::io::Error::other("GDSII record longer than 65535 bytes"))?;
        self.buf.clear();
        self.buf.extend_from_slice(&len.to_be_bytes());
        self.buf.extend_from_slice(&kind.to_be_bytes());
        self.buf.extend_from_slice(data);
        self.out.write_all(&self.buf)?;
        self.bytes += self.buf.len() as u64;
        Ok(())
    }

    fn xy(&mut self, pts: &[[i32; 2]]) -> std::io::Result<()> {
        let mut d = Vec::with_capacity(8 * pts.len());
        for p in pts {
            d.extend_from_slice(&p[0].to_be_bytes());
            d.extend_from_slice(&p[1].to_be_bytes());
        }
        self.rec(0x1003, &d)
    }

    fn layer(&mut self, l: LayerSpec, datatype_kind: u16) -> std::io::Result<()> {
        self.rec(0x0D02, &l.layer.to_be_bytes())?;
        self.rec(datatype_kind, &l.datatype.to_be_bytes())
    }

    fn boundary(&mut self, p: &Poly) -> std::io::Result<()> {
        self.rec(0x0800, &[])?;
        self.layer(p.layer, 0x0E02)?;
        let mut pts = p.pts.clone();
        pts.push(p.pts[0]);
        self.xy(&pts)?;
        self.rec(0x1100, &[])
    }

    /// Writes an array as AREFs (split at [`MAX_AREF`] and at the step-drift bound) or an
    /// SREF for a single instance. Returns (arefs, srefs).
    fn array(&mut self, name: &str, a: &Array) -> Result<(u64, u64), GdsError> {
        let limit = |step: f64| -> (i64, u64) {
            let s = nm(step);
            let q = s.round();
            let drift = (s - q).abs();
            let n = if drift > 0.0 {
                ((MAX_STEP_DRIFT_NM / drift).floor() as u64).clamp(1, MAX_AREF)
            } else {
                MAX_AREF
            };
            (q as i64, n)
        };
        let (cs, max_c) = limit(a.col_step);
        let (rs, max_r) = limit(a.row_step);
        let (mut arefs, mut srefs) = (0, 0);
        let sname = pad(name);
        let mut r0 = 0;
        while r0 < a.rows {
            let nr = (a.rows - r0).min(max_r);
            let mut c0 = 0;
            while c0 < a.cols {
                let nc = (a.cols - c0).min(max_c);
                let ox = a.origin[0] + c0 as f64 * a.col_step;
                let oy = a.origin[1] + r0 as f64 * a.row_step;
                let o = [
                    to_i32("collimator.outline", ox)?,
                    to_i32("collimator.outline", oy)?,
                ];
                let fit = |v: i64| {
                    i32::try_from(v).map_err(|_| {
                        InputError::new(
                            "collimator.outline",
                            format!("{v} nm"),
                            "an array corner does not fit the GDSII i32 coordinates",
                        )
                    })
                };
                if nc == 1 && nr == 1 {
                    self.rec(0x0A00, &[])?; // SREF
                    self.rec(0x1206, &sname)?;
                    self.xy(&[o])?;
                    self.rec(0x1100, &[])?;
                    srefs += 1;
                } else {
                    let p2 = [fit(i64::from(o[0]) + nc as i64 * cs)?, o[1]];
                    let p3 = [o[0], fit(i64::from(o[1]) + nr as i64 * rs)?];
                    self.rec(0x0B00, &[])?; // AREF
                    self.rec(0x1206, &sname)?;
                    let mut cr = (nc as i16).to_be_bytes().to_vec();
                    cr.extend_from_slice(&(nr as i16).to_be_bytes());
                    self.rec(0x1302, &cr)?; // COLROW
                    self.xy(&[o, p2, p3])?;
                    self.rec(0x1100, &[])?;
                    arefs += 1;
                }
                c0 += nc;
            }
            r0 += nr;
        }
        Ok((arefs, srefs))
    }

    fn text(&mut self, s: &str, at: [i32; 2], size_um: f64, l: LayerSpec) -> std::io::Result<()> {
        self.rec(0x0C00, &[])?; // TEXT
        self.layer(l, 0x1602)?; // TEXTTYPE
        self.rec(0x1701, &0x0005u16.to_be_bytes())?; // PRESENTATION: middle, centre
        self.rec(0x1A01, &0u16.to_be_bytes())?; // STRANS
        self.rec(0x1B05, &real8(size_um))?; // MAG
        self.xy(&[at])?;
        let mut t = s.as_bytes().to_vec();
        t.truncate(512);
        if t.len() % 2 == 1 {
            t.push(0);
        }
        self.rec(0x1906, &t)?; // STRING
        self.rec(0x1100, &[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real8_round_trips_the_units() {
        for x in [1e-3, 1e-9, 1.0, 0.5, 123.456, -2.25, 1e-12] {
            let v = real8_value(real8(x));
            assert!((v - x).abs() <= 1e-15 * x.abs(), "{x} -> {v}");
        }
        // 1e-3 in GDSII real: exponent 0x3E (16^-2), mantissa 0.256 × 2^56.
        assert_eq!(real8(1e-3)[0], 0x3E);
        assert_eq!(real8(1.0), [0x41, 0x10, 0, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn clip_keeps_the_half_plane() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let left = clip_side(&sq, 1.0, 0.0, 1.0, 2.0, true);
        let area: f64 = (0..left.len())
            .map(|k| {
                let (p, q) = (left[k], left[(k + 1) % left.len()]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 2.0).abs() < 1e-12);
        assert!(left.iter().all(|p| p[0] <= 1.0 + 1e-12));
    }
}
