//! Writing the meshes: the plate streamed once per requested format (STL, GLB, 3MF, STEP)
//! and once into the bounded-memory [`StreamValidator`], each pass in its own thread.
//!
//! Generating the plate again costs far less than encoding or writing it, so separate passes
//! beat one shared pass on a multi-core machine. Every file is opened through the
//! [`Stage`] and left uncommitted; what each writer learns on the way out (size and SHA-256,
//! the STEP writer's account of its solid) comes back with it.

use std::io::{BufWriter, Write};
use std::path::Path;

use super::stage::{AtomicFile, HashingWriter};
use super::{BuildError, Format, Progress, Stage, progress};
use crate::geometry::Plate;
use crate::io::glb::GlbWriter;
use crate::io::stl::StlWriter;
use crate::mesh::MeshError;
use crate::validate::{MeshReport, StreamValidator};

/// Size of the write buffer of mesh files.
const WRITE_BUFFER: usize = 1 << 20;

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> MeshError + '_ {
    move |source| MeshError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Streams the plate into one sink per format and into the validator, each pass in its own
/// thread (generation is cheap next to encoding and writing, so separate passes beat one
/// shared pass on a multi-core machine); returns the validator's report and the staged
/// (uncommitted) files with what each writer learned (size and SHA-256 when computed while
/// writing; the STEP writer's account of its solid).
pub(super) type StagedMeshes = Vec<(AtomicFile, Written)>;

pub(super) fn write_meshes(
    plate: &Plate,
    stage: &Stage,
    formats: &[Format],
    progress: &Progress,
) -> Result<(MeshReport, StagedMeshes), BuildError> {
    let rows = plate.rows() as u64;
    let mut staged = Vec::new();
    for f in formats {
        staged.push((*f, stage.open(f.file_name())?));
    }
    let (report, written) = std::thread::scope(|scope| {
        let writers: Vec<_> = staged
            .iter()
            .map(|(format, file)| {
                let line = match format {
                    // The exact STEP solid is not written row by row.
                    Format::Step | Format::StepSolid if plate.bend().is_none() => {
                        progress.stage(&format!("writing {} (exact B-rep)", format.file_name()))
                    }
                    _ => progress.rows(&format!("writing {}", format.file_name()), rows),
                };
                scope.spawn(move || write_one(plate, *format, file, &line))
            })
            .collect();
        let mut validator = StreamValidator::new();
        let line = progress.rows("validating the mesh", rows);
        let validated = plate
            .emit_with_progress(&mut validator, &mut |r| line.set(r as u64))
            .map(|()| validator.into_report());
        drop(line);
        let written: Vec<Result<Written, BuildError>> = writers
            .into_iter()
            .map(|h| {
                h.join().unwrap_or_else(|_| {
                    Err(MeshError::Protocol("a mesh writer thread panicked".into()).into())
                })
            })
            .collect();
        (validated, written)
    });
    let digests = written.into_iter().collect::<Result<Vec<_>, _>>()?;
    let report =
        report?.ok_or_else(|| MeshError::Protocol("no validation report was produced".into()))?;
    Ok((
        report,
        staged.into_iter().map(|(_, f)| f).zip(digests).collect(),
    ))
}

/// What a writer reports about the file it wrote.
#[derive(Debug, Default)]
pub(super) struct Written {
    /// Size and SHA-256, when computed on the way out.
    pub(super) digest: Option<(u64, String)>,
    /// The STEP writer's account of the solid.
    pub(super) step: Option<crate::io::step::StepInfo>,
}

fn write_one(
    plate: &Plate,
    format: Format,
    file: &AtomicFile,
    line: &progress::Line,
) -> Result<Written, BuildError> {
    let path = file.target();
    let mut tick = |rows: usize| line.set(rows as u64);
    match format {
        Format::Stl => {
            // STL is written front to back, so it is hashed on the way out.
            let w = HashingWriter::new(BufWriter::with_capacity(WRITE_BUFFER, file.file()));
            let mut stl = StlWriter::with_path(w, path.display().to_string());
            plate.emit_with_progress(&mut stl, &mut tick)?;
            let mut w = stl.into_inner();
            w.flush().map_err(io_err(path))?;
            let (_, bytes, sha) = w.finish();
            Ok(Written {
                digest: Some((bytes, sha)),
                step: None,
            })
        }
        Format::Glb => {
            let a = BufWriter::with_capacity(WRITE_BUFFER, file.file());
            let b = BufWriter::with_capacity(WRITE_BUFFER, file.reopen()?);
            let mut glb = GlbWriter::new(a, b, "collimator").with_path(path.display().to_string());
            plate.emit_with_progress(&mut glb, &mut tick)?;
            let (mut a, mut b) = glb.into_inner();
            a.flush().map_err(io_err(path))?;
            b.flush().map_err(io_err(path))?;
            Ok(Written::default())
        }
        Format::ThreeMf => {
            let w = BufWriter::with_capacity(WRITE_BUFFER, file.file());
            let mut tmf = crate::io::threemf::ThreeMfWriter::new(w, "collimator")
                .with_path(path.display().to_string());
            plate.emit_with_progress(&mut tmf, &mut tick)?;
            tmf.into_inner()?.flush().map_err(io_err(path))?;
            Ok(Written::default())
        }
        Format::Step if crate::io::step::has_assembly(plate) => {
            // The instanced assembly (cells in rows or, bent, in columns; the rim).
            let w = BufWriter::with_capacity(WRITE_BUFFER, file.file());
            let shown = path.display().to_string();
            let name = format.file_name();
            let (info, mut w) = crate::io::step::write_instanced(plate, w, name, &shown)?;
            w.flush().map_err(io_err(path))?;
            Ok(Written {
                digest: None,
                step: Some(info),
            })
        }
        Format::Step | Format::StepSolid => {
            // The single solid (also `step` for the bent plates without an exact B-rep).
            let w = BufWriter::with_capacity(WRITE_BUFFER, file.file());
            let shown = path.display().to_string();
            let name = format.file_name();
            // Flat plates and bent square-lattice rectangles are exact B-reps (planes and
            // cylinders); other bent plates are the faceted B-rep of their validated mesh
            // (held in memory).
            let (info, mut w) = if crate::io::step::has_exact_brep(plate) {
                crate::io::step::write_step(plate, w, name, &shown)?
            } else {
                let mut mesh = crate::mesh::IndexedMesh::default();
                plate.emit_with_progress(&mut mesh, &mut tick)?;
                crate::io::step::write_faceted_step(&mesh, w, name, &shown)?
            };
            w.flush().map_err(io_err(path))?;
            Ok(Written {
                digest: None,
                step: Some(info),
            })
        }
        Format::Gds | Format::Gwl | Format::Gate | Format::Nexus | Format::Mcstas => {
            Err(MeshError::Protocol(format!(
                "{} is not a mesh format (written by build::litho or the exports)",
                format.describe()
            ))
            .into())
        }
    }
}
