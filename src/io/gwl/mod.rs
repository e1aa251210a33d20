//! Two-photon job (`gwl/`): the walls as stitched write blocks in Nanoscribe's GWL language.
//!
//! # Job
//!
//! `job.gwl` sets the scan mode (`GalvoScanMode` or `PiezoScanMode`, then `ContinuousMode`),
//! `PowerScaling`, `LaserPower`, `ScanSpeed` and `FindInterfaceAt`, then visits every block
//! with absolute stage moves (`StageGotoX x`, `StageGotoY y`, µm) and `include block_….gwl`.
//! Coordinates inside a block are relative to the stage position (the block's centre), in µm;
//! z is measured from the found interface, 0 at the substrate and H at the top.
//!
//! # Blocks
//!
//! A block is a whole number of lattice periods: n·w along x and n·w (square) or m·2s
//! (hexagonal, two rows of spacing s = w·√3/2) along y, the largest that fits the objective's
//! write field with the overlap: n·w + overlap ≤ field. Each block writes its rectangle grown by
//! half the overlap on every side, so neighbours overlap by `overlap`. Seams lie inside holes:
//! through hole centres on the square lattice, through hole-centre rows along y and w/4 off the
//! centres along x on the hexagonal one (where a line through the centres would run along the
//! walls of every other row).
//!
//! Blocks whose grown rectangle holds only placed holes (no outline, no border, no missing
//! site) are *interior*: the lattice repeats with the block, so they are identical and share
//! `block_interior.gwl`. The others (clipped by the outline and border) get `block_K.gwl`.
//! The job's size therefore grows with the plate's perimeter, not its area.
//!
//! # Inside a block
//!
//! The solid is the grown rectangle ∩ outline polygon less the placed holes. It is sliced at
//! z = k·H/N, k = 0…N, N = ⌈H/slice⌉ (the top slice at H). Each slice writes the contours (hole
//! boundaries and the outline, clipped to the block) and then a hatch of lines `hatch` apart,
//! along x on even slices and along y on odd ones (the direction alternates per slice; lines
//! alternate their sense, serpentine). Each trajectory is `x y z` lines ended by `Write`. Holes
//! are never written: hatch lines are the complement of the hole intervals on each line.
//!
//! The 2-D pattern of a block is computed once (contours, x-hatch, y-hatch) and repeated per
//! slice with its z, so planning costs O(blocks files × lines) and writing is text output.
//!
//! # Write time
//!
//! Total written path length (every Write trajectory, contours and hatch, summed over the
//! visits of each file) / scan speed, plus one stage move (travel, settling, interface) per
//! block. [`estimate`] gives the same figure in closed form for designs too large to plan
//! (the fabrication check).
//!
//! Pure: no file I/O; [`GwlJob::files`] lists the files with a write function each, for the
//! build to stage.
//!
//! # Files
//!
//! * this file: the public API (input, figures, errors, [`GwlJob`], [`JobFile`]);
//! * `grid`: the settings check, the block size and the block grid of [`GwlJob::plan`];
//! * `pattern`: the 2-D pattern of one block (contours, hatch lines between the holes);
//! * `dedupe`: block files by content, so identical edge blocks share a file;
//! * `text`: the GWL text of `job.gwl` and of each block file.

mod dedupe;
mod grid;
mod pattern;
mod text;

use std::io::Write;

use thiserror::Error;

use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::model::InputError;

pub use grid::{block_size, check_settings};
use pattern::Pattern;

/// Micrometres per millimetre.
const UM: f64 = 1000.0;

/// Errors of the GWL writer.
#[derive(Debug, Error)]
pub enum GwlError {
    /// A setting or the design does not allow a job.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Writing failed.
    #[error("writing GWL: {0}")]
    Io(#[from] std::io::Error),
}

pub use crate::model::{ScanMode, TwoPhotonSettings};

/// What the job needs of the collimator.
#[derive(Debug, Clone, Copy)]
pub struct GwlInput<'a> {
    /// Design name (comment only).
    pub name: &'a str,
    /// The placed holes.
    pub layout: &'a Layout,
    /// The outline polygon the mesh uses.
    pub outline: &'a OutlinePolygon,
    /// Height H, mm.
    pub height: f64,
}

/// Figures of a job, for the summary.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GwlStats {
    /// Blocks visited.
    pub blocks: u64,
    /// Of which interior (sharing one file).
    pub interior_blocks: u64,
    /// Block files (1 shared interior file when there are interior blocks, plus edge blocks).
    pub block_files: u64,
    /// Block pitch along x and y (stage steps), µm.
    pub block_um: [f64; 2],
    /// Slices per block.
    pub slices: u64,
    /// Slice distance actually used (H/N), µm.
    pub slice_um: f64,
    /// Total written path length, µm.
    pub path_length_um: f64,
    /// Estimated write time: path / scan speed + blocks × stage move, s.
    pub write_time_s: f64,
}

/// One block visit.
#[derive(Debug, Clone, Copy)]
struct Visit {
    /// Stage position (block centre), µm.
    at: [f64; 2],
    /// Index into the files.
    file: usize,
}

/// A planned job.
#[derive(Debug, Clone)]
pub struct GwlJob {
    name: String,
    settings: TwoPhotonSettings,
    visits: Vec<Visit>,
    /// (file name, pattern, length of one visit).
    files: Vec<(String, Pattern, f64)>,
    slices: Vec<f64>,
    stats: GwlStats,
}

/// One output file of the job: a path relative to the output folder and its writer.
pub struct JobFile<'a> {
    /// Relative path, e.g. `gwl/job.gwl`.
    pub path: String,
    job: &'a GwlJob,
    /// `None`: job.gwl; `Some(i)`: block file i.
    which: Option<usize>,
}

impl JobFile<'_> {
    /// Writes the file's bytes into `out`.
    pub fn write<W: Write>(&self, out: W) -> Result<(), GwlError> {
        match self.which {
            None => self.job.write_job(out),
            Some(i) => self.job.write_block(i, out),
        }
    }
}

fn bad(field: &str, value: String, limit: String) -> GwlError {
    InputError::new(field, value, limit).into()
}

fn um(v: f64) -> String {
    format!("{} µm", crate::units::sig(v, 6))
}

impl GwlJob {
    /// The job's figures.
    pub fn stats(&self) -> GwlStats {
        self.stats
    }

    /// Every file of the job, `gwl/job.gwl` first, each with its writer.
    pub fn files(&self) -> Vec<JobFile<'_>> {
        let mut v = vec![JobFile {
            path: "gwl/job.gwl".into(),
            job: self,
            which: None,
        }];
        for (i, (name, _, _)) in self.files.iter().enumerate() {
            v.push(JobFile {
                path: format!("gwl/{name}"),
                job: self,
                which: Some(i),
            });
        }
        v
    }
}

pub use crate::fab::{Estimate, estimate};
