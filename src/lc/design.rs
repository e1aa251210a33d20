//! The `lc` section of the design file: the luminescent-concentrator film, its edge
//! apertures, the fibres behind them and the layers of the stack.
//!
//! # Design
//!
//! As in [`crate::design`], two layers of types: [`LcFile`] mirrors the JSON (unit strings,
//! `deny_unknown_fields`, `JsonSchema`), [`Lc`] is the resolved, validated contract with the
//! geometry (`f64` millimetres, counts as `usize`). Every key is optional; an empty `"lc": {}`
//! is the default film, whose numbers come from `/work/shared/reference/lc-edge-apertures.md`
//! (the paper's 32 apertures per edge, 27 fibres per aperture, two samples per fibre, 300 µm
//! film; a 216 mm sensing side so that 27 × 250 µm fibres fill the 6.75 mm pitch exactly).
//!
//! The aperture model is **our reconstruction** (the sources give counts, not dimensions);
//! the neck width, chamber depth, bridge width and attenuation defaults are our choices,
//! documented in `docs/design-format.md`, and every one of them is a parameter.
//!
//! [`resolve`] refuses what cannot be built, naming the field: fibres wider than the chamber
//! base (`fibres_per_aperture × fibre_diameter > pitch`), necks as wide as the pitch or wider,
//! a bridge as thick as the chamber depth or thicker, repeated layer names, bad colours.

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Deserializer, Serialize};

use crate::design::{DesignError, LengthText};
use crate::units::{self, format_length};

/// Default side of the square sensing area, mm (216 mm = 32 × 27 × 250 µm).
pub const DEFAULT_SENSING_SIDE: f64 = 216.0;
/// Default film thickness, mm (the prototype's 300 µm Makrofol LISA film).
pub const DEFAULT_THICKNESS: f64 = 0.3;
/// Default apertures per edge (the paper's 128 apertures on four edges).
pub const DEFAULT_APERTURES_PER_EDGE: usize = 32;
/// Default neck (pinhole) width, mm. Our choice; not given by any source.
pub const DEFAULT_NECK_WIDTH: f64 = 0.25;
/// Default chamber depth (sensing boundary to outer film edge), mm. Our choice: 3 mm, a little
/// under half the default pitch (3.375 mm), so that each aperture's fan of sampled lines spans
/// ±atan(3.3125 / 3) = ±47.8° about the edge normal (outermost sample centres 3.3125 mm off
/// axis) and the four edges together cover every Radon angle θ ∈ [0°, 180°) with 2.8° of
/// overlap. A chamber as deep as the pitch (6.75 mm) gives ±26.1° fans and leaves ~40 % of
/// the angles unsampled (a limited-angle tomograph); see `crate::camera::radon_coverage`.
pub const DEFAULT_CHAMBER_DEPTH: f64 = 3.0;
/// Default bridge width (slit apex to outer film edge), mm. Our choice.
pub const DEFAULT_BRIDGE_WIDTH: f64 = 0.5;
/// Default fibres per aperture (the paper's 3456 fibres on 128 apertures).
pub const DEFAULT_FIBRES_PER_APERTURE: usize = 27;
/// Default fibre diameter, mm (27 × 250 µm = 6.75 mm = the default pitch).
pub const DEFAULT_FIBRE_DIAMETER: f64 = 0.25;
/// Default samples per fibre (the paper's "two values per fibre").
pub const DEFAULT_SAMPLES_PER_FIBRE: usize = 2;
/// Default attenuation coefficient μ, 1/mm (an e-folding length of 10 cm). Our choice.
pub const DEFAULT_ATTENUATION: f64 = 0.01;
/// Largest number of measurements (4 × apertures × fibres × samples) accepted.
pub const MAX_MEASUREMENTS: usize = 10_000_000;

/// One resolved layer of the LC stack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LcLayer {
    /// Name (unique in the stack; also the glTF node name).
    pub name: String,
    /// Dye or sensitive band, free text (may be empty).
    pub dye: String,
    /// Display colour, sRGB.
    pub colour: [u8; 3],
}

