//! The verdicts of one collimator: can it be made (every process, with its binding limit and
//! margin), does it collimate (from the wave figures where geometry fails), and how much light
//! it gathers once the wave model has its say.
//!
//! # Design
//!
//! [`assess`] is the one place a pass/fail is computed. The build, its dry run, `optics`,
//! `solve` (through the candidate it is given), `explore` (per grid point), the report and
//! the front ends all read an [`Assessment`]; none of them combines checks of its own.
//!
//! * Fabrication: [`crate::fab::check`], every preset (the design's own process, with its
//!   overrides, replacing the preset of the same name), including the two-photon write time
//!   and wall collapse. The design is *fabricable* when it passes its own process, or, when it
//!   names none, at least one preset.
//! * Collimation ([`Collimation`]): `geometric` when every wave sample is in the geometric
//!   regime; otherwise the wave model decides: `wave` when it was simulated at every sample
//!   and transmits at least [`MIN_WAVE_TRANSMISSION`] of the geometric light at normal
//!   incidence with a finite acceptance, `fails` when a simulated sample falls short, and
//!   `unverified` when a non-geometric sample was not simulated (too costly for the summary)
//!   or its RCWA figure has not converged (N against ≈ 1.5 N orders): then no PASS is printed,
//!   because a wave-optics reader could dispute it. An unconverged figure counts for nothing:
//!   neither a pass nor a failure, nor the wave factor on L.
//! * Light gathering: Eq. 6's L, and where the regime is not geometric the effective
//!   L·T(0) with the smallest simulated T(0) over the wavelengths (`None` when unverified).
//! * A design *passes* when it is fabricable and its collimation is `geometric` or `wave`.

use serde::Serialize;

use crate::fab::{FabReport, ProcessCheck, ProcessChoice};
use crate::model::{Collimator, TwoPhotonSettings};
use crate::wave::Regime;

/// The smallest transmission at normal incidence (relative to the geometric open hole) for a
/// non-geometric design to count as collimating: below it, the plate passes less than a tenth
/// of the light Eq. 6 promises and the acceptance is set by what little leaks through.
pub const MIN_WAVE_TRANSMISSION: f64 = 0.1;

/// One sample of the wave model: one wavelength (and one direction across a hexagon).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveSample {
    /// The regime by Fresnel number.
    pub regime: Regime,
    /// Whether the wave model ran (false: geometric values stand in).
    pub simulated: bool,
    /// T(0) relative to the open hole (1 when not simulated).
    pub transmission_normal: f64,
    /// The acceptance FWHM, degrees (`None`: T stays above half up to 89°).
    pub acceptance_fwhm_deg: Option<f64>,
    /// False when the model's figures have not converged (an RCWA row whose N and ≈ 1.5 N
    /// orders disagree): then they count as not simulated.
    pub converged: bool,
}

impl WaveSample {
    /// The sample of one wave row of the optics report.
    pub fn of_row(w: &crate::optics::WaveRow) -> Self {
        WaveSample {
            regime: w.regime,
            simulated: w.is_simulated(),
            transmission_normal: w.transmission_normal,
            acceptance_fwhm_deg: w.acceptance_fwhm_deg,
            converged: w.converged != Some(false),
        }
    }
}

/// Whether a design collimates, and by which model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Collimation {
    /// Geometric at every wavelength: Eq. 1–6 hold.
    Geometric,
    /// Not geometric, but the wave model (simulated at every non-geometric sample) shows it
    /// collimates: T(0) ≥ [`MIN_WAVE_TRANSMISSION`] and a finite acceptance.
    Wave,
    /// The wave model shows it does not collimate (too little light, or no acceptance edge).
    Fails,
    /// Not geometric and not simulated, or its RCWA figure has not converged: no verdict can
    /// be given.
    Unverified,
}

impl Collimation {
    /// `geometric`, `wave`, `fails` or `unverified`.
    pub fn as_str(self) -> &'static str {
        match self {
            Collimation::Geometric => "geometric",
            Collimation::Wave => "wave",
            Collimation::Fails => "fails",
            Collimation::Unverified => "unverified",
        }
    }

    /// True for `geometric` and `wave`.
    pub fn collimates(self) -> bool {
        matches!(self, Collimation::Geometric | Collimation::Wave)
    }
}

