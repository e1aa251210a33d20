//! Preflight: what a build will write, known before a byte is written.
//!
//! # Design
//!
//! The plate's exact hole, triangle and vertex counts come from [`Plate::header`] (the same
//! numbers the sinks receive first), so the mesh formats' sizes follow without meshing:
//!
//! * binary STL: exactly 84 + 50·T bytes;
//! * GLB: exactly what [`GlbWriter`] lays out for that header (its preamble plus 12·V + 12·T);
//! * 3MF: an upper bound, the uncompressed XML (every vertex and triangle at its longest
//!   number text) plus the container; deflate only shrinks it;
//! * STEP and the LC, report and JSON files: estimates from per-hole, per-triangle and
//!   per-measurement byte rates measured on the shipped examples, marked `exact: false`.
//!
//! Counts that a format cannot hold (more than 2³² − 1 triangles in STL, vertex ids past u32
//! in glTF) are marked in the plan and refused by [`check_formats`], as input errors, before
//! anything is written. [`check_limit`]
//! refuses a build whose total exceeds the output limit: 20 GB or the free space of the
//! target file system, whichever is smaller, unless `--allow-large` is given.

use std::path::Path;

use serde::Serialize;

use crate::design::Design;
use crate::geometry::{Placement, Plate};
use crate::io::glb::GlbWriter;
use crate::mesh::{MeshError, MeshSink};
use crate::model::InputError;
use crate::units::format_bytes;

use super::{EvaluateError, Format};

/// The default output limit, bytes (20 GB).
pub const DEFAULT_LIMIT_BYTES: u64 = 20_000_000_000;

/// One file a build will write.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedFile {
    /// Path relative to the output folder.
    pub path: String,
    /// Size in bytes: exact when `exact`, otherwise an estimate (an upper bound for 3MF).
    pub bytes: u64,
    /// Whether `bytes` is exact.
    pub exact: bool,
    /// Why the format cannot hold this mesh, when it cannot (the build is then refused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refused: Option<String>,
}

/// What a build will write, as `--dry-run --json` prints it (summary.json's keys, without
/// digests).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// Design name.
    pub name: String,
    /// Holes placed.
    pub holes: u64,
    /// Triangles of the mesh (`null` when no mesh format is asked: no mesh is built).
    pub triangles: Option<u64>,
    /// Vertices of the mesh (`null` when no mesh is built).
    pub vertices: Option<u64>,
    /// Every file, in the order written.
    pub files: Vec<PlannedFile>,
    /// Sum of the files' sizes, bytes.
    pub total_bytes: u64,
}

/// Bytes of a binary STL of `triangles` triangles; refuses counts past STL's u32.
pub fn stl_bytes(triangles: u64) -> Result<u64, MeshError> {
    if triangles > u64::from(u32::MAX) {
        return Err(MeshError::FormatLimit {
            format: "binary STL",
            what: "triangle count (u32)",
            value: triangles,
            limit: u64::from(u32::MAX),
        });
    }
    Ok(84 + 50 * triangles)
}

/// The longest text of one coordinate in 3MF (`-123456.78901234567`, shortest round-trip f64
/// of a magnitude below 10⁶ mm).
const MAX_COORD_TEXT: u64 = 25;

fn threemf_bound(vertices: u64, triangles: u64) -> u64 {
    // <vertex x="…" y="…" z="…"/>\n and <triangle v1="…" v2="…" v3="…"/>\n, with ids of at
    // most 10 digits, plus the package (content types, rels, headers): 4 kB.
    let vertex = 27 + 3 * MAX_COORD_TEXT;
    let triangle = 34 + 3 * 10;
    4096 + vertices * vertex + triangles * triangle
}

/// Estimated bytes of the STEP file: per hole for the exact flat B-rep, per triangle for the
/// faceted one (measured on the shipped examples, rounded up; a bent exact B-rep of 10⁴ holes
/// is 5.2 kB per hole).
fn step_estimate(plate: &Plate, triangles: u64) -> u64 {
    if crate::io::step::has_exact_brep(plate) {
        10_000 + 8_000 * plate.holes()
    } else {
        10_000 + 1_600 * triangles
    }
}