impl LcLayer {
    /// The colour as `#rrggbb`.
    pub fn colour_hex(&self) -> String {
        let [r, g, b] = self.colour;
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}

/// The resolved LC film (millimetres; μ in 1/mm). See the module docs and
/// `docs/design-format.md` for the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Lc {
    /// Side A of the square sensing area, mm.
    pub sensing_side: f64,
    /// Film thickness t (every layer), mm.
    pub thickness: f64,
    /// Apertures per edge N_a.
    pub apertures_per_edge: usize,
    /// Neck width w_p at the sensing-area boundary, mm.
    pub neck_width: f64,
    /// Chamber depth h from the sensing boundary to the outer film edge, mm.
    pub chamber_depth: f64,
    /// Bridge width b: how far each slit stops short of the outer edge, mm.
    pub bridge_width: f64,
    /// Fibres per aperture N_f.
    pub fibres_per_aperture: usize,
    /// Fibre diameter d_f, mm.
    pub fibre_diameter: f64,
    /// Samples per fibre s_f.
    pub samples_per_fibre: usize,
    /// Attenuation coefficient μ, 1/mm.
    pub attenuation_per_mm: f64,
    /// The layers of the stack, top (next to the collimator) first.
    pub layers: Vec<LcLayer>,
}

impl Default for Lc {
    /// The defaults listed in the module constants, one layer "green".
    fn default() -> Self {
        Lc {
            sensing_side: DEFAULT_SENSING_SIDE,
            thickness: DEFAULT_THICKNESS,
            apertures_per_edge: DEFAULT_APERTURES_PER_EDGE,
            neck_width: DEFAULT_NECK_WIDTH,
            chamber_depth: DEFAULT_CHAMBER_DEPTH,
            bridge_width: DEFAULT_BRIDGE_WIDTH,
            fibres_per_aperture: DEFAULT_FIBRES_PER_APERTURE,
            fibre_diameter: DEFAULT_FIBRE_DIAMETER,
            samples_per_fibre: DEFAULT_SAMPLES_PER_FIBRE,
            attenuation_per_mm: DEFAULT_ATTENUATION,
            layers: default_layers(),
        }
    }
}

/// The default stack: the prototype's single Makrofol LISA Green layer.
pub fn default_layers() -> Vec<LcLayer> {
    vec![LcLayer {
        name: "green".into(),
        dye: "Bayer Makrofol LISA Green".into(),
        colour: [0x3c, 0xb0, 0x43],
    }]
}

impl Lc {
    /// Aperture pitch p = A / N_a, mm; also the width of each chamber base.
    pub fn pitch(&self) -> f64 {
        self.sensing_side / self.apertures_per_edge as f64
    }

    /// Side of the whole film, A + 2h, mm.
    pub fn film_side(&self) -> f64 {
        self.sensing_side + 2.0 * self.chamber_depth
    }

    /// Apertures on the four edges.
    pub fn apertures(&self) -> usize {
        4 * self.apertures_per_edge
    }

    /// Fibres on the four edges.
    pub fn fibres(&self) -> usize {
        self.apertures() * self.fibres_per_aperture
    }

    /// Measurements (rows of T): fibres × samples.
    pub fn measurements(&self) -> usize {
        self.fibres() * self.samples_per_fibre
    }

    /// Closed slits cut through the film: N_a − 1 between the chambers of each edge plus one
    /// at each corner (= 4·N_a). This is the genus of the film solid.
    pub fn slits(&self) -> usize {
        4 * self.apertures_per_edge
    }

    /// Analytic area of the film face, mm²: (A + 2h)² − 2·N_a·(p − w_p)·(h − b) − 2·(h − b)²
    /// (square less 4(N_a − 1) triangular slits and four corner slits, each corner slit two
    /// half-slits plus the right triangle that joins them).
    pub fn film_area(&self) -> f64 {
        let s = self.film_side();
        let d = self.chamber_depth - self.bridge_width;
        s * s
            - 2.0 * self.apertures_per_edge as f64 * (self.pitch() - self.neck_width) * d
            - 2.0 * d * d
    }

