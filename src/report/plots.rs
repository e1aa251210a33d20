//! The report's figures, each an inline SVG: light gathering against α (the paper's Fig. 8),
//! α against curvature (Fig. 9), blur against distance, simulated PSFs (Fig. 7) and a
//! dimensioned cross-section of three cells.

use std::fmt::Write;

use base64::Engine;

use crate::design::Design;
use crate::model::Lattice;
use crate::optics;
use crate::psf::{Mode, Psf, PsfError, PsfOptions};
use crate::report::svg::{self, Axis, Chart, Marker, RefLine, Series, esc, num, px};
use crate::units::{format_length, round_sig};

/// Pixels per side of the PSF images in the report (odd: a pixel sits on the foot point).
pub const REPORT_PSF_PIXELS: usize = 101;
/// Samples of the PSF line profiles in the report.
pub const REPORT_PROFILE_SAMPLES: usize = 401;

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

/// One sample of a PSF line profile: (x mm, irradiance, visibility).
type ProfileSample = (f64, f64, f64);

/// One simulated distance: the cell-average PSF, the single-emitter PSF, their profiles.
pub struct PsfPanel {
    /// The cell-average (shift-invariant) PSF.
    pub average: Psf,
    /// The single emitter above a hole centre, on the same window (one scale per distance);
    /// `None` where the pixel is larger than half the pitch, so that the image would be
    /// moiré (the report says "unresolved at this pixel size" instead).
    pub single: Option<Psf>,
    /// The single emitter's profile over the same window; `None` when its sample spacing
    /// exceeds half the pitch (aliased).
    pub single_profile: Option<Vec<(f64, f64, f64)>>,
    /// The lattice pitch, mm.
    pub pitch: f64,
}

impl PsfPanel {
    /// True when the single-emitter image cannot resolve the lattice at this pixel size.
    pub fn unresolved(&self) -> bool {
        self.single.is_none()
    }
}

/// Simulates the report's PSFs at every design distance (coarse and fast: 101 × 101 px),
/// with the wave angular response when the design is not geometric
/// ([`crate::psf::angular_response`]).
/// A distance the simulation refuses (an emitter at the centre of curvature of a concave
/// plate) is left out, and the reason is returned beside the panels for the report to say.
pub fn simulate_panels(design: &Design) -> Result<(Vec<PsfPanel>, Vec<String>), PsfError> {
    let angular = crate::psf::angular_response(&design.collimator, &design.optics)?;
    let mut panels = Vec::new();
    let mut skipped = Vec::new();
    for &d in &design.optics.distances {
        match simulate_panel(design, d, &angular) {
            Ok(p) => panels.push(p),
            Err(e @ PsfError::OutOfRange { .. }) => skipped.push(format!(
                "No PSF is simulated at d = {}: {e}.",
                crate::units::format_length(d)
            )),
            Err(e) => return Err(e),
        }
    }
    Ok((panels, skipped))
}

fn simulate_panel(
    design: &Design,
    d: f64,
    angular: &crate::psf::Angular,
) -> Result<PsfPanel, PsfError> {
    let c = &design.collimator;
    let mut o = PsfOptions::new(d);
    o.pixels = REPORT_PSF_PIXELS;
    o.profile_samples = REPORT_PROFILE_SAMPLES;
    o.angular = angular.clone();
    let average = design.psf(&o)?;
    // One scale per distance: the single emitter on the cell average's window. The profile
    // axis spans ±max(window/2, 0.6·b) (see psf_figure), sampled as finely as the average's.
    let window = average.stats.window_mm;
    let b = average.stats.eq3_blur_diameter_mm;
    let span = window.max(1.2 * b);
    let mut s = o.clone();
    s.mode = Mode::Single;
    s.window = Some(window);
    let resolved = average.stats.pixel_mm <= c.pitch / 2.0;
    let single = if resolved {
        Some(design.psf(&s)?)
    } else {
        None
    };
    let single_profile = if span / REPORT_PROFILE_SAMPLES as f64 <= c.pitch / 2.0 {
        let mut f = s.clone();
        f.window = Some(span);
        f.pixels = 3;
        Some(design.psf(&f)?.profile)
    } else {
        None
    };
    Ok(PsfPanel {
        average,
        single,
        single_profile,
        pitch: c.pitch,
    })
}

