//! Radiation collimators: the same plate of straight holes as a gamma camera's parallel-hole
//! collimator, an X-ray diffractometer's Soller slits or a neutron collimator, with the
//! physics of those fields.
//!
//! # Design
//!
//! Pure: no I/O, lengths in mm, energies in keV, densities in g/cm³. The collimator keeps its
//! meaning: the plate height is the hole length L, the wall is the septal thickness t, the
//! hole a = w − g is the hole width d (across flats for hexagonal holes, the side for square
//! ones). [`Settings`] is the resolved `radiation` section of a design file; [`report`] gives
//! every figure of [`RadiationReport`], which `soller optics --json` prints as its
//! `radiation` block and the report shows.
//!
//! * `attenuation`: μ from the Elam tables of the `xraydb` crate (offline, compiled in);
//! * `isotopes`: the photon lines per decay of the nuclear-medicine isotopes, with sources;
//! * `fab`: the cast-lead, folded-lead-foil and LPBF-tungsten presets, each value sourced;
//! * `gamma`: the standard gamma-camera formulas (L_eff, R_g, R_sys, g, w, 5 % septa);
//! * `trace`: traced penetration through the real lattice;
//! * `neutron`: thermal absorption lengths of blade materials;
//! * `solve`: septa from a penetration target, length from a resolution, best efficiency;
//! * `table`: the figures as the readable table;
//! * `export`: the GATE (opengate), NeXus `NXcollimator` and McStas `Collimator_linear` exports;
//! * this file: the settings, the X-ray/neutron divergence, and the report.

pub mod attenuation;
pub mod export;
pub mod fab;
pub mod gamma;
pub mod isotopes;
pub mod neutron;
pub mod solve;
pub mod table;
pub mod trace;

use serde::Serialize;
use thiserror::Error;

pub use isotopes::{ISOTOPES, Isotope, Line};
pub use table::render_table;
pub use trace::{PsfBin, TraceSettings, Traced};

/// Errors of the radiation figures. The caller names the field.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RadiationError {
    /// An energy outside the attenuation tables.
    #[error(
        "{energy_kev} keV is outside the Elam attenuation tables ({} to {} keV); soller does not extrapolate",
        attenuation::MIN_ENERGY_KEV,
        attenuation::MAX_ENERGY_KEV
    )]
    EnergyOutOfRange {
        /// The energy asked, keV.
        energy_kev: f64,
    },
    /// An element symbol the tables do not hold.
    #[error("\"{0}\" is not an element symbol (write e.g. \"W\", \"Ni\", \"Pb\")")]
    UnknownElement(String),
    /// The septa are too transparent for the formulas: L ≤ 2/μ.
    #[error(
        "the hole length {length_mm} mm is at most 2/μ = {two_over_mu_mm} mm: the septa are nearly transparent and L_eff = L − 2/μ is not positive"
    )]
    Transparent {
        /// L, mm.
        length_mm: f64,
        /// 2/μ, mm.
        two_over_mu_mm: f64,
    },
    /// The attenuation data could not be read (a corrupted build).
    #[error("attenuation data: {0}")]
    Data(String),
}

/// What the collimator is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// A gamma camera's parallel-hole collimator (SPECT, scintigraphy).
    #[default]
    Gamma,
    /// An X-ray diffractometer's Soller slits.
    XraySoller,
    /// A neutron collimator.
    Neutron,
}

impl Kind {
    /// The name in the design file.
    pub fn key(self) -> &'static str {
        match self {
            Kind::Gamma => "gamma",
            Kind::XraySoller => "xray-soller",
            Kind::Neutron => "neutron",
        }
    }
}

/// The septal material.
#[derive(Debug, Clone, PartialEq)]
pub enum Material {
    /// Cast or foil lead.
    Lead,
    /// Wrought (pressed, machined) tungsten.
    Tungsten,
    /// Laser powder-bed fused tungsten (its density is the user's, or an assumed 80 %).
    TungstenPrinted,
    /// A mixture: element symbols and mass fractions (normalised to sum 1).
    Elements(Vec<(String, f64)>),
}

/// Lead's density, g/cm³ (CRC Handbook of Chemistry and Physics).
pub const LEAD_DENSITY: f64 = 11.35;
/// Tungsten's density, g/cm³ (CRC Handbook of Chemistry and Physics).
pub const TUNGSTEN_DENSITY: f64 = 19.3;
/// The relative density assumed for printed tungsten when the design gives none: 80 % of
/// theoretical (an assumption, the figure of issue 25; recent laser powder-bed fusion
/// reports 94–98 %: measure your parts and give `radiation.density`).
pub const PRINTED_RELATIVE_DENSITY: f64 = 0.80;

