//! The optics report: every figure of a collimator (Eq. 1–6, the paper's diffraction
//! criterion, the wave-optics regime per wavelength, the pinhole comparison), as the typed
//! [`OpticsReport`] that `soller optics --json` serialises and the report and the build
//! read.

use super::*;

/// What the report is computed from (millimetres).
#[derive(Debug, Clone, PartialEq)]
pub struct OpticsInput {
    /// Height H.
    pub height: f64,
    /// Pitch w.
    pub pitch: f64,
    /// Wall g.
    pub wall: f64,
    /// Signed bend radius r of the LC side; `None` when flat.
    pub bend_radius: Option<f64>,
    /// Width W along the bend (for β, Eq. 2); `None` when not given (then β = 0).
    pub width: Option<f64>,
    /// Hole shape.
    pub hole: HoleShape,
    /// Wavelengths for the diffraction check.
    pub wavelengths: Vec<f64>,
    /// Emitter distances from the LC plane for the blur, ray-count and pinhole tables.
    pub distances: Vec<f64>,
}

/// Serialises an `f64` rounded to 12 significant digits; refuses non-finite values.
pub(super) fn ser_f64<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if !x.is_finite() {
        return Err(serde::ser::Error::custom("non-finite number in report"));
    }
    s.serialize_f64(round_sig(*x, 12))
}

pub(super) fn ser_opt_f64<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match x {
        Some(v) => ser_f64(v, s),
        None => s.serialize_none(),
    }
}

/// The inputs as echoed in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportInputs {
    /// H, mm.
    #[serde(serialize_with = "ser_f64")]
    pub height_mm: f64,
    /// w, mm.
    #[serde(serialize_with = "ser_f64")]
    pub pitch_mm: f64,
    /// g, mm.
    #[serde(serialize_with = "ser_f64")]
    pub wall_mm: f64,
    /// a = w − g, mm.
    #[serde(serialize_with = "ser_f64")]
    pub hole_mm: f64,
    /// Signed bend radius, mm; null when flat.
    #[serde(serialize_with = "ser_opt_f64")]
    pub bend_radius_mm: Option<f64>,
    /// Curvature κ = 1/r, 1/mm; 0 when flat.
    #[serde(serialize_with = "ser_f64")]
    pub curvature_per_mm: f64,
    /// Width along the bend, mm; null when not given.
    #[serde(serialize_with = "ser_opt_f64")]
    pub width_mm: Option<f64>,
    /// Hole shape.
    pub hole_shape: HoleShape,
}

/// One row of the blur table (Eq. 3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BlurRow {
    /// Emitter distance from the LC plane, mm.
    #[serde(serialize_with = "ser_f64")]
    pub distance_mm: f64,
    /// PSF base width b = 2·tan(α/2)·d, mm.
    #[serde(serialize_with = "ser_f64")]
    pub diameter_mm: f64,
    /// FWHM ≈ b/2, mm.
    #[serde(serialize_with = "ser_f64")]
    pub fwhm_mm: f64,
}

/// One row of the diffraction check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffractionRow {
    /// λ, nm.
    #[serde(serialize_with = "ser_f64")]
    pub wavelength_nm: f64,
    /// The paper's cut-off width 3.68·λ/(2π), µm.
    #[serde(serialize_with = "ser_f64")]
    pub paper_cutoff_um: f64,
    /// Lowest-mode cut-off width for the hole shape, µm.
    #[serde(serialize_with = "ser_f64")]
    pub mode_cutoff_um: f64,
    /// Hole width a, µm.
    #[serde(serialize_with = "ser_f64")]
    pub hole_um: f64,
    /// True when the hole is wider than both cut-offs.
    pub ok: bool,
}

