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
//! 4. **Measurement**: l = T·H·p + e (Eq. 7), e photo-electron shot and read noise (see
//!    Noise below) plus an optional uncalibrated ambient offset.
//! 5. **Inverse** ([`inverse`], [`structured`], chosen by [`method`]): the learned linear
//!    inverse of Eq. 8–9, in its sample-covariance form X⁻¹ = Ĉ·Xᵀ·(X·Ĉ·Xᵀ + σ²I)⁻¹ (ridge
//!    regression with λ = nσ² on n dead-leaves training images). Up to 64 × 64 it is solved
//!    dense in the m-space with faer (the reference); above, Ĉ is the training set's
//!    stationary autocorrelation applied by FFT, X·Ĉ·Xᵀ (l × l) is one matrix product per
//!    configuration and each noise level one Cholesky factorisation of it.
//! 6. **Scores** ([`metrics`]): SSIM (Wang et al. 2004, via `iqa`) and PSNR against the truth.
//!
//! # Noise
//!
//! By default a photon budget ([`noise`]): photo-electrons n_i = k·t·(T·H·p)_i with Poisson
//! shot noise and Gaussian read noise, one scene brightness k for both configurations (fixed
//! by `--photons`, the bare film's mean count at exposure 1; the default makes the bare film
//! 40 dB), each configuration at its own exposure t. The collimated film then sees its real
//! share of the light (about 1/1250 of the bare film's at 30 mm), and the learned inverse is
//! refactored at its noise. An **exposure sweep** over [`noise::SWEEP_LEVELS`] scores both
//! configurations at each light level and finds the [`crossover`] where the collimator
//! starts to win.
//!
//! The old model stays as [`Noise::FixedSnr`]: σ² = P_s / 10^(SNR/10) per configuration, P_s
//! the mean power of that configuration's noise-free training measurements, i.e. an
//! exposure adjusted to whatever light each configuration gathers.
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
pub mod method;
pub mod metrics;
pub mod noise;
pub mod operator;
pub mod patchwork;
pub mod scene;
pub mod structured;

use std::time::Instant;

use serde::Serialize;
use serde_json::{Value, json};
use thiserror::Error;

use crate::lc::Lc;
use crate::lc::cut::Sheet;
use crate::lc::fibres::{self, Measurement};
use crate::lc::transport;
use crate::model::{Collimator, InputError};
pub use method::InverseMethod;
pub use noise::{Exposure, Noise};
use operator::{Blur, Forward, Optics, Sparse};
use scene::Image;

/// The SNR of `--noise fixed-snr` when none is given, dB (see the module docs).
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
/// Largest grid (the structured inverse; the dense one stops at
/// [`method::DENSE_MAX_PIXELS`]). At 256² the run takes about 1 GB; docs/camera.md has the
/// measured times.
pub const MAX_PIXELS: usize = 256;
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
    /// The noise model ([`noise`]): the photon budget by default.
    pub noise: Noise,
    /// The exposure sweep's light levels (the bare film's photo-electrons per measurement
    /// at exposure 1; empty: no sweep). Default [`noise::SWEEP_LEVELS`].
    pub sweep: Vec<f64>,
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
    /// How the learned inverse is solved ([`method`]).
    pub inverse: InverseMethod,
}