impl Material {
    /// The name in the design file and in outputs.
    pub fn name(&self) -> String {
        match self {
            Material::Lead => "lead".into(),
            Material::Tungsten => "tungsten".into(),
            Material::TungstenPrinted => "tungsten-printed".into(),
            Material::Elements(e) => e
                .iter()
                .map(|(s, w)| format!("{s} {w}"))
                .collect::<Vec<_>>()
                .join(", "),
        }
    }

    /// The default density, g/cm³ (`None` for a mixture, which must give one).
    pub fn default_density(&self) -> Option<f64> {
        match self {
            Material::Lead => Some(LEAD_DENSITY),
            Material::Tungsten => Some(TUNGSTEN_DENSITY),
            Material::TungstenPrinted => Some(TUNGSTEN_DENSITY * PRINTED_RELATIVE_DENSITY),
            Material::Elements(_) => None,
        }
    }

    /// μ/ρ at `energy_kev`, cm²/g.
    pub fn mass_attenuation(&self, energy_kev: f64) -> Result<f64, RadiationError> {
        match self {
            Material::Lead => attenuation::mass_attenuation("Pb", energy_kev),
            Material::Tungsten | Material::TungstenPrinted => {
                attenuation::mass_attenuation("W", energy_kev)
            }
            Material::Elements(e) => attenuation::mixture_mass_attenuation(e, energy_kev),
        }
    }
}

/// The source: a named isotope (its design line and yields) or a bare energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// A photon energy, keV (no yield: no sensitivity).
    Energy(f64),
    /// An isotope of [`ISOTOPES`].
    Isotope(&'static Isotope),
}

impl Source {
    /// The design energy, keV.
    pub fn energy_kev(&self) -> f64 {
        match self {
            Source::Energy(e) => *e,
            Source::Isotope(i) => i.design().energy_kev,
        }
    }
}

/// The resolved `radiation` section.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Gamma camera, X-ray Soller slits or neutron collimator.
    pub kind: Kind,
    /// The photon source (ignored for neutrons but for the blade absorption).
    pub source: Source,
    /// The septal material.
    pub material: Material,
    /// Its density, g/cm³.
    pub density_g_cm3: f64,
    /// The camera's intrinsic resolution R_i (FWHM), mm.
    pub intrinsic_resolution_mm: Option<f64>,
    /// The gap c from the collimator's back face to the detector's imaging plane, mm.
    pub detector_gap_mm: f64,
    /// Source distances z from the collimator's source-side face, mm (default 100 mm).
    pub distances_mm: Vec<f64>,
    /// Neutron absorption length of the blades, mm (neutron kind): the user's, or from
    /// [`neutron`]'s table when the material is one element of it.
    pub neutron_absorption_length_mm: Option<f64>,
}

/// The default source distance, mm (10 cm from the collimator face).
pub const DEFAULT_DISTANCE: f64 = 100.0;

/// The collimator as radiation sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Hole length L (the plate height), mm.
    pub length_mm: f64,
    /// Hole width d (across flats for hexagons), mm.
    pub hole_mm: f64,
    /// Septal thickness t (the wall), mm.
    pub septa_mm: f64,
    /// Hexagonal holes on a hexagonal lattice (else square on square).
    pub hexagonal: bool,
}

/// One row of the resolution table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResolutionRow {
    /// Source distance z from the collimator's source-side face, mm.
    pub distance_mm: f64,
    /// R_g = d·(L_eff + z + c)/L_eff, mm FWHM.
    pub geometric_fwhm_mm: f64,
    /// R_sys = √(R_g² + R_i²), mm FWHM (`null` without an intrinsic resolution).
    pub system_fwhm_mm: Option<f64>,
}

/// The septal penetration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Penetration {
    /// The shortest septal path w = L·t/(2d + t), mm.
    pub shortest_path_mm: f64,
    /// exp(−μw): the transmission along the shortest path.
    pub analytic_fraction: f64,
    /// The traced fraction of detected photons that crossed at least one septum, source at
    /// the first distance, averaged over its position against the lattice.
    pub traced_fraction: f64,
    /// The traced details: efficiencies and the PSF (geometric against penetrating).
    pub traced: Traced,
}

