//! Linear attenuation coefficients μ = (μ/ρ)·ρ from the Elam, Ravel & Sieber tables
//! (Radiat. Phys. Chem. 63 (2002) 121), as compiled into the `xraydb` crate: photoabsorption
//! plus coherent (Rayleigh) plus incoherent (Compton) scattering, the "total" cross-section.
//! Mixtures are mass-weighted. The tables stop at 800 keV and hold no pair production (which
//! only starts at 1.022 MeV); energies outside [1 keV, 800 keV] are refused, never clamped
//! (the crate itself would clamp silently).

use xraydb::{CrossSectionKind, XrayDb};

use super::RadiationError;

/// The lowest energy soller accepts, keV (the tables reach 0.1 keV, but collimator septa are
/// opaque long before and a collimator is not used there).
pub const MIN_ENERGY_KEV: f64 = 1.0;
/// The highest energy of the Elam tables, keV.
pub const MAX_ENERGY_KEV: f64 = xraydb::ELAM_ENERGY_MAX / 1e3;

/// Mass attenuation coefficient μ/ρ of one element (symbol, e.g. `"Pb"`) at `energy_kev`, in
/// cm²/g, total with coherent scattering.
pub fn mass_attenuation(element: &str, energy_kev: f64) -> Result<f64, RadiationError> {
    check_energy(energy_kev)?;
    let db = XrayDb::try_new().map_err(|e| RadiationError::Data(e.to_string()))?;
    let v = db
        .mu_elam_at(element, energy_kev * 1e3, CrossSectionKind::Total)
        .map_err(|_| RadiationError::UnknownElement(element.to_string()))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(RadiationError::Data(format!(
            "μ/ρ of {element} at {energy_kev} keV is {v}"
        )))
    }
}

/// Mass attenuation of a mixture given as (element, mass fraction) pairs, cm²/g: Σ wᵢ·(μ/ρ)ᵢ
/// with the fractions normalised to sum 1.
pub fn mixture_mass_attenuation(
    elements: &[(String, f64)],
    energy_kev: f64,
) -> Result<f64, RadiationError> {
    let total: f64 = elements.iter().map(|(_, w)| w).sum();
    let mut mu = 0.0;
    for (el, w) in elements {
        mu += w / total * mass_attenuation(el, energy_kev)?;
    }
    Ok(mu)
}

/// True when `symbol` names an element of the tables.
pub fn is_element(symbol: &str) -> bool {
    XrayDb::try_new().is_ok_and(|db| db.symbol(symbol).is_ok_and(|s| s == symbol))
}

/// Refuses an energy outside the tables.
pub fn check_energy(energy_kev: f64) -> Result<(), RadiationError> {
    if (MIN_ENERGY_KEV..=MAX_ENERGY_KEV).contains(&energy_kev) {
        Ok(())
    } else {
        Err(RadiationError::EnergyOutOfRange { energy_kev })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_outside_the_tables_instead_of_clamping() {
        assert!(mass_attenuation("Pb", 900.0).is_err());
        assert!(mass_attenuation("Pb", 0.5).is_err());
        assert!(mass_attenuation("Pb", 800.0).is_ok());
    }

    #[test]
    fn mixture_is_mass_weighted() {
        let pb = mass_attenuation("Pb", 140.5).unwrap();
        let w = mass_attenuation("W", 140.5).unwrap();
        let m = mixture_mass_attenuation(&[("Pb".into(), 3.0), ("W".into(), 1.0)], 140.5).unwrap();
        assert!((m - (0.75 * pb + 0.25 * w)).abs() < 1e-12 * m);
        assert!(is_element("W") && !is_element("Xx") && !is_element("tungsten"));
    }
}