/// What `design` will write with `formats` (and the report when `report`): `placement` is the
/// placed lattice, `plate` the mesh (needed, and given, only when a mesh format is asked).
pub fn plan(
    design: &Design,
    placement: &Placement,
    plate: Option<&Plate>,
    formats: &[Format],
    report: bool,
) -> Result<Plan, EvaluateError> {
    let mut files = Vec::new();
    for f in formats {
        // GDSII and GWL instance the lattice; their size does not grow with the holes the
        // way a mesh does (measured: a few hundred kB for 25 M holes; GWL blocks shared).
        let lithography = match f {
            Format::Gds => Some(1_000_000),
            Format::Gwl => Some(50_000_000),
            _ => None,
        };
        let (Some(plate), None) = (plate, lithography) else {
            files.push(PlannedFile {
                path: f.file_name().to_string(),
                bytes: lithography.unwrap_or(0),
                exact: false,
                refused: (lithography.is_none()).then(|| {
                    "no mesh was planned for this mesh format (a bug in soller)".to_string()
                }),
            });
            continue;
        };
        let h = plate.header();
        let mut refused = None;
        // A format that cannot hold the mesh is recorded, not raised: the plan still shows
        // the size, and `check_formats` refuses the build.
        let mut limited = |r: Result<u64, MeshError>, fallback: u64| {
            r.unwrap_or_else(|e| {
                refused = Some(e.to_string());
                fallback
            })
        };
        let (bytes, exact) = match f {
            Format::Stl => (limited(stl_bytes(h.triangles), 84 + 50 * h.triangles), true),
            Format::Glb => {
                let cursor = || std::io::Cursor::new(Vec::new());
                let mut w = GlbWriter::new(cursor(), cursor(), "collimator");
                let size = w.begin(&h).and_then(|()| {
                    w.planned_size().ok_or_else(|| {
                        MeshError::Protocol("GlbWriter: no layout after begin".into())
                    })
                });
                (limited(size, 1000 + 12 * (h.vertices + h.triangles)), true)
            }
            Format::ThreeMf => (threemf_bound(h.vertices, h.triangles), false),
            Format::Step | Format::Gds | Format::Gwl => (step_estimate(plate, h.triangles), false),
        };
        files.push(PlannedFile {
            path: f.file_name().to_string(),
            bytes,
            exact,
            refused,
        });
    }
    let estimate = |path: &str, bytes: u64| PlannedFile {
        path: path.to_string(),
        bytes,
        exact: false,
        refused: None,
    };
    files.push(estimate("design.json", 2_000));
    if let Some(lc) = &design.lc {
        // Byte rates per measurement of the default film at 64 × 64 pixels.
        let m = lc.measurements() as u64;
        for (name, per_measurement, fixed) in [
            ("lc_cut.svg", 0, 20_000),
            ("lc_cut.dxf", 0, 80_000),
            ("lc.stl", 0, 250_000),
            ("lc.glb", 0, 100_000),
            ("fibres.csv", 200, 1_000),
            ("fibres.json", 700, 1_000),
            ("transport.mtx", 6_000, 1_000),
            ("transport.json", 30, 1_000),
            ("radon_sampling.svg", 70, 5_000),
        ] {
            files.push(estimate(name, fixed + per_measurement * m));
        }
        let glb = files
            .iter()
            .find(|f| f.path == "collimator.glb")
            .map_or(0, |f| f.bytes);
        files.push(estimate("assembly.glb", glb + 100_000));
    }
    if report {
        files.push(estimate("report.html", 1_500_000));
        files.push(estimate("report.md", 20_000));
        files.push(estimate("figures/*.svg", 400_000));
    }
    files.push(estimate("summary.json", 40_000));
    let total_bytes = files.iter().map(|f| f.bytes).sum();
    Ok(Plan {
        name: design.name.clone(),
        holes: placement.layout.holes,
        triangles: plate.map(|p| p.header().triangles),
        vertices: plate.map(|p| p.header().vertices),
        files,
        total_bytes,
    })
}

/// The output limit for `dir`: [`DEFAULT_LIMIT_BYTES`] or the free space of its file system
/// (of the nearest existing ancestor), whichever is smaller.
pub fn output_limit(dir: &Path) -> u64 {
    let mut probe = Some(dir);
    while let Some(p) = probe {
        if p.exists() {
            return match fs4::available_space(p) {
                Ok(free) => free.min(DEFAULT_LIMIT_BYTES),
                Err(_) => DEFAULT_LIMIT_BYTES,
            };
        }
        probe = p.parent();
    }
    DEFAULT_LIMIT_BYTES
}

/// A count for a message: the number, or "no" when nothing is built.
fn count(n: Option<u64>) -> String {
    n.map_or_else(|| "no".to_string(), |n| n.to_string())
}

/// Refuses a plan with a file its format cannot hold (more triangles than binary STL counts,
/// vertex ids past glTF's u32), naming the file and the limit.
pub fn check_formats(plan: &Plan) -> Result<(), InputError> {
    match plan.files.iter().find(|f| f.refused.is_some()) {
        Some(f) => Err(InputError::new(
            "--format",
            f.path.clone(),
            format!(
                "{} ({} holes, {} triangles, {} vertices); choose other formats with --format",
                f.refused.clone().unwrap_or_default(),
                plan.holes,
                count(plan.triangles),
                count(plan.vertices)
            ),
        )),
        None => Ok(()),
    }
}

/// Refuses a plan whose total exceeds `limit` bytes, naming the sizes and the flag.
pub fn check_limit(plan: &Plan, limit: u64) -> Result<(), InputError> {
    if plan.total_bytes <= limit {
        return Ok(());
    }
    let largest = plan
        .files
        .iter()
        .max_by_key(|f| f.bytes)
        .map_or_else(String::new, |f| {
            format!("; the largest is {} ({})", f.path, format_bytes(f.bytes))
        });
    Err(InputError::new(
        "output size",
        format_bytes(plan.total_bytes),
        format!(
            "exceeds the output limit of {} (the smallest of 20 GB, the free space of the target file system and --max-output): {} holes, {} triangles{largest}. Check the dimensions (a pitch in um where mm was meant?), or pass --allow-large to write it anyway",
            format_bytes(limit),
            plan.holes,
            count(plan.triangles)
        ),
    ))
}