/// The divergence and transmission of X-ray Soller slits or a neutron collimator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Divergence {
    /// The full width at half maximum of the triangular transmission profile, atan(d/L):
    /// a **full** angle (the half-width at half maximum is half of it), degrees.
    pub fwhm_deg: f64,
    /// The same, radians.
    pub fwhm_rad: f64,
    /// The same, arc-minutes (McStas `Collimator_linear`'s `divergence`).
    pub fwhm_arcmin: f64,
    /// The full base of the triangle, 2·atan(d/L), degrees (no transmission beyond).
    pub base_full_deg: f64,
    /// Peak transmission at normal incidence: the open fraction (area of hole / cell).
    pub peak_transmission: f64,
    /// Transmission through one blade along the shortest septal path, exp(−μw) (X-rays:
    /// μ from the tables; neutrons: 1/absorption length; `null` without one).
    pub blade_transmission: Option<f64>,
}

/// Every radiation figure of a design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadiationReport {
    /// `gamma`, `xray-soller` or `neutron`.
    pub kind: Kind,
    /// The design energy, keV.
    pub energy_kev: f64,
    /// The isotope, when one is named.
    pub isotope: Option<&'static str>,
    /// The septal material.
    pub material: String,
    /// Its density, g/cm³.
    pub density_g_cm3: f64,
    /// μ/ρ (Elam, total with coherent scattering), cm²/g.
    pub mass_attenuation_cm2_g: f64,
    /// μ = (μ/ρ)·ρ, 1/mm.
    pub mu_per_mm: f64,
    /// Hole length L, mm.
    pub length_mm: f64,
    /// Hole width d, mm.
    pub hole_mm: f64,
    /// Septal thickness t, mm.
    pub septa_mm: f64,
    /// How d is measured.
    pub hole_convention: &'static str,
    /// L_eff = L − 2/μ, mm.
    pub effective_length_mm: f64,
    /// The detector gap c, mm.
    pub detector_gap_mm: f64,
    /// The intrinsic resolution R_i, mm (FWHM).
    pub intrinsic_resolution_mm: Option<f64>,
    /// R_g and R_sys at each distance.
    pub resolution: Vec<ResolutionRow>,
    /// K of the efficiency formula.
    pub k: f64,
    /// g = K²·(d/L_eff)²·(d/(d+t))², per emitted photon.
    pub efficiency: f64,
    /// g × the isotope's photons per decay (every line in the table) × 10⁶, cps/MBq.
    pub sensitivity_cps_per_mbq: Option<f64>,
    /// The same in cpm/µCi.
    pub sensitivity_cpm_per_uci: Option<f64>,
    /// The septal penetration, analytic and traced.
    pub penetration: Penetration,
    /// The septa for exp(−μw) = 5 %: t = (6d/μ)/(L − 3/μ), mm (`null` when L ≤ 3/μ).
    pub septa_for_5pct_mm: Option<f64>,
    /// Divergence and transmission (X-ray Soller slits and neutron collimators).
    pub divergence: Option<Divergence>,
    /// The design against the radiation fabrication presets, with the part as made.
    pub fabrication: Vec<fab::Check>,
    /// Where the figures stop holding.
    pub notes: Vec<String>,
}

/// μ of the settings' material at `energy_kev`, 1/mm.
pub fn mu_per_mm(s: &Settings, energy_kev: f64) -> Result<f64, RadiationError> {
    Ok(s.material.mass_attenuation(energy_kev)? * s.density_g_cm3 / 10.0)
}