/// One row of the wave-optics check ([`crate::wave`]): the regime of one wavelength (and, for
/// hexagonal holes, one direction across the hole).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaveRow {
    /// λ, nm.
    #[serde(serialize_with = "ser_f64")]
    pub wavelength_nm: f64,
    /// For hexagonal holes `across flats` or `across corners`; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<&'static str>,
    /// The hole width the 1D model uses, µm.
    #[serde(serialize_with = "ser_f64")]
    pub hole_um: f64,
    /// Fresnel number a²/(λH).
    #[serde(serialize_with = "ser_f64")]
    pub fresnel_number: f64,
    /// Diffraction half-angle λ/a, degrees.
    #[serde(serialize_with = "ser_f64")]
    pub diffraction_half_angle_deg: f64,
    /// T(0) per hole: power leaving the exit over power incident on the hole's entrance,
    /// normal incidence, unpolarised. For the BPM (one hole) that is its T; for the RCWA of the
    /// lattice it is the per-cell transmission divided by the open fraction ((a/Λ)² for
    /// `rcwa`, a/Λ for `rcwa-1d`): `soller wave`'s `transmission_hole` at θ = 0, so 1 is the
    /// geometric open hole either way. Where `converged` is false, the refined estimate.
    #[serde(serialize_with = "ser_f64")]
    pub transmission_normal: f64,
    /// FWHM of T(θ), degrees; null when T stays above half up to 89° (BPM) or 85° (RCWA), or
    /// when the RCWA figure has not converged.
    #[serde(serialize_with = "ser_opt_f64")]
    pub acceptance_fwhm_deg: Option<f64>,
    /// Geometric FWHM 2·atan(a/(2H)), degrees.
    #[serde(serialize_with = "ser_f64")]
    pub acceptance_fwhm_geometric_deg: f64,
    /// Geometric collimation angle along this direction, 2·atan(a/H) with the row's hole
    /// width (flat Eq. 1): for a hexagon across flats and across corners (2a/√3), degrees.
    #[serde(serialize_with = "ser_f64")]
    pub alpha_geometric_deg: f64,
    /// `geometric`, `transitional` or `diffraction-limited` (by Fresnel number).
    pub regime: Regime,
    /// Which model gave the figures: `rcwa` (the 2-D RCWA of the square lattice, Λ/λ ≤ 8) or
    /// `rcwa-1d` (the 1-D RCWA of the slit lattice, Λ/λ > 8), as `soller wave --method auto`
    /// chooses, for a square lattice of square holes; `simulation` (the scalar BPM of one hole:
    /// hexagonal and round holes, which the RCWA does not model); `geometric` (N_F ≥ 50:
    /// geometric values, and geometry holds) or `not-simulated` (N_F < 50 but the model is
    /// too costly for the summary, `note` says why: geometric stand-ins, not wave figures;
    /// `soller wave` gives the simulation).
    pub source: &'static str,
    /// RCWA rows: the refined order count of the figures (all (m, n) for `rcwa`); null
    /// otherwise (absent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orders: Option<usize>,
    /// RCWA rows: the largest change of T, T_s, T_p or T_0th between N and ≈ 1.5 N orders over
    /// every angle solved; absent otherwise.
    #[serde(
        serialize_with = "ser_opt_f64",
        skip_serializing_if = "Option::is_none"
    )]
    pub convergence_delta: Option<f64>,
    /// RCWA rows: whether T(0) and every angle the FWHM rests on converged (change within
    /// 0.01·T + 1e-5); an unconverged row is not a verdict (collimation `unverified`). Absent
    /// for the BPM and geometric rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub converged: Option<bool>,
    /// Why a row is `not-simulated`; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl WaveRow {
    /// True when a wave model (BPM or RCWA) gave the row's figures.
    pub fn is_simulated(&self) -> bool {
        matches!(self.source, "simulation" | "rcwa" | "rcwa-1d")
    }

    /// True for the RCWA rows.
    pub fn is_rcwa(&self) -> bool {
        matches!(self.source, "rcwa" | "rcwa-1d")
    }
}

/// One row of the ray-count table (Eq. 4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayCountRow {
    /// Emitter distance from the LC plane, mm (emitter above the centre of a hole).
    #[serde(serialize_with = "ser_f64")]
    pub distance_mm: f64,
    /// Transmitted fraction from the exact 1D ray count (flat plate).
    #[serde(serialize_with = "ser_f64")]
    pub transmission_1d: f64,
}

/// One row of the pinhole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PinholeRow {
    /// λ, nm.
    #[serde(serialize_with = "ser_f64")]
    pub wavelength_nm: f64,
    /// Distance, mm.
    #[serde(serialize_with = "ser_f64")]
    pub distance_mm: f64,
    /// Optimal pinhole diameter sqrt(2.44·λ·d), mm.
    #[serde(serialize_with = "ser_f64")]
    pub diameter_mm: f64,
}

