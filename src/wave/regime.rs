//! Where the geometric model holds: the regime of a Fresnel number and the accuracy caveats
//! of a run.
//!
//! # Design
//!
//! The thresholds [`NF_GEOMETRIC`] and [`NF_DIFFRACTION`] come from this simulation with an
//! index-matched, loss-free wall (the table in the `wave` module doc; tests/wave.rs
//! re-derives them). [`caveats`] turns the wall index into sentences: always the scalar
//! model's limits, plus the reduced accuracy for high-contrast or metal-like walls.

use serde::Serialize;

use super::WallIndex;

/// Fresnel number at and above which a design is `geometric` (see the module doc).
pub const NF_GEOMETRIC: f64 = 25.0;

/// Fresnel number below which a design is `diffraction-limited` (see the module doc).
pub const NF_DIFFRACTION: f64 = 0.7;

/// Fresnel number below which `optics` runs the simulation (above it, geometric values).
pub const NF_SIMULATE: f64 = 50.0;

/// Index contrast |n − 1| above which [`caveats`] flags the wall as high-contrast.
pub const HIGH_CONTRAST_INDEX: f64 = 0.1;

/// Extinction κ above which [`caveats`] flags the wall as strongly absorbing (metal-like).
pub const HIGH_CONTRAST_KAPPA: f64 = 0.5;

/// The BPM's measured error against the rigorous RCWA, stated in the high-contrast caveat:
/// the 1 µm × 7.5 µm hole, walls 1.5 + 0.05i, 550 nm, against the 1-D RCWA of the same slits
/// at pitch 2 µm (unpolarised, per hole, converged): the BPM's T(0) over the RCWA's
/// (0.0706 against 0.0367). tests/rcwa.rs `bpm_caveat_states_its_error_against_rcwa`
/// re-measures it.
pub const BPM_OVER_RCWA_AT_0_DEG: f64 = 1.9;

/// As [`BPM_OVER_RCWA_AT_0_DEG`], the other way round at 10°: the RCWA's T(10°) over the
/// BPM's (0.175 against 0.058).
pub const RCWA_OVER_BPM_AT_10_DEG: f64 = 3.0;

/// The accuracy caveats of a run with walls `wall`: always the scalar model's limits; for a
/// high real-index contrast (|n − 1| > [`HIGH_CONTRAST_INDEX`]) or a strongly absorbing,
/// metal-like wall (κ > [`HIGH_CONTRAST_KAPPA`]) the BPM's reduced accuracy, in numbers from
/// the convergence study (tests/wave.rs `convergence`, docs/wave.md).
pub fn caveats(wall: WallIndex) -> Vec<String> {
    let mut v = vec![
        "scalar model of a slit (TE wall reflection), one hole: light that crosses a wall is counted as lost (no crosstalk to neighbouring holes), wall roughness is not modelled".to_string(),
    ];
    if (wall.n - 1.0).abs() > HIGH_CONTRAST_INDEX {
        v.push(format!(
            "high-contrast wall (|n − 1| = {}): the split-step medium step propagates light inside the wall with air's k_z, so light that enters the wall and returns is modelled only qualitatively. Measured against the rigorous RCWA of the same slits (1 µm × 7.5 µm, 1.5+0.05i, 550 nm, pitch 2 µm, unpolarised): the BPM's T is {}× too high at 0° and {}× too low at 10°, so treat T and the acceptance as an order-of-magnitude estimate; give --pitch to solve the lattice rigorously (--method rcwa or rcwa-1d)",
            crate::units::round_sig((wall.n - 1.0).abs(), 3),
            BPM_OVER_RCWA_AT_0_DEG,
            RCWA_OVER_BPM_AT_10_DEG
        ));
    }
    if wall.kappa > HIGH_CONTRAST_KAPPA {
        v.push(format!(
            "strongly absorbing, metal-like wall (κ = {}): the large impedance contrast makes the wall a reflector at grazing incidence, which the BPM resolves less accurately than a weak absorber (as for high real-index contrast, up to tens of per cent); treat T and the acceptance as qualitative",
            crate::units::round_sig(wall.kappa, 3)
        ));
    }
    v
}

/// Validity regime of the geometric model (Eq. 1–6) for one hole and wavelength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// N_F ≥ [`NF_GEOMETRIC`]: Eq. 1–6 hold to a few per cent.
    Geometric,
    /// Between the two thresholds: geometry is a rough guide.
    Transitional,
    /// N_F < [`NF_DIFFRACTION`]: diffraction sets the acceptance and the transmission.
    DiffractionLimited,
}

impl Regime {
    /// `geometric`, `transitional` or `diffraction-limited`.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::Geometric => "geometric",
            Regime::Transitional => "transitional",
            Regime::DiffractionLimited => "diffraction-limited",
        }
    }
}

/// The regime of Fresnel number `nf` (thresholds in the module doc).
pub fn regime(nf: f64) -> Regime {
    if nf >= NF_GEOMETRIC {
        Regime::Geometric
    } else if nf >= NF_DIFFRACTION {
        Regime::Transitional
    } else {
        Regime::DiffractionLimited
    }
}
