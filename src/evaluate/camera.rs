//! The camera simulation's outputs in the evaluation: the options checked against the design
//! (naming the build's flags and design fields) and the files `camera/` will hold, with their
//! estimated sizes, before anything is computed.

use crate::camera::{self, CameraOptions};
use crate::design::Design;
use crate::model::InputError;

use super::EvaluateError;
use super::plan::{Plan, PlannedFile};

/// The folder of the camera outputs, relative to the output folder.
pub const DIR: &str = "camera";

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
pub fn plan(plan: &mut Plan, design: &Design, o: &CameraOptions) -> Result<(), EvaluateError> {
    check(design, o)?;
    let n = o.pixels as u64;
    let mut truths = Vec::new();
    for (name, img) in camera::test_images(o.pixels, o.seed) {
        truths.push((
            format!("truth-{name}.png"),
            camera::metrics::png16(&img)
                .map_err(EvaluateError::Camera)?
                .len(),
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
                // (measured: 7.6 kB for 2 distances before the photon budget).
                // The photon budget's text and fields, and the exposure sweep's points
                // (about 260 bytes each) and crossovers.
                4_000
                    + 330 * rows
                    + 520 * 2 * o.distances.len() as u64
                    + 260 * 2 * (o.distances.len() * o.sweep.len()) as u64
                    + 120 * o.distances.len() as u64
            };
            PlannedFile {
                path: format!("{DIR}/{name}"),
                bytes,
                exact: false,
                refused: None,
            }
        })
        .collect();
    plan.insert_before("summary.json", planned);
    Ok(())
}
