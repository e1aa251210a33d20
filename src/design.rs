//! The design file: format, parsing, validation, the resolved form and the JSON Schema.
//!
//! # Design
//!
//! Two layers of types:
//!
//! * The **file types** ([`DesignFile`], [`CollimatorFile`], …) mirror the JSON exactly:
//!   every quantity is a unit string (`"6 mm"`, `"15.19 deg"`), every struct has
//!   `deny_unknown_fields`, and they derive `JsonSchema` so that `soller schema` describes
//!   precisely what is accepted. They also serialise, which gives the resolved file.
//! * The **resolved types** ([`Design`], [`Collimator`], …) are the contract with geometry
//!   and build: plain `f64` millimetres and degrees, every derived dimension filled in,
//!   validated.
//!
//! [`resolve`] turns the first into the second: it parses every quantity with its field path
//! for messages, completes the collimator from any three of alpha/height/pitch/wall with
//! [`crate::solve`], and checks every rule in `docs/design-format.md`. Errors are one line
//! and name the field path (`collimator.wall`), the value and the limit; JSON errors carry
//! line and column.

use std::path::Path;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Deserializer, Serialize};
use thiserror::Error;

use crate::optics;
use crate::solve::{self, Labels, Problem, SolveError};
use crate::units::{self, format_length};

pub use crate::model::{
    Collimator, DEFAULT_BEND_TOLERANCE_MAX, DEFAULT_BORDER_MAX, DEFAULT_CHORD_TOLERANCE, Lattice,
    MeshSettings, OpticsSettings, Outline,
};

/// A validated design.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name; also the default output folder `out/<name>/`.
    pub name: String,
    /// The collimator.
    pub collimator: Collimator,
    /// Optics settings.
    pub optics: OpticsSettings,
    /// Mesh settings.
    pub mesh: MeshSettings,
    /// The fabrication process the design is meant for, when it names one.
    pub process: Option<crate::fab::ProcessChoice>,
    /// The LC film under the collimator, when the file has an `lc` section.
    pub lc: Option<crate::lc::Lc>,
    /// GDSII settings, when the file has a `litho` section (defaults otherwise).
    pub litho: Option<crate::io::gds::LithoSettings>,
    /// Two-photon job settings, when the process section has `two_photon` (defaults otherwise).
    pub two_photon: Option<crate::io::gwl::TwoPhotonSettings>,
}

/// Errors in a design file or in the flags that stand for one.
#[derive(Debug, Error)]
pub enum DesignError {
    /// A field is out of range.
    #[error("{field} = {value}: {limit}")]
    OutOfRange {
        /// The field or flag, e.g. `collimator.wall`.
        field: String,
        /// The value given, as written.
        value: String,
        /// The limit it breaks.
        limit: String,
    },
    /// The file is not valid JSON or does not match the format (unknown key, wrong type…).
    #[error("{file}: {path}{message}")]
    Format {
        /// The file (or `<string>`).
        file: String,
        /// The field path followed by ": ", or empty.
        path: String,
        /// serde's message, with line and column.
        message: String,
    },
    /// The file could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The collimator does not give enough quantities.
    #[error("collimator: {0}")]
    Incomplete(String),
}

// ---------------------------------------------------------------------------------------
// Quantity text types
// ---------------------------------------------------------------------------------------

fn no_unit_error<E: serde::de::Error>(v: impl std::fmt::Display, unit: &str) -> E {
    E::custom(format!(
        "{v} has no unit; write a string with a unit, e.g. \"{v} {unit}\""
    ))
}

