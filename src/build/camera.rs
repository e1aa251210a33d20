//! The camera simulation's outputs in a build: `camera/` in the output folder.
//!
//! # Design
//!
//! [`crate::camera::run`] does the work and returns every file in memory; this module checks
//! the options against the design (naming the build's flags and design fields in errors),
//! stages the files under `camera/` through the build's one [`Stage`] (so they are renamed
//! into place with everything else, or not at all), and turns the run into the typed
//! [`CameraSummary`] of `summary.json` plus the figure the report inlines
//! ([`CameraOutputs`]). [`crate::evaluate::camera::plan`] lists the same files with estimated
//! sizes for `--dry-run` and the output limit, before anything is computed.
//!
//! The camera's stage timings are the only figures that depend on the machine; a build leaves
//! them out of `camera/camera.json` and `summary.json` (unless [`CameraOptions::timings`]),
//! so every file is byte-identical for the same design.
//!
//! The progress indicator is a stage line with the elapsed time (the simulation is one call).

use crate::camera::{self, CameraOptions};
use crate::design::Design;
use crate::lc::Lc;

use super::stage::{Kind, Stage};
use super::summary::CameraSummary;
use super::{BuildError, Progress, json_bytes};
pub use crate::evaluate::camera::{check, file_names};

pub use crate::evaluate::camera::DIR;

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
        snr_db: match o.noise {
            camera::Noise::FixedSnr(db) => db.is_finite().then_some(db),
            camera::Noise::Photons { .. } => None,
        },
        noise_model: o.noise.describe(),
        inverse: run.json["inverse_method"]
            .as_str()
            .unwrap_or_default()
            .to_string(),
        exposure_sweep: run.sweep.clone(),
        crossover: run.crossovers.clone(),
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
