//! STEP (ISO 10303-21 exchange structure, AP214 `AUTOMOTIVE_DESIGN` schema), millimetres.
//!
//! # What is written
//!
//! * [`write_instanced`] (`--format step`): the plate as a two-level **instanced assembly**
//!   ([`assembly`]): one cell solid placed along each distinct row, the rows placed in the
//!   plate, plus one rim solid; a bent square lattice in a rectangle as one bent cell per
//!   column placed along the bend axis. CAD kernels heal each distinct solid once, so it
//!   opens in seconds at any hole count; the solids touch, so volume and mass are exact but
//!   the summed surface area counts the internal walls twice.
//! * [`write_step`] (`--format step-solid`, one body for booleans and areas): the flat plate as an **exact B-rep** ([`prism`], on the clipped cell
//!   complex of [`cells`], whose plane geometry is in `outline.rs`; the entities are written
//!   by `faces.rs`): the outline swept along +z by H less one prism per placed hole
//!   (the hole polygons of [`crate::geometry::Plate::layout`], bit for bit), with the top and
//!   bottom split along the lattice's cell edges so that no face holds more than
//!   [`prism::GROUP`]² inner wires, which keeps a CAD kernel's import from growing as N² (the
//!   README gives OpenCascade's times, and [`prism`] what they are spent on). A
//!   rectangle outline is its four exact sides; a **circle outline is a true circle**
//!   (`CIRCLE` edges on one `CYLINDRICAL_SURFACE`), not the chord-tolerance polygon of the
//!   mesh, so CAD tools see the design's cylinder and its volume is π·R²·H less the holes.
//!   A **bent** plate with a square lattice in a rectangle outline is the same complex carried
//!   through the bend map, still exact ([`bent`]): the LC and scene sides are the two
//!   `CYLINDRICAL_SURFACE`s of radii |r| and |r + H|, walls along y are radial planes, walls
//!   along x planes perpendicular to the axis, edges `CIRCLE` arcs and `LINE`s.
//! * [`write_faceted_step`]: any closed, consistently oriented triangle mesh as a **faceted
//!   B-rep** ([`faceted`]): what bent hexagonal lattices and bent circle outlines get, whose
//!   oblique walls are helicoids (not planes, cylinders or rational surfaces; see [`bent`]).
//!   [`has_exact_brep`] says which writer a plate needs.
//!
//! The single solids are an `ADVANCED_BREP_SHAPE_REPRESENTATION` holding one
//! `MANIFOLD_SOLID_BREP` whose `CLOSED_SHELL` lists the faces, in a representation context
//! whose length unit is
//! `SI_UNIT(.MILLI.,.METRE.)`, attached to a minimal AP214 product structure
//! (`PRODUCT` → `PRODUCT_DEFINITION` → `PRODUCT_DEFINITION_SHAPE` →
//! `SHAPE_DEFINITION_REPRESENTATION`); [`part21`] spells the entities.
//!
//! The writers take any [`std::io::Write`] and give it back unflushed; they never create,
//! stage or rename files (the build's staging step does).
//!
//! # Why our own STEP writer
//!
//! truck (`builder::tsweep` + `truck-stepio`) can build the plate (the tests use truck-stepio's
//! reader as an independent cross-check, and the benchmark times tsweep), but it is not the
//! product path: it keeps the
//! whole solid and the whole file text in memory (69 MB of text for 100 × 100 holes, so
//! gigabytes for the millions of holes the mesh pipeline handles), writes `FACE_SURFACE`
//! entities under the schema name `ISO-10303-042` rather than AP214's `ADVANCED_FACE` under
//! `AUTOMOTIVE_DESIGN`, and stamps the wall-clock time into the header, which breaks
//! byte-identical output. The writers here stream entity by entity; what they keep is the
//! maps from corner and edge keys to entity ids and the list of face ids, tens of bytes per
//! hole, never the text.

pub mod assembly;
pub mod bent;
pub mod cells;
mod faces;
pub mod faceted;
mod outline;
pub mod part21;
pub mod prism;

use std::io::Write;

use serde::Serialize;

use crate::geometry::Plate;
use crate::mesh::IndexedMesh;
use crate::model::Outline;

/// The `FILE_SCHEMA` of every file: AP214 (automotive design), IS edition.
pub const SCHEMA: &str = "AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }";

/// Relative tolerance of the writer's own volume check.
pub const VOLUME_REL_TOL: f64 = 1e-9;

/// The kind of solid written for a flat plate.
pub const EXACT_BREP: &str = "exact B-rep";
/// The kind of solid written from a triangle mesh.
pub const FACETED_BREP: &str = "faceted B-rep";

/// The structure of a file holding one solid (`--format step-solid`).
pub const SINGLE_SOLID: &str = "single solid";
/// The structure of an instanced assembly (`--format step`).
pub const ASSEMBLY: &str =
    "assembly of touching solids: one cell solid placed in rows, plus the rim";