impl CameraOptions {
    /// Defaults at the given distances.
    pub fn new(distances: Vec<f64>) -> CameraOptions {
        CameraOptions {
            pixels: DEFAULT_PIXELS,
            distances,
            training: DEFAULT_TRAINING,
            noise: Noise::default(),
            sweep: noise::SWEEP_LEVELS.to_vec(),
            seed: DEFAULT_SEED,
            ambient: 0.0,
            images: Vec::new(),
            timings: false,
            angular: crate::psf::Angular::Geometric,
            inverse: InverseMethod::Auto,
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
    /// The exposure sweep (empty when [`CameraOptions::sweep`] is).
    pub sweep: Vec<SweepPoint>,
    /// The crossover per distance (empty without a sweep).
    pub crossovers: Vec<Crossover>,
}

/// Wall times of the camera simulation's stages, s: the only figures that depend on the
/// machine, so files carry them only when [`CameraOptions::timings`] asks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timings {
    /// Film measurements and T.
    pub transport_s: f64,
    /// Training images and their second moment (dense path, with TᵀT) or stationary prior.
    pub training_s: f64,
    /// Generating the training images.
    pub training_generate_s: f64,
    /// Their second moment Ĉ (and TᵀT), or their power spectrum.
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
    "photo-electron shot noise (Poisson, Gaussian above 20 e-) and Gaussian read noise, one scene brightness for both configurations (or a fixed per-configuration SNR with --noise fixed-snr); ambient offset uncalibrated",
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

/// Noisy measurement under the photon budget ([`noise`]): each noise-free measurement v
/// (plus the ambient offset) holds `gain`·v photo-electrons on average (gain = k·t); the count
/// gets shot and read noise and is divided by `gain` again. `k` picks the noise stream.
pub fn measure_photons(
    fwd: &Forward<'_>,
    p: &Image,
    gain: f64,
    read_noise: f64,
    ambient: f64,
    seed: u64,
    k: u64,
) -> Vec<f64> {
    let mut y = fwd.apply(p);
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let mut rng = scene::stream(seed ^ 0x6e6f_6973_6500_0000, k);
    for v in &mut y {
        let e = noise::electrons(&mut rng, gain * (*v + ambient * mean), read_noise);
        *v = e / gain;
    }
    y
}

/// The noise-free mean measurement of a configuration: the mean of X·p over the
/// measurements for the uniform grey scene p = 0.5 (the training images' mean level).
pub fn signal_mean(fwd: &Forward<'_>, n: usize) -> f64 {
    let grey = Image {
        n,
        data: vec![0.5; n * n],
    };
    let y = fwd.apply(&grey);
    y.iter().sum::<f64>() / y.len().max(1) as f64
}

/// One level of the exposure sweep: the mean SSIM and PSNR over the test images of one
/// configuration at one light level.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct SweepPoint {
    /// Scene distance, mm.
    pub distance_mm: f64,
    /// With the collimator (true) or the bare film (false).
    pub collimator: bool,
    /// The light level: the bare film's mean photo-electrons per measurement at exposure 1.
    pub photons: f64,
    /// This configuration's exposure.
    pub exposure: f64,
    /// This configuration's mean photo-electrons per measurement.
    pub photoelectrons_mean: f64,
    /// Its SNR, 10·log10(n̄² / (n̄ + σ_r²)), dB.
    pub snr_db: f64,
    /// Mean SSIM over the test images.
    pub ssim: f64,
    /// Mean PSNR over the test images, dB (null if one is infinite).
    pub psnr_db: Option<f64>,
}

/// Where the collimator starts to win at one distance, from the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Crossover {
    /// Scene distance, mm.
    pub distance_mm: f64,
    /// `crossover` (the collimator wins above `photons`), `never` (the bare film wins at every
    /// level), `always` (the collimator wins at every level, so below the lowest), or
    /// `mixed` (the sign changes more than once; `photons` is the first change).
    pub status: String,
    /// The light level (bare film's e⁻ per measurement at exposure 1) where the mean SSIMs
    /// are equal, log-interpolated between levels; null for `never` and `always`.
    pub photons: Option<f64>,
}

