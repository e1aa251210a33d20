//! Quantities with units, parsed at the edges (design files, command-line flags).
//!
//! # Design
//!
//! Inside soller every length is an `f64` in **millimetres** and every angle an `f64` in
//! **degrees** (optics converts to radians where it computes). Units exist only in text:
//! a quantity is a decimal number, optional white space and a unit, e.g. `6mm`, `6 mm`,
//! `800um`, `800 µm` (µ U+00B5 or μ U+03BC), `550nm`, `3cm`, `1 m`, `15.19deg`,
//! `15.19 °`, `0.26 rad`.
//!
//! A bare number is always refused — `"6"` could mean millimetres or micrometres, a factor
//! of 1000 in a part — with a message that says how to write it. Every error names the field
//! or flag (`collimator.height`, `--height`), the value as written and what was expected, on
//! one line.
//!
//! Conversions divide by powers of ten for units below a millimetre (`800 um` → 800 / 1000)
//! and multiply for units above, so exact decimal inputs give the nearest `f64`.
//!
//! [`format_length`] writes lengths back in a readable unit and is used by the report
//! tables and error messages; [`length_to_string`] writes a length that parses back to the
//! identical `f64` (for resolved design files).

use thiserror::Error;

/// The length units accepted, as listed in error messages.
pub const LENGTH_UNITS: &str = "nm, um, µm, mm, cm, m";
/// The angle units accepted, as listed in error messages.
pub const ANGLE_UNITS: &str = "deg, °, rad, mrad";
/// The photon-energy units accepted (parsed into keV).
pub const ENERGY_UNITS: &str = "eV, keV, MeV";
/// The mass-density units accepted (parsed into g/cm³).
pub const DENSITY_UNITS: &str = "g/cm3, g/cm^3, g/cm³, g/cc, kg/m3, kg/m^3";

/// `s` with its control characters escaped (`\n` as `\\n`, `\r` as `\\r`, `\t` as `\\t`, any
/// other as `\\u{…}`, also U+2028/U+2029), so that a value echoed in a message keeps the
/// message on one line (`error: FIELD = VALUE: LIMIT`). Text without such characters is
/// returned as it is.
pub fn one_line(s: &str) -> std::borrow::Cow<'_, str> {
    let bad = |c: char| c.is_control() || c == '\u{2028}' || c == '\u{2029}' || c == '\u{85}';
    if !s.chars().any(bad) {
        return std::borrow::Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if bad(c) => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// Errors parsing or range-checking a quantity. Each names the field or flag and the value.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum UnitError {
    /// A number without a unit.
    #[error("{field}: \"{}\" has no unit; write e.g. \"{}\"", one_line(.value), one_line(.example))]
    NoUnit {
        /// Field path or flag, e.g. `collimator.height` or `--height`.
        field: String,
        /// The value as written.
        value: String,
        /// The value with a suggested unit, e.g. `6 mm`.
        example: String,
    },
    /// A unit that is not one of the accepted ones (or of the wrong kind).
    #[error("{field}: \"{}\" has unit \"{}\", expected one of {expected}", one_line(.value), one_line(.unit))]
    UnknownUnit {
        /// Field path or flag.
        field: String,
        /// The value as written.
        value: String,
        /// The unit found.
        unit: String,
        /// The units accepted here.
        expected: &'static str,
    },
    /// Text that does not start with a decimal number.
    #[error("{field}: \"{}\" is not a number with a unit; expected e.g. \"{}\"", one_line(.value), one_line(.example))]
    NotANumber {
        /// Field path or flag.
        field: String,
        /// The value as written.
        value: String,
        /// An example of a valid value.
        example: String,
    },
    /// NaN, infinity, or a number too large for `f64`.
    #[error("{field}: \"{}\" is not a finite number", one_line(.value))]
    NotFinite {
        /// Field path or flag.
        field: String,
        /// The value as written.
        value: String,
    },
    /// A quantity outside its allowed range (zero or negative length, zero radius, …).
    #[error("{field}: \"{}\" {limit}", one_line(.value))]
    OutOfRange {
        /// Field path or flag.
        field: String,
        /// The value as written.
        value: String,
        /// The rule it breaks, e.g. `must be a positive length (> 0)`.
        limit: String,
    },
}