    /// The section in the file format, every key filled in, each quantity a unit string that
    /// parses back to the identical `f64`.
    pub fn to_file(&self) -> LcFile {
        let len = |v: f64| LengthText(units::length_to_string(v));
        LcFile {
            sensing_side: Some(len(self.sensing_side)),
            thickness: Some(len(self.thickness)),
            apertures_per_edge: Some(self.apertures_per_edge as u32),
            neck_width: Some(len(self.neck_width)),
            chamber_depth: Some(len(self.chamber_depth)),
            bridge_width: Some(len(self.bridge_width)),
            fibres_per_aperture: Some(self.fibres_per_aperture as u32),
            fibre_diameter: Some(len(self.fibre_diameter)),
            samples_per_fibre: Some(self.samples_per_fibre as u32),
            attenuation: Some(AttenuationText(format!("{} /mm", self.attenuation_per_mm))),
            layers: Some(
                self.layers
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
}

// ---------------------------------------------------------------------------------------
// File types
// ---------------------------------------------------------------------------------------

/// An attenuation coefficient with an inverse-length unit, e.g. `"0.01 /mm"`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(transparent)]
pub struct AttenuationText(pub String);

impl<'de> Deserialize<'de> for AttenuationText {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = AttenuationText;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a string with an inverse-length unit, e.g. \"0.01 /mm\"")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<AttenuationText, E> {
                Ok(AttenuationText(v.to_string()))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<AttenuationText, E> {
                Err(no_unit(v))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<AttenuationText, E> {
                Err(no_unit(v))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<AttenuationText, E> {
                Err(no_unit(v))
            }
        }
        d.deserialize_any(V)
    }
}

fn no_unit<E: serde::de::Error>(v: impl std::fmt::Display) -> E {
    E::custom(format!(
        "{v} has no unit; write a string with an inverse-length unit, e.g. \"{v} /mm\""
    ))
}

/// The inverse-length units accepted for `lc.attenuation`, as listed in messages.
pub const ATTENUATION_UNITS: &str = "/mm, 1/mm, mm^-1, /cm, 1/cm, cm^-1, /m, 1/m, m^-1";

/// Regex (ECMA-262) of an attenuation string.
pub fn attenuation_pattern() -> String {
    r"^\s*\+?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*(1?/(mm|cm|m)|(mm|cm|m)\^?-1)\s*$".to_string()
}

impl JsonSchema for AttenuationText {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Attenuation".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "type": "string",
            "pattern": attenuation_pattern(),
            "description": "An attenuation coefficient ≥ 0 with an inverse-length unit (/mm, 1/mm, mm^-1, /cm, /m …), e.g. \"0.01 /mm\".",
        })
    }
}

/// The `lc` section: the LC film and its edge apertures. Every key is optional.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LcFile {
    /// Side A of the square sensing area (default 216 mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing_side: Option<LengthText>,
    /// Film thickness t of every layer (default 300 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness: Option<LengthText>,
    /// Apertures per edge N_a, at least 1 (default 32); pitch p = sensing_side / N_a.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub apertures_per_edge: Option<u32>,
    /// Neck (pinhole) width at the sensing boundary, less than the pitch (default 250 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neck_width: Option<LengthText>,
    /// Chamber depth h from the sensing boundary to the outer film edge (default 3 mm: fans of
    /// ±47.8°, full Radon coverage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chamber_depth: Option<LengthText>,
    /// Bridge width: film left between each slit's apex and the outer edge, less than the
    /// chamber depth (default 500 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bridge_width: Option<LengthText>,
    /// Fibres per aperture N_f, at least 1 (default 27).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub fibres_per_aperture: Option<u32>,
    /// Fibre diameter d_f; N_f × d_f must not exceed the pitch (default 250 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fibre_diameter: Option<LengthText>,
    /// Samples per fibre s_f, at least 1 (default 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub samples_per_fibre: Option<u32>,
    /// Attenuation coefficient μ of the film (default "0.01 /mm").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attenuation: Option<AttenuationText>,
    /// The layers of the stack, top (next to the collimator) first; at least one (default one
    /// layer "green", Makrofol LISA Green).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layers: Option<Vec<LcLayerFile>>,
}

/// One layer of the LC stack in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LcLayerFile {
    /// Layer name, unique in the stack: letters, digits, '-', '_', '.', ' '; 1–64 characters.
    pub name: String,
    /// Dye or sensitive band, free text, e.g. "Makrofol LISA Red" or "600-700 nm".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dye: Option<String>,
    /// Display colour as "#rrggbb" (default "#808080").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(regex(pattern = r"^#[0-9A-Fa-f]{6}$"))]
    pub colour: Option<String>,
}

// ---------------------------------------------------------------------------------------
// Resolution
// ---------------------------------------------------------------------------------------

fn out_of_range(field: &str, value: impl Into<String>, limit: impl Into<String>) -> DesignError {
    DesignError::OutOfRange {
        field: field.to_string(),
        value: value.into(),
        limit: limit.into(),
    }
}

