//! Geometry: from a validated plate to a conforming, indexed triangle stream.
//!
//! * [`lattice`]: square and hexagonal cell complexes with computed corner keys.
//! * [`outline`]: the outline polygon (chord-tolerance circle, subdivided rectangle).
//! * [`layout`]: which cells get a hole, how the lattice is centred, which cells are interior.
//! * [`plate`]: the mesh itself, streamed into any [`crate::mesh::MeshSink`].
//!
//! Nothing here knows a file format, and nothing uses boolean operations: the mesh is
//! assembled from per-cell annuli that share corners, plus one constrained triangulation of
//! the rim, so it is conforming by construction and costs O(holes).

pub mod bend;
pub mod cdt;
pub mod lattice;
pub mod layout;
pub mod outline;
pub mod plate;
pub mod runs;

pub use plate::{PartCounts, Placement, Plate, PlateSpec};

use thiserror::Error;

/// Errors when a plate cannot be meshed.
#[derive(Debug, Error)]
pub enum GeometryError {
    /// A dimension that cannot be meshed.
    #[error("{field} = {value}: {limit}")]
    Input {
        /// The field concerned, e.g. `collimator.border`.
        field: String,
        /// Its value, with unit.
        value: String,
        /// The limit it breaks.
        limit: String,
    },
    /// No hole fits in the outline less the border.
    #[error("no hole fits in the outline less the border: {explanation}")]
    NoHoleFits {
        /// How placement was attempted.
        explanation: String,
    },
    /// The mesh would exceed a hard limit of the mesher or of every output format.
    #[error(
        "the mesh would need {what} = {value} ({holes} holes), more than the limit of {limit}: check the dimensions (a pitch in um where mm was meant?)"
    )]
    TooLarge {
        /// The quantity.
        what: &'static str,
        /// Needed.
        value: u64,
        /// Allowed.
        limit: u64,
        /// The holes placed (before placement: the lattice cells in the outline, which
        /// bound them).
        holes: u64,
    },
    /// The rim triangulation failed (a bug: the constraints are disjoint by construction).
    #[error("rim triangulation failed: {0}")]
    Triangulation(String),
}

impl GeometryError {
    /// True when the user can fix this by changing the input (exit code 2).
    pub fn is_input_error(&self) -> bool {
        !matches!(self, GeometryError::Triangulation(_))
    }
}