fn png_uri(p: &Psf) -> Result<String, PsfError> {
    let bytes = p.png(8)?;
    Ok(format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ))
}

/// **Fig. 7**: the simulated PSFs, one row per distance: the cell-average image, the
/// single-emitter image (each with a scale bar) and both line profiles.
pub fn psf_figure(panels: &[PsfPanel]) -> Result<String, PsfError> {
    let img = 180.0;
    let row_h = img + 58.0;
    let w = 2.0 * img + 40.0 + 330.0;
    let h = row_h * panels.len() as f64 + 8.0;
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" id="fig-psf-svg" class="chart" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" font-family="Helvetica, Arial, sans-serif" font-size="12"><title>Simulated point-spread functions</title><rect x="0" y="0" width="{w}" height="{h}" fill="#ffffff"/>"##
    );
    for (k, p) in panels.iter().enumerate() {
        let y0 = k as f64 * row_h + 18.0;
        let st = &p.average.stats;
        let _ = write!(
            s,
            r#"<g class="psf-panel" data-angular="{}" data-window-mm="{}" data-distance-mm="{}" data-support-x-mm="{}" data-eq3-b-mm="{}" data-pixel-mm="{}" data-light-vs-open-plane="{}">"#,
            st.angular_response,
            num(st.window_mm),
            num(st.distance_mm),
            num(st.support_x_mm),
            num(st.eq3_blur_diameter_mm),
            num(st.pixel_mm),
            num(st.light_gathered_vs_open_plane)
        );
        let _ = write!(
            s,
            r#"<text x="4" y="{}" font-weight="bold">d = {}</text>"#,
            px(y0 - 4.0),
            esc(&format_length(st.distance_mm))
        );
        // One scale per distance: both images cover the same window, with the same bar.
        let win = st.window_mm;
        let bar = svg::nice_step(win / 4.0, 1);
        let bw = bar / win * img;
        for j in 0..2 {
            let x = 4.0 + j as f64 * (img + 16.0);
            let (psf, label) = if j == 0 {
                (
                    Some(&p.average),
                    "cell average (shift-invariant)".to_string(),
                )
            } else {
                (p.single.as_ref(), "single emitter over a hole".to_string())
            };
            match psf {
                Some(psf) => {
                    let _ = write!(
                        s,
                        r##"<image class="psf-image" data-window-mm="{}" x="{}" y="{}" width="{img}" height="{img}" preserveAspectRatio="none" style="image-rendering:pixelated" href="{}"/><rect x="{}" y="{}" width="{img}" height="{img}" fill="none" stroke="#333333"/>"##,
                        num(psf.stats.window_mm),
                        px(x),
                        px(y0),
                        png_uri(psf)?,
                        px(x),
                        px(y0)
                    );
                }
                None => {
                    // Pixels larger than half the pitch: the image would be moiré.
                    let _ = write!(
                        s,
                        r##"<rect class="psf-unresolved" data-pixel-mm="{}" data-pitch-mm="{}" x="{}" y="{}" width="{img}" height="{img}" fill="#eeeeee" stroke="#333333"/><text x="{}" y="{}" text-anchor="middle">unresolved at this pixel size</text><text x="{}" y="{}" text-anchor="middle" font-size="10">pixel {} on a {} pitch</text>"##,
                        num(st.pixel_mm),
                        num(p.pitch),
                        px(x),
                        px(y0),
                        px(x + img / 2.0),
                        px(y0 + img / 2.0 - 6.0),
                        px(x + img / 2.0),
                        px(y0 + img / 2.0 + 10.0),
                        esc(&format_length(st.pixel_mm)),
                        esc(&format_length(p.pitch))
                    );
                }
            }
            // Scale bar: a round length near a quarter of the window, the same on both.
            let _ = write!(
                s,
                r##"<rect class="scale-backing" x="{}" y="{}" width="{}" height="24" fill="#000000" fill-opacity="0.6"/>"##,
                px(x + 4.0),
                px(y0 + img - 30.0),
                px((bw + 8.0).max(64.0))
            );
            let _ = write!(
                s,
                r##"<line class="scale-bar" data-length-mm="{}" x1="{}" y1="{}" x2="{}" y2="{}" stroke="#ffffff" stroke-width="3"/><text x="{}" y="{}" fill="#ffffff" font-size="11">{}</text>"##,
                num(bar),
                px(x + 8.0),
                px(y0 + img - 10.0),
                px(x + 8.0 + bw),
                px(y0 + img - 10.0),
                px(x + 8.0),
                px(y0 + img - 16.0),
                esc(&format_length(bar))
            );
            let _ = write!(
                s,
                r#"<text x="{}" y="{}">{}</text>"#,
                px(x),
                px(y0 + img + 14.0),
                esc(&label)
            );
        }
        // Profiles, each normalised to its own peak, over ±max(window/2, 0.6·b): the
        // single emitter's from the full-window simulation, so neither is cut short.
        let gx = 4.0 + 2.0 * (img + 16.0) + 46.0;
        let gw = w - gx - 12.0;
        let gh = img;
        let b_eq3 = st.eq3_blur_diameter_mm;
        let half = (p.average.stats.window_mm / 2.0).max(0.6 * b_eq3);
        let xa = svg::Axis::nice(-half, half, "x (mm)");
        let half = xa.max.max(-xa.min);
        let win = 2.0 * half;
        let _ = write!(
            s,
            r##"<rect class="profile-axes" data-x-domain="{} {}" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333333"/>"##,
            num(-half),
            num(half),
            px(gx),
            px(y0),
            px(gw),
            px(gh)
        );
        for t in svg::Axis::new(-half, half, "").ticks(6) {
            let xx = gx + (t / win + 0.5) * gw;
            let _ = write!(
                s,
                r##"<line class="tick" x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#333333"/><text class="tick-label" x="{0}" y="{3}" font-size="10" text-anchor="middle">{4}</text>"##,
                px(xx),
                px(y0 + gh),
                px(y0 + gh + 4.0),
                px(y0 + gh + 14.0),
                esc(&svg::tick_label(t))
            );
        }
        for t in [0.0, 0.5, 1.0] {
            let yy = y0 + gh - t * gh * 0.95;
            let _ = write!(
                s,
                r##"<line class="tick" x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#333333"/><text class="tick-label" x="{3}" y="{4}" font-size="10" text-anchor="end">{5}</text>"##,
                px(gx - 4.0),
                px(yy),
                px(gx),
                px(gx - 6.0),
                px(yy + 3.0),
                t
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" font-size="10" text-anchor="middle" transform="rotate(-90 {} {})">relative intensity</text>"#,
            px(gx - 30.0),
            px(y0 + gh / 2.0),
            px(gx - 30.0),
            px(y0 + gh / 2.0)
        );
        let series: Vec<(&str, &[ProfileSample])> =
            std::iter::once(("cell average", p.average.profile.as_slice()))
                .chain(p.single_profile.as_deref().map(|q| ("single emitter", q)))
                .collect();
        for (j, (name, profile)) in series.into_iter().enumerate() {
            let peak = profile.iter().map(|q| q.1).fold(0.0, f64::max);
            let pts: Vec<String> = profile
                .iter()
                .filter(|q| q.0.abs() <= half)
                .map(|q| {
                    let xx = gx + (q.0 / win + 0.5) * gw;
                    let yy = y0 + gh - if peak > 0.0 { q.1 / peak } else { 0.0 } * gh * 0.95;
                    format!("{},{}", px(xx), px(yy))
                })
                .collect();
            let data: Vec<String> = profile
                .iter()
                .filter(|q| q.0.abs() <= half)
                .map(|q| {
                    format!(
                        "{},{}",
                        num(q.0),
                        num(if peak > 0.0 { q.1 / peak } else { 0.0 })
                    )
                })
                .collect();
            let _ = write!(
                s,
                r#"<polyline class="series" data-series="{}" data-points="{}" points="{}" fill="none" stroke="{}" stroke-width="{}"/>"#,
                name,
                data.join(" "),
                pts.join(" "),
                svg::COLOURS[j],
                if j == 0 { 2 } else { 1 }
            );
        }
        if p.single_profile.is_none() {
            let _ = write!(
                s,
                r#"<text class="profile-unresolved" x="{}" y="{}" font-size="10">single-emitter profile unresolved at this sampling (pitch {})</text>"#,
                px(gx + 4.0),
                px(y0 + 12.0),
                esc(&format_length(p.pitch))
            );
        }
        // Eq. 3 support edges.
        let b = st.eq3_blur_diameter_mm;
        for sign in [-1.0, 1.0] {
            let xx = gx + (sign * b / 2.0 / win + 0.5) * gw;
            let _ = write!(
                s,
                r##"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#555555" stroke-dasharray="2 3"/>"##,
                px(xx),
                px(y0),
                px(y0 + gh)
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}">profiles along x (mm); dashed: ±b/2 = ±{} (Eq. 3)</text></g>"#,
            px(gx),
            px(y0 + gh + 28.0),
            esc(&format_length(b / 2.0))
        );
    }
    s.push_str("</svg>");
    Ok(s)
}

