//! The report's wave-optics figure: the angular transmission T(θ) of one hole from the
//! scalar wave model ([`crate::wave`]), one curve per wavelength at which the design is not
//! geometric, against the geometric T_geo(θ) = max(0, 1 − H·tan θ/a).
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
    for (k, &l) in design.optics.wavelengths.iter().enumerate() {
        let nf = wave::fresnel_number(a, h, l);
        let regime = wave::regime(nf);
        if regime == Regime::Geometric {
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
            ],
        });
        drawn.push(l);
    }
    if drawn.is_empty() {
        let notes = if skipped.is_empty() {
            Vec::new()
        } else {
            vec![format!(
                "Wave optics: the design is not geometric at λ = {}, but the wave grid exceeds the report's {FIGURE_WORK:e} point-steps, so no T(θ) figure is drawn; `soller wave --hole {}um --height {}um --wavelength …` gives the curve.",
                skipped.join(", "),
                round_sig(a * 1e3, 6),
                round_sig(h * 1e3, 6)
            )]
        };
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
        "Angular transmission of one hole: wave model against geometry",
        Axis::nice(
            0.0,
            *angles.last().unwrap_or(&40.0),
            "incidence angle θ (deg)",
        ),
        Axis::nice(0.0, top, "transmission T (power out / power in)"),
    );
    ch.series = series;
    let caption = format!(
        "T(θ) of one {} × {} hole (a slit along one axis; square holes are separable, so the 2D response is T(θx)·T(θy)) from the split-step angular-spectrum beam propagation of `soller wave`, walls n + iκ = {}, at every wavelength where the design is not geometric; dashed: the geometric T_geo, whose FWHM is 2·atan(a/(2H)) = {}°. The PSF figure uses this response mapped to the distance.{}",
        format_length(a),
        format_length(h),
        wall,
        round_sig(wave::geometric_fwhm_rad(a, h).to_degrees(), 4),
        if skipped.is_empty() {
            String::new()
        } else {
            format!(
                " Not drawn (grid above {FIGURE_WORK:e} point-steps, run `soller wave --hole {}um --height {}um`): λ = {}.",
                round_sig(a * 1e3, 6),
                round_sig(h * 1e3, 6),
                skipped.join(", ")
            )
        }
    );
    Ok((
        Some(WaveFigure {
            svg: ch.render(),
            caption,
        }),
        Vec::new(),
    ))
}