/// What kind of quantity a field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Length,
    Angle,
    Energy,
    Density,
}

/// Splits `s` (trimmed) into a leading decimal number and the rest (the unit, trimmed).
/// Returns `None` when `s` does not start with a number.
fn split_number(s: &str) -> Option<(&str, &str)> {
    let b = s.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut digits = i - int_start;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let frac_start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        digits += i - frac_start;
    }
    if digits == 0 {
        return None;
    }
    // Exponent, only if followed by digits (so "6 e" is not swallowed).
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let exp_start = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j > exp_start {
            i = j;
        }
    }
    Some((&s[..i], s[i..].trim()))
}

/// True for spellings of NaN or infinity that `f64::from_str` would accept.
fn is_non_finite_word(s: &str) -> bool {
    let t = s.trim_start_matches(['+', '-']).to_ascii_lowercase();
    t.starts_with("nan") || t.starts_with("inf")
}

/// Scale factor to millimetres (or degrees) of a unit: `(multiplier, divisor)`.
fn unit_factor(kind: Kind, unit: &str) -> Option<(f64, f64)> {
    match kind {
        Kind::Length => match unit {
            "nm" => Some((1.0, 1e6)),
            "um" | "µm" | "μm" => Some((1.0, 1e3)),
            "mm" => Some((1.0, 1.0)),
            "cm" => Some((10.0, 1.0)),
            "m" => Some((1000.0, 1.0)),
            _ => None,
        },
        Kind::Angle => match unit {
            "deg" | "°" => Some((1.0, 1.0)),
            "rad" => Some((180.0, std::f64::consts::PI)),
            "mrad" => Some((180.0, std::f64::consts::PI * 1000.0)),
            _ => None,
        },
        Kind::Energy => match unit {
            "eV" => Some((1.0, 1e3)),
            "keV" => Some((1.0, 1.0)),
            "MeV" => Some((1e3, 1.0)),
            _ => None,
        },
        Kind::Density => match unit {
            "g/cm3" | "g/cm^3" | "g/cm³" | "g/cc" => Some((1.0, 1.0)),
            "kg/m3" | "kg/m^3" | "kg/m³" => Some((1.0, 1e3)),
            _ => None,
        },
    }
}

fn parse_kind(field: &str, s: &str, kind: Kind) -> Result<f64, UnitError> {
    let value = s.trim();
    let (expected, unit_hint) = match kind {
        // A wavelength's suggestion is in nm ("550 nm"), every other length's in mm.
        Kind::Length if field.contains("wavelength") => (LENGTH_UNITS, "nm"),
        Kind::Length => (LENGTH_UNITS, "mm"),
        Kind::Angle => (ANGLE_UNITS, "deg"),
        Kind::Energy => (ENERGY_UNITS, "keV"),
        Kind::Density => (DENSITY_UNITS, "g/cm3"),
    };
    let err_field = field.to_string();
    if is_non_finite_word(value) {
        return Err(UnitError::NotFinite {
            field: err_field,
            value: value.to_string(),
        });
    }
    let Some((num, unit)) = split_number(value) else {
        return Err(UnitError::NotANumber {
            field: err_field,
            value: value.to_string(),
            example: format!("6 {unit_hint}"),
        });
    };
    let x: f64 = num.parse().map_err(|_| UnitError::NotANumber {
        field: field.to_string(),
        value: value.to_string(),
        example: format!("6 {unit_hint}"),
    })?;
    if !x.is_finite() {
        return Err(UnitError::NotFinite {
            field: err_field,
            value: value.to_string(),
        });
    }
    if unit.is_empty() {
        return Err(UnitError::NoUnit {
            field: err_field,
            value: value.to_string(),
            example: format!("{num} {unit_hint}"),
        });
    }
    let Some((mul, div)) = unit_factor(kind, unit) else {
        return Err(UnitError::UnknownUnit {
            field: err_field,
            value: value.to_string(),
            unit: unit.to_string(),
            expected,
        });
    };
    let v = x * mul / div;
    if !v.is_finite() {
        return Err(UnitError::NotFinite {
            field: err_field,
            value: value.to_string(),
        });
    }
    Ok(v)
}