/// Every figure of `g` under `s`, the penetration traced with `trace`.
pub fn report(
    s: &Settings,
    g: &Geometry,
    trace: &TraceSettings,
) -> Result<RadiationReport, RadiationError> {
    let e = s.source.energy_kev();
    let mass = s.material.mass_attenuation(e)?;
    let mu = mass * s.density_g_cm3 / 10.0;
    let (l, d, t) = (g.length_mm, g.hole_mm, g.septa_mm);
    let l_eff = gamma::effective_length(l, mu);
    if l_eff <= 0.0 {
        return Err(RadiationError::Transparent {
            length_mm: l,
            two_over_mu_mm: 2.0 / mu,
        });
    }
    let c = s.detector_gap_mm;
    let resolution = s
        .distances_mm
        .iter()
        .map(|&z| {
            let r_g = gamma::geometric_resolution(d, l_eff, z, c);
            ResolutionRow {
                distance_mm: z,
                geometric_fwhm_mm: r_g,
                system_fwhm_mm: s
                    .intrinsic_resolution_mm
                    .map(|ri| gamma::system_resolution(r_g, ri)),
            }
        })
        .collect();
    let k = gamma::k_factor(g.hexagonal);
    let efficiency = gamma::efficiency(k, d, t, l_eff);
    let sensitivity = match s.source {
        Source::Isotope(iso) => {
            let mut cps = 0.0;
            for line in iso.lines {
                let l_eff_i = gamma::effective_length(l, mu_per_mm(s, line.energy_kev)?);
                if l_eff_i > 0.0 {
                    cps += gamma::sensitivity_cps_per_mbq(
                        gamma::efficiency(k, d, t, l_eff_i),
                        line.yield_per_decay,
                    );
                }
            }
            Some(cps)
        }
        Source::Energy(_) => None,
    };
    let w = gamma::shortest_septal_path(l, d, t);
    let z0 = s.distances_mm.first().copied().unwrap_or(DEFAULT_DISTANCE);
    let traced = trace::trace(g, mu, z0, c, trace);
    // Hole and cell are similar polygons (squares, or hexagons across flats d and d + t).
    let open = (d / (d + t)).powi(2);
    let divergence = match s.kind {
        Kind::Gamma => None,
        Kind::XraySoller => Some(divergence(l, d, open, Some((-mu * w).exp()))),
        Kind::Neutron => Some(divergence(
            l,
            d,
            open,
            s.neutron_absorption_length_mm.map(|a| (-w / a).exp()),
        )),
    };
    let mut notes = vec![
        format!(
            "d is the hole width {}; the distances z run from the collimator's source-side face (not from the LC plane, as optics.distances do)",
            if g.hexagonal {
                "across flats (hexagonal holes, hexagonal lattice)"
            } else {
                "(side of the square holes, square lattice)"
            }
        ),
        "g and R_g are geometric and small-angle (d ≪ L); L_eff = L − 2/μ holds when rays through a whole septum are rare (μw ≫ 1); datasheet sensitivities are typically 10–25 % below g (septal shadow on the crystal, scatter, energy window)".to_string(),
        "μ from the Elam tables (xraydb crate): photoabsorption + coherent + incoherent scattering; no pair production (below 1.022 MeV it is zero)".to_string(),
    ];
    if matches!(s.material, Material::TungstenPrinted) && s.density_is_default() {
        notes.push(format!(
            "tungsten-printed density {} g/cm³ is an assumption ({} % of {} g/cm³); give radiation.density as measured on your parts",
            s.density_g_cm3,
            PRINTED_RELATIVE_DENSITY * 100.0,
            TUNGSTEN_DENSITY
        ));
    }
    if (-mu * w).exp() > 0.05 {
        notes.push(format!(
            "exp(−μw) = {:.3} exceeds the 5 % criterion: the septa are too thin for {e} keV",
            (-mu * w).exp()
        ));
    }
    if s.kind == Kind::Neutron {
        notes.push("neutron blade transmission uses the thermal (2200 m/s, 25.3 meV) absorption length; the photon figures are for the design energy".to_string());
    }
    Ok(RadiationReport {
        kind: s.kind,
        energy_kev: e,
        isotope: match s.source {
            Source::Isotope(i) => Some(i.name),
            Source::Energy(_) => None,
        },
        material: s.material.name(),
        density_g_cm3: s.density_g_cm3,
        mass_attenuation_cm2_g: mass,
        mu_per_mm: mu,
        length_mm: l,
        hole_mm: d,
        septa_mm: t,
        hole_convention: if g.hexagonal {
            "across flats"
        } else {
            "square side"
        },
        effective_length_mm: l_eff,
        detector_gap_mm: c,
        intrinsic_resolution_mm: s.intrinsic_resolution_mm,
        resolution,
        k,
        efficiency,
        sensitivity_cps_per_mbq: sensitivity,
        sensitivity_cpm_per_uci: sensitivity.map(gamma::cps_per_mbq_to_cpm_per_uci),
        penetration: Penetration {
            shortest_path_mm: w,
            analytic_fraction: (-mu * w).exp(),
            traced_fraction: traced.fraction,
            traced,
        },
        septa_for_5pct_mm: gamma::septa_for_5pct(l, d, mu),
        divergence,
        fabrication: fab::check(g, e)?,
        notes,
    })
}

impl Settings {
    /// True when the density is the material's default.
    pub fn density_is_default(&self) -> bool {
        self.material.default_density() == Some(self.density_g_cm3)
    }
}

/// The triangular transmission of a Soller collimator of hole length `l` and width `d`.
pub fn divergence(l: f64, d: f64, open: f64, blade: Option<f64>) -> Divergence {
    let fwhm = (d / l).atan();
    Divergence {
        fwhm_deg: fwhm.to_degrees(),
        fwhm_rad: fwhm,
        fwhm_arcmin: fwhm.to_degrees() * 60.0,
        base_full_deg: 2.0 * fwhm.to_degrees(),
        peak_transmission: open,
        blade_transmission: blade,
    }
}