macro_rules! quantity_text {
    ($name:ident, $unit:literal, $schema_name:literal, $pattern:expr, $desc:literal) => {
        #[doc = $desc]
        #[derive(Debug, Clone, PartialEq, Eq, Serialize)]
        #[serde(transparent)]
        pub struct $name(pub String);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl serde::de::Visitor<'_> for V {
                    type Value = $name;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        write!(f, "a string with a unit, e.g. \"6 {}\"", $unit)
                    }
                    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<$name, E> {
                        Ok($name(v.to_string()))
                    }
                    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<$name, E> {
                        Err(no_unit_error(v, $unit))
                    }
                    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<$name, E> {
                        Err(no_unit_error(v, $unit))
                    }
                    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<$name, E> {
                        Err(no_unit_error(v, $unit))
                    }
                }
                d.deserialize_any(V)
            }
        }

        impl JsonSchema for $name {
            fn schema_name() -> std::borrow::Cow<'static, str> {
                $schema_name.into()
            }
            fn json_schema(_: &mut SchemaGenerator) -> Schema {
                json_schema!({
                    "type": "string",
                    "pattern": $pattern,
                    "description": $desc,
                })
            }
        }
    };
}

const NUM: &str = r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?";

/// Regex (ECMA-262) of a positive length string.
pub fn positive_length_pattern() -> String {
    format!(r"^\s*\+?{NUM}\s*(nm|um|µm|μm|mm|cm|m)\s*$")
}
/// Regex (ECMA-262) of a signed length string.
pub fn signed_length_pattern() -> String {
    format!(r"^\s*[+-]?{NUM}\s*(nm|um|µm|μm|mm|cm|m)\s*$")
}
/// Regex (ECMA-262) of an angle string.
pub fn angle_pattern() -> String {
    format!(r"^\s*\+?{NUM}\s*(deg|°|rad|mrad)\s*$")
}

quantity_text!(
    LengthText,
    "mm",
    "PositiveLength",
    positive_length_pattern(),
    "A positive length with a unit: nm, um, µm, μm, mm, cm or m, e.g. \"6 mm\", \"800 um\". Zero is refused."
);
quantity_text!(
    SignedLengthText,
    "mm",
    "SignedLength",
    signed_length_pattern(),
    "A signed, nonzero length with a unit (nm, um, µm, μm, mm, cm, m), e.g. \"-150 mm\"."
);
quantity_text!(
    AngleText,
    "deg",
    "Angle",
    angle_pattern(),
    "An angle with a unit: deg, °, rad or mrad, e.g. \"15.19 deg\"; strictly between 0° and 180°."
);

// ---------------------------------------------------------------------------------------
// File types
// ---------------------------------------------------------------------------------------

/// A design file (JSON). See `docs/design-format.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "soller design")]
pub struct DesignFile {
    /// Design name; also the output folder name. Letters, digits, '-', '_', '.'; not starting
    /// with '.', no "..", at most 100 characters.
    #[schemars(regex(pattern = r"^[A-Za-z0-9_-][A-Za-z0-9._-]{0,99}$"))]
    pub name: String,
    /// The collimator plate.
    pub collimator: CollimatorFile,
    /// Optical evaluation settings (default: 450, 550, 650 nm; 3 cm, 13 cm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optics: Option<OpticsFile>,
    /// Mesh settings (default chord tolerance 10 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshFile>,
    /// Fabrication process: a preset and optional overrides of its limits (default: none;
    /// reports then check every preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub process: Option<ProcessFile>,
    /// The luminescent-concentrator film and its edge apertures (see `soller lc`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lc: Option<crate::lc::LcFile>,
    /// GDSII mask settings: layer map and alignment marks (see `docs/litho.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub litho: Option<crate::design_litho::LithoFile>,
    /// Derived figures written by soller into resolved designs; ignored when read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derived: Option<serde_json::Map<String, serde_json::Value>>,
}