/// The collimation verdict of a set of wave samples and the wave factor on Eq. 6's L (the
/// smallest T(0); 1 when geometric; `None` when unverified).
pub fn collimation(samples: &[WaveSample]) -> (Collimation, Option<f64>) {
    let non_geometric: Vec<&WaveSample> = samples
        .iter()
        .filter(|s| s.regime != Regime::Geometric)
        .collect();
    if non_geometric.is_empty() {
        return (Collimation::Geometric, Some(1.0));
    }
    // Only converged simulations are evidence.
    let trusted = |s: &WaveSample| s.simulated && s.converged;
    let simulated: Vec<&WaveSample> = samples.iter().filter(|s| trusted(s)).collect();
    let factor = simulated
        .iter()
        .map(|s| s.transmission_normal)
        .fold(f64::INFINITY, f64::min);
    let fails = simulated.iter().any(|s| {
        s.regime != Regime::Geometric
            && (s.transmission_normal < MIN_WAVE_TRANSMISSION || s.acceptance_fwhm_deg.is_none())
    });
    if fails {
        return (Collimation::Fails, Some(factor.min(1.0)));
    }
    if non_geometric.iter().any(|s| !trusted(s)) {
        return (Collimation::Unverified, None);
    }
    (Collimation::Wave, Some(factor.min(1.0)))
}

/// One process's verdict, as every command shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProcessVerdict {
    /// Preset key, e.g. `polyjet`.
    pub process: &'static str,
    /// True when this is the design's own process.
    pub selected: bool,
    /// True when every check of the process passes.
    pub pass: bool,
    /// Id of the binding check (the smallest margin).
    pub binding: &'static str,
    /// Design field of the binding check.
    pub binding_field: &'static str,
    /// Margin of the binding check (≥ 1 passes).
    pub margin: f64,
}

impl ProcessVerdict {
    /// The verdict of one process check.
    pub fn of(p: &ProcessCheck) -> Self {
        let margin = p
            .checks
            .iter()
            .find(|c| c.id == p.binding)
            .map_or(f64::NAN, |c| c.margin);
        ProcessVerdict {
            process: p.process,
            selected: p.selected,
            pass: p.pass,
            binding: p.binding,
            binding_field: p.binding_field,
            margin,
        }
    }
}

/// The verdicts of a design (an [`Assessment`] without the checks' details), as `summary.json`,
/// `build --dry-run --json`, `solve --json` and every `explore` row carry them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdicts {
    /// Each process's verdict, in preset order.
    pub processes: Vec<ProcessVerdict>,
    /// Passes the design's own process, or (naming none) at least one preset.
    pub fabricable: bool,
    /// Whether it collimates, and by which model.
    pub collimation: Collimation,
    /// Eq. 6: L = (NA·f)².
    pub light_gathering: f64,
    /// L times the smallest simulated T(0) where the regime is not geometric; `null` when
    /// unverified.
    pub light_gathering_effective: Option<f64>,
    /// Fabricable and collimating.
    pub passes: bool,
}

/// Everything one collimator is judged by: the checks in full and the verdicts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    /// Every process's checks ([`crate::fab::check`]).
    pub fabrication: FabReport,
    /// The verdicts read from them and from the wave samples.
    pub verdicts: Verdicts,
}

impl Verdicts {
    /// The verdict as one sentence, as `build`, its dry run and the report print it: PASS or
    /// NO PASS, which processes can make it (or why its own cannot), and how it collimates.
    pub fn sentence(&self) -> String {
        let passing: Vec<&str> = self
            .processes
            .iter()
            .filter(|p| p.pass)
            .map(|p| p.process)
            .collect();
        let fab = match self.processes.iter().find(|p| p.selected) {
            Some(p) if p.pass => format!("fabricable by its process {}", p.process),
            Some(p) => format!(
                "not fabricable by its process {} (binding: {}, {})",
                p.process, p.binding, p.binding_field
            ),
            None if passing.is_empty() => "fabricable by no process preset".to_string(),
            None => format!("fabricable by {}", passing.join(", ")),
        };
        let col = match self.collimation {
            Collimation::Geometric => "collimates (geometric optics holds)",
            Collimation::Wave => "collimates (by the wave model)",
            Collimation::Fails => "does not collimate (wave model)",
            Collimation::Unverified => {
                "collimation unverified (not geometric, and the wave model was not run or its RCWA figure has not converged: see the optics warnings)"
            }
        };
        format!(
            "{}: {fab}; {col}",
            if self.passes { "PASS" } else { "NO PASS" }
        )
    }
}

