//! `soller wave`: the scalar wave model of one hole ([`crate::wave`]): angular transmission
//! T(θ) against the geometric T_geo(θ), the acceptance FWHM, the Fresnel number and the regime,
//! as a table or one JSON object.
//!
//! Quantities are parsed here (units required), so every error is one line naming the flag.

use serde::Serialize;

use crate::model::Lattice;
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
    /// Lattice pitch Λ (centre-to-centre), with unit; needed by the RCWA methods.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub pitch: Option<String>,
    /// Lattice of the holes for `rcwa`: `square` (square holes of side a) or `hexagonal`
    /// (hexagons a across flats, flats facing the neighbours, tilt towards a neighbour)
    /// [default: square].
    #[arg(long, value_name = "LATTICE")]
    pub lattice: Option<String>,
    /// Solver: `rcwa` (2-D lattice of holes, square or --lattice hexagonal, needs --pitch), `rcwa-1d`
    /// (lamellar slit lattice, needs --pitch), `bpm` (scalar single hole) or `auto` (with a
    /// pitch: rcwa when Λ/λ ≤ 8, else rcwa-1d; without: bpm) [default: auto].
    #[arg(long, value_name = "METHOD")]
    pub method: Option<String>,
    /// Fourier orders (odd, ≥ 3) for RCWA, per axis for `rcwa` (square: N = orders²;
    /// hexagonal: the N orders inside the circle through the (orders − 1)/2-th order along each
    /// reciprocal axis); the estimate is refined at about 1.5 N [default rcwa-1d:
    /// 2·(⌈2Λ/λ⌉ + 10) + 1; rcwa: 2·(⌈Λ/λ⌉ + 3) + 1, hexagonal 2·(⌈√3/2·Λ/λ⌉ + 3) + 1].
    #[arg(long, value_name = "N")]
    pub orders: Option<usize>,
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
    /// The solver used: `rcwa`, `rcwa-1d` or `bpm`.
    pub method: &'static str,
    /// Why this solver (`auto` states its choice) and what it models.
    pub method_note: String,
    /// Lattice pitch Λ, µm (null: none given).
    pub pitch_um: Option<f64>,
    /// Open fraction of the lattice: (a/Λ)² for rcwa, a/Λ for rcwa-1d and bpm (a slit per
    /// period); null without a pitch.
    pub open_fraction: Option<f64>,
    /// T(θ): power transmitted per unit cell over the power incident on it (RCWA, includes
    /// the open fraction; unpolarised = mean of s and p), or the single hole's T (BPM, no
    /// pitch); null where the RCWA result has not converged (see `convergence`).
    pub transmission: Vec<Option<f64>>,
    /// T / open fraction (the per-hole figure); BPM without a pitch: equal to `transmission`.
    pub transmission_hole: Vec<Option<f64>>,
    /// s-polarised T(θ) (RCWA only; null if not converged).
    pub transmission_s: Option<Vec<Option<f64>>>,
    /// p-polarised T(θ) (RCWA only; null if not converged).
    pub transmission_p: Option<Vec<Option<f64>>>,
    /// Unpolarised 0th-order T(θ) (RCWA only; null if not converged).
    pub transmission_0th: Option<Vec<Option<f64>>>,
    /// Fourier orders of the reported RCWA values, all (m, n) for rcwa (null for BPM).
    pub orders: Option<usize>,
    /// The RCWA convergence estimate (null for BPM).
    pub convergence: Option<ConvergenceReport>,
    /// T_geo(θ) = max(0, 1 − H·tanθ/a) (hexagonal rcwa: (1 − t)(1 − t/3), t = min(1, H·tanθ/a),
    /// the hexagon's overlap with its shifted exit), times the open fraction when a pitch is
    /// given.
    pub transmission_geometric: Vec<f64>,
    /// T at normal incidence (same convention as `transmission`; null if RCWA did not
    /// converge there).
    pub transmission_normal: Option<f64>,
    /// FWHM of the simulated T(θ), degrees (BPM: scanned to 89°, null if T stays above half;
    /// RCWA: from the requested angles, null unless they cross half of T(0)).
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
    /// The BPM grid (null for RCWA).
    pub grid: Option<GridReport>,
    /// Units of the unsuffixed keys.
    pub units: Units,
}