/// Every optical figure of a collimator; serialises to the object `soller optics --json`
/// prints. Angles in degrees, lengths in the unit named by the key suffix, fractions bare.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OpticsReport {
    /// The geometry evaluated.
    pub inputs: ReportInputs,
    /// Eq. 1 with curvature, degrees.
    #[serde(serialize_with = "ser_f64")]
    pub alpha_deg: f64,
    /// Eq. 1 with κ = 0, degrees.
    #[serde(serialize_with = "ser_f64")]
    pub alpha_flat_deg: f64,
    /// Hexagonal holes only: Eq. 1 (with the curvature) across the hexagon's corners, the
    /// width a_c = 2a/√3 (a is across flats), degrees; absent for other shapes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha_corners_deg: Option<f64>,
    /// Eq. 2 β = W·κ, degrees (0 when flat or when no width was given).
    #[serde(serialize_with = "ser_f64")]
    pub beta_deg: f64,
    /// Eq. 2 FOV = α + |β|, degrees (see [`fov_rad`]).
    #[serde(serialize_with = "ser_f64")]
    pub fov_deg: f64,
    /// Eq. 6 NA = sin(α/2).
    #[serde(serialize_with = "ser_f64")]
    pub numerical_aperture: f64,
    /// Eq. 5 f = (w − g)/(2w).
    #[serde(serialize_with = "ser_f64")]
    pub transmission_1d: f64,
    /// 2D open-area fraction (a/w)² (square, hexagon) or (π/4)(a/w)² (circle).
    #[serde(serialize_with = "ser_f64")]
    pub open_area_fraction: f64,
    /// Eq. 6 L = (NA·f)², exact.
    #[serde(serialize_with = "ser_f64")]
    pub light_gathering: f64,
    /// Eq. 6 as the paper prints it: round(NA·f, 3)².
    #[serde(serialize_with = "ser_f64")]
    pub light_gathering_paper: f64,
    /// NA²/4, the bound of L as g → 0.
    #[serde(serialize_with = "ser_f64")]
    pub light_gathering_bound: f64,
    /// Eq. 3 per distance.
    pub blur: Vec<BlurRow>,
    /// Eq. 4 by exact ray count per distance (flat plate, emitter above a hole centre).
    pub ray_count: Vec<RayCountRow>,
    /// Diffraction check per wavelength: the paper's waveguide cut-off criterion.
    pub diffraction: Vec<DiffractionRow>,
    /// Wall index n + iκ of the wave model.
    pub wall_index: WallIndex,
    /// Wave-optics regime per wavelength (and per direction for hexagons).
    pub wave: Vec<WaveRow>,
    /// One warning per row that is not geometric, or whose simulated acceptance departs
    /// from geometry by more than 10 %; empty when Eq. 1–6 hold.
    pub wave_warnings: Vec<String>,
    /// Optimal pinhole diameters per wavelength and distance.
    pub pinhole: Vec<PinholeRow>,
    /// Units of the keys: always `{"length": "mm", "angle": "deg"}` unless suffixed.
    pub units: ReportUnits,
}

/// The units used in the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportUnits {
    /// "mm".
    pub length: &'static str,
    /// "deg".
    pub angle: &'static str,
}

fn finite(what: &str, x: f64) -> Result<f64, OpticsError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(OpticsError::NotFinite { what: what.into() })
    }
}

/// Computes every figure of [`OpticsReport`] for `input`, with black-resin walls
/// ([`WallIndex::BLACK_RESIN`]) for the wave model.
pub fn report(input: &OpticsInput) -> Result<OpticsReport, OpticsError> {
    report_with_wall(input, WallIndex::BLACK_RESIN)
}

