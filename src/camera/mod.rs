//! The camera simulation: the paper's imaging chain end to end (Sec. 3, Eq. 7–9, Fig. 6).
//!
//! # The chain
//!
//! 1. **Scene** ([`scene`]): a Lambertian plane parallel to the LC at distance d, sampled on
//!    the N × N reconstruction grid over the sensing area (N = 64 by default, as in the paper).
//! 2. **H** ([`operator`]): the collimator's shift-invariant, cell-averaged PSF at d (from
//!    [`crate::psf`]) or, without the collimator, the bare film's cos³θ/d² response, as a
//!    zero-padded FFT convolution on the pixel grid.
//! 3. **T**: the LC light transport of [`crate::lc::transport`] (6912 × 4096 for the default
//!    film), sparse.
//! 4. **Measurement**: l = T·H·p + e (Eq. 7), e Gaussian at a settable SNR (default
//!    [`DEFAULT_SNR_DB`]) plus an optional uncalibrated ambient offset.
//! 5. **Inverse** ([`inverse`]): the learned linear inverse of Eq. 8–9, in its
//!    sample-covariance form X⁻¹ = Ĉ·Xᵀ·(X·Ĉ·Xᵀ + σ²I)⁻¹ (ridge regression with λ = nσ² on
//!    n dead-leaves training images), solved in the m-space with faer.
//! 6. **Scores** ([`metrics`]): SSIM (Wang et al. 2004, via `iqa`) and PSNR against the truth.
//!
//! # SNR
//!
//! The SNR is per configuration: σ² = P_s / 10^(SNR/10) with P_s the mean power of that
//! configuration's noise-free training measurements. That models an exposure adjusted to the
//! light each configuration gathers (the paper used 300 ms and 100 ms). The default, 40 dB
//! (σ = 1 % of the RMS signal), is the shot-noise limit of a line-scan pixel filled to about
//! 10⁴ photo-electrons (√10⁴ = 100), a typical full well for the line-scan cameras the paper's
//! fibres feed; it is also where the learned inverse's regularisation, not the film's
//! sampling, limits the image.
//!
//! # Radon coverage
//!
//! [`radon_coverage`] is the fraction of line angles θ ∈ [0°, 180°) that some measurement's
//! wedge contains (each wedge spans the directions from one sample-face end through the far
//! neck end to the other); a film under [`COVERAGE_WARN`] gets a warning: it is a
//! limited-angle tomograph.
//!
//! # Outputs
//!
//! [`run`] returns every file in memory as (path relative to the `camera/` folder, bytes):
//! `camera.json`, 16-bit grey PNGs of each truth, sensor image and reconstruction, and
//! `fig-camera.svg`. It does no file I/O. Every file is byte-identical for the same inputs
//! and seed: the measured timings are in [`CameraRun::json`] (and printed by the commands),
//! but written into `camera.json` only when [`CameraOptions::timings`] asks for them.

pub mod figure;
pub mod inverse;
pub mod metrics;
pub mod operator;
pub mod patchwork;
pub mod scene;

use std::time::Instant;

use serde::Serialize;
use serde_json::{Value, json};
use thiserror::Error;

use crate::lc::Lc;
use crate::lc::cut::Sheet;
use crate::lc::fibres::{self, Measurement};
use crate::lc::transport;
use crate::model::{Collimator, InputError};
use operator::{Blur, Forward, Optics, Sparse};
use scene::Image;

/// Default SNR of the measurements, dB (see the module docs).
pub const DEFAULT_SNR_DB: f64 = 40.0;
/// Default number of training images. `benches/camera.rs` (64 × 64, 6912 measurements, two
/// distances with and without collimator) measured 40 s of CPU for n = 20 000, i.e. 20–30 s
/// on 2 dedicated cores, under 1 GB resident; the training moment's share grows linearly with
/// n (about a third of the CPU at 20 000), so n = 20 000 keeps the run inside 60 s with room
/// for parallel inefficiency and slower machines. The paper used 60 000.
pub const DEFAULT_TRAINING: usize = 20_000;
/// Default seed.
pub const DEFAULT_SEED: u64 = 1;
/// Default grid (pixels per side), the paper's 64 × 64.
pub const DEFAULT_PIXELS: usize = 64;
/// Largest grid: the m × m matrices (m = N²) then take 4 × 0.7 GB.
pub const MAX_PIXELS: usize = 96;
/// Coverage below this gets a warning.
pub const COVERAGE_WARN: f64 = 0.99;

