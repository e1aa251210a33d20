//! The PSF simulation proper: the image, the line profile and the figures of one emitter
//! distance.
//!
//! # Design
//!
//! [`simulate`] checks the options, builds the [`Scene`], then takes one of two paths: on the
//! flat square lattice the visibility is separable, so one axis profile per axis (averaged
//! over the emitter phases, or the open fraction times T(θ) for the wave response) is
//! multiplied out; every other lattice or bend tests each pixel against every emitter
//! position, rows in parallel (rayon). The support, the transmitted fractions, the gathered
//! light and the notes are then measured from the image (see the `psf` module doc for the
//! model and the two PSFs).

use crate::model::{Collimator, Lattice};
use crate::optics;
use crate::units::format_length;
use crate::wave;

use super::scene::Scene;
use super::{Angular, Mode, Psf, PsfError, PsfOptions, PsfStats, PsfUnits, WaveResponse, bad};

/// Pixels per side of a bent plate's field images (apex, edge), at most.
const FIELD_PIXELS: usize = 255;

/// Phase offsets across one period: `n` evenly spaced midpoints of [−p/2, p/2).
fn phases(n: usize, period: f64) -> Vec<f64> {
    (0..n)
        .map(|k| ((k as f64 + 0.5) / n as f64 - 0.5) * period)
        .collect()
}

