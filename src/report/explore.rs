//! `explore.html`: the exploration as one self-contained page in the report's style.
//!
//! Three parts: light gathering L against blur at the first distance (every point: the
//! Pareto front orange, joined by a line, passing points off it light blue, failing points
//! grey, with a legend), α as a heat map over the first two varied dimensions (the first
//! varied value of any third; evenly spaced ticks, a colour bar), and a table of the Pareto
//! points, each with the command that builds it, its path quoted for a POSIX shell
//! ([`shell_quote`]) so that it runs as pasted.
//!
//! Written as SVG text directly, like [`super::svg`] (whose axes and tick rules it uses):
//! every drawn point carries its data (`data-l`, `data-b`, `data-index`), and each plot
//! group its calibration (`data-x-domain`, `data-x-range`, …), so tests read the figure back.

use std::fmt::Write;

use super::svg::{Axis, esc, num, px};
use crate::explore::Exploration;
use crate::units;

/// One Pareto point's build recipe: the row index, the design file written for it, and the
/// command that builds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Recipe {
    /// Row index (the `index` column).
    pub index: usize,
    /// Path of the design file, unquoted.
    pub design: String,
    /// The `soller build …` command, with the design path unquoted; the page quotes it
    /// ([`Recipe::shell_command`]).
    pub command: String,
}

impl Recipe {
    /// The command as a POSIX shell runs it when pasted: `command` with its trailing design
    /// path [`shell_quote`]d (a path with spaces stays one argument). A command that does not
    /// end with the design path is returned unchanged.
    pub fn shell_command(&self) -> String {
        match self.command.strip_suffix(&self.design) {
            Some(head) if !self.design.is_empty() => format!("{head}{}", shell_quote(&self.design)),
            _ => self.command.clone(),
        }
    }
}

