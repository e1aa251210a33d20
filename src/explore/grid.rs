//! What to explore: the dimensions that can be varied, the `--vary` ranges and the checks of
//! a [`Spec`] against itself.
//!
//! # Design
//!
//! Values are held in internal units (mm, degrees); a range's first and last values are its
//! start and stop exactly, the others evenly or geometrically spaced. Every error names
//! `--vary` (or `--solve`), so the command line can point at the flag.

use serde::Serialize;

use crate::fab::ProcessChoice;
use crate::model::{Collimator, InputError, OpticsSettings};
use crate::units;

/// The flag every range error names.
pub const VARY_FLAG: &str = "--vary";

/// Largest number of grid points explored at once.
pub const MAX_POINTS: usize = 1_000_000;

/// A dimension that can be varied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Dim {
    /// Collimation angle α, degrees.
    Alpha,
    /// Plate height H, mm.
    Height,
    /// Pitch w, mm.
    Pitch,
    /// Wall g, mm.
    Wall,
    /// Signed bend radius r, mm.
    BendRadius,
    /// Wavelength of the diffraction check, mm.
    Wavelength,
}

/// The names accepted by `--vary`.
pub const DIM_NAMES: &str = "alpha, height, pitch, wall, bend_radius, wavelength";

impl Dim {
    /// The name used on the command line.
    pub fn key(self) -> &'static str {
        match self {
            Dim::Alpha => "alpha",
            Dim::Height => "height",
            Dim::Pitch => "pitch",
            Dim::Wall => "wall",
            Dim::BendRadius => "bend_radius",
            Dim::Wavelength => "wavelength",
        }
    }

    /// Parses a dimension name.
    pub fn parse(field: &str, value: &str, name: &str) -> Result<Dim, InputError> {
        Ok(match name.trim() {
            "alpha" => Dim::Alpha,
            "height" => Dim::Height,
            "pitch" => Dim::Pitch,
            "wall" => Dim::Wall,
            "bend_radius" | "bend-radius" => Dim::BendRadius,
            "wavelength" => Dim::Wavelength,
            _ => {
                return Err(InputError::new(
                    field,
                    value,
                    format!(
                        "unknown dimension \"{}\"; expected one of {DIM_NAMES}",
                        name.trim()
                    ),
                ));
            }
        })
    }

    /// The unit of the values of this dimension in the outputs.
    pub fn unit(self) -> &'static str {
        match self {
            Dim::Alpha => "deg",
            Dim::Wavelength => "nm",
            _ => "mm",
        }
    }

    /// The column that carries this dimension in the rows (`pitch_mm`, `alpha_deg`, …).
    pub fn column(self) -> &'static str {
        match self {
            Dim::Alpha => "alpha_deg",
            Dim::Height => "height_mm",
            Dim::Pitch => "pitch_mm",
            Dim::Wall => "wall_mm",
            Dim::BendRadius => "bend_radius_mm",
            Dim::Wavelength => "wavelength_nm",
        }
    }
}

/// One varied dimension: `count` values from `start` to `stop` (both included), evenly or
/// logarithmically spaced. Values are in internal units (mm, degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Range {
    /// The dimension.
    pub dim: Dim,
    /// First value (mm or degrees).
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values, ≥ 2.
    pub count: usize,
    /// Logarithmic spacing.
    pub log: bool,
}

impl Range {
    /// The grid values, in internal units. The first and last are `start` and `stop` exactly.
    pub fn values(&self) -> Vec<f64> {
        let n = self.count;
        (0..n)
            .map(|i| {
                if i == 0 {
                    return self.start;
                }
                if i + 1 == n {
                    return self.stop;
                }
                let t = i as f64 / (n - 1) as f64;
                if self.log {
                    let (a, b) = (self.start.abs().ln(), self.stop.abs().ln());
                    self.start.signum() * (a + t * (b - a)).exp()
                } else {
                    self.start + t * (self.stop - self.start)
                }
            })
            .collect()
    }
}

