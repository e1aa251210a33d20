//! The report's wave-optics figure: the angular transmission T(θ) from the model the optics
//! summary's wave rows use ([`crate::optics::row_method`]), one curve per wavelength at which
//! the design is not geometric, against the geometric T_geo(θ) = max(0, 1 − H·tan θ/a):
//!
//! * square lattices: the lattice's RCWA (`rcwa` or `rcwa-1d`, as `soller wave --method auto`
//!   picks), unpolarised with s and p beside it, per hole (per-cell T over the open fraction,
//!   the rows' convention), at [`FIGURE_RCWA_ANGLES`] angles, converged points only; drawn
//!   only when [`wave::lattice_work`] is within [`FIGURE_RCWA_WORK`], else named in the note
//!   with the command. That bound is its own, not the rows' [`wave::RCWA_SUMMARY_WORK`]
//!   (equal today): the rows stop at the first unconverged point, the figure solves all its
//!   angles (with the rows' bound at 2·10⁹, the 7.5 µm design's three curves would cost
//!   ≈ 23 s of CPU in release, where its rows take 2 s; docs/wave.md);
//! * hexagonal and round holes: the scalar BPM of one hole.
//!
//! A geometric design (every wavelength at Fresnel number a²/(λH) ≥ [`wave::NF_GEOMETRIC`])
//! gets no figure, only the one-line note of [`geometric_note`]. The curves carry their data
//! as `data-points` (θ in degrees, T), as the other charts do, so tests read them back. A
//! wavelength whose grid would cost more than [`FIGURE_WORK`] point-steps is left out of the
//! figure and named in the caption (`soller wave` gives its curve).

use crate::design::Design;
use crate::optics::OpticsError;
use crate::report::svg::{Axis, Chart, Series};
use crate::units::{format_length, round_sig};
use crate::wave::{self, Hole, Regime};

/// Angles per curve.
pub const FIGURE_ANGLES: usize = 41;
/// Largest grid (transverse points × steps) per propagation the figure simulates.
pub const FIGURE_WORK: f64 = 1.0e6;
/// Angles per RCWA curve (θ = 0 and [`wave::SEARCH_ANGLES`] more: the work the rows' bound
/// allows).
pub const FIGURE_RCWA_ANGLES: usize = wave::SEARCH_ANGLES + 1;
/// Largest [`wave::lattice_work`] (Σ dim³ of the RCWA's eigenproblems for θ = 0 and
/// [`wave::SEARCH_ANGLES`] angles) one wavelength's RCWA curve of the figure runs: ≈ 1 s of
/// one core in a release build (see the module doc).
pub const FIGURE_RCWA_WORK: f64 = 1.0e8;

/// The figure: its SVG and its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveFigure {
    /// The chart.
    pub svg: String,
    /// The caption (wall index, approximation, wavelengths left out).
    pub caption: String,
}

/// The angles of the figure, degrees: 0 to θmax in [`FIGURE_ANGLES`] steps, θmax the larger
/// of 3× the geometric FWHM and 40°, at most 85°.
pub fn figure_angles_deg(hole: f64, height: f64) -> Vec<f64> {
    let geo = wave::geometric_fwhm_rad(hole, height).to_degrees();
    let max = (3.0 * geo).clamp(40.0, 85.0);
    (0..FIGURE_ANGLES)
        .map(|i| max * i as f64 / (FIGURE_ANGLES - 1) as f64)
        .collect()
}

/// The one-line note for a geometric design, or `None` when some wavelength is not geometric.
pub fn geometric_note(design: &Design) -> Option<String> {
    let c = &design.collimator;
    let a = c.hole_width();
    let nf_min = wave::min_fresnel_number(a, c.height, &design.optics.wavelengths);
    (wave::regime(nf_min) == Regime::Geometric).then(|| {
        format!(
            "Wave optics: the Fresnel number a²/(λH) is at least {} at every wavelength (geometric regime from {}), so the scalar wave model agrees with Eq. 1–6 to a few per cent; no T(θ) figure is drawn.",
            round_sig(nf_min, 3),
            wave::NF_GEOMETRIC
        )
    })
}

