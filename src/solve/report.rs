//! What `soller solve --json` prints.
//!
//! # Design
//!
//! The solved dimensions at top level, which were computed and how, the optional
//! fabrication check, the verdicts and notes, and the optics report of the result flattened in (serde `flatten`), so
//! the JSON is the `optics --json` object with the solution's keys added.

use crate::fab::ProcessCheck;
use crate::optics;

use super::Solution;

/// What `soller solve --json` prints: the solved dimensions at top level, which of them were
/// computed and how, the verdicts of the result (`V`: the evaluation layer's, which this
/// layer cannot name) and the full optics report of the result (its keys flattened in).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SolveReport<V = ()> {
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
    /// The verdicts of the result, as `summary.json` carries them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdicts: Option<V>,
    /// False when no outline was known and the verdicts used a nominal one-cell outline (the
    /// footprint and the write time then say nothing about the part).
    pub outline_checked: bool,
    /// What the user should know about the search and the verdicts, one line each.
    pub notes: Vec<String>,
    /// The optics of the result.
    #[serde(flatten)]
    pub optics: optics::OpticsReport,
}

impl<V> SolveReport<V> {
    /// Combines a solution and the optics report of its geometry (no verdicts yet).
    pub fn new(s: &Solution, optics: optics::OpticsReport) -> Self {
        SolveReport {
            height_mm: s.height,
            pitch_mm: s.pitch,
            wall_mm: s.wall,
            solved: s.solved.clone(),
            method: s.method.clone(),
            fabrication: None,
            verdicts: None,
            outline_checked: false,
            notes: Vec::new(),
            optics,
        }
    }
}