/// One word for a POSIX shell: `s` itself when it holds only characters no shell treats
/// specially (letters, digits and `_ @ % + = : , . / -`), else `s` in single quotes, each
/// `'` written `'\''`. The empty string is `''`.
pub fn shell_quote(s: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_@%+=:,./-".contains(c);
    if !s.is_empty() && s.chars().all(plain) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

const STYLE: &str = ":root { --ink: #1a1a1a; --muted: #5a5a5a; --rule: #d0d0d0; --pass: #1b7a3a; --fail: #b3261e; --accent: #0072B2; }
* { box-sizing: border-box; }
body { font-family: Helvetica, Arial, sans-serif; color: var(--ink); margin: 0 auto; max-width: 1100px; padding: 24px 32px 48px; line-height: 1.45; font-size: 14px; background: #ffffff; }
header { border-bottom: 3px solid var(--accent); margin-bottom: 16px; padding-bottom: 8px; }
h1 { font-size: 24px; margin: 0 0 4px; }
h2 { font-size: 18px; margin: 28px 0 8px; border-bottom: 1px solid var(--rule); padding-bottom: 4px; }
.headline, .note { color: var(--muted); }
.note { font-size: 12px; }
table { border-collapse: collapse; width: 100%; margin: 6px 0 12px; font-size: 13px; }
th, td { border-bottom: 1px solid var(--rule); padding: 4px 8px; text-align: left; vertical-align: top; }
th { background: #f3f5f7; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
figure { margin: 16px 0; padding: 8px; border: 1px solid var(--rule); }
figure svg { display: block; max-width: 100%; height: auto; margin: 0 auto; }
figcaption { font-size: 12.5px; color: var(--muted); margin-top: 6px; }
code { font-family: \"DejaVu Sans Mono\", Menlo, Consolas, monospace; font-size: 12px; }
@media print { body { max-width: none; padding: 0; font-size: 11px; } figure, table, tr { break-inside: avoid; } }";

const W: f64 = 720.0;
const H: f64 = 440.0;
const ML: f64 = 80.0;
const MR: f64 = 24.0;
const MT: f64 = 20.0;
const MB: f64 = 56.0;

fn map(v: f64, a: &Axis, lo: f64, hi: f64) -> f64 {
    if a.max == a.min {
        return (lo + hi) / 2.0;
    }
    lo + (v - a.min) / (a.max - a.min) * (hi - lo)
}

fn axes(s: &mut String, x: &Axis, y: &Axis) {
    let (x0, x1, y0, y1) = (ML, W - MR, H - MB, MT);
    let _ = write!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#888"/>"##,
        px(x0),
        px(y1),
        px(x1 - x0),
        px(y0 - y1)
    );
    for t in x.ticks(6) {
        let p = map(t, x, x0, x1);
        let _ = write!(
            s,
            r##"<line x1="{p}" y1="{y0}" x2="{p}" y2="{}" stroke="#888"/><text x="{p}" y="{}" font-size="11" text-anchor="middle">{}</text>"##,
            px(y0 + 4.0),
            px(y0 + 17.0),
            esc(&super::svg::tick_label(t)),
            p = px(p),
            y0 = px(y0)
        );
    }
    for t in y.ticks(6) {
        let p = map(t, y, y0, y1);
        let _ = write!(
            s,
            r##"<line x1="{}" y1="{p}" x2="{x0}" y2="{p}" stroke="#888"/><text x="{}" y="{}" font-size="11" text-anchor="end">{}</text>"##,
            px(x0 - 4.0),
            px(x0 - 6.0),
            px(p + 4.0),
            esc(&super::svg::tick_label(t)),
            p = px(p),
            x0 = px(x0)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{}</text><text x="16" y="{}" font-size="12" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
        px((x0 + x1) / 2.0),
        px(H - 14.0),
        esc(&x.label),
        px((y0 + y1) / 2.0),
        px((y0 + y1) / 2.0),
        esc(&y.label)
    );
}

fn padded(lo: f64, hi: f64, label: &str) -> Axis {
    let (lo, hi) = if lo == hi {
        (
            lo - 0.5 * lo.abs().max(1e-12),
            hi + 0.5 * hi.abs().max(1e-12),
        )
    } else {
        (lo, hi)
    };
    Axis::nice(lo, hi, label)
}

/// The L-against-blur scatter with the Pareto front.
pub fn tradeoff_svg(e: &Exploration) -> String {
    let d = e.pareto_distance_mm;
    let pts: Vec<(f64, f64, bool, bool, usize)> = e
        .rows
        .iter()
        .map(|r| {
            let b = r.blur.first().map_or(0.0, |b| b.diameter_mm);
            (
                b,
                r.light_gathering,
                r.passes && r.holes > 0,
                r.pareto,
                r.index,
            )
        })
        .collect();
    let (bmin, bmax) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (lmin, lmax) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" id="explore-tradeoff" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="Helvetica, Arial, sans-serif">"#
    );
    if pts.is_empty() {
        s.push_str(r#"<text x="40" y="60">no computable point</text></svg>"#);
        return s;
    }
    let x = padded(
        0.0f64.min(bmin),
        bmax,
        &format!("blur b at {} (mm, Eq. 3)", units::format_length(d)),
    );
    let y = padded(0.0f64.min(lmin), lmax, "light gathering L (Eq. 6)");
    let _ = write!(
        s,
        r#"<g class="plot" data-x-domain="{} {}" data-x-range="{} {}" data-y-domain="{} {}" data-y-range="{} {}">"#,
        num(x.min),
        num(x.max),
        px(ML),
        px(W - MR),
        num(y.min),
        num(y.max),
        px(H - MB),
        px(MT)
    );
    axes(&mut s, &x, &y);
    let mut front: Vec<&(f64, f64, bool, bool, usize)> = pts.iter().filter(|p| p.3).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for p in pts.iter().filter(|p| !p.3) {
        let (fill, class) = if p.2 {
            (PASS_COLOUR, "pass")
        } else {
            (FAIL_COLOUR, "fail")
        };
        let _ = write!(
            s,
            r#"<circle class="point {class}" cx="{}" cy="{}" r="2.5" fill="{fill}" data-index="{}" data-b="{}" data-l="{}"/>"#,
            px(map(p.0, &x, ML, W - MR)),
            px(map(p.1, &y, H - MB, MT)),
            p.4,
            num(p.0),
            num(p.1)
        );
    }
    if !front.is_empty() {
        let line: Vec<String> = front
            .iter()
            .map(|p| {
                format!(
                    "{},{}",
                    px(map(p.0, &x, ML, W - MR)),
                    px(map(p.1, &y, H - MB, MT))
                )
            })
            .collect();
        let _ = write!(
            s,
            r#"<polyline class="pareto-front" points="{}" fill="none" stroke="{PARETO_COLOUR}" stroke-width="1.5"/>"#,
            line.join(" ")
        );
    }
    for p in &front {
        let _ = write!(
            s,
            r#"<circle class="point pareto" cx="{}" cy="{}" r="4" fill="{PARETO_COLOUR}" data-index="{}" data-b="{}" data-l="{}"/>"#,
            px(map(p.0, &x, ML, W - MR)),
            px(map(p.1, &y, H - MB, MT)),
            p.4,
            num(p.0),
            num(p.1)
        );
    }
    legend(&mut s);
    s.push_str("</g></svg>");
    s
}

/// The colours of the trade-off plot's points: the Pareto front, passing points off it, and
/// failing points (or points that place no hole), with the words the legend and the caption
/// use for them.
const POINT_KINDS: [(&str, &str, &str); 3] = [
    ("pareto", PARETO_COLOUR, "Pareto front"),
    ("pass", PASS_COLOUR, "passes fabrication, dominated"),
    ("fail", FAIL_COLOUR, "fails fabrication or places no hole"),
];
/// Orange: the Pareto front.
const PARETO_COLOUR: &str = "#D55E00";
/// Light blue: passing points off the front.
const PASS_COLOUR: &str = "#56B4E9";
/// Grey: failing points.
const FAIL_COLOUR: &str = "#c8c8c8";

/// The trade-off plot's legend, in the top left corner of the plot (high L at low blur,
/// where no design lies).
fn legend(s: &mut String) {
    let (lx, ly) = (ML + 12.0, MT + 12.0);
    let _ = write!(
        s,
        r##"<g class="legend"><rect x="{}" y="{}" width="236" height="{}" fill="#ffffff" fill-opacity="0.9" stroke="#d0d0d0"/>"##,
        px(lx - 6.0),
        px(ly - 8.0),
        px(16.0 * POINT_KINDS.len() as f64 + 2.0)
    );
    for (k, (class, colour, label)) in POINT_KINDS.iter().enumerate() {
        let y = ly + 16.0 * k as f64;
        let _ = write!(
            s,
            r#"<circle class="legend-marker" data-kind="{class}" cx="{}" cy="{}" r="{}" fill="{colour}"/><text x="{}" y="{}" font-size="11">{}</text>"#,
            px(lx + 4.0),
            px(y + 2.0),
            if *class == "pareto" { 4 } else { 3 },
            px(lx + 14.0),
            px(y + 6.0),
            esc(label)
        );
    }
    s.push_str("</g>");
}

/// The grid indices a heat-map axis of `n` values labels: 0, k, 2k, … with the smallest
/// stride k that needs at most six labels, so the labels are evenly spaced and none of the
/// values between two labels is skipped unevenly (9 values: every second one, 1, 3, 5, 7, 9).
fn grid_ticks(n: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let step = (n - 1).div_ceil(5).max(1);
    (0..n).step_by(step).collect()
}

/// Viridis-like ramp, t in [0, 1].
fn ramp(t: f64) -> String {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let c = |u: f64, v: f64| (u + f * (v - u)).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

/// α as a heat map over the first two varied dimensions (one cell per grid value pair; a
/// single varied dimension gives one strip).
pub fn alpha_heatmap_svg(e: &Exploration) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" id="explore-alpha" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="Helvetica, Arial, sans-serif">"#
    );
    let Some(v0) = e.varied.first() else {
        s.push_str("</svg>");
        return s;
    };
    let n0 = v0.values.len();
    let (n1, v1) = match e.varied.get(1) {
        Some(v) => (v.values.len(), Some(v)),
        None => (1, None),
    };
    let stride: usize = e.varied.iter().skip(1).map(|v| v.values.len()).product();
    let stride1: usize = e.varied.iter().skip(2).map(|v| v.values.len()).product();
    let (amin, amax) = e
        .rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.alpha_deg), b.max(r.alpha_deg))
        });
    let x0 = ML;
    let x1 = W - MR - 90.0;
    let (y0, y1) = (H - MB, MT);
    let cw = (x1 - x0) / n0 as f64;
    let ch = (y0 - y1) / n1 as f64;
    let by_index: std::collections::HashMap<usize, f64> =
        e.rows.iter().map(|r| (r.index, r.alpha_deg)).collect();
    let _ = write!(
        s,
        r#"<g class="heatmap" data-x-name="{}" data-y-name="{}" data-alpha-domain="{} {}">"#,
        v0.name,
        v1.map_or("", |v| v.name),
        num(amin),
        num(amax)
    );
    for i in 0..n0 {
        for j in 0..n1 {
            let index = i * stride + j * stride1;
            let (fill, data) = match by_index.get(&index) {
                Some(&a) => {
                    let t = if amax > amin {
                        (a - amin) / (amax - amin)
                    } else {
                        0.5
                    };
                    (ramp(t), num(a))
                }
                None => ("#ffffff".to_string(), "none".to_string()),
            };
            let _ = write!(
                s,
                r#"<rect class="cell" x="{}" y="{}" width="{}" height="{}" fill="{fill}" data-index="{index}" data-alpha="{data}"/>"#,
                px(x0 + i as f64 * cw),
                px(y0 - (j + 1) as f64 * ch),
                px(cw + 0.3),
                px(ch + 0.3)
            );
        }
    }
    let _ = write!(
        s,
        r##"<rect class="heatmap-frame" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#888"/>"##,
        px(x0),
        px(y1),
        px(x1 - x0),
        px(y0 - y1)
    );
    // Ticks: a mark and a label at every `step`-th grid value (at most six).
    for i in grid_ticks(n0) {
        let xx = x0 + (i as f64 + 0.5) * cw;
        let _ = write!(
            s,
            r##"<line class="tick" x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#888"/><text class="tick-label" data-value="{3}" x="{0}" y="{4}" font-size="11" text-anchor="middle">{5}</text>"##,
            px(xx),
            px(y0),
            px(y0 + 4.0),
            num(v0.values[i]),
            px(y0 + 16.0),
            units::sig(v0.values[i], 4)
        );
    }
    if let Some(v1) = v1 {
        for j in grid_ticks(n1) {
            let yy = y0 - (j as f64 + 0.5) * ch;
            let _ = write!(
                s,
                r##"<line class="tick" x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#888"/><text class="tick-label" data-value="{3}" x="{4}" y="{5}" font-size="11" text-anchor="end">{6}</text>"##,
                px(x0 - 4.0),
                px(yy),
                px(x0),
                num(v1.values[j]),
                px(x0 - 6.0),
                px(yy + 4.0),
                units::sig(v1.values[j], 4)
            );
        }
        let _ = write!(
            s,
            r#"<text x="16" y="{}" font-size="12" text-anchor="middle" transform="rotate(-90 16 {})">{} ({})</text>"#,
            px((y0 + y1) / 2.0),
            px((y0 + y1) / 2.0),
            v1.name,
            v1.unit
        );
    }
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" font-size="12" text-anchor="middle">{} ({})</text>"#,
        px((x0 + x1) / 2.0),
        px(H - 14.0),
        v0.name,
        v0.unit
    );
    // Colour bar.
    let bx = W - MR - 60.0;
    for k in 0..50 {
        let t = k as f64 / 49.0;
        let _ = write!(
            s,
            r#"<rect x="{}" y="{}" width="16" height="{}" fill="{}"/>"#,
            px(bx),
            px(y0 - (k + 1) as f64 * (y0 - y1) / 50.0),
            px((y0 - y1) / 50.0 + 0.3),
            ramp(t)
        );
    }
    if amin.is_finite() {
        for (t, v) in [(0.0, amin), (0.5, (amin + amax) / 2.0), (1.0, amax)] {
            let _ = write!(
                s,
                r#"<text x="{}" y="{}" font-size="11">{}°</text>"#,
                px(bx + 20.0),
                px(y0 - t * (y0 - y1) + 4.0),
                units::sig(v, 4)
            );
        }
    }
    s.push_str("</g></svg>");
    s
}