/// Parses an attenuation string into 1/mm; it must be finite and ≥ 0.
pub fn parse_attenuation(field: &str, s: &str) -> Result<f64, crate::Error> {
    let value = s.trim();
    let split = value
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '+' | 'e' | 'E' | '-')))
        .unwrap_or(value.len());
    // Keep an exponent's sign but not a unit's leading "-" (there is none in the units).
    let (num, unit) = value.split_at(split);
    let unit = unit.trim();
    if unit.is_empty() {
        return Err(units::UnitError::NoUnit {
            field: field.into(),
            value: value.into(),
            example: format!("{} /mm", num.trim()),
        }
        .into());
    }
    let x = units::parse_number(field, num.trim())?;
    let per_mm = match unit {
        "/mm" | "1/mm" | "mm^-1" | "mm-1" => 1.0,
        "/cm" | "1/cm" | "cm^-1" | "cm-1" => 0.1,
        "/m" | "1/m" | "m^-1" | "m-1" => 0.001,
        _ => {
            return Err(units::UnitError::UnknownUnit {
                field: field.into(),
                value: value.into(),
                unit: unit.into(),
                expected: ATTENUATION_UNITS,
            }
            .into());
        }
    };
    let v = x * per_mm;
    if !v.is_finite() || v < 0.0 {
        return Err(out_of_range(
            field,
            value,
            "must be a finite attenuation ≥ 0 (0 /mm for a lossless film)",
        )
        .into());
    }
    Ok(v)
}

fn parse_colour(field: &str, s: &str) -> Result<[u8; 3], DesignError> {
    let bad = || out_of_range(field, format!("\"{s}\""), "must be a colour \"#rrggbb\"");
    let hex = s.trim().strip_prefix('#').ok_or_else(bad)?;
    if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    Ok([byte(0)?, byte(2)?, byte(4)?])
}

fn count(field: &str, v: Option<u32>, default: usize) -> Result<usize, DesignError> {
    match v {
        None => Ok(default),
        Some(0) => Err(out_of_range(field, "0", "must be at least 1")),
        Some(n) => Ok(n as usize),
    }
}

