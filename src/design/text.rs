//! Quantity text types of the design file. Every quantity is a string with a unit (`"6 mm"`,
//! `"15.19 deg"`, `"0.01 /mm"`); a bare number is refused when the file is read, with a message
//! that suggests the quantity's own unit. Each type describes its pattern to the JSON Schema,
//! so that an editor can complete and check a design file. Parsing the text into millimetres
//! is [`crate::units`]'s job; these types only carry the text as written, so that messages can
//! quote it.

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Deserializer, Serialize};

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

/// Regex (ECMA-262) of a photon-energy string.
pub fn energy_pattern() -> String {
    format!(r"^\s*\+?{NUM}\s*(eV|keV|MeV)\s*$")
}
/// Regex (ECMA-262) of a mass-density string.
pub fn density_pattern() -> String {
    format!(r"^\s*\+?{NUM}\s*(g/cm3|g/cm\^3|g/cm³|g/cc|kg/m3|kg/m\^3|kg/m³)\s*$")
}

quantity_text!(
    EnergyText,
    "keV",
    "Energy",
    energy_pattern(),
    "A photon energy with a unit: eV, keV or MeV, e.g. \"140.5 keV\"."
);
quantity_text!(
    DensityText,
    "g/cm3",
    "Density",
    density_pattern(),
    "A mass density with a unit: g/cm3 (g/cm^3, g/cm³, g/cc) or kg/m3, e.g. \"15.4 g/cm3\"."
);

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