impl Assessment {
    /// The verdicts alone.
    pub fn verdicts(&self) -> Verdicts {
        self.verdicts.clone()
    }

    /// The verdict of one process, by key.
    pub fn process(&self, key: &str) -> Option<&ProcessVerdict> {
        self.verdicts.processes.iter().find(|p| p.process == key)
    }
}

/// Judges one collimator: `light_gathering` is Eq. 6's L for it, `wave` its wave samples
/// (one per wavelength and direction; see [`WaveSample`]).
pub fn assess(
    collimator: &Collimator,
    process: Option<&ProcessChoice>,
    two_photon: &TwoPhotonSettings,
    light_gathering: f64,
    wave: &[WaveSample],
) -> Assessment {
    let fabrication = crate::fab::check(collimator, process, two_photon);
    let processes: Vec<ProcessVerdict> = fabrication
        .processes
        .iter()
        .map(ProcessVerdict::of)
        .collect();
    let fabricable = match process {
        Some(choice) => processes
            .iter()
            .any(|p| p.process == choice.preset.key() && p.pass),
        None => processes.iter().any(|p| p.pass),
    };
    let (collimation, factor) = collimation(wave);
    Assessment {
        fabrication,
        verdicts: Verdicts {
            processes,
            fabricable,
            collimation,
            light_gathering,
            light_gathering_effective: factor.map(|f| light_gathering * f),
            passes: fabricable && collimation.collimates(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(regime: Regime, simulated: bool, t: f64, fwhm: Option<f64>) -> WaveSample {
        WaveSample {
            regime,
            simulated,
            transmission_normal: t,
            acceptance_fwhm_deg: fwhm,
            converged: true,
        }
    }

    /// An unconverged RCWA figure is no evidence: bright and with an edge, it gives no pass;
    /// dark, no failure either; both unverified, with no wave factor.
    #[test]
    fn an_unconverged_sample_is_unverified_never_a_pass() {
        for (t, fwhm) in [(0.6, Some(19.0)), (0.001, None)] {
            let mut s = sample(Regime::Transitional, true, t, fwhm);
            s.converged = false;
            let good = sample(Regime::Transitional, true, 0.6, Some(20.0));
            assert_eq!(collimation(&[good, s]), (Collimation::Unverified, None));
        }
    }

    #[test]
    fn geometric_samples_collimate_geometrically() {
        let s = [sample(Regime::Geometric, false, 1.0, Some(7.6)); 3];
        assert_eq!(collimation(&s), (Collimation::Geometric, Some(1.0)));
    }

    #[test]
    fn a_dark_simulated_sample_fails() {
        // The H = 5 µm two-photon design: T(0) = 0.003 at 650 nm.
        let s = [
            sample(Regime::Transitional, true, 0.4, Some(30.0)),
            sample(Regime::DiffractionLimited, true, 0.003, Some(80.0)),
        ];
        let (c, f) = collimation(&s);
        assert_eq!(c, Collimation::Fails);
        assert_eq!(f, Some(0.003));
    }

    #[test]
    fn an_unsimulated_transitional_sample_is_unverified() {
        let s = [
            sample(Regime::Geometric, false, 1.0, Some(7.6)),
            sample(Regime::Transitional, false, 1.0, Some(7.6)),
        ];
        assert_eq!(collimation(&s), (Collimation::Unverified, None));
    }

    #[test]
    fn a_bright_simulated_sample_collimates_by_wave() {
        let s = [sample(Regime::Transitional, true, 0.6, Some(19.55))];
        assert_eq!(collimation(&s), (Collimation::Wave, Some(0.6)));
    }

    #[test]
    fn no_acceptance_edge_fails() {
        let s = [sample(Regime::DiffractionLimited, true, 0.9, None)];
        assert_eq!(collimation(&s).0, Collimation::Fails);
    }
}