/// The collimator: any three of alpha/height/pitch/wall (all four if consistent within
/// 0.01°), the lattice, the outline, the border and an optional bend radius.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CollimatorFile {
    /// Collimation angle α (Eq. 1, with curvature when bent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<AngleText>,
    /// Plate height H.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<LengthText>,
    /// Hole pitch w (hole + wall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<LengthText>,
    /// Wall thickness g (< pitch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall: Option<LengthText>,
    /// Lattice and hole shape (default square).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<LatticeFile>,
    /// Plate outline, centred on the origin.
    pub outline: OutlineFile,
    /// Solid border inside the outline (default min(1 mm, smaller outline dimension / 10));
    /// must be less than half the smaller dimension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub border: Option<LengthText>,
    /// Signed bend radius of the LC side about the y axis: positive convex, negative concave;
    /// omitted for a flat plate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_radius: Option<SignedLengthText>,
}

/// Lattice names in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum LatticeFile {
    /// Square lattice of square holes.
    Square,
    /// Hexagonal lattice of hexagonal holes (honeycomb).
    Hexagonal,
}

/// The outline: exactly one of `rectangle` or `circle`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum OutlineFile {
    /// A rectangle: width along x (the bend direction), depth along y.
    Rectangle {
        /// Along x.
        width: LengthText,
        /// Along y.
        depth: LengthText,
    },
    /// A disc.
    Circle {
        /// Diameter.
        diameter: LengthText,
    },
}

/// Optics settings in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OpticsFile {
    /// Wavelengths for the diffraction check (default 450 nm, 550 nm, 650 nm); at least one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelengths: Option<Vec<LengthText>>,
    /// Emitter distances from the LC plane for the blur table (default 3 cm, 13 cm); each
    /// must exceed the height; at least one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distances: Option<Vec<LengthText>>,
    /// Largest acceptable blur diameter b = 2·tan(α/2)·d (Eq. 3); reports draw it on the
    /// blur plot and give the largest distance that meets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution_target: Option<LengthText>,
}

/// Mesh settings in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MeshFile {
    /// Largest distance between a curved outline and its polygon (default 10 um).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chord_tolerance: Option<LengthText>,
    /// Largest distance between a facet of a bent mesh and the true cylinder
    /// (default min(1 um, 1% of the wall)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_tolerance: Option<LengthText>,
}

/// A dimensionless ratio written as a string, e.g. `"50"` (a JSON number is accepted too).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(transparent)]
pub struct RatioText(pub String);

