//! The fabrication processes soller knows and the limits each imposes.
//!
//! # Design
//!
//! [`Preset`] is a closed enum; its key is the name in design files and flags, and
//! [`Preset::limits`] is the one table of figures, each [`Limit`] carrying its [`Source`]
//! and a phrase on what it is (`docs/fabrication.md` cites them).

use serde::Serialize;

use crate::model::InputError;

use super::{Limit, Limits, MaskLimits, Source};

/// The fabrication processes soller knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Fused deposition modelling (desktop filament printer).
    Fdm,
    /// Stereolithography (desktop resin printer).
    Sla,
    /// Material jetting, Stratasys J750 (the paper's printer).
    Polyjet,
    /// Two-photon laser lithography (direct laser writing).
    TwoPhoton,
    /// Deep X-ray lithography (LIGA), synchrotron exposure.
    DeepXray,
    /// UV mask lithography of a thick negative resist (SU-8), contact or proximity exposure.
    UvMask,
}

/// Every preset, in the order reports list them.
pub const PRESETS: [Preset; 6] = [
    Preset::Fdm,
    Preset::Sla,
    Preset::Polyjet,
    Preset::TwoPhoton,
    Preset::DeepXray,
    Preset::UvMask,
];

/// The preset names accepted in design files and on the command line.
pub const PRESET_NAMES: &str = "fdm, sla, polyjet, two-photon, deep-xray, uv-mask";

