//! The resolved form: a [`Design`] written back in the file format with every dimension
//! filled in (`design.json`), each quantity a unit string that parses back to the identical
//! `f64`, plus a `derived` object of figures for the reader (ignored when read).

use crate::fab::ProcessChoice;
use crate::lc::Lc;
use crate::model::Lattice;
use crate::model::Outline;
use crate::optics;
use crate::units;

use super::Design;
use super::file::{
    CollimatorFile, DesignFile, LatticeFile, LcFile, LcLayerFile, MaterialFile, MeshFile,
    MixtureFile, OpticsFile, OutlineFile, ProcessFile, RadiationFile,
};
use super::text::{
    AngleText, AttenuationText, DensityText, EnergyText, LengthText, RatioText, SignedLengthText,
};
use crate::radiation::{Material, Settings, Source};

fn len_text(mm: f64) -> LengthText {
    LengthText(units::length_to_string(mm))
}

fn process_file(c: &ProcessChoice) -> ProcessFile {
    let o = &c.overrides;
    let l = |v: Option<f64>| v.map(len_text);
    let r = |v: Option<f64>| v.map(|x| RatioText(format!("{x}")));
    ProcessFile {
        preset: c.preset.key().to_string(),
        min_wall: l(o.min_wall),
        min_hole: l(o.min_hole),
        max_aspect_wall: r(o.max_aspect_wall),
        max_aspect_hole: r(o.max_aspect_hole),
        max_width: l(o.max_width),
        max_depth: l(o.max_depth),
        max_height: l(o.max_height),
        write_field: l(o.write_field),
        two_photon: None,
    }
}

/// The section in the file format, every key filled in, each quantity a unit string that
/// parses back to the identical `f64`.
pub fn lc_file(lc: &Lc) -> LcFile {
    let len = |v: f64| LengthText(units::length_to_string(v));
    LcFile {
        sensing_side: Some(len(lc.sensing_side)),
        thickness: Some(len(lc.thickness)),
        apertures_per_edge: Some(lc.apertures_per_edge as u32),
        neck_width: Some(len(lc.neck_width)),
        chamber_depth: Some(len(lc.chamber_depth)),
        bridge_width: Some(len(lc.bridge_width)),
        fibres_per_aperture: Some(lc.fibres_per_aperture as u32),
        fibre_diameter: Some(len(lc.fibre_diameter)),
        samples_per_fibre: Some(lc.samples_per_fibre as u32),
        attenuation: Some(AttenuationText(format!("{} /mm", lc.attenuation_per_mm))),
        layers: Some(
            lc.layers
                .iter()
                .map(|l| LcLayerFile {
                    name: l.name.clone(),
                    dye: Some(l.dye.clone()),
                    colour: Some(l.colour_hex()),
                })
                .collect(),
        ),
    }
}

/// The `radiation` section in the file format, every key filled in (each quantity parses
/// back to the identical `f64`).
pub fn radiation_file(r: &Settings) -> RadiationFile {
    let (energy, isotope) = match r.source {
        Source::Energy(e) => (Some(EnergyText(format!("{e} keV"))), None),
        Source::Isotope(i) => (None, Some(i.name.to_string())),
    };
    RadiationFile {
        kind: Some(r.kind.key().to_string()),
        energy,
        isotope,
        material: Some(match &r.material {
            Material::Elements(e) => MaterialFile::Mixture(MixtureFile {
                elements: e.iter().cloned().collect(),
            }),
            m => MaterialFile::Named(m.name()),
        }),
        density: Some(DensityText(format!("{} g/cm3", r.density_g_cm3))),
        intrinsic_resolution: r.intrinsic_resolution_mm.map(len_text),
        detector_gap: Some(format!("{} mm", r.detector_gap_mm)),
        distances: Some(r.distances_mm.iter().map(|&v| format!("{v} mm")).collect()),
        neutron_absorption_length: r.neutron_absorption_length_mm.map(len_text),
        neutron_absorber: None,
    }
}

