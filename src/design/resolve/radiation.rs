//! The `radiation` section: the source, the septal material and the camera, each checked with
//! its field path. The collimator's own dimensions give the geometry; L ≤ 2/μ is refused here
//! so that every figure downstream is defined.

use crate::model::{Collimator, InputError, Lattice};
use crate::radiation::{
    self, DEFAULT_DISTANCE, Geometry, Kind, Material, RadiationError, Settings, Source, isotopes,
    neutron,
};
use crate::units;

use super::super::DesignError;
use super::super::file::{MaterialFile, RadiationFile};
use super::collimator::out_of_range;

/// The collimator as radiation sees it: L = height, d = hole width, t = wall.
pub fn geometry(c: &Collimator) -> Geometry {
    Geometry {
        length_mm: c.height,
        hole_mm: c.hole_width(),
        septa_mm: c.wall,
        hexagonal: c.lattice == Lattice::Hexagonal,
    }
}

/// Names the field of a radiation error.
pub fn field_error(field: &str, value: impl Into<String>, e: RadiationError) -> InputError {
    InputError::new(field, value, e.to_string())
}

/// Resolves the section against the collimator `c`.
pub fn resolve_radiation(f: &RadiationFile, c: &Collimator) -> Result<Settings, DesignError> {
    let kind = match f.kind.as_deref().map(str::trim) {
        None | Some("gamma") => Kind::Gamma,
        Some("xray-soller") => Kind::XraySoller,
        Some("neutron") => Kind::Neutron,
        Some(other) => {
            return Err(out_of_range(
                "radiation.kind",
                other,
                "must be one of gamma, xray-soller, neutron",
            ));
        }
    };
    let source = match (&f.energy, &f.isotope) {
        (Some(_), Some(i)) => {
            return Err(out_of_range(
                "radiation.isotope",
                i.trim(),
                "give radiation.energy or radiation.isotope, not both",
            ));
        }
        (Some(e), None) => {
            let kev = units::parse_energy_kev("radiation.energy", &e.0)?;
            radiation::attenuation::check_energy(kev)
                .map_err(|err| field_error("radiation.energy", e.0.trim(), err))?;
            Source::Energy(kev)
        }
        (None, Some(i)) => Source::Isotope(isotopes::find(i).ok_or_else(|| {
            out_of_range(
                "radiation.isotope",
                i.trim(),
                format!("must be one of {}", isotopes::names()),
            )
        })?),
        (None, None) => {
            return Err(DesignError::Incomplete(
                "radiation: give energy (e.g. \"140.5 keV\") or isotope (e.g. \"Tc-99m\")".into(),
            ));
        }
    };
    let material = match &f.material {
        None => Material::Lead,
        Some(MaterialFile::Named(n)) => match n.trim() {
            "lead" => Material::Lead,
            "tungsten" => Material::Tungsten,
            "tungsten-printed" => Material::TungstenPrinted,
            other => {
                return Err(out_of_range(
                    "radiation.material",
                    other,
                    "must be lead, tungsten, tungsten-printed or {\"elements\": {\"W\": 0.9, ...}}",
                ));
            }
        },
        Some(MaterialFile::Mixture(m)) => {
            if m.elements.is_empty() {
                return Err(out_of_range(
                    "radiation.material.elements",
                    "{}",
                    "must name at least one element",
                ));
            }
            for (el, w) in &m.elements {
                let field = format!("radiation.material.elements.{el}");
                if !radiation::attenuation::is_element(el) {
                    return Err(field_error(
                        &field,
                        el.clone(),
                        RadiationError::UnknownElement(el.clone()),
                    )
                    .into());
                }
                if !(w.is_finite() && *w > 0.0) {
                    return Err(out_of_range(
                        &field,
                        w.to_string(),
                        "must be a positive mass fraction",
                    ));
                }
            }
            Material::Elements(m.elements.iter().map(|(k, v)| (k.clone(), *v)).collect())
        }
    };
    let density_g_cm3 = match (&f.density, material.default_density()) {
        (Some(t), _) => units::parse_density_g_cm3("radiation.density", &t.0)?,
        (None, Some(d)) => d,
        (None, None) => {
            return Err(DesignError::Incomplete(
                "radiation.density is required for a mixture of elements".into(),
            ));
        }
    };
    let len = |field: &str, t: &str| -> Result<f64, DesignError> {
        Ok(units::parse_positive_length(field, t)?)
    };
    let intrinsic_resolution_mm = f
        .intrinsic_resolution
        .as_ref()
        .map(|t| len("radiation.intrinsic_resolution", &t.0))
        .transpose()?;
    let detector_gap_mm = match &f.detector_gap {
        None => 0.0,
        Some(t) => non_negative("radiation.detector_gap", t)?,
    };
    let distances_mm = match &f.distances {
        None => vec![DEFAULT_DISTANCE],
        Some(v) if v.is_empty() => {
            return Err(out_of_range(
                "radiation.distances",
                "[]",
                "must list at least one distance",
            ));
        }
        Some(v) => v
            .iter()
            .enumerate()
            .map(|(i, t)| non_negative(&format!("radiation.distances[{i}]"), t))
            .collect::<Result<_, _>>()?,
    };
    let neutron_absorption_length_mm = match (&f.neutron_absorption_length, &f.neutron_absorber) {
        (Some(_), Some(a)) => {
            return Err(out_of_range(
                "radiation.neutron_absorber",
                a.trim(),
                "give neutron_absorption_length or neutron_absorber, not both",
            ));
        }
        (Some(t), None) => Some(len("radiation.neutron_absorption_length", &t.0)?),
        (None, Some(a)) => {
            let ab = neutron::find(a.trim()).ok_or_else(|| {
                out_of_range(
                    "radiation.neutron_absorber",
                    a.trim(),
                    "must be Gd, Cd or B-10",
                )
            })?;
            Some(ab.absorption_length_mm(ab.density_g_cm3))
        }
        (None, None) => None,
    };
    let s = Settings {
        kind,
        source,
        material,
        density_g_cm3,
        intrinsic_resolution_mm,
        detector_gap_mm,
        distances_mm,
        neutron_absorption_length_mm,
    };
    check(&s, &geometry(c), "collimator.height")?;
    Ok(s)
}

/// A length ≥ 0 (a source on the face, a detector against the collimator), mm.
fn non_negative(field: &str, t: &str) -> Result<f64, DesignError> {
    let v = units::parse_length(field, t)?;
    if v < 0.0 {
        return Err(out_of_range(field, t.trim(), "must not be negative"));
    }
    Ok(v)
}

/// Refuses a collimator the figures do not hold for (L ≤ 2/μ at the design energy),
/// naming `field` (the plate height, or the flag that overrode it).
pub fn check(s: &Settings, g: &Geometry, field: &str) -> Result<(), InputError> {
    let e = s.source.energy_kev();
    let mu = radiation::mu_per_mm(s, e).map_err(|err| field_error("radiation", "", err))?;
    if g.length_mm <= 2.0 / mu {
        return Err(field_error(
            field,
            units::format_length(g.length_mm),
            RadiationError::Transparent {
                length_mm: g.length_mm,
                two_over_mu_mm: 2.0 / mu,
            },
        ));
    }
    Ok(())
}
