//! `soller camera DESIGN.json [--out DIR] [--distances D,…] [--train N] [--photons N]
//! [--exposure equal|paper|collimator=A,bare=B] [--read-noise E] [--noise fixed-snr DB]
//! [--image PNG …] [--seed S] [--pixels N] [--inverse auto|dense|structured] [--json]`: the camera simulation of [`crate::camera`] (the
//! paper's Fig. 6 for this design). Writes `camera/` in the output folder: `camera.json`, the
//! 16-bit PNGs and `fig-camera.svg`.

use std::path::PathBuf;

use crate::camera::{self, CameraError, CameraOptions};
use crate::model::InputError;
use crate::units;

/// Arguments of `soller camera`.
#[derive(Debug, clap::Args)]
pub struct CameraArgs {
    /// The design file (JSON); it must have an `lc` section.
    pub design: PathBuf,
    /// Output folder; files go to DIR/camera/ [default: out/<design name>/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Scene distances with unit, comma-separated or repeated [default: the design's
    /// optics.distances].
    #[arg(
        long,
        value_name = "LENGTH",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub distances: Vec<String>,
    /// Training images n.
    #[arg(long, value_name = "N", default_value_t = camera::DEFAULT_TRAINING)]
    pub train: usize,
    /// The old noise model: a fixed SNR in dB per configuration ("inf" for noise-free); the
    /// same as `--noise fixed-snr DB`.
    #[arg(long, value_name = "DB", allow_hyphen_values = true)]
    pub snr: Option<f64>,
    /// Noise model: `photons` (the default photon budget) or `fixed-snr DB`.
    #[arg(long, value_name = "MODEL", num_args = 1..=2, allow_hyphen_values = true)]
    pub noise: Vec<String>,
    /// Mean photo-electrons per measurement of the bare film at exposure 1 [default: the
    /// count that makes it 40 dB].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub photons: Option<f64>,
    /// Exposures: `equal`, `paper` (collimator 3 : bare 1) or `collimator=A,bare=B`.
    #[arg(long, value_name = "E", default_value = "equal")]
    pub exposure: String,
    /// Read noise, e⁻ RMS.
    #[arg(long, value_name = "E", default_value_t = camera::noise::DEFAULT_READ_NOISE, allow_hyphen_values = true)]
    pub read_noise: f64,
    /// Extra test image (PNG); repeatable.
    #[arg(long = "image", value_name = "PNG")]
    pub images: Vec<PathBuf>,
    /// Seed of the training images and the noise.
    #[arg(long, default_value_t = camera::DEFAULT_SEED)]
    pub seed: u64,
    /// Reconstruction grid, pixels per side.
    #[arg(long, value_name = "N", default_value_t = camera::DEFAULT_PIXELS)]
    pub pixels: usize,
    /// The learned inverse: `auto` (dense up to 64 pixels, structured above), `dense` (the
    /// sample-covariance reference, up to 96) or `structured` (stationary prior by FFT, one
    /// Cholesky per noise level in the measurement space, up to 256).
    #[arg(long, value_name = "METHOD", default_value = "auto")]
    pub inverse: String,
    /// Uncalibrated ambient offset, as a fraction of the mean measurement.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub ambient: f64,
    /// Write the measured stage timings into camera.json (they differ between runs; without
    /// this flag the file is the same bytes for the same design and options).
    #[arg(long)]
    pub timings: bool,
    /// Print camera.json to stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `soller camera`.
pub fn run(args: &CameraArgs) -> Result<u8, crate::Error> {
    let design = crate::design::load(&args.design)?;
    let run = simulate(&design, args)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&design.name))
        .join("camera");
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
    let files: Vec<(String, Vec<u8>, crate::build::Kind)> = run
        .files
        .iter()
        .map(|(rel, bytes)| (rel.clone(), bytes.clone(), crate::build::camera::kind(rel)))
        .collect();
    crate::build::write_files(&out_dir, &files)?;
    if args.json {
        print!(
            "{}",
            String::from_utf8_lossy(&run.files.first().map(|f| f.1.clone()).unwrap_or_default())
        );
        return Ok(0);
    }
    print_table(&design, args, &run, &out_dir);
    Ok(0)
}

