//! The design file's micro-fabrication sections (issue 10): `litho` (GDSII layer map and
//! alignment marks) and `process.two_photon` (the stitched two-photon job).
//!
//! File types mirror the JSON (unit strings, `deny_unknown_fields`, JSON Schema); the resolve
//! functions turn them into the model's [`LithoSettings`] and [`TwoPhotonSettings`], with
//! errors naming the field.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::DesignError;
use super::text::{LengthText, RatioText};
use crate::model::{
    InputError, LayerMap, LayerSpec, LithoSettings, MarkStyle, ScanMode, TwoPhotonSettings,
};
use crate::units;

/// GDSII settings: the layer map and the alignment marks. See `docs/litho.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LithoFile {
    /// Layer/datatype of each kind of shape, as "layer/datatype" (default holes 1/0, walls 2/0,
    /// outline 3/0, marks 4/0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<LayersFile>,
    /// Alignment marks (default: crosses of min(border/2, 200 um)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marks: Option<MarksFile>,
}

/// The layer map, each entry "layer/datatype" (0..=255 / 0..=255).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LayersFile {
    /// Holes (default "1/0").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holes: Option<String>,
    /// Walls, the outline less the holes (default "2/0").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<String>,
    /// Outline (default "3/0").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outline: Option<String>,
    /// Alignment marks and the label (default "4/0").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marks: Option<String>,
}

/// Alignment marks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MarksFile {
    /// "cross" (default), "square" or "none".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(regex(pattern = r"^(cross|square|none)$"))]
    pub style: Option<String>,
    /// Span of a mark (default min(border/2, 200 um)); at most the border.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<LengthText>,
}

/// Two-photon job settings. See `docs/litho.md` for the defaults and their sources.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TwoPhotonFile {
    /// Side of the write field used per block (default 300 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<LengthText>,
    /// Largest field the objective allows (default 400 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective_field: Option<LengthText>,
    /// Slice distance (default 0.3 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slice: Option<LengthText>,
    /// Hatch distance (default 0.2 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hatch: Option<LengthText>,
    /// Overlap of neighbouring blocks (default 1 um); "0 um" allowed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap: Option<String>,
    /// LaserPower, percent (default 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub laser_power: Option<RatioText>,
    /// ScanSpeed, a length per second, e.g. "10 mm/s" (default 10 mm/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_speed: Option<String>,
    /// FindInterfaceAt (default 0.5 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub find_interface_at: Option<String>,
    /// Time per stage move, e.g. "2 s" (default 2 s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage_move_time: Option<String>,
    /// Largest acceptable write time, e.g. "24 h" (default 24 h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_write_time: Option<String>,
    /// "galvo" (default) or "piezo".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(regex(pattern = r"^(galvo|piezo)$"))]
    pub scan_mode: Option<String>,
}

fn out_of_range(field: &str, value: &str, limit: &str) -> DesignError {
    DesignError::Input(InputError::new(field, value.trim(), limit))
}

fn layer(field: &str, s: &str) -> Result<LayerSpec, DesignError> {
    let bad = || {
        out_of_range(
            field,
            s,
            "must be \"layer/datatype\", each 0..=255, e.g. \"1/0\"",
        )
    };
    let (l, d) = s.trim().split_once('/').ok_or_else(bad)?;
    let l: i16 = l.trim().parse().map_err(|_| bad())?;
    let d: i16 = d.trim().parse().map_err(|_| bad())?;
    if !(0..=255).contains(&l) || !(0..=255).contains(&d) {
        return Err(bad());
    }
    Ok(LayerSpec {
        layer: l,
        datatype: d,
    })
}

/// Resolves the `litho` section.
pub fn resolve_litho(f: &LithoFile) -> Result<LithoSettings, DesignError> {
    let mut layers = LayerMap::default();
    if let Some(l) = &f.layers {
        for (name, v, slot) in [
            ("holes", &l.holes, &mut layers.holes),
            ("walls", &l.walls, &mut layers.walls),
            ("outline", &l.outline, &mut layers.outline),
            ("marks", &l.marks, &mut layers.marks),
        ] {
            if let Some(t) = v {
                *slot = layer(&format!("litho.layers.{name}"), t)?;
            }
        }
        let all = [layers.holes, layers.walls, layers.outline, layers.marks];
        for (i, a) in all.iter().enumerate() {
            if all[..i].contains(a) {
                let names = ["holes", "walls", "outline", "marks"];
                return Err(out_of_range(
                    &format!("litho.layers.{}", names[i]),
                    &format!("{}/{}", a.layer, a.datatype),
                    "must differ from every other layer of the map",
                ));
            }
        }
    }
    let mut s = LithoSettings {
        layers,
        ..LithoSettings::default()
    };
    if let Some(m) = &f.marks {
        if let Some(st) = &m.style {
            s.marks = match st.trim().to_ascii_lowercase().as_str() {
                "cross" => MarkStyle::Cross,
                "square" => MarkStyle::Square,
                "none" => MarkStyle::None,
                _ => {
                    return Err(out_of_range(
                        "litho.marks.style",
                        st,
                        "must be one of cross, square, none",
                    ));
                }
            };
        }
        if let Some(t) = &m.size {
            s.mark_size = Some(units::parse_positive_length("litho.marks.size", &t.0)?);
        }
    }
    Ok(s)
}