/// Validates an `lc` section and fills in every default. Errors name the field
/// (`lc.neck_width`), the value and the limit; they exit with code 2.
pub fn resolve(f: &LcFile) -> Result<Lc, crate::Error> {
    let len = |name: &str, t: &Option<LengthText>, default: f64| -> Result<f64, crate::Error> {
        match t {
            Some(t) => Ok(units::parse_positive_length(&format!("lc.{name}"), &t.0)?),
            None => Ok(default),
        }
    };
    let text = |t: &Option<LengthText>, v: f64| {
        t.as_ref()
            .map_or_else(|| format_length(v), |t| t.0.trim().to_string())
    };
    let sensing_side = len("sensing_side", &f.sensing_side, DEFAULT_SENSING_SIDE)?;
    let thickness = len("thickness", &f.thickness, DEFAULT_THICKNESS)?;
    let neck_width = len("neck_width", &f.neck_width, DEFAULT_NECK_WIDTH)?;
    let chamber_depth = len("chamber_depth", &f.chamber_depth, DEFAULT_CHAMBER_DEPTH)?;
    let bridge_width = len("bridge_width", &f.bridge_width, DEFAULT_BRIDGE_WIDTH)?;
    let fibre_diameter = len("fibre_diameter", &f.fibre_diameter, DEFAULT_FIBRE_DIAMETER)?;
    let apertures_per_edge = count(
        "lc.apertures_per_edge",
        f.apertures_per_edge,
        DEFAULT_APERTURES_PER_EDGE,
    )?;
    let fibres_per_aperture = count(
        "lc.fibres_per_aperture",
        f.fibres_per_aperture,
        DEFAULT_FIBRES_PER_APERTURE,
    )?;
    let samples_per_fibre = count(
        "lc.samples_per_fibre",
        f.samples_per_fibre,
        DEFAULT_SAMPLES_PER_FIBRE,
    )?;
    let attenuation_per_mm = match &f.attenuation {
        Some(t) => parse_attenuation("lc.attenuation", &t.0)?,
        None => DEFAULT_ATTENUATION,
    };

    let measurements = 4u128
        * apertures_per_edge as u128
        * fibres_per_aperture as u128
        * samples_per_fibre as u128;
    if measurements > MAX_MEASUREMENTS as u128 {
        return Err(out_of_range(
            "lc.apertures_per_edge",
            apertures_per_edge.to_string(),
            format!(
                "4 × apertures_per_edge × fibres_per_aperture × samples_per_fibre = {measurements} measurements exceed the limit of {MAX_MEASUREMENTS}"
            ),
        )
        .into());
    }

    let pitch = sensing_side / apertures_per_edge as f64;
    if neck_width >= pitch {
        return Err(out_of_range(
            "lc.neck_width",
            text(&f.neck_width, neck_width),
            format!(
                "must be less than the aperture pitch sensing_side / apertures_per_edge = {} (a neck as wide as the pitch leaves no slit between chambers)",
                format_length(pitch)
            ),
        )
        .into());
    }
    if bridge_width >= chamber_depth {
        return Err(out_of_range(
            "lc.bridge_width",
            text(&f.bridge_width, bridge_width),
            format!(
                "must be less than lc.chamber_depth = {} (the slits between chambers would vanish)",
                format_length(chamber_depth)
            ),
        )
        .into());
    }
    let row = fibres_per_aperture as f64 * fibre_diameter;
    if row > pitch * (1.0 + 1e-12) {
        return Err(out_of_range(
            "lc.fibre_diameter",
            text(&f.fibre_diameter, fibre_diameter),
            format!(
                "{fibres_per_aperture} fibres × {} = {} are wider than the chamber base (the pitch) {}; use at most {} per fibre",
                format_length(fibre_diameter),
                format_length(row),
                format_length(pitch),
                format_length(pitch / fibres_per_aperture as f64)
            ),
        )
        .into());
    }

    let layers = match &f.layers {
        None => default_layers(),
        Some(v) if v.is_empty() => {
            return Err(out_of_range(
                "lc.layers",
                "[]",
                "must list at least one layer (or omit the key for the default layer)",
            )
            .into());
        }
        Some(v) => {
            let mut out: Vec<LcLayer> = Vec::with_capacity(v.len());
            for (i, l) in v.iter().enumerate() {
                let field = format!("lc.layers[{i}].name");
                let name = l.name.trim();
                if name.is_empty() || name.chars().count() > 64 {
                    return Err(out_of_range(
                        &field,
                        format!("\"{}\"", l.name),
                        "must be 1 to 64 characters",
                    )
                    .into());
                }
                if let Some(c) = name
                    .chars()
                    .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | ' ')))
                {
                    return Err(out_of_range(
                        &field,
                        format!("\"{}\"", l.name),
                        format!("contains '{c}'; use letters, digits, '-', '_', '.', ' '"),
                    )
                    .into());
                }
                if out.iter().any(|o| o.name == name) {
                    return Err(out_of_range(
                        &field,
                        format!("\"{}\"", l.name),
                        "repeats an earlier layer's name; names must be unique",
                    )
                    .into());
                }
                let colour = match &l.colour {
                    Some(c) => parse_colour(&format!("lc.layers[{i}].colour"), c)?,
                    None => [0x80, 0x80, 0x80],
                };
                out.push(LcLayer {
                    name: name.to_string(),
                    dye: l.dye.clone().unwrap_or_default(),
                    colour,
                });
            }
            out
        }
    };

    Ok(Lc {
        sensing_side,
        thickness,
        apertures_per_edge,
        neck_width,
        chamber_depth,
        bridge_width,
        fibres_per_aperture,
        fibre_diameter,
        samples_per_fibre,
        attenuation_per_mm,
        layers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_paper_counts() {
        let lc = resolve(&LcFile::default()).unwrap();
        assert_eq!(lc, Lc::default());
        assert_eq!(lc.apertures(), 128);
        assert_eq!(lc.fibres(), 3456);
        assert_eq!(lc.measurements(), 6912);
        assert_eq!(lc.pitch(), 6.75);
    }

    #[test]
    fn attenuation_units() {
        assert_eq!(parse_attenuation("a", "0.01 /mm").unwrap(), 0.01);
        assert_eq!(parse_attenuation("a", "1 /cm").unwrap(), 0.1);
        assert_eq!(parse_attenuation("a", "10 m^-1").unwrap(), 0.01);
        assert_eq!(parse_attenuation("a", "0 /mm").unwrap(), 0.0);
        assert_eq!(parse_attenuation("a", "2e-2 1/mm").unwrap(), 0.02);
        assert!(parse_attenuation("a", "0.01").is_err());
        assert!(parse_attenuation("a", "0.01 mm").is_err());
        assert!(parse_attenuation("a", "-0.01 /mm").is_err());
        assert!(parse_attenuation("a", "inf /mm").is_err());
    }

    #[test]
    fn to_file_round_trips() {
        let lc = Lc {
            attenuation_per_mm: 0.1 + 0.2,
            neck_width: 1.0 / 3.0,
            ..Lc::default()
        };
        let again = resolve(&lc.to_file()).unwrap();
        assert_eq!(again, lc);
    }
}