/// Parses one `--vary` value: `NAME=START:STOP:COUNT[:log]`, e.g. `pitch=1 mm:3 mm:11` or
/// `pitch=10 um:1 mm:21:log`. Every error names `--vary`.
pub fn parse_range(s: &str) -> Result<Range, InputError> {
    let bad = |limit: String| InputError::new(VARY_FLAG, s, limit);
    let Some((name, rest)) = s.split_once('=') else {
        return Err(bad(
            "expected NAME=START:STOP:COUNT[:log], e.g. \"pitch=1 mm:3 mm:11\"".into(),
        ));
    };
    let dim = Dim::parse(VARY_FLAG, s, name)?;
    let parts: Vec<&str> = rest.split(':').map(str::trim).collect();
    let log = match parts.len() {
        3 => false,
        4 if parts[3].eq_ignore_ascii_case("log") => true,
        4 => {
            return Err(bad(format!(
                "the fourth part must be \"log\", not \"{}\"",
                parts[3]
            )));
        }
        _ => {
            return Err(bad(
                "expected NAME=START:STOP:COUNT[:log] (three or four parts after '=')".into(),
            ));
        }
    };
    let value = |t: &str| -> Result<f64, InputError> {
        let v = match dim {
            Dim::Alpha => units::parse_collimation_angle_deg(VARY_FLAG, t),
            Dim::BendRadius => units::parse_nonzero_length(VARY_FLAG, t),
            _ => units::parse_positive_length(VARY_FLAG, t),
        };
        v.map_err(|e| bad(format!("{}: {e}", dim.key())))
    };
    let start = value(parts[0])?;
    let stop = value(parts[1])?;
    let count: usize = parts[2]
        .parse()
        .map_err(|_| bad(format!("count \"{}\" is not a whole number", parts[2])))?;
    if count < 2 {
        return Err(bad(format!("count = {count}: must be at least 2")));
    }
    if count > MAX_POINTS {
        return Err(bad(format!(
            "count = {count}: must be at most {MAX_POINTS}"
        )));
    }
    if start == stop {
        return Err(bad("start and stop must differ".into()));
    }
    if log && start.signum() != stop.signum() {
        return Err(bad(
            "log spacing needs start and stop of the same sign".into()
        ));
    }
    Ok(Range {
        dim,
        start,
        stop,
        count,
        log,
    })
}

/// What to explore.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The design's collimator (every dimension resolved).
    pub collimator: Collimator,
    /// Its optics settings (distances: the blur columns; wavelengths: the diffraction check).
    pub optics: OpticsSettings,
    /// The design's process, if it names one.
    pub process: Option<ProcessChoice>,
    /// The design's two-photon job settings (the write-time check).
    pub two_photon: crate::model::TwoPhotonSettings,
    /// The mesh chord tolerance (circle outlines are placed on the same polygon as `build`).
    pub chord_tolerance: f64,
    /// The dimension solved from α at every point, if any (height, pitch or wall).
    pub solved: Option<Dim>,
    /// One to three ranges.
    pub vary: Vec<Range>,
}

/// Checks the ranges against each other and the solved dimension (every error names
/// `--vary`, or `--solve`).
pub fn check_spec(spec: &Spec) -> Result<(), InputError> {
    if spec.vary.is_empty() || spec.vary.len() > 3 {
        return Err(InputError::new(
            VARY_FLAG,
            format!("{} ranges", spec.vary.len()),
            "give one to three --vary ranges",
        ));
    }
    for (i, r) in spec.vary.iter().enumerate() {
        if spec.vary[..i].iter().any(|q| q.dim == r.dim) {
            return Err(InputError::new(
                VARY_FLAG,
                r.dim.key(),
                "a dimension may be varied only once",
            ));
        }
        if Some(r.dim) == spec.solved {
            return Err(InputError::new(
                VARY_FLAG,
                r.dim.key(),
                format!(
                    "the design solves {} from alpha; vary alpha instead, or give {} in the design",
                    r.dim.key(),
                    r.dim.key()
                ),
            ));
        }
    }
    if let Some(s) = spec.solved
        && !matches!(s, Dim::Height | Dim::Pitch | Dim::Wall)
    {
        return Err(InputError::new(
            "--solve",
            s.key(),
            "the solved dimension must be height, pitch or wall",
        ));
    }
    if spec.vary.iter().any(|r| r.dim == Dim::Alpha) && spec.solved.is_none() {
        return Err(InputError::new(
            VARY_FLAG,
            "alpha",
            "varying alpha needs a solved dimension: leave height, pitch or wall out of the design, or pass --solve height|pitch|wall",
        ));
    }
    let n: usize = spec.vary.iter().map(|r| r.count).product();
    if n > MAX_POINTS {
        return Err(InputError::new(
            VARY_FLAG,
            format!("{n} points"),
            format!("the grid must have at most {MAX_POINTS} points"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_space() {
        let r = parse_range("pitch=1 mm:3 mm:11").unwrap();
        assert_eq!(r.dim, Dim::Pitch);
        let v = r.values();
        assert_eq!(v.len(), 11);
        assert_eq!(v[0], 1.0);
        assert_eq!(v[10], 3.0);
        assert!((v[5] - 2.0).abs() < 1e-12);
        let r = parse_range("pitch=10 um:1 mm:3:log").unwrap();
        let v = r.values();
        assert!((v[1] - 0.1).abs() < 1e-12, "{v:?}");
        for bad in [
            "pitch=1 mm:3 mm",
            "pitch=1 mm:3 mm:1",
            "pitch=1:3:5",
            "pitch 1 mm:3 mm:5",
            "colour=1 mm:3 mm:5",
            "pitch=1 mm:3 mm:5:lin",
            "bend_radius=-1 m:1 m:5:log",
            "pitch=1 mm:1 mm:5",
        ] {
            let e = parse_range(bad).unwrap_err();
            assert_eq!(e.field, "--vary", "{bad}");
        }
    }
}
