//! The design file: format, parsing and validation.
//!
//! OWNER NOTE (skeleton): the resolved types below are the contract with `geometry` and
//! `build`. Parsing, validation, the JSON Schema and the raw serde types are to be filled in.

use thiserror::Error;

/// Lattice of holes; the hole shape follows the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lattice {
    /// Square lattice of square holes (the paper's).
    Square,
    /// Hexagonal (triangular) lattice of hexagonal holes, flats facing neighbours (honeycomb).
    Hexagonal,
}

/// The plate's outline in the xy plane, centred on the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outline {
    /// Width along x (the bend direction) and depth along y, millimetres.
    Rectangle {
        /// Along x, mm.
        width: f64,
        /// Along y, mm.
        depth: f64,
    },
    /// A disc of this diameter, mm.
    Circle {
        /// Diameter, mm.
        diameter: f64,
    },
}

/// The collimator, every dimension resolved (millimetres, degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct Collimator {
    /// Plate height H, mm.
    pub height: f64,
    /// Hole pitch w (hole + wall), mm.
    pub pitch: f64,
    /// Wall thickness g, mm.
    pub wall: f64,
    /// Collimation angle α (Eq. 1, with curvature when bent), degrees.
    pub alpha_deg: f64,
    /// Lattice and hole shape.
    pub lattice: Lattice,
    /// Outline of the plate.
    pub outline: Outline,
    /// Solid border: holes lie wholly inside the outline shrunk by this, mm.
    pub border: f64,
    /// Signed bend radius of the LC side, mm; `None` when flat.
    pub bend_radius: Option<f64>,
}

/// Optical evaluation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct OpticsSettings {
    /// Wavelengths for the diffraction check, mm.
    pub wavelengths: Vec<f64>,
    /// Emitter distances for the blur table, mm.
    pub distances: Vec<f64>,
}

/// Meshing settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSettings {
    /// Largest distance between a curved outline and its polygon, mm.
    pub chord_tolerance: f64,
}

/// A validated design.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name; also the default output folder `out/<name>/`.
    pub name: String,
    /// The collimator.
    pub collimator: Collimator,
    /// Optics settings.
    pub optics: OpticsSettings,
    /// Mesh settings.
    pub mesh: MeshSettings,
}

/// Errors in a design file or in the flags that stand for one.
#[derive(Debug, Error)]
pub enum DesignError {
    /// A field is out of range.
    #[error("{field} = {value}: {limit}")]
    OutOfRange {
        /// The field or flag, e.g. `collimator.wall`.
        field: String,
        /// The value given, as written.
        value: String,
        /// The limit it breaks.
        limit: String,
    },
}
