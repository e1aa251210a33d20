//! `soller build`: from a design to validated files on disk.
//!
//! # Pipeline
//!
//! 1. Resolve the plate ([`Plate::new`]): placement and rim triangulation, exact counts.
//! 2. Stream the mesh once per requested format and once into the bounded-memory
//!    [`StreamValidator`], the passes running in parallel threads (the plate is shared
//!    read-only; generating it again costs far less than encoding or writing it).
//! 3. Check the validator's report against the design (genus = holes, volume = analytic to
//!    1e-9 relative). Only then are the temporary files renamed into place: a failed or
//!    interrupted build leaves the previous outputs untouched.
//! 4. Write `design.json` and `summary.json` (sizes and SHA-256 of every file), also atomically.
//!
//! Nothing written depends on time or on the machine, so the same design gives byte-identical
//! files.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::{Value, json};

use crate::Error;
use crate::design::{Design, Outline};
use crate::geometry::{PartCounts, Plate, PlateSpec};
use crate::mesh::glb::GlbWriter;
use crate::mesh::stl::StlWriter;
use crate::mesh::validate::{Expect, MeshReport, StreamValidator};
use crate::mesh::{Aabb, MeshError};
use crate::output::{self, AtomicFile, HashingWriter};

/// Relative tolerance of the build-time volume check.
pub const VOLUME_REL_TOL: f64 = 1e-9;

/// Image grid of the LC light-transport matrix written by `soller build` (`soller lc` takes
/// `--pixels`); the paper's reconstructions are 64 × 64.
pub const LC_PIXELS: usize = 64;

/// Size of the write buffer of mesh files.
const WRITE_BUFFER: usize = 1 << 20;

/// A mesh output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Format {
    /// Binary STL, millimetres, z up.
    Stl,
    /// glTF 2.0 binary, metres, +Y up.
    Glb,
    /// 3MF Core, millimetres, z up (one object).
    ThreeMf,
    /// STEP AP214, millimetres, z up: exact B-rep when flat, faceted B-rep when bent.
    Step,
    /// GDSII mask layout, µm / nm (no mesh; see [`crate::io::gds`]).
    Gds,
    /// Nanoscribe GWL two-photon job folder `gwl/`, µm (no mesh; see [`crate::io::gwl`]).
    Gwl,
}

impl Format {
    /// File name inside the output folder.
    pub fn file_name(self) -> &'static str {
        match self {
            Format::Stl => "collimator.stl",
            Format::Glb => "collimator.glb",
            Format::ThreeMf => "collimator.3mf",
            Format::Step => "collimator.step",
            Format::Gds => "collimator.gds",
            Format::Gwl => "gwl/job.gwl",
        }
    }

    /// Human-readable format name for the summary.
    pub fn describe(self) -> &'static str {
        match self {
            Format::Stl => "binary STL",
            Format::Glb => "glTF 2.0 binary (GLB)",
            Format::ThreeMf => "3MF Core",
            Format::Step => "STEP AP214 (ISO 10303-21)",
            Format::Gds => "GDSII stream",
            Format::Gwl => "Nanoscribe GWL",
        }
    }

    /// Length unit and axes of the file.
    pub fn unit(self) -> &'static str {
        match self {
            Format::Stl | Format::ThreeMf | Format::Step => "mm, Z up",
            Format::Glb => "m, +Y up",
            Format::Gds => "user unit 1 µm, database unit 1 nm",
            Format::Gwl => "µm",
        }
    }

    /// True for the mesh formats (streamed from the validated mesh); false for GDSII and GWL,
    /// which instance the lattice and need no mesh.
    pub fn is_mesh(self) -> bool {
        !matches!(self, Format::Gds | Format::Gwl)
    }

    /// Parses a comma-separated list such as `stl,glb`.
    pub fn parse_list(s: &str) -> Result<Vec<Format>, crate::design::DesignError> {
        let mut v = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let f = match part.to_ascii_lowercase().as_str() {
                "stl" => Format::Stl,
                "glb" | "gltf" => Format::Glb,
                "3mf" => Format::ThreeMf,
                "step" | "stp" => Format::Step,
                "gds" | "gdsii" | "gds2" => Format::Gds,
                "gwl" => Format::Gwl,
                _ => {
                    return Err(crate::design::DesignError::OutOfRange {
                        field: "--format".into(),
                        value: part.into(),
                        limit: "must be a comma-separated list of: stl, glb, 3mf, step, gds, gwl"
                            .into(),
                    });
                }
            };
            if !v.contains(&f) {
                v.push(f);
            }
        }
        if v.is_empty() {
            return Err(crate::design::DesignError::OutOfRange {
                field: "--format".into(),
                value: s.into(),
                limit: "must name at least one of: stl, glb, 3mf, step, gds, gwl".into(),
            });
        }
        v.sort();
        Ok(v)
    }
}

