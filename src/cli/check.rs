//! `soller check`: load a mesh file (STL, GLB, 3MF, OBJ or PLY, from soller or any other tool),
//! run the full invariant check ([`crate::validate::check_mesh`]) and print a table or
//! one JSON object.
//!
//! A GLB scene of several parts (nodes showing a mesh, [`glb::read::read_glb_parts`]), such
//! as soller's own `assembly.glb`, is checked part by part: each part must be watertight,
//! oriented and manifold on its own, the table has one block per part and a line for all of
//! them, the JSON a `parts` array; `--expect-genus` and `--expect-volume` then apply to the
//! totals (genera and volumes add up), and the result fails when any part fails. A file of
//! one part is reported as before.
//!
//! The file's kind is told from its content ([`crate::io::kind::identify`]) before any
//! parser runs; the name's extension only decides that signature-less binary data named
//! `.stl` is read as a (broken) binary STL, so that its reader says what is wrong with it.
//! STEP, HTML, SVG, glTF JSON and anything else are refused with one line naming what was
//! found, exit code 2. STL is welded by position on reading (it has no shared vertices); GLB
//! vertices are welded by exact position too, part by part (unless `--no-weld`), because
//! other tools duplicate vertices along normal/UV seams and between primitives, which would
//! otherwise show up as open edges. 3MF, OBJ and PLY index shared vertices and are checked as stored. 3MF
//! is converted from its unit to millimetres; OBJ has no unit and is read as millimetres.
//! OBJ numbers its vertices from 1, and so do the problems `check` reports for an OBJ file.
//!
//! A binary STL whose in-memory check would need more than `--memory-budget` (default
//! 96 MiB; about 48 bytes per triangle) is checked in bounded memory instead
//! ([`crate::io::stl_check`]): streamed twice, welded by hash buckets spilled to temporary
//! files, pass 2 in vertex ranges. The report is the same, bit for bit.
//!
//! When the result fails, the problems list says why: the failed expectation (e.g. a wrong
//! genus) is listed with the invariant problems, never "none" above a FAIL. The whole
//! output is written at once, so `soller check FILE | head -1` exits 0.
//!
//! Exit codes: 0 when every check passes, 1 when an invariant fails (the report is still
//! printed), 2 when the file cannot be read or parsed, is not a mesh format `check` reads,
//! or a flag is bad.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::io::kind::{FileKind, identify};
use crate::io::{glb, obj, ply, stl, stl_check, threemf};
use crate::mesh::{IndexedMesh, MeshError};
use crate::validate::{Expect, MeshReport, ValidationError, check_mesh};

/// Arguments of `soller check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The mesh file: STL (binary or ASCII), GLB (each part of a scene checked on its own),
    /// 3MF, OBJ or PLY, told apart by content.
    pub file: PathBuf,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Expected genus (number of through-holes of a plate).
    #[arg(long, value_name = "N")]
    pub expect_genus: Option<i64>,
    /// Expected volume with its unit, e.g. "1234.5 mm3" (units: mm3, cm3, m3, ml, l).
    #[arg(long, value_name = "VOLUME", value_parser = parse_volume)]
    pub expect_volume: Option<f64>,
    /// Allowed relative error for --expect-volume.
    #[arg(long, value_name = "REL", default_value_t = 1e-6, value_parser = parse_tolerance)]
    pub volume_tol: f64,
    /// Check GLB vertices as stored, without welding coincident ones.
    #[arg(long)]
    pub no_weld: bool,
    /// Memory for the weld map and the incidence table, e.g. "96MiB" (B, KiB, MiB, GiB):
    /// a binary STL whose in-memory check would need more is checked in bounded memory,
    /// spilling to temporary files, with the same report.
    #[arg(long, value_name = "SIZE", default_value = "96MiB", value_parser = parse_budget)]
    pub memory_budget: u64,
}