impl Preset {
    /// The name used in files and flags, e.g. `two-photon`.
    pub fn key(self) -> &'static str {
        match self {
            Preset::Fdm => "fdm",
            Preset::Sla => "sla",
            Preset::Polyjet => "polyjet",
            Preset::TwoPhoton => "two-photon",
            Preset::DeepXray => "deep-xray",
            Preset::UvMask => "uv-mask",
        }
    }

    /// A readable name, e.g. `PolyJet (Stratasys J750)`.
    pub fn title(self) -> &'static str {
        match self {
            Preset::Fdm => "FDM (desktop filament printer, 0.4 mm nozzle)",
            Preset::Sla => "SLA (desktop resin printer)",
            Preset::Polyjet => "PolyJet (Stratasys J750)",
            Preset::TwoPhoton => "Two-photon laser lithography",
            Preset::DeepXray => "Deep X-ray lithography (LIGA)",
            Preset::UvMask => "UV mask lithography (SU-8)",
        }
    }

    /// Parses a preset name (case-insensitive; `deep-x-ray`, `liga`, `2pp` and `j750` are
    /// accepted as aliases). `field` names the field or flag in the error.
    pub fn parse(field: &str, s: &str) -> Result<Preset, InputError> {
        let k = s.trim().to_ascii_lowercase().replace('_', "-");
        Ok(match k.as_str() {
            "fdm" => Preset::Fdm,
            "sla" => Preset::Sla,
            "polyjet" | "j750" => Preset::Polyjet,
            "two-photon" | "2pp" => Preset::TwoPhoton,
            "deep-xray" | "deep-x-ray" | "liga" => Preset::DeepXray,
            "uv-mask" | "uv" | "su-8" | "su8" => Preset::UvMask,
            _ => {
                return Err(InputError::new(
                    field,
                    format!("\"{}\"", s.trim()),
                    format!("must be one of {PRESET_NAMES}"),
                ));
            }
        })
    }

    /// The preset's limits, each with its source.
    pub fn limits(self) -> Limits {
        use Source::*;
        let l = |value: f64, source: Source, note: &'static str| Limit {
            value,
            source,
            note: note.to_string(),
        };
        match self {
            Preset::Fdm => Limits {
                min_wall: l(0.8, Vendor, "two extrusion widths of a 0.4 mm nozzle"),
                min_hole: l(2.0, Vendor, "typical service-bureau minimum hole"),
                max_aspect_wall: l(10.0, Assumption, "no vendor figure; thin tall walls wobble"),
                max_aspect_hole: l(10.0, Assumption, "no vendor figure"),
                max_width: l(250.0, Vendor, "Prusa MK4 build plate"),
                max_depth: l(210.0, Vendor, "Prusa MK4 build plate"),
                max_height: l(220.0, Vendor, "Prusa MK4 build height"),
                write_field: None,
                mask: None,
            },
            Preset::Sla => Limits {
                min_wall: l(0.4, Vendor, "supported wall (0.6 mm unsupported)"),
                min_hole: l(0.5, Vendor, "typical minimum hole"),
                max_aspect_wall: l(10.0, Assumption, "no vendor figure"),
                max_aspect_hole: l(10.0, Assumption, "no vendor figure; resin must drain"),
                max_width: l(145.0, Vendor, "Formlabs Form 3 build volume"),
                max_depth: l(145.0, Vendor, "Formlabs Form 3 build volume"),
                max_height: l(185.0, Vendor, "Formlabs Form 3 build volume"),
                write_field: None,
                mask: None,
            },
            Preset::Polyjet => Limits {
                min_wall: l(
                    0.8,
                    Paper,
                    "the paper's practical limit on its J750 (vendor minimum 0.6 mm)",
                ),
                min_hole: l(
                    0.8,
                    Paper,
                    "the paper printed 0.8 mm holes; vendor minimum 0.5 mm",
                ),
                max_aspect_wall: l(
                    10.0,
                    Assumption,
                    "no vendor figure; the paper's prototype has H/g = 7.5",
                ),
                max_aspect_hole: l(
                    10.0,
                    Assumption,
                    "no vendor figure; support must be cleaned out of the holes (prototype: 7.5)",
                ),
                max_width: l(490.0, Vendor, "J750 tray"),
                max_depth: l(390.0, Vendor, "J750 tray"),
                max_height: l(200.0, Vendor, "J750 tray"),
                write_field: None,
                mask: None,
            },
            Preset::TwoPhoton => Limits {
                min_wall: l(0.0005, Literature, "sub-µm critical dimensions are routine"),
                min_hole: l(0.0005, Literature, "sub-µm critical dimensions are routine"),
                max_aspect_wall: l(
                    10.0,
                    Literature,
                    "free-standing polymer walls collapse on development beyond ~10",
                ),
                max_aspect_hole: l(10.0, Literature, "developer must clear the holes"),
                max_width: l(100.0, Vendor, "stage travel / substrate with stitching"),
                max_depth: l(100.0, Vendor, "stage travel / substrate with stitching"),
                max_height: l(8.0, Vendor, "maximum structure height"),
                write_field: Some(l(
                    0.2,
                    Literature,
                    "galvo write field of a high-NA objective (~200 µm); larger parts are stitched",
                )),
                mask: None,
            },
            Preset::DeepXray => Limits {
                min_wall: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                min_hole: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                max_aspect_wall: l(100.0, Literature, "aspect ratios of order 50–100"),
                max_aspect_hole: l(100.0, Literature, "aspect ratios of order 50–100"),
                max_width: l(100.0, Literature, "4-inch substrate"),
                max_depth: l(100.0, Literature, "4-inch substrate"),
                max_height: l(3.0, Literature, "resist thickness up to a few mm"),
                write_field: None,
                mask: Some(MaskLimits {
                    min_feature: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                    min_space: l(0.001, Paper, "the paper: structure sizes of 1 µm"),
                    field: l(
                        60.0,
                        Assumption,
                        "X-ray mask membrane window; soller default (ask the beamline)",
                    ),
                    max_aspect: l(100.0, Literature, "aspect ratios of order 50–100"),
                }),
            },
            Preset::UvMask => Limits {
                min_wall: l(
                    0.002,
                    Vendor,
                    "SU-8 contact exposure, thick resist: ~2 µm lines",
                ),
                min_hole: l(
                    0.002,
                    Vendor,
                    "SU-8 contact exposure, thick resist: ~2 µm trenches",
                ),
                max_aspect_wall: l(
                    15.0,
                    Literature,
                    "SU-8 walls beyond ~10–20:1 bend or collapse on development",
                ),
                max_aspect_hole: l(15.0, Literature, "developer must clear narrow trenches"),
                max_width: l(100.0, Vendor, "4-inch wafer"),
                max_depth: l(100.0, Vendor, "4-inch wafer"),
                max_height: l(1.0, Vendor, "SU-8 layers up to ~1 mm in several coats"),
                write_field: None,
                mask: Some(MaskLimits {
                    min_feature: l(0.002, Vendor, "chrome-on-glass mask, contact exposure"),
                    min_space: l(0.002, Vendor, "chrome-on-glass mask, contact exposure"),
                    field: l(100.0, Vendor, "5-inch mask plate for a 4-inch wafer"),
                    max_aspect: l(15.0, Literature, "SU-8 high-aspect-ratio lithography"),
                }),
            },
        }
    }
}