/// Errors of the camera simulation.
#[derive(Debug, Error)]
pub enum CameraError {
    /// An option is out of range (exit code 2).
    #[error(transparent)]
    Input(#[from] InputError),
    /// A linear system could not be solved.
    #[error("camera inverse: {0}")]
    Solve(String),
    /// SSIM or PSNR failed.
    #[error("camera metric: {0}")]
    Metric(String),
    /// PNG encoding failed.
    #[error("camera PNG: {0}")]
    Png(String),
    /// The collimator's PSF could not be simulated.
    #[error(transparent)]
    Psf(#[from] crate::psf::PsfError),
    /// `camera.json` could not be serialised.
    #[error("camera.json: {0}")]
    Json(#[source] serde_json::Error),
}

impl CameraError {
    /// True when the user must change the input.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            CameraError::Input(_) | CameraError::Psf(crate::psf::PsfError::OutOfRange { .. })
        )
    }
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraOptions {
    /// Grid N (N × N pixels over the sensing area).
    pub pixels: usize,
    /// Scene distances, mm (each above the collimator).
    pub distances: Vec<f64>,
    /// Training images n.
    pub training: usize,
    /// SNR, dB (`f64::INFINITY` for noise-free measurements).
    pub snr_db: f64,
    /// Seed of the training images and the noise.
    pub seed: u64,
    /// Ambient offset added to every measurement, as a fraction of the mean noise-free
    /// measurement; the inverse does not know it (uncalibrated ambient light).
    pub ambient: f64,
    /// User images: (name as given, PNG bytes).
    pub images: Vec<(String, Vec<u8>)>,
    /// Write the measured timings into `camera.json` (`timings`, and `timings_s` per
    /// configuration). Off by default: the file is then the same bytes on every run.
    pub timings: bool,
    /// The collimator PSF's angular response (wave for a design that is not geometric:
    /// [`crate::psf::angular_response`]).
    pub angular: crate::psf::Angular,
}

impl CameraOptions {
    /// Defaults at the given distances.
    pub fn new(distances: Vec<f64>) -> CameraOptions {
        CameraOptions {
            pixels: DEFAULT_PIXELS,
            distances,
            training: DEFAULT_TRAINING,
            snr_db: DEFAULT_SNR_DB,
            seed: DEFAULT_SEED,
            ambient: 0.0,
            images: Vec::new(),
            timings: false,
            angular: crate::psf::Angular::Geometric,
        }
    }
}

/// One scored reconstruction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Test image name.
    pub image: String,
    /// Scene distance, mm.
    pub distance_mm: f64,
    /// With the collimator (true) or the bare film (false).
    pub collimator: bool,
    /// SSIM of the reconstruction against the truth.
    pub ssim: f64,
    /// PSNR, dB (null when identical).
    pub psnr_db: Option<f64>,
    /// SSIM of the sensor-plane image (mean-matched to the truth) against the truth.
    pub sensor_ssim: f64,
    /// The truth PNG, relative to camera.json.
    pub truth: String,
    /// The reconstruction PNG, relative to camera.json.
    pub reconstruction: String,
    /// The sensor-plane image PNG, relative to camera.json.
    pub sensor: String,
}

/// The result of [`run`].
#[derive(Debug, Clone)]
pub struct CameraRun {
    /// `camera.json` as a value (with `timings` only when [`CameraOptions::timings`] is set).
    pub json: Value,
    /// Wall times of the stages (always measured; written only when asked for).
    pub timings: Timings,
    /// Pixel side on the scene plane, mm.
    pub pixel_mm: f64,
    /// Measurements (rows of T).
    pub measurements: usize,
    /// Every file: (path relative to the camera folder, bytes), camera.json first.
    pub files: Vec<(String, Vec<u8>)>,
    /// The scored rows.
    pub rows: Vec<Row>,
    /// Every image the PNGs hold, unquantised (row-major, row 0 at the top, in the truth's
    /// units): (the PNG's name, as [`Row`] names it, the image). For front ends that want
    /// arrays (the Python package).
    pub images: Vec<(String, Image)>,
    /// Warnings (low Radon coverage).
    pub warnings: Vec<String>,
    /// Radon coverage of the film.
    pub radon_coverage: f64,
}

/// Wall times of the camera simulation's stages, s: the only figures that depend on the
/// machine, so files carry them only when [`CameraOptions::timings`] asks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timings {
    /// Film measurements, T and TᵀT.
    pub transport_s: f64,
    /// Training images and their second moment.
    pub training_s: f64,
    /// Generating the training images.
    pub training_generate_s: f64,
    /// Their second moment Ĉ.
    pub training_moment_s: f64,
    /// The whole simulation.
    pub total_s: f64,
}