/// The wave rows of a lattice of pitch `pitch` and holes `hole` of `shape`: per wavelength
/// (and per direction for hexagons) the Fresnel number, the regime, and T(0) (per hole, see
/// [`WaveRow::transmission_normal`]) and the acceptance FWHM where N_F <
/// [`wave::NF_SIMULATE`]:
///
/// * square holes (the square lattice): the RCWA that `soller wave --method auto` picks (2-D
///   when Λ/λ ≤ [`wave::AUTO_2D_MAX_PERIOD_WAVELENGTHS`], else the 1-D slit lattice),
///   unpolarised, by [`wave::lattice_acceptance`] (T(0) and the fewest angles that find the
///   half maximum), when its [`wave::lattice_work`] is at most [`wave::RCWA_SUMMARY_WORK`];
///   beyond, `not-simulated` with the reason in `note`;
/// * hexagonal and round holes (not in the RCWA): the scalar BPM of one hole, slit-like (a
///   round hole as a slit of its diameter), while its grid is at most [`SUMMARY_WORK`];
/// * geometric values (labelled so) beyond N_F ≥ [`wave::NF_SIMULATE`].
///
/// The wave model is the flat plate even for a bent one.
pub fn wave_rows(
    height: f64,
    pitch: f64,
    hole: f64,
    shape: HoleShape,
    wavelengths: &[f64],
    wall: WallIndex,
) -> Result<Vec<WaveRow>, OpticsError> {
    wave_rows_with(height, pitch, hole, shape, wavelengths, wall, true)
}

/// The solver a wave row of the summary would run at wavelength `l` (N_F below
/// [`wave::NF_SIMULATE`]): the RCWA `auto` picks for square holes, the BPM otherwise.
pub fn row_method(pitch: f64, shape: HoleShape, l: f64) -> wave::Method {
    match shape {
        HoleShape::Square => wave::auto_rcwa(pitch, l),
        HoleShape::Hexagon | HoleShape::Circle => wave::Method::Bpm,
    }
}

/// The simulated figures of one row, as memoised.
#[derive(Debug, Clone, PartialEq)]
struct Simulated {
    t0: f64,
    fwhm: Option<f64>,
    source: &'static str,
    orders: Option<usize>,
    delta: Option<f64>,
    converged: Option<bool>,
}

/// One row's simulation (memoised): `Ok(None)` when it is too large for the summary, with the
/// reason.
fn simulate_row(
    height: f64,
    pitch: f64,
    a: f64,
    shape: HoleShape,
    l: f64,
    wall: WallIndex,
) -> Result<Result<Simulated, String>, OpticsError> {
    let method = row_method(pitch, shape, l);
    if method != wave::Method::Bpm {
        let w = wave::lattice_work(method, pitch, l);
        if w > wave::RCWA_SUMMARY_WORK {
            return Ok(Err(format!(
                "the {} of this lattice (Λ/λ = {}) would cost up to {:.2e} in dim³ eigen-work, above the summary's {:.0e}",
                match method {
                    wave::Method::Rcwa => "2-D RCWA (rcwa)",
                    _ => "1-D RCWA of the slit lattice (rcwa-1d)",
                },
                round_sig(pitch / l, 4),
                w,
                wave::RCWA_SUMMARY_WORK
            )));
        }
    }
    let code = match method {
        wave::Method::Bpm => 0u64,
        wave::Method::Rcwa => 1,
        wave::Method::Rcwa1d => 2,
    };
    // The BPM of one hole does not depend on the pitch.
    let p = if method == wave::Method::Bpm {
        0.0
    } else {
        pitch
    };
    let key = [
        a.to_bits(),
        height.to_bits(),
        l.to_bits(),
        wall.n.to_bits(),
        wall.kappa.to_bits(),
        p.to_bits(),
        code,
    ];
    if let Some(hit) = acceptance_cache::get(&key) {
        return Ok(hit.ok_or_else(|| bpm_too_large(a, height, l)));
    }
    let sim = match method {
        wave::Method::Bpm => {
            let h = wave::Hole::new(a, height, l, wall)?;
            match wave::Grid::auto(&h) {
                Ok(g) if (g.points * g.steps) as f64 <= SUMMARY_WORK => {
                    let acc = wave::acceptance_on(&h, &g)?;
                    Some(Simulated {
                        t0: acc.transmission_normal,
                        fwhm: acc.fwhm_deg,
                        source: "simulation",
                        orders: None,
                        delta: None,
                        converged: None,
                    })
                }
                Ok(_) | Err(wave::WaveError::GridTooLarge { .. }) => None,
                Err(e) => return Err(e.into()),
            }
        }
        m => {
            let r = wave::lattice_acceptance(m, pitch, a, height, l, wall)?;
            Some(Simulated {
                t0: r.transmission_hole,
                fwhm: r.fwhm_deg,
                source: m.as_str(),
                orders: Some(r.orders),
                delta: Some(r.delta),
                converged: Some(r.converged),
            })
        }
    };
    acceptance_cache::put(key, sim.clone());
    Ok(sim.ok_or_else(|| bpm_too_large(a, height, l)))
}