/// The structure of a bent plate's instanced assembly (`--format step`).
pub const BENT_ASSEMBLY: &str = "assembly of touching solids: one bent cell solid per column \
     placed along the bend axis, plus the rim";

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
    /// [`SINGLE_SOLID`] or [`ASSEMBLY`].
    pub structure: &'static str,
    /// Solids once the assembly is expanded: 1, or the cell instances plus the rim.
    pub solids: u64,
    /// Shells (`CLOSED_SHELL`) written: 1, or 2 (the cell's and the rim's).
    pub shells: u64,
    /// Placements of the cell solid (0 for a single solid).
    pub cell_instances: u64,
    /// Distinct row products, or a bent plate's column products (0 for a single solid).
    pub row_products: u64,
    /// Faces (`ADVANCED_FACE`) written (an assembly's cell faces once, not per instance).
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

/// Writes the exact B-rep of a plate into `out`, whose `FILE_NAME` is `file_name`; I/O
/// errors name `path`. Returns what was written and the writer (not flushed).
///
/// A flat plate, or a bent one for which [`has_exact_brep`] holds (a square lattice in a
/// rectangle, [`bent`]); any other bent plate is refused ([`StepError::Geometry`]): write its
/// mesh with [`write_faceted_step`].
pub fn write_step<W: Write>(
    plate: &Plate,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    if !has_exact_brep(plate) {
        return Err(StepError::Geometry {
            format: "STEP",
            reason: "a bent plate with hexagonal holes or a circle outline has no exact B-rep \
                     in planes and cylinders (its walls are helicoids); write its faceted B-rep"
                .into(),
        });
    }
    prism::write_profile(&prism::Profile::of_plate(plate), out, file_name, path)
}

/// True when `plate` has an instanced assembly ([`write_instanced`]): the same plates as
/// [`has_exact_brep`] (flat, or a bent square lattice in a rectangle).
pub fn has_assembly(plate: &Plate) -> bool {
    has_exact_brep(plate)
}

/// Writes the instanced assembly of `plate` (what `--format step` writes): flat,
/// [`assembly::write_assembly`]; bent, [`assembly::write_bent_assembly`]. A plate without one
/// ([`has_assembly`]) is refused ([`StepError::Geometry`]).
pub fn write_instanced<W: Write>(
    plate: &Plate,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    if plate.bend().is_some() {
        assembly::write_bent_assembly(plate, out, file_name, path)
    } else {
        assembly::write_assembly(&plate.placement(), out, file_name, path)
    }
}

/// True when [`write_step`] writes `plate` exactly: flat, or bent with a square lattice in a
/// rectangle outline ([`bent::exact_bend`]).
pub fn has_exact_brep(plate: &Plate) -> bool {
    plate.bend().is_none() || bent::exact_bend(plate).is_some()
}

/// The volume of the exact solid [`write_step`] writes: the outline's true area (π·R² for a
/// circle, not the mesh's inscribed polygon) less the holes, times H, and for a bent plate
/// times 1 + H/(2r) (the bend keeps arc length on the LC side), mm³.
pub fn exact_volume(plate: &Plate) -> f64 {
    let outline = match plate.spec().outline {
        Outline::Circle { diameter } => std::f64::consts::PI * diameter * diameter / 4.0,
        Outline::Rectangle { .. } => plate.outline.area(),
    };
    let h = plate.spec().height;
    let factor = plate.bend().map_or(1.0, |b| 1.0 + h / (2.0 * b.radius));
    (outline - plate.holes() as f64 * plate.layout.lattice.hole_area()) * h * factor
}

/// Writes a closed, outward-oriented triangle mesh into `out` as a faceted B-rep; see
/// [`faceted::write_faceted_step`].
pub fn write_faceted_step<W: Write>(
    mesh: &IndexedMesh,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    faceted::write_faceted_step(mesh, out, file_name, path)
}

use thiserror::Error;

/// Errors while writing STEP files.
#[derive(Debug, Error)]
pub enum StepError {
    /// An I/O operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A boundary wire winds the wrong way, which would give a wrong solid.
    #[error(
        "{wire}: signed area {signed_area_mm2} mm² seen from +z, but it must be {expected}; \
         a wire with the wrong winding turns a hole into added material"
    )]
    Orientation {
        /// Which wire (e.g. `inner wire (hole template)`).
        wire: String,
        /// Its shoelace area seen from +z, mm².
        signed_area_mm2: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// The solid's volume computed from its faces (divergence theorem) disagrees with the
    /// volume of its profile: the faces do not bound the intended solid (a bug).
    #[error(
        "B-rep volume {brep_mm3} mm³ from its faces differs from the profile's {profile_mm3} mm³ \
         (relative {rel:e}): the faces do not bound the intended solid"
    )]
    Volume {
        /// Volume from the written faces, mm³.
        brep_mm3: f64,
        /// Height × signed profile area, mm³.
        profile_mm3: f64,
        /// Relative difference.
        rel: f64,
    },
    /// The geometry cannot be written (non-finite coordinates, degenerate faces, open mesh).
    #[error("cannot write {format}: {reason}")]
    Geometry {
        /// The format, e.g. "STEP".
        format: &'static str,
        /// What is wrong.
        reason: String,
    },
}

impl StepError {
    pub(crate) fn io(path: &str) -> impl FnOnce(std::io::Error) -> StepError + '_ {
        move |source| StepError::Io {
            path: path.to_string(),
            source,
        }
    }
}
