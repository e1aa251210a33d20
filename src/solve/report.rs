//! What `soller solve --json` prints.
//!
//! # Design
//!
//! The solved dimensions at top level, which were computed and how, the optional
//! fabrication check, and the optics report of the result flattened in (serde `flatten`), so
//! the JSON is the `optics --json` object with the solution's keys added.

use crate::fab::ProcessCheck;
use crate::optics;

use super::Solution;

/// What `soller solve --json` prints: the solved dimensions at top level, which of them were
/// computed and how, and the full optics report of the result (its keys flattened in).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SolveReport {
    /// H, mm.
    pub height_mm: f64,
    /// w, mm.
    pub pitch_mm: f64,
    /// g, mm.
    pub wall_mm: f64,
    /// Which of height, pitch, wall were computed.
    pub solved: Vec<&'static str>,
    /// How, in one sentence.
    pub method: String,
    /// The fabrication check of the result when solved with `--process`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fabrication: Option<ProcessCheck>,
    /// The optics of the result.
    #[serde(flatten)]
    pub optics: optics::OpticsReport,
}

impl SolveReport {
    /// Combines a solution and the optics report of its geometry.
    pub fn new(s: &Solution, optics: optics::OpticsReport) -> Self {
        SolveReport {
            height_mm: s.height,
            pitch_mm: s.pitch,
            wall_mm: s.wall,
            solved: s.solved.clone(),
            method: s.method.clone(),
            fabrication: None,
            optics,
        }
    }
}
