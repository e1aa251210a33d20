//! The analytic charts of the report: light gathering L against α (Fig. 8), the relative
//! change of α against the curvature (Fig. 9), and the blur diameter and FWHM against
//! distance. Each is a [`Chart`] of closed-form curves with the design marked.

use std::fmt::Write;

use crate::design::Design;
use crate::optics;
use crate::report::svg::{self, Axis, Chart, Marker, RefLine, Series, esc, num, px};
use crate::units::{format_length, round_sig};

/// **Fig. 8**: L = (sin(α/2)·f)² against α for f = 1/2, 3/8, 1/4 (and the design's f when
/// different), α from 0° to 90° (further when the design's α is larger), the design marked.
pub fn light_gathering(design: &Design) -> String {
    let c = &design.collimator;
    let f_design = optics::transmission_1d(c.pitch, c.wall);
    let alpha_max = if c.alpha_deg > 90.0 {
        (c.alpha_deg * 1.1).min(180.0).ceil()
    } else {
        90.0
    };
    let steps = (alpha_max * 2.0) as usize; // every 0.5°
    let curve = |f: f64| -> Vec<(f64, f64)> {
        (0..=steps)
            .map(|i| {
                let a = i as f64 * 0.5;
                (
                    a,
                    optics::light_gathering(optics::numerical_aperture(a.to_radians()), f),
                )
            })
            .collect()
    };
    let top = optics::light_gathering(
        optics::numerical_aperture(alpha_max.to_radians()),
        0.5_f64.max(f_design),
    );
    let mut ch = Chart::new(
        "fig-light-gathering-svg",
        "Light-gathering ability L against collimation angle",
        Axis::new(0.0, alpha_max, "collimation angle α (deg)"),
        Axis::new(0.0, top * 1.04, "light-gathering ability L = (NA·f)² (1)"),
    );
    for (k, (name, f)) in [
        ("f = 1/2 (g = 0)", 0.5),
        ("f = 3/8", 0.375),
        ("f = 1/4 (g = w/2)", 0.25),
    ]
    .into_iter()
    .enumerate()
    {
        ch.series.push(Series {
            name: name.into(),
            points: curve(f),
            colour: k,
            dashed: false,
            data: vec![("f".into(), num(f))],
        });
    }
    if [0.5, 0.375, 0.25]
        .iter()
        .all(|&f| (f - f_design).abs() > 1e-9)
    {
        ch.series.push(Series {
            name: format!("this design, f = {}", round_sig(f_design, 4)),
            points: curve(f_design),
            colour: 3,
            dashed: true,
            data: vec![("f".into(), num(f_design))],
        });
    }
    let l = optics::light_gathering(
        optics::numerical_aperture(c.alpha_deg.to_radians()),
        f_design,
    );
    ch.markers.push(Marker {
        x: c.alpha_deg,
        y: l,
        // Labelled in the inset, where there is room beside the point.
        label: String::new(),
        colour: 3,
    });
    // Inset: the same curves zoomed to α ≤ 2.5 × the design's and L ≤ 3 × its L, so the
    // design point is not flat on the axis. Top left, where the curves are lowest.
    let (ix, iy, iw, ih) = (72.0 + 14.0, 16.0 + 10.0, 260.0, 130.0);
    ch.keep_out
        .push([ix - 40.0, iy - 4.0, iw + 44.0, ih + 24.0]);
    let xmax = (2.5 * c.alpha_deg).min(alpha_max);
    // The design point at a third of the inset's height; curves leave through the top.
    let ymax = 3.0 * l;
    let mut svg_text = ch.render();
    let mut g = String::new();
    let mx = |v: f64| ix + v / xmax * iw;
    let my = |v: f64| iy + ih - v / ymax * ih;
    let _ = write!(
        g,
        r##"<g class="inset" data-x-domain="0 {}" data-y-domain="0 {}" data-x-range="{} {}" data-y-range="{} {}"><rect x="{}" y="{}" width="{}" height="{}" fill="#ffffff" stroke="#333333"/>"##,
        num(xmax),
        num(ymax),
        px(ix),
        px(ix + iw),
        px(iy + ih),
        px(iy),
        px(ix),
        px(iy),
        px(iw),
        px(ih)
    );
    for se in &ch.series {
        let pts: Vec<String> = se
            .points
            .iter()
            .filter(|p| p.0 <= xmax && p.1 <= ymax)
            .map(|p| format!("{},{}", px(mx(p.0)), px(my(p.1))))
            .collect();
        let _ = write!(
            g,
            r#"<polyline class="inset-series" data-series="{}" points="{}" fill="none" stroke="{}" stroke-width="1.5"{}/>"#,
            esc(&se.name),
            pts.join(" "),
            svg::COLOURS[se.colour % svg::COLOURS.len()],
            if se.dashed {
                r#" stroke-dasharray="4 3""#
            } else {
                ""
            }
        );
    }
    let _ = write!(
        g,
        r##"<circle class="inset-marker" data-x="{}" data-y="{}" cx="{}" cy="{}" r="4" fill="{}" stroke="#000000"/><text x="{}" y="{}" font-size="10" text-anchor="middle">0</text><text x="{}" y="{}" font-size="10" text-anchor="middle">{}°</text><text x="{}" y="{}" font-size="10" text-anchor="end">{}</text><text x="{}" y="{}" font-size="10" text-anchor="end">0</text><text x="{}" y="{}" font-size="10">zoom: α ≤ {}°, L ≤ {}</text><text class="inset-label" x="{}" y="{}" font-size="10">● this design: α = {}°, L = {}</text></g>"##,
        num(c.alpha_deg),
        num(l),
        px(mx(c.alpha_deg)),
        px(my(l)),
        svg::COLOURS[3],
        px(ix),
        px(iy + ih + 11.0),
        px(ix + iw),
        px(iy + ih + 11.0),
        round_sig(xmax, 3),
        px(ix - 3.0),
        px(iy + 8.0),
        round_sig(ymax, 2),
        px(ix - 3.0),
        px(iy + ih),
        px(ix + 20.0),
        px(iy + ih + 11.0),
        round_sig(xmax, 3),
        round_sig(ymax, 2),
        px(ix),
        px(iy + ih + 24.0),
        round_sig(c.alpha_deg, 4),
        round_sig(l, 4)
    );
    if let Some(pos) = svg_text.rfind("</svg>") {
        svg_text.insert_str(pos, &g);
    }
    svg_text
}

