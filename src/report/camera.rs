//! The report's "Camera" section: what the build's camera simulation found.
//!
//! Everything comes from the typed [`CameraOutputs`] the build hands over (its
//! [`CameraSummary`] and the figure as written), never from the files on disk: the paper's
//! Fig. 6 for this design (`camera/fig-camera.svg`, inlined), a plot of SSIM against distance
//! with and without the collimator (the mean over the built-in test images, which are not in
//! the training distribution), a table of every score, the Radon coverage, the training set
//! (n, SNR, seed) and the simulation's assumptions. The plot is drawn with [`super::svg`], so
//! it carries its data as `data-points` like the report's other charts.

use serde::Serialize;

use crate::build::camera::CameraOutputs;
use crate::build::summary::CameraSummary;
use crate::camera::COVERAGE_WARN;
use crate::units::round_sig;

use super::svg::{Axis, Chart, Marker, Series};

/// File of the SSIM plot, relative to the output folder.
pub const SSIM_FILE: &str = "figures/fig-camera-ssim.svg";
/// File of the exposure-sweep plot, relative to the output folder.
pub const SWEEP_FILE: &str = "figures/fig-camera-sweep.svg";
/// The Fig. 6 file the build wrote, relative to the output folder.
pub const FIGURE_FILE: &str = "camera/fig-camera.svg";

/// One line of the score table: a test image at a distance, without and with the collimator.
#[derive(Debug, Clone, Serialize)]
pub struct CameraScoreRow {
    /// Test image name.
    pub image: String,
    /// Distance, formatted with unit.
    pub distance: String,
    /// SSIM of the reconstruction without the collimator.
    pub ssim_bare: String,
    /// SSIM of the reconstruction with the collimator.
    pub ssim_collimator: String,
    /// PSNR without the collimator, dB.
    pub psnr_bare: String,
    /// PSNR with the collimator, dB.
    pub psnr_collimator: String,
}

/// What a template shows of the camera simulation.
#[derive(Debug, Clone, Serialize)]
pub struct CameraSection {
    /// Fig. 6 for this design, as an inline `<svg>` element.
    pub figure_svg: String,
    /// The SSIM-against-distance plot, as an inline `<svg>` element.
    pub ssim_svg: String,
    /// The exposure-sweep plot (SSIM against light level), as an inline `<svg>` element;
    /// empty without a sweep.
    pub sweep_svg: String,
    /// [`SWEEP_FILE`].
    pub sweep_file: &'static str,
    /// The crossover per distance, in words.
    pub crossover: Vec<String>,
    /// [`FIGURE_FILE`].
    pub figure_file: &'static str,
    /// [`SSIM_FILE`].
    pub ssim_file: &'static str,
    /// Radon coverage in per cent, formatted.
    pub radon_coverage: String,
    /// True when the coverage is at least [`COVERAGE_WARN`].
    pub coverage_ok: bool,
    /// Training images n.
    pub training_images: usize,
    /// How they are generated.
    pub training_model: String,
    /// The SNR, formatted (`40 dB`, or `noise-free`).
    pub snr: String,
    /// Seed.
    pub seed: u64,
    /// Reconstruction grid, pixels per side.
    pub pixels: usize,
    /// Measurements (rows of T).
    pub measurements: usize,
    /// Number of test images the plot averages.
    pub test_images: usize,
    /// The score table.
    pub rows: Vec<CameraScoreRow>,
    /// The simulation's assumptions.
    pub assumptions: Vec<String>,
    /// Its warnings.
    pub warnings: Vec<String>,
}

fn fmt4(v: f64) -> String {
    format!("{v:.4}")
}