fn bpm_too_large(a: f64, height: f64, l: f64) -> String {
    format!(
        "the scalar BPM grid of one {} × {} hole at {} nm exceeds the summary's {SUMMARY_WORK:e} point-steps",
        format_length(a),
        format_length(height),
        round_sig(l * 1e6, 6)
    )
}

/// [`wave_rows`], simulating only when `simulate` (else every row below
/// [`wave::NF_SIMULATE`] carries geometric stand-ins labelled `not-simulated`): `explore` uses
/// it once its simulation budget is spent.
pub fn wave_rows_with(
    height: f64,
    pitch: f64,
    hole: f64,
    shape: HoleShape,
    wavelengths: &[f64],
    wall: WallIndex,
    simulate: bool,
) -> Result<Vec<WaveRow>, OpticsError> {
    use rayon::prelude::*;
    let widths: Vec<(Option<&'static str>, f64)> = match shape {
        HoleShape::Hexagon => {
            let (f, c) = wave::hexagon_widths(hole);
            vec![(Some("across flats"), f), (Some("across corners"), c)]
        }
        _ => vec![(None, hole)],
    };
    let cases: Vec<(f64, Option<&'static str>, f64)> = wavelengths
        .iter()
        .flat_map(|&l| widths.iter().map(move |&(d, a)| (l, d, a)))
        .collect();
    cases
        .par_iter()
        .map(|&(l, direction, a)| {
            positive("wavelength", l)?;
            let nf = wave::fresnel_number(a, height, l);
            let geo = wave::geometric_fwhm_rad(a, height).to_degrees();
            let simulated = if nf >= wave::NF_SIMULATE {
                None
            } else if simulate {
                Some(simulate_row(height, pitch, a, shape, l, wall)?)
            } else {
                Some(Err(
                    "the exploration's wave budget is spent (explore's WAVE_BUDGET)".to_string(),
                ))
            };
            let (t0, fwhm, source, note) = match &simulated {
                Some(Ok(s)) => (s.t0, s.fwhm, s.source, None),
                None => (1.0, Some(geo), "geometric", None),
                Some(Err(why)) => (1.0, Some(geo), "not-simulated", Some(why.clone())),
            };
            let sim = simulated.and_then(Result::ok);
            Ok(WaveRow {
                wavelength_nm: l * 1e6,
                direction,
                hole_um: a * 1e3,
                fresnel_number: finite("Fresnel number", nf)?,
                diffraction_half_angle_deg: finite(
                    "diffraction half-angle",
                    wave::diffraction_half_angle_rad(a, l).to_degrees(),
                )?,
                transmission_normal: finite("wave transmission", t0)?,
                acceptance_fwhm_deg: fwhm,
                acceptance_fwhm_geometric_deg: finite("geometric acceptance", geo)?,
                alpha_geometric_deg: finite("geometric α", alpha_flat_rad(height, a).to_degrees())?,
                regime: wave::regime(nf),
                source,
                orders: sim.as_ref().and_then(|s| s.orders),
                convergence_delta: sim.as_ref().and_then(|s| s.delta),
                converged: sim.as_ref().and_then(|s| s.converged),
                note,
            })
        })
        .collect()
}

/// A bounded memo of the summary's wave simulations, keyed by the exact inputs (hole,
/// height, wavelength, wall index, pitch as bit patterns, and the solver): the same design
/// evaluated again (the build after its dry run, an explore point at the design's own
/// dimensions, the studio re-evaluating as the user types) reuses the simulation instead of
/// repeating it. The result is the same either way (every solver is deterministic), so
/// outputs do not depend on the cache.
mod acceptance_cache {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};

    use super::Simulated;

    /// Entries kept before the memo is cleared (each is a few hundred bytes).
    const MAX_ENTRIES: usize = 4096;

    /// (a, H, λ, n, κ, Λ (0 for the BPM), solver code).
    type Key = [u64; 7];

    fn memo() -> &'static Mutex<HashMap<Key, Option<Simulated>>> {
        static MEMO: OnceLock<Mutex<HashMap<Key, Option<Simulated>>>> = OnceLock::new();
        MEMO.get_or_init(|| Mutex::new(HashMap::new()))
    }

    /// The memoised simulation, when there is one (`Some(None)`: the BPM grid was too large).
    pub(super) fn get(key: &Key) -> Option<Option<Simulated>> {
        memo().lock().ok()?.get(key).cloned()
    }

    /// Remembers a simulation; clears the memo when it is full.
    pub(super) fn put(key: Key, value: Option<Simulated>) {
        if let Ok(mut m) = memo().lock() {
            if m.len() >= MAX_ENTRIES {
                m.clear();
            }
            m.insert(key, value);
        }
    }
}

