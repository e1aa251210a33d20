//! The luminescent-concentrator (LC) film under the collimator: its edge-aperture cut, the
//! fibre layout, the Radon sampling, the light transport and the camera stack.
//!
//! # The model is a reconstruction
//!
//! The sources (Koppelhuber & Bimber 2017 and the earlier LC papers it cites) state the
//! principle and the prototype's counts — 32 triangular apertures per edge, 27 fibres per
//! aperture, two values per fibre, a 64 × 64 image, a 300 µm film — but no dimensions. The
//! geometry here follows `/work/shared/reference/lc-edge-apertures.md`: a square sensing
//! area of side A; on each edge N_a apertures at pitch p = A/N_a, each a neck (the pinhole) of
//! width w_p opening into a triangular chamber of depth h whose base on the outer film edge
//! carries N_f fibres of diameter d_f; triangular slits between the chambers stop a bridge b
//! short of the outer edge; measurement j integrates a thin wedge through its neck, weighted
//! by exp(−μ·r). Every dimension is a parameter of the design's `lc` section
//! ([`design::LcFile`]); the defaults are documented there and in `docs/design-format.md`.
//!
//! # Modules
//!
//! * [`design`]: the `lc` section (file types, defaults, validation, resolved [`Lc`]).
//! * [`cut`]: outline, slits and apertures in the film plane (mm).
//! * [`cutfile`]: `lc_cut.svg` and `lc_cut.dxf`.
//! * [`fibres`]: fibres, samples and sampled lines (θ, s) → `fibres.csv`, `fibres.json`.
//! * [`transport`]: the light-transport matrix T → `transport.mtx`, `transport.json`.
//! * [`svg`] writes `radon_sampling.svg`.
//! * [`mesh`]: the film as a watertight solid with its slits (CDT + extrusion, no booleans).
//! * [`assembly`]: a multi-mesh GLB writer and the camera stack `assembly.glb`.
//!
//! [`write_lc_outputs`] (for `soller build`) and [`write_lc`] (for `soller lc`) write them all.
//!
//! # Designs without a collimator
//!
//! `soller lc` also reads a file with only `name` and `lc` (and optionally `mesh`):
//! [`load_lc_design`] looks for a `collimator` key first; with one, the file is loaded and
//! validated exactly as by [`crate::design::load`] (so every other command's rules still
//! apply) and must have an `lc` section; without one, it is read as an [`LcOnlyFile`] (closed,
//! `deny_unknown_fields`) and `assembly.glb` holds the LC layers alone. The design-file
//! format itself is unchanged for every other command: `collimator` stays required there.

pub mod assembly;
pub mod cut;
pub mod cutfile;
pub mod design;
pub mod fibres;
pub mod mesh;
pub mod svg;
pub mod transport;

pub use design::{Lc, LcFile, LcLayer};

use std::io::{BufWriter, Write};
use std::path::Path;

use serde::Deserialize;
use serde_json::{Value, json};
use thiserror::Error;

use crate::build::FileEntry;
use crate::design::{Design, DesignError, MeshFile, MeshSettings};
use crate::geometry::Plate;
use crate::io::glb::GlbWriter;
use crate::io::stl::StlWriter;
use crate::mesh::validate::{Expect, check_mesh};
use crate::output::{self, AtomicFile, HashingWriter};

/// Errors of the LC outputs that are not the user's input (those are [`DesignError`]s).
#[derive(Debug, Error)]
pub enum LcError {
    /// The film face could not be triangulated (a bug: the cuts are disjoint by construction).
    #[error("LC film triangulation failed: {0}")]
    Triangulation(String),
    /// The DXF could not be produced.
    #[error("lc_cut.dxf: {0}")]
    Dxf(String),
}

/// A design file read by `soller lc`: a name, the resolved film and, when the file has a
/// collimator, the whole validated design (for the collimator in `assembly.glb`).
#[derive(Debug, Clone, PartialEq)]
pub struct LcDesign {
    /// Design name (the default output folder `out/<name>/`).
    pub name: String,
    /// The resolved `lc` section.
    pub lc: Lc,
    /// The full design when the file has a `collimator`.
    pub design: Option<Design>,
    /// Mesh settings (used for the collimator).
    pub mesh: MeshSettings,
}