/// Parses a length of any sign (e.g. `"-150 mm"`) into millimetres.
///
/// ```
/// use soller::units::parse_length;
/// assert_eq!(parse_length("h", "6 mm").unwrap(), 6.0);
/// assert_eq!(parse_length("h", "800um").unwrap(), 0.8);
/// assert_eq!(parse_length("h", "-15 cm").unwrap(), -150.0);
/// // A bare number is refused: the message asks for a unit.
/// assert!(parse_length("collimator.height", "6").unwrap_err().to_string().contains("unit"));
/// ```
pub fn parse_length(field: &str, s: &str) -> Result<f64, UnitError> {
    parse_kind(field, s, Kind::Length)
}

/// Parses a length that must be strictly positive (heights, pitches, walls, wavelengths…)
/// into millimetres.
pub fn parse_positive_length(field: &str, s: &str) -> Result<f64, UnitError> {
    let v = parse_length(field, s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(UnitError::OutOfRange {
            field: field.to_string(),
            value: s.trim().to_string(),
            limit: "must be a positive length (> 0)".into(),
        })
    }
}

/// Parses a signed, nonzero length (a bend radius: positive convex, negative concave) into
/// millimetres.
pub fn parse_nonzero_length(field: &str, s: &str) -> Result<f64, UnitError> {
    let v = parse_length(field, s)?;
    if v != 0.0 {
        Ok(v)
    } else {
        Err(UnitError::OutOfRange {
            field: field.to_string(),
            value: s.trim().to_string(),
            limit:
                "must be nonzero (positive = convex, negative = concave; omit it for a flat plate)"
                    .into(),
        })
    }
}

/// Parses an angle into **degrees** (`deg`, `°`, `rad`, `mrad` accepted).
pub fn parse_angle_deg(field: &str, s: &str) -> Result<f64, UnitError> {
    parse_kind(field, s, Kind::Angle)
}

/// Parses a collimation angle into degrees; it must lie strictly between 0° and 180°.
pub fn parse_collimation_angle_deg(field: &str, s: &str) -> Result<f64, UnitError> {
    let v = parse_angle_deg(field, s)?;
    if v > 0.0 && v < 180.0 {
        Ok(v)
    } else {
        Err(UnitError::OutOfRange {
            field: field.to_string(),
            value: s.trim().to_string(),
            limit: "must lie strictly between 0° and 180°".into(),
        })
    }
}

/// Parses a strictly positive photon energy into **keV** (`eV`, `keV`, `MeV` accepted).
///
/// ```
/// use soller::units::parse_energy_kev;
/// assert_eq!(parse_energy_kev("e", "140.5 keV").unwrap(), 140.5);
/// assert_eq!(parse_energy_kev("e", "0.511 MeV").unwrap(), 511.0);
/// assert!(parse_energy_kev("e", "140.5").unwrap_err().to_string().contains("unit"));
/// ```
pub fn parse_energy_kev(field: &str, s: &str) -> Result<f64, UnitError> {
    positive(field, s, parse_kind(field, s, Kind::Energy)?, "energy")
}

/// Parses a strictly positive mass density into **g/cm³** (`g/cm3`, `g/cc`, `kg/m3` …).
///
/// ```
/// use soller::units::parse_density_g_cm3;
/// assert_eq!(parse_density_g_cm3("rho", "15.4 g/cm3").unwrap(), 15.4);
/// assert_eq!(parse_density_g_cm3("rho", "11340 kg/m3").unwrap(), 11.34);
/// ```
pub fn parse_density_g_cm3(field: &str, s: &str) -> Result<f64, UnitError> {
    positive(field, s, parse_kind(field, s, Kind::Density)?, "density")
}

fn positive(field: &str, s: &str, v: f64, what: &str) -> Result<f64, UnitError> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(UnitError::OutOfRange {
            field: field.to_string(),
            value: s.trim().to_string(),
            limit: format!("must be a positive {what} (> 0)"),
        })
    }
}

