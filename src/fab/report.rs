//! Every process at once: the fabrication report of a design.
//!
//! # Design
//!
//! [`check`] runs [`super::check_dimensions_with`] for every preset in [`PRESETS`] order,
//! the design's own process (with its overrides) replacing the preset of the same name, and
//! the two-photon preset with its write-time and collapse checks. [`FabReport::with_wave`]
//! adds the optics' wave warnings so that a fab reads them before a run.

use serde::Serialize;

use crate::model::{Collimator, TwoPhotonSettings};

use super::{
    Dimensions, PRESETS, Preset, ProcessCheck, ProcessChoice, check_dimensions_with,
    two_photon_checks,
};

/// The fabrication checks of a design against every process.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FabReport {
    /// The design's process key, when it names one.
    pub selected: Option<&'static str>,
    /// One entry per preset, in [`PRESETS`] order.
    pub processes: Vec<ProcessCheck>,
    /// Keys of the processes that can make the design.
    pub feasible: Vec<&'static str>,
    /// Wave-optics warnings ([`FabReport::with_wave`]): one per wavelength at which the design
    /// is not geometric, naming the wave acceptance against α and the transmission at normal
    /// incidence; absent when Eq. 1–6 hold.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub wave_warnings: Vec<String>,
}

impl FabReport {
    /// The report with the wave-optics warnings of the design's optics (the same sentences
    /// as `optics`, prefixed so that a fab reads them before a run).
    pub fn with_wave(mut self, optics: &crate::optics::OpticsReport) -> Self {
        self.wave_warnings = optics
            .wave_warnings
            .iter()
            .map(|w| {
                format!("before fabricating: the part will not collimate as Eq. 1–6 predict: {w}")
            })
            .collect();
        self
    }

    /// The entry for a preset.
    pub fn get(&self, preset: Preset) -> Option<&ProcessCheck> {
        self.processes.iter().find(|p| p.process == preset.key())
    }
}

/// Checks a design against every preset; the design's own process (with its overrides)
/// replaces the preset of the same name and is marked `selected`.
pub fn check(
    collimator: &Collimator,
    process: Option<&ProcessChoice>,
    two_photon: &TwoPhotonSettings,
) -> FabReport {
    let dims = Dimensions::of(collimator);
    let mut processes = Vec::new();
    for p in PRESETS {
        let (limits, selected) = match process {
            Some(choice) if choice.preset == p => (choice.limits(), true),
            _ => (p.limits(), false),
        };
        let extra = if p == Preset::TwoPhoton {
            two_photon_checks(collimator, two_photon, &limits).0
        } else {
            Vec::new()
        };
        let mut c = check_dimensions_with(p, &limits, &dims, extra);
        c.selected = selected;
        processes.push(c);
    }
    let feasible = processes
        .iter()
        .filter(|p| p.pass)
        .map(|p| p.process)
        .collect();
    FabReport {
        selected: process.map(|c| c.preset.key()),
        processes,
        feasible,
        wave_warnings: Vec::new(),
    }
}