/// The RCWA convergence estimate: one refinement of the orders.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceReport {
    /// The coarse order count N.
    pub orders_coarse: usize,
    /// The refined count (≈ 1.5 N) the reported values come from.
    pub orders: usize,
    /// Per angle, the largest change of T, T_s, T_p, T_0th between the two counts.
    pub delta: Vec<f64>,
    /// Per angle, whether every change is within the rule.
    pub converged_at: Vec<bool>,
    /// True when every angle converged.
    pub converged: bool,
    /// The rule.
    pub rule: String,
    /// The refined values at angles that did not converge (T, unpolarised), for inspection
    /// only; null where converged.
    pub unconverged_estimate: Vec<Option<f64>>,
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
        "pitch" => "--pitch",
        "orders" => "--orders",
        "method" => "--method",
        "lattice" => "--lattice",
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

fn r6(x: f64) -> f64 {
    units::round_sig(x, 6)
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
    let pitch = match &args.pitch {
        Some(s) => Some(units::parse_positive_length("--pitch", s)?),
        None => None,
    };
    let angles = parse_angles("--angles", args.angles.as_deref().unwrap_or("0:20:2"))?;
    let lattice = match args.lattice.as_deref() {
        None | Some("square") => Lattice::Square,
        Some("hexagonal") => Lattice::Hexagonal,
        Some(other) => {
            return Err(WaveError::Input {
                field: "--lattice".into(),
                value: other.into(),
                limit: "expected square or hexagonal".into(),
            }
            .into());
        }
    };
    let (method, note) = wave::choose_method(args.method.as_deref(), pitch, l, lattice)
        .map_err(|e| e.with_field(flag_of))?;
    let hexagonal_rcwa = method == wave::Method::Rcwa && lattice == Lattice::Hexagonal;
    let run = || -> Result<WaveReport, WaveError> {
        let hole = Hole::new(a, h, l, wall)?;
        let rad: Vec<f64> = angles.iter().map(|d| d.to_radians()).collect();
        let nf = hole.fresnel_number();
        // A pitch is checked as a lattice (hole < pitch) whichever solver runs, the BPM's
        // per-cell figures included.
        if let Some(p) = pitch {
            wave::Lamellar::new(p, a, h, l, wall)?;
        }
        let fill = pitch.map(|p| method.open_fraction(a, p));
        let f = fill.unwrap_or(1.0);
        let geo: Vec<f64> = rad
            .iter()
            .map(|&r| {
                let t = if hexagonal_rcwa {
                    wave::transmission_geometric_hexagon(a, h, r)
                } else {
                    wave::transmission_geometric(a, h, r)
                };
                r6(f * t)
            })
            .collect();
        let mut r = WaveReport {
            hole_um: units::round_sig(a * 1e3, 12),
            height_um: units::round_sig(h * 1e3, 12),
            wavelength_nm: units::round_sig(l * 1e6, 12),
            wall_index: wall,
            method: "bpm",
            method_note: note.clone(),
            pitch_um: pitch.map(|p| units::round_sig(p * 1e3, 12)),
            open_fraction: fill.map(r6),
            angles_deg: angles.clone(),
            transmission: vec![],
            transmission_hole: vec![],
            transmission_s: None,
            transmission_p: None,
            transmission_0th: None,
            orders: None,
            convergence: None,
            transmission_geometric: geo,
            transmission_normal: None,
            acceptance_fwhm_deg: None,
            acceptance_fwhm_geometric_deg: r6(wave::geometric_fwhm_rad(a, h).to_degrees()),
            fresnel_number: r6(nf),
            caveats: vec![],
            diffraction_half_angle_deg: r6(wave::diffraction_half_angle_rad(a, l).to_degrees()),
            regime: wave::regime(nf),
            grid: None,
            units: Units {
                angle: "deg",
                transmission: "1",
            },
        };
        match (method, pitch) {
            (wave::Method::Rcwa, Some(p)) if hexagonal_rcwa => {
                let g = wave::HexLattice::new(p, a, h, l, wall)?;
                let mut all = rad.clone();
                all.push(0.0);
                let c = wave::curve_hex(&g, &all, args.orders)?;
                fill_rcwa(&mut r, &c, method.as_str(), g.open_fraction())?;
                r.caveats = vec![
                    "rcwa: hexagonal holes (a across flats) with vertical walls in a hexagonal \
                     lattice, tilt in the x–z plane towards a nearest neighbour (across the \
                     flats); normal-vector factorisation; `orders` counts all orders inside the \
                     circle m² − mn + n² ≤ M²"
                        .into(),
                ];
            }
            (wave::Method::Rcwa, Some(p)) => {
                let g = wave::SquareLattice::new(p, a, h, l, wall)?;
                let mut all = rad.clone();
                all.push(0.0);
                let c = wave::curve_2d(&g, &all, args.orders)?;
                fill_rcwa(&mut r, &c, method.as_str(), g.open_fraction())?;
                r.caveats = vec![
                    "rcwa: square holes with vertical walls in a square lattice, tilt towards a \
                     lattice vector; `orders` counts all (m, n) orders, (2M + 1)²"
                        .into(),
                ];
            }
            (wave::Method::Rcwa1d, Some(p)) => {
                let g = wave::Lamellar::new(p, a, h, l, wall)?;
                let mut all = rad.clone();
                all.push(0.0);
                let c = wave::curve_1d(&g, &all, args.orders)?;
                fill_rcwa(&mut r, &c, method.as_str(), g.open_fraction())?;
                r.caveats = vec![
                    "rcwa-1d models slits (walls infinitely long along the slit), not a 2-D \
                     lattice of holes; for square or hexagonal holes it is the 1-D analogue"
                        .into(),
                ];
            }
            _ => {
                let grid = wave::Grid::auto(&hole)?;
                let t = wave::transmission_curve_on(&hole, &grid, &rad)?;
                let acc = wave::acceptance_on(&hole, &grid)?;
                r.transmission = t.iter().map(|&x| Some(r6(f * x))).collect();
                r.transmission_hole = t.iter().map(|&x| Some(r6(x))).collect();
                r.transmission_normal = Some(r6(f * acc.transmission_normal));
                r.acceptance_fwhm_deg = acc.fwhm_deg.map(r6);
                r.caveats = wave::caveats(wall);
                r.grid = Some(GridReport {
                    points: grid.points,
                    dx_um: r6(grid.dx * 1e3),
                    steps: grid.steps,
                    dz_um: r6(grid.dz * 1e3),
                });
            }
        }
        Ok(r)
    };
    run().map_err(|e| e.with_field(flag_of).into())
}