/// The T(θ) figure of a design that is not geometric at some wavelength; `None` for a
/// geometric design, or when no wavelength's grid fits [`FIGURE_WORK`] (then the note beside
/// says so). The notes go to the report's assumptions.
pub fn figure(design: &Design) -> Result<(Option<WaveFigure>, Vec<String>), OpticsError> {
    let c = &design.collimator;
    let a = c.hole_width();
    let h = c.height;
    let wall = design.optics.wall_index;
    let angles = figure_angles_deg(a, h);
    let rad: Vec<f64> = angles.iter().map(|t| t.to_radians()).collect();
    let mut series = Vec::new();
    let mut skipped = Vec::new();
    let mut drawn = Vec::new();
    let mut rcwa_skipped: Vec<(f64, wave::Method)> = Vec::new();
    let mut unconverged: Vec<String> = Vec::new();
    let mut methods: Vec<&'static str> = Vec::new();
    for (k, &l) in design.optics.wavelengths.iter().enumerate() {
        let nf = wave::fresnel_number(a, h, l);
        let regime = wave::regime(nf);
        if regime == Regime::Geometric {
            continue;
        }
        let method = crate::optics::row_method(c.pitch, c.hole_shape(), l);
        if method != wave::Method::Bpm {
            if wave::lattice_work(method, c.pitch, l) > FIGURE_RCWA_WORK {
                rcwa_skipped.push((l, method));
                continue;
            }
            let max = *angles.last().unwrap_or(&40.0);
            let deg: Vec<f64> = (0..FIGURE_RCWA_ANGLES)
                .map(|i| max * i as f64 / (FIGURE_RCWA_ANGLES - 1) as f64)
                .collect();
            let r: Vec<f64> = deg.iter().map(|t| t.to_radians()).collect();
            let (curve, open) = match method {
                wave::Method::Rcwa => {
                    let g = wave::SquareLattice::new(c.pitch, a, h, l, wall)?;
                    (wave::curve_2d(&g, &r, None)?, g.open_fraction())
                }
                _ => {
                    let g = wave::Lamellar::new(c.pitch, a, h, l, wall)?;
                    (wave::curve_1d(&g, &r, None)?, g.open_fraction())
                }
            };
            let ok: Vec<&wave::CurvePoint> = curve.points.iter().filter(|q| q.converged).collect();
            if ok.len() < curve.points.len() {
                unconverged.push(format!("{} nm", round_sig(l * 1e6, 6)));
            }
            let nm = round_sig(l * 1e6, 6);
            for (kind, get, dashed) in [
                (
                    "wave",
                    (|q: &wave::CurvePoint| q.transmission) as fn(&wave::CurvePoint) -> f64,
                    false,
                ),
                ("wave-s", |q: &wave::CurvePoint| q.transmission_s, true),
                ("wave-p", |q: &wave::CurvePoint| q.transmission_p, true),
            ] {
                let pol = match kind {
                    "wave" => "unpolarised",
                    "wave-s" => "s",
                    _ => "p",
                };
                series.push(Series {
                    name: format!(
                        "{}, {pol}, λ = {nm} nm ({}, N_F = {}, {} orders)",
                        method.as_str(),
                        regime.as_str(),
                        round_sig(nf, 3),
                        curve.orders
                    ),
                    points: ok
                        .iter()
                        .map(|q| (q.theta.to_degrees(), get(q) / open))
                        .collect(),
                    colour: (k + 1) % 6,
                    dashed,
                    data: vec![
                        ("wavelength-nm".into(), nm.to_string()),
                        ("kind".into(), kind.into()),
                        ("method".into(), method.as_str().into()),
                    ],
                });
            }
            methods.push(method.as_str());
            drawn.push(l);
            continue;
        }
        let hole = Hole::new(a, h, l, wall)?;
        let grid = match wave::Grid::auto(&hole) {
            Ok(g) if ((g.points * g.steps) as f64) <= FIGURE_WORK => g,
            Ok(_) | Err(wave::WaveError::GridTooLarge { .. }) => {
                skipped.push(format!("{} nm", round_sig(l * 1e6, 6)));
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        let t = wave::transmission_curve_on(&hole, &grid, &rad)?;
        series.push(Series {
            name: format!(
                "wave, λ = {} nm ({}, N_F = {})",
                round_sig(l * 1e6, 6),
                regime.as_str(),
                round_sig(nf, 3)
            ),
            points: angles.iter().copied().zip(t).collect(),
            colour: (k + 1) % 6,
            dashed: false,
            data: vec![
                ("wavelength-nm".into(), round_sig(l * 1e6, 6).to_string()),
                ("kind".into(), "wave".into()),
                ("method".into(), "bpm".into()),
            ],
        });
        methods.push("bpm");
        drawn.push(l);
    }
    let rcwa_note = (!rcwa_skipped.is_empty()).then(|| {
        let cmds: Vec<String> = rcwa_skipped
            .iter()
            .map(|(l, m)| {
                format!(
                    "`soller wave --hole {}um --height {}um --wavelength {}nm --wall-index {wall} --pitch {}um --method {}`",
                    round_sig(a * 1e3, 6),
                    round_sig(h * 1e3, 6),
                    round_sig(l * 1e6, 6),
                    round_sig(c.pitch * 1e3, 6),
                    m.as_str()
                )
            })
            .collect();
        format!(
            "Wave optics: the lattice's RCWA (the model of the optics rows) is above the report figure's cost bound ({FIGURE_RCWA_WORK:e} Σ dim³) at λ = {}, so no T(θ) curve is drawn there (the single-hole BPM is not drawn in its place); {} gives the curve.",
            rcwa_skipped
                .iter()
                .map(|(l, _)| format!("{} nm", round_sig(l * 1e6, 6)))
                .collect::<Vec<_>>()
                .join(", "),
            cmds.join(", ")
        )
    });
    if drawn.is_empty() {
        let mut notes: Vec<String> = rcwa_note.into_iter().collect();
        if !skipped.is_empty() {
            notes.push(format!(
                "Wave optics: the design is not geometric at λ = {}, but the wave grid exceeds the report's {FIGURE_WORK:e} point-steps, so no T(θ) figure is drawn; `soller wave --hole {}um --height {}um --wavelength …` gives the curve.",
                skipped.join(", "),
                round_sig(a * 1e3, 6),
                round_sig(h * 1e3, 6)
            ));
        }
        return Ok((None, notes));
    }
    series.push(Series {
        name: "geometric T_geo = max(0, 1 − H·tan θ/a)".into(),
        points: angles
            .iter()
            .map(|&t| (t, wave::transmission_geometric(a, h, t.to_radians())))
            .collect(),
        colour: 0,
        dashed: true,
        data: vec![("kind".into(), "geometric".into())],
    });
    let top = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(1.0, f64::max);
    let mut ch = Chart::new(
        "fig-wave-svg",
        if methods.iter().all(|m| *m == "bpm") {
            "Angular transmission of one hole: wave model against geometry"
        } else {
            "Angular transmission per hole of the lattice: RCWA against geometry"
        },
        Axis::nice(
            0.0,
            *angles.last().unwrap_or(&40.0),
            "incidence angle θ (deg)",
        ),
        Axis::nice(0.0, top, "transmission T (power out / power in)"),
    );
    ch.series = series;
    let model = if methods.iter().all(|m| *m == "bpm") {
        format!(
            "T(θ) of one {} × {} hole (a slit along one axis; square holes are separable, so the 2D response is T(θx)·T(θy)) from the split-step angular-spectrum beam propagation of `soller wave`",
            format_length(a),
            format_length(h)
        )
    } else {
        format!(
            "T(θ) per hole of the lattice of {} holes, pitch {}, height {}, from the rigorous RCWA of `soller wave --method {}` (unpolarised, solid; s and p dashed; per-cell transmission over the open fraction; {} angles, points not converged between N and ≈ 1.5 N orders left out)",
            format_length(a),
            format_length(c.pitch),
            format_length(h),
            methods.join("/"),
            FIGURE_RCWA_ANGLES
        )
    };
    let mut extra = String::new();
    if !unconverged.is_empty() {
        extra.push_str(&format!(
            " Some RCWA points did not converge at λ = {} and are not drawn.",
            unconverged.join(", ")
        ));
    }
    if let Some(n) = &rcwa_note {
        extra.push(' ');
        extra.push_str(n);
    }
    if !skipped.is_empty() {
        extra.push_str(&format!(
            " Not drawn (grid above {FIGURE_WORK:e} point-steps, run `soller wave --hole {}um --height {}um`): λ = {}.",
            round_sig(a * 1e3, 6),
            round_sig(h * 1e3, 6),
            skipped.join(", ")
        ));
    }
    let caption = format!(
        "{model}, walls n + iκ = {}, at every wavelength where the design is not geometric; dashed grey: the geometric T_geo, whose FWHM is 2·atan(a/(2H)) = {}°. The PSF figure uses the single-hole BPM response mapped to the distance.{extra}",
        wall,
        round_sig(wave::geometric_fwhm_rad(a, h).to_degrees(), 4),
    );
    Ok((
        Some(WaveFigure {
            svg: ch.render(),
            caption,
        }),
        Vec::new(),
    ))
}
