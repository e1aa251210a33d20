//! The dimensioned cross-section: three cells through hole centres drawn to scale, with the
//! height, pitch, wall and hole dimensioned and the steepest ray through the middle hole.

use std::fmt::Write;

use crate::design::Design;
use crate::model::Lattice;
use crate::optics;
use crate::report::svg::{esc, num, px};
use crate::units::{format_length, round_sig};

/// A dimensioned cross-section of three cells through hole centres (to scale), with the
/// steepest ray through the middle hole (α/2 on each side of the axis).
pub fn cross_section(design: &Design) -> String {
    let c = &design.collimator;
    let (hh, w, g) = (c.height, c.pitch, c.wall);
    let a = w - g;
    // The drawing box starts below the three subtitle lines and the pitch dimension above
    // the walls (at most 18 px over the box), so neither runs into the other.
    let vh = 420.0;
    let (bx, by, bw, bh) = (110.0, 80.0, 420.0, 260.0);
    // Three cells: walls centred at 0, w, 2w, 3w, half walls at the ends.
    let span = 3.0 * w;
    let scale = (bw / span).min(bh / hh);
    let ox = bx + (bw - span * scale) / 2.0;
    let oy = by + (bh + hh * scale) / 2.0; // bottom (LC side)
    let x = |v: f64| ox + v * scale;
    let y = |v: f64| oy - v * scale;
    // The angle labels right of the drawing, and the width they need: the figure is at
    // least 640 px wide and wide enough for its longest label (12 px Helvetica, under
    // 0.62 em a character), so a wide drawing cannot push them past the edge.
    let alpha0 = optics::alpha_flat_rad(hh, a).to_degrees();
    let corners = match c.lattice {
        Lattice::Hexagonal => optics::alpha_rad(hh, 2.0 * a / 3f64.sqrt(), c.curvature()).ok(),
        Lattice::Square => None,
    };
    let labels = [
        format!("α₀ = {}° (flat)", round_sig(alpha0, 5)),
        "α₀/2 = atan(a/H)".to_string(),
        format!("bent: α = {}° (Eq. 1)", round_sig(c.alpha_deg, 5)),
        corners.map_or(String::new(), |ac| {
            format!("across corners: α_c = {}°", round_sig(ac.to_degrees(), 5))
        }),
    ];
    let label_x = x(span) + 16.0;
    let label_w = labels
        .iter()
        .map(|l| l.chars().count() as f64 * 12.0 * 0.62)
        .fold(0.0, f64::max);
    let vw = (label_x + label_w + 10.0).max(640.0).ceil();
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" id="fig-section-svg" class="chart" viewBox="0 0 {vw} {vh}" width="{vw}" height="{vh}" role="img" font-family="Helvetica, Arial, sans-serif" font-size="12" data-scale-px-per-mm="{}"><title>Cross-section of three cells</title><rect x="0" y="0" width="{vw}" height="{vh}" fill="#ffffff"/><defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#d9d9d9"/><line x1="0" y1="0" x2="0" y2="6" stroke="#8c8c8c" stroke-width="1.5"/></pattern><marker id="arr" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#000000"/></marker></defs>"##,
        num(scale)
    );
    // LC film.
    let _ = write!(
        s,
        r##"<rect x="{}" y="{}" width="{}" height="8" fill="#b8e0b0" stroke="#4d8a43"/><text x="{}" y="{}" fill="#2d5a27">LC film</text>"##,
        px(x(0.0) - 10.0),
        px(y(0.0)),
        px(span * scale + 20.0),
        px(x(span) + 16.0),
        px(y(0.0) + 8.0)
    );
    // Walls: half wall at 0, full at w and 2w, half at 3w. The half walls are the section's
    // cut: their outer side is drawn as a dashed cut line, not as a wall face.
    for k in 0..=3 {
        let cx = k as f64 * w;
        let l = if k == 0 { cx } else { cx - g / 2.0 };
        let r = if k == 3 { cx } else { cx + g / 2.0 };
        let half = k == 0 || k == 3;
        let _ = write!(
            s,
            r##"<rect class="{}" x="{}" y="{}" width="{}" height="{}" fill="url(#hatch)" stroke="{}"/>"##,
            if half { "wall half-wall" } else { "wall" },
            px(x(l)),
            px(y(hh)),
            px((r - l) * scale),
            px(hh * scale),
            if half { "none" } else { "#333333" }
        );
        if half {
            let (inner, outer) = if k == 0 { (r, l) } else { (l, r) };
            let _ = write!(
                s,
                r##"<polyline points="{},{} {},{} {},{} {},{}" fill="none" stroke="#333333"/><line class="cut" x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333333" stroke-dasharray="3 3"/>"##,
                px(x(outer)),
                px(y(hh)),
                px(x(inner)),
                px(y(hh)),
                px(x(inner)),
                px(y(0.0)),
                px(x(outer)),
                px(y(0.0)),
                px(x(outer)),
                px(y(hh)),
                px(x(outer)),
                px(y(0.0))
            );
        }
    }
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" font-size="10" fill="#555555" text-anchor="middle">g/2 (cut)</text>"##,
        px(x(0.0)),
        px(y(hh) - 4.0)
    );
    // Steepest rays through the middle hole: bottom-left corner to top-right and mirrored.
    let hl = w + g / 2.0;
    let hr = 2.0 * w - g / 2.0;
    let _ = write!(
        s,
        r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#D55E00" stroke-width="1.5"/><line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#D55E00" stroke-width="1.5"/><line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#D55E00" stroke-dasharray="4 3"/>"##,
        px(x(hl)),
        px(y(0.0)),
        px(x(hr)),
        px(y(hh)),
        px(x(hr)),
        px(y(0.0)),
        px(x(hl)),
        px(y(hh)),
        px(x(1.5 * w)),
        px(y(0.0)),
        px(x(1.5 * w)),
        px(y(hh))
    );
    // The rays are the flat section's: label them with the flat α₀, and state the bent α
    // separately, so no label contradicts the caption.
    let mid = (y(0.0) + y(hh)) / 2.0;
    let _ = write!(
        s,
        r##"<text class="alpha-label" data-alpha-deg="{}" x="{}" y="{}" fill="#D55E00">{}</text><text x="{}" y="{}" fill="#D55E00">{}</text>"##,
        num(alpha0),
        px(label_x),
        px(mid),
        esc(&labels[0]),
        px(label_x),
        px(mid + 16.0),
        esc(&labels[1])
    );
    if let Some(ac) = corners {
        let _ = write!(
            s,
            r##"<text class="alpha-corners-label" data-alpha-deg="{}" x="{}" y="{}" fill="#333333">{}</text>"##,
            num(ac.to_degrees()),
            px(label_x),
            px(mid + 48.0),
            esc(&labels[3])
        );
    }
    if c.bend_radius.is_some() {
        let _ = write!(
            s,
            r##"<text class="alpha-label" data-alpha-deg="{}" x="{}" y="{}" fill="#333333">{}</text>"##,
            num(c.alpha_deg),
            px(label_x),
            px(mid + 32.0),
            esc(&labels[2])
        );
    }
    // Dimension lines.
    let dim = |s: &mut String,
               x1: f64,
               y1: f64,
               x2: f64,
               y2: f64,
               label: &str,
               lx: f64,
               ly: f64,
               anchor: &str| {
        let _ = write!(
            s,
            r##"<line class="dim" x1="{}" y1="{}" x2="{}" y2="{}" stroke="#000000" marker-start="url(#arr)" marker-end="url(#arr)"/><text x="{}" y="{}" text-anchor="{}">{}</text>"##,
            px(x1),
            px(y1),
            px(x2),
            px(y2),
            px(lx),
            px(ly),
            anchor,
            esc(label)
        );
    };
    let left = x(0.0) - 28.0;
    dim(
        &mut s,
        left,
        y(0.0),
        left,
        y(hh),
        &format!("H = {}", format_length(hh)),
        left - 6.0,
        (y(0.0) + y(hh)) / 2.0,
        "end",
    );
    let top = y(hh) - 12.0;
    dim(
        &mut s,
        x(w),
        top,
        x(2.0 * w),
        top,
        &format!("w = {}", format_length(w)),
        x(1.5 * w),
        top - 6.0,
        "middle",
    );
    let bot = y(0.0) + 26.0;
    dim(
        &mut s,
        x(hl),
        bot,
        x(hr),
        bot,
        &format!("a = w − g = {}", format_length(a)),
        x(1.5 * w),
        bot + 16.0,
        "middle",
    );
    let bot2 = y(0.0) + 58.0;
    dim(
        &mut s,
        x(2.0 * w - g / 2.0),
        bot2,
        x(2.0 * w + g / 2.0),
        bot2,
        &format!("g = {}", format_length(g)),
        x(2.0 * w + g / 2.0) + 6.0,
        bot2 + 4.0,
        "start",
    );
    let lat = match c.lattice {
        Lattice::Square => "square lattice, square holes",
        Lattice::Hexagonal => "hexagonal lattice, hexagonal holes (a across flats)",
    };
    let bend = match c.bend_radius {
        None => "flat".to_string(),
        Some(r) => format!(
            "drawn flat; the plate is bent to r = {} about y",
            format_length(r)
        ),
    };
    // One fact per subtitle line, each well inside the 640 px width.
    let _ = write!(
        s,
        r##"<text class="subtitle" x="10" y="16">Section through hole centres, to scale (1 mm = {} px)</text><text class="subtitle" x="10" y="32">{}</text><text class="subtitle" x="10" y="48">{}</text></svg>"##,
        round_sig(scale, 4),
        esc(lat),
        esc(&bend)
    );
    s
}
