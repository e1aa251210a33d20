//! Preflight: what a build will write, known before a byte is written.
//!
//! # Design
//!
//! The plate's exact hole, triangle and vertex counts come from [`Plate::header`] (the same
//! numbers the sinks receive first), so the mesh formats' sizes follow without meshing. Every
//! size is computed from what drives it, so that `--max-output` refuses on real numbers
//! (issue 19: the 3MF bound was 12× the file, the report 7×):
//!
//! * binary STL: exactly 84 + 50·T bytes;
//! * GLB: exactly what [`GlbWriter`] lays out for that header (its preamble plus 12·V + 12·T);
//! * 3MF (a zip of XML): the empty package, plus the rim block encoded whole, plus the other
//!   vertices and triangles at the deflated bytes per element of a sample of whole rows from
//!   the middle of the plate ([`Plate::emit_sample`]), encoded with the writer's own line
//!   format and deflate level ([`SampleText`], [`threemf::deflated_len`]);
//! * STEP: written into a byte counter up to 4000 holes (exact); larger plates from a sample
//!   plate of the same spec in a smaller outline, scaled per hole (faceted: per triangle) with
//!   the longer entity ids of the large file;
//! * GDSII and GWL: their plans streamed into a byte counter (exact; the GDSII file is
//!   O(rows) records, the GWL job costs what writing it costs), every GWL file listed;
//! * `design.json`: the resolved design serialised (exact); the LC drawings, film mesh,
//!   fibre tables and sampling plot rendered in memory (exact), the transport matrix and its
//!   header per measurement;
//! * `summary.json`: its optics, fabrication and verdict sections serialised, one entry per
//!   listed file and the fixed sections; the report's figures, HTML and Markdown from their
//!   measured sizes (the figures barely depend on the design; the HTML inlines them and the LC
//!   drawings). These are marked `exact: false`.
//!
//! Counts that a format cannot hold (more than 2³² − 1 triangles in STL, vertex ids past u32
//! in glTF) are marked in the plan and refused by [`check_formats`], as input errors, before
//! anything is written. [`check_limit`]
//! refuses a build whose total exceeds the output limit: 20 GB or the free space of the
//! target file system, whichever is smaller, unless `--allow-large` is given.

use std::path::Path;

use serde::Serialize;

use crate::design::Design;
use crate::geometry::{Placement, Plate, PlateSpec};
use crate::io::glb::GlbWriter;
use crate::io::threemf::{self, SampleText};
use crate::mesh::{MeshError, MeshHeader, MeshSink};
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
    /// Size in bytes: exact when `exact`, otherwise an estimate (within ±25 % on the shipped
    /// examples, `tests/dry_run_sizes.rs`).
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