impl<'de> Deserialize<'de> for RatioText {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = RatioText;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a positive number without unit, e.g. \"50\"")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RatioText, E> {
                Ok(RatioText(v.to_string()))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<RatioText, E> {
                Ok(RatioText(v.to_string()))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<RatioText, E> {
                Ok(RatioText(v.to_string()))
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<RatioText, E> {
                Ok(RatioText(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

impl JsonSchema for RatioText {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Ratio".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "type": ["string", "number"],
            "pattern": format!(r"^\s*\+?{NUM}\s*$"),
            "description": "A positive dimensionless ratio, e.g. \"50\" (H/g or H/a).",
        })
    }
}

/// The fabrication process of a design: a preset and optional overrides of its limits.
/// See `docs/fabrication.md` for every preset value and its source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProcessFile {
    /// The preset: fdm, sla, polyjet, two-photon, deep-xray or uv-mask.
    #[schemars(regex(pattern = r"^(fdm|sla|polyjet|two-photon|deep-xray|uv-mask)$"))]
    pub preset: String,
    /// Thinnest wall g the process makes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_wall: Option<LengthText>,
    /// Narrowest hole a the process makes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_hole: Option<LengthText>,
    /// Largest wall aspect ratio H/g.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_aspect_wall: Option<RatioText>,
    /// Largest hole aspect ratio H/a.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_aspect_hole: Option<RatioText>,
    /// Largest part width (one side of the build area).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_width: Option<LengthText>,
    /// Largest part depth (the other side of the build area).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_depth: Option<LengthText>,
    /// Tallest part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_height: Option<LengthText>,
    /// Write field beyond which the part is stitched (two-photon lithography).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub write_field: Option<LengthText>,
    /// The stitched two-photon job (`--format gwl`): field, slicing, hatching, laser, limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub two_photon: Option<crate::design_litho::TwoPhotonFile>,
}

/// Resolves a `process` section: the preset name and every override.
pub fn resolve_process(p: &ProcessFile) -> Result<crate::fab::ProcessChoice, crate::Error> {
    let preset = crate::fab::Preset::parse("process.preset", &p.preset)?;
    let len = |name: &str, t: &Option<LengthText>| -> Result<Option<f64>, crate::Error> {
        Ok(opt(t, |t| {
            units::parse_positive_length(&format!("process.{name}"), &t.0)
        })?)
    };
    let ratio = |name: &str, t: &Option<RatioText>| -> Result<Option<f64>, crate::Error> {
        let Some(t) = t else { return Ok(None) };
        let field = format!("process.{name}");
        let v = units::parse_number(&field, &t.0)?;
        if v.is_nan() || v <= 0.0 {
            return Err(out_of_range(&field, t.0.trim(), "must be a positive ratio (> 0)").into());
        }
        Ok(Some(v))
    };
    Ok(crate::fab::ProcessChoice {
        preset,
        overrides: crate::fab::Overrides {
            min_wall: len("min_wall", &p.min_wall)?,
            min_hole: len("min_hole", &p.min_hole)?,
            max_aspect_wall: ratio("max_aspect_wall", &p.max_aspect_wall)?,
            max_aspect_hole: ratio("max_aspect_hole", &p.max_aspect_hole)?,
            max_width: len("max_width", &p.max_width)?,
            max_depth: len("max_depth", &p.max_depth)?,
            max_height: len("max_height", &p.max_height)?,
            write_field: len("write_field", &p.write_field)?,
        },
    })
}

fn process_file(c: &crate::fab::ProcessChoice) -> ProcessFile {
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

// ---------------------------------------------------------------------------------------
// Parsing and resolution
// ---------------------------------------------------------------------------------------

/// Parses JSON text into the file types (no validation beyond the format). `file` names the
/// source in messages.
pub fn parse_file(json: &str, file: &str) -> Result<DesignFile, crate::Error> {
    Ok(parse_json(json, file)?)
}

/// Parses JSON text into any serde file type, with errors that name the key path (or, for
/// syntax errors, the line and column). Shared by every file format soller reads.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    json: &str,
    file: &str,
) -> Result<T, DesignError> {
    let de = &mut serde_json::Deserializer::from_str(json);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let syntax = e.inner().is_syntax() || e.inner().is_eof();
        let path = if syntax || path.is_empty() || path == "." {
            String::new()
        } else {
            format!("{path}: ")
        };
        DesignError::Format {
            file: file.to_string(),
            path,
            message: e.into_inner().to_string(),
        }
    })
}

/// Reads, parses and validates a design file.
pub fn load(path: &Path) -> Result<Design, crate::Error> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
        file: file.clone(),
        source,
    })?;
    resolve(&parse_file(&text, &file)?)
}

/// Reads and parses a design file without resolving it (for `soller solve --design`).
pub fn load_file(path: &Path) -> Result<DesignFile, crate::Error> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
        file: file.clone(),
        source,
    })?;
    parse_file(&text, &file)
}

/// Parses and validates a design given as JSON text.
pub fn parse_str(json: &str) -> Result<Design, crate::Error> {
    resolve(&parse_file(json, "<design>")?)
}

fn out_of_range(field: &str, value: &str, limit: impl Into<String>) -> DesignError {
    DesignError::OutOfRange {
        field: field.to_string(),
        value: value.to_string(),
        limit: limit.into(),
    }
}