/// Parses a fraction strictly between 0 and 1, written as a plain number (`"0.05"`) or a
/// percentage (`"5%"`, `"5 %"`).
///
/// ```
/// use soller::units::parse_fraction;
/// assert_eq!(parse_fraction("p", "5%").unwrap(), 0.05);
/// assert_eq!(parse_fraction("p", "0.05").unwrap(), 0.05);
/// assert!(parse_fraction("p", "150%").is_err());
/// ```
pub fn parse_fraction(field: &str, s: &str) -> Result<f64, UnitError> {
    let t = s.trim();
    let v = match t.strip_suffix('%') {
        Some(num) => parse_number(field, num)? / 100.0,
        None => parse_number(field, t)?,
    };
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(UnitError::OutOfRange {
            field: field.to_string(),
            value: t.to_string(),
            limit: "must lie strictly between 0 and 1 (0 % and 100 %)".into(),
        })
    }
}

/// Parses a dimensionless number (no unit allowed), e.g. a light-gathering target.
pub fn parse_number(field: &str, s: &str) -> Result<f64, UnitError> {
    let value = s.trim();
    if is_non_finite_word(value) {
        return Err(UnitError::NotFinite {
            field: field.to_string(),
            value: value.to_string(),
        });
    }
    let bad = || UnitError::NotANumber {
        field: field.to_string(),
        value: value.to_string(),
        example: "0.25".into(),
    };
    let (num, rest) = split_number(value).ok_or_else(bad)?;
    if !rest.is_empty() {
        return Err(UnitError::UnknownUnit {
            field: field.to_string(),
            value: value.to_string(),
            unit: rest.to_string(),
            expected: "no unit (a plain number)",
        });
    }
    let x: f64 = num.parse().map_err(|_| bad())?;
    if !x.is_finite() {
        return Err(UnitError::NotFinite {
            field: field.to_string(),
            value: value.to_string(),
        });
    }
    Ok(x)
}

/// The unit a length of this size (mm, absolute) is shown in: its scale from millimetres
/// and its symbol. nm below 1 µm, µm below 1 mm, mm below 10 m, m above.
fn length_unit(a: f64) -> (f64, &'static str) {
    if a == 0.0 || !a.is_finite() {
        (1.0, "mm")
    } else if a < 1e-3 {
        (1e6, "nm")
    } else if a < 1.0 {
        (1e3, "µm")
    } else if a < 1e4 {
        (1.0, "mm")
    } else {
        (1e-3, "m")
    }
}

/// Formats a length (mm) for people: a unit suited to its size and 6 significant digits,
/// e.g. `6 mm`, `40.0019 µm`, `550 nm`; sizes far outside nm…km get engineering notation
/// in the nearest unit ([`format_number`]), never a long run of zeros.
pub fn format_length(mm: f64) -> String {
    let (scale, unit) = length_unit(mm.abs());
    format!("{} {unit}", format_number(mm * scale))
}

/// Formats several lengths (mm) in one unit, chosen for the largest of them:
/// `(-200, -200, 0) µm`.
pub fn format_lengths(mm: &[f64]) -> String {
    let big = mm.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (scale, unit) = length_unit(big);
    let parts: Vec<String> = mm.iter().map(|v| format_number(v * scale)).collect();
    format!("({}) {unit}", parts.join(", "))
}

/// Formats the extents of a box (mm) in one unit: `2 × 2 × 0.3 mm`.
pub fn format_size(mm: &[f64]) -> String {
    let big = mm.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (scale, unit) = length_unit(big);
    let parts: Vec<String> = mm.iter().map(|v| format_number(v * scale)).collect();
    format!("{} {unit}", parts.join(" × "))
}