/// The whole page.
pub fn explore_html(e: &Exploration, name: &str, recipes: &[Recipe], generator: &str) -> String {
    let mut s = String::new();
    let n_pass = e.rows.iter().filter(|r| r.passes).count();
    let n_pareto = e.rows.iter().filter(|r| r.pareto).count();
    let varied: Vec<String> = e
        .varied
        .iter()
        .map(|v| {
            format!(
                "{} ({} values{}, {} … {} {})",
                v.name,
                v.values.len(),
                if v.log { ", log" } else { "" },
                units::sig(v.values[0], 6),
                units::sig(v.values[v.values.len() - 1], 6),
                v.unit
            )
        })
        .collect();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"generator\" content=\"{}\">\n<title>Design exploration: {}</title>\n<style>\n{STYLE}\n</style>\n</head>\n<body>\n<header>\n<h1>Design exploration: {}</h1>\n<p class=\"headline\">{} points ({} skipped), {} pass fabrication ({}), {} on the Pareto front. Varied: {}.{}</p>\n</header>\n",
        esc(generator),
        esc(name),
        esc(name),
        e.rows.len() + e.skipped.len(),
        e.skipped.len(),
        n_pass,
        esc(&e.processes.join(", ")),
        n_pareto,
        esc(&varied.join("; ")),
        e.solved
            .map(|d| format!(" Solved from α at every point: {d}."))
            .unwrap_or_default()
    );
    let _ = write!(
        s,
        "<h2>Light gathering against blur</h2>\n<figure>{}<figcaption>Every computable point: light gathering L (Eq. 6) against the blur b at {} (Eq. 3). Orange, joined by a line: the Pareto front (no passing point has both L ≥ and b ≤, one strictly; values within 1e-9 relative count as equal). Light blue: passes fabrication (at least one of {}) but is dominated. Grey: fails fabrication or places no hole.</figcaption></figure>\n",
        tradeoff_svg(e),
        esc(&units::format_length(e.pareto_distance_mm)),
        esc(&e.processes.join(", "))
    );
    let _ = write!(
        s,
        "<h2>Collimation angle over the grid</h2>\n<figure>{}<figcaption>α (Eq. 1, with curvature) over the first two varied dimensions{}. White: no row (see <code>skipped</code> in explore.json).</figcaption></figure>\n",
        alpha_heatmap_svg(e),
        if e.varied.len() > 2 {
            format!(
                ", at the first value of {}",
                e.varied[2..]
                    .iter()
                    .map(|v| v.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        } else {
            String::new()
        }
    );
    s.push_str("<h2>Pareto points</h2>\n<table id=\"pareto\">\n<tr><th>#</th><th>H</th><th>w</th><th>g</th><th>α</th><th>L</th><th>b</th><th>FOV</th><th>holes</th><th>binding limit (margin)</th><th>build it</th></tr>\n");
    for r in e.rows.iter().filter(|r| r.pareto) {
        let recipe = recipes.iter().find(|c| c.index == r.index);
        let binding: Vec<String> = r
            .fabrication
            .iter()
            .filter(|f| f.pass)
            .map(|f| {
                format!(
                    "{}: {} (×{})",
                    f.process,
                    f.binding_limit,
                    units::sig(f.margin, 3)
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "<tr data-index=\"{}\"><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}°</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}°</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>",
            r.index,
            r.index,
            esc(&units::format_length(r.height_mm)),
            esc(&units::format_length(r.pitch_mm)),
            esc(&units::format_length(r.wall_mm)),
            units::sig(r.alpha_deg, 5),
            units::sig(r.light_gathering, 4),
            esc(&units::format_length(
                r.blur.first().map_or(0.0, |b| b.diameter_mm)
            )),
            units::sig(r.fov_deg, 5),
            r.holes,
            esc(&binding.join("; ")),
            recipe.map_or_else(
                || "<span class=\"note\">(not written: see the note below)</span>".to_string(),
                |c| format!("<code>{}</code>", esc(&c.shell_command()))
            )
        );
    }
    s.push_str("</table>\n");
    let _ = write!(
        s,
        "<p class=\"note\">Each command builds a resolved design file written next to this page (the first {} Pareto points). All lengths in mm unless a unit is shown; angles in degrees. The rows, with every column, are in explore.csv and explore.json.</p>\n<footer>{}</footer>\n</body>\n</html>\n",
        recipes.len(),
        esc(generator)
    );
    s
}
