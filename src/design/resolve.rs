//! Resolution: from the file types to the model. Every quantity is parsed with its field path
//! for messages; the collimator is completed from any three of alpha/height/pitch/wall with
//! [`crate::solve`]; every rule of `docs/design-format.md` is checked here, once. Errors are
//! one line naming the field path (`collimator.wall`), the value as written and the limit.

use crate::fab::{Overrides, Preset, ProcessChoice};
use crate::lc::design::{
    DEFAULT_APERTURES_PER_EDGE, DEFAULT_ATTENUATION, DEFAULT_BRIDGE_WIDTH, DEFAULT_CHAMBER_DEPTH,
    DEFAULT_FIBRE_DIAMETER, DEFAULT_FIBRES_PER_APERTURE, DEFAULT_NECK_WIDTH,
    DEFAULT_SAMPLES_PER_FIBRE, DEFAULT_SENSING_SIDE, DEFAULT_THICKNESS, MAX_MEASUREMENTS,
    default_layers,
};
use crate::lc::{Lc, LcLayer};
use crate::model::{
    Collimator, InputError, Lattice, MAX_BEND_RADIUS, MAX_DISTANCE, MAX_PLATE_LENGTH,
    MAX_WAVELENGTH, MIN_FEATURE_FRACTION, MIN_LENGTH, MeshSettings, OpticsSettings, Outline,
    WallIndex, check_length_range, default_border,
};
use crate::optics;
use crate::solve::{self, Labels, Problem, SolveError};
use crate::units::{self, format_length};

use super::file::{CollimatorFile, DesignFile, LatticeFile, LcFile, OutlineFile, ProcessFile};
use super::text::{ATTENUATION_UNITS, LengthText, RatioText};
use super::{Design, DesignError};

/// An input error for `field`.
pub(crate) fn out_of_range(
    field: &str,
    value: impl Into<String>,
    limit: impl Into<String>,
) -> DesignError {
    DesignError::Input(InputError::new(field, value, limit))
}

/// A length of a design file in its documented range, `[1 nm, max]`.
fn ranged(field: &str, text: &str, mm: f64, max: f64) -> Result<f64, DesignError> {
    Ok(check_length_range(field, text, mm, MIN_LENGTH, max)?)
}

/// A parsed plate length (`units::parse_positive_length`) in `[1 nm, 10 m]`.
fn plate_length(field: &str, text: &str) -> Result<f64, DesignError> {
    let v = units::parse_positive_length(field, text)?;
    ranged(field, text, v, MAX_PLATE_LENGTH)
}