/// How the training images are generated (`camera.json`'s `training_model`).
pub const TRAINING_MODEL: &str =
    "dead leaves: discs, radius pdf ∝ r^-3 on [1, N] px, uniform grey in [0, 1], front to back";

/// The simulation's assumptions, in words (`camera.json`'s `assumptions`).
pub const ASSUMPTIONS: [&str; 4] = [
    "scene plane parallel to the LC, same extent as the sensing area, zero outside",
    "isotropic emitters (cos^3 / d^2); the PSF is the collimator's cell average (shift invariant; bent plates use the apex PSF)",
    "the LC film is flat; T from the lc model (wedge overlap x exp(-mu r))",
    "Gaussian noise at a per-configuration SNR; ambient offset uncalibrated",
];

/// The angular interval (degrees, start and width) of the lines through a measurement's wedge.
fn wedge_angles(m: &Measurement) -> (f64, f64) {
    let [f0, f1] = m.sample_face;
    let [n0, n1] = m.neck;
    let dir = |a: [f64; 2], b: [f64; 2]| {
        let v = [b[0] - a[0], b[1] - a[1]];
        let l = v[0].hypot(v[1]);
        [v[0] / l, v[1] / l]
    };
    let (t0, _) = fibres::radon(n1, dir(f0, n1));
    let (t1, _) = fibres::radon(n0, dir(f1, n0));
    let mut w = (t1 - t0).rem_euclid(180.0);
    let mut start = t0;
    if w > 90.0 {
        w = 180.0 - w;
        start = t1;
    }
    (start, w)
}

/// Fraction of θ ∈ [0°, 180°) covered by the wedges of `ms` (0.01° bins).
pub fn radon_coverage(ms: &[Measurement]) -> f64 {
    const BINS: usize = 18_000;
    let mut hit = vec![false; BINS];
    for m in ms {
        let (start, w) = wedge_angles(m);
        let b0 = (start * 100.0).ceil() as i64;
        let b1 = ((start + w) * 100.0).floor() as i64;
        for b in b0..=b1 {
            hit[b.rem_euclid(BINS as i64) as usize] = true;
        }
    }
    hit.iter().filter(|&&h| h).count() as f64 / BINS as f64
}

/// The film's measurements (sampled lines, in row order).
pub fn film_measurements(lc: &Lc) -> Vec<Measurement> {
    fibres::measurements(lc, &Sheet::new(lc))
}

/// T on an N grid, with its transpose.
pub fn film_transport(lc: &Lc, ms: &[Measurement], pixels: usize) -> Sparse {
    Sparse::new(transport::transport(lc, ms, pixels))
}

