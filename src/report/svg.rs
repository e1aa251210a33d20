//! A small SVG plotting kit: linear axes with round ticks, polylines, markers, reference
//! lines and a legend, written as plain SVG 1.1 text.
//!
//! Why not `plotters`: its text layout needs a font back end (`ttf`, which links fontconfig
//! and FreeType) even for SVG output, and its SVG back end offers no way to attach the
//! machine-readable data (`data-*` attributes with the plotted values and the axis
//! calibration) that the report's tests read back, nor CSS classes for print. The report's
//! plots are a handful of line charts and one engineering drawing, which this module covers
//! in a few hundred lines with output that is byte-for-byte deterministic.
//!
//! Every plot carries `data-x-domain`, `data-x-range`, `data-y-domain` and `data-y-range` on
//! its plotting group (data → pixel mapping), and every series carries `data-points` with the
//! values in data units, so a test can check the data and the drawn geometry independently.

use std::fmt::Write;

pub use crate::io::xml::escape as esc;

/// Formats a pixel coordinate (2 decimals, no `-0.00`).
pub fn px(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".into() } else { s }
}

/// Formats a data value exactly enough to read back (shortest round-trip form).
pub fn num(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v}") }
}

/// The colours of the series, colour-blind safe (Okabe–Ito).
pub const COLOURS: [&str; 6] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
];

/// A linear axis.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Lower end of the domain.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Label with unit, e.g. `collimation angle α (deg)`.
    pub label: String,
}

impl Axis {
    /// An axis from `min` to `max`.
    pub fn new(min: f64, max: f64, label: &str) -> Self {
        let (min, max) = if max > min {
            (min, max)
        } else {
            (min - 0.5, min + 0.5)
        };
        Axis {
            min,
            max,
            label: label.into(),
        }
    }

    /// An axis from 0 (or `lo` if negative) to a round number above `hi`.
    pub fn nice(lo: f64, hi: f64, label: &str) -> Self {
        let step = nice_step((hi - lo).abs().max(f64::MIN_POSITIVE), 5);
        let max = (hi / step).ceil() * step;
        let min = (lo / step).floor() * step;
        Axis::new(min, max, label)
    }

    /// Round tick values inside the domain, about `n` of them.
    pub fn ticks(&self, n: usize) -> Vec<f64> {
        let step = nice_step(self.max - self.min, n);
        let first = (self.min / step).ceil();
        let mut v = Vec::new();
        let mut k = first;
        while k * step <= self.max + step * 1e-9 {
            let t = k * step;
            v.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
            k += 1.0;
            if v.len() > 50 {
                break;
            }
        }
        v
    }
}

/// A round step (1, 2 or 5 × 10ⁿ) giving about `n` intervals over `range`.
pub fn nice_step(range: f64, n: usize) -> f64 {
    let raw = range / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r <= 1.0 {
        1.0
    } else if r <= 2.0 {
        2.0
    } else if r <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Formats a tick label: up to 6 significant digits, no trailing zeros.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{}", crate::units::round_sig(v, 6));
    s
}

/// A data series drawn as a polyline.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text and `data-series` value.
    pub name: String,
    /// (x, y) in data units.
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`COLOURS`].
    pub colour: usize,
    /// Dashed line.
    pub dashed: bool,
    /// Extra `data-*` attributes (name without the prefix, value).
    pub data: Vec<(String, String)>,
}

/// A marked point with a label.
#[derive(Debug, Clone)]
pub struct Marker {
    /// x, data units.
    pub x: f64,
    /// y, data units.
    pub y: f64,
    /// Label drawn beside it.
    pub label: String,
    /// Colour index.
    pub colour: usize,
}

/// A horizontal (`horizontal = true`, at y) or vertical (at x) reference line.
#[derive(Debug, Clone)]
pub struct RefLine {
    /// Horizontal or vertical.
    pub horizontal: bool,
    /// Position in data units.
    pub at: f64,
    /// Label.
    pub label: String,
}