/// Formats an area (mm²) with the unit chosen for its size: mm² down to 0.001 mm², then µm²
/// down to 0.001 µm², then nm².
pub fn format_area(mm2: f64) -> String {
    let a = mm2.abs();
    let (v, unit) = if a == 0.0 || !a.is_finite() || a >= 1e-3 {
        (mm2, "mm²")
    } else if a >= 1e-9 {
        (mm2 * 1e6, "µm²")
    } else {
        (mm2 * 1e12, "nm²")
    };
    format!("{} {unit}", format_number(v))
}

/// Formats a volume (mm³) with the unit chosen for its size: mm³ down to 0.001 mm³, then
/// µm³ down to 0.001 µm³, then nm³.
pub fn format_volume(mm3: f64) -> String {
    let a = mm3.abs();
    let (v, unit) = if a == 0.0 || !a.is_finite() || a >= 1e-3 {
        (mm3, "mm³")
    } else if a >= 1e-12 {
        (mm3 * 1e9, "µm³")
    } else {
        (mm3 * 1e18, "nm³")
    };
    format!("{} {unit}", format_number(v))
}

/// Formats a number for people with 6 significant digits: plainly between 0.001 and 10⁶
/// (`0.25`, `15.1893`, `32400`), otherwise in engineering notation, a mantissa in
/// [1, 1000) times a power of ten that is a multiple of 3 (`1.3595 × 10⁻¹⁵`,
/// `215.316 × 10⁻¹⁸`, `2.5 × 10⁹`). Zero is `0`; a non-finite value prints as Rust does
/// (outputs never carry one).
pub fn format_number(x: f64) -> String {
    format_sig(x, 6)
}

/// [`format_number`] with `n` significant digits: `format_sig(7.82e6, 3)` is `7.82 × 10⁶`.
pub fn format_sig(x: f64, n: i32) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() {
        return format!("{x}");
    }
    let r = round_sig(x, n);
    if r == 0.0 || !r.is_finite() {
        return format!("{r}");
    }
    if (1e-3..1e6).contains(&r.abs()) {
        return format!("{r}");
    }
    // Mantissa and exponent from the decimal text: exact where log10 rounds (1e-302) and
    // where 10^e is out of range (subnormals, 10³⁰⁸).
    let sci = format!("{r:e}");
    let (mant, exp) = sci.split_once('e').unwrap_or((sci.as_str(), "0"));
    let mant: f64 = mant.parse().unwrap_or(r);
    let e: i32 = exp.parse().unwrap_or(0);
    let e3 = e.div_euclid(3) * 3;
    let m = round_sig(mant * 10f64.powi(e - e3), n);
    format!("{m} × 10{}", superscript(e3))
}

/// An integer in Unicode superscript digits: `⁻¹⁵`.
fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        let d = c.to_digit(10).unwrap_or(0) as usize;
        s.push(DIGITS[d]);
    }
    s
}

/// Formats a byte count for people in decimal units: `812 B`, `1.51 MB`, `24.1 GB`.
pub fn format_bytes(bytes: u64) -> String {
    let b = bytes as f64;
    let (v, unit) = if b < 1e3 {
        return format!("{bytes} B");
    } else if b < 1e6 {
        (b / 1e3, "kB")
    } else if b < 1e9 {
        (b / 1e6, "MB")
    } else if b < 1e12 {
        (b / 1e9, "GB")
    } else {
        (b / 1e12, "TB")
    };
    format!("{} {unit}", sig(v, 3))
}

/// Rounds to `n` significant digits and prints without trailing zeros.
pub fn sig(x: f64, n: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let r = round_sig(x, n);
    format!("{r}")
}

/// Rounds `x` to `n` significant decimal digits (used for report output; never for geometry).
/// Goes through the decimal text (`{:.(n−1)e}`), so it is exact at every magnitude, from
/// subnormals to 10³⁰⁸, and e.g. 0.8000000000000002 prints as 0.8.
pub fn round_sig(x: f64, n: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = (n.max(1) - 1) as usize;
    format!("{x:.digits$e}").parse().unwrap_or(x)
}

