//! The camera simulation at the paper's size, against numpy doing the same math.
//!
//! `cargo bench --bench camera` runs the whole chain for the prototype collimator over the
//! default film (64 × 64 pixels, 6912 measurements), two distances (3 cm, 13 cm), with and
//! without the collimator, with the default number of training images (override with
//! SOLLER_CAMERA_TRAIN), and prints the wall time, the peak resident memory and the SSIM
//! table. Goal: ≤ 60 s and ≤ 4 GB on 2 cores.
//!
//! Then it exports the same inputs (T, the kernels, the training images, the noisy
//! measurements, the ridge) and runs `benches/camera_numpy.py` with the test venv's python
//! (SOLLER_PYTHON, default /work/main/target/pyenv/bin/python), which does the same linear
//! algebra with numpy/scipy (OpenBLAS, pocketfft) and scikit-image's SSIM. Its time excludes
//! generating the training images (soller's includes it). Both are limited to the same
//! thread count (RAYON_NUM_THREADS / OPENBLAS_NUM_THREADS, default 2). It prints the ratio
//! numpy / soller, and checks that both give the same SSIMs.
//!
//! Then the same for the structured inverse ([`soller::camera::structured`]): soller runs the
//! same configurations with `--inverse structured`, prints the largest SSIM difference from
//! the dense reference at the paper's size, and `camera_numpy.py` does the structured math
//! (power spectrum, Xᵀ and ĈXᵀ by rfft2, A = XĈXᵀ one BLAS product, `scipy.linalg.cho_factor`)
//! on the same inputs; the ratio numpy / soller is printed again.

use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use soller::camera::operator::{Blur, Forward, Optics};
use soller::camera::{self, CameraOptions, scene};
use soller::lc::Lc;
use soller::model::{Collimator, Lattice, Outline};

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// CPU seconds (user + system) of this process so far.
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map_or("", |x| x.1);
    let f: Vec<f64> = after
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // Fields 14 and 15 (utime, stime) are the 12th and 13th after the ")".
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

fn write_f64(path: &Path, v: &[f64]) {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    for x in v {
        f.write_all(&x.to_le_bytes()).unwrap();
    }
}

