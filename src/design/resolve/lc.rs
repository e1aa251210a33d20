//! The `lc` section: every field validated and every default filled in ([`resolve_lc`]),
//! with the attenuation (`"0.5 /mm"`, `"3 dB/mm"`, …) and colour (`"#rrggbb"`) strings parsed.
//! Errors name the field (`lc.neck_width`), the value and the limit.

use crate::lc::design::{
    DEFAULT_APERTURES_PER_EDGE, DEFAULT_ATTENUATION, DEFAULT_BRIDGE_WIDTH, DEFAULT_CHAMBER_DEPTH,
    DEFAULT_FIBRE_DIAMETER, DEFAULT_FIBRES_PER_APERTURE, DEFAULT_NECK_WIDTH,
    DEFAULT_SAMPLES_PER_FIBRE, DEFAULT_SENSING_SIDE, DEFAULT_THICKNESS, MAX_MEASUREMENTS,
    default_layers,
};
use crate::lc::{Lc, LcLayer};
use crate::units::{self, format_length};

use super::out_of_range;
use crate::design::DesignError;
use crate::design::file::LcFile;
use crate::design::text::{ATTENUATION_UNITS, LengthText};

/// Parses an attenuation string into 1/mm; it must be finite and ≥ 0.
pub fn parse_attenuation(field: &str, s: &str) -> Result<f64, DesignError> {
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
        ));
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
pub fn resolve_lc(f: &LcFile) -> Result<Lc, DesignError> {
    let len = |name: &str, t: &Option<LengthText>, default: f64| -> Result<f64, DesignError> {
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
        ));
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
        ));
    }
    if bridge_width >= chamber_depth {
        return Err(out_of_range(
            "lc.bridge_width",
            text(&f.bridge_width, bridge_width),
            format!(
                "must be less than lc.chamber_depth = {} (the slits between chambers would vanish)",
                format_length(chamber_depth)
            ),
        ));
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
        ));
    }

    let layers = match &f.layers {
        None => default_layers(),
        Some(v) if v.is_empty() => {
            return Err(out_of_range(
                "lc.layers",
                "[]",
                "must list at least one layer (or omit the key for the default layer)",
            ));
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
                    ));
                }
                if let Some(c) = name
                    .chars()
                    .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | ' ')))
                {
                    return Err(out_of_range(
                        &field,
                        format!("\"{}\"", l.name),
                        format!("contains '{c}'; use letters, digits, '-', '_', '.', ' '"),
                    ));
                }
                if out.iter().any(|o| o.name == name) {
                    return Err(out_of_range(
                        &field,
                        format!("\"{}\"", l.name),
                        "repeats an earlier layer's name; names must be unique",
                    ));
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
    use crate::lc::Lc;

    #[test]
    fn lc_defaults_match_the_paper_counts() {
        let lc = resolve_lc(&LcFile::default()).unwrap();
        assert_eq!(lc, Lc::default());
        assert_eq!(lc.apertures(), 128);
        assert_eq!(lc.fibres(), 3456);
        assert_eq!(lc.measurements(), 6912);
        assert_eq!(lc.pitch(), 6.75);
    }

    #[test]
    fn lc_attenuation_units() {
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
    fn lc_to_file_round_trips() {
        let lc = Lc {
            attenuation_per_mm: 0.1 + 0.2,
            neck_width: 1.0 / 3.0,
            ..Lc::default()
        };
        let again = resolve_lc(&crate::design::resolved::lc_file(&lc)).unwrap();
        assert_eq!(again, lc);
    }
}