/// Writes a length (mm) as a unit string that [`parse_length`] turns back into the *same*
/// `f64`: a readable unit (`µm` below 1 mm, `nm` below 1 µm) when that round-trips exactly,
/// otherwise millimetres with the shortest exact decimal.
pub fn length_to_string(mm: f64) -> String {
    let a = mm.abs();
    let candidate = if a > 0.0 && a < 1e-3 {
        Some(format!("{} nm", mm * 1e6))
    } else if a > 0.0 && a < 1.0 {
        Some(format!("{} um", mm * 1e3))
    } else {
        None
    };
    if let Some(c) = candidate
        && parse_length("", &c).is_ok_and(|v| v.to_bits() == mm.to_bits())
    {
        return c;
    }
    format!("{mm} mm")
}

/// Writes an angle (degrees) as a unit string that parses back to the same `f64`.
pub fn angle_to_string(deg: f64) -> String {
    format!("{deg} deg")
}

/// `clap` value parsers that apply the same rules and messages as the design file, with the
/// flag name as the field. Use as `#[arg(long, value_parser = units::flag::positive_length("--height"))]`.
///
/// Note that clap wraps a parser's message in its own multi-line error; the soller
/// subcommands therefore take quantities as text and call the `parse_*` functions in `run`,
/// which keeps every error on one line. These parsers are for flags where clap's format is fine.
pub mod flag {
    use super::*;

    /// A strictly positive length, in millimetres.
    pub fn positive_length(flag: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
        move |s| parse_positive_length(flag, s).map_err(|e| e.to_string())
    }

    /// A signed nonzero length (bend radius), in millimetres.
    pub fn nonzero_length(flag: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
        move |s| parse_nonzero_length(flag, s).map_err(|e| e.to_string())
    }

    /// An angle, in degrees.
    pub fn angle_deg(flag: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
        move |s| parse_angle_deg(flag, s).map_err(|e| e.to_string())
    }

    /// A dimensionless number.
    pub fn number(flag: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
        move |s| parse_number(flag, s).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn bytes_in_decimal_units() {
        assert_eq!(format_bytes(812), "812 B");
        assert_eq!(format_bytes(1_514_484), "1.51 MB");
        assert_eq!(format_bytes(120_000_000_000), "120 GB");
        assert_eq!(format_bytes(20_000_000_000), "20 GB");
    }
    use super::*;

    #[test]
    fn lengths() {
        assert_eq!(parse_length("x", "6mm").unwrap(), 6.0);
        assert_eq!(parse_length("x", " 6 mm ").unwrap(), 6.0);
        assert_eq!(parse_length("x", "800um").unwrap(), 0.8);
        assert_eq!(parse_length("x", "800 µm").unwrap(), 0.8);
        assert_eq!(parse_length("x", "800 μm").unwrap(), 0.8);
        assert_eq!(parse_length("x", "0.3mm").unwrap(), 0.3);
        assert_eq!(parse_length("x", "550nm").unwrap(), 0.00055);
        assert_eq!(parse_length("x", "3cm").unwrap(), 30.0);
        assert_eq!(parse_length("x", "1 m").unwrap(), 1000.0);
        assert_eq!(parse_length("x", "1e-3 m").unwrap(), 1.0);
        assert_eq!(parse_length("x", "-150 mm").unwrap(), -150.0);
        assert_eq!(parse_length("x", ".5 mm").unwrap(), 0.5);
    }

    #[test]
    fn angles() {
        assert_eq!(parse_angle_deg("a", "15.19deg").unwrap(), 15.19);
        assert_eq!(parse_angle_deg("a", "15.19 °").unwrap(), 15.19);
        assert_eq!(parse_angle_deg("a", "15.19°").unwrap(), 15.19);
        let r = parse_angle_deg("a", "0.26 rad").unwrap();
        assert!((r - 14.896902673).abs() < 1e-8);
    }

    #[test]
    fn errors_name_field_and_value() {
        let e = parse_length("collimator.height", "6")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "collimator.height: \"6\" has no unit; write e.g. \"6 mm\""
        );
        let e = parse_length("--height", "6 qq").unwrap_err().to_string();
        assert!(
            e.contains("--height") && e.contains("qq") && e.contains("mm"),
            "{e}"
        );
        let e = parse_length("--height", "6 deg").unwrap_err().to_string();
        assert!(e.contains("deg") && e.contains("nm, um"), "{e}");
        for bad in ["NaN mm", "inf mm", "-inf mm", "1e999 mm", "nan"] {
            let e = parse_length("--h", bad).unwrap_err();
            assert!(matches!(e, UnitError::NotFinite { .. }), "{bad}: {e}");
        }
        let e = parse_positive_length("--h", "0 mm")
            .unwrap_err()
            .to_string();
        assert!(e.contains("positive"), "{e}");
        assert!(parse_positive_length("--h", "-1 mm").is_err());
        assert!(parse_nonzero_length("--r", "0 mm").is_err());
        assert_eq!(parse_nonzero_length("--r", "-2 mm").unwrap(), -2.0);
        assert!(parse_number("--l", "0.001 mm").is_err());
        assert_eq!(parse_number("--l", "0.001089").unwrap(), 0.001089);
        assert!(parse_length("x", "mm").is_err());
        assert!(parse_length("x", "").is_err());
    }