impl LcDesign {
    /// From a validated design; it must have an `lc` section.
    pub fn from_design(d: &Design) -> Result<LcDesign, crate::Error> {
        let lc = d.lc.clone().ok_or_else(|| DesignError::OutOfRange {
            field: "lc".into(),
            value: "(absent)".into(),
            limit: "the design has no lc section; add \"lc\": {} for the default film".into(),
        })?;
        Ok(LcDesign {
            name: d.name.clone(),
            lc,
            design: Some(d.clone()),
            mesh: d.mesh.clone(),
        })
    }
}

/// A design file without a collimator, as `soller lc` accepts it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LcOnlyFile {
    /// Design name.
    pub name: String,
    /// Must be absent or `null` in this form.
    #[serde(default)]
    pub collimator: Option<()>,
    /// The film.
    pub lc: LcFile,
    /// Mesh settings (accepted for symmetry with full designs).
    #[serde(default)]
    pub mesh: Option<MeshFile>,
    /// Derived figures of a resolved file; ignored.
    #[serde(default)]
    pub derived: Option<serde_json::Map<String, Value>>,
}

#[derive(Deserialize)]
struct Probe {
    #[serde(default)]
    collimator: Option<serde::de::IgnoredAny>,
}

/// Parses a design for `soller lc` from JSON text (see the module docs); `file` names the
/// source in messages.
pub fn parse_lc_design(json: &str, file: &str) -> Result<LcDesign, crate::Error> {
    let has_collimator = serde_json::from_str::<Probe>(json)
        .map(|p| p.collimator.is_some())
        // Malformed JSON: let the full parser report it with line and column.
        .unwrap_or(true);
    if has_collimator {
        let d = crate::design::resolve(&crate::design::parse_file(json, file)?)?;
        return LcDesign::from_design(&d);
    }
    let raw: LcOnlyFile = crate::design::parse_json(json, file)?;
    crate::design::check_name(&raw.name)?;
    let mut mesh = MeshSettings::default();
    if let Some(t) = raw.mesh.as_ref().and_then(|m| m.chord_tolerance.as_ref()) {
        mesh.chord_tolerance = crate::units::parse_positive_length("mesh.chord_tolerance", &t.0)?;
    }
    Ok(LcDesign {
        name: raw.name,
        lc: design::resolve(&raw.lc)?,
        design: None,
        mesh,
    })
}

/// Reads a design for `soller lc`: with or without a collimator (see the module docs).
pub fn load_lc_design(path: &Path) -> Result<LcDesign, crate::Error> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
        file: file.clone(),
        source,
    })?;
    parse_lc_design(&text, &file)
}

/// Relative tolerance of the film-volume check.
pub const VOLUME_REL_TOL: f64 = 1e-9;