/// Parses a byte size with a unit (B, KiB, MiB, GiB; KB, MB, GB as powers of 1000).
fn parse_budget(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let value: f64 = num
        .parse()
        .map_err(|_| format!("`{s}`: expected a size with a unit, e.g. \"96MiB\""))?;
    let factor = match unit.trim() {
        "B" => 1.0,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        "KB" | "kB" => 1e3,
        "MB" => 1e6,
        "GB" => 1e9,
        "" => return Err(format!("`{s}`: missing unit (e.g. \"{value}MiB\")")),
        u => return Err(format!("`{s}`: unknown size unit `{u}` (B, KiB, MiB, GiB)")),
    };
    let v = (value * factor).round();
    if (1.0..=1e15).contains(&v) {
        Ok(v as u64)
    } else {
        Err(format!("`{s}`: a memory budget must be 1 B to 1 PB"))
    }
}

/// Parses a volume with a unit into mm³.
fn parse_volume(s: &str) -> Result<f64, String> {
    let s = s.trim();
    let split = s
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .unwrap_or(s.len());
    let (num, unit) = s.split_at(split);
    let value: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: expected a number and a unit, e.g. \"1234.5 mm3\""))?;
    let factor = match unit.trim() {
        "mm3" | "mm^3" | "mm³" => 1.0,
        "cm3" | "cm^3" | "cm³" | "ml" | "mL" => 1e3,
        "l" | "L" => 1e6,
        "m3" | "m^3" | "m³" => 1e9,
        "" => return Err(format!("`{s}`: missing unit (e.g. \"{value} mm3\")")),
        u => {
            return Err(format!(
                "`{s}`: unknown volume unit `{u}` (mm3, cm3, ml, l, m3)"
            ));
        }
    };
    let v = value * factor;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("`{s}`: a volume must be finite and ≥ 0"))
    }
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!(
            "`{s}`: expected a relative tolerance ≥ 0, e.g. 1e-6"
        )),
    }
}

/// The units of every quantity in the JSON output.
#[derive(Serialize)]
struct Units {
    length: &'static str,
    area: &'static str,
    volume: &'static str,
}

const UNITS: Units = Units {
    length: "mm",
    area: "mm2",
    volume: "mm3",
};

/// The JSON of a file of one part (the report's fields at the top level).
#[derive(Serialize)]
struct JsonOut<'a> {
    file: String,
    format: &'static str,
    units: Units,
    welded_vertices: usize,
    /// The file's own length unit, when it names one (3MF).
    source_unit: Option<String>,
    passed: bool,
    failure: Option<String>,
    #[serde(flatten)]
    report: &'a MeshReport,
}

/// One part of a multi-part scene in the JSON.
#[derive(Serialize)]
struct JsonPart<'a> {
    name: &'a str,
    welded_vertices: usize,
    passed: bool,
    failure: Option<String>,
    #[serde(flatten)]
    report: &'a MeshReport,
}

/// The JSON of a multi-part scene: the verdict, the totals and every part.
#[derive(Serialize)]
struct JsonScene<'a> {
    file: String,
    format: &'static str,
    units: Units,
    passed: bool,
    failure: Option<String>,
    /// Sum of the parts' triangles.
    triangles: u64,
    /// Sum of the parts' genera (`null` when one is undefined).
    genus: Option<i64>,
    /// Sum of the parts' volumes, mm³.
    volume_mm3: f64,
    parts: Vec<JsonPart<'a>>,
}

/// One mesh to check: a whole file, or one part of a GLB scene.
struct Part {
    /// The scene part's name (`None` for a file of one mesh).
    name: Option<String>,
    mesh: IndexedMesh,
    welded: usize,
    /// The report, when it was made while reading (a binary STL checked in bounded
    /// memory, [`stl_check`]); `mesh` is then empty.
    report: Option<MeshReport>,
}