/// A line chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Element id of the `<svg>`.
    pub id: String,
    /// Accessible title.
    pub title: String,
    /// Width, px.
    pub width: f64,
    /// Height, px.
    pub height: f64,
    /// x axis.
    pub x: Axis,
    /// y axis.
    pub y: Axis,
    /// Series.
    pub series: Vec<Series>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Reference lines.
    pub lines: Vec<RefLine>,
    /// Pixel boxes `[x, y, width, height]` that marker labels must avoid (an inset).
    pub keep_out: Vec<[f64; 4]>,
}

const ML: f64 = 72.0;
/// Right margin: room for half of the last x tick label (7 characters).
const MR: f64 = 26.0;
const MT: f64 = 16.0;
const MB: f64 = 46.0;

impl Chart {
    /// A chart with the standard size (640 × 360 px).
    pub fn new(id: &str, title: &str, x: Axis, y: Axis) -> Self {
        Chart {
            id: id.into(),
            title: title.into(),
            width: 640.0,
            height: 360.0,
            x,
            y,
            series: Vec::new(),
            markers: Vec::new(),
            lines: Vec::new(),
            keep_out: Vec::new(),
        }
    }

    /// The pixel column of data value `v` on the x axis.
    pub fn sx(&self, v: f64) -> f64 {
        ML + (v - self.x.min) / (self.x.max - self.x.min) * (self.width - ML - MR)
    }

    /// The pixel row of data value `v` on the y axis.
    pub fn sy(&self, v: f64) -> f64 {
        self.height - MB - (v - self.y.min) / (self.y.max - self.y.min) * (self.height - MT - MB)
    }

