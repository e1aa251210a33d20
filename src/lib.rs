//! # soller — CAD for optical Söller collimators
//!
//! A Söller collimator is a plate of height H pierced by a lattice of straight holes
//! (pitch w, wall thickness g). Laid on a flat or flexible image sensor it gives a
//! lens-less camera a usable field of view (Koppelhuber & Bimber, Optics Express 2017).
//!
//! # The house
//!
//! Data flows one way; a lower layer never imports a higher one (`tests/architecture.rs`
//! reads the `use crate::` graph and fails on a cycle or an upward import):
//!
//! ```text
//! units → model                                    quantities; what a collimator is
//!   → wave, mesh → optics, validate, geometry      pure queries and the mesh protocol
//!   → fab → verdict, solve, psf, lc → camera, explore
//!                                                   pure queries on the model, no I/O;
//!                                                   verdict: the one pass/fail
//!   → io                                           file formats: writers into impl Write,
//!                                                   readers from bytes
//!   → design                                       the design file: text, parse, resolve
//!   → evaluate                                     one evaluation per design: figures,
//!                                                   verdicts, the output plan
//!   → build                                        the only
//!                                                   orchestrator: stage (atomic), summary
//!   → report → error → cli
//! ```
//!
//! * [`units`] parses quantities with units at the edges; inside, lengths are millimetres.
//! * [`model`] is the domain: [`model::Collimator`], lattice, outline, hole shape, the
//!   optics, mesh and fabrication settings, the defaults and the one [`model::InputError`].
//! * [`optics`] holds the paper's equations (Eq. 1–6); [`wave`] the scalar wave model of one
//!   hole where geometry fails; [`solve`] inverts Eq. 1 (within a process's limits).
//! * [`fab`] checks a collimator against fabrication processes; [`psf`] simulates its PSF;
//!   [`lc`] is the luminescent-concentrator film (cut, fibres, Radon sampling, transport T);
//!   [`camera`] simulates the whole imaging chain (Eq. 7–9); [`explore`] sweeps designs.
//! * [`geometry`] turns a plate into a conforming triangle stream into a [`mesh::MeshSink`];
//!   [`validate`] checks meshes, one invariant per file.
//! * [`io`] holds the file formats, one module per format (STL, GLB, 3MF, STEP, GDSII, GWL,
//!   the LC's SVG and DXF); no format knows the design file, none creates files.
//! * [`design`] is the design-file format: text quantities, file types, resolution (each
//!   rule once), the resolved form and the JSON Schema.
//! * [`evaluate`] gives one evaluation per design: every figure, every verdict and the output
//!   plan; every command and front end reads it, none derives a verdict of its own.
//! * [`build`] is the only orchestrator: the evaluation's plan (counts and sizes before writing), the
//!   atomic stage every file goes through, the typed summary; [`report`] renders the design
//!   report from that summary; [`error`] maps every layer's error to an exit code; [`cli`]
//!   is the command line.
//! * [`fuzzing`] holds the bodies of the fuzz targets (design, STL, GLB, 3MF, units), shared
//!   by `fuzz/` (cargo fuzz) and `tests/fuzz_targets.rs` (proptest in `cargo test`).

pub mod build;
pub mod camera;
pub mod cli;
pub mod design;
pub mod error;
pub mod evaluate;
pub mod explore;
pub mod fab;
pub mod fuzzing;
pub mod geometry;
pub mod io;
pub mod lc;
pub mod mesh;
pub mod model;
pub mod optics;
pub mod psf;
pub mod radiation;
pub mod report;
pub mod serve;
pub mod solve;
pub mod units;
pub mod validate;
pub mod verdict;
pub mod wave;

pub use error::Error;