/// What to build and where.
#[derive(Debug, Clone)]
pub struct BuildOptions {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Mesh formats to write.
    pub formats: Vec<Format>,
    /// Show a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
    /// Also write the design report (`report.html`, `report.md`, figures).
    pub report: bool,
    /// A user template folder or file for the report.
    pub template: Option<PathBuf>,
}

/// One written file, as listed in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FileEntry {
    /// Path relative to the output folder (the summary does not depend on where it is).
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256, lower-case hex.
    pub sha256: String,
    /// File format.
    pub format: &'static str,
    /// Unit of lengths in the file.
    pub unit: &'static str,
}

/// The result of a build.
#[derive(Debug, Clone)]
pub struct BuildOutcome {
    /// Holes placed (= genus).
    pub holes: u64,
    /// The streaming validator's report (`None` when only GDSII/GWL were asked for: no mesh
    /// is built then).
    pub report: Option<MeshReport>,
    /// The summary as written to `summary.json`.
    pub summary: Value,
    /// The output folder.
    pub out_dir: PathBuf,
}

/// The flat plate of a design.
pub fn plate_spec(design: &Design) -> Result<PlateSpec, Error> {
    let c = &design.collimator;
    Ok(PlateSpec {
        lattice: c.lattice,
        pitch: c.pitch,
        wall: c.wall,
        height: c.height,
        outline: c.outline,
        border: c.border,
        chord_tolerance: design.mesh.chord_tolerance,
        bend_radius: c.bend_radius,
        bend_tolerance: design.mesh.bend_tolerance,
    })
}

/// Builds every output of `design` into `opts.out_dir`.
pub fn build(design: &Design, opts: &BuildOptions) -> Result<BuildOutcome, Error> {
    let optics = crate::optics::report_for_design(design)?;
    let plate = Plate::new(plate_spec(design)?)?;
    let mesh_formats: Vec<Format> = opts
        .formats
        .iter()
        .copied()
        .filter(|f| f.is_mesh())
        .collect();
    let litho = crate::build_litho::plan(
        design,
        &plate,
        opts.formats.contains(&Format::Gds),
        opts.formats.contains(&Format::Gwl),
    )?;
    output::create_dir(&opts.out_dir)?;

    let (report, written) = if mesh_formats.is_empty() {
        (None, Vec::new())
    } else {
        let bar = progress_bar(opts.progress, plate.rows() as u64);
        let (report, staged, written) = write_meshes(&plate, &opts.out_dir, &mesh_formats, &bar)?;
        bar.finish_and_clear();

        let expect = Expect {
            genus: Some(plate.holes() as i64),
            volume_mm3: Some(plate.analytic_volume()),
            volume_rel_tol: VOLUME_REL_TOL + plate.volume_error_bound() / plate.analytic_volume(),
        };
        report.verify(&expect)?;
        for f in staged {
            f.commit()?;
        }
        (Some(report), written)
    };
    let litho_written = crate::build_litho::write(&litho, design, &plate, &opts.out_dir)?;

    let design_path = opts.out_dir.join("design.json");
    output::write_atomic(&design_path, &pretty(&design.resolved_json()))?;

    let mut files = Vec::new();
    let mut step_info = None;
    for (f, written) in mesh_formats.iter().zip(written) {
        let path = opts.out_dir.join(f.file_name());
        if written.step.is_some() {
            step_info = written.step;
        }
        let (bytes, sha256) = match written.digest {
            Some(d) => d,
            None => output::file_digest(&path)?,
        };
        files.push(FileEntry {
            path: f.file_name().to_string(),
            bytes,
            sha256,
            format: f.describe(),
            unit: f.unit(),
        });
    }
    files.extend(litho_written.files);
    files.push(entry(
        &design_path,
        "soller design (JSON)",
        "quantities carry units",
    )?);

    let warnings = warnings(&plate);
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mut summary = summary_json(
        design,
        &plate,
        report.as_ref(),
        &files,
        serde_json::to_value(&optics),
    );
    summary["litho"] = litho_written.litho;
    summary["two_photon"] = litho_written.two_photon;
    summary["warnings"] = json!(warnings);
    if let Some(info) = step_info {
        summary["step"] = serde_json::to_value(info).unwrap_or(Value::Null);
    }
    summary["fabrication"] = serde_json::to_value(crate::fab::check(design)).unwrap_or(Value::Null);
    if design.lc.is_some() {
        summary["lc"] = crate::lc::write_lc_outputs(design, &opts.out_dir, LC_PIXELS)?;
    }
    let summary_path = opts.out_dir.join("summary.json");
    output::write_atomic(&summary_path, &pretty(&summary))?;
    if opts.report {
        // The report reads the summary (mesh statistics, checksums); the summary then lists
        // the report's files too.
        let written = crate::report::write_report(
            design,
            Some(&summary),
            &opts.out_dir,
            opts.template.as_deref(),
        )?;
        let mut listed = summary["files"].as_array().cloned().unwrap_or_default();
        for p in written {
            let (bytes, sha256) = output::file_digest(&p)?;
            let rel = p.strip_prefix(&opts.out_dir).unwrap_or(&p);
            listed.push(json!({
                "path": rel.display().to_string(),
                "bytes": bytes,
                "sha256": sha256,
                "format": report_format(&p),
                "unit": "as labelled in the report",
            }));
        }
        summary["files"] = Value::Array(listed);
        output::write_atomic(&summary_path, &pretty(&summary))?;
    }
    Ok(BuildOutcome {
        holes: plate.holes(),
        report,
        summary,
        out_dir: opts.out_dir.clone(),
    })
}