fn main() {
    let threads = std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "2".into());
    // SAFETY: set before any thread is started.
    unsafe {
        std::env::set_var("RAYON_NUM_THREADS", &threads);
    }
    // `cargo bench` passes `--bench`; `cargo test --all-targets` runs this without it, as a
    // smoke run at a small size (the paper's size in a debug build would take an hour).
    let benching = std::env::args().any(|a| a == "--bench");
    let train = std::env::var("SOLLER_CAMERA_TRAIN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if benching {
            camera::DEFAULT_TRAINING
        } else {
            200
        });
    let c = Collimator {
        height: 6.0,
        pitch: 1.6,
        wall: 0.8,
        alpha_deg: 2.0 * (0.8f64 / 6.0).atan().to_degrees(),
        lattice: Lattice::Square,
        outline: Outline::Rectangle {
            width: 216.0,
            depth: 216.0,
        },
        border: 2.0,
        bend_radius: None,
    };
    // The smoke run takes a small film (48 mm, 6 apertures per edge: 288 measurements, as in
    // tests/camera.rs): the structured inverse's measurement-space product and Cholesky on the
    // paper's 6912-measurement film is minutes in a debug build.
    let lc = if benching {
        Lc::default()
    } else {
        Lc {
            sensing_side: 48.0,
            apertures_per_edge: 6,
            neck_width: 0.5,
            chamber_depth: 3.5,
            bridge_width: 0.4,
            fibres_per_aperture: 6,
            fibre_diameter: 8.0 / 6.0,
            samples_per_fibre: 2,
            ..Lc::default()
        }
    };
    let mut o = CameraOptions::new(vec![30.0, 130.0]);
    o.training = train;
    o.timings = true;
    // The numpy side reproduces the fixed-SNR Gaussian measurements of `camera::measure`;
    // the photon budget and the exposure sweep (more LUs of the same matrix) stay out.
    o.noise = camera::Noise::FixedSnr(camera::DEFAULT_SNR_DB);
    o.sweep.clear();
    if !benching {
        o.pixels = 16;
    }
    let timed = |o: &CameraOptions| {
        let t0 = Instant::now();
        let cpu0 = cpu_s();
        let run = camera::run("prototype", &c, &lc, o).unwrap();
        let wall = t0.elapsed().as_secs_f64();
        let cpu = cpu_s() - cpu0;
        println!(
            "soller camera ({} inverse), {}x{}, {} measurements, n = {train}, 2 distances x (bare, collimator), {threads} threads: {wall:.2} s, peak RSS so far {:.0} MB",
            run.json["inverse_method"].as_str().unwrap_or_default(),
            o.pixels,
            o.pixels,
            run.measurements,
            peak_rss_mb()
        );
        println!(
            "  CPU time {cpu:.1} s (the wall time on {threads} dedicated cores is at least {:.1} s; the machine's load makes the wall time above larger)",
            cpu / threads.parse::<f64>().unwrap_or(2.0)
        );
        println!("  timings: {:?}", run.timings);
        for cfg in run.json["configurations"].as_array().unwrap() {
            println!(
                "  d = {} mm collimator {}: {}",
                cfg["distance_mm"], cfg["collimator"], cfg["timings_s"]
            );
        }
        println!("  image          d/mm  collimator  SSIM    PSNR/dB");
        for r in &run.rows {
            println!(
                "  {:<14} {:>4}  {:<10}  {:.4}  {:.2}",
                r.image,
                r.distance_mm,
                r.collimator,
                r.ssim,
                r.psnr_db.unwrap_or(f64::INFINITY)
            );
        }
        (run, wall, cpu)
    };
    o.inverse = camera::InverseMethod::Dense;
    let (run, soller_s, soller_cpu) = timed(&o);
    o.inverse = camera::InverseMethod::Structured;
    let (srun, ssoller_s, ssoller_cpu) = timed(&o);
    let worst = run
        .rows
        .iter()
        .zip(&srun.rows)
        .map(|(a, b)| (a.ssim - b.ssim).abs())
        .fold(0.0, f64::max);
    println!("max |SSIM structured − SSIM dense| over every image and configuration = {worst:.4}");

    if !benching {
        println!("(smoke run under cargo test; `cargo bench --bench camera` compares with numpy)");
        return;
    }
    // ---- numpy: export the same inputs.
    let py = std::env::var("SOLLER_PYTHON")
        .unwrap_or_else(|_| "/work/main/target/pyenv/bin/python".into());
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let n = o.pixels;
    let ms = camera::film_measurements(&lc);
    let t = camera::film_transport(&lc, &ms, n);
    let tt = &t.t;
    write_f64(&d.join("t_val.bin"), &tt.val);
    write_f64(
        &d.join("t_col.bin"),
        &tt.col.iter().map(|&x| x as f64).collect::<Vec<_>>(),
    );
    write_f64(
        &d.join("t_ptr.bin"),
        &tt.row_ptr.iter().map(|&x| x as f64).collect::<Vec<_>>(),
    );
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(d.join("train.bin")).unwrap());
        for i in 0..train {
            let img = scene::dead_leaves(n, &mut scene::stream(o.seed, i as u64));
            for v in img.data {
                f.write_all(&(v as f32).to_le_bytes()).unwrap();
            }
        }
    }
    let images = camera::test_images(n, o.seed);
    for (ii, (_, img)) in images.iter().enumerate() {
        write_f64(&d.join(format!("truth{ii}.bin")), &img.data);
    }
    let delta = lc.sensing_side / n as f64;
    // The inputs of one soller run (its noise σ and ridge), and numpy on them.
    let numpy = |run: &camera::CameraRun, method: &str, soller_s: f64, soller_cpu: f64| {
        let cfgs = run.json["configurations"].as_array().unwrap();
        let mut manifest = Vec::new();
        for (di, &dist) in o.distances.iter().enumerate() {
            for (oi, optics) in [Optics::BareFilm, Optics::Collimator]
                .into_iter()
                .enumerate()
            {
                let ci = di * 2 + oi;
                let h = Blur::new(optics, &c, dist, delta, n).unwrap();
                write_f64(&d.join(format!("kernel{ci}.bin")), &h.kernel.w);
                let fwd = Forward { t: &t, h };
                let sigma2 = cfgs[ci]["noise_sigma"].as_f64().unwrap().powi(2);
                let ridge = cfgs[ci]["ridge"].as_f64().unwrap();
                for ii in 0..images.len() {
                    let k = (ci * images.len() + ii) as u64;
                    let y = camera::measure(&fwd, &images[ii].1, sigma2, 0.0, o.seed, k);
                    write_f64(&d.join(format!("{method}y{ci}_{ii}.bin")), &y);
                }
                manifest.push(serde_json::json!({
                    "radius": fwd.h.kernel.radius, "ridge": ridge,
                    "ssim": run.rows.iter().filter(|r| r.distance_mm == dist && r.collimator == (oi == 1)).map(|r| r.ssim).collect::<Vec<_>>(),
                }));
            }
        }
        let meta = serde_json::json!({
            "n": n, "m": n * n, "l": tt.rows, "train": train, "images": images.len(), "configs": manifest,
            "inverse": method, "prefix": method,
        });
        let meta_name = format!("meta-{method}.json");
        std::fs::write(d.join(&meta_name), meta.to_string()).unwrap();
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/camera_numpy.py");
        let out = Command::new(&py)
            .arg(&script)
            .arg(d)
            .arg(&meta_name)
            .env("OPENBLAS_NUM_THREADS", &threads)
            .env("OMP_NUM_THREADS", &threads)
            .env("MKL_NUM_THREADS", &threads)
            .output();
        match out {
            Ok(out) if out.status.success() => {
                let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
                let np_s = v["total_s"].as_f64().unwrap();
                println!(
                    "numpy {} / scipy {}, {method} inverse (same math, same inputs, without generating the training images): {np_s:.2} s; stages {}",
                    v["numpy"], v["scipy"], v["stages"]
                );
                println!(
                    "  max |SSIM numpy − SSIM soller| = {:.2e}",
                    v["max_ssim_diff"].as_f64().unwrap_or(f64::NAN)
                );
                println!(
                    "ratio numpy / soller ({method}) = {:.2} wall (soller {soller_s:.2} s incl. training-image generation), {:.2} CPU (numpy {:.1} s, soller {soller_cpu:.1} s)",
                    np_s / soller_s,
                    v["cpu_s"].as_f64().unwrap_or(f64::NAN) / soller_cpu,
                    v["cpu_s"].as_f64().unwrap_or(f64::NAN)
                );
            }
            Ok(out) => {
                println!(
                    "camera_numpy.py failed: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
                std::process::exit(1);
            }
            Err(e) => {
                println!("cannot run {py}: {e}");
                std::process::exit(1);
            }
        }
    };
    numpy(&run, "dense", soller_s, soller_cpu);
    numpy(&srun, "structured", ssoller_s, ssoller_cpu);
}
