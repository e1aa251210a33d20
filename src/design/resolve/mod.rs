//! Resolution: from the file types to the model. Every quantity is parsed with its field path
//! for messages; the collimator is completed from any three of alpha/height/pitch/wall with
//! [`crate::solve`]; every rule of `docs/design-format.md` is checked here, once. Errors are
//! one line naming the field path (`collimator.wall`), the value as written and the limit.
//!
//! # Files
//!
//! * this file: [`resolve`] (the whole design: collimator, optics, mesh, process, LC) and
//!   [`resolve_process`];
//! * `collimator`: the collimator section's quantities before solving, the name rule and the
//!   length ranges;
//! * `lc`: the `lc` section with its defaults and the attenuation and colour strings;
//! * `radiation`: the `radiation` section (source, septal material, camera).

mod collimator;
mod lc;
pub mod radiation;
use crate::fab::{Overrides, Preset, ProcessChoice};
use crate::model::{
    Collimator, MAX_DISTANCE, MAX_PLATE_LENGTH, MAX_WAVELENGTH, MIN_FEATURE_FRACTION, MIN_LENGTH,
    MeshSettings, OpticsSettings, Outline, WallIndex, default_border,
};
use crate::optics;
use crate::solve::{self, Labels, Problem};
use crate::units::{self, format_length};

use super::file::{DesignFile, ProcessFile};
use super::text::{LengthText, RatioText};
use super::{Design, DesignError};

pub(crate) use collimator::out_of_range;
pub use collimator::{CollimatorInputs, check_name, collimator_inputs};
use collimator::{opt, plate_length, ranged, solve_err};
pub use lc::{parse_attenuation, resolve_lc};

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

    let collimator = Collimator {
        height: sol.height,
        pitch: sol.pitch,
        wall: sol.wall,
        alpha_deg: sol.alpha_deg,
        lattice: inp.lattice,
        outline,
        border,
        bend_radius: inp.bend_radius,
    };
    let radiation = f
        .radiation
        .as_ref()
        .map(|r| radiation::resolve_radiation(r, &collimator))
        .transpose()?;
    Ok(Design {
        name: f.name.clone(),
        collimator,
        radiation,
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