/// Fills the RCWA columns of the report from a curve whose last point is θ = 0; unconverged
/// values are null (their estimate goes to `convergence.unconverged_estimate`).
fn fill_rcwa(
    r: &mut WaveReport,
    c: &wave::Curve,
    method: &'static str,
    open_fraction: f64,
) -> Result<(), WaveError> {
    let (normal, pts) = c.points.split_last().ok_or(WaveError::NotFinite {
        what: "empty curve".into(),
    })?;
    let shown = |v: f64, ok: bool| ok.then_some(r6(v));
    let col = |get: &dyn Fn(&wave::CurvePoint) -> f64| -> Vec<Option<f64>> {
        pts.iter().map(|q| shown(get(q), q.converged)).collect()
    };
    r.method = method;
    r.transmission = col(&|q| q.transmission);
    r.transmission_hole = col(&|q| q.transmission / open_fraction);
    r.transmission_s = Some(col(&|q| q.transmission_s));
    r.transmission_p = Some(col(&|q| q.transmission_p));
    r.transmission_0th = Some(col(&|q| q.transmission_0th));
    r.orders = Some(c.orders);
    r.transmission_normal = shown(normal.transmission, normal.converged);
    r.acceptance_fwhm_deg = wave::acceptance_fwhm_deg(normal, pts).map(r6);
    r.convergence = Some(ConvergenceReport {
        orders_coarse: c.orders_coarse,
        orders: c.orders,
        delta: pts.iter().map(|q| units::round_sig(q.delta, 3)).collect(),
        converged_at: pts.iter().map(|q| q.converged).collect(),
        converged: pts.iter().all(|q| q.converged),
        rule: format!(
            "|T(N) − T(≈1.5N)| ≤ {}·T + {} for T, T_s, T_p and T_0th",
            wave::CONVERGENCE_REL,
            wave::CONVERGENCE_ABS
        ),
        unconverged_estimate: pts
            .iter()
            .map(|q| (!q.converged).then_some(r6(q.transmission)))
            .collect(),
    });
    Ok(())
}