/// Checks a design name: letters, digits, '-', '_', '.'; not empty, not starting with '.',
/// no "..", at most 100 characters.
pub fn check_name(name: &str) -> Result<(), DesignError> {
    let bad = |why: &str| Err(out_of_range("name", &format!("\"{name}\""), why));
    if name.is_empty() {
        return bad("must not be empty");
    }
    if name.chars().count() > 100 {
        return bad("must be at most 100 characters");
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')))
    {
        return bad(&format!(
            "contains '{c}'; a name is a folder name: use letters, digits, '-', '_', '.'"
        ));
    }
    if name.starts_with('.') || name.contains("..") {
        return bad("must not start with '.' or contain \"..\"");
    }
    Ok(())
}

/// The quantities of a collimator section, parsed (lengths mm, α degrees), before solving.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CollimatorInputs {
    /// α, degrees.
    pub alpha_deg: Option<f64>,
    /// H.
    pub height: Option<f64>,
    /// w.
    pub pitch: Option<f64>,
    /// g.
    pub wall: Option<f64>,
    /// Signed bend radius.
    pub bend_radius: Option<f64>,
    /// Lattice (default square).
    pub lattice: Lattice,
    /// Outline.
    pub outline: Option<Outline>,
}

fn opt<T>(
    v: &Option<T>,
    f: impl Fn(&T) -> Result<f64, units::UnitError>,
) -> Result<Option<f64>, units::UnitError> {
    v.as_ref().map(f).transpose()
}

/// Parses the quantities of a collimator section (every unit and sign rule; no solving).
pub fn collimator_inputs(c: &CollimatorFile) -> Result<CollimatorInputs, crate::Error> {
    let p = "collimator";
    let alpha_deg = opt(&c.alpha, |t| {
        units::parse_collimation_angle_deg(&format!("{p}.alpha"), &t.0)
    })?;
    let len = |name: &str, t: &Option<LengthText>| {
        opt(t, |t| {
            units::parse_positive_length(&format!("{p}.{name}"), &t.0)
        })
    };
    let height = len("height", &c.height)?;
    let pitch = len("pitch", &c.pitch)?;
    let wall = len("wall", &c.wall)?;
    let bend_radius = opt(&c.bend_radius, |t| {
        units::parse_nonzero_length(&format!("{p}.bend_radius"), &t.0)
    })?;
    let outline = match &c.outline {
        OutlineFile::Rectangle { width, depth } => Outline::Rectangle {
            width: units::parse_positive_length("collimator.outline.rectangle.width", &width.0)?,
            depth: units::parse_positive_length("collimator.outline.rectangle.depth", &depth.0)?,
        },
        OutlineFile::Circle { diameter } => Outline::Circle {
            diameter: units::parse_positive_length(
                "collimator.outline.circle.diameter",
                &diameter.0,
            )?,
        },
    };
    let lattice = match c.lattice {
        None | Some(LatticeFile::Square) => Lattice::Square,
        Some(LatticeFile::Hexagonal) => Lattice::Hexagonal,
    };
    if let (Some(w), Some(g)) = (pitch, wall)
        && g >= w
    {
        return Err(out_of_range(
            "collimator.wall",
            &text(&c.wall),
            format!("must be less than collimator.pitch = {}", format_length(w)),
        )
        .into());
    }
    Ok(CollimatorInputs {
        alpha_deg,
        height,
        pitch,
        wall,
        bend_radius,
        lattice,
        outline: Some(outline),
    })
}

fn text(t: &Option<LengthText>) -> String {
    t.as_ref().map_or(String::new(), |t| t.0.trim().to_string())
}

/// Maps a solve error to the design's vocabulary: Eq. 1 domain errors are about
/// `collimator.bend_radius`.
fn solve_err(e: SolveError, bend_text: &str) -> crate::Error {
    match e {
        SolveError::Optics(
            oe @ (optics::OpticsError::BadBend { .. }
            | optics::OpticsError::HoleTooWideForBend { .. }),
        ) => out_of_range("collimator.bend_radius", bend_text, oe.to_string()).into(),
        other => other.into(),
    }
}

