//! The report's drawing of the LC film's cut: the film cropped to its outline, with mm axes,
//! and one corner enlarged so the apertures and slits read at page scale.
//!
//! `lc_cut.svg` itself is the cutter's file (1 user unit = 1 mm, 0.05 mm hairlines): at page
//! scale it is a 22 cm square of invisible lines. This figure draws the same polygons
//! ([`Sheet`]) in pixels, with strokes of fixed width, axes in mm and the sensing area.

use std::fmt::Write;

use crate::lc::Lc;
use crate::lc::cut::{P2, Sheet};
use crate::report::svg::{Axis, esc, num, px, tick_label};
use crate::units::format_length;

/// Figure width and height, px.
const W: f64 = 720.0;
const H: f64 = 380.0;
/// Top of both panels, px.
const TOP: f64 = 28.0;

/// One panel: a square window of the film frame (mm) drawn into a square of pixels.
struct Panel {
    /// Window, mm: x from `x0`, y from `y0`, `side` wide and high.
    x0: f64,
    y0: f64,
    side: f64,
    /// Pixel box: left, top, side.
    bx: f64,
    by: f64,
    bside: f64,
}

impl Panel {
    fn sx(&self, x: f64) -> f64 {
        self.bx + (x - self.x0) / self.side * self.bside
    }
    /// Film y points up, SVG y down.
    fn sy(&self, y: f64) -> f64 {
        self.by + self.bside - (y - self.y0) / self.side * self.bside
    }
    fn path(&self, poly: &[P2]) -> String {
        let mut d = String::new();
        for (i, p) in poly.iter().enumerate() {
            let _ = write!(
                d,
                "{}{} {} ",
                if i == 0 { "M" } else { "L" },
                px(self.sx(p[0])),
                px(self.sy(p[1]))
            );
        }
        d.push('Z');
        d
    }
}

/// Draws one panel: film face, slits, sensing area, axes in mm.
fn panel(s: &mut String, sheet: &Sheet, lc: &Lc, p: &Panel, id: &str, title: &str, zoom: bool) {
    let _ = write!(
        s,
        r#"<g class="lc-panel" id="{id}" data-x-domain="{} {}" data-y-domain="{} {}" data-x-range="{} {}" data-y-range="{} {}"><defs><clipPath id="{id}-clip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
        num(p.x0),
        num(p.x0 + p.side),
        num(p.y0),
        num(p.y0 + p.side),
        px(p.bx),
        px(p.bx + p.bside),
        px(p.by + p.bside),
        px(p.by),
        px(p.bx),
        px(p.by),
        px(p.bside),
        px(p.bside)
    );
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" font-weight="bold">{}</text><g clip-path="url(#{id}-clip)">"#,
        px(p.bx),
        px(p.by - 8.0),
        esc(title)
    );
    let _ = write!(
        s,
        r##"<path class="outline" d="{}" fill="#e3f1de" stroke="#0000ff" stroke-width="1.2"/>"##,
        p.path(&sheet.outline)
    );
    let half = lc.sensing_side / 2.0;
    let _ = write!(
        s,
        r##"<path class="sensing-area" d="{}" fill="none" stroke="#555555" stroke-dasharray="4 3"/>"##,
        p.path(&[[-half, -half], [half, -half], [half, half], [-half, half]])
    );
    for sl in &sheet.slits {
        let _ = write!(
            s,
            r##"<path class="slit" d="{}" fill="#ffffff" stroke="#d62728" stroke-width="{}"/>"##,
            p.path(&sl.polygon),
            if zoom { 1.5 } else { 0.6 }
        );
    }
    if zoom {
        // The necks, where light leaves the sensing area into each chamber.
        for a in &sheet.apertures {
            let _ = write!(
                s,
                r##"<line class="neck" x1="{}" y1="{}" x2="{}" y2="{}" stroke="#1a1a1a" stroke-width="3"/>"##,
                px(p.sx(a.neck[0][0])),
                px(p.sy(a.neck[0][1])),
                px(p.sx(a.neck[1][0])),
                px(p.sy(a.neck[1][1]))
            );
        }
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" font-size="11" fill="#555555">sensing area</text>"##,
            px(p.sx(-half) + 8.0),
            px(p.sy(-half) - 8.0)
        );
    } else {
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" font-size="11" fill="#555555" text-anchor="middle">sensing area {} × {}</text>"##,
            px(p.sx(0.0)),
            px(p.sy(0.0)),
            esc(&format_length(lc.sensing_side)),
            esc(&format_length(lc.sensing_side))
        );
    }
    s.push_str("</g>");
    let _ = write!(
        s,
        r##"<rect class="frame" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333333"/>"##,
        px(p.bx),
        px(p.by),
        px(p.bside),
        px(p.bside)
    );
    let xa = Axis::new(p.x0, p.x0 + p.side, "x (mm)");
    for t in xa.ticks(5) {
        let xx = p.sx(t);
        let _ = write!(
            s,
            r##"<line class="tick" x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#333333"/><text class="tick-label" x="{0}" y="{3}" font-size="10" text-anchor="middle">{4}</text>"##,
            px(xx),
            px(p.by + p.bside),
            px(p.by + p.bside + 4.0),
            px(p.by + p.bside + 15.0),
            esc(&tick_label(t))
        );
    }
    let ya = Axis::new(p.y0, p.y0 + p.side, "y (mm)");
    for t in ya.ticks(5) {
        let yy = p.sy(t);
        let _ = write!(
            s,
            r##"<line class="tick" x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#333333"/><text class="tick-label" x="{3}" y="{4}" font-size="10" text-anchor="end">{5}</text>"##,
            px(p.bx - 4.0),
            px(yy),
            px(p.bx),
            px(p.bx - 6.0),
            px(yy + 3.5),
            esc(&tick_label(t))
        );
    }
    let _ = write!(
        s,
        r#"<text class="axis-label" x="{}" y="{}" font-size="11" text-anchor="middle">x (mm)</text><text class="axis-label" x="{}" y="{}" font-size="11" text-anchor="middle" transform="rotate(-90 {} {})">y (mm)</text></g>"#,
        px(p.bx + p.bside / 2.0),
        px(p.by + p.bside + 30.0),
        px(p.bx - 40.0),
        px(p.by + p.bside / 2.0),
        px(p.bx - 40.0),
        px(p.by + p.bside / 2.0)
    );
}