/// Largest simulation (grid points × steps per propagation) the optics summary runs; beyond
/// it the wave row carries geometric values, labelled `geometric`, and `soller wave` gives
/// the simulation.
pub const SUMMARY_WORK: f64 = 1.0e6;

/// The `soller wave` command that simulates one wave row, runnable as pasted: every value
/// with its unit, no placeholder. For a square lattice it gives the pitch and the solver of
/// the row ([`row_method`]), so that it prints the row's T(0) (as `transmission_hole`) and the
/// full curve.
pub fn wave_command(
    w: &WaveRow,
    height: f64,
    pitch: f64,
    shape: HoleShape,
    wall: WallIndex,
) -> String {
    let l = w.wavelength_nm * 1e-6;
    let method = row_method(pitch, shape, l);
    let lattice = match method {
        wave::Method::Bpm => String::new(),
        m => format!(
            " --pitch {}um --method {}",
            round_sig(pitch * 1e3, 6),
            m.as_str()
        ),
    };
    format!(
        "soller wave --hole {}um --height {}um --wavelength {}nm --wall-index {}{lattice}",
        round_sig(w.hole_um, 6),
        round_sig(height * 1e3, 6),
        round_sig(w.wavelength_nm, 6),
        wall
    )
}

/// The warnings of [`OpticsReport::wave_warnings`]: every row that is not geometric names its
/// regime and, where the wave model ran, the wave acceptance against α and the transmission
/// at normal incidence, with the model (BPM or RCWA and its orders); where an RCWA figure has
/// not converged, it says so (and gives no figure as a result); where no model ran (too
/// costly for the summary), it says why and quotes the `soller wave` command that gives the
/// curve, with no number labelled "wave". A geometric row whose simulated FWHM departs from
/// the geometric one by more than 10 % (wall reflections at grazing incidence) is named too.
/// `height`, `pitch` (mm), `shape` and `wall` complete the quoted command.
pub fn wave_warnings(
    rows: &[WaveRow],
    alpha_deg: f64,
    height: f64,
    pitch: f64,
    shape: HoleShape,
    wall: WallIndex,
) -> Vec<String> {
    let mut out = Vec::new();
    for w in rows {
        let dir = w.direction.map_or(String::new(), |d| format!(" ({d})"));
        // Across a hexagon's corners the geometric α is that of the wider width 2a/√3.
        let alpha_deg = if w.direction == Some("across corners") {
            w.alpha_geometric_deg
        } else {
            alpha_deg
        };
        let fwhm = w.acceptance_fwhm_deg.map_or("above 178°".to_string(), |f| {
            format!("{}°", round_sig(f, 3))
        });
        let unconverged = w.converged == Some(false);
        let simulated = w.is_simulated() && !unconverged;
        let model = match (w.source, w.orders) {
            ("simulation", _) => "scalar BPM of one hole".to_string(),
            (m, Some(n)) => format!("{m}, {n} orders, unpolarised, per hole"),
            (m, None) => m.to_string(),
        };
        let departs = w
            .acceptance_fwhm_deg
            .is_none_or(|f| (f / w.acceptance_fwhm_geometric_deg - 1.0).abs() > 0.10);
        if w.regime != Regime::Geometric {
            let figures = if simulated {
                format!(
                    "wave acceptance FWHM {fwhm} against α = {}° (geometric FWHM {}°), wave transmission at normal incidence {} ({model})",
                    round_sig(alpha_deg, 4),
                    round_sig(w.acceptance_fwhm_geometric_deg, 3),
                    round_sig(w.transmission_normal, 3),
                )
            } else if unconverged {
                format!(
                    "the {} figures have not converged ({} orders change them by up to {} against ≈ 2/3 of the orders, above 0.01·T + 1e-5), so no wave acceptance or transmission is given and the collimation is unverified: geometric α = {}°; `{}` shows the curve with its convergence",
                    w.source,
                    w.orders.unwrap_or(0),
                    round_sig(w.convergence_delta.unwrap_or(0.0), 3),
                    round_sig(alpha_deg, 4),
                    wave_command(w, height, pitch, shape, wall)
                )
            } else {
                format!(
                    "the wave model was not run here ({}), so no wave acceptance or transmission is given: geometric α = {}°, geometric FWHM {}°; `{}` simulates it",
                    w.note.as_deref().unwrap_or("too costly for the summary"),
                    round_sig(alpha_deg, 4),
                    round_sig(w.acceptance_fwhm_geometric_deg, 3),
                    wave_command(w, height, pitch, shape, wall)
                )
            };
            out.push(format!(
                "λ = {} nm{dir}: {} (Fresnel number a²/(λH) = {}): {figures}; Eq. 1–6 and the paper's cut-off check do not describe this design",
                round_sig(w.wavelength_nm, 6),
                w.regime.as_str(),
                round_sig(w.fresnel_number, 3),
            ));
        } else if simulated && departs {
            out.push(format!(
                "λ = {} nm{dir}: geometric by Fresnel number ({}), but the walls reflect at grazing incidence: wave acceptance FWHM {fwhm} against the geometric {}° (α = {}°, {model})",
                round_sig(w.wavelength_nm, 6),
                round_sig(w.fresnel_number, 3),
                round_sig(w.acceptance_fwhm_geometric_deg, 3),
                round_sig(alpha_deg, 4),
            ));
        }
    }
    out
}