/// The readable table.
pub fn render_table(r: &WaveReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let lattice = r
        .pitch_um
        .map_or(String::new(), |p| format!(", pitch Λ = {p} µm"));
    let _ = writeln!(
        s,
        "hole a = {} µm{lattice}, H = {} µm, λ = {} nm, walls n + iκ = {}",
        r.hole_um, r.height_um, r.wavelength_nm, r.wall_index
    );
    let _ = writeln!(s, "method {}", r.method_note);
    let _ = writeln!(
        s,
        "Fresnel number a²/(λH) = {}; diffraction half-angle λ/a = {}°; regime: {}",
        r.fresnel_number,
        r.diffraction_half_angle_deg,
        r.regime.as_str()
    );
    let fwhm = match (r.acceptance_fwhm_deg, r.method) {
        (Some(f), _) => format!("{f}°"),
        (None, "bpm") => "> 178° (T stays above half to 89°)".to_string(),
        (None, _) => "not within the angles given (or not converged)".to_string(),
    };
    let t0 = r
        .transmission_normal
        .map_or("not converged".to_string(), |t| format!("{t}"));
    let _ = writeln!(
        s,
        "acceptance FWHM: wave {fwhm}, geometric 2·atan(a/(2H)) = {}°; T(0) = {t0}",
        r.acceptance_fwhm_geometric_deg
    );
    if let Some(g) = &r.grid {
        let _ = writeln!(
            s,
            "grid: {} points, dx = {} µm; {} steps, dz = {} µm (split-step angular spectrum)",
            g.points, g.dx_um, g.steps, g.dz_um
        );
    }
    if let Some(c) = &r.convergence {
        let _ = writeln!(
            s,
            "orders: {} (convergence from {} → {}: {}; {})",
            c.orders,
            c.orders_coarse,
            c.orders,
            if c.converged {
                "converged"
            } else {
                "NOT converged at some angles"
            },
            c.rule
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>10}  {:>16}  {:>12}",
        "θ (deg)", "T wave", "T geometric"
    );
    for (i, (a, g)) in r
        .angles_deg
        .iter()
        .zip(&r.transmission_geometric)
        .enumerate()
    {
        let t = match (r.transmission.get(i).copied().flatten(), &r.convergence) {
            (Some(t), _) => format!("{t:.6}"),
            (None, Some(c)) => format!(
                "~{} (±{})",
                c.unconverged_estimate
                    .get(i)
                    .copied()
                    .flatten()
                    .unwrap_or(f64::NAN),
                c.delta.get(i).copied().unwrap_or(f64::NAN)
            ),
            (None, None) => "-".to_string(),
        };
        let _ = writeln!(s, "{a:>10}  {t:>16}  {g:>12.6}");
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