/// Validates a design file and resolves every dimension.
pub fn resolve(f: &DesignFile) -> Result<Design, crate::Error> {
    check_name(&f.name)?;
    let c = &f.collimator;
    let inp = collimator_inputs(c)?;
    let bend_text = c
        .bend_radius
        .as_ref()
        .map_or(String::new(), |t| t.0.trim().to_string());
    let n = [inp.alpha_deg, inp.height, inp.pitch, inp.wall]
        .iter()
        .filter(|v| v.is_some())
        .count();
    if n < 3 {
        let mut have = Vec::new();
        for (name, v) in [
            ("alpha", inp.alpha_deg),
            ("height", inp.height),
            ("pitch", inp.pitch),
            ("wall", inp.wall),
        ] {
            if v.is_some() {
                have.push(name);
            }
        }
        return Err(DesignError::Incomplete(format!(
            "give three of alpha, height, pitch, wall (all four if consistent); given: {}",
            if have.is_empty() {
                "none".to_string()
            } else {
                have.join(", ")
            }
        ))
        .into());
    }
    let problem = Problem {
        alpha_deg: inp.alpha_deg,
        height: inp.height,
        pitch: inp.pitch,
        wall: inp.wall,
        bend_radius: inp.bend_radius,
        labels: Labels::DESIGN,
        ..Problem::new()
    };
    let sol = solve::solve(&problem).map_err(|e| solve_err(e, &bend_text))?;
    let outline = inp
        .outline
        .ok_or_else(|| DesignError::Incomplete("outline is required".to_string()))?;

    // Border.
    let smaller = outline.smaller_dimension();
    let border = match &c.border {
        Some(t) => {
            let b = units::parse_positive_length("collimator.border", &t.0)?;
            if b >= smaller / 2.0 {
                return Err(out_of_range(
                    "collimator.border",
                    t.0.trim(),
                    format!(
                        "must be less than half the outline's smaller dimension ({})",
                        format_length(smaller / 2.0)
                    ),
                )
                .into());
            }
            b
        }
        None => DEFAULT_BORDER_MAX.min(smaller / 10.0),
    };

    // Bend: Eq. 1 domain (already checked by solve through alpha_rad) and at most one turn.
    if let Some(r) = inp.bend_radius {
        let a = sol.pitch - sol.wall;
        optics::check_bend(sol.height, a, 1.0 / r)
            .map_err(|e| out_of_range("collimator.bend_radius", &bend_text, e.to_string()))?;
        let w = outline.bend_width();
        if (w / r).abs() >= 2.0 * std::f64::consts::PI {
            return Err(out_of_range(
                "collimator.bend_radius",
                &bend_text,
                format!(
                    "the plate's width along the bend, {}, would wrap a full turn or more (|W/r| ≥ 2π); |r| must exceed {}",
                    format_length(w),
                    format_length(w / (2.0 * std::f64::consts::PI))
                ),
            )
            .into());
        }
    }

    // Optics settings.
    let mut optics_settings = OpticsSettings::default();
    if let Some(o) = &f.optics {
        if let Some(ws) = &o.wavelengths {
            if ws.is_empty() {
                return Err(out_of_range(
                    "optics.wavelengths",
                    "[]",
                    "must list at least one wavelength (or omit the key for the defaults)",
                )
                .into());
            }
            optics_settings.wavelengths = ws
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    units::parse_positive_length(&format!("optics.wavelengths[{i}]"), &t.0)
                })
                .collect::<Result<_, _>>()?;
        }
        if let Some(ds) = &o.distances {
            if ds.is_empty() {
                return Err(out_of_range(
                    "optics.distances",
                    "[]",
                    "must list at least one distance (or omit the key for the defaults)",
                )
                .into());
            }
            optics_settings.distances = ds
                .iter()
                .enumerate()
                .map(|(i, t)| units::parse_positive_length(&format!("optics.distances[{i}]"), &t.0))
                .collect::<Result<_, _>>()?;
        }
    }
    for (i, &d) in optics_settings.distances.iter().enumerate() {
        if d <= sol.height {
            let given = f
                .optics
                .as_ref()
                .and_then(|o| o.distances.as_ref())
                .and_then(|v| v.get(i))
                .map_or_else(|| format_length(d), |t| t.0.trim().to_string());
            return Err(out_of_range(
                &format!("optics.distances[{i}]"),
                &given,
                format!(
                    "must exceed the collimator height {} (distances run from the LC plane to an emitter above the plate)",
                    format_length(sol.height)
                ),
            )
            .into());
        }
    }

    if let Some(t) = f.optics.as_ref().and_then(|o| o.resolution_target.as_ref()) {
        optics_settings.resolution_target = Some(units::parse_positive_length(
            "optics.resolution_target",
            &t.0,
        )?);
    }
    let process = f.process.as_ref().map(resolve_process).transpose()?;

    let mut mesh = MeshSettings::default();
    if let Some(t) = f.mesh.as_ref().and_then(|m| m.chord_tolerance.as_ref()) {
        mesh.chord_tolerance = units::parse_positive_length("mesh.chord_tolerance", &t.0)?;
    }
    mesh.bend_tolerance = DEFAULT_BEND_TOLERANCE_MAX.min(0.01 * sol.wall);
    if let Some(t) = f.mesh.as_ref().and_then(|m| m.bend_tolerance.as_ref()) {
        mesh.bend_tolerance = units::parse_positive_length("mesh.bend_tolerance", &t.0)?;
    }

    Ok(Design {
        name: f.name.clone(),
        collimator: Collimator {
            height: sol.height,
            pitch: sol.pitch,
            wall: sol.wall,
            alpha_deg: sol.alpha_deg,
            lattice: inp.lattice,
            outline,
            border,
            bend_radius: inp.bend_radius,
        },
        optics: optics_settings,
        mesh,
        process,
        lc: f.lc.as_ref().map(crate::lc::design::resolve).transpose()?,
        litho: f
            .litho
            .as_ref()
            .map(crate::design_litho::resolve_litho)
            .transpose()?,
        two_photon: f
            .process
            .as_ref()
            .and_then(|p| p.two_photon.as_ref())
            .map(crate::design_litho::resolve_two_photon)
            .transpose()?,
    })
}

