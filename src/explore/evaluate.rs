//! The evaluation of the grid: one [`Row`] per computable point, the others skipped with the
//! reason.
//!
//! # Design
//!
//! Points are enumerated in mixed radix, the last range fastest. Each point re-solves the
//! solved dimension from its α and recomputes α by Eq. 1 and the closed-form optics; an
//! undefined point becomes a [`Skipped`] instead of a row with NaN. The hole counts come
//! afterwards, one layout per distinct (w, g) in parallel, then the wave column, then each
//! point's verdicts from [`crate::verdict::assess`] on its own collimator (the one verdict
//! every command reads), then the Pareto front (see the `explore` module doc).

use std::collections::HashMap;

use rayon::prelude::*;

use crate::geometry::lattice::CellLattice;
use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::model::{Collimator, Outline};
use crate::optics;
use crate::solve;
use crate::units;

use super::wave_column::{WavePlan, fill_wave};
use super::{
    Blur, Dim, Exploration, ExploreError, FabCell, Range, Row, Skipped, Spec, Units, Varied,
    check_spec, pareto_front,
};

fn output_value(dim: Dim, v: f64) -> f64 {
    if dim == Dim::Wavelength { v * 1e6 } else { v }
}

/// The number of holes `soller build` places for these pitch and wall (no meshing).
pub fn hole_count(c: &Collimator, pitch: f64, wall: f64, chord_tolerance: f64) -> u64 {
    let outline = match c.outline {
        Outline::Rectangle { width, depth } => OutlinePolygon::rectangle(width, depth, pitch),
        Outline::Circle { diameter } => {
            OutlinePolygon::circle(diameter, chord_tolerance.min(c.border / 2.0))
        }
    };
    let lattice = CellLattice {
        kind: c.lattice,
        pitch,
        hole: pitch - wall,
        origin: [0.0, 0.0],
    };
    Layout::place(lattice, &outline, c.border).holes
}

struct Point {
    height: f64,
    pitch: f64,
    wall: f64,
    alpha_deg: f64,
    bend_radius: Option<f64>,
    wavelength: f64,
}

/// Explores the grid: one [`Row`] per computable point, the others in `skipped`. The same as
/// [`plan`], then [`finish_rows`] over every row, then [`assemble`] (which a distributed
/// sweep runs with the rows finished in parts elsewhere).
pub fn explore(spec: &Spec) -> Result<Exploration, ExploreError> {
    let planned = plan(spec)?;
    let rows = finish_rows(spec, &planned, 0..planned.rows.len())?;
    assemble(spec, planned, rows)
}

/// The grid laid out by [`plan`]: each point's closed-form row, not yet finished (no hole
/// count, wave column or verdicts), or the reason it is skipped, and the grid-wide wave plan.
#[derive(Debug, Clone)]
pub struct Planned {
    values: Vec<Vec<f64>>,
    presets: Vec<&'static str>,
    first_distance: Option<f64>,
    rows: Vec<Row>,
    skipped: Vec<Skipped>,
    wave: WavePlan,
}

impl Planned {
    /// The number of rows (computable points) to finish.
    pub fn rows(&self) -> usize {
        self.rows.len()
    }
}

/// Lays out the grid: cheap (closed-form figures only) and deterministic, so that every
/// worker of a distributed sweep plans the same grid and finishes its own part of it.
pub fn plan(spec: &Spec) -> Result<Planned, ExploreError> {
    check_spec(spec)?;
    let c = &spec.collimator;
    let values: Vec<Vec<f64>> = spec.vary.iter().map(Range::values).collect();
    let n: usize = values.iter().map(Vec::len).product();
    let presets: Vec<&'static str> = match &spec.process {
        Some(p) => vec![p.preset.key()],
        None => crate::fab::PRESETS.iter().map(|p| p.key()).collect(),
    };
    let base_wavelength = spec
        .optics
        .wavelengths
        .iter()
        .copied()
        .fold(f64::NAN, f64::max);
    let first_distance = spec.optics.distances.first().copied();
    let width = c.outline.bend_width();
    let mut rows = Vec::with_capacity(n);
    let mut skipped = Vec::new();
    let mut at = vec![0usize; values.len()];
    for index in 0..n {
        // Mixed-radix digits, last range fastest.
        let mut rem = index;
        for d in (0..values.len()).rev() {
            at[d] = rem % values[d].len();
            rem /= values[d].len();
        }
        let mut p = Point {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            alpha_deg: c.alpha_deg,
            bend_radius: c.bend_radius,
            wavelength: base_wavelength,
        };
        for (d, r) in spec.vary.iter().enumerate() {
            let v = values[d][at[d]];
            match r.dim {
                Dim::Alpha => p.alpha_deg = v,
                Dim::Height => p.height = v,
                Dim::Pitch => p.pitch = v,
                Dim::Wall => p.wall = v,
                Dim::BendRadius => p.bend_radius = Some(v),
                Dim::Wavelength => p.wavelength = v,
            }
        }
        let point_values = || {
            spec.vary
                .iter()
                .enumerate()
                .map(|(d, r)| output_value(r.dim, values[d][at[d]]))
                .collect()
        };
        match row(spec, &p, index, width) {
            Ok(r) => rows.push(r),
            Err(reason) => skipped.push(Skipped {
                index,
                values: point_values(),
                reason,
            }),
        }
    }
    let wave = WavePlan::new(&rows, spec);
    Ok(Planned {
        values,
        presets,
        first_distance,
        rows,
        skipped,
        wave,
    })
}