impl Design {
    /// The design in the file format with every dimension filled in (alpha, height, pitch,
    /// wall, lattice, border, bend radius, wavelengths, distances, chord tolerance), each as a
    /// unit string that parses back to the identical `f64`, so that
    /// `parse_str(&d.resolved_json().to_string())` returns `d`. A `derived` object adds the
    /// hole width, flat α, FOV, f, NA, L and the open-area fraction (ignored when read).
    pub fn resolved_json(&self) -> Result<serde_json::Value, serde_json::Error> {
        let c = &self.collimator;
        let file = DesignFile {
            name: self.name.clone(),
            collimator: CollimatorFile {
                alpha: Some(AngleText(units::angle_to_string(c.alpha_deg))),
                height: Some(len_text(c.height)),
                pitch: Some(len_text(c.pitch)),
                wall: Some(len_text(c.wall)),
                lattice: Some(match c.lattice {
                    Lattice::Square => LatticeFile::Square,
                    Lattice::Hexagonal => LatticeFile::Hexagonal,
                }),
                outline: match c.outline {
                    Outline::Rectangle { width, depth } => OutlineFile::Rectangle {
                        width: len_text(width),
                        depth: len_text(depth),
                    },
                    Outline::Circle { diameter } => OutlineFile::Circle {
                        diameter: len_text(diameter),
                    },
                },
                border: Some(len_text(c.border)),
                bend_radius: c
                    .bend_radius
                    .map(|r| SignedLengthText(units::length_to_string(r))),
            },
            optics: Some(OpticsFile {
                wavelengths: Some(
                    self.optics
                        .wavelengths
                        .iter()
                        .map(|&v| len_text(v))
                        .collect(),
                ),
                distances: Some(self.optics.distances.iter().map(|&v| len_text(v)).collect()),
                resolution_target: self.optics.resolution_target.map(len_text),
                wall_index: Some(self.optics.wall_index.to_string()),
            }),
            mesh: Some(MeshFile {
                chord_tolerance: Some(len_text(self.mesh.chord_tolerance)),
                bend_tolerance: Some(len_text(self.mesh.bend_tolerance)),
            }),
            process: self.process.as_ref().map(|c| ProcessFile {
                two_photon: self.two_photon.as_ref().map(super::litho::two_photon_file),
                ..process_file(c)
            }),
            lc: self.lc.as_ref().map(lc_file),
            litho: self.litho.as_ref().map(super::litho::litho_file),
            radiation: self.radiation.as_ref().map(radiation_file),
            derived: Some(self.derived()),
        };
        serde_json::to_value(&file)
    }

    fn derived(&self) -> serde_json::Map<String, serde_json::Value> {
        use serde_json::json;
        let c = &self.collimator;
        let a = c.hole_width();
        let alpha = c.alpha_deg.to_radians();
        let na = optics::numerical_aperture(alpha);
        let f = optics::transmission_1d(c.pitch, c.wall);
        let beta = optics::beta_rad(c.outline.bend_width(), c.curvature());
        let shape = c.lattice.hole_shape();
        let r = |x: f64| units::round_sig(x, 12);
        let mut m = serde_json::Map::new();
        m.insert("note".into(), json!("written by soller; ignored when read"));
        m.insert("hole".into(), json!(units::length_to_string(a)));
        m.insert(
            "alpha_flat_deg".into(),
            json!(r(optics::alpha_flat_rad(c.height, a).to_degrees())),
        );
        m.insert("beta_deg".into(), json!(r(beta.to_degrees())));
        m.insert(
            "fov_deg".into(),
            json!(r(optics::fov_rad(alpha, beta).to_degrees())),
        );
        m.insert("numerical_aperture".into(), json!(r(na)));
        m.insert("transmission_1d".into(), json!(r(f)));
        m.insert(
            "light_gathering".into(),
            json!(r(optics::light_gathering(na, f))),
        );
        m.insert(
            "open_area_fraction".into(),
            json!(r(optics::open_area_fraction(c.pitch, c.wall, shape))),
        );
        m
    }
}
