//! `soller wave`: the scalar wave model of one hole ([`crate::wave`]): angular transmission
//! T(θ) against the geometric T_geo(θ), the acceptance FWHM, the Fresnel number and the regime,
//! as a table or one JSON object.
//!
//! Quantities are parsed here (units required), so every error is one line naming the flag.

use serde::Serialize;

use crate::units;
use crate::wave::{self, Hole, Regime, WallIndex, WaveError};

/// Arguments of `soller wave`.
#[derive(Debug, clap::Args)]
pub struct WaveArgs {
    /// Hole width a, with unit (e.g. "1um").
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub hole: String,
    /// Hole length = plate height H, with unit (e.g. "7.5um").
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub height: String,
    /// Vacuum wavelength λ, with unit [default: 550nm].
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub wavelength: Option<String>,
    /// Complex refractive index of the walls, n+κi [default: 1.5+0.05i, black resin].
    #[arg(long, value_name = "N+Ki", allow_hyphen_values = true)]
    pub wall_index: Option<String>,
    /// Incidence angles in degrees: start:stop:step, or a comma-separated list
    /// [default: 0:20:2].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub angles: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The report `soller wave` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveReport {
    /// Hole width a, µm.
    pub hole_um: f64,
    /// Hole length H, µm.
    pub height_um: f64,
    /// λ, nm.
    pub wavelength_nm: f64,
    /// Wall index n + iκ.
    pub wall_index: WallIndex,
    /// Incidence angles, degrees.
    pub angles_deg: Vec<f64>,
    /// T(θ) from the simulation.
    pub transmission: Vec<f64>,
    /// T_geo(θ) = max(0, 1 − H·tanθ/a).
    pub transmission_geometric: Vec<f64>,
    /// T at normal incidence.
    pub transmission_normal: f64,
    /// FWHM of the simulated T(θ), degrees (null: T stays above half up to 89°).
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    pub acceptance_fwhm_geometric_deg: f64,
    /// N_F = a²/(λH).
    pub fresnel_number: f64,
    /// Accuracy caveats of the model for these walls ([`wave::caveats`]).
    pub caveats: Vec<String>,
    /// λ/a, degrees.
    pub diffraction_half_angle_deg: f64,
    /// Regime by Fresnel number.
    pub regime: Regime,
    /// The simulation grid.
    pub grid: GridReport,
    /// Units of the unsuffixed keys.
    pub units: Units,
}

/// The grid as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridReport {
    /// Transverse points.
    pub points: usize,
    /// Cell width, µm.
    pub dx_um: f64,
    /// Steps along the hole.
    pub steps: usize,
    /// Step, µm.
    pub dz_um: f64,
}

/// Units of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Units {
    /// "deg".
    pub angle: &'static str,
    /// "1" (fractions of the incident power).
    pub transmission: &'static str,
}

fn flag_of(field: &str) -> String {
    match field {
        "hole" => "--hole",
        "height" => "--height",
        "wavelength" => "--wavelength",
        "wall_index" => "--wall-index",
        "angle" => "--angles",
        other => other,
    }
    .to_string()
}

/// Parses `start:stop:step` or `a,b,c` (degrees, each |θ| < 90°).
pub fn parse_angles(flag: &str, s: &str) -> Result<Vec<f64>, WaveError> {
    let bad = |limit: &str| WaveError::Input {
        field: flag.into(),
        value: s.trim().to_string(),
        limit: limit.into(),
    };
    let num = |t: &str| -> Result<f64, WaveError> {
        let t = t.trim();
        let t = t
            .strip_suffix("deg")
            .or_else(|| t.strip_suffix('°'))
            .unwrap_or(t)
            .trim();
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(bad(
                "expected degrees as start:stop:step (e.g. 0:20:2) or a list (e.g. 0,5,10)",
            )),
        }
    };
    let v: Vec<f64> = if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected start:stop:step in degrees, e.g. 0:20:2"));
        }
        let (a, b, st) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
        if st <= 0.0 || b < a {
            return Err(bad("the step must be > 0 and stop ≥ start"));
        }
        let n = ((b - a) / st + 1e-9).floor() as usize;
        if n > 10_000 {
            return Err(bad("at most 10000 angles"));
        }
        (0..=n).map(|i| a + i as f64 * st).collect()
    } else {
        s.split(',').map(num).collect::<Result<_, _>>()?
    };
    if v.is_empty() {
        return Err(bad("no angle given"));
    }
    for &a in &v {
        if a.abs() >= 90.0 {
            return Err(bad("every angle must satisfy |θ| < 90°"));
        }
    }
    Ok(v)
}

