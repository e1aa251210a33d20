//! `radon_sampling.svg`: the sampled lines as points of Radon space.
//!
//! A scatter plot with θ (degrees, 0–180) across and s (mm, ±A/√2, the range of lines that
//! meet the sensing square) up, one circle per measurement coloured by edge, with axes, ticks
//! and a legend. Each aperture's fan of lines through its neck traces a short curve
//! `s = x_n·cos θ + y_n·sin θ`, so the plot shows at a glance which parts of Radon space the
//! film samples and where the gaps are. Coordinates are written with fixed decimals, so the
//! file is deterministic.

use std::fmt::Write as _;

use super::xml::escape as xml_escape;
use crate::lc::cut::EDGE_NAMES;
use crate::lc::fibres::Measurement;

/// Colours of the four edges (bottom, right, top, left).
pub const EDGE_COLOURS: [&str; 4] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];

/// The scatter plot (see the module docs). `half` is A/2 in mm.
pub fn radon_svg(ms: &[Measurement], half: f64, name: &str) -> String {
    let (w, h) = (900.0, 560.0);
    let (left, right, top, bottom) = (70.0, 150.0, 40.0, 60.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let smax = half * std::f64::consts::SQRT_2;
    let x = |theta: f64| left + theta / 180.0 * pw;
    let y = |s: f64| top + (smax - s) / (2.0 * smax) * ph;
    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(
        o,
        "<title>{}: Radon sampling, {} measurements</title>",
        xml_escape(name),
        ms.len()
    );
    let _ = writeln!(
        o,
        "<desc>Each point is one measurement's sampled line x cos(theta) + y sin(theta) = s in image coordinates (mm, origin at the sensing-area centre, y up). theta in degrees, s in mm.</desc>"
    );
    let _ = writeln!(
        o,
        r#"<rect x="0" y="0" width="{w}" height="{h}" fill="white"/>"#
    );
    // Frame, grid and ticks.
    let _ = writeln!(
        o,
        r##"<g id="axes" stroke="#000" stroke-width="1" fill="none">"##
    );
    let _ = writeln!(
        o,
        r#"<rect x="{left:.2}" y="{top:.2}" width="{pw:.2}" height="{ph:.2}"/>"#
    );
    let _ = writeln!(o, "</g>");
    let _ = writeln!(o, r##"<g id="grid" stroke="#ccc" stroke-width="0.5">"##);
    for t in (0..=180).step_by(30) {
        let xt = x(t as f64);
        let _ = writeln!(
            o,
            r#"<line x1="{xt:.2}" y1="{top:.2}" x2="{xt:.2}" y2="{:.2}"/>"#,
            top + ph
        );
    }
    let step = nice_step(smax);
    let k = (smax / step).floor() as i64;
    for i in -k..=k {
        let yt = y(i as f64 * step);
        let _ = writeln!(
            o,
            r#"<line x1="{left:.2}" y1="{yt:.2}" x2="{:.2}" y2="{yt:.2}"/>"#,
            left + pw
        );
    }
    let _ = writeln!(o, "</g>");
    let _ = writeln!(o, r##"<g id="labels" fill="#000">"##);
    for t in (0..=180).step_by(30) {
        let _ = writeln!(
            o,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{t}</text>"#,
            x(t as f64),
            top + ph + 18.0
        );
    }
    for i in -k..=k {
        let _ = writeln!(
            o,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
            left - 6.0,
            y(i as f64 * step) + 4.0,
            i as f64 * step
        );
    }
    let _ = writeln!(
        o,
        r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">θ (deg)</text>"#,
        left + pw / 2.0,
        h - 15.0
    );
    let _ = writeln!(
        o,
        r#"<text x="18" y="{:.2}" text-anchor="middle" transform="rotate(-90 18 {:.2})">s (mm)</text>"#,
        top + ph / 2.0,
        top + ph / 2.0
    );
    for (e, name) in EDGE_NAMES.iter().enumerate() {
        let ly = top + 20.0 + 20.0 * e as f64;
        let _ = writeln!(
            o,
            r#"<circle cx="{:.2}" cy="{:.2}" r="4" fill="{}"/><text x="{:.2}" y="{:.2}">edge {e} ({name})</text>"#,
            left + pw + 20.0,
            ly,
            EDGE_COLOURS[e],
            left + pw + 30.0,
            ly + 4.0
        );
    }
    let _ = writeln!(o, "</g>");
    let _ = writeln!(o, r#"<g id="samples" stroke="none" fill-opacity="0.8">"#);
    for m in ms {
        let _ = writeln!(
            o,
            r#"<circle cx="{:.3}" cy="{:.3}" r="1.2" fill="{}"/>"#,
            x(m.theta_deg),
            y(m.s_mm),
            EDGE_COLOURS[m.edge]
        );
    }
    let _ = writeln!(o, "</g>");
    let _ = writeln!(o, "</svg>");
    o
}

/// A tick step of 1, 2 or 5 × 10ⁿ giving about four ticks on each side of zero.
fn nice_step(range: f64) -> f64 {
    let raw = range / 4.0;
    let e = 10f64.powf(raw.log10().floor());
    let m = raw / e;
    let f = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    f * e
}
