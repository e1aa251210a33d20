//! Fabrication presets for radiation collimators: cast lead, folded lead foil and laser
//! powder-bed fused (LPBF) tungsten. Each value carries its source or is marked as an
//! assumption: the minimum septum, the over-build (printed septa come out thicker than
//! drawn, growing into the holes at a fixed pitch) and the density.
//!
//! These are separate from the optical presets of [`crate::fab`] (FDM, SLA, two-photon …):
//! they judge only designs with a `radiation` section, and they change the physics (the
//! density sets μ, the over-build the hole), so each is reported with its own figures.

use serde::Serialize;

use super::{Geometry, Material, RadiationError, TUNGSTEN_DENSITY, gamma};

/// A value and where it comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sourced {
    /// The value.
    pub value: f64,
    /// Its source, or "assumption: …".
    pub source: &'static str,
}

/// A radiation fabrication preset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Preset {
    /// Its key.
    pub key: &'static str,
    /// The thinnest septum the process makes, mm.
    pub min_septum_mm: Sourced,
    /// How much thicker printed septa come out than drawn (a fraction).
    pub overbuild: Sourced,
    /// The part's density, g/cm³.
    pub density_g_cm3: Sourced,
    /// Tungsten (else lead).
    pub tungsten: bool,
}

/// Cast lead, folded lead foil, LPBF tungsten.
pub const PRESETS: &[Preset] = &[
    Preset {
        key: "cast-lead",
        min_septum_mm: Sourced {
            value: 0.2,
            source: "assumption: the thinnest septa of cast clinical collimators; ask the foundry",
        },
        overbuild: Sourced {
            value: 0.0,
            source: "assumption: cast to the mould",
        },
        density_g_cm3: Sourced {
            value: 11.35,
            source: "CRC Handbook (pure lead; antimony-hardened alloys are lighter)",
        },
        tungsten: false,
    },
    Preset {
        key: "folded-lead-foil",
        min_septum_mm: Sourced {
            value: 0.1,
            source: "assumption: two layers of 50 µm foil where folded strips meet",
        },
        overbuild: Sourced {
            value: 0.0,
            source: "assumption: foil thickness as rolled",
        },
        density_g_cm3: Sourced {
            value: 11.35,
            source: "CRC Handbook (pure lead)",
        },
        tungsten: false,
    },
    Preset {
        key: "lpbf-tungsten",
        min_septum_mm: Sourced {
            value: 0.1,
            source: "assumption: about 100 µm, the thinnest walls reported for laser powder-bed fused tungsten",
        },
        overbuild: Sourced {
            value: 0.15,
            source: "assumption: printed septa come out about 10–20 % thicker (issue 25); the middle taken",
        },
        density_g_cm3: Sourced {
            value: TUNGSTEN_DENSITY * super::PRINTED_RELATIVE_DENSITY,
            source: "assumption: 80 % of 19.3 g/cm³ (issue 25); recent LPBF reports 94–98 %",
        },
        tungsten: true,
    },
];

/// A design checked against one preset, with the figures of the part as made.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The preset.
    pub preset: Preset,
    /// The drawn septum is at least the minimum.
    pub pass: bool,
    /// Drawn septum / minimum (≥ 1 passes).
    pub margin: f64,
    /// The septum as made, t·(1 + over-build), mm.
    pub made_septum_mm: f64,
    /// The hole as made, pitch − made septum, mm (`null` when the septa close it).
    pub made_hole_mm: Option<f64>,
    /// g of the part as made, with its density's μ.
    pub made_efficiency: Option<f64>,
    /// exp(−μw) of the part as made.
    pub made_penetration: Option<f64>,
}

/// Checks `g` against every preset at `energy_kev`.
pub fn check(g: &Geometry, energy_kev: f64) -> Result<Vec<Check>, RadiationError> {
    let mut out = Vec::new();
    for p in PRESETS {
        let material = if p.tungsten {
            Material::Tungsten
        } else {
            Material::Lead
        };
        let mu = material.mass_attenuation(energy_kev)? * p.density_g_cm3.value / 10.0;
        let t = g.septa_mm * (1.0 + p.overbuild.value);
        let d = g.hole_mm + g.septa_mm - t;
        let l_eff = gamma::effective_length(g.length_mm, mu);
        let ok = d > 0.0 && l_eff > 0.0;
        out.push(Check {
            preset: *p,
            pass: g.septa_mm >= p.min_septum_mm.value,
            margin: g.septa_mm / p.min_septum_mm.value,
            made_septum_mm: t,
            made_hole_mm: (d > 0.0).then_some(d),
            made_efficiency: ok
                .then(|| gamma::efficiency(gamma::k_factor(g.hexagonal), d, t, l_eff)),
            made_penetration: (d > 0.0)
                .then(|| (-mu * gamma::shortest_septal_path(g.length_mm, d, t)).exp()),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_septa_grow_into_the_holes() {
        let g = Geometry {
            length_mm: 35.0,
            hole_mm: 1.5,
            septa_mm: 0.2,
            hexagonal: true,
        };
        let c = check(&g, 140.5).unwrap();
        let w = c.iter().find(|c| c.preset.key == "lpbf-tungsten").unwrap();
        assert!((w.made_septum_mm - 0.23).abs() < 1e-12);
        assert!((w.made_hole_mm.unwrap() - 1.47).abs() < 1e-12);
        assert!(w.pass && (w.margin - 2.0).abs() < 1e-12);
        let cast = c.iter().find(|c| c.preset.key == "cast-lead").unwrap();
        assert!(cast.pass && cast.made_septum_mm == 0.2);
        let thin = Geometry {
            septa_mm: 0.15,
            ..g
        };
        assert!(!check(&thin, 140.5).unwrap()[0].pass);
    }
}