/// A loaded file and what it said about its meshes.
struct Loaded {
    parts: Vec<Part>,
    format: &'static str,
    source_unit: Option<String>,
    /// The number the file gives its first vertex (1 for OBJ, else 0).
    first_vertex: u32,
}

/// Why a file was not checked.
enum LoadError {
    /// The file is not a mesh format `check` reads: what it is.
    NotAMesh(FileKind),
    /// Reading failed.
    Mesh(MeshError),
}

impl From<MeshError> for LoadError {
    fn from(e: MeshError) -> Self {
        LoadError::Mesh(e)
    }
}

fn one(mesh: IndexedMesh, format: &'static str) -> Loaded {
    Loaded {
        parts: vec![Part {
            name: None,
            mesh,
            welded: 0,
            report: None,
        }],
        format,
        source_unit: None,
        first_vertex: 0,
    }
}

fn load(path: &Path, no_weld: bool, budget: u64) -> Result<Loaded, LoadError> {
    let kind = identify(path).map_err(|source| MeshError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let named_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    match kind {
        FileKind::Glb => {
            let mut parts = glb::read::read_glb_parts(path)?;
            // Nodes of points or lines have no surface; a scene of nothing else stays one
            // empty part, which fails as an empty mesh.
            if parts.iter().any(|p| !p.mesh.triangles.is_empty()) {
                parts.retain(|p| !p.mesh.triangles.is_empty());
            }
            let named = parts.len() > 1;
            let mut parts: Vec<Part> = parts
                .into_iter()
                .map(|p| {
                    let (mesh, welded) = if no_weld {
                        (p.mesh, 0)
                    } else {
                        p.mesh.weld_by_position()
                    };
                    Part {
                        name: named.then_some(p.name),
                        mesh,
                        welded,
                        report: None,
                    }
                })
                .collect();
            if parts.is_empty() {
                parts.push(Part {
                    name: None,
                    mesh: IndexedMesh::default(),
                    welded: 0,
                    report: None,
                });
            }
            Ok(Loaded {
                parts,
                format: "glb",
                source_unit: None,
                first_vertex: 0,
            })
        }
        FileKind::StlBinary => {
            let io = |source| MeshError::Io {
                path: path.display().to_string(),
                source,
            };
            let size = std::fs::metadata(path).map_err(io)?.len();
            let triangles = size.saturating_sub(84) / 50;
            if stl_check::in_memory_fits(triangles, budget) {
                return read_stl(path);
            }
            match stl_check::check_binary_stl(path, budget)? {
                Some((report, _)) => Ok(Loaded {
                    parts: vec![Part {
                        name: None,
                        mesh: IndexedMesh::default(),
                        welded: 0,
                        report: Some(report),
                    }],
                    format: "stl-binary",
                    source_unit: None,
                    first_vertex: 0,
                }),
                None => read_stl(path),
            }
        }
        FileKind::StlAscii => read_stl(path),
        FileKind::Unknown { .. } if named_stl => read_stl(path),
        FileKind::ThreeMf => {
            let (m, info) = threemf::read_3mf(path)?;
            Ok(Loaded {
                source_unit: Some(info.unit),
                ..one(m, "3mf")
            })
        }
        FileKind::Obj => Ok(Loaded {
            first_vertex: 1,
            ..one(obj::read_obj(path)?, "obj")
        }),
        FileKind::Ply { .. } => Ok(one(ply::read_ply(path)?, "ply")),
        other => Err(LoadError::NotAMesh(other)),
    }
}

fn read_stl(path: &Path) -> Result<Loaded, LoadError> {
    let (m, flavor) = stl::read_stl_flavor(path)?;
    let format = match flavor {
        stl::StlFlavor::Binary => "stl-binary",
        stl::StlFlavor::Ascii => "stl-ascii",
    };
    Ok(one(m, format))
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// One checked mesh: its report (problems include a failed expectation) and its verdict.
struct Checked {
    report: MeshReport,
    failure: Option<ValidationError>,
}

/// Checks `mesh` under `expect`. A failed expectation (genus, volume), which is no
/// invariant problem, is added to the report's problems, so that they say why it fails.
fn check_part(part: &Part, first_vertex: u32, expect: &Expect) -> Checked {
    let mut report = part
        .report
        .clone()
        .unwrap_or_else(|| check_mesh(&part.mesh));
    if first_vertex != 0 {
        report.number_vertices_from(first_vertex);
    }
    let failure = report.verify(expect).err();
    if let Some(f) = &failure
        && report.is_valid()
    {
        add_problem(&mut report, f);
    }
    Checked { report, failure }
}

fn add_problem(report: &mut MeshReport, e: &ValidationError) {
    report.problem_count += 1;
    if report.problems.len() < crate::validate::MAX_PROBLEMS {
        report.problems.push(e.to_string());
    }
}

/// Appends one line `  key   value` (indented by `indent` more).
fn row(out: &mut String, indent: usize, k: &str, v: &str) {
    let pad = 2 + indent;
    let _ = writeln!(out, "{:pad$}{k:<22} {v}", "");
}

fn problems(out: &mut String, indent: usize, r: &MeshReport) {
    if r.problem_count == 0 {
        row(out, indent, "problems", "none");
        return;
    }
    let shown = if r.problem_count > r.problems.len() as u64 {
        format!("{} (first {} shown)", r.problem_count, r.problems.len())
    } else {
        r.problem_count.to_string()
    };
    row(out, indent, "problems", &shown);
    for p in &r.problems {
        let _ = writeln!(out, "{:w$}- {p}", "", w = 4 + indent);
    }
}

fn report_rows(out: &mut String, indent: usize, loaded: &Loaded, part: &Part, r: &MeshReport) {
    let mut row = |k: &str, v: String| row(out, indent, k, &v);
    match (&loaded.source_unit, loaded.format) {
        (Some(u), _) => row("file unit", format!("{u} (shown in mm)")),
        (None, "obj") => row("file unit", "none in OBJ (read as mm)".into()),
        (None, "ply") => row("file unit", "none in PLY (read as mm)".into()),
        _ => {}
    }
    row("triangles", r.triangles.to_string());
    row("vertices", r.vertices.to_string());
    if part.welded > 0 {
        row("welded vertices", part.welded.to_string());
    }
    row("edges", r.edges.to_string());
    row("components", r.components.to_string());
    row(
        "watertight",
        format!("{} ({} open edges)", yes_no(r.watertight), r.boundary_edges),
    );
    row(
        "oriented",
        format!(
            "{} ({} edges used twice in one direction)",
            yes_no(r.oriented),
            r.inconsistent_edges
        ),
    );
    row(
        "manifold",
        format!(
            "{} ({} non-manifold edges, {} non-manifold vertices, {} duplicate triangles)",
            yes_no(r.manifold),
            r.non_manifold_edges,
            r.non_manifold_vertices.unwrap_or(0),
            r.duplicate_triangles
        ),
    );
    row("degenerate triangles", r.degenerate_triangles.to_string());
    row("unreferenced vertices", r.unreferenced_vertices.to_string());
    row("Euler characteristic", r.euler_characteristic.to_string());
    row(
        "genus",
        r.genus
            .map_or_else(|| "undefined".to_string(), |g| g.to_string()),
    );
    row("volume", crate::units::format_volume(r.volume_mm3));
    row("area", crate::units::format_area(r.area_mm2));
    row(
        "shortest edge",
        r.shortest_edge.map_or_else(
            || "none".to_string(),
            |e| {
                let len = crate::units::format_length(e.length_mm);
                format!("{len} (vertices {} – {})", e.a, e.b)
            },
        ),
    );
    let [lo, hi] = r.bbox_mm;
    row("bbox min", crate::units::format_lengths(&lo));
    row("bbox max", crate::units::format_lengths(&hi));
    let size = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    row("size", crate::units::format_size(&size));
}

fn verdict(failure: Option<&str>) -> String {
    match failure {
        None => "PASS".into(),
        Some(f) => format!("FAIL: {f}"),
    }
}

/// The verdict on a scene: the first failed part, else the totals against `expect`.
struct Scene {
    /// Sum of the parts' genera, when every one is defined.
    genus: Option<i64>,
    volume_mm3: f64,
    triangles: u64,
    /// Why the scene fails: a part's failure (named) or a failed expectation on the totals.
    problems: Vec<String>,
    failure: Option<String>,
}

fn scene(parts: &[Part], checked: &[Checked], expect: &Expect) -> Scene {
    let genus = checked.iter().map(|c| c.report.genus).sum::<Option<i64>>();
    let volume_mm3 = checked.iter().map(|c| c.report.volume_mm3).sum();
    let triangles = checked.iter().map(|c| c.report.triangles).sum();
    let mut problems: Vec<String> = parts
        .iter()
        .zip(checked)
        .filter_map(|(p, c)| {
            let name = p.name.as_deref().unwrap_or("");
            c.failure.as_ref().map(|f| format!("part `{name}`: {f}"))
        })
        .collect();
    if problems.is_empty()
        && let Err(e) = expect.check_figures(genus, volume_mm3)
    {
        problems.push(format!("all parts: {e}"));
    }
    let failure = problems.first().cloned();
    Scene {
        genus,
        volume_mm3,
        triangles,
        problems,
        failure,
    }
}

/// What `soller check` found: the report it prints, or the one-line refusal of an input that
/// is not a readable mesh.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// The report (`None` when it could not be encoded as JSON, said on stderr) and whether
    /// every check passed.
    Report {
        /// The table or the JSON text, as printed.
        text: Option<String>,
        /// Every check passed.
        passed: bool,
    },
    /// The input is not a mesh soller reads, or cannot be read (exit code 2): the message.
    Refused(String),
}

/// Runs `soller check`; returns the exit code on success (0 pass, 1 invariant failed,
/// 2 unreadable input).
pub fn run(args: &CheckArgs) -> Result<u8, crate::Error> {
    match output(args)? {
        Outcome::Refused(message) => {
            eprintln!("error: {message}");
            Ok(2)
        }
        Outcome::Report { text: None, .. } => Ok(1),
        Outcome::Report {
            text: Some(text),
            passed,
        } => {
            super::print_bytes(text.as_bytes())?;
            Ok(if passed { 0 } else { 1 })
        }
    }
}

/// Checks the file of `args` and returns what `soller check` prints (the Python package's
/// `soller.check` reads the same text).
pub fn output(args: &CheckArgs) -> Result<Outcome, crate::Error> {
    let loaded = match load(&args.file, args.no_weld, args.memory_budget) {
        Ok(x) => x,
        Err(LoadError::NotAMesh(kind)) => {
            return Ok(Outcome::Refused(format!(
                "file = {}: {}: soller check reads STL, GLB, 3MF, OBJ and PLY meshes",
                args.file.display(),
                kind.describe()
            )));
        }
        // An unreadable input file is the user's to fix: exit 2, like a parse error.
        Err(LoadError::Mesh(e @ MeshError::Io { .. })) => {
            return Ok(Outcome::Refused(e.to_string()));
        }
        Err(LoadError::Mesh(e)) => return Err(e.into()),
    };
    let expect = Expect {
        genus: args.expect_genus,
        volume_mm3: args.expect_volume,
        volume_rel_tol: args.volume_tol,
        min_edge_mm: None,
    };
    let file = args.file.display().to_string();
    let (text, passed) = match loaded.parts.as_slice() {
        [part] => {
            let c = check_part(part, loaded.first_vertex, &expect);
            let failure = c.failure.as_ref().map(ToString::to_string);
            let text = if args.json {
                json_text(&JsonOut {
                    file,
                    format: loaded.format,
                    units: UNITS,
                    welded_vertices: part.welded,
                    source_unit: loaded.source_unit.clone(),
                    passed: failure.is_none(),
                    failure: failure.clone(),
                    report: &c.report,
                })
            } else {
                let mut out = format!("{file} ({})\n", loaded.format);
                report_rows(&mut out, 0, &loaded, part, &c.report);
                problems(&mut out, 0, &c.report);
                let _ = writeln!(out, "result: {}", verdict(failure.as_deref()));
                Some(out)
            };
            (text, failure.is_none())
        }
        parts => {
            // Each part on its own: the expectations are on the totals.
            let own = Expect {
                genus: None,
                volume_mm3: None,
                ..expect
            };
            let checked: Vec<Checked> = parts
                .iter()
                .map(|p| check_part(p, loaded.first_vertex, &own))
                .collect();
            let sc = scene(parts, &checked, &expect);
            let text = if args.json {
                json_text(&JsonScene {
                    file,
                    format: loaded.format,
                    units: UNITS,
                    passed: sc.failure.is_none(),
                    failure: sc.failure.clone(),
                    triangles: sc.triangles,
                    genus: sc.genus,
                    volume_mm3: sc.volume_mm3,
                    parts: parts
                        .iter()
                        .zip(&checked)
                        .map(|(p, c)| JsonPart {
                            name: p.name.as_deref().unwrap_or(""),
                            welded_vertices: p.welded,
                            passed: c.failure.is_none(),
                            failure: c.failure.as_ref().map(ToString::to_string),
                            report: &c.report,
                        })
                        .collect(),
                })
            } else {
                Some(scene_table(&file, &loaded, &checked, &sc))
            };
            (text, sc.failure.is_none())
        }
    };
    Ok(Outcome::Report { text, passed })
}

/// The table of a multi-part scene: a block per part, then the totals and the verdict.
fn scene_table(file: &str, loaded: &Loaded, checked: &[Checked], sc: &Scene) -> String {
    let n = loaded.parts.len();
    let mut out = format!(
        "{file} ({}, {n} parts, each checked on its own)\n",
        loaded.format
    );
    for (i, (p, c)) in loaded.parts.iter().zip(checked).enumerate() {
        let name = p.name.as_deref().unwrap_or("");
        let _ = writeln!(out, "  part {} of {n}: {name}", i + 1);
        report_rows(&mut out, 2, loaded, p, &c.report);
        problems(&mut out, 2, &c.report);
        let f = c.failure.as_ref().map(ToString::to_string);
        row(&mut out, 2, "part result", &verdict(f.as_deref()));
    }
    let _ = writeln!(out, "  all {n} parts");
    row(&mut out, 2, "triangles", &sc.triangles.to_string());
    row(
        &mut out,
        2,
        "genus (sum)",
        &sc.genus
            .map_or_else(|| "undefined".to_string(), |g| g.to_string()),
    );
    row(
        &mut out,
        2,
        "volume (sum)",
        &crate::units::format_volume(sc.volume_mm3),
    );
    if sc.problems.is_empty() {
        row(&mut out, 2, "problems", "none");
    } else {
        row(&mut out, 2, "problems", &sc.problems.len().to_string());
        for p in &sc.problems {
            let _ = writeln!(out, "      - {p}");
        }
    }
    let passed = checked.iter().filter(|c| c.failure.is_none()).count();
    let _ = writeln!(
        out,
        "result: {} ({passed} of {n} parts pass)",
        verdict(sc.failure.as_deref())
    );
    out
}

/// Pretty JSON with a final newline; `None` (after saying why) if it cannot be encoded.
fn json_text<T: Serialize>(v: &T) -> Option<String> {
    match serde_json::to_string_pretty(v) {
        Ok(s) => Some(s + "\n"),
        Err(e) => {
            eprintln!("error: cannot encode the report as JSON: {e}");
            None
        }
    }
}