/// The crossover at `d` from `sweep` (points of both configurations at the same levels).
pub fn crossover(sweep: &[SweepPoint], d: f64) -> Crossover {
    let at = |with: bool| -> Vec<&SweepPoint> {
        sweep
            .iter()
            .filter(|p| p.distance_mm == d && p.collimator == with)
            .collect()
    };
    let (bare, coll) = (at(false), at(true));
    let diff: Vec<(f64, f64)> = bare
        .iter()
        .zip(&coll)
        .map(|(b, c)| (b.photons, c.ssim - b.ssim))
        .collect();
    let mut changes = Vec::new();
    for w in diff.windows(2) {
        let ((l0, d0), (l1, d1)) = (w[0], w[1]);
        if d0 <= 0.0 && d1 > 0.0 {
            let f = d0 / (d0 - d1);
            changes.push((l0.ln() + f * (l1.ln() - l0.ln())).exp());
        } else if d0 > 0.0 && d1 <= 0.0 {
            changes.push(f64::NAN);
        }
    }
    let (status, photons) = if diff.is_empty() || diff.iter().all(|x| x.1 <= 0.0) {
        ("never", None)
    } else if diff.iter().all(|x| x.1 > 0.0) {
        ("always", None)
    } else if changes.len() == 1 && changes[0].is_finite() {
        ("crossover", Some(changes[0]))
    } else {
        ("mixed", changes.iter().copied().find(|x| x.is_finite()))
    };
    Crossover {
        distance_mm: d,
        status: status.into(),
        photons,
    }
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
    if o.inverse.resolve(o.pixels) == InverseMethod::Dense && o.pixels > method::DENSE_MAX_PIXELS {
        return Err(InputError::new(
            "--pixels",
            o.pixels.to_string(),
            format!(
                "the dense inverse stops at {} (its N² × N² matrices); use --inverse structured or auto",
                method::DENSE_MAX_PIXELS
            ),
        ));
    }
    o.noise.check()?;
    if let Some(&l) = o.sweep.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        return Err(InputError::new(
            "sweep",
            format!("{l}"),
            "light levels must be finite photo-electron counts > 0",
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
    let method = o.inverse.resolve(n);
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
    let (training, t_generate, t_moment) =
        method::Training::learn(method, &sparse, n, o.training, o.seed);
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
    let mut sweep: Vec<SweepPoint> = Vec::new();
    let mut bare_mean = f64::NAN;
    for (di, &d) in o.distances.iter().enumerate() {
        for (oi, optics) in [Optics::BareFilm, Optics::Collimator]
            .into_iter()
            .enumerate()
        {
            let tc = Instant::now();
            let h = Blur::with_angular(optics, c, d, delta, n, &o.angular)?;
            let fwd = Forward { t: &sparse, h };
            let normal = training.solver(&fwd)?;
            let t_gram = tc.elapsed().as_secs_f64();
            let tf = Instant::now();
            let with = optics == Optics::Collimator;
            let mean = signal_mean(&fwd, n);
            if !with {
                bare_mean = mean;
            }
            // The photon budget's e⁻ per unit signal at exposure 1: the bare film at this
            // distance gets `photons` (one scene, one sensor for both configurations).
            let budget = |photons: f64, read_noise: f64, t: f64| {
                let gain = photons / bare_mean * t;
                let ne = gain * mean;
                (gain, ne, (ne + read_noise * read_noise) / (gain * gain))
            };
            let (inv, photon) = match &o.noise {
                Noise::FixedSnr(db) => (normal.level(normal.sigma2_at_snr(*db))?, None),
                Noise::Photons {
                    photons,
                    read_noise,
                    exposure,
                } => {
                    let ph = photons.unwrap_or_else(|| {
                        noise::photons_for_snr(noise::DEFAULT_BARE_SNR_DB, *read_noise)
                    });
                    let t = exposure.of(with);
                    let (gain, ne, sigma2) = budget(ph, *read_noise, t);
                    (normal.level(sigma2)?, Some((gain, ne, *read_noise, t)))
                }
            };
            let t_factor = tf.elapsed().as_secs_f64();
            // The exposure sweep: the inverse refactored at each level's σ².
            let (sweep_read, sweep_exposure) = o.noise.sweep_parameters();
            for (li, &level) in o.sweep.iter().enumerate() {
                let t = sweep_exposure.of(with);
                let (gain, ne, sigma2) = budget(level, sweep_read, t);
                let inv_l = normal.level(sigma2)?;
                let (mut ssim_sum, mut psnr_sum) = (0.0, Some(0.0));
                for (ii, (_, img)) in images.iter().enumerate() {
                    let k = (1u64 << 32)
                        + (((di * 2 + oi) * o.sweep.len() + li) * images.len() + ii) as u64;
                    let y = measure_photons(&fwd, img, gain, sweep_read, o.ambient, o.seed, k);
                    let rec = Image {
                        n,
                        data: normal.reconstruct(&inv_l, &fwd, &y)?,
                    };
                    ssim_sum += metrics::ssim(img, &rec)?;
                    psnr_sum = match (psnr_sum, metrics::psnr(img, &rec)?) {
                        (Some(a), Some(b)) => Some(a + b),
                        _ => None,
                    };
                }
                let count = images.len().max(1) as f64;
                sweep.push(SweepPoint {
                    distance_mm: d,
                    collimator: with,
                    photons: level,
                    exposure: t,
                    photoelectrons_mean: ne,
                    snr_db: noise::snr_db(ne, sweep_read),
                    ssim: ssim_sum / count,
                    psnr_db: psnr_sum.map(|p| p / count),
                });
            }
            let tr = Instant::now();
            let tag = format!(
                "{}-{}",
                mm_label(d),
                if with { "collimator" } else { "bare" }
            );
            let mut res = Vec::new();
            for (ii, (iname, img)) in images.iter().enumerate() {
                let k = ((di * 2 + oi) * images.len() + ii) as u64;
                let y = match photon {
                    Some((gain, _, read, _)) => {
                        measure_photons(&fwd, img, gain, read, o.ambient, o.seed, k)
                    }
                    None => measure(&fwd, img, inv.sigma2, o.ambient, o.seed, k),
                };
                let rec = Image {
                    n,
                    data: normal.reconstruct(&inv, &fwd, &y)?,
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
                "signal_power": normal.signal_power(),
                "noise_sigma": inv.sigma2.sqrt(),
                "ridge": inv.ridge,
                "signal_mean": mean,
            });
            if let Some(a) = fwd.h.approximation() {
                config["h_approximation"] = json!(a);
            }
            match photon {
                Some((_, ne, read, t)) => {
                    config["photoelectrons_mean"] = json!(ne);
                    config["snr_db"] = json!(noise::snr_db(ne, read));
                    config["exposure"] = json!(t);
                }
                None => {
                    let db = match &o.noise {
                        Noise::FixedSnr(db) if db.is_finite() => json!(db),
                        _ => json!("inf"),
                    };
                    config["photoelectrons_mean"] = Value::Null;
                    config["snr_db"] = db;
                    config["exposure"] = Value::Null;
                }
            }
            if o.timings {
                config["timings_s"] = json!({"gram": t_gram, "factor": t_factor, "reconstruct": tr.elapsed().as_secs_f64()});
                if let Some(form) = normal.structured_timings() {
                    config["timings_s"]["form_a"] = json!(form);
                }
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
            "{name}: reconstructions at each distance, without and with the collimator (α = {:.2}°), n = {} training images, {}",
            c.alpha_deg,
            o.training,
            o.noise.describe()
        ),
        &o.distances,
        &blocks,
    )?;
    files.push(("fig-camera.svg".to_string(), svg.into_bytes()));

    let crossovers: Vec<Crossover> = if sweep.is_empty() {
        Vec::new()
    } else {
        o.distances.iter().map(|&d| crossover(&sweep, d)).collect()
    };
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
        "snr_db": match &o.noise {
            Noise::FixedSnr(db) if db.is_finite() => json!(db),
            Noise::FixedSnr(_) => json!("inf"),
            Noise::Photons { .. } => Value::Null,
        },
        "noise_model": o.noise.describe(),
        "snr_definition": match &o.noise {
            Noise::FixedSnr(_) => "fixed: per configuration, sigma^2 = mean noise-free training measurement power / 10^(snr/10)",
            Noise::Photons { .. } => "photon budget: n = k t (T H p) photo-electrons per measurement, Poisson shot noise (Gaussian above 20 e-) + Gaussian read noise; snr_db = 10 log10(n^2 / (n + read_noise^2)) at the mean n; the inverse's sigma^2 = (n + read_noise^2) / (k t)^2",
        },
        "photons": match &o.noise {
            Noise::Photons { photons, read_noise, .. } => json!(photons.unwrap_or_else(|| noise::photons_for_snr(noise::DEFAULT_BARE_SNR_DB, *read_noise))),
            Noise::FixedSnr(_) => Value::Null,
        },
        "read_noise_e": match &o.noise {
            Noise::Photons { read_noise, .. } => json!(read_noise),
            Noise::FixedSnr(_) => Value::Null,
        },
        "exposure": match &o.noise {
            Noise::Photons { exposure, .. } => json!(exposure.label()),
            Noise::FixedSnr(_) => Value::Null,
        },
        "signal_mean_definition": "mean noise-free measurement T H p over the measurements for a uniform grey scene p = 0.5 (the training images' mean level); photons is the bare film's mean photo-electrons per measurement at exposure 1 at each distance",
        "ambient": o.ambient,
        "seed": o.seed,
        "inverse": method.describe(),
        "inverse_method": method.label(),
        "ssim": "Wang et al. 2004: 11x11 Gaussian window sigma 1.5, K1 0.01, K2 0.03, data range 1, mean over the valid region (iqa), on images clipped to [0, 1] and quantised to 16 bits",
        "sensor_images": "H p scaled to the truth's mean (exposure); sensor_ssim compares that to the truth",
        "assumptions": ASSUMPTIONS,
        "configurations": configs,
        "warnings": warnings,
        "rows": rows,
        "exposure_sweep_definition": "per distance and configuration, at each light level (photons: the bare film's mean e- per measurement at exposure 1), read noise and exposures of the photon budget (defaults for a fixed-SNR run): the inverse refactored at that level's sigma, mean SSIM and PSNR over the test images",
        "exposure_sweep": sweep,
        "crossover": crossovers,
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
        sweep,
        crossovers,
    })
}