/// The paper's example flat angles of Fig. 9, degrees: the small-angle limit (drawn at
/// 0.01°), the printed prototype's 15.19° and 90°.
pub const FIG9_ANGLES_DEG: [f64; 3] = [0.01, 15.19, 90.0];

/// **Fig. 9** as the paper draws it: the relative change α_κ/α₀ − 1 (per cent) against the
/// curvature κ from 0 to κₘ = [`optics::sweep_kappa_max`] (the range of
/// `soller optics --sweep-bend`). Solid: the design's flat α₀ at the three heights of
/// [`optics::sweep_heights`] (H, H/20, H/800; each with the hole a = H·tan(α₀/2)), the same
/// curves `optics --sweep-bend` tabulates. Dashed: the paper's example angles → 0°, 15.19°
/// and 90° at this design's H. A vertical line marks κ = π/W, the curvature that bends the
/// design's width W to 180°; a marker the design itself when bent.
pub fn alpha_curvature(design: &Design) -> String {
    let c = &design.collimator;
    let a = c.hole_width();
    let k_design = c.curvature();
    let width = c.outline.bend_width();
    let alpha0 = optics::alpha_flat_rad(c.height, a);
    let km = optics::sweep_kappa_max(k_design, Some(width));
    let n = 200;
    let mut ch = Chart::new(
        "fig-alpha-curvature-svg",
        "Relative change of the collimation angle with curvature",
        Axis::new(0.0, km, "curvature κ = 1/r (1/mm, convex)"),
        Axis::new(0.0, 1.0, "α_κ/α₀ − 1 (%)"),
    );
    let curve = |h: f64, al0: f64| -> Vec<(f64, f64)> {
        let hole = h * (al0 / 2.0).tan();
        (0..=n)
            .filter_map(|i| {
                let kappa = km * i as f64 / n as f64;
                optics::alpha_rad(h, hole, kappa)
                    .ok()
                    .map(|al| (kappa, 100.0 * (al / al0 - 1.0)))
            })
            .collect()
    };
    let (mut lo, mut hi): (f64, f64) = (0.0, 0.0);
    let mut push = |ch: &mut Chart, name: String, h: f64, al0: f64, colour: usize, dashed: bool| {
        let pts = curve(h, al0);
        for p in &pts {
            lo = lo.min(p.1);
            hi = hi.max(p.1);
        }
        ch.series.push(Series {
            name,
            points: pts,
            colour,
            dashed,
            data: vec![
                ("height-mm".into(), num(h)),
                ("alpha-flat-deg".into(), num(al0.to_degrees())),
                ("hole-mm".into(), num(h * (al0 / 2.0).tan())),
            ],
        });
    };
    for (k, h) in optics::sweep_heights(c.height).into_iter().enumerate() {
        push(
            &mut ch,
            format!(
                "H = {}, α₀ = {}°{}",
                format_length(h),
                round_sig(alpha0.to_degrees(), 4),
                if k == 0 { " (this design)" } else { "" }
            ),
            h,
            alpha0,
            k,
            false,
        );
    }
    for (k, t) in FIG9_ANGLES_DEG.into_iter().enumerate() {
        let name = if t < 1.0 {
            format!("H = {}, α₀ → 0°", format_length(c.height))
        } else {
            format!("H = {}, α₀ = {t}°", format_length(c.height))
        };
        push(&mut ch, name, c.height, t.to_radians(), 3 + k, true);
    }
    // Round-off puts a −1e-14 at κ = 0; it must not open a negative decade.
    let lo = if lo > -1e-9 { 0.0 } else { lo };
    ch.y = Axis::nice(lo, hi.max(1e-3), "α_κ/α₀ − 1 (%)");
    if k_design > 0.0
        && let Ok(al) = optics::alpha_rad(c.height, a, k_design)
    {
        ch.markers.push(Marker {
            x: k_design,
            y: 100.0 * (al / alpha0 - 1.0),
            label: format!(
                "{}: κ = {} 1/mm, {}%",
                design.name,
                round_sig(k_design, 4),
                round_sig(100.0 * (al / alpha0 - 1.0), 3)
            ),
            colour: 0,
        });
    }
    ch.lines.push(RefLine {
        horizontal: false,
        at: std::f64::consts::PI / width,
        label: format!("180° bend of W = {}", format_length(width)),
    });
    ch.render()
}