impl Plan {
    /// Inserts `files` before the file at `before` (at the end when it is not planned) and
    /// sums the total again.
    pub fn insert_before(&mut self, before: &str, files: Vec<PlannedFile>) {
        let at = self
            .files
            .iter()
            .position(|f| f.path == before)
            .unwrap_or(self.files.len());
        self.files.splice(at..at, files);
        self.total_bytes = self.files.iter().map(|f| f.bytes).sum();
    }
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

/// Triangles of whole rows the 3MF estimate encodes (about 1 MB of model text, a few
/// milliseconds to deflate).
const THREEMF_SAMPLE_TRIANGLES: u64 = 30_000;

/// Estimated bytes of the 3MF file: the package of an empty mesh, plus the rim block encoded
/// whole, plus the other vertices and triangles at the deflated bytes per vertex and per
/// triangle of a sample of whole rows from the middle of the plate, encoded with the writer's
/// own line format and deflate level (ids and coordinates are the real ones, so their digits
/// are too).
fn threemf_estimate(plate: &Plate, h: &MeshHeader) -> Result<u64, MeshError> {
    let (mut rim, mut rows) = (SampleText::default(), SampleText::default());
    plate.emit_sample(&mut rim, &mut rows, THREEMF_SAMPLE_TRIANGLES)?;
    let (rim_v, rim_t) = (
        threemf::deflated_len(&rim.vertices)?,
        threemf::deflated_len(&rim.triangles)?,
    );
    let rate = |bytes: u64, n: u64, fallback: f64| {
        if n == 0 {
            fallback
        } else {
            bytes as f64 / n as f64
        }
    };
    let rim_rate_v = rate(rim_v, rim.vertex_count, 0.0);
    let rim_rate_t = rate(rim_t, rim.triangle_count, 0.0);
    let rv = rate(
        threemf::deflated_len(&rows.vertices)?,
        rows.vertex_count,
        rim_rate_v,
    );
    let rt = rate(
        threemf::deflated_len(&rows.triangles)?,
        rows.triangle_count,
        rim_rate_t,
    );
    let rest_v = h.vertices.saturating_sub(rim.vertex_count) as f64;
    let rest_t = h.triangles.saturating_sub(rim.triangle_count) as f64;
    let rest = (rv * rest_v + rt * rest_t).round();
    Ok(threemf::package_len("collimator")? + rim_v + rim_t + rest as u64)
}

/// Exact bytes of the GLB [`GlbWriter`] lays out for a mesh of header `h` named `name`.
fn glb_bytes(h: &MeshHeader, name: &str) -> Result<u64, MeshError> {
    let cursor = || std::io::Cursor::new(Vec::new());
    let mut w = GlbWriter::new(cursor(), cursor(), name);
    w.begin(h)?;
    w.planned_size()
        .ok_or_else(|| MeshError::Protocol("GlbWriter: no layout after begin".into()))
}

/// Holes up to which the STEP file is written into a byte counter (exact; a few tens of
/// milliseconds); larger plates are estimated from a sample plate of about this many holes.
const STEP_EXACT_HOLES: u64 = 4_000;

/// Bytes of the STEP file the build writes for `plate` (exact B-rep or faceted), written
/// into a byte counter; `None` when the writer refuses it.
fn step_written(plate: &Plate) -> Option<StepCount> {
    let mut n = StepCount::default();
    if crate::io::step::has_exact_brep(plate) {
        crate::io::step::write_step(plate, &mut n, "collimator.step", "<plan>").ok()?;
    } else {
        let mut mesh = crate::mesh::IndexedMesh::default();
        plate.emit(&mut mesh).ok()?;
        crate::io::step::write_faceted_step(&mesh, &mut n, "collimator.step", "<plan>").ok()?;
    }
    Some(n)
}

/// Placements (cells in the distinct rows, rows, the rim) up to which the instanced STEP
/// assembly is written into a byte counter (exact; its rim costs O(perimeter), so this is
/// well under a second).
const ASSEMBLY_EXACT_PLACEMENTS: u64 = 200_000;

/// Bytes of the instanced STEP assembly (`--format step`, [`crate::io::step::has_assembly`]): written into a
/// byte counter up to [`ASSEMBLY_EXACT_PLACEMENTS`] placements; beyond, the placements
/// times the bytes of one (seven entities, about 480 bytes with ids of nine digits) plus the
/// rim at the bytes per rim cell of the single solid's estimate.
fn assembly_estimate(plate: &Plate) -> (u64, bool) {
    let placement = plate.placement();
    let inst = placement.layout.instancing();
    // Bent, every cell is placed in its column (one column per x), and the columns unmoved.
    let placements: u64 = if plate.bend().is_some() {
        inst.cells() + inst.kinds.iter().map(|k| k.cells).max().unwrap_or(0) + 1
    } else {
        inst.kinds.iter().map(|k| k.cells).sum::<u64>() + inst.rows.len() as u64 + 1
    };
    if placements <= ASSEMBLY_EXACT_PLACEMENTS {
        let mut n = StepCount::default();
        let written = crate::io::step::write_instanced(plate, &mut n, "collimator.step", "<plan>");
        if written.is_ok() {
            return (n.bytes, true);
        }
    }
    let rim_cells = plate.holes().saturating_sub(inst.cells()) + 4 * inst.rows.len() as u64;
    (20_000 + 480 * placements + 4_600 * rim_cells, false)
}

/// Mean decimal digits of the ids 1..=n.
fn mean_digits(n: f64) -> f64 {
    if n < 1.0 {
        return 1.0;
    }
    let (mut total, mut lo, mut d) = (0.0, 1.0f64, 1.0);
    while lo <= n {
        let hi = (lo * 10.0 - 1.0).min(n);
        total += (hi - lo + 1.0) * d;
        lo *= 10.0;
        d += 1.0;
    }
    total / n
}

/// Estimated (or, for small plates, exact) bytes of the STEP file. A large plate is estimated
/// from a sample plate (the same spec in a smaller outline, about [`STEP_EXACT_HOLES`] holes)
/// written with the real writer: its bytes per hole (faceted: per triangle), plus the longer
/// entity ids of the large file (the mean digits of `#id` over the sample's and the scaled
/// entity counts, times the ids written).
fn step_estimate(plate: &Plate) -> (u64, bool) {
    if plate.holes() <= STEP_EXACT_HOLES
        && let Some(n) = step_written(plate)
    {
        return (n.bytes, true);
    }
    let fallback = (10_000 + 4_600 * plate.holes(), false);
    let spec = *plate.spec();
    let lat = plate.layout.lattice;
    let cell = lat.pitch * lat.pitch;
    let side = (STEP_EXACT_HOLES as f64 * cell).sqrt() + 2.0 * spec.border + lat.pitch;
    let outline = match spec.outline {
        crate::model::Outline::Rectangle { width, depth } => {
            let k = (side * side / (width * depth)).sqrt().min(1.0);
            crate::model::Outline::Rectangle {
                width: width * k,
                depth: depth * k,
            }
        }
        crate::model::Outline::Circle { diameter } => crate::model::Outline::Circle {
            diameter: diameter.min(side * 2.0 / std::f64::consts::PI.sqrt()),
        },
    };
    let Ok(sample) = Plate::new(PlateSpec { outline, ..spec }) else {
        return fallback;
    };
    let Some(n) = step_written(&sample) else {
        return fallback;
    };
    let faceted = !crate::io::step::has_exact_brep(plate);
    let (big, small) = if faceted {
        (plate.header().triangles, sample.header().triangles)
    } else {
        (plate.holes(), sample.holes())
    };
    if small == 0 {
        return fallback;
    }
    let k = big as f64 / small as f64;
    let extra = mean_digits(n.entities as f64 * k) - mean_digits(n.entities as f64);
    let bytes = n.bytes as f64 * k + n.ids as f64 * k * extra;
    (bytes.round() as u64, false)
}

/// A byte counter for STEP text that also counts entity definitions (lines starting with
/// `#`) and the ids written (every `#`).
#[derive(Debug, Default)]
struct StepCount {
    bytes: u64,
    ids: u64,
    entities: u64,
    line_start: bool,
}

impl std::io::Write for StepCount {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.bytes += buf.len() as u64;
        for &b in buf {
            if b == b'#' {
                self.ids += 1;
                if self.line_start {
                    self.entities += 1;
                }
            }
            self.line_start = b == b'\n';
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A writer that only counts the bytes it is given.
#[derive(Debug, Default)]
struct Count(u64);

impl std::io::Write for Count {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0 += buf.len() as u64;
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The lithography files with their exact sizes: the GDSII and GWL plans streamed into a
/// byte counter (the GDSII file is O(rows) records; a GWL job costs what writing it costs).
/// `None` when a plan is refused: the evaluation then refuses the build with that plan's own
/// error, after the format checks, exactly as before this estimate existed.
fn litho_files(
    design: &Design,
    placement: &Placement,
    gds: bool,
    gwl: bool,
) -> Option<Vec<PlannedFile>> {
    let p = super::litho::plan(design, &placement.layout, &placement.outline, gds, gwl).ok()?;
    let mut files = Vec::new();
    if let Some(g) = &p.gds {
        let stats = g.write(std::io::sink()).ok()?;
        files.push(exact(Format::Gds.file_name(), stats.bytes));
    }
    if let Some(job) = &p.gwl {
        for jf in job.files() {
            let mut n = Count::default();
            jf.write(&mut n).ok()?;
            files.push(exact(&jf.path, n.0));
        }
    }
    Some(files)
}

fn exact(path: &str, bytes: u64) -> PlannedFile {
    PlannedFile {
        path: path.to_string(),
        bytes,
        exact: true,
        refused: None,
    }
}

fn estimate(path: &str, bytes: u64) -> PlannedFile {
    PlannedFile {
        path: path.to_string(),
        bytes,
        exact: false,
        refused: None,
    }
}

/// The LC files (`lc_cut.svg` … `radon_sampling.svg`, then `assembly.glb`), rendered in
/// memory where that is cheap (the cut drawings, the film mesh's counts, the fibre tables,
/// the sampling plot: exact), estimated per measurement for the transport matrix (64 × 64
/// pixels) and its header. `plate_glb` is the plate's GLB size, which the assembly holds.
fn lc_files(design: &Design, lc: &crate::lc::Lc, plate_glb: Option<u64>) -> Vec<PlannedFile> {
    use crate::lc::{cut, fibres, mesh};
    let m = lc.measurements() as u64;
    let sheet = cut::Sheet::new(lc);
    let ms = fibres::measurements(lc, &sheet);
    let film = mesh::film_mesh(&sheet, lc.thickness).ok().map(|f| {
        let mut bbox = crate::mesh::Aabb::empty();
        for &p in &f.positions {
            bbox.extend(p);
        }
        MeshHeader {
            vertices: f.positions.len() as u64,
            triangles: f.triangles.len() as u64,
            bbox,
        }
    });
    let film_stl = film.and_then(|h| stl_bytes(h.triangles).ok());
    let film_glb = film.and_then(|h| glb_bytes(&h, "lc film").ok());
    let json_len =
        |v: &serde_json::Value| serde_json::to_string_pretty(v).map_or(0, |s| s.len() as u64 + 1);
    let mut files = vec![
        exact(
            "lc_cut.svg",
            crate::io::lc_cut::cut_svg(&sheet, &design.name).len() as u64,
        ),
        crate::io::lc_cut::cut_dxf(&sheet).map_or_else(
            |_| estimate("lc_cut.dxf", 80_000),
            |d| exact("lc_cut.dxf", d.len() as u64),
        ),
        film_stl.map_or_else(|| estimate("lc.stl", 250_000), |b| exact("lc.stl", b)),
        film_glb.map_or_else(|| estimate("lc.glb", 100_000), |b| exact("lc.glb", b)),
        exact("fibres.csv", fibres::to_csv(&ms).len() as u64),
        exact("fibres.json", json_len(&fibres::to_json(lc, &ms))),
        // Measured on the LC example (6912 measurements, 64 × 64 pixels): 7.35 kB and 23 B
        // per measurement.
        estimate("transport.mtx", 1_000 + 7_300 * m),
        estimate("transport.json", 3_000 + 23 * m),
        exact(
            "radon_sampling.svg",
            crate::io::radon_svg::radon_svg(&ms, lc.sensing_side / 2.0, &design.name).len() as u64,
        ),
    ];
    // The assembly: the plate's GLB, the film's and a scene of a few nodes.
    let assembly = plate_glb.unwrap_or(0) + film_glb.unwrap_or(100_000) + 1_000;
    files.push(estimate("assembly.glb", assembly));
    files
}

/// Bytes of `v` in summary.json, pretty-printed one level deep as the summary nests it.
fn summary_part<T: Serialize>(key: &str, v: &T) -> u64 {
    serde_json::to_string_pretty(&serde_json::json!({ key: v })).map_or(0, |s| s.len() as u64)
}

/// Estimated bytes of summary.json: the optics, fabrication and verdict sections serialised
/// here (they are most of it), one entry per listed file, and the fixed sections (measured on
/// the shipped examples).
fn summary_estimate(design: &Design, placement: &Placement, files: &[PlannedFile]) -> u64 {
    let big = super::figures(design).map_or(38_000, |f| {
        summary_part("optics", &f.optics)
            + summary_part("fabrication", &f.assessment.fabrication)
            + summary_part("verdicts", &f.assessment.verdicts())
    });
    // Every file is listed with its path, format, unit, size and SHA-256 (about 230 bytes);
    // the LC and camera outputs are described in their own sections, not listed.
    let listed = files
        .iter()
        .filter(|f| !f.path.starts_with("figures/") && !LC_FILES.contains(&f.path.as_str()))
        .count() as u64
        + if files.iter().any(|f| f.path.starts_with("figures/")) {
            FIGURES
        } else {
            0
        };
    let c = &design.collimator;
    let bend = if c.bend_radius.is_some() { 600 } else { 0 };
    let lc = if design.lc.is_some() { 4_100 } else { 0 };
    let litho = if files
        .iter()
        .any(|f| f.path == "collimator.gds" || f.path.starts_with("gwl/"))
    {
        1_500
    } else {
        0
    };
    let gwl = if files.iter().any(|f| f.path.starts_with("gwl/")) {
        1_200
    } else {
        0
    };
    let candidates = 120 * placement.layout.candidates.len() as u64;
    3_200 + big + 235 * listed + bend + lc + litho + gwl + candidates
}

/// The LC outputs' file names, in the order `build::lc` stages them; summary.json describes
/// them in its `lc` section instead of listing them.
pub const LC_FILES: [&str; 10] = [
    "lc_cut.svg",
    "lc_cut.dxf",
    "lc.stl",
    "lc.glb",
    "fibres.csv",
    "fibres.json",
    "transport.mtx",
    "transport.json",
    "radon_sampling.svg",
    "assembly.glb",
];

/// Figures the report writes (`figures/*.svg`).
const FIGURES: u64 = 6;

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
    let gds = formats.contains(&Format::Gds);
    let gwl = formats.contains(&Format::Gwl);
    let mut litho = if gds || gwl {
        litho_files(design, placement, gds, gwl)
    } else {
        None
    };
    for f in formats {
        // The simulation exports are planned by `exports::plan`, from the figures.
        if f.is_simulation() {
            continue;
        }
        if matches!(f, Format::Gds | Format::Gwl) {
            match litho.as_mut() {
                // Exact sizes: every file of this format, in the order written.
                Some(l) => {
                    let (mine, rest): (Vec<_>, Vec<_>) = l.drain(..).partition(|p| match f {
                        Format::Gds => p.path == "collimator.gds",
                        _ => p.path.starts_with("gwl/"),
                    });
                    *l = rest;
                    files.extend(mine);
                }
                // The plan is refused (the evaluation says why): a rough size stands in.
                None => files.push(estimate(
                    f.file_name(),
                    if *f == Format::Gds {
                        1_000_000
                    } else {
                        50_000_000
                    },
                )),
            }
            continue;
        }
        let Some(plate) = plate else {
            files.push(PlannedFile {
                path: f.file_name().to_string(),
                bytes: 0,
                exact: false,
                refused: Some(
                    "no mesh was planned for this mesh format (a bug in soller)".to_string(),
                ),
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
            Format::Glb => (
                limited(
                    glb_bytes(&h, "collimator"),
                    1000 + 12 * (h.vertices + h.triangles),
                ),
                true,
            ),
            Format::ThreeMf => (
                limited(
                    threemf_estimate(plate, &h),
                    4096 + 10 * h.vertices + 5 * h.triangles,
                ),
                false,
            ),
            Format::Step if crate::io::step::has_assembly(plate) => assembly_estimate(plate),
            Format::Step
            | Format::StepSolid
            | Format::Gds
            | Format::Gwl
            | Format::Gate
            | Format::Nexus
            | Format::Mcstas => step_estimate(plate),
        };
        files.push(PlannedFile {
            path: f.file_name().to_string(),
            bytes,
            exact,
            refused,
        });
    }
    let design_json = design
        .resolved_json()
        .ok()
        .and_then(|v| serde_json::to_string_pretty(&v).ok())
        .map_or(2_000, |s| s.len() as u64 + 1);
    files.push(exact("design.json", design_json));
    let mut lc_figures = 0;
    if let Some(lc) = &design.lc {
        // The assembly holds the plate's mesh even when no mesh format is asked (the build
        // meshes it for the assembly then), so its header is needed either way.
        let header = match plate {
            Some(p) => Some(p.header()),
            None => Plate::from_placement(placement.clone())
                .ok()
                .map(|p| p.header()),
        };
        let plate_glb = header.and_then(|h| glb_bytes(&h, "collimator").ok());
        let lcf = lc_files(design, lc, plate_glb);
        // The report inlines the cut drawing and the sampling plot.
        lc_figures = lcf
            .iter()
            .filter(|f| f.path == "lc_cut.svg" || f.path == "radon_sampling.svg")
            .map(|f| f.bytes)
            .sum::<u64>();
        files.extend(lcf);
    }
    if report {
        // The figures: six plots whose sizes barely depend on the design (180–210 kB on the
        // shipped examples), the preview of a bent plate about 33 kB more. The HTML inlines
        // every figure (and the LC drawings) around 25 kB of text; the Markdown is 12–16 kB,
        // plus ≈ 1.7 kB per wavelength outside the geometric regime (its wave warning, which
        // names the model or the reason it did not run and quotes the `soller wave` command,
        // printed in the wave section and again under the fabrication table).
        let bent = design.collimator.bend_radius.is_some();
        let figures = 200_000 + if bent { 33_000 } else { 0 };
        let c = &design.collimator;
        let warned = design
            .optics
            .wavelengths
            .iter()
            .filter(|&&l| {
                crate::wave::regime(crate::wave::fresnel_number(c.hole_width(), c.height, l))
                    != crate::wave::Regime::Geometric
            })
            .count() as u64;
        files.push(estimate("report.html", figures + lc_figures + 25_000));
        files.push(estimate("report.md", 14_000 + 1_700 * warned));
        files.push(estimate("figures/*.svg", figures));
    }
    let summary = summary_estimate(design, placement, &files);
    files.push(estimate("summary.json", summary));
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
