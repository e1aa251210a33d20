//! CAD and print exchange formats: STEP (ISO 10303-21, AP214) and 3MF (3MF Core).
//!
//! * [`step`] writes the plate as an exact B-rep prism (planar faces, straight edges, and a true
//!   circle and cylinder for a circular outline) and any closed triangle mesh as a faceted
//!   B-rep, both with a streaming writer of our own that follows the AP214 entity structure.
//! * [`threemf`] is a [`crate::mesh::MeshSink`] that streams the mesh into a 3MF package
//!   (an OPC ZIP with `[Content_Types].xml`, `_rels/.rels` and `3D/3dmodel.model`).
//!
//! # Why our own STEP writer
//!
//! truck (`builder::tsweep` + `truck-stepio`) builds the same solid, and the tests use it as an
//! independent cross-check on small designs, but it is not the product path: it keeps the
//! whole solid and the whole file text in memory (69 MB of text for 100 × 100 holes, so
//! gigabytes for the millions of holes the mesh pipeline handles), writes `FACE_SURFACE`
//! entities under the schema name `ISO-10303-042` rather than AP214's `ADVANCED_FACE` under
//! `AUTOMOTIVE_DESIGN`, and stamps the wall-clock time into the header, which breaks
//! byte-identical output. The writer here streams entity by entity with computed ids, so
//! memory is bounded by one hole's entities whatever the hole count.

pub mod step;
pub mod threemf;

use thiserror::Error;

/// Errors while writing CAD files.
#[derive(Debug, Error)]
pub enum CadError {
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

impl CadError {
    pub(crate) fn io(path: &str) -> impl FnOnce(std::io::Error) -> CadError + '_ {
        move |source| CadError::Io {
            path: path.to_string(),
            source,
        }
    }
}
