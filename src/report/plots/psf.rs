//! The simulated PSFs of the report (Fig. 7): one panel per distance, the cell-average and
//! the single-emitter image (16-bit PNG inlined as data URIs, with scale bars) and both line
//! profiles, simulated at [`REPORT_PSF_PIXELS`] pixels and [`REPORT_PROFILE_SAMPLES`]
//! samples.

use std::fmt::Write;

use base64::Engine;

use crate::design::Design;
use crate::psf::{Mode, Psf, PsfError, PsfOptions};
use crate::report::svg::{self, esc, num, px};
use crate::units::format_length;

use super::{REPORT_PROFILE_SAMPLES, REPORT_PSF_PIXELS};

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
    // Below the images: their labels; below the profiles: the axis label on two lines.
    let row_h = img + 66.0;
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
            r#"<g class="psf-panel" data-method="{}" data-angular="{}" data-window-mm="{}" data-distance-mm="{}" data-support-x-mm="{}" data-eq3-b-mm="{}" data-pixel-mm="{}" data-light-vs-open-plane="{}">"#,
            esc(&st.method),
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
                    format!(
                        "cell average, {}",
                        if st.method.starts_with("sampled") {
                            format!("sampled {0}×{0}", st.phases_per_axis)
                        } else {
                            st.method.split(':').next().unwrap_or_default().to_string()
                        }
                    ),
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
                r##"<rect x="{4}" y="{5}" width="176" height="28" fill="#ffffff" fill-opacity="0.85"/><text class="profile-unresolved" x="{0}" y="{1}" font-size="10">single-emitter profile unresolved</text><text class="profile-unresolved" x="{0}" y="{2}" font-size="10">at this sampling (pitch {3})</text>"##,
                px(gx + 4.0),
                px(y0 + 12.0),
                px(y0 + 24.0),
                esc(&format_length(p.pitch)),
                px(gx + 1.0),
                px(y0 + 1.0)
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
        // The axis label, centred under the profiles on two lines so that it fits the
        // figure's width whatever the length of ±b/2.
        let _ = write!(
            s,
            r#"<text class="axis-label" x="{0}" y="{1}" font-size="11" text-anchor="middle">profiles along x (mm)</text><text class="axis-label" x="{0}" y="{2}" font-size="11" text-anchor="middle">dashed: ±b/2 = ±{3} (Eq. 3)</text></g>"#,
            px(gx + gw / 2.0),
            px(y0 + gh + 28.0),
            px(y0 + gh + 42.0),
            esc(&format_length(b / 2.0))
        );
    }
    s.push_str("</svg>");
    Ok(s)
}

/// The blur map of a bent plate across the film (`psf.json`'s `field`): the support along
/// and across the bend against the emitter's position from the apex to the field's edge, one
/// pair per distance, with Eq. 3's b dashed. `None` for a flat plate (or the wave response,
/// which has no field map).
pub fn psf_field_chart(panels: &[PsfPanel]) -> Option<String> {
    let fields: Vec<&crate::psf::field::FieldPsf> = panels
        .iter()
        .filter_map(|p| p.average.stats.field.as_ref())
        .collect();
    let edge = fields.first()?.field_edge_mm;
    let hi = fields
        .iter()
        .flat_map(|f| {
            f.map
                .iter()
                .map(|p| p.support_u_mm.max(p.support_v_mm))
                .chain([f.eq3_blur_diameter_mm])
        })
        .fold(0.0, f64::max);
    let mut ch = svg::Chart::new(
        "fig-psf-field-svg",
        "Blur diameter across the film of the bent plate",
        svg::Axis::new(0.0, edge, "emitter position x from the apex (mm)"),
        svg::Axis::nice(0.0, hi * 1.05, "blur diameter, support width (mm)"),
    );
    for (k, f) in fields.iter().enumerate() {
        let d = format_length(f.distance_mm);
        let data = vec![
            ("distance-mm".to_string(), num(f.distance_mm)),
            ("method".to_string(), f.method.clone()),
        ];
        let pts = |g: fn(&crate::psf::field::FieldPoint) -> f64| -> Vec<(f64, f64)> {
            f.map.iter().map(|p| (p.field_x_mm, g(p))).collect()
        };
        ch.series.push(svg::Series {
            name: format!("along the bend, d = {d}"),
            points: pts(|p| p.support_u_mm),
            colour: 2 * k,
            dashed: false,
            data: data.clone(),
        });
        ch.series.push(svg::Series {
            name: format!("across the bend, d = {d}"),
            points: pts(|p| p.support_v_mm),
            colour: 2 * k + 1,
            dashed: false,
            data,
        });
        ch.series.push(svg::Series {
            name: format!("Eq. 3's b, d = {d}"),
            points: vec![
                (0.0, f.eq3_blur_diameter_mm),
                (edge, f.eq3_blur_diameter_mm),
            ],
            colour: 2 * k,
            dashed: true,
            data: vec![("distance-mm".to_string(), num(f.distance_mm))],
        });
    }
    Some(ch.render())
}