/// A dimensioned cross-section of three cells through hole centres (to scale), with the
/// steepest ray through the middle hole (α/2 on each side of the axis).
pub fn cross_section(design: &Design) -> String {
    let c = &design.collimator;
    let (hh, w, g) = (c.height, c.pitch, c.wall);
    let a = w - g;
    let (vw, vh) = (640.0, 410.0);
    let (bx, by, bw, bh) = (110.0, 66.0, 420.0, 260.0);
    // Three cells: walls centred at 0, w, 2w, 3w, half walls at the ends.
    let span = 3.0 * w;
    let scale = (bw / span).min(bh / hh);
    let ox = bx + (bw - span * scale) / 2.0;
    let oy = by + (bh + hh * scale) / 2.0; // bottom (LC side)
    let x = |v: f64| ox + v * scale;
    let y = |v: f64| oy - v * scale;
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
    let alpha0 = optics::alpha_flat_rad(hh, a).to_degrees();
    let _ = write!(
        s,
        r##"<text class="alpha-label" data-alpha-deg="{}" x="{}" y="{}" fill="#D55E00">α₀ = {}° (flat)</text><text x="{}" y="{}" fill="#D55E00">α₀/2 = atan(a/H)</text>"##,
        num(alpha0),
        px(x(span) + 16.0),
        px((y(0.0) + y(hh)) / 2.0),
        round_sig(alpha0, 5),
        px(x(span) + 16.0),
        px((y(0.0) + y(hh)) / 2.0 + 16.0)
    );
    if c.lattice == Lattice::Hexagonal
        && let Ok(ac) = optics::alpha_rad(hh, 2.0 * a / 3f64.sqrt(), c.curvature())
    {
        let _ = write!(
            s,
            r##"<text class="alpha-corners-label" data-alpha-deg="{}" x="{}" y="{}" fill="#333333">across corners: α_c = {}°</text>"##,
            num(ac.to_degrees()),
            px(x(span) + 16.0),
            px((y(0.0) + y(hh)) / 2.0 + 48.0),
            round_sig(ac.to_degrees(), 5)
        );
    }
    if c.bend_radius.is_some() {
        let _ = write!(
            s,
            r##"<text class="alpha-label" data-alpha-deg="{}" x="{}" y="{}" fill="#333333">bent: α = {}° (Eq. 1)</text>"##,
            num(c.alpha_deg),
            px(x(span) + 16.0),
            px((y(0.0) + y(hh)) / 2.0 + 32.0),
            round_sig(c.alpha_deg, 5)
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