/// Finishes the rows `range` (indices into the planned rows, not grid indices): their hole
/// counts (one row-wise layout per distinct (w, g), in parallel), the wave column as the
/// grid-wide plan decides, and each point's verdicts from [`crate::verdict::assess`]. The
/// result does not depend on how the rows are split.
pub fn finish_rows(
    spec: &Spec,
    planned: &Planned,
    range: std::ops::Range<usize>,
) -> Result<Vec<Row>, ExploreError> {
    let c = &spec.collimator;
    let presets = &planned.presets;
    let Some(part) = planned.rows.get(range.clone()) else {
        return Err(ExploreError::Input(crate::model::InputError::new(
            "rows",
            format!("{}..{}", range.start, range.end),
            format!("must lie within the {} planned rows", planned.rows.len()),
        )));
    };
    let mut rows = part.to_vec();
    let mut keys: Vec<(u64, u64)> = rows
        .iter()
        .map(|r| (r.pitch_mm.to_bits(), r.wall_mm.to_bits()))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    let counts: HashMap<(u64, u64), u64> = keys
        .par_iter()
        .map(|&(w, g)| {
            let n = hole_count(
                c,
                f64::from_bits(w),
                f64::from_bits(g),
                spec.chord_tolerance,
            );
            ((w, g), n)
        })
        .collect();
    for r in &mut rows {
        r.holes = counts
            .get(&(r.pitch_mm.to_bits(), r.wall_mm.to_bits()))
            .copied()
            .unwrap_or(0);
    }
    let samples = fill_wave(&mut rows, spec, &planned.wave)?;
    rows.par_iter_mut().zip(samples).for_each(|(r, wave)| {
        let point = Collimator {
            height: r.height_mm,
            pitch: r.pitch_mm,
            wall: r.wall_mm,
            alpha_deg: r.alpha_deg,
            bend_radius: r.bend_radius_mm,
            ..c.clone()
        };
        let a = crate::verdict::assess(
            &point,
            spec.process.as_ref(),
            &spec.two_photon,
            r.light_gathering,
            &wave,
        );
        let a = a.verdicts;
        r.fabrication = a
            .processes
            .iter()
            .filter(|v| presets.contains(&v.process))
            .map(|v| FabCell {
                process: v.process.to_string(),
                pass: v.pass,
                binding_limit: v.binding.to_string(),
                margin: v.margin,
            })
            .collect();
        r.fabricable = a.fabricable;
        r.collimation = a.collimation;
        r.light_gathering_effective = a.light_gathering_effective;
        r.passes = a.passes;
    });
    Ok(rows)
}

/// Puts the finished rows of every part (in any order) together with the plan: the Pareto
/// front over all of them, and the exploration as `explore.json` holds it. Refuses rows that
/// are not exactly the planned ones.
pub fn assemble(
    spec: &Spec,
    planned: Planned,
    mut rows: Vec<Row>,
) -> Result<Exploration, ExploreError> {
    rows.sort_by_key(|r| r.index);
    let same = rows.len() == planned.rows.len()
        && rows
            .iter()
            .zip(&planned.rows)
            .all(|(a, b)| a.index == b.index);
    if !same {
        return Err(ExploreError::Input(crate::model::InputError::new(
            "rows",
            format!("{} rows", rows.len()),
            format!("must be the {} planned rows, each once", planned.rows.len()),
        )));
    }
    let Planned {
        values,
        presets,
        first_distance,
        skipped,
        ..
    } = planned;
    let front = pareto_front(
        &rows
            .iter()
            .map(|r| {
                let b = r.blur.first().map_or(0.0, |b| b.diameter_mm);
                let l = r.light_gathering_effective.unwrap_or(0.0);
                (r.passes && r.holes > 0, l, b)
            })
            .collect::<Vec<_>>(),
    );
    for (r, f) in rows.iter_mut().zip(front) {
        r.pareto = f;
    }
    Ok(Exploration {
        varied: spec
            .vary
            .iter()
            .zip(&values)
            .map(|(r, v)| Varied {
                name: r.dim.key(),
                column: r.dim.column(),
                unit: r.dim.unit(),
                values: v.iter().map(|&x| output_value(r.dim, x)).collect(),
                log: r.log,
            })
            .collect(),
        solved: spec.solved.map(Dim::key),
        processes: presets,
        pareto_distance_mm: first_distance.unwrap_or(0.0),
        rows,
        skipped,
        units: Units {
            length: "mm",
            angle: "deg",
            wavelength: "nm",
        },
    })
}