/// Distinct values in first-seen order (distances and image names of the rows).
fn distinct<T: PartialEq + Clone>(it: impl Iterator<Item = T>) -> Vec<T> {
    let mut v: Vec<T> = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// The mean SSIM over the test images at each distance, without (`false`) or with the
/// collimator: (distance mm, mean SSIM) in the order of the summary's distances.
pub fn mean_ssim(s: &CameraSummary, collimator: bool) -> Vec<(f64, f64)> {
    s.distances_mm
        .iter()
        .filter_map(|&d| {
            let v: Vec<f64> = s
                .rows
                .iter()
                .filter(|r| r.distance_mm == d && r.collimator == collimator)
                .map(|r| r.ssim)
                .collect();
            (!v.is_empty()).then(|| (d, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect()
}

/// The SSIM-against-distance plot: two curves, with and without the collimator, each the
/// mean over the test images.
pub fn ssim_chart(s: &CameraSummary) -> String {
    let bare = mean_ssim(s, false);
    let with = mean_ssim(s, true);
    let dmax = s.distances_mm.iter().copied().fold(0.0, f64::max);
    let lo = bare.iter().chain(&with).map(|p| p.1).fold(0.0f64, f64::min);
    let images = distinct(s.rows.iter().map(|r| r.image.clone())).len();
    let mut ch = Chart::new(
        "fig-camera-ssim-svg",
        "SSIM of the reconstruction against distance, with and without the collimator",
        Axis::nice(0.0, dmax * 1.1, "scene distance d from the LC (mm)"),
        Axis::new(lo, 1.0, &format!("SSIM, mean of {images} test images")),
    );
    for (name, pts, colour, collimator) in [
        ("with the collimator", &with, 0, true),
        ("without the collimator (bare film)", &bare, 1, false),
    ] {
        ch.series.push(Series {
            name: name.into(),
            points: pts.clone(),
            colour,
            dashed: !collimator,
            data: vec![("collimator".into(), collimator.to_string())],
        });
        for &(x, y) in pts {
            ch.markers.push(Marker {
                x,
                y,
                label: String::new(),
                colour,
            });
        }
    }
    ch.render()
}

/// The exposure-sweep plot: mean SSIM against log10 of the light level (the bare film's e⁻
/// per measurement at exposure 1), one curve per distance and configuration; empty without
/// a sweep.
pub fn sweep_chart(s: &CameraSummary) -> String {
    let sw = &s.exposure_sweep;
    if sw.is_empty() {
        return String::new();
    }
    let lx = |p: &crate::camera::SweepPoint| p.photons.log10();
    let xmin = sw.iter().map(lx).fold(f64::INFINITY, f64::min);
    let xmax = sw.iter().map(lx).fold(f64::NEG_INFINITY, f64::max);
    let lo = sw.iter().map(|p| p.ssim).fold(0.0f64, f64::min);
    let mut ch = Chart::new(
        "fig-camera-sweep-svg",
        "SSIM against light level, with and without the collimator (the exposure sweep)",
        Axis::new(
            xmin,
            xmax,
            "log10 light level: the bare film's mean photo-electrons per measurement at exposure 1",
        ),
        Axis::new(lo, 1.0, "SSIM, mean of the test images"),
    );
    for (di, &d) in s.distances_mm.iter().enumerate() {
        for collimator in [true, false] {
            let pts: Vec<(f64, f64)> = sw
                .iter()
                .filter(|p| p.distance_mm == d && p.collimator == collimator)
                .map(|p| (lx(p), p.ssim))
                .collect();
            if pts.is_empty() {
                continue;
            }
            ch.series.push(Series {
                name: format!(
                    "{}, {}",
                    crate::units::format_length(d),
                    if collimator {
                        "with the collimator"
                    } else {
                        "bare film"
                    }
                ),
                points: pts.clone(),
                colour: di,
                dashed: !collimator,
                data: vec![
                    ("collimator".into(), collimator.to_string()),
                    ("distance_mm".into(), d.to_string()),
                ],
            });
            for (x, y) in pts {
                ch.markers.push(Marker {
                    x,
                    y,
                    label: String::new(),
                    colour: di,
                });
            }
        }
    }
    ch.render()
}

/// The crossover of one distance in words.
pub fn crossover_text(c: &crate::camera::Crossover) -> String {
    let d = crate::units::format_length(c.distance_mm);
    match (c.status.as_str(), c.photons) {
        ("always", _) => format!("{d}: the collimator wins at every swept light level"),
        ("never", _) => format!("{d}: never — the bare film wins at every swept light level"),
        (status, Some(p)) => format!(
            "{d}: the collimator wins above {} e⁻ per bare-film measurement at exposure 1{}",
            round_sig(p, 3),
            if status == "mixed" {
                " (the sign changes more than once)"
            } else {
                ""
            }
        ),
        (status, None) => format!("{d}: {status}"),
    }
}

/// The section of `c`.
pub fn section(c: &CameraOutputs) -> CameraSection {
    let s = &c.summary;
    let start = c.figure_svg.find("<svg").unwrap_or(0);
    let images = distinct(s.rows.iter().map(|r| r.image.clone()));
    let mut rows = Vec::new();
    for &d in &s.distances_mm {
        for im in &images {
            let find = |with: bool| {
                s.rows
                    .iter()
                    .find(|r| r.distance_mm == d && r.collimator == with && r.image == *im)
            };
            let (Some(b), Some(w)) = (find(false), find(true)) else {
                continue;
            };
            let psnr = |p: Option<f64>| p.map_or("∞".to_string(), |v| format!("{v:.2}"));
            rows.push(CameraScoreRow {
                image: im.clone(),
                distance: crate::units::format_length(d),
                ssim_bare: fmt4(b.ssim),
                ssim_collimator: fmt4(w.ssim),
                psnr_bare: psnr(b.psnr_db),
                psnr_collimator: psnr(w.psnr_db),
            });
        }
    }
    CameraSection {
        figure_svg: c.figure_svg[start..].trim_end().to_string(),
        ssim_svg: ssim_chart(s),
        sweep_svg: sweep_chart(s),
        sweep_file: SWEEP_FILE,
        crossover: s.crossover.iter().map(crossover_text).collect(),
        figure_file: FIGURE_FILE,
        ssim_file: SSIM_FILE,
        radon_coverage: format!("{} %", round_sig(100.0 * s.radon_coverage, 5)),
        coverage_ok: s.radon_coverage >= COVERAGE_WARN,
        training_images: s.training_images,
        training_model: s.training_model.clone(),
        snr: match s.snr_db {
            Some(v) => format!("{} dB", round_sig(v, 6)),
            None => s.noise_model.clone(),
        },
        seed: s.seed,
        pixels: s.pixels,
        measurements: s.measurements,
        test_images: images.len(),
        rows,
        assumptions: s.assumptions.clone(),
        warnings: s.warnings.clone(),
    }
}
