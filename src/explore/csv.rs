//! The rows of an exploration as CSV.
//!
//! # Design
//!
//! One header line with the units in the column names (one blur column per distance, three
//! columns per process), then one line per row; numbers in shortest round-trip form, absent
//! values empty. Written to any `impl Write`; the command stages the file.

use std::io::Write;

use super::{Exploration, ExploreError};

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// Writes the rows as CSV: one header line (units in the column names), one line per row,
/// numbers in shortest round-trip form; fabrication as `pass_<process>`,
/// `binding_<process>`, `margin_<process>` columns.
pub fn write_csv(e: &Exploration, mut out: impl Write) -> Result<(), ExploreError> {
    let mut head = vec![
        "index".to_string(),
        "height_mm".into(),
        "pitch_mm".into(),
        "wall_mm".into(),
        "hole_mm".into(),
        "bend_radius_mm".into(),
        "alpha_deg".into(),
        "alpha_flat_deg".into(),
        "fov_deg".into(),
        "light_gathering".into(),
    ];
    let distances: Vec<f64> = e
        .rows
        .first()
        .map(|r| r.blur.iter().map(|b| b.distance_mm).collect())
        .unwrap_or_default();
    for d in &distances {
        head.push(format!("blur_mm_at_{d}mm"));
    }
    head.extend([
        "wavelength_nm".into(),
        "diffraction_ok".into(),
        "fresnel_number".into(),
        "wave_regime".into(),
        "wave_transmission_normal".into(),
        "wave_fwhm_deg".into(),
        "wave_source".into(),
        "holes".into(),
    ]);
    for p in &e.processes {
        head.push(format!("pass_{p}"));
        head.push(format!("binding_{p}"));
        head.push(format!("margin_{p}"));
    }
    head.extend(["passes".into(), "pareto".into()]);
    let io = ExploreError::Io;
    writeln!(out, "{}", head.join(",")).map_err(io)?;
    for r in &e.rows {
        let mut f = vec![
            r.index.to_string(),
            format!("{}", r.height_mm),
            format!("{}", r.pitch_mm),
            format!("{}", r.wall_mm),
            format!("{}", r.hole_mm),
            opt(r.bend_radius_mm),
            format!("{}", r.alpha_deg),
            format!("{}", r.alpha_flat_deg),
            format!("{}", r.fov_deg),
            format!("{}", r.light_gathering),
        ];
        for b in &r.blur {
            f.push(format!("{}", b.diameter_mm));
        }
        f.push(format!("{}", r.wavelength_nm));
        f.push(r.diffraction_ok.to_string());
        match &r.wave {
            Some(w) => {
                f.push(format!("{}", w.fresnel_number));
                f.push(w.regime.as_str().to_string());
                f.push(format!("{}", w.transmission_normal));
                f.push(opt(w.acceptance_fwhm_deg));
                f.push(w.source.to_string());
            }
            None => f.extend(std::iter::repeat_n(String::new(), 5)),
        }
        f.push(r.holes.to_string());
        for c in &r.fabrication {
            f.push(c.pass.to_string());
            f.push(c.binding_limit.to_string());
            f.push(format!("{}", c.margin));
        }
        f.push(r.passes.to_string());
        f.push(r.pareto.to_string());
        writeln!(out, "{}", f.join(",")).map_err(io)?;
    }
    Ok(())
}