/// The built-in test images on an N grid: USAF-like target, Siemens star, dead-leaves sample.
pub fn test_images(n: usize, seed: u64) -> Vec<(String, Image)> {
    vec![
        ("usaf".to_string(), scene::usaf_target(n)),
        ("siemens-star".to_string(), scene::siemens_star(n)),
        (
            "dead-leaves".to_string(),
            // A stream index no training image reaches.
            scene::dead_leaves(n, &mut scene::stream(seed, u64::MAX)),
        ),
    ]
}

/// Noisy measurement y = X·p + e + ambient (see the module docs); `k` picks the noise stream.
pub fn measure(
    fwd: &Forward<'_>,
    p: &Image,
    sigma2: f64,
    ambient: f64,
    seed: u64,
    k: u64,
) -> Vec<f64> {
    let mut y = fwd.apply(p);
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let sigma = sigma2.sqrt();
    let mut rng = scene::stream(seed ^ 0x6e6f_6973_6500_0000, k);
    for v in &mut y {
        if sigma > 0.0 {
            *v += sigma * scene::gaussian(&mut rng);
        }
        *v += ambient * mean;
    }
    y
}

/// A distance as it appears in file names: `30mm`, `130mm`, `2.5mm`.
pub fn mm_label(d: f64) -> String {
    format!(
        "{}mm",
        crate::units::length_to_string(d).trim_end_matches(" mm")
    )
    .replace(' ', "")
}

/// Scales an image so that its mean equals `target`'s (an exposure adjustment).
fn mean_matched(img: &Image, target: &Image) -> Image {
    let a: f64 = img.data.iter().sum();
    let b: f64 = target.data.iter().sum();
    let s = if a > 0.0 { b / a } else { 0.0 };
    Image {
        n: img.n,
        data: img.data.iter().map(|v| v * s).collect(),
    }
}

/// Checks the options; errors name the flag.
pub fn check_options(c: &Collimator, o: &CameraOptions) -> Result<(), InputError> {
    if !(11..=MAX_PIXELS).contains(&o.pixels) {
        return Err(InputError::new(
            "--pixels",
            o.pixels.to_string(),
            format!("must be 11 (the SSIM window) to {MAX_PIXELS}"),
        ));
    }
    if o.training == 0 {
        return Err(InputError::new(
            "--train",
            "0",
            "must be at least 1 training image",
        ));
    }
    if o.distances.is_empty() {
        return Err(InputError::new(
            "--distances",
            "(none)",
            "give at least one distance",
        ));
    }
    for &d in &o.distances {
        operator::check_distance(c, d)?;
    }
    if o.snr_db.is_nan() || o.snr_db == f64::NEG_INFINITY {
        return Err(InputError::new(
            "--snr",
            format!("{}", o.snr_db),
            "must be a number of dB (inf for noise-free)",
        ));
    }
    if !(o.ambient.is_finite() && o.ambient >= 0.0) {
        return Err(InputError::new(
            "--ambient",
            format!("{}", o.ambient),
            "must be a finite fraction ≥ 0",
        ));
    }
    Ok(())
}

