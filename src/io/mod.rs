//! File formats written for fabrication: streaming writers into any `impl Write`, never
//! touching the file system (the build stages their output atomically).
//!
//! * [`gds`]: the GDSII mask layout (`collimator.gds`).
//! * [`gwl`]: the stitched two-photon job (`gwl/job.gwl` and its blocks).

pub mod gds;
pub mod gwl;