/// Builds the report.
pub fn report_for_args(args: &WaveArgs) -> Result<WaveReport, crate::Error> {
    let a = units::parse_positive_length("--hole", &args.hole)?;
    let h = units::parse_positive_length("--height", &args.height)?;
    let l = match &args.wavelength {
        Some(s) => units::parse_positive_length("--wavelength", s)?,
        None => 550e-6,
    };
    let wall = match &args.wall_index {
        Some(s) => WallIndex::parse("--wall-index", s)?,
        None => WallIndex::BLACK_RESIN,
    };
    let angles = parse_angles("--angles", args.angles.as_deref().unwrap_or("0:20:2"))?;
    let run = || -> Result<WaveReport, WaveError> {
        let hole = Hole::new(a, h, l, wall)?;
        let grid = wave::Grid::auto(&hole)?;
        let rad: Vec<f64> = angles.iter().map(|d| d.to_radians()).collect();
        let t = wave::transmission_curve_on(&hole, &grid, &rad)?;
        let acc = wave::acceptance_on(&hole, &grid)?;
        let nf = hole.fresnel_number();
        Ok(WaveReport {
            hole_um: units::round_sig(a * 1e3, 12),
            height_um: units::round_sig(h * 1e3, 12),
            wavelength_nm: units::round_sig(l * 1e6, 12),
            wall_index: wall,
            transmission_geometric: rad
                .iter()
                .map(|&r| units::round_sig(wave::transmission_geometric(a, h, r), 6))
                .collect(),
            angles_deg: angles.clone(),
            transmission: t.iter().map(|&x| units::round_sig(x, 6)).collect(),
            transmission_normal: units::round_sig(acc.transmission_normal, 6),
            acceptance_fwhm_deg: acc.fwhm_deg.map(|x| units::round_sig(x, 6)),
            acceptance_fwhm_geometric_deg: units::round_sig(acc.fwhm_geometric_deg, 6),
            fresnel_number: units::round_sig(nf, 6),
            caveats: wave::caveats(wall),
            diffraction_half_angle_deg: units::round_sig(
                wave::diffraction_half_angle_rad(a, l).to_degrees(),
                6,
            ),
            regime: wave::regime(nf),
            grid: GridReport {
                points: grid.points,
                dx_um: units::round_sig(grid.dx * 1e3, 6),
                steps: grid.steps,
                dz_um: units::round_sig(grid.dz * 1e3, 6),
            },
            units: Units {
                angle: "deg",
                transmission: "1",
            },
        })
    };
    run().map_err(|e| e.with_field(flag_of).into())
}

/// The readable table.
pub fn render_table(r: &WaveReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "one slit-like hole a = {} µm, H = {} µm, λ = {} nm, walls n + iκ = {}",
        r.hole_um, r.height_um, r.wavelength_nm, r.wall_index
    );
    let _ = writeln!(
        s,
        "Fresnel number a²/(λH) = {}; diffraction half-angle λ/a = {}°; regime: {}",
        r.fresnel_number,
        r.diffraction_half_angle_deg,
        r.regime.as_str()
    );
    let fwhm = r
        .acceptance_fwhm_deg
        .map_or("> 178 (T stays above half to 89°)".to_string(), |f| {
            format!("{f}")
        });
    let _ = writeln!(
        s,
        "acceptance FWHM: wave {fwhm}°, geometric 2·atan(a/(2H)) = {}°; T(0) = {}",
        r.acceptance_fwhm_geometric_deg, r.transmission_normal
    );
    let _ = writeln!(
        s,
        "grid: {} points, dx = {} µm; {} steps, dz = {} µm (split-step angular spectrum)",
        r.grid.points, r.grid.dx_um, r.grid.steps, r.grid.dz_um
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>10}  {:>12}  {:>12}",
        "θ (deg)", "T wave", "T geometric"
    );
    for ((a, t), g) in r
        .angles_deg
        .iter()
        .zip(&r.transmission)
        .zip(&r.transmission_geometric)
    {
        let _ = writeln!(s, "{a:>10}  {t:>12.6}  {g:>12.6}");
    }
    let _ = writeln!(s);
    for c in &r.caveats {
        let _ = writeln!(s, "caveat: {c}");
    }
    s
}

/// Runs `soller wave`.
pub fn run(args: &WaveArgs) -> Result<u8, crate::Error> {
    let r = report_for_args(args)?;
    super::optics::print_report(&r, || render_table(&r), args.json)?;
    Ok(0)
}