/// A duration such as "2 s", "30 min", "24 h", "3 d", in seconds.
fn duration(field: &str, s: &str) -> Result<f64, DesignError> {
    let t = s.trim();
    let (num, unit) = t
        .find(|c: char| c.is_ascii_alphabetic())
        .map(|i| (&t[..i], t[i..].trim()))
        .unwrap_or((t, ""));
    let scale = match unit {
        "s" => 1.0,
        "min" => 60.0,
        "h" => 3600.0,
        "d" => 86400.0,
        _ => {
            return Err(out_of_range(
                field,
                s,
                "must be a duration with a unit: s, min, h or d, e.g. \"24 h\"",
            ));
        }
    };
    let v = units::parse_number(field, num)?;
    if !(v.is_finite() && v >= 0.0) {
        return Err(out_of_range(field, s, "must be zero or positive"));
    }
    Ok(v * scale)
}

/// Resolves `process.two_photon`.
pub fn resolve_two_photon(f: &TwoPhotonFile) -> Result<TwoPhotonSettings, DesignError> {
    let p = "process.two_photon";
    let mut s = TwoPhotonSettings::default();
    let um = |name: &str, t: &Option<LengthText>, slot: &mut f64| -> Result<(), DesignError> {
        if let Some(t) = t {
            *slot = units::parse_positive_length(&format!("{p}.{name}"), &t.0)? * 1e3;
        }
        Ok(())
    };
    um("field", &f.field, &mut s.field_um)?;
    um(
        "objective_field",
        &f.objective_field,
        &mut s.objective_field_um,
    )?;
    um("slice", &f.slice, &mut s.slice_um)?;
    um("hatch", &f.hatch, &mut s.hatch_um)?;
    for (name, t, slot) in [
        ("overlap", &f.overlap, &mut s.overlap_um),
        (
            "find_interface_at",
            &f.find_interface_at,
            &mut s.find_interface_at_um,
        ),
    ] {
        if let Some(t) = t {
            let field = format!("{p}.{name}");
            let v = units::parse_length(&field, t)?;
            if v < 0.0 {
                return Err(out_of_range(&field, t, "must not be negative"));
            }
            *slot = v * 1e3;
        }
    }
    if let Some(t) = &f.laser_power {
        s.laser_power = units::parse_number(&format!("{p}.laser_power"), &t.0)?;
    }
    if let Some(t) = &f.scan_speed {
        let field = format!("{p}.scan_speed");
        let len = t.trim().strip_suffix("/s").ok_or_else(|| {
            out_of_range(&field, t, "must be a length per second, e.g. \"10 mm/s\"")
        })?;
        s.scan_speed_um_s = units::parse_positive_length(&field, len)? * 1e3;
    }
    if let Some(t) = &f.stage_move_time {
        s.stage_move_s = duration(&format!("{p}.stage_move_time"), t)?;
    }
    if let Some(t) = &f.max_write_time {
        s.max_write_time_s = duration(&format!("{p}.max_write_time"), t)?;
    }
    if let Some(t) = &f.scan_mode {
        s.scan_mode = match t.trim().to_ascii_lowercase().as_str() {
            "galvo" => ScanMode::Galvo,
            "piezo" => ScanMode::Piezo,
            _ => {
                return Err(out_of_range(
                    &format!("{p}.scan_mode"),
                    t,
                    "must be galvo or piezo",
                ));
            }
        };
    }
    crate::io::gwl::check_settings(&s).map_err(|e| match e {
        crate::io::gwl::GwlError::Input(i) => DesignError::Input(i),
        other => DesignError::Input(InputError::new(p, "", other.to_string())),
    })?;
    Ok(s)
}

/// The `litho` section of a resolved design.
pub fn litho_file(s: &LithoSettings) -> LithoFile {
    let l = |v: LayerSpec| Some(format!("{}/{}", v.layer, v.datatype));
    LithoFile {
        layers: Some(LayersFile {
            holes: l(s.layers.holes),
            walls: l(s.layers.walls),
            outline: l(s.layers.outline),
            marks: l(s.layers.marks),
        }),
        marks: Some(MarksFile {
            style: Some(
                match s.marks {
                    MarkStyle::Cross => "cross",
                    MarkStyle::Square => "square",
                    MarkStyle::None => "none",
                }
                .into(),
            ),
            size: s.mark_size.map(|v| LengthText(units::length_to_string(v))),
        }),
    }
}

/// The `process.two_photon` section of a resolved design.
pub fn two_photon_file(s: &TwoPhotonSettings) -> TwoPhotonFile {
    let l = |um: f64| Some(LengthText(format!("{um} um")));
    TwoPhotonFile {
        field: l(s.field_um),
        objective_field: l(s.objective_field_um),
        slice: l(s.slice_um),
        hatch: l(s.hatch_um),
        overlap: Some(format!("{} um", s.overlap_um)),
        laser_power: Some(RatioText(format!("{}", s.laser_power))),
        scan_speed: Some(format!("{} um/s", s.scan_speed_um_s)),
        find_interface_at: Some(format!("{} um", s.find_interface_at_um)),
        stage_move_time: Some(format!("{} s", s.stage_move_s)),
        max_write_time: Some(format!("{} s", s.max_write_time_s)),
        scan_mode: Some(
            match s.scan_mode {
                ScanMode::Galvo => "galvo",
                ScanMode::Piezo => "piezo",
            }
            .into(),
        ),
    }
}