fn pretty(v: &Value) -> Vec<u8> {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s.into_bytes()
}

fn entry(path: &Path, format: &'static str, unit: &'static str) -> Result<FileEntry, Error> {
    let (bytes, sha256) = output::file_digest(path)?;
    Ok(FileEntry {
        path: path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        bytes,
        sha256,
        format,
        unit,
    })
}

fn progress_bar(enabled: bool, rows: u64) -> indicatif::ProgressBar {
    if !enabled {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(rows),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} meshing {bar:40} {pos}/{len} rows, {elapsed_precise} (eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar
}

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
fn write_meshes(
    plate: &Plate,
    dir: &Path,
    formats: &[Format],
    bar: &indicatif::ProgressBar,
) -> Result<(MeshReport, Vec<AtomicFile>, Vec<Written>), Error> {
    let mut staged = Vec::new();
    for f in formats {
        staged.push((*f, AtomicFile::create(&dir.join(f.file_name()))?));
    }
    let (report, written) = std::thread::scope(|scope| {
        let writers: Vec<_> = staged
            .iter()
            .enumerate()
            .map(|(n, (format, file))| {
                // The first writer drives the progress bar.
                scope.spawn(move || write_one(plate, *format, file, n == 0, bar))
            })
            .collect();
        let mut validator = StreamValidator::new();
        let validated = plate.emit(&mut validator).map(|()| validator.into_report());
        let written: Vec<Result<Written, Error>> = writers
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
        staged.into_iter().map(|(_, f)| f).collect(),
        digests,
    ))
}

/// What a writer reports about the file it wrote.
#[derive(Debug, Default)]
struct Written {
    /// Size and SHA-256, when computed on the way out.
    digest: Option<(u64, String)>,
    /// The STEP writer's account of the solid.
    step: Option<crate::cad::step::StepInfo>,
}

fn write_one(
    plate: &Plate,
    format: Format,
    file: &AtomicFile,
    show_progress: bool,
    bar: &indicatif::ProgressBar,
) -> Result<Written, Error> {
    let path = file.target();
    let mut tick = |rows: usize| {
        if show_progress {
            bar.set_position(rows as u64);
        }
    };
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
            let mut tmf = crate::cad::threemf::ThreeMfWriter::new(w, "collimator")
                .with_path(path.display().to_string());
            plate.emit_with_progress(&mut tmf, &mut tick)?;
            tmf.into_inner()?.flush().map_err(io_err(path))?;
            Ok(Written::default())
        }
        Format::Step => {
            let w = BufWriter::with_capacity(WRITE_BUFFER, file.file());
            let shown = path.display().to_string();
            // Flat plates are exact prisms; a bent plate is written as the faceted B-rep of
            // its validated mesh (held in memory).
            let (info, mut w) = if plate.bend().is_none() {
                crate::cad::step::write_step_into(plate, w, "collimator.step", &shown)?
            } else {
                let mut mesh = crate::mesh::IndexedMesh::default();
                plate.emit_with_progress(&mut mesh, &mut tick)?;
                crate::cad::step::write_faceted_step_into(&mesh, w, "collimator.step", &shown)?
            };
            w.flush().map_err(io_err(path))?;
            Ok(Written {
                digest: None,
                step: Some(info),
            })
        }
        Format::Gds | Format::Gwl => Err(MeshError::Protocol(format!(
            "{} is not a mesh format (written by build_litho)",
            format.describe()
        ))
        .into()),
    }
}