    /// Renders the chart as an `<svg>` element.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let (w, h) = (self.width, self.height);
        let (x0, x1, y0, y1) = (ML, w - MR, h - MB, MT);
        let total_h = h + 16.0 * self.series.len() as f64 + 14.0;
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" id="{}" class="chart" viewBox="0 0 {} {}" width="{}" height="{}" role="img" font-family="Helvetica, Arial, sans-serif" font-size="12"><title>{}</title>"#,
            esc(&self.id),
            w,
            total_h,
            w,
            total_h,
            esc(&self.title)
        );
        let _ = write!(
            s,
            r##"<rect x="0" y="0" width="{w}" height="{total_h}" fill="#ffffff"/><g class="plot" data-x-domain="{} {}" data-x-range="{} {}" data-y-domain="{} {}" data-y-range="{} {}">"##,
            num(self.x.min),
            num(self.x.max),
            px(x0),
            px(x1),
            num(self.y.min),
            num(self.y.max),
            px(y0),
            px(y1)
        );
        // Grid and ticks.
        for t in self.x.ticks(8) {
            let x = self.sx(t);
            let _ = write!(
                s,
                r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#e3e3e3"/><text x="{0}" y="{3}" text-anchor="middle">{4}</text>"##,
                px(x),
                px(y0),
                px(y1),
                px(y0 + 16.0),
                esc(&tick_label(t))
            );
        }
        for t in self.y.ticks(6) {
            let y = self.sy(t);
            let _ = write!(
                s,
                r##"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" stroke="#e3e3e3"/><text x="{3}" y="{4}" text-anchor="end">{5}</text>"##,
                px(y),
                px(x0),
                px(x1),
                px(x0 - 6.0),
                px(y + 4.0),
                esc(&tick_label(t))
            );
        }
        let _ = write!(
            s,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333333"/>"##,
            px(x0),
            px(y1),
            px(x1 - x0),
            px(y0 - y1)
        );
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text><text transform="translate({} {}) rotate(-90)" text-anchor="middle">{}</text>"#,
            px((x0 + x1) / 2.0),
            px(h - 8.0),
            esc(&self.x.label),
            px(16.0),
            px((y0 + y1) / 2.0),
            esc(&self.y.label)
        );
        // Clip the data to the plot area.
        let clip = format!("{}-clip", self.id);
        let _ = write!(
            s,
            r#"<clipPath id="{}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath><g clip-path="url(#{})">"#,
            esc(&clip),
            px(x0),
            px(y1),
            px(x1 - x0),
            px(y0 - y1),
            esc(&clip)
        );
        for l in &self.lines {
            let (a, b, c, d) = if l.horizontal {
                let y = self.sy(l.at);
                (x0, y, x1, y)
            } else {
                let x = self.sx(l.at);
                (x, y0, x, y1)
            };
            let _ = write!(
                s,
                r##"<line class="refline" data-at="{}" data-orientation="{}" x1="{}" y1="{}" x2="{}" y2="{}" stroke="#555555" stroke-dasharray="2 3"/>"##,
                num(l.at),
                if l.horizontal {
                    "horizontal"
                } else {
                    "vertical"
                },
                px(a),
                px(b),
                px(c),
                px(d)
            );
        }
        for se in &self.series {
            let pts: Vec<String> = se
                .points
                .iter()
                .map(|&(x, y)| format!("{},{}", px(self.sx(x)), px(self.sy(y))))
                .collect();
            let data: Vec<String> = se
                .points
                .iter()
                .map(|&(x, y)| format!("{},{}", num(x), num(y)))
                .collect();
            let extra: String = se
                .data
                .iter()
                .map(|(k, v)| format!(r#" data-{}="{}""#, esc(k), esc(v)))
                .collect();
            let _ = write!(
                s,
                r#"<polyline class="series" data-series="{}"{} data-points="{}" points="{}" fill="none" stroke="{}" stroke-width="2"{}/>"#,
                esc(&se.name),
                extra,
                data.join(" "),
                pts.join(" "),
                COLOURS[se.colour % COLOURS.len()],
                if se.dashed {
                    r#" stroke-dasharray="6 4""#
                } else {
                    ""
                }
            );
        }
        s.push_str("</g>");
        for l in &self.lines {
            let (x, y, anchor) = if l.horizontal {
                (x1 - 4.0, self.sy(l.at) - 4.0, "end")
            } else if self.sx(l.at) > (x0 + x1) / 2.0 {
                (self.sx(l.at) - 4.0, y1 + 12.0, "end")
            } else {
                (self.sx(l.at) + 4.0, y1 + 12.0, "start")
            };
            let _ = write!(
                s,
                r##"<text x="{}" y="{}" text-anchor="{}" fill="#333333">{}</text>"##,
                px(x),
                px(y),
                anchor,
                esc(&l.label)
            );
        }
        // Marker labels: the first of a few positions around the marker whose box (text
        // width estimated at 0.62 em per character) holds no point of any curve and stays
        // inside the plot; else the one with the fewest.
        let curve_px: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|se| {
                let p: Vec<(f64, f64)> = se
                    .points
                    .iter()
                    .map(|&(x, y)| (self.sx(x), self.sy(y)))
                    .collect();
                let mut out = Vec::new();
                for w in p.windows(2) {
                    let n = (((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)) / 2.0)
                        .ceil()
                        .max(1.0) as usize;
                    for k in 0..=n {
                        let t = k as f64 / n as f64;
                        out.push((
                            w[0].0 + t * (w[1].0 - w[0].0),
                            w[0].1 + t * (w[1].1 - w[0].1),
                        ));
                    }
                }
                out
            })
            .collect();
        for m in self.markers.iter().filter(|m| m.label.is_empty()) {
            let _ = write!(
                s,
                r##"<circle class="marker" data-x="{}" data-y="{}" cx="{}" cy="{}" r="5" fill="{}" stroke="#000000"/>"##,
                num(m.x),
                num(m.y),
                px(self.sx(m.x)),
                px(self.sy(m.y)),
                COLOURS[m.colour % COLOURS.len()]
            );
        }
        for m in self.markers.iter().filter(|m| !m.label.is_empty()) {
            let (x, y) = (self.sx(m.x), self.sy(m.y));
            let tw = m.label.chars().count() as f64 * 12.0 * 0.62;
            let mut best: Option<(usize, f64, f64)> = None;
            // Near the marker first, then further up or down (with a leader line).
            let mut offsets = Vec::new();
            for dy in [
                -8.0, 20.0, -28.0, 40.0, -48.0, 60.0, -68.0, -88.0, -108.0, -128.0, -148.0, -168.0,
                -188.0, -208.0, -228.0, -248.0, 80.0, 100.0, 120.0,
            ] {
                offsets.push((8.0, dy));
                offsets.push((-8.0 - tw, dy));
            }
            for dx in [60.0, 120.0, 180.0, 240.0, 300.0, 360.0] {
                for dy in [
                    -48.0, -68.0, -88.0, -108.0, -128.0, -148.0, -168.0, -188.0, -208.0, -228.0,
                ] {
                    offsets.push((dx, dy));
                }
            }
            for (dx, dy) in offsets {
                let (bx, by) = (x + dx, y + dy - 11.0);
                if bx < x0 + 2.0 || bx + tw > x1 - 2.0 || by < y1 + 2.0 || by + 14.0 > y0 - 2.0 {
                    continue;
                }
                let blocked = self.keep_out.iter().any(|k| {
                    bx < k[0] + k[2] && bx + tw > k[0] && by < k[1] + k[3] && by + 14.0 > k[1]
                });
                if blocked {
                    continue;
                }
                let hits = curve_px
                    .iter()
                    .filter(|p| {
                        p.0 >= bx - 1.0
                            && p.0 <= bx + tw + 1.0
                            && p.1 >= by - 1.0
                            && p.1 <= by + 15.0
                    })
                    .count();
                if best.is_none_or(|b| hits < b.0) {
                    best = Some((hits, bx, by));
                }
                if hits == 0 {
                    break;
                }
            }
            let (_, bx, by) = best.unwrap_or((0, x + 8.0, y - 19.0));
            if by + 14.0 < y - 24.0 || by > y + 24.0 || bx > x + 40.0 {
                let ly = if by > y { by } else { by + 14.0 };
                let _ = write!(
                    s,
                    r##"<line class="leader" x1="{}" y1="{}" x2="{}" y2="{}" stroke="#777777" stroke-width="0.8"/>"##,
                    px(x),
                    px(y),
                    px(bx + 4.0),
                    px(ly)
                );
            }
            let _ = write!(
                s,
                r##"<circle class="marker" data-x="{}" data-y="{}" cx="{}" cy="{}" r="5" fill="{}" stroke="#000000"/><text class="marker-label" data-bbox="{} {} {} 14" x="{}" y="{}" text-anchor="start">{}</text>"##,
                num(m.x),
                num(m.y),
                px(x),
                px(y),
                COLOURS[m.colour % COLOURS.len()],
                px(bx),
                px(by),
                px(tw),
                px(bx),
                px(by + 11.0),
                esc(&m.label)
            );
        }
        // Legend below the plot, outside the data area, so it can overprint no curve.
        let mut ly = h + 14.0;
        let _ = write!(
            s,
            r#"<g class="legend" data-bbox="{} {} {} {}">"#,
            px(x0),
            px(h + 2.0),
            px(x1 - x0),
            px(16.0 * self.series.len() as f64 + 4.0)
        );
        for se in &self.series {
            let _ = write!(
                s,
                r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2"{}/><text x="{}" y="{}">{}</text>"##,
                px(x0 + 8.0),
                px(ly - 4.0),
                px(x0 + 32.0),
                px(ly - 4.0),
                COLOURS[se.colour % COLOURS.len()],
                if se.dashed {
                    r#" stroke-dasharray="6 4""#
                } else {
                    ""
                },
                px(x0 + 38.0),
                px(ly),
                esc(&se.name)
            );
            ly += 16.0;
        }
        s.push_str("</g></g></svg>");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        let a = Axis::new(0.0, 90.0, "x");
        // 90 / 8 = 11.25 per interval → the next 1-2-5 step is 20.
        assert_eq!(a.ticks(8), vec![0.0, 20.0, 40.0, 60.0, 80.0]);
        assert_eq!(
            a.ticks(9),
            vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
        );
        let b = Axis::nice(0.0, 0.123, "y");
        assert!((b.max - 0.15).abs() < 1e-12, "{}", b.max);
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
