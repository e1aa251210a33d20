//! The camera simulation's outputs in a build: `camera/` in the output folder.
//!
//! # Design
//!
//! [`crate::camera::run`] does the work and returns every file in memory; this module checks
//! the options against the design (naming the build's flags and design fields in errors),
//! stages the files under `camera/` through the build's one [`Stage`] (so they are renamed
//! into place with everything else, or not at all), and turns the run into the typed
//! [`CameraSummary`] of `summary.json` plus the figure the report inlines
//! ([`CameraOutputs`]). [`plan`] lists the same files with estimated sizes for
//! `--dry-run` and the output limit, before anything is computed.
//!
//! The camera's stage timings are the only figures that depend on the machine; a build leaves
//! them out of `camera/camera.json` and `summary.json` (unless [`CameraOptions::timings`]),
//! so every file is byte-identical for the same design.
//!
//! The progress indicator is a stage line with the elapsed time (the simulation is one call).

use crate::camera::{self, CameraOptions};
use crate::design::Design;
use crate::lc::Lc;
use crate::model::InputError;

use super::preflight::{Plan, PlannedFile};
use super::stage::{Kind, Stage};
use super::summary::CameraSummary;
use super::{BuildError, Progress, json_bytes};

/// The folder of the camera outputs, relative to the output folder.
pub const DIR: &str = "camera";

/// What the camera outputs hand on: the summary and the figure the report inlines.
#[derive(Debug, Clone)]
pub struct CameraOutputs {
    /// The summary (`summary.json`'s `camera`).
    pub summary: CameraSummary,
    /// `camera/fig-camera.svg` as written (the paper's Fig. 6 for this design).
    pub figure_svg: String,
}

/// Format and unit of a camera file (path relative to `camera/`), for the summary.
pub fn kind(rel: &str) -> Kind {
    let format = if rel.ends_with(".png") {
        "PNG, 16-bit grey"
    } else if rel.ends_with(".svg") {
        "figure (SVG)"
    } else {
        "JSON"
    };
    Kind {
        format,
        unit: "pixels of the reconstruction grid (mm in camera.json)",
    }
}

/// Checks `o` against `design` before anything is built; errors name the build's flags
/// (`--camera-train`, `--camera-pixels`) and the design's `optics.distances`.
pub fn check(design: &Design, o: &CameraOptions) -> Result<(), InputError> {
    camera::check_options(&design.collimator, o).map_err(|mut e| {
        e.field = match e.field.as_str() {
            "--train" => "--camera-train".into(),
            "--pixels" => "--camera-pixels".into(),
            "--distances" => "optics.distances".into(),
            _ => e.field,
        };
        e
    })
}

/// The camera files' names (relative to `camera/`), in the order [`camera::run`] returns them.
pub fn file_names(o: &CameraOptions) -> Vec<String> {
    let images: Vec<String> = camera::test_images(11, o.seed)
        .into_iter()
        .map(|(name, _)| name)
        .collect();
    let mut v = vec!["camera.json".to_string()];
    v.extend(images.iter().map(|i| format!("truth-{i}.png")));
    for &d in &o.distances {
        for optics in ["bare", "collimator"] {
            let tag = format!("{}-{optics}", camera::mm_label(d));
            for i in &images {
                v.push(format!("recon-{i}-{tag}.png"));
                v.push(format!("sensor-{i}-{tag}.png"));
            }
        }
    }
    v.push("fig-camera.svg".to_string());
    v
}

/// Estimated bytes of a 16-bit grey PNG of N × N pixels: the raw scan lines (filter byte +
/// 2 bytes per pixel) plus the chunks; noisy reconstructions barely compress, so this is
/// close for them and generous for the flat-toned truths.
fn png16_estimate(n: u64) -> u64 {
    n * (2 * n + 1) + 100
}

