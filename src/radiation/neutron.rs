//! Thermal-neutron absorption of blade materials: 1/(N·σ_a) at 2200 m/s (25.3 meV).
//!
//! Cross sections: V. F. Sears, "Neutron scattering lengths and cross sections", Neutron
//! News 3 (1992) 26–37 (the NIST table). Densities: CRC Handbook; B-10 is elemental boron's
//! 2.34 g/cm³ scaled to the mass of ¹⁰B (an assumption for enriched boron, which is usually
//! a compound: give `radiation.neutron_absorption_length` for your blades).

/// Avogadro's number, 1/mol.
const AVOGADRO: f64 = 6.022_140_76e23;

/// One absorber.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Absorber {
    /// Symbol as written in `radiation.material.elements`.
    pub symbol: &'static str,
    /// Thermal absorption cross section, barn.
    pub sigma_barn: f64,
    /// Density, g/cm³.
    pub density_g_cm3: f64,
    /// Molar mass, g/mol.
    pub molar_mass: f64,
}

/// Gd, Cd and B-10.
pub const ABSORBERS: &[Absorber] = &[
    Absorber {
        symbol: "Gd",
        sigma_barn: 49_700.0,
        density_g_cm3: 7.90,
        molar_mass: 157.25,
    },
    Absorber {
        symbol: "Cd",
        sigma_barn: 2_520.0,
        density_g_cm3: 8.65,
        molar_mass: 112.41,
    },
    Absorber {
        symbol: "B-10",
        sigma_barn: 3_835.0,
        density_g_cm3: 2.34 * 10.013 / 10.811,
        molar_mass: 10.013,
    },
];

impl Absorber {
    /// The absorption length 1/(N·σ), mm, at `density_g_cm3`.
    pub fn absorption_length_mm(&self, density_g_cm3: f64) -> f64 {
        let n_per_cm3 = density_g_cm3 * AVOGADRO / self.molar_mass;
        10.0 / (n_per_cm3 * self.sigma_barn * 1e-24)
    }
}

/// The absorber of this symbol.
pub fn find(symbol: &str) -> Option<&'static Absorber> {
    ABSORBERS.iter().find(|a| a.symbol == symbol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cadmium_absorbs_in_a_tenth_of_a_millimetre() {
        // N = 8.65·6.022e23/112.41 = 4.634e22 /cm³; Σ = N·2520 b = 116.8 /cm; 1/Σ = 85.6 µm.
        let cd = find("Cd").unwrap();
        let l = cd.absorption_length_mm(cd.density_g_cm3);
        assert!((l - 0.0856).abs() < 0.0005, "{l}");
        let gd = find("Gd").unwrap();
        assert!(gd.absorption_length_mm(gd.density_g_cm3) < 0.01);
    }
}