    #[test]
    fn numbers_in_engineering_notation() {
        assert_eq!(format_number(0.25), "0.25");
        assert_eq!(format_number(15.18928673718289), "15.1893");
        assert_eq!(format_number(32400.0), "32400");
        assert_eq!(format_number(0.00109170305677), "0.0010917");
        assert_eq!(format_number(1.3595e-15), "1.3595 × 10⁻¹⁵");
        assert_eq!(format_number(2.15316e-16), "215.316 × 10⁻¹⁸");
        assert_eq!(format_number(-2.5e9), "-2.5 × 10⁹");
        assert_eq!(format_number(999999.7), "1 × 10⁶");
        assert_eq!(format_number(0.0009999996), "0.001");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_sig(7_820_000.0, 3), "7.82 × 10⁶");
        assert_eq!(format_sig(282_000_000.0, 3), "282 × 10⁶");
        assert_eq!(format_sig(1.23456, 3), "1.23");
        assert_eq!(format_number(1e-302), "10 × 10⁻³⁰³");
        assert_eq!(format_number(2.2250738585072014e-308), "22.2507 × 10⁻³⁰⁹");
        assert_eq!(format_number(f64::MAX), "179.769 × 10³⁰⁶");
        assert_eq!(format_length(1e-308), "10 × 10⁻³⁰³ nm");
        // Lengths: the unit follows the magnitude, tiny and huge ones stay short.
        assert_eq!(format_length(0.002), "2 µm");
        assert_eq!(format_length(0.30000001192092896), "300 µm");
        assert_eq!(format_length(1e-12), "1 × 10⁻⁶ nm");
        assert_eq!(format_length(1e308), "100 × 10³⁰³ m");
        assert_eq!(format_lengths(&[-0.2, -0.2, 0.0]), "(-200, -200, 0) µm");
        assert_eq!(
            format_lengths(&[1.0000000474974513, 2.0, 0.3000000142492354]),
            "(1, 2, 0.3) mm"
        );
        assert_eq!(
            format_size(&[2.0000000949949026, 2.0, 0.3000000142492354]),
            "2 × 2 × 0.3 mm"
        );
        assert_eq!(format_area(1.2392), "1.2392 mm²");
        assert_eq!(format_area(4e-6), "4 µm²");
        assert_eq!(format_volume(0.184320), "0.18432 mm³");
        assert_eq!(format_volume(0.000957), "957000 µm³");
        assert_eq!(format_volume(3e-12), "0.003 µm³");
        assert_eq!(format_volume(3e-15), "3000 nm³");
    }

    #[test]
    fn round_trip_strings() {
        for v in [
            6.0,
            0.8,
            0.0075,
            0.041,
            0.00045,
            1.6 - 0.8,
            1.0 / 3.0,
            150.0,
            -150.0,
        ] {
            let s = length_to_string(v);
            assert_eq!(parse_length("x", &s).unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert_eq!(length_to_string(0.0075), "7.5 um");
        assert_eq!(format_length(0.8000000000000002), "800 µm");
        assert_eq!(format_length(0.00055), "550 nm");
    }
}