/// Adds the camera files of `o` (`camera/…`) to `plan`, before `summary.json`, and updates
/// the total; checks the options first. The truths' PNGs are exact (they are encoded here,
/// a few milliseconds); every other size is an estimate.
pub fn plan(plan: &mut Plan, design: &Design, o: &CameraOptions) -> Result<(), BuildError> {
    check(design, o)?;
    let n = o.pixels as u64;
    let mut truths = Vec::new();
    for (name, img) in camera::test_images(o.pixels, o.seed) {
        truths.push((
            format!("truth-{name}.png"),
            camera::metrics::png16(&img)?.len(),
        ));
    }
    let names = file_names(o);
    let rows = (names.len() as u64 - 5) / 2;
    // The figure: one 8-bit panel per truth and per sensor image and reconstruction, upscaled
    // by nearest neighbour (which deflate undoes), base64-encoded (4/3), plus each panel's
    // markup and the titles. Measured: a panel's PNG is about 0.65 bytes per source pixel
    // plus 300 (105 kB for the default film at 64 px, 38 kB at 16 px; this gives 117 and 38).
    let panels = 3 + 2 * rows;
    let figure = 4_000 + panels * ((n * n * 65 / 100 + 300) * 4 / 3 + 250);
    let planned: Vec<PlannedFile> = names
        .iter()
        .map(|name| {
            if let Some((_, len)) = truths.iter().find(|t| t.0 == *name) {
                return PlannedFile {
                    path: format!("{DIR}/{name}"),
                    bytes: *len as u64,
                    exact: true,
                    refused: None,
                };
            }
            let bytes = if name.ends_with(".png") {
                png16_estimate(n)
            } else if name.ends_with(".svg") {
                figure
            } else {
                // camera.json: the fixed text and one record per row and per configuration
                // (measured: 7.6 kB for 2 distances).
                2_000 + 330 * rows + 400 * 2 * o.distances.len() as u64
            };
            PlannedFile {
                path: format!("{DIR}/{name}"),
                bytes,
                exact: false,
                refused: None,
            }
        })
        .collect();
    let at = plan
        .files
        .iter()
        .position(|f| f.path == "summary.json")
        .unwrap_or(plan.files.len());
    plan.files.splice(at..at, planned);
    plan.total_bytes = plan.files.iter().map(|f| f.bytes).sum();
    Ok(())
}

/// Runs the camera simulation of `design` over its film `lc` and stages its files under
/// `camera/`; prints its warnings on stderr. A spinner shows on stderr when `progress`.
pub fn stage_camera(
    stage: &mut Stage,
    design: &Design,
    lc: &Lc,
    o: &CameraOptions,
    progress: &Progress,
) -> Result<CameraOutputs, BuildError> {
    check(design, o)?;
    // The physics follows the design: the wave angular response when it is not geometric,
    // as the report's PSF (psf::angular_response), whatever the caller's options say.
    let o = &CameraOptions {
        angular: crate::psf::angular_response(&design.collimator, &design.optics)?,
        ..o.clone()
    };
    let run = {
        let _line = progress.stage(&format!(
            "camera: {} distances × (bare film, collimator), {} × {} px, n = {} training images",
            o.distances.len(),
            o.pixels,
            o.pixels,
            o.training
        ));
        camera::run(&design.name, &design.collimator, lc, o)?
    };
    for w in &run.warnings {
        eprintln!("warning: camera: {w}");
    }
    let mut files = Vec::with_capacity(run.files.len());
    let mut figure_svg = String::new();
    for (rel, bytes) in &run.files {
        files.push(stage.write_bytes(&format!("{DIR}/{rel}"), kind(rel), bytes)?);
        if rel == "fig-camera.svg" {
            figure_svg = String::from_utf8_lossy(bytes).into_owned();
        }
    }
    let summary = CameraSummary {
        pixels: o.pixels,
        pixel_mm: run.pixel_mm,
        measurements: run.measurements,
        radon_coverage: run.radon_coverage,
        distances_mm: o.distances.clone(),
        training_images: o.training,
        training_model: camera::TRAINING_MODEL.to_string(),
        snr_db: o.snr_db.is_finite().then_some(o.snr_db),
        seed: o.seed,
        ambient: o.ambient,
        rows: run.rows.clone(),
        assumptions: camera::ASSUMPTIONS.iter().map(|a| a.to_string()).collect(),
        warnings: run.warnings.clone(),
        timings: o.timings.then(|| run.timings.clone()),
        files,
    };
    // Serialisable as summary.json will need it (no NaN): fail here, naming the block.
    json_bytes("summary.json camera", &summary)?;
    Ok(CameraOutputs {
        summary,
        figure_svg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_count_every_image_distance_and_optics() {
        let o = CameraOptions::new(vec![30.0, 130.0]);
        let names = file_names(&o);
        // camera.json + 3 truths + 2 distances × 2 optics × 3 images × (recon, sensor) + figure.
        assert_eq!(names.len(), 1 + 3 + 2 * 2 * 3 * 2 + 1);
        assert!(names.contains(&"recon-usaf-130mm-collimator.png".to_string()));
        assert!(names.contains(&"sensor-dead-leaves-30mm-bare.png".to_string()));
    }
}