fn report_format(p: &Path) -> &'static str {
    match p.extension().and_then(|e| e.to_str()) {
        Some("html") => "design report (HTML, self-contained)",
        Some("md") => "design report (Markdown)",
        Some("svg") => "figure (SVG)",
        _ => "report file",
    }
}

/// Things the user should know that do not stop the build.
fn warnings(plate: &Plate) -> Vec<String> {
    let mut w = Vec::new();
    if let Some(b) = plate.bend() {
        let deg = b.angle(header_width(plate)).abs().to_degrees();
        if deg > 180.0 {
            w.push(format!(
                "collimator.bend_radius = {} mm folds the plate by {deg:.1}°, more than 180°: \
                 the part wraps past a half cylinder and a printer cannot support it \
                 without internal supports",
                b.radius
            ));
        }
    }
    w
}

/// Width of the flat plate along x (the bend direction), mm.
fn header_width(plate: &Plate) -> f64 {
    let v = plate.outline.vertices();
    let lo = v.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let hi = v.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

fn bbox_json(b: &Aabb) -> Value {
    json!([b.min, b.max])
}

fn summary_json(
    design: &Design,
    plate: &Plate,
    report: Option<&MeshReport>,
    files: &[FileEntry],
    optics: Result<Value, serde_json::Error>,
) -> Value {
    let header = plate.header();
    let parts: PartCounts = plate.part_counts();
    let spec = plate.spec();
    let outline = match spec.outline {
        Outline::Rectangle { width, depth } => json!({
            "shape": "rectangle", "width_mm": width, "depth_mm": depth,
            "polygon_vertices": plate.outline.vertices().len(),
        }),
        Outline::Circle { diameter } => json!({
            "shape": "circle", "diameter_mm": diameter,
            "polygon_vertices": plate.outline.vertices().len(),
            "chord_tolerance_mm": plate.chord_tolerance,
            "chord_tolerance_requested_mm": spec.chord_tolerance,
        }),
    };
    let layout = &plate.layout;
    let bend = plate.bend().map(|b| {
        let width = header_width(plate);
        json!({
            "radius_mm": b.radius,
            "curvature_per_mm": 1.0 / b.radius,
            "angle_deg": b.angle(width).to_degrees(),
            "axis": "parallel to y, through (0, y, -r); LC side on radius r, scene side on r + H",
            "cuts": b.cuts.len(),
            "cut_spacing_mm": b.spacing,
            "tolerance_mm": spec.bend_tolerance,
            "max_sagitta_mm": b.sagitta,
            "flat_volume_mm3": plate.flat_volume(),
            "volume_error_bound_mm3": plate.volume_error_bound(),
            "note": "analytic volume = V_flat·(1 + H/(2r)); the mesh's facets are chords, so its volume may differ by at most volume_error_bound_mm3",
        })
    });
    json!({
        "name": design.name,
        "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
        "units": {"length": "mm", "volume": "mm3", "area": "mm2", "angle": "deg"},
        "holes": plate.holes(),
        "triangles": header.triangles,
        "vertices": header.vertices,
        "genus": report.map(|r| r.genus),
        "euler_characteristic": report.map(|r| r.euler_characteristic),
        "volume_mm3": report.map(|r| r.volume_mm3),
        "analytic_volume_mm3": plate.analytic_volume(),
        "volume_rel_error": report.map(|r| (r.volume_mm3 - plate.analytic_volume()).abs() / plate.analytic_volume()),
        "bbox_mm": bbox_json(&header.bbox),
        "bend": bend,
        "outline": outline,
        "outline_area_mm2": plate.outline.area(),
        "hole_area_mm2": layout.lattice.hole_area(),
        "layout": {
            "explanation": layout.explain(spec.border),
            "rows": layout.rows.len(),
            "origin_mm": layout.lattice.origin,
            "candidates": layout.candidates.iter().map(|(o, n)| json!({"origin_mm": o, "holes": n})).collect::<Vec<_>>(),
            "interior_cells": parts.interior_cells,
            "rim_holes": parts.rim_holes,
            "rim_triangles_per_face": parts.rim_triangles,
        },
        "validation": report,
        "files": files,
        "optics": optics.unwrap_or(Value::Null),
    })
}
