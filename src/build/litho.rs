//! The micro-fabrication outputs of `soller build` (issue 10): `collimator.gds` and the
//! two-photon job `gwl/`.
//!
//! [`crate::evaluate::litho::plan`] resolves both before anything is written, so that bad
//! input (a design that does not fit GDSII coordinates, a block smaller than one pitch, an
//! overlap larger than the block, a field beyond the objective) exits with code 2 and leaves
//! no file, in a build and in its dry run alike. [`write`](fn@write) then streams
//! every file into the build's [`Stage`], committed with the rest and returns the
//! entries for `summary.json` and the figures for its `litho` and `two_photon` sections.

use std::path::Path;

use serde_json::{Value, json};

use crate::design::Design;
pub use crate::evaluate::litho::LithoPlan;
use crate::geometry::outline::OutlinePolygon;
use crate::io::gds::{GdsError, GdsStats};
use crate::io::gwl::GwlError;
use crate::model::Lattice;

use super::BuildError;
use super::stage::{FileEntry, Kind, Stage, StageError};

type Error = BuildError;

fn io_err(path: &Path, source: std::io::Error) -> Error {
    StageError::Io {
        path: path.display().to_string(),
        source,
    }
    .into()
}

fn gds_err(path: &Path, e: GdsError) -> Error {
    match e {
        GdsError::Input(i) => BuildError::Input(i),
        GdsError::Io(s) => io_err(path, s),
    }
}

fn gwl_err(path: &Path, e: GwlError) -> Error {
    match e {
        GwlError::Input(i) => BuildError::Input(i),
        GwlError::Io(s) => io_err(path, s),
    }
}

/// What was written: the summary entries and sections.
pub struct LithoWritten {
    /// Files for `summary.json`.
    pub files: Vec<FileEntry>,
    /// The `litho` section.
    pub litho: Value,
    /// The `two_photon` section (`null` without `--format gwl`).
    pub two_photon: Value,
}

/// Stages the planned files into `stage` and describes them.
pub fn write(
    plan: &LithoPlan,
    design: &Design,
    outline: &OutlinePolygon,
    stage: &mut Stage,
) -> Result<LithoWritten, Error> {
    let mut files = Vec::new();
    let mut gds_stats: Option<GdsStats> = None;
    if let Some(g) = &plan.gds {
        let rel = "collimator.gds";
        let kind = Kind {
            format: "GDSII stream (release 6), hierarchical",
            unit: "user unit 1 µm, database unit 1 nm",
        };
        files.push(stage.write_with(rel, kind, |w| -> Result<(), Error> {
            gds_stats = Some(g.write(w).map_err(|e| gds_err(Path::new(rel), e))?);
            Ok(())
        })?);
    }
    let mut two_photon = Value::Null;
    if let Some(job) = &plan.gwl {
        for jf in job.files() {
            let kind = Kind {
                format: "Nanoscribe GWL",
                unit: "µm (block coordinates relative to the stage)",
            };
            files.push(stage.write_with(&jf.path, kind, |w| -> Result<(), Error> {
                jf.write(w).map_err(|e| gwl_err(Path::new(&jf.path), e))
            })?);
        }
        let st = job.stats();
        let s = &plan.two_photon;
        two_photon = json!({
            "field_um": s.field_um,
            "objective_field_um": s.objective_field_um,
            "slice_um": s.slice_um,
            "slice_used_um": st.slice_um,
            "hatch_um": s.hatch_um,
            "overlap_um": s.overlap_um,
            "laser_power_percent": s.laser_power,
            "scan_speed_um_s": s.scan_speed_um_s,
            "find_interface_at_um": s.find_interface_at_um,
            "stage_move_s": s.stage_move_s,
            "scan_mode": s.scan_mode,
            "blocks": st.blocks,
            "interior_blocks": st.interior_blocks,
            "block_files": st.block_files,
            "block_um": st.block_um,
            "slices": st.slices,
            "path_length_um": st.path_length_um,
            "write_time_s": st.write_time_s,
            "write_time_h": st.write_time_s / 3600.0,
            "max_write_time_s": s.max_write_time_s,
            "note": "write time = written path / scan speed + blocks × stage move",
        });
    }
    // Blocks of an earlier build that this job does not write would be mistaken for its own;
    // they are removed when the stage is created, before this build's files are committed.
    if plan.gwl.is_some() {
        let dir = stage.dir().join("gwl");
        if let Ok(rd) = std::fs::read_dir(&dir) {
            for entry in rd.flatten() {
                let name = entry.file_name().to_string_lossy().into_owned();
                let rel = format!("gwl/{name}");
                if name.ends_with(".gwl") && !files.iter().any(|f| f.path == rel) {
                    std::fs::remove_file(entry.path()).map_err(|e| io_err(&entry.path(), e))?;
                }
            }
        }
    }
    let c = &design.collimator;
    let sagitta = match outline {
        crate::geometry::outline::OutlinePolygon::Circle { sagitta, .. } => *sagitta,
        _ => 0.0,
    };
    let litho = json!({
        "height_mm": c.height,
        "pitch_mm": c.pitch,
        "wall_mm": c.wall,
        "border_mm": c.border,
        "lattice": match c.lattice { Lattice::Square => "square", Lattice::Hexagonal => "hexagonal" },
        "outline_sagitta_mm": sagitta,
        "layers": plan.settings.layers,
        "marks": plan.settings.marks,
        "gds": gds_stats,
    });
    Ok(LithoWritten {
        files,
        litho,
        two_photon,
    })
}