/// Simulates the PSF of the collimator `c` (of the design called `name`, which the statistics
/// and the CSV header carry) for `opts`.
pub fn simulate(name: &str, c: &Collimator, opts: &PsfOptions) -> Result<Psf, PsfError> {
    let d = opts.distance;
    if !(d.is_finite() && d > c.height) {
        return Err(bad(
            "distance",
            format_length(d),
            format!(
                "must exceed the collimator height {} (the emitter is above the plate)",
                format_length(c.height)
            ),
        ));
    }
    if let Some(r) = c.bend_radius
        && r < 0.0
        && (r + d).abs() < 1e-12
    {
        return Err(bad(
            "distance",
            format_length(d),
            "an emitter at the centre of curvature of a concave plate sees every hole edge-on",
        ));
    }
    if !(3..=8193).contains(&opts.pixels) {
        return Err(bad("pixels", opts.pixels.to_string(), "must be 3 to 8193"));
    }
    if !(3..=1_000_001).contains(&opts.profile_samples) {
        return Err(bad(
            "profile samples",
            opts.profile_samples.to_string(),
            "must be 3 to 1000001",
        ));
    }
    let scene = Scene {
        lattice: c.lattice,
        pitch: c.pitch,
        hole: c.hole_width(),
        height: c.height,
        bend: c.bend_radius,
    };
    let alpha = c.alpha_deg.to_radians();
    let b = optics::blur_diameter(alpha, d);
    let resp = match &opts.angular {
        Angular::Wave(r) => Some(r.as_ref()),
        _ => None,
    };
    let window = match opts.window {
        Some(w) if w.is_finite() && w > 0.0 => w,
        Some(w) => return Err(bad("window", format!("{w}"), "must be a positive length")),
        // Wave: out to where T falls to 5 % of T(0) (capped at 80°).
        None => match resp {
            Some(r) => 1.4 * b.max(2.0 * d * r.angle_below(0.05).min(80f64.to_radians()).tan()),
            None => 1.4 * b,
        },
    };
    let n = opts.pixels;
    let pixel = window / n as f64;
    let coord = |i: usize, m: usize, width: f64| (i as f64 + 0.5) / m as f64 * width - width / 2.0;
    let separable = c.lattice == Lattice::Square && c.bend_radius.is_none();
    // The exact cell average of a bent plate (`field`): each tilted hole's entry aperture
    // against its exit aperture projected along the ray; geometric response, no phase count.
    let bent_exact = c.bend_radius.is_some()
        && resp.is_none()
        && opts.mode == (Mode::CellAverage { phases: None });
    let bent_ap = if bent_exact {
        Some(super::field::BentApertures::of(c).ok_or_else(|| {
            bad(
                "hole width",
                format_length(scene.hole),
                "must be positive, and a concave radius must exceed the height, for the exact cell average",
            )
        })?)
    } else {
        None
    };
    let interior = if c.lattice == Lattice::Hexagonal && c.bend_radius.is_some() && !bent_exact {
        6
    } else {
        0
    };
    let (px, py) = scene.period();
    // The exact cell average (the hole's autocorrelation, `exact`): flat plates, geometric
    // response, no phase count asked for.
    let exact = c.bend_radius.is_none()
        && resp.is_none()
        && opts.mode == (Mode::CellAverage { phases: None });
    let hole_poly = if exact {
        Some(
            super::exact::hole_polygon(c.lattice, scene.hole).ok_or_else(|| {
                bad(
                    "hole width",
                    format_length(scene.hole),
                    "must be positive for the exact cell average",
                )
            })?,
        )
    } else {
        None
    };
    let cell = super::exact::cell_area(c.lattice, c.pitch);
    let nph = match opts.mode {
        _ if exact || bent_exact => 0,
        Mode::Single => 1,
        Mode::CellAverage { phases: Some(k) } => {
            if !(1..=65536).contains(&k) {
                return Err(bad("phases", k.to_string(), "must be 1 to 65536"));
            }
            k
        }
        Mode::CellAverage { phases: None } if separable => {
            // Missing support at each edge ≤ (w / N)·(d / H): keep it under 1/50 pixel, so
            // that pixel quantisation (±½ pixel per edge) dominates.
            let k = (50.0 * c.pitch * d / (c.height * pixel)).ceil();
            k.clamp(16.0, 16384.0) as usize
        }
        Mode::CellAverage { phases: None } => {
            // Non-separable: every pixel tests N² emitter positions; spend about 1.5·10⁶ rays.
            let k = (1.5e6 / (n * n) as f64).sqrt().floor();
            k.clamp(8.0, 64.0) as usize
        }
    };
    let (ph_x, ph_y) = match opts.mode {
        _ if exact || bent_exact => (Vec::new(), Vec::new()),
        Mode::Single => (vec![0.0], vec![0.0]),
        Mode::CellAverage { .. } => (phases(nph, px), phases(nph, py)),
    };
    let [ou, ov] = opts.offset;

    let mut irr = vec![0.0; n * n];
    let mut vis = vec![0.0; n * n];
    let mut profile = Vec::with_capacity(opts.profile_samples);
    let m = opts.profile_samples;
    let fx;
    let fy;
    let fraction_method;
    if separable {
        let single = opts.mode == Mode::Single;
        let open = scene.hole / scene.pitch;
        let axis = |xs: &[f64], ph: &[f64], o: f64| -> Vec<f64> {
            xs.iter()
                .map(|&xi| match resp {
                    // Wave: on a hole (single) or the open fraction a/w (cell average, exact
                    // over a uniform period), times T at the incidence angle.
                    Some(r) => {
                        let on = if single {
                            f64::from(u8::from(scene.axis_hole(o + xi).is_some()))
                        } else {
                            open
                        };
                        on * r.t((xi.abs() / d).atan())
                    }
                    // Exact cell average: (a − |ξ|·H/d)₊ / w, the square's autocorrelation
                    // per axis.
                    None if exact => {
                        (scene.hole - xi.abs() * scene.height / d).max(0.0) / scene.pitch
                    }
                    None => {
                        let k = ph
                            .iter()
                            .filter(|&&p| scene.pass_1d(o + p + xi, o + p, d))
                            .count();
                        k as f64 / ph.len() as f64
                    }
                })
                .collect()
        };
        let xs: Vec<f64> = (0..n).map(|i| coord(i, n, window)).collect();
        let vx = axis(&xs, &ph_x, ou);
        // Row 0 is +v: y decreases down the image.
        let ys: Vec<f64> = xs.iter().rev().copied().collect();
        let vy = axis(&ys, &ph_y, ov);
        for (j, &y) in ys.iter().enumerate() {
            for (i, &x) in xs.iter().enumerate() {
                let v = vx[i] * vy[j];
                let r2 = x * x + y * y + d * d;
                vis[j * n + i] = v;
                irr[j * n + i] = v * d / (r2 * r2.sqrt());
            }
        }
        let pxs: Vec<f64> = (0..m).map(|i| coord(i, m, window)).collect();
        let pv = axis(&pxs, &ph_x, ou);
        let v0 = axis(&[0.0], &ph_y, ov)[0];
        for (i, &x) in pxs.iter().enumerate() {
            let r2 = x * x + d * d;
            let v = pv[i] * v0;
            profile.push((x, v * d / (r2 * r2.sqrt()), v));
        }
        // Per-axis fractions from the fine profile (Eq. 4's lit length over b).
        let step = window / m as f64;
        fx = pv.iter().sum::<f64>() * step / b;
        let pys: Vec<f64> = (0..m).map(|i| coord(i, m, window)).collect();
        fy = axis(&pys, &ph_y, ov).iter().sum::<f64>() * step / b;
        fraction_method = format!(
            "separable square lattice: lit length along each axis over b, from {m} samples"
        );
    } else {
        let emitters: Vec<[f64; 3]> = ph_y
            .iter()
            .flat_map(|&py| ph_x.iter().map(move |&px| (px, py)))
            .map(|(px, py)| scene.map(ou + px, ov + py, d))
            .collect();
        let feet: Vec<(f64, f64)> = ph_y
            .iter()
            .flat_map(|&py| ph_x.iter().map(move |&px| (ou + px, ov + py)))
            .collect();
        let count = emitters.len() as f64;
        let eval = |x: f64, y: f64| -> (f64, f64) {
            if let Some(h) = &hole_poly {
                let v = super::exact::cell_visibility(h, cell, scene.height, d, x, y);
                let r2 = x * x + y * y + d * d;
                return (v * d / (r2 * r2.sqrt()), v);
            }
            if let Some(bh) = &bent_ap {
                // The emitter above the apex (the foot point), landing at arc (x, y).
                let (v, w) = bh.at([0.0, 0.0, d], x, y);
                return (w, v);
            }
            let mut w = 0.0;
            let mut k = 0.0;
            for (e, &(fu, fv)) in emitters.iter().zip(&feet) {
                let hit = match resp {
                    Some(r) => scene.wave_ray(*e, fu + x, fv + y, r),
                    None => scene.ray(*e, fu + x, fv + y, interior).map(|wt| (1.0, wt)),
                };
                if let Some((tv, wt)) = hit {
                    w += wt;
                    k += tv;
                }
            }
            (w / count, k / count)
        };
        use rayon::prelude::*;
        let rows: Vec<Vec<(f64, f64)>> = if hole_poly.is_some() {
            // Flat exact: the hole is mirror-symmetric about both axes (`hole_polygon`) and
            // the pixel centres about the foot point, so one quadrant is clipped and mirrored.
            let h = n.div_ceil(2);
            let quad: Vec<Vec<(f64, f64)>> = (0..h)
                .into_par_iter()
                .map(|j| {
                    let y = -coord(j, n, window);
                    (0..h).map(|i| eval(coord(i, n, window), y)).collect()
                })
                .collect();
            (0..n)
                .map(|j| {
                    let q = &quad[j.min(n - 1 - j)];
                    (0..n).map(|i| q[i.min(n - 1 - i)]).collect()
                })
                .collect()
        } else {
            (0..n)
                .into_par_iter()
                .map(|j| {
                    let y = -coord(j, n, window);
                    (0..n).map(|i| eval(coord(i, n, window), y)).collect()
                })
                .collect()
        };
        for (j, row) in rows.iter().enumerate() {
            for (i, &(w, v)) in row.iter().enumerate() {
                irr[j * n + i] = w;
                vis[j * n + i] = v;
            }
        }
        let pts: Vec<(f64, f64, f64)> = (0..m)
            .into_par_iter()
            .map(|i| {
                let x = coord(i, m, window);
                let (w, v) = eval(x, 0.0);
                (x, w, v)
            })
            .collect();
        profile = pts;
        let f2: f64 = vis.iter().sum::<f64>() * pixel * pixel / (b * b);
        fx = f2.sqrt();
        fy = fx;
        fraction_method = "non-separable lattice or bend: square root of the lit area over b², from the image pixels".into();
    }

    // Support: bounding box of lit pixels (wave: above 5 % of the peak visibility, since T(θ)
    // has no hard edge).
    let lit_min = if resp.is_some() {
        0.05 * vis.iter().copied().fold(0.0, f64::max)
    } else {
        0.0
    };
    let (mut imin, mut imax, mut jmin, mut jmax) = (usize::MAX, 0usize, usize::MAX, 0usize);
    for j in 0..n {
        for i in 0..n {
            if vis[j * n + i] > lit_min {
                imin = imin.min(i);
                imax = imax.max(i);
                jmin = jmin.min(j);
                jmax = jmax.max(j);
            }
        }
    }
    let lit = imin != usize::MAX;
    let (sx, sy) = if lit {
        (
            (imax - imin + 1) as f64 * pixel,
            (jmax - jmin + 1) as f64 * pixel,
        )
    } else {
        (0.0, 0.0)
    };
    let clipped = lit && (imin == 0 || jmin == 0 || imax == n - 1 || jmax == n - 1);
    let gathered: f64 = irr.iter().sum::<f64>() * pixel * pixel;
    let f2 = vis.iter().sum::<f64>() * pixel * pixel / (b * b);
    let half = b / 2.0;
    let omega_support = 4.0 * (half * half / (d * (d * d + 2.0 * half * half).sqrt())).atan();
    let f = optics::transmission_1d(c.pitch, c.wall);
    let na = optics::numerical_aperture(alpha);
    let peak = irr.iter().copied().fold(0.0, f64::max);
    // A bent plate's field-dependent PSF: apex, field edge and the blur map (geometric).
    let field = if resp.is_none() {
        super::field::field_psf(c, d)
    } else {
        None
    };
    let field_images = match (&field, super::field::BentApertures::of(c)) {
        (Some(f), Some(bh)) => {
            let span = [&f.apex, &f.edge]
                .iter()
                .map(|p| p.support_u_mm.max(p.support_v_mm))
                .fold(0.0, f64::max);
            let m = n.min(FIELD_PIXELS);
            vec![
                bh.image(0.0, d, m, 1.4 * span),
                bh.image(f.field_edge_mm, d, m, 1.4 * span),
            ]
        }
        _ => Vec::new(),
    };
    let mut notes = Vec::new();
    match &opts.angular {
        Angular::GeometricFallback(reason) => notes.push(reason.clone()),
        Angular::Wave(r) => {
            notes.push(r.approximation());
            notes.push("wave PSF: visibility is the transmission-weighted open fraction, the support is where it exceeds 5 % of its peak, and the transmitted fractions are the wave analogue of Eq. 4 (T-weighted lit length over Eq. 3's b)".into());
            if separable && matches!(opts.mode, Mode::CellAverage { .. }) {
                notes.push("wave cell average on the flat square lattice: the open fraction a/w per axis is exact, so phases_per_axis is not used".into());
            }
            notes.extend(wave::caveats(r.wall_index).into_iter().skip(1));
            if c.lattice == Lattice::Hexagonal {
                notes.push("hexagonal holes: the wave response of the across-flats width is used along both axes".into());
            }
        }
        Angular::Geometric => {}
    }
    if c.bend_radius.is_some() {
        notes.push(format!(
            "bent plate (r = {}): image coordinates are arc lengths on the LC; Eq. 3 uses the bent α, which the flat-LC formula only approximates",
            format_length(c.bend_radius.unwrap_or(0.0))
        ));
        notes.push(match &field {
            Some(f) => format!("bent plate: {}", f.why_not_eq3),
            None => "bent plate: away from the foot point the holes tilt radially (away from the emitter when convex, towards it when concave), so the support along the bend differs from Eq. 3's b, which assumes parallel holes; that difference is geometry, not sampling error".into(),
        });
        notes.push(
            "light_gathered_vs_open_plane divides by 2π W, the power an open flat plane receives"
                .into(),
        );
    }
    if interior > 0 {
        notes.push(format!(
            "bent hexagonal lattice: walls are not planes, so each ray is tested at its end points and {interior} interior points"
        ));
    }
    if b > c.outline.smaller_dimension() {
        notes.push(format!(
            "the PSF support b = {} is larger than the plate ({}): the lattice is simulated as unbounded",
            format_length(b),
            format_length(c.outline.smaller_dimension())
        ));
    }
    if !exact && !bent_exact && !separable && matches!(opts.mode, Mode::CellAverage { .. }) {
        let short = px.max(py) / nph as f64 * d / c.height;
        if short > pixel {
            notes.push(format!(
                "sampling: the cell average over {nph} × {nph} emitter positions may lose up to {} of support at each edge (period / N · d / H), a numerical shortfall that a larger --phases shrinks{}",
                format_length(short),
                if c.bend_radius.is_some() {
                    "; the exact default (no --phases) has none. The rest of a bent plate's difference from Eq. 3 is the holes' tilt, not sampling"
                } else {
                    "; the exact default (no --phases) has none"
                }
            ));
        }
    }
    if clipped {
        notes.push("the lit region touches the image border: enlarge the window".into());
    }
    let stats = PsfStats {
        design: name.to_string(),
        mode: match opts.mode {
            Mode::Single => "single emitter".into(),
            Mode::CellAverage { .. } => "cell average".into(),
        },
        phases_per_axis: nph,
        method: match opts.mode {
            _ if exact && separable => "exact: the hole's autocorrelation over the cell area, for the square hole the closed form (a − |sx|)₊(a − |sy|)₊ / w², no sampling".into(),
            _ if exact => "exact: the hole's autocorrelation over the cell area, by convex polygon clipping, no sampling".into(),
            _ if bent_exact => "exact (bent): each tilted hole's entry aperture intersected with its exit aperture projected along the ray, by convex polygon clipping, over the cell area; emitter above the apex, no sampling".into(),
            Mode::Single => "single emitter: exact ray visibility".into(),
            Mode::CellAverage { .. } if separable && resp.is_some() => "exact open fraction: a/w per axis times the wave T(θ)".into(),
            Mode::CellAverage { .. } => format!("sampled: {nph} × {nph} emitter phases over one lattice period"),
        },
        distance_mm: d,
        offset_mm: opts.offset,
        pixels: n,
        pixel_mm: pixel,
        window_mm: window,
        alpha_deg: c.alpha_deg,
        support_x_mm: sx,
        support_y_mm: sy,
        eq3_blur_diameter_mm: b,
        support_error_pixels: (sx - b) / pixel,
        transmitted_fraction_x: fx,
        transmitted_fraction_y: fy,
        transmitted_fraction_2d: f2,
        eq5_transmission_1d: f,
        fraction_method,
        gathered_w: gathered,
        light_gathered_vs_open_plane: gathered / (2.0 * std::f64::consts::PI),
        light_gathered_vs_open_support: gathered / omega_support,
        eq6_light_gathering: optics::light_gathering(na, f),
        peak_irradiance_w_per_mm2: peak,
        clipped,
        angular_response: match &opts.angular {
            Angular::Wave(_) => "wave",
            Angular::GeometricFallback(_) => "geometric-fallback",
            Angular::Geometric => "geometric",
        },
        approximation: resp.map(WaveResponse::approximation),
        wave_fwhm_at_distance_mm: resp
            .and_then(|r| r.acceptance_fwhm_deg)
            .map(|f| 2.0 * d * (f.to_radians() / 2.0).tan()),
        field,
        notes,
        units: PsfUnits {
            length: "mm",
            irradiance: "W/mm² for a 1 W/sr isotropic emitter",
            angle: "deg",
        },
    };
    Ok(Psf {
        n,
        pixel,
        irradiance: irr,
        visibility: vis,
        profile,
        stats,
        field: field_images,
    })
}
