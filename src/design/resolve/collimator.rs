//! The collimator section before solving: every quantity parsed with its unit and sign rule
//! ([`collimator_inputs`]), the design-name rule, the documented length ranges, and the
//! mapping of solver errors to the design's field names.

use crate::model::{
    InputError, Lattice, MAX_BEND_RADIUS, MAX_PLATE_LENGTH, MIN_LENGTH, Outline, check_length_range,
};
use crate::optics;
use crate::solve::SolveError;
use crate::units::{self, format_length};

use crate::design::DesignError;
use crate::design::file::{CollimatorFile, LatticeFile, OutlineFile};
use crate::design::text::LengthText;

/// An input error for `field`.
pub(crate) fn out_of_range(
    field: &str,
    value: impl Into<String>,
    limit: impl Into<String>,
) -> DesignError {
    DesignError::Input(InputError::new(field, value, limit))
}

/// A length of a design file in its documented range, `[1 nm, max]`.
pub(super) fn ranged(field: &str, text: &str, mm: f64, max: f64) -> Result<f64, DesignError> {
    Ok(check_length_range(field, text, mm, MIN_LENGTH, max)?)
}

/// A parsed plate length (`units::parse_positive_length`) in `[1 nm, 10 m]`.
pub(super) fn plate_length(field: &str, text: &str) -> Result<f64, DesignError> {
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

pub(super) fn opt<T>(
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

pub(super) fn text(t: &Option<LengthText>) -> String {
    t.as_ref().map_or(String::new(), |t| t.0.trim().to_string())
}

/// Maps a solve error to the design's vocabulary: Eq. 1 domain errors are about
/// `collimator.bend_radius`.
pub(super) fn solve_err(e: SolveError, bend_text: &str) -> DesignError {
    match e {
        SolveError::Optics(
            oe @ (optics::OpticsError::BadBend { .. }
            | optics::OpticsError::HoleTooWideForBend { .. }),
        ) => out_of_range("collimator.bend_radius", bend_text, oe.to_string()),
        other => DesignError::Solve(other),
    }
}
