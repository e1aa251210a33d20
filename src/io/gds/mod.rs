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
//!
//! # Files
//!
//! * this file: the public API (options, input, figures, errors, [`GdsPlan`], [`write_gds`]);
//! * `cells`: the `HOLE`, `WALL` and gap cells, the AREFs of the hole runs, the 1 nm grid;
//! * `frame`: the walls layer outside the cells (slabs, convex clipping, zigzag rows);
//! * `marks`: the alignment marks and the TEXT label;
//! * `records`: the record-level streaming writer (8-byte reals, AREF splitting).
//!
//! [`HoleArray`]: crate::geometry::runs::HoleArray
//! [`HoleRuns`]: crate::geometry::runs::HoleRuns

mod cells;
mod frame;
mod marks;
mod records;

use std::io::Write;

use thiserror::Error;

use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::model::InputError;

use cells::Cell;
pub use records::{real8, real8_value};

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

impl GdsPlan {
    /// Holes the file instances.
    pub fn holes(&self) -> u64 {
        self.holes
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