/// Checks a design name: letters, digits, '-', '_', '.'; not empty, not starting with '.',
/// no "..", at most 100 characters.
pub fn check_name(name: &str) -> Result<(), DesignError> {
    let bad = |why: &str| Err(out_of_range("name", format!("\"{name}\""), why));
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
pub fn collimator_inputs(c: &CollimatorFile) -> Result<CollimatorInputs, DesignError> {
    let p = "collimator";
    let alpha_deg = opt(&c.alpha, |t| {
        units::parse_collimation_angle_deg(&format!("{p}.alpha"), &t.0)
    })?;
    let len = |name: &str, t: &Option<LengthText>| {
        t.as_ref()
            .map(|t| plate_length(&format!("{p}.{name}"), &t.0))
            .transpose()
    };
    let height = len("height", &c.height)?;
    let pitch = len("pitch", &c.pitch)?;
    let wall = len("wall", &c.wall)?;
    let bend_radius = opt(&c.bend_radius, |t| {
        units::parse_nonzero_length(&format!("{p}.bend_radius"), &t.0)
    })?;
    if let (Some(r), Some(t)) = (bend_radius, &c.bend_radius)
        && r.abs() > MAX_BEND_RADIUS
    {
        return Err(out_of_range(
            "collimator.bend_radius",
            t.0.trim(),
            format!(
                "|r| must be at most {MAX_BEND_RADIUS:e} mm (the sag over a 10 m plate would be below 13 nm: omit bend_radius for a flat plate)"
            ),
        ));
    }
    let outline = match &c.outline {
        OutlineFile::Rectangle { width, depth } => Outline::Rectangle {
            width: plate_length("collimator.outline.rectangle.width", &width.0)?,
            depth: plate_length("collimator.outline.rectangle.depth", &depth.0)?,
        },
        OutlineFile::Circle { diameter } => Outline::Circle {
            diameter: plate_length("collimator.outline.circle.diameter", &diameter.0)?,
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
            text(&c.wall),
            format!("must be less than collimator.pitch = {}", format_length(w)),
        ));
    }
    if let (Some(w), Some(g)) = (pitch, wall)
        && w - g < MIN_LENGTH
    {
        return Err(out_of_range(
            "collimator.wall",
            text(&c.wall),
            format!(
                "must be at most collimator.pitch − 1 nm = {} (the hole w − g is at least 1 nm)",
                format_length(w - MIN_LENGTH)
            ),
        ));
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
fn solve_err(e: SolveError, bend_text: &str) -> DesignError {
    match e {
        SolveError::Optics(
            oe @ (optics::OpticsError::BadBend { .. }
            | optics::OpticsError::HoleTooWideForBend { .. }),
        ) => out_of_range("collimator.bend_radius", bend_text, oe.to_string()),
        other => DesignError::Solve(other),
    }
}

/// Validates a design file and resolves every dimension.
pub fn resolve(f: &DesignFile) -> Result<Design, DesignError> {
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
        )));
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
    // The solved dimension obeys the same ranges as a given one.
    for (name, v, given) in [
        ("height", sol.height, inp.height.is_some()),
        ("pitch", sol.pitch, inp.pitch.is_some()),
        ("wall", sol.wall, inp.wall.is_some()),
    ] {
        if !given {
            let field = format!("collimator.{name}");
            ranged(
                &field,
                &format!("{} (solved)", format_length(v)),
                v,
                MAX_PLATE_LENGTH,
            )?;
        }
    }
    if sol.pitch - sol.wall < MIN_LENGTH {
        return Err(out_of_range(
            "collimator.pitch − collimator.wall",
            format_length(sol.pitch - sol.wall),
            "the hole must be at least 1 nm wide",
        ));
    }
    let outline = inp
        .outline
        .ok_or_else(|| DesignError::Incomplete("outline is required".to_string()))?;

    // Border.
    let smaller = outline.smaller_dimension();
    let border = match &c.border {
        Some(t) => {
            let b = plate_length("collimator.border", &t.0)?;
            if b >= smaller / 2.0 {
                return Err(out_of_range(
                    "collimator.border",
                    t.0.trim(),
                    format!(
                        "must be less than half the outline's smaller dimension ({})",
                        format_length(smaller / 2.0)
                    ),
                ));
            }
            b
        }
        None => default_border(&outline),
    };

    // Features the files' f32 coordinates can hold at the plate's extent.
    let extent = match outline {
        Outline::Rectangle { width, depth } => width.max(depth),
        Outline::Circle { diameter } => diameter,
    };
    let min_feature = MIN_FEATURE_FRACTION * extent;
    let given = |t: &Option<LengthText>, v: f64| {
        t.as_ref().map_or_else(
            || format!("{} (solved)", format_length(v)),
            |t| t.0.trim().to_string(),
        )
    };
    for (field, value, v) in [
        ("collimator.wall", given(&c.wall, sol.wall), sol.wall),
        (
            "collimator.pitch − collimator.wall",
            format_length(sol.pitch - sol.wall),
            sol.pitch - sol.wall,
        ),
        ("collimator.border", format_length(border), border),
        (
            "collimator.height",
            given(&c.height, sol.height),
            sol.height,
        ),
    ] {
        if field == "collimator.height" && inp.bend_radius.is_none() {
            continue;
        }
        if v < min_feature {
            return Err(out_of_range(
                field,
                value,
                format!(
                    "must be at least 10⁻⁶ of the outline's larger dimension {}, i.e. {} (STL, GLB and 3MF hold f32 coordinates, 7 significant digits: a smaller feature collapses in the file)",
                    format_length(extent),
                    format_length(min_feature)
                ),
            ));
        }
    }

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
            ));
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
                ));
            }
            optics_settings.wavelengths = ws
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    let field = format!("optics.wavelengths[{i}]");
                    let v = units::parse_positive_length(&field, &t.0)?;
                    ranged(&field, &t.0, v, MAX_WAVELENGTH)
                })
                .collect::<Result<_, _>>()?;
        }
        if let Some(ds) = &o.distances {
            if ds.is_empty() {
                return Err(out_of_range(
                    "optics.distances",
                    "[]",
                    "must list at least one distance (or omit the key for the defaults)",
                ));
            }
            optics_settings.distances = ds
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    let field = format!("optics.distances[{i}]");
                    let v = units::parse_positive_length(&field, &t.0)?;
                    ranged(&field, &t.0, v, MAX_DISTANCE)
                })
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
            ));
        }
    }

    if let Some(t) = f.optics.as_ref().and_then(|o| o.wall_index.as_ref()) {
        optics_settings.wall_index = WallIndex::parse("optics.wall_index", t)?;
    }
    if let Some(t) = f.optics.as_ref().and_then(|o| o.resolution_target.as_ref()) {
        optics_settings.resolution_target = Some(plate_length("optics.resolution_target", &t.0)?);
    }
    let process = f.process.as_ref().map(resolve_process).transpose()?;

    let mut mesh = MeshSettings::default();
    if let Some(t) = f.mesh.as_ref().and_then(|m| m.chord_tolerance.as_ref()) {
        mesh.chord_tolerance = plate_length("mesh.chord_tolerance", &t.0)?;
    }
    mesh.bend_tolerance = MeshSettings::for_wall(sol.wall).bend_tolerance;
    if let Some(t) = f.mesh.as_ref().and_then(|m| m.bend_tolerance.as_ref()) {
        mesh.bend_tolerance = plate_length("mesh.bend_tolerance", &t.0)?;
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
        lc: f.lc.as_ref().map(resolve_lc).transpose()?,
        litho: f
            .litho
            .as_ref()
            .map(super::litho::resolve_litho)
            .transpose()?,
        two_photon: f
            .process
            .as_ref()
            .and_then(|p| p.two_photon.as_ref())
            .map(super::litho::resolve_two_photon)
            .transpose()?,
    })
}

/// Resolves a `process` section: the preset name and every override.
pub fn resolve_process(p: &ProcessFile) -> Result<ProcessChoice, DesignError> {
    let preset = Preset::parse("process.preset", &p.preset)?;
    let len = |name: &str, t: &Option<LengthText>| -> Result<Option<f64>, DesignError> {
        Ok(opt(t, |t| {
            units::parse_positive_length(&format!("process.{name}"), &t.0)
        })?)
    };
    let ratio = |name: &str, t: &Option<RatioText>| -> Result<Option<f64>, DesignError> {
        let Some(t) = t else { return Ok(None) };
        let field = format!("process.{name}");
        let v = units::parse_number(&field, &t.0)?;
        if v.is_nan() || v <= 0.0 {
            return Err(out_of_range(
                &field,
                t.0.trim(),
                "must be a positive ratio (> 0)",
            ));
        }
        Ok(Some(v))
    };
    Ok(ProcessChoice {
        preset,
        overrides: Overrides {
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
        let again = resolve_lc(&super::super::resolved::lc_file(&lc)).unwrap();
        assert_eq!(again, lc);
    }
}