fn len_text(mm: f64) -> LengthText {
    LengthText(units::length_to_string(mm))
}

impl Design {
    /// The design in the file format with every dimension filled in (alpha, height, pitch,
    /// wall, lattice, border, bend radius, wavelengths, distances, chord tolerance), each as a
    /// unit string that parses back to the identical `f64`, so that
    /// `parse_str(&d.resolved_json().to_string())` returns `d`. A `derived` object adds the
    /// hole width, flat α, FOV, f, NA, L and the open-area fraction (ignored when read).
    pub fn resolved_json(&self) -> serde_json::Value {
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
            }),
            mesh: Some(MeshFile {
                chord_tolerance: Some(len_text(self.mesh.chord_tolerance)),
                bend_tolerance: Some(len_text(self.mesh.bend_tolerance)),
            }),
            process: self.process.as_ref().map(|c| ProcessFile {
                two_photon: self
                    .two_photon
                    .as_ref()
                    .map(crate::design_litho::two_photon_file),
                ..process_file(c)
            }),
            lc: self.lc.as_ref().map(crate::lc::Lc::to_file),
            litho: self.litho.as_ref().map(crate::design_litho::litho_file),
            derived: Some(self.derived()),
        };
        serde_json::to_value(&file).unwrap_or(serde_json::Value::Null)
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

/// The JSON Schema of the design-file format (draft 2020-12), as `soller schema` prints it.
pub fn schema() -> serde_json::Value {
    let s = schemars::schema_for!(DesignFile);
    serde_json::to_value(&s).unwrap_or(serde_json::Value::Null)
}
