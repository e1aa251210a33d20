//! `soller check`: load a mesh file (STL, GLB, 3MF, OBJ or PLY, from soller or any other tool),
//! run the full invariant check ([`crate::validate::check_mesh`]) and print a table or
//! one JSON object.
//!
//! The file's kind is told from its content ([`crate::io::kind::identify`]) before any
//! parser runs; the name's extension only decides that signature-less binary data named
//! `.stl` is read as a (broken) binary STL, so that its reader says what is wrong with it.
//! STEP, PLY, HTML, SVG, JSON and anything else are refused with one line naming what was
//! found, exit code 2. STL is welded by position on reading (it has no shared vertices); GLB
//! vertices are welded by exact position too (unless `--no-weld`), because other tools
//! duplicate vertices along normal/UV seams and between primitives, which would otherwise
//! show up as open edges. 3MF, OBJ and PLY index shared vertices and are checked as stored. 3MF
//! is converted from its unit to millimetres; OBJ has no unit and is read as millimetres.
//!
//! Exit codes: 0 when every check passes, 1 when an invariant fails (the report is still
//! printed), 2 when the file cannot be read or parsed, is not a mesh format `check` reads,
//! or a flag is bad.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::io::kind::{FileKind, identify};
use crate::io::{glb, obj, ply, stl, threemf};
use crate::mesh::{IndexedMesh, MeshError};
use crate::validate::{Expect, MeshReport, check_mesh};

/// Arguments of `soller check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The mesh file: STL (binary or ASCII), GLB, 3MF or OBJ, told apart by content.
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

/// A loaded mesh and what the file said about it.
struct Loaded {
    mesh: IndexedMesh,
    format: &'static str,
    welded: usize,
    source_unit: Option<String>,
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

fn load(path: &Path, no_weld: bool) -> Result<Loaded, LoadError> {
    let kind = identify(path).map_err(|source| MeshError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let plain = |mesh, format| Loaded {
        mesh,
        format,
        welded: 0,
        source_unit: None,
    };
    let named_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    match kind {
        FileKind::Glb => {
            let m = glb::read_glb(path)?;
            if no_weld {
                Ok(plain(m, "glb"))
            } else {
                let (w, merged) = m.weld_by_position();
                Ok(Loaded {
                    welded: merged,
                    ..plain(w, "glb")
                })
            }
        }
        FileKind::StlBinary | FileKind::StlAscii => read_stl(path),
        FileKind::Unknown { .. } if named_stl => read_stl(path),
        FileKind::ThreeMf => {
            let (m, info) = threemf::read_3mf(path)?;
            Ok(Loaded {
                source_unit: Some(info.unit),
                ..plain(m, "3mf")
            })
        }
        FileKind::Obj => Ok(plain(obj::read_obj(path)?, "obj")),
        FileKind::Ply { .. } => Ok(plain(ply::read_ply(path)?, "ply")),
        other => Err(LoadError::NotAMesh(other)),
    }
}

fn read_stl(path: &Path) -> Result<Loaded, LoadError> {
    let (m, flavor) = stl::read_stl_flavor(path)?;
    let format = match flavor {
        stl::StlFlavor::Binary => "stl-binary",
        stl::StlFlavor::Ascii => "stl-ascii",
    };
    Ok(Loaded {
        mesh: m,
        format,
        welded: 0,
        source_unit: None,
    })
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

fn print_table(file: &Path, loaded: &Loaded, r: &MeshReport, failure: Option<&str>) {
    let row = |k: &str, v: String| println!("  {k:<22} {v}");
    let welded = loaded.welded;
    println!("{} ({})", file.display(), loaded.format);
    match (&loaded.source_unit, loaded.format) {
        (Some(u), _) => row("file unit", format!("{u} (shown in mm)")),
        (None, "obj") => row("file unit", "none in OBJ (read as mm)".into()),
        (None, "ply") => row("file unit", "none in PLY (read as mm)".into()),
        _ => {}
    }
    row("triangles", r.triangles.to_string());
    row("vertices", r.vertices.to_string());
    if welded > 0 {
        row("welded vertices", welded.to_string());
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
    if r.problem_count == 0 {
        row("problems", "none".into());
    } else {
        row(
            "problems",
            format!("{} (first {} shown)", r.problem_count, r.problems.len()),
        );
        for p in &r.problems {
            println!("    - {p}");
        }
    }
    match failure {
        None => println!("result: PASS"),
        Some(f) => println!("result: FAIL: {f}"),
    }
}

/// Runs `soller check`; returns the exit code on success (0 pass, 1 invariant failed,
/// 2 unreadable input).
pub fn run(args: &CheckArgs) -> Result<u8, crate::Error> {
    let loaded = match load(&args.file, args.no_weld) {
        Ok(x) => x,
        Err(LoadError::NotAMesh(kind)) => {
            eprintln!(
                "error: file = {}: {}: soller check reads STL, GLB, 3MF, OBJ and PLY meshes",
                args.file.display(),
                kind.describe()
            );
            return Ok(2);
        }
        // An unreadable input file is the user's to fix: exit 2, like a parse error.
        Err(LoadError::Mesh(e @ MeshError::Io { .. })) => {
            eprintln!("error: {e}");
            return Ok(2);
        }
        Err(LoadError::Mesh(e)) => return Err(e.into()),
    };
    let report = check_mesh(&loaded.mesh);
    let expect = Expect {
        genus: args.expect_genus,
        volume_mm3: args.expect_volume,
        volume_rel_tol: args.volume_tol,
        min_edge_mm: None,
    };
    let failure = report.verify(&expect).err().map(|e| e.to_string());
    if args.json {
        let out = JsonOut {
            file: args.file.display().to_string(),
            format: loaded.format,
            units: Units {
                length: "mm",
                area: "mm2",
                volume: "mm3",
            },
            welded_vertices: loaded.welded,
            source_unit: loaded.source_unit.clone(),
            passed: failure.is_none(),
            failure: failure.clone(),
            report: &report,
        };
        match serde_json::to_string_pretty(&out) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("error: cannot encode the report as JSON: {e}");
                return Ok(1);
            }
        }
    } else {
        print_table(&args.file, &loaded, &report, failure.as_deref());
    }
    Ok(if failure.is_none() { 0 } else { 1 })
}