/// Blur diameter b (Eq. 3) and FWHM against distance, the design's distances marked, with a
/// line at the resolution target when the design sets one.
pub fn blur(design: &Design) -> String {
    let c = &design.collimator;
    let alpha = c.alpha_deg.to_radians();
    let dmax_design = design.optics.distances.iter().copied().fold(0.0, f64::max);
    let mut dmax = dmax_design * 1.25;
    if let Some(t) = design.optics.resolution_target {
        dmax = dmax.max(1.25 * t / (2.0 * (alpha / 2.0).tan()));
    }
    let xa = Axis::nice(0.0, dmax, "emitter distance d from the LC (mm)");
    let n = 100;
    let pts = |k: f64| -> Vec<(f64, f64)> {
        (0..=n)
            .map(|i| {
                let d = xa.max * i as f64 / n as f64;
                (d, k * optics::blur_diameter(alpha, d))
            })
            .collect()
    };
    let bmax = optics::blur_diameter(alpha, xa.max);
    let top = design
        .optics
        .resolution_target
        .map_or(bmax, |t| t.max(bmax));
    let mut ch = Chart::new(
        "fig-blur-svg",
        "Blur diameter against distance",
        xa.clone(),
        Axis::nice(0.0, top, "blur (mm)"),
    );
    ch.series.push(Series {
        name: "b = 2·tan(α/2)·d (Eq. 3, PSF base width)".into(),
        points: pts(1.0),
        colour: 0,
        dashed: false,
        data: vec![],
    });
    ch.series.push(Series {
        name: "FWHM ≈ b/2".into(),
        points: pts(0.5),
        colour: 1,
        dashed: true,
        data: vec![],
    });
    for &d in &design.optics.distances {
        let blur = optics::blur_diameter(alpha, d);
        ch.markers.push(Marker {
            x: d,
            y: blur,
            label: format!("d = {}: b = {}", format_length(d), format_length(blur)),
            colour: 0,
        });
    }
    if let Some(t) = design.optics.resolution_target {
        let d = t / (2.0 * (alpha / 2.0).tan());
        ch.lines.push(RefLine {
            horizontal: true,
            at: t,
            label: format!("resolution target b = {}", format_length(t)),
        });
        ch.lines.push(RefLine {
            horizontal: false,
            at: d,
            label: format!("met up to d = {}", format_length(d)),
        });
    }
    ch.render()
}
