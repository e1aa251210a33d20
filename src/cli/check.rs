//! `soller check`: load a mesh file (STL or GLB, from soller or any other tool), run the full
//! invariant check ([`crate::mesh::validate::check_mesh`]) and print a table or one JSON
//! object.
//!
//! The format is chosen by the file's first bytes (`glTF` magic → GLB) and otherwise by its
//! extension (`.glb` → GLB, anything else → STL). STL is welded by position on reading (it
//! has no shared vertices); GLB vertices are welded by exact position too (unless
//! `--no-weld`), because other tools duplicate vertices along normal/UV seams and between
//! primitives, which would otherwise show up as open edges.
//!
//! Exit codes: 0 when every check passes, 1 when an invariant fails (the report is still
//! printed), 2 when the file cannot be read or parsed, or a flag is bad.

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::io::{glb, stl};
use crate::mesh::validate::{Expect, MeshReport, check_mesh};
use crate::mesh::{IndexedMesh, MeshError};

/// Arguments of `soller check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The mesh file: .stl (binary or ASCII) or .glb.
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

/// Which reader a file needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Stl,
    Glb,
}

fn detect(path: &Path) -> Result<Format, MeshError> {
    let mut magic = [0u8; 4];
    let mut f = std::fs::File::open(path).map_err(|source| MeshError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let n = f.read(&mut magic).map_err(|source| MeshError::Io {
        path: path.display().to_string(),
        source,
    })?;
    if n == 4 && &magic == b"glTF" {
        return Ok(Format::Glb);
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    Ok(if ext.as_deref() == Some("glb") {
        Format::Glb
    } else {
        Format::Stl
    })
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
    passed: bool,
    failure: Option<String>,
    #[serde(flatten)]
    report: &'a MeshReport,
}

fn load(path: &Path, no_weld: bool) -> Result<(IndexedMesh, &'static str, usize), MeshError> {
    match detect(path)? {
        Format::Glb => {
            let m = glb::read_glb(path)?;
            if no_weld {
                Ok((m, "glb", 0))
            } else {
                let (w, merged) = m.weld_by_position();
                Ok((w, "glb", merged))
            }
        }
        Format::Stl => {
            let (m, flavor) = stl::read_stl_flavor(path)?;
            let name = match flavor {
                stl::StlFlavor::Binary => "stl-binary",
                stl::StlFlavor::Ascii => "stl-ascii",
            };
            Ok((m, name, 0))
        }
    }
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

fn print_table(file: &Path, format: &str, welded: usize, r: &MeshReport, failure: Option<&str>) {
    let row = |k: &str, v: String| println!("  {k:<22} {v}");
    println!("{} ({format})", file.display());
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
    row("volume", format!("{:.6} mm³", r.volume_mm3));
    row("area", format!("{:.6} mm²", r.area_mm2));
    let [lo, hi] = r.bbox_mm;
    row("bbox min", format!("({}, {}, {}) mm", lo[0], lo[1], lo[2]));
    row("bbox max", format!("({}, {}, {}) mm", hi[0], hi[1], hi[2]));
    row(
        "size",
        format!(
            "{} × {} × {} mm",
            hi[0] - lo[0],
            hi[1] - lo[1],
            hi[2] - lo[2]
        ),
    );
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
    let (mesh, format, welded) = match load(&args.file, args.no_weld) {
        Ok(x) => x,
        // An unreadable input file is the user's to fix: exit 2, like a parse error.
        Err(e @ MeshError::Io { .. }) => {
            eprintln!("error: {e}");
            return Ok(2);
        }
        Err(e) => return Err(e.into()),
    };
    let report = check_mesh(&mesh);
    let expect = Expect {
        genus: args.expect_genus,
        volume_mm3: args.expect_volume,
        volume_rel_tol: args.volume_tol,
    };
    let failure = report.verify(&expect).err().map(|e| e.to_string());
    if args.json {
        let out = JsonOut {
            file: args.file.display().to_string(),
            format,
            units: Units {
                length: "mm",
                area: "mm2",
                volume: "mm3",
            },
            welded_vertices: welded,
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
        print_table(&args.file, format, welded, &report, failure.as_deref());
    }
    Ok(if failure.is_none() { 0 } else { 1 })
}