impl OpticsReport {
    /// True when every wave row is `geometric` and no wave warning was raised.
    pub fn is_geometric(&self) -> bool {
        self.wave.iter().all(|w| w.regime == Regime::Geometric) && self.wave_warnings.is_empty()
    }
}

/// Computes every figure of [`OpticsReport`] for `input`, with walls of index `wall` for the
/// wave model.
pub fn report_with_wall(
    input: &OpticsInput,
    wall_index: WallIndex,
) -> Result<OpticsReport, OpticsError> {
    let OpticsInput {
        height,
        pitch,
        wall,
        ..
    } = *input;
    positive("height", height)?;
    let a = hole_width(pitch, wall)?;
    let kappa = match input.bend_radius {
        None => 0.0,
        Some(r) if r.is_finite() && r != 0.0 => 1.0 / r,
        Some(r) => {
            return Err(OpticsError::InvalidInput {
                field: "bend radius".into(),
                value: format!("{r}"),
                limit: "must be finite and nonzero".into(),
            });
        }
    };
    if let Some(w) = input.width {
        positive("width", w)?;
    }
    let alpha = alpha_rad(height, a, kappa)?;
    let alpha0 = alpha_flat_rad(height, a);
    let beta = beta_rad(input.width.unwrap_or(0.0), kappa);
    if beta.abs() >= 2.0 * std::f64::consts::PI {
        return Err(OpticsError::BadBend {
            radius: format_length(1.0 / kappa),
            reason: format!(
                "the width {} wraps more than a full turn (|W·κ| ≥ 360°)",
                format_length(input.width.unwrap_or(0.0))
            ),
        });
    }
    let na = numerical_aperture(alpha);
    let f = transmission_1d(pitch, wall);
    let mut blur = Vec::new();
    let mut ray_count = Vec::new();
    for &d in &input.distances {
        positive("distance", d)?;
        if d <= height {
            return Err(OpticsError::InvalidInput {
                field: "distance".into(),
                value: format_length(d),
                limit: format!(
                    "must exceed the height {} (distances are measured from the LC plane to an emitter above the plate)",
                    format_length(height)
                ),
            });
        }
        blur.push(BlurRow {
            distance_mm: d,
            diameter_mm: finite("blur diameter", blur_diameter(alpha, d))?,
            fwhm_mm: finite("blur FWHM", blur_fwhm(alpha, d))?,
        });
        ray_count.push(RayCountRow {
            distance_mm: d,
            transmission_1d: finite(
                "ray count",
                ray_count_1d(height, pitch, wall, d, hole_centre_x(pitch))?,
            )?,
        });
    }
    let mut diffraction = Vec::new();
    let mut pinhole = Vec::new();
    for &l in &input.wavelengths {
        positive("wavelength", l)?;
        let pc = paper_cutoff(l);
        let mc = mode_cutoff(l, input.hole);
        diffraction.push(DiffractionRow {
            wavelength_nm: l * 1e6,
            paper_cutoff_um: pc * 1e3,
            mode_cutoff_um: mc * 1e3,
            hole_um: a * 1e3,
            ok: a > pc && a > mc,
        });
        for &d in &input.distances {
            pinhole.push(PinholeRow {
                wavelength_nm: l * 1e6,
                distance_mm: d,
                diameter_mm: finite("pinhole diameter", pinhole_diameter(l, d))?,
            });
        }
    }
    let wave = wave_rows(height, pitch, a, input.hole, &input.wavelengths, wall_index)?;
    let wave_warnings = wave_warnings(
        &wave,
        alpha.to_degrees(),
        height,
        pitch,
        input.hole,
        wall_index,
    );
    Ok(OpticsReport {
        inputs: ReportInputs {
            height_mm: height,
            pitch_mm: pitch,
            wall_mm: wall,
            hole_mm: a,
            bend_radius_mm: input.bend_radius,
            curvature_per_mm: kappa,
            width_mm: input.width,
            hole_shape: input.hole,
        },
        alpha_deg: finite("alpha", alpha.to_degrees())?,
        alpha_flat_deg: finite("alpha (flat)", alpha0.to_degrees())?,
        alpha_corners_deg: match input.hole {
            HoleShape::Hexagon => Some(finite(
                "alpha across corners",
                alpha_rad(height, a * 2.0 / 3f64.sqrt(), kappa)?.to_degrees(),
            )?),
            HoleShape::Square | HoleShape::Circle => None,
        },
        beta_deg: finite("beta", beta.to_degrees())?,
        fov_deg: finite("field of view", fov_rad(alpha, beta).to_degrees())?,
        numerical_aperture: finite("numerical aperture", na)?,
        transmission_1d: finite("transmission", f)?,
        open_area_fraction: finite(
            "open-area fraction",
            open_area_fraction(pitch, wall, input.hole),
        )?,
        light_gathering: finite("light gathering", light_gathering(na, f))?,
        light_gathering_paper: finite("light gathering", light_gathering_paper(na, f))?,
        light_gathering_bound: finite("light-gathering bound", light_gathering_bound(na))?,
        blur,
        ray_count,
        diffraction,
        wall_index,
        wave,
        wave_warnings,
        pinhole,
        units: ReportUnits {
            length: "mm",
            angle: "deg",
        },
    })
}

/// The [`OpticsInput`] of a collimator and its optics settings: FOV width = rectangle width or
/// circle diameter, hole shape from the lattice, wavelengths and distances from the settings.
pub fn input_for(c: &Collimator, settings: &OpticsSettings) -> OpticsInput {
    let width = match c.outline {
        Outline::Rectangle { width, .. } => width,
        Outline::Circle { diameter } => diameter,
    };
    OpticsInput {
        height: c.height,
        pitch: c.pitch,
        wall: c.wall,
        bend_radius: c.bend_radius,
        width: Some(width),
        hole: c.lattice.hole_shape(),
        wavelengths: settings.wavelengths.clone(),
        distances: settings.distances.clone(),
    }
}

/// The report of a collimator, identical to `soller optics --design FILE --json`.
pub fn report_for(c: &Collimator, settings: &OpticsSettings) -> Result<OpticsReport, OpticsError> {
    report_with_wall(&input_for(c, settings), settings.wall_index)
}
