//! `soller camera DESIGN.json [--out DIR] [--distances D,…] [--train N] [--snr DB]
//! [--image PNG …] [--seed S] [--json]`: the camera simulation of [`crate::camera`] (the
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
    /// Measurement SNR in dB ("inf" for noise-free).
    #[arg(long, value_name = "DB", default_value_t = camera::DEFAULT_SNR_DB, allow_hyphen_values = true)]
    pub snr: f64,
    /// Extra test image (PNG); repeatable.
    #[arg(long = "image", value_name = "PNG")]
    pub images: Vec<PathBuf>,
    /// Seed of the training images and the noise.
    #[arg(long, default_value_t = camera::DEFAULT_SEED)]
    pub seed: u64,
    /// Reconstruction grid, pixels per side.
    #[arg(long, value_name = "N", default_value_t = camera::DEFAULT_PIXELS)]
    pub pixels: usize,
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
    let opts = CameraOptions {
        pixels: args.pixels,
        distances,
        training: args.train,
        snr_db: args.snr,
        seed: args.seed,
        ambient: args.ambient,
        images,
        timings: args.timings,
        angular: crate::psf::angular_response(&design.collimator, &design.optics)?,
    };
    let progress = crate::build::Progress::on_terminal();
    let _line = progress.stage("camera simulation");
    Ok(camera::run(&design.name, &design.collimator, &lc, &opts)?)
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
        "training        {} dead-leaves images, SNR {} dB, seed {}",
        args.train, args.snr, args.seed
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
    println!(
        "wrote           {} files in {}",
        run.files.len(),
        out_dir.display()
    );
    println!("time            {:.2} s", run.timings.total_s);
}