fn row(spec: &Spec, p: &Point, index: usize, width: f64) -> Result<Row, String> {
    let c = &spec.collimator;
    let kappa = p.bend_radius.map_or(0.0, |r| 1.0 / r);
    let (mut h, mut w, mut g) = (p.height, p.pitch, p.wall);
    if let Some(s) = spec.solved {
        let target = p.alpha_deg.to_radians();
        match s {
            Dim::Height => {
                let a = optics::hole_width(w, g).map_err(|e| e.to_string())?;
                h = solve::height_for_alpha(target, a, kappa).map_err(|e| e.to_string())?;
            }
            Dim::Pitch => {
                let a = solve::hole_for_alpha(target, h, kappa).map_err(|e| e.to_string())?;
                w = a + g;
            }
            Dim::Wall => {
                let a = solve::hole_for_alpha(target, h, kappa).map_err(|e| e.to_string())?;
                g = w - a;
                if g <= 0.0 {
                    return Err(format!(
                        "the hole a = {} for α = {}° leaves no wall in the pitch {}",
                        units::format_length(a),
                        units::sig(p.alpha_deg, 6),
                        units::format_length(w)
                    ));
                }
            }
            _ => {}
        }
    }
    let a = optics::hole_width(w, g).map_err(|e| e.to_string())?;
    let alpha = optics::alpha_rad(h, a, kappa).map_err(|e| e.to_string())?;
    let beta = optics::beta_rad(width, kappa);
    if beta.abs() >= 2.0 * std::f64::consts::PI {
        return Err(format!(
            "the width {} wraps more than a full turn at r = {}",
            units::format_length(width),
            units::format_length(1.0 / kappa)
        ));
    }
    let na = optics::numerical_aperture(alpha);
    let f = optics::transmission_1d(w, g);
    let mut blur = Vec::with_capacity(spec.optics.distances.len());
    for &d in &spec.optics.distances {
        if d <= h {
            return Err(format!(
                "the distance {} does not exceed the height {}",
                units::format_length(d),
                units::format_length(h)
            ));
        }
        blur.push(Blur {
            distance_mm: d,
            diameter_mm: optics::blur_diameter(alpha, d),
            fwhm_mm: optics::blur_fwhm(alpha, d),
        });
    }
    let shape = c.lattice.hole_shape();
    let diffraction_ok = !p.wavelength.is_finite()
        || (a > optics::paper_cutoff(p.wavelength) && a > optics::mode_cutoff(p.wavelength, shape));
    // Filled in by `explore` from one layout per distinct (w, g), counted in parallel.
    let holes = 0;
    let alpha_deg = alpha.to_degrees();
    let l = optics::light_gathering(na, f);
    if !(alpha_deg.is_finite() && l.is_finite() && blur.iter().all(|b| b.diameter_mm.is_finite())) {
        return Err("a figure is not finite at this point".into());
    }
    Ok(Row {
        index,
        height_mm: h,
        pitch_mm: w,
        wall_mm: g,
        hole_mm: a,
        bend_radius_mm: p.bend_radius,
        alpha_deg,
        alpha_flat_deg: optics::alpha_flat_rad(h, a).to_degrees(),
        fov_deg: optics::fov_rad(alpha, beta).to_degrees(),
        light_gathering: l,
        blur,
        wavelength_nm: if p.wavelength.is_finite() {
            p.wavelength * 1e6
        } else {
            0.0
        },
        diffraction_ok,
        wave: None,
        holes,
        // Filled in by `explore` from the point's assessment.
        fabrication: Vec::new(),
        fabricable: false,
        collimation: crate::verdict::Collimation::Unverified,
        light_gathering_effective: None,
        passes: false,
        pareto: false,
    })
}
