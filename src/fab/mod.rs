//! Fabrication processes: presets of the limits a process imposes on a collimator, the
//! checks of a design against them, and the constraints `soller solve --process` applies.
//!
//! # Design
//!
//! * A [`Preset`] is one of five processes (FDM, SLA, PolyJet, two-photon laser lithography,
//!   deep X-ray lithography). Each gives a minimum wall g, a minimum hole a, maximum aspect
//!   ratios H/g and H/a, a maximum part size (footprint and height) and, for two-photon
//!   lithography, the write field beyond which the part must be stitched. Every value has a
//!   [`Source`] saying where it comes from (a vendor's typical figure, the paper, the
//!   literature, or a soller default); `docs/fabrication.md` cites each one.
//! * A design may name a process in its optional `process` section and override any limit
//!   ([`ProcessChoice`]); [`ProcessChoice::limits`] merges the two.
//! * [`check`] runs every check of a design against every preset (the design's own process,
//!   with its overrides, replacing the preset of the same name) and says, per process,
//!   whether the design passes and which limit binds: the check with the smallest margin
//!   (value ÷ limit for a minimum, limit ÷ value for a maximum; below 1 fails). Ties go to
//!   the first check in the order wall, hole, H/g, H/a, footprint, height.
//! * Pure functions, no I/O; lengths in millimetres.
//!
//! # Files
//!
//! * `preset`: the processes and their limit tables ([`Preset::limits`]).
//! * `limits`: the limit records with their provenance, and a design's overrides
//!   ([`ProcessChoice`]).
//! * `check`: one design's dimensions against one process ([`check_dimensions`]), the
//!   margins and the binding limit.
//! * `mask`: the layout checks of the mask processes ([`mask_checks`]).
//! * `two_photon`: the write-time estimate and the wall-collapse check ([`two_photon_checks`]).
//! * `report`: every process at once ([`check`], [`FabReport`]).

mod check;
mod limits;
mod mask;
mod preset;
mod report;
mod two_photon;

pub use check::{
    AT_LIMIT_TOL, Check, Dimensions, ProcessCheck, REL_TOL, check_dimensions, check_dimensions_with,
};
pub use limits::{Limit, Limits, MaskLimits, Overrides, ProcessChoice, Source};
pub use mask::mask_checks;
pub use preset::{PRESET_NAMES, PRESETS, Preset};
pub use report::{FabReport, check};
pub use two_photon::{COLLAPSE_SLENDERNESS, Estimate, estimate, two_photon_checks};