/// The camera simulation `soller camera` runs for `design` with the flags of `args` (its
/// `design` path is not read). The Python package's `Design.camera` calls this.
pub fn simulate(
    design: &crate::design::Design,
    args: &CameraArgs,
) -> Result<camera::CameraRun, crate::Error> {
    let lc = design.lc.clone().ok_or_else(|| {
        crate::model::InputError::new(
            "lc",
            "(absent)",
            "the camera needs an LC film; add \"lc\": {} for the default film",
        )
    })?;
    let distances = if args.distances.is_empty() {
        design.optics.distances.clone()
    } else {
        args.distances
            .iter()
            .map(|s| units::parse_positive_length("--distances", s))
            .collect::<Result<Vec<_>, _>>()?
    };
    let mut images = Vec::new();
    for p in &args.images {
        let label = p.display().to_string();
        let bytes = std::fs::read(p).map_err(|e| {
            CameraError::from(InputError::new(
                "--image",
                &label,
                format!("must be a readable PNG file: {e}"),
            ))
        })?;
        images.push((label, bytes));
    }
    let noise = noise_model(args)?;
    let opts = CameraOptions {
        pixels: args.pixels,
        distances,
        training: args.train,
        noise,
        sweep: camera::noise::SWEEP_LEVELS.to_vec(),
        seed: args.seed,
        ambient: args.ambient,
        images,
        timings: args.timings,
        angular: crate::psf::angular_response(&design.collimator, &design.optics)?,
        inverse: camera::InverseMethod::parse(&args.inverse)?,
    };
    let progress = crate::build::Progress::on_terminal();
    let _line = progress.stage("camera simulation");
    Ok(camera::run(&design.name, &design.collimator, &lc, &opts)?)
}

/// The noise model of the flags: `--snr DB` or `--noise fixed-snr DB` for the old fixed SNR,
/// else the photon budget of `--photons`, `--read-noise` and `--exposure`.
pub fn noise_model(args: &CameraArgs) -> Result<camera::Noise, InputError> {
    let fixed = |db: f64| camera::Noise::FixedSnr(db);
    match (args.noise.as_slice(), args.snr) {
        ([], Some(db)) => return Ok(fixed(db)),
        ([m, db], None) if m == "fixed-snr" => {
            let v: f64 = db.trim().parse().map_err(|_| {
                InputError::new(
                    "--noise",
                    format!("fixed-snr {db}"),
                    "the SNR must be a number of dB (inf for noise-free)",
                )
            })?;
            return Ok(fixed(v));
        }
        ([m], None) if m == "fixed-snr" => return Ok(fixed(camera::DEFAULT_SNR_DB)),
        ([], None) => {}
        ([m], None) if m == "photons" => {}
        (v, Some(_)) if !v.is_empty() => {
            return Err(InputError::new(
                "--snr",
                v.join(" "),
                "give --snr or --noise, not both",
            ));
        }
        (v, _) => {
            return Err(InputError::new(
                "--noise",
                v.join(" "),
                "must be photons or fixed-snr DB",
            ));
        }
    }
    Ok(camera::Noise::Photons {
        photons: args.photons,
        read_noise: args.read_noise,
        exposure: camera::Exposure::parse(&args.exposure)?,
    })
}

/// The readable table of a camera run.
fn print_table(
    design: &crate::design::Design,
    args: &CameraArgs,
    run: &camera::CameraRun,
    out_dir: &std::path::Path,
) {
    println!("design          {}", design.name);
    println!(
        "radon coverage  {:.2} % of θ ∈ [0°, 180°)",
        100.0 * run.radon_coverage
    );
    println!(
        "training        {} dead-leaves images, seed {}",
        args.train, args.seed
    );
    println!(
        "noise           {}",
        run.json["noise_model"].as_str().unwrap_or_default()
    );
    println!(
        "inverse         {}",
        run.json["inverse_method"].as_str().unwrap_or_default()
    );
    println!("image              distance  collimator  SSIM    PSNR/dB");
    for r in &run.rows {
        println!(
            "{:<18} {:>6} mm  {:<10}  {:.4}  {}",
            r.image,
            r.distance_mm,
            if r.collimator { "yes" } else { "no" },
            r.ssim,
            r.psnr_db.map_or("inf".to_string(), |p| format!("{p:.2}"))
        );
    }
    for c in &run.crossovers {
        println!(
            "crossover       {} mm: {}",
            c.distance_mm,
            match c.photons {
                Some(p) => format!(
                    "the collimator wins above {p:.3e} e⁻ (bare film, exposure 1) [{}]",
                    c.status
                ),
                None if c.status == "always" =>
                    "the collimator wins at every swept level".to_string(),
                None => "never: the bare film wins at every swept level".to_string(),
            }
        );
    }
    println!(
        "wrote           {} files in {}",
        run.files.len(),
        out_dir.display()
    );
    println!("time            {:.2} s", run.timings.total_s);
}
