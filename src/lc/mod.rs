//! The luminescent-concentrator (LC) film under the collimator: its edge-aperture cut, the
//! fibre layout, the Radon sampling, the light transport and the camera stack.
//!
//! # The model is a reconstruction
//!
//! The sources (Koppelhuber & Bimber 2017 and the earlier LC papers it cites) state the
//! principle and the prototype's counts — 32 triangular apertures per edge, 27 fibres per
//! aperture, two values per fibre, a 64 × 64 image, a 300 µm film — but no dimensions. The
//! geometry here follows `/work/shared/reference/lc-edge-apertures.md`: a square sensing
//! area of side A; on each edge N_a apertures at pitch p = A/N_a, each a neck (the pinhole) of
//! width w_p opening into a triangular chamber of depth h whose base on the outer film edge
//! carries N_f fibres of diameter d_f; triangular slits between the chambers stop a bridge b
//! short of the outer edge; measurement j integrates a thin wedge through its neck, weighted
//! by exp(−μ·r). Every dimension is a parameter of the design's `lc` section
//! (`design::file::LcFile`); the defaults are in [`design`] and `docs/design-format.md`.
//!
//! # Modules
//!
//! * [`design`]: the resolved film [`Lc`] and its defaults (the file section and its
//!   validation are in the `design` layer).
//! * [`cut`]: outline, slits and apertures in the film plane (mm); `io::lc_cut` writes them
//!   as `lc_cut.svg` and `lc_cut.dxf`.
//! * [`fibres`]: fibres, samples and sampled lines (θ, s) → `fibres.csv`, `fibres.json`.
//! * [`transport`]: the light-transport matrix T → `transport.mtx`, `transport.json`.
//! * `io::radon_svg` draws the sampling as `radon_sampling.svg`.
//! * [`mesh`]: the film as a watertight solid with its slits (CDT + extrusion, no booleans).
//!
//! This layer computes and encodes; it writes no file. `build::lc` stages the outputs
//! for `soller build` and `soller lc`.

pub mod cut;
pub mod design;
pub mod fibres;
pub mod mesh;
pub mod transport;

pub use design::{Lc, LcLayer};

use thiserror::Error;

/// Errors of the LC computations that are not the user's input (those are refused when the
/// design is resolved).
#[derive(Debug, Error)]
pub enum LcError {
    /// The film face could not be triangulated (a bug: the cuts are disjoint by construction).
    #[error("LC film triangulation failed: {0}")]
    Triangulation(String),
    /// The DXF could not be produced.
    #[error("lc_cut.dxf: {0}")]
    Dxf(String),
}