/// Runs the whole simulation for collimator `c` over film `lc` (see the module docs).
pub fn run(
    name: &str,
    c: &Collimator,
    lc: &Lc,
    o: &CameraOptions,
) -> Result<CameraRun, CameraError> {
    let t_all = Instant::now();
    check_options(c, o).map_err(CameraError::from)?;
    let n = o.pixels;
    let mut images = test_images(n, o.seed);
    for (label, bytes) in &o.images {
        let stem = std::path::Path::new(label)
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "image".into());
        let safe: String = stem
            .chars()
            .map(|ch| {
                if ch.is_ascii_alphanumeric() || ch == '-' || ch == '_' {
                    ch
                } else {
                    '_'
                }
            })
            .collect();
        let mut unique = format!("user-{safe}");
        let mut k = 2;
        while images.iter().any(|(n2, _)| *n2 == unique) {
            unique = format!("user-{safe}-{k}");
            k += 1;
        }
        images.push((unique, scene::from_png(label, bytes, n)?));
    }

    let t0 = Instant::now();
    let ms = film_measurements(lc);
    let coverage = radon_coverage(&ms);
    let sparse = film_transport(lc, &ms, n);
    let s = sparse.gram();
    let t_transport = t0.elapsed().as_secs_f64();
    let mut warnings = Vec::new();
    match &o.angular {
        crate::psf::Angular::Wave(r) => {
            warnings.push(format!("the collimator's H uses the {}", r.approximation()))
        }
        crate::psf::Angular::GeometricFallback(reason) => warnings.push(reason.clone()),
        crate::psf::Angular::Geometric => {}
    }
    if coverage < COVERAGE_WARN {
        warnings.push(format!(
            "the LC film's wedges cover {:.1} % of Radon angles θ ∈ [0°, 180°) (under {:.0} %): a limited-angle tomograph; make lc.chamber_depth at most half the aperture pitch ({} mm) for full coverage",
            100.0 * coverage,
            100.0 * COVERAGE_WARN,
            lc.pitch() / 2.0
        ));
    }

    let t0 = Instant::now();
    let (cm, t_generate, t_moment) = inverse::training_moment_timed(n, o.training, o.seed);
    let t_training = t0.elapsed().as_secs_f64();

    let delta = lc.sensing_side / n as f64;
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut arrays: Vec<(String, Image)> = Vec::new();
    for (iname, img) in &images {
        files.push((format!("truth-{iname}.png"), metrics::png16(img)?));
        arrays.push((format!("truth-{iname}.png"), img.clone()));
    }
    let mut rows = Vec::new();
    let mut configs = Vec::new();
    // Per (distance, optics): sensor and reconstruction images per test image.
    let mut results: Vec<Vec<(Image, Image, f64, f64)>> = Vec::new();
    for (di, &d) in o.distances.iter().enumerate() {
        for (oi, optics) in [Optics::BareFilm, Optics::Collimator]
            .into_iter()
            .enumerate()
        {
            let tc = Instant::now();
            let h = Blur::with_angular(optics, c, d, delta, n, &o.angular)?;
            let fwd = Forward { t: &sparse, h };
            let g = fwd.gram(&s);
            let t_gram = tc.elapsed().as_secs_f64();
            let tf = Instant::now();
            let inv = inverse::Inverse::learn(&cm, &g, sparse.t.rows, o.snr_db)?;
            drop(g);
            let t_factor = tf.elapsed().as_secs_f64();
            let tr = Instant::now();
            let with = optics == Optics::Collimator;
            let tag = format!(
                "{}-{}",
                mm_label(d),
                if with { "collimator" } else { "bare" }
            );
            let mut res = Vec::new();
            for (ii, (iname, img)) in images.iter().enumerate() {
                let k = ((di * 2 + oi) * images.len() + ii) as u64;
                let y = measure(&fwd, img, inv.sigma2, o.ambient, o.seed, k);
                let rec = Image {
                    n,
                    data: inv.reconstruct(&cm, &fwd, &y),
                };
                let sensor = mean_matched(&fwd.sensor(img), img);
                let ssim = metrics::ssim(img, &rec)?;
                let sensor_ssim = metrics::ssim(img, &sensor)?;
                let psnr = metrics::psnr(img, &rec)?;
                let rec_name = format!("recon-{iname}-{tag}.png");
                let sensor_name = format!("sensor-{iname}-{tag}.png");
                files.push((rec_name.clone(), metrics::png16(&rec)?));
                files.push((sensor_name.clone(), metrics::png16(&sensor)?));
                arrays.push((rec_name.clone(), rec.clone()));
                arrays.push((sensor_name.clone(), sensor.clone()));
                rows.push(Row {
                    image: iname.clone(),
                    distance_mm: d,
                    collimator: with,
                    ssim,
                    psnr_db: psnr,
                    sensor_ssim,
                    truth: format!("truth-{iname}.png"),
                    reconstruction: rec_name,
                    sensor: sensor_name,
                });
                res.push((sensor, rec, sensor_ssim, ssim));
            }
            results.push(res);
            let mut config = json!({
                "distance_mm": d,
                "collimator": with,
                "kernel_radius_px": fwd.h.kernel.radius,
                "kernel_sum": fwd.h.kernel.sum(),
                "signal_power": inv.signal_power,
                "noise_sigma": inv.sigma2.sqrt(),
                "ridge": inv.ridge,
            });
            if let Some(a) = fwd.h.approximation() {
                config["h_approximation"] = json!(a);
            }
            if o.timings {
                config["timings_s"] = json!({"gram": t_gram, "factor": t_factor, "reconstruct": tr.elapsed().as_secs_f64()});
            }
            configs.push(config);
        }
    }

    // The figure: per image, per distance [sensor bare, recon bare, sensor coll, recon coll].
    let blocks: Vec<figure::Block<'_>> = images
        .iter()
        .enumerate()
        .map(|(ii, (iname, img))| figure::Block {
            name: iname.clone(),
            truth: img,
            columns: (0..o.distances.len())
                .map(|di| {
                    let bare = &results[2 * di][ii];
                    let coll = &results[2 * di + 1][ii];
                    [
                        figure::Panel {
                            image: &bare.0,
                            label: format!("SSIM {:.3}", bare.2),
                        },
                        figure::Panel {
                            image: &bare.1,
                            label: format!("SSIM {:.3}", bare.3),
                        },
                        figure::Panel {
                            image: &coll.0,
                            label: format!("SSIM {:.3}", coll.2),
                        },
                        figure::Panel {
                            image: &coll.1,
                            label: format!("SSIM {:.3}", coll.3),
                        },
                    ]
                })
                .collect(),
        })
        .collect();
    let svg = figure::svg(
        &format!(
            "{name}: reconstructions at each distance, without and with the collimator (α = {:.2}°), n = {} training images, SNR {} dB",
            c.alpha_deg, o.training, o.snr_db
        ),
        &o.distances,
        &blocks,
    )?;
    files.push(("fig-camera.svg".to_string(), svg.into_bytes()));

    let mut json = json!({
        "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
        "design": name,
        "units": {"length": "mm", "snr": "dB", "psnr": "dB", "time": "s"},
        "pixels": n,
        "pixel_mm": delta,
        "measurements": sparse.t.rows,
        "radon_coverage": coverage,
        "training_images": o.training,
        "training_model": TRAINING_MODEL,
        "snr_db": if o.snr_db.is_finite() { json!(o.snr_db) } else { json!("inf") },
        "snr_definition": "per configuration: sigma^2 = mean noise-free training measurement power / 10^(snr/10)",
        "ambient": o.ambient,
        "seed": o.seed,
        "inverse": "sample-covariance form X^-1 = C X^T (X C X^T + sigma^2 I)^-1 = (C G + sigma^2 I)^-1 C X^T, C = P^T P / n, G = X^T X (ridge regression with lambda = n sigma^2 on noise-free measurements), LU in the m-space (faer)",
        "ssim": "Wang et al. 2004: 11x11 Gaussian window sigma 1.5, K1 0.01, K2 0.03, data range 1, mean over the valid region (iqa), on images clipped to [0, 1] and quantised to 16 bits",
        "sensor_images": "H p scaled to the truth's mean (exposure); sensor_ssim compares that to the truth",
        "assumptions": ASSUMPTIONS,
        "configurations": configs,
        "warnings": warnings,
        "rows": rows,
    });
    let timings = Timings {
        transport_s: t_transport,
        training_s: t_training,
        training_generate_s: t_generate,
        training_moment_s: t_moment,
        total_s: t_all.elapsed().as_secs_f64(),
    };
    if o.timings {
        json["timings"] = serde_json::to_value(&timings).map_err(CameraError::Json)?;
    }
    let mut text = serde_json::to_string_pretty(&json).map_err(CameraError::Json)?;
    text.push('\n');
    files.insert(0, ("camera.json".to_string(), text.into_bytes()));
    Ok(CameraRun {
        json,
        timings,
        pixel_mm: delta,
        measurements: sparse.t.rows,
        files,
        rows,
        images: arrays,
        warnings,
        radon_coverage: coverage,
    })
}