/// File names written by [`write_lc`].
pub const FILES: [&str; 10] = [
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

struct Staged {
    file: AtomicFile,
    digest: Option<(u64, String)>,
    format: &'static str,
    unit: &'static str,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> crate::output::OutputError + '_ {
    move |source| crate::output::OutputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Stages a file written front to back, hashing it on the way.
fn stage_with<F>(
    dir: &Path,
    name: &str,
    format: &'static str,
    unit: &'static str,
    write: F,
) -> Result<Staged, crate::Error>
where
    F: FnOnce(&mut HashingWriter<BufWriter<&std::fs::File>>) -> Result<(), crate::Error>,
{
    let path = dir.join(name);
    let file = AtomicFile::create(&path)?;
    let digest = {
        let mut w = HashingWriter::new(BufWriter::with_capacity(1 << 20, file.file()));
        write(&mut w)?;
        w.flush().map_err(io_err(&path))?;
        let (_, bytes, sha) = w.finish();
        (bytes, sha)
    };
    Ok(Staged {
        file,
        digest: Some(digest),
        format,
        unit,
    })
}

fn stage_bytes(
    dir: &Path,
    name: &str,
    format: &'static str,
    unit: &'static str,
    bytes: &[u8],
) -> Result<Staged, crate::Error> {
    let path = dir.join(name);
    stage_with(dir, name, format, unit, |w| {
        w.write_all(bytes).map_err(io_err(&path))?;
        Ok(())
    })
}

fn pretty(v: &Value) -> Vec<u8> {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_else(|_| "{}".into());
    s.push('\n');
    s.into_bytes()
}

/// Writes every LC output of a design that has an `lc` section into `out_dir` (for
/// `soller build`); returns the summary object (files with sizes and SHA-256, counts, checks).
pub fn write_lc_outputs(
    design: &Design,
    out_dir: &Path,
    pixels: usize,
) -> Result<Value, crate::Error> {
    write_lc(&LcDesign::from_design(design)?, out_dir, pixels)
}

/// Writes every LC output (see [`FILES`]) into `out_dir`, creating it. The film mesh is
/// checked (closed, oriented, manifold, genus = slits, volume = film area × thickness to
/// 1e-9) before anything is committed; every file is written to a temporary file and renamed
/// into place only when all are complete. Returns the summary object.
pub fn write_lc(d: &LcDesign, out_dir: &Path, pixels: usize) -> Result<Value, crate::Error> {
    if pixels == 0 || pixels > transport::MAX_PIXELS {
        return Err(DesignError::OutOfRange {
            field: "--pixels".into(),
            value: pixels.to_string(),
            limit: format!(
                "must be between 1 and {} pixels per side",
                transport::MAX_PIXELS
            ),
        }
        .into());
    }
    let lc = &d.lc;
    let plate = match &d.design {
        Some(full) => Some(Plate::new(crate::build::plate_spec(full)?)?),
        None => None,
    };
    let sheet = cut::Sheet::new(lc);
    let ms = fibres::measurements(lc, &sheet);
    let film = mesh::film_mesh(&sheet, lc.thickness)?;
    let report = check_mesh(&film);
    let analytic_volume = lc.film_area() * lc.thickness;
    report.verify(&Expect {
        genus: Some(lc.slits() as i64),
        volume_mm3: Some(analytic_volume),
        volume_rel_tol: VOLUME_REL_TOL,
    })?;
    let t = transport::transport(lc, &ms, pixels);

    output::create_dir(out_dir)?;
    let dir = out_dir;
    let mut staged: Vec<(&str, Staged)> = Vec::new();
    let svg = cutfile::cut_svg(&sheet, &d.name);
    staged.push((
        "lc_cut.svg",
        stage_bytes(dir, "lc_cut.svg", "SVG cut paths", "mm", svg.as_bytes())?,
    ));
    let dxf = cutfile::cut_dxf(&sheet)?;
    staged.push((
        "lc_cut.dxf",
        stage_bytes(dir, "lc_cut.dxf", "DXF R2000 cut paths", "mm", &dxf)?,
    ));
    let stl_path = dir.join("lc.stl");
    staged.push((
        "lc.stl",
        stage_with(dir, "lc.stl", "binary STL", "mm, Z up", |w| {
            let mut stl = StlWriter::with_path(w, stl_path.display().to_string());
            film.replay(&mut stl)?;
            Ok(())
        })?,
    ));
    {
        let path = dir.join("lc.glb");
        let file = AtomicFile::create(&path)?;
        {
            let a = BufWriter::new(file.file());
            let b = BufWriter::new(file.reopen()?);
            let mut glb = GlbWriter::new(a, b, "lc film").with_path(path.display().to_string());
            film.replay(&mut glb)?;
            let (mut a, mut b) = glb.into_inner();
            a.flush().map_err(io_err(&path))?;
            b.flush().map_err(io_err(&path))?;
        }
        staged.push((
            "lc.glb",
            Staged {
                file,
                digest: None,
                format: "glTF 2.0 binary (GLB)",
                unit: "m, +Y up",
            },
        ));
    }
    let csv = fibres::to_csv(&ms);
    staged.push((
        "fibres.csv",
        stage_bytes(dir, "fibres.csv", "CSV", "mm, deg", csv.as_bytes())?,
    ));
    staged.push((
        "fibres.json",
        stage_bytes(
            dir,
            "fibres.json",
            "JSON",
            "mm, deg",
            &pretty(&fibres::to_json(lc, &ms)),
        )?,
    ));
    let mtx_path = dir.join("transport.mtx");
    staged.push((
        "transport.mtx",
        stage_with(
            dir,
            "transport.mtx",
            "Matrix Market coordinate real general",
            "dimensionless weights",
            |w| {
                transport::write_mtx(&t, lc, w).map_err(io_err(&mtx_path))?;
                Ok(())
            },
        )?,
    ));
    let tjson = transport::header_json(&t, lc);
    staged.push((
        "transport.json",
        stage_bytes(dir, "transport.json", "JSON", "mm", &pretty(&tjson))?,
    ));
    let radon = svg::radon_svg(&ms, lc.sensing_side / 2.0, &d.name);
    staged.push((
        "radon_sampling.svg",
        stage_bytes(
            dir,
            "radon_sampling.svg",
            "SVG plot",
            "theta deg, s mm",
            radon.as_bytes(),
        )?,
    ));
    let asm_path = dir.join("assembly.glb");
    staged.push((
        "assembly.glb",
        stage_with(
            dir,
            "assembly.glb",
            "glTF 2.0 binary (GLB), multi-node scene",
            "m, +Y up",
            |w| {
                assembly::write_assembly(
                    lc,
                    &film,
                    plate.as_ref(),
                    w,
                    &asm_path.display().to_string(),
                )?;
                Ok(())
            },
        )?,
    ));

    let mut files = Vec::new();
    for (name, s) in staged {
        s.file.commit()?;
        let (bytes, sha256) = match s.digest {
            Some(d) => d,
            None => output::file_digest(&dir.join(name))?,
        };
        files.push(FileEntry {
            path: name.to_string(),
            bytes,
            sha256,
            format: s.format,
            unit: s.unit,
        });
    }

    let sums = t.row_sums();
    let (lo, hi) = sums
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mut nodes = Vec::new();
    if plate.is_some() {
        nodes.push("collimator".to_string());
    }
    for (i, l) in lc.layers.iter().enumerate() {
        nodes.push(format!("lc layer {}: {}", i, l.name));
    }
    Ok(json!({
        "name": d.name,
        "generator": format!("soller {}", env!("CARGO_PKG_VERSION")),
        "model": "reconstruction of the LC edge apertures (lc-edge-apertures.md): every dimension is a parameter of the lc section",
        "units": {"length": "mm", "area": "mm2", "volume": "mm3", "angle": "deg", "attenuation": "1/mm"},
        "lc": serde_json::to_value(lc.to_file()).unwrap_or(Value::Null),
        "pitch_mm": lc.pitch(),
        "film_side_mm": lc.film_side(),
        "film_area_mm2": lc.film_area(),
        "counts": {
            "edges": 4,
            "apertures": lc.apertures(),
            "fibres": lc.fibres(),
            "measurements": ms.len(),
            "slits": lc.slits(),
            "layers": lc.layers.len(),
        },
        "film_mesh": {
            "triangles": report.triangles,
            "vertices": report.vertices,
            "genus": report.genus,
            "volume_mm3": report.volume_mm3,
            "analytic_volume_mm3": analytic_volume,
            "volume_rel_error": (report.volume_mm3 - analytic_volume).abs() / analytic_volume,
            "checks": "watertight, 2-manifold, oriented outward, genus = slits, volume: ok",
        },
        "transport": {
            "shape": [t.rows, t.cols()],
            "nnz": t.nnz(),
            "pixels": pixels,
            "pixel_size_mm": t.pixel_size,
            "row_sum_min": lo,
            "row_sum_max": hi,
        },
        "assembly": {"nodes": nodes},
        "files": files,
    }))
}
