//! # soller — CAD for optical Söller collimators
//!
//! A Söller collimator is a plate of height H pierced by a lattice of straight holes
//! (pitch w, wall thickness g). Laid on a flat or flexible image sensor it gives a
//! lens-less camera a usable field of view (Koppelhuber & Bimber, Optics Express 2017).
//!
//! Data flows one way:
//!
//! ```text
//! design file / CLI flags → validated Design → optics (pure functions)
//!   → geometry (lattice × outline) → mesh sink → exporters (STL, glTF)
//!   → summary
//! ```
//!
//! * [`units`] parses quantities with units at the edges; inside, lengths are millimetres.
//! * [`optics`] holds the paper's equations as pure functions; [`solve`] inverts them.
//! * [`design`] is the design-file format and its validation.
//! * [`geometry`] turns a validated plate into a conforming triangle stream.
//! * [`mesh`] holds the sink trait and the exporters; [`validate`] checks meshes.
//! * [`fab`] checks a design against fabrication processes; [`psf`] simulates its PSF;
//!   [`report`] renders the design report (HTML and Markdown).
//! * [`lc`] is the luminescent-concentrator film: edge-aperture cut, fibres, Radon sampling,
//!   light transport and the camera stack.
//! * [`io`] holds the file formats (STL, GLB, 3MF, STEP), one module per format.
//! * [`build`] wires a design to files on disk; [`cli`] is the command line.

pub mod build;
pub mod camera;
pub mod cli;
pub mod design;
pub mod error;
pub mod explore;
pub mod fab;
pub mod geometry;
pub mod io;
pub mod lc;
pub mod mesh;
pub mod model;
pub mod optics;
pub mod psf;
pub mod report;
pub mod solve;
pub mod units;
pub mod validate;
pub mod wave;

pub use error::Error;