/// The cut of the film `lc` at page scale: left, the whole film cropped to its outline with
/// mm axes; right, its bottom-left corner enlarged (the chamber depth plus three aperture
/// pitches), with the corner slit, the first apertures of two edges and their necks.
pub fn lc_cut(lc: &Lc) -> String {
    let sheet = Sheet::new(lc);
    let outer = sheet.outline[1][0];
    let margin = 0.03 * outer;
    let whole = Panel {
        x0: -outer - margin,
        y0: -outer - margin,
        side: 2.0 * (outer + margin),
        bx: 64.0,
        by: TOP,
        bside: 300.0,
    };
    let z = lc.chamber_depth + 3.0 * lc.pitch();
    let zm = 0.05 * z;
    let corner = Panel {
        x0: -outer - zm,
        y0: -outer - zm,
        side: z + zm,
        bx: 420.0,
        by: TOP,
        bside: 280.0,
    };
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" id="fig-lc-cut-svg" class="chart" viewBox="0 0 {W} {H}" width="{W}" height="{H}" role="img" font-family="Helvetica, Arial, sans-serif" font-size="12" data-film-side-mm="{}" data-slits="{}"><title>LC film cut layout</title><rect x="0" y="0" width="{W}" height="{H}" fill="#ffffff"/>"##,
        num(2.0 * outer),
        sheet.slits.len()
    );
    panel(&mut s, &sheet, lc, &whole, "lc-whole", "whole film", false);
    // Where the enlarged corner lies on the whole film.
    let _ = write!(
        s,
        r##"<rect class="zoom-window" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#000000" stroke-dasharray="3 2"/>"##,
        px(whole.sx(corner.x0)),
        px(whole.sy(corner.y0 + corner.side)),
        px(corner.side / whole.side * whole.bside),
        px(corner.side / whole.side * whole.bside)
    );
    panel(
        &mut s,
        &sheet,
        lc,
        &corner,
        "lc-corner",
        "bottom-left corner, enlarged",
        true,
    );
    s.push_str("</svg>");
    s
}
