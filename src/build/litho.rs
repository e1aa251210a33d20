//! The micro-fabrication outputs of `soller build` (issue 10): `collimator.gds` and the
//! two-photon job `gwl/`.
//!
//! [`plan`] resolves both before anything is written, so that bad input (a design that does
//! not fit GDSII coordinates, a block smaller than one pitch, an overlap larger than the block,
//! a field beyond the objective) exits with code 2 and leaves no file. [`write`](fn@write) then streams
//! every file into the build's [`Stage`], committed with the rest and returns the
//! entries for `summary.json` and the figures for its `litho` and `two_photon` sections.

use std::path::Path;

use serde_json::{Value, json};

use crate::design::Design;
use crate::geometry::Plate;
use crate::io::gds::{GdsError, GdsPlan, GdsStats};
use crate::io::gwl::{GwlError, GwlInput, GwlJob};
use crate::model::{InputError, Lattice, LithoSettings, TwoPhotonSettings};

use super::BuildError;
use super::stage::{FileEntry, Kind, Stage, StageError};

type Error = BuildError;

/// The planned outputs.
pub struct LithoPlan {
    gds: Option<GdsPlan>,
    gwl: Option<GwlJob>,
    settings: LithoSettings,
    two_photon: TwoPhotonSettings,
}

fn input_err(e: InputError) -> Error {
    BuildError::Input(e)
}

fn io_err(path: &Path, source: std::io::Error) -> Error {
    StageError::Io {
        path: path.display().to_string(),
        source,
    }
    .into()
}

fn gds_err(path: &Path, e: GdsError) -> Error {
    match e {
        GdsError::Input(i) => input_err(i),
        GdsError::Io(s) => io_err(path, s),
    }
}

fn gwl_err(path: &Path, e: GwlError) -> Error {
    match e {
        GwlError::Input(i) => input_err(i),
        GwlError::Io(s) => io_err(path, s),
    }
}

/// `SOURCE_DATE_EPOCH`, when set to an integer.
fn source_date_epoch() -> Option<i64> {
    std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
}

/// Plans the GDSII and/or GWL outputs of a flat plate; nothing is written.
pub fn plan(design: &Design, plate: &Plate, gds: bool, gwl: bool) -> Result<LithoPlan, Error> {
    let c = &design.collimator;
    let settings = design.litho.unwrap_or_default();
    let two_photon = design.two_photon.unwrap_or_default();
    if (gds || gwl) && c.bend_radius.is_some() {
        return Err(input_err(InputError::new(
            "collimator.bend_radius",
            crate::units::format_length(c.bend_radius.unwrap_or(0.0)),
            "GDSII masks and two-photon jobs describe the flat plate: remove the bend for --format gds/gwl (bend the part after fabrication)",
        )));
    }
    // The design's own process must be able to make the features the files ask for.
    if let Some(choice) = &design.process {
        let limits = choice.limits();
        let a = c.hole_width();
        let fmt = crate::units::format_length;
        let mut need: Vec<(&str, f64, &crate::fab::Limit, &str)> = Vec::new();
        if let (true, Some(m)) = (gds, &limits.mask) {
            need.push(("collimator.pitch", a, &m.min_feature, "hole a"));
            need.push(("collimator.wall", c.wall, &m.min_space, "wall g"));
        }
        if gwl && choice.preset == crate::fab::Preset::TwoPhoton {
            need.push(("collimator.pitch", a, &limits.min_hole, "hole a"));
            need.push(("collimator.wall", c.wall, &limits.min_wall, "wall g"));
        }
        for (field, v, lim, what) in need {
            if v < lim.value * (1.0 - crate::fab::REL_TOL) {
                return Err(input_err(InputError::new(
                    field,
                    fmt(if field == "collimator.wall" {
                        c.wall
                    } else {
                        c.pitch
                    }),
                    format!(
                        "{what} = {} is below the minimum feature {} of {} ({})",
                        fmt(v),
                        fmt(lim.value),
                        choice.preset.title(),
                        lim.source.label()
                    ),
                )));
            }
        }
    }
    let gds_plan = if gds {
        let input = crate::io::gds::GdsInput {
            name: &design.name,
            layout: &plate.layout,
            outline: &plate.outline,
            border: c.border,
            height: c.height,
            wall: c.wall,
            alpha_deg: c.alpha_deg,
        };
        Some(
            GdsPlan::new(
                &input,
                &crate::io::gds::options(&settings, source_date_epoch()),
            )
            .map_err(|e| gds_err(Path::new("collimator.gds"), e))?,
        )
    } else {
        None
    };
    let gwl_job = if gwl {
        let input = GwlInput {
            name: &design.name,
            layout: &plate.layout,
            outline: &plate.outline,
            height: c.height,
        };
        Some(GwlJob::plan(&input, &two_photon).map_err(|e| gwl_err(Path::new("gwl"), e))?)
    } else {
        None
    };
    Ok(LithoPlan {
        gds: gds_plan,
        gwl: gwl_job,
        settings,
        two_photon,
    })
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
    plate: &Plate,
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
    let sagitta = match &plate.outline {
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
