//! The LC film's outputs, staged with the rest of a build (`soller build` for a design with
//! an `lc` section) or alone (`soller lc`).
//!
//! The LC layer ([`crate::lc`]) computes the cut, the fibres, the transport matrix and the film
//! mesh; this module checks the film, encodes each output and stages it. Nothing is renamed
//! into place here: the caller commits the stage with everything else.

use std::io::{BufWriter, Write};

use crate::design::LcDesign;
use crate::design::resolved::lc_file;
use crate::geometry::{Plate, PlateSpec};
use crate::io::glb::GlbWriter;
use crate::io::lc_cut as cutfile;
use crate::io::radon_svg as svg;
use crate::io::stl::StlWriter;
use crate::lc::Lc;
use crate::lc::{cut, fibres, mesh, transport};
use crate::mesh::MeshError;
use crate::model::InputError;
use crate::validate::{Expect, check_mesh};

use super::assembly;
use super::stage::{Kind, Stage, StageError};
use super::summary::{
    AssemblySummary, FilmMeshSummary, LcCounts, LcSummary, LcUnits, TransportSummary,
};
use super::{BuildError, json_bytes};

/// Relative tolerance of the film-volume check.
pub const VOLUME_REL_TOL: f64 = 1e-9;

/// Image grid of the LC light-transport matrix written by `soller build` (`soller lc` takes
/// `--pixels`); the paper's reconstructions are 64 × 64.
pub const LC_PIXELS: usize = 64;

/// File names of the LC outputs, in the order they are staged (the evaluation's plan lists
/// the same names).
pub use crate::evaluate::plan::LC_FILES as FILES;

/// What the report shows of the LC: its two drawings and its counts.
#[derive(Debug, Clone)]
pub struct LcFigures {
    /// `lc_cut.svg`.
    pub cut_svg: String,
    /// `radon_sampling.svg`.
    pub radon_svg: String,
    /// The film's counts.
    pub counts: LcCounts,
}

/// What the LC outputs hand on: their summary and the figures the report inlines.
#[derive(Debug, Clone)]
pub struct LcOutputs {
    /// The summary (`lc_summary.json`, `summary.json`'s `lc`).
    pub summary: LcSummary,
    /// The drawings, as written, and the counts.
    pub figures: LcFigures,
}

fn counts(lc: &Lc, measurements: usize) -> LcCounts {
    LcCounts {
        edges: 4,
        apertures: lc.apertures(),
        fibres: lc.fibres(),
        measurements,
        slits: lc.slits(),
        layers: lc.layers.len(),
    }
}

/// The LC's drawings and counts, computed without writing anything (for `soller report`).
pub fn lc_figures(name: &str, lc: &Lc) -> LcFigures {
    let sheet = cut::Sheet::new(lc);
    let ms = fibres::measurements(lc, &sheet);
    LcFigures {
        cut_svg: cutfile::cut_svg(&sheet, name),
        radon_svg: svg::radon_svg(&ms, lc.sensing_side / 2.0, name),
        counts: counts(lc, ms.len()),
    }
}

/// Checks the film of `d` and stages every LC output (see [`FILES`]) into `stage`; returns
/// the summary and the inlined figures. The film mesh must be closed, oriented, manifold,
/// of genus = slits, with volume = film area × thickness to 1e-9, before anything is staged.
pub fn stage_lc(stage: &mut Stage, d: &LcDesign, pixels: usize) -> Result<LcOutputs, BuildError> {
    if pixels == 0 || pixels > transport::MAX_PIXELS {
        return Err(InputError::new(
            "--pixels",
            pixels.to_string(),
            format!(
                "must be between 1 and {} pixels per side",
                transport::MAX_PIXELS
            ),
        )
        .into());
    }
    let lc = &d.lc;
    let plate = match &d.design {
        Some(full) => Some(Plate::new(PlateSpec::new(&full.collimator, &full.mesh))?),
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
        min_edge_mm: None,
    })?;
    let t = transport::transport(lc, &ms, pixels);

    let mut files = Vec::new();
    let kind = |format, unit| Kind { format, unit };
    let cut_svg = cutfile::cut_svg(&sheet, &d.name);
    files.push(stage.write_bytes(
        "lc_cut.svg",
        kind("SVG cut paths", "mm"),
        cut_svg.as_bytes(),
    )?);
    let dxf = cutfile::cut_dxf(&sheet)?;
    files.push(stage.write_bytes("lc_cut.dxf", kind("DXF R2000 cut paths", "mm"), &dxf)?);
    let stl_path = stage.dir().join("lc.stl").display().to_string();
    files.push(stage.write_with(
        "lc.stl",
        kind("binary STL", "mm, Z up"),
        |w| -> Result<(), BuildError> {
            let mut stl = StlWriter::with_path(w, stl_path.clone());
            film.replay(&mut stl)?;
            Ok(())
        },
    )?);
    {
        let file = stage.open("lc.glb")?;
        let shown = file.target().display().to_string();
        {
            let a = BufWriter::new(file.file());
            let b = BufWriter::new(file.reopen()?);
            let mut glb = GlbWriter::new(a, b, "lc film").with_path(shown.clone());
            film.replay(&mut glb)?;
            let (mut a, mut b) = glb.into_inner();
            let io = |source| MeshError::Io {
                path: shown.clone(),
                source,
            };
            a.flush().map_err(io)?;
            b.flush().map_err(io)?;
        }
        files.push(stage.add(
            "lc.glb",
            file,
            None,
            kind("glTF 2.0 binary (GLB)", "m, +Y up"),
        )?);
    }
    let csv = fibres::to_csv(&ms);
    files.push(stage.write_bytes("fibres.csv", kind("CSV", "mm, deg"), csv.as_bytes())?);
    files.push(stage.write_bytes(
        "fibres.json",
        kind("JSON", "mm, deg"),
        &json_bytes("fibres.json", &fibres::to_json(lc, &ms))?,
    )?);
    let mtx_path = stage.dir().join("transport.mtx");
    files.push(stage.write_with(
        "transport.mtx",
        kind(
            "Matrix Market coordinate real general",
            "dimensionless weights",
        ),
        |w| {
            transport::write_mtx(&t, lc, w).map_err(|source| StageError::Io {
                path: mtx_path.display().to_string(),
                source,
            })
        },
    )?);
    files.push(stage.write_bytes(
        "transport.json",
        kind("JSON", "mm"),
        &json_bytes("transport.json", &transport::header_json(&t, lc))?,
    )?);
    let radon_svg = svg::radon_svg(&ms, lc.sensing_side / 2.0, &d.name);
    files.push(stage.write_bytes(
        "radon_sampling.svg",
        kind("SVG plot", "theta deg, s mm"),
        radon_svg.as_bytes(),
    )?);
    let asm_path = stage.dir().join("assembly.glb").display().to_string();
    files.push(stage.write_with(
        "assembly.glb",
        kind("glTF 2.0 binary (GLB), multi-node scene", "m, +Y up"),
        |w| -> Result<(), BuildError> {
            assembly::write_assembly(lc, &film, plate.as_ref(), w, &asm_path)?;
            Ok(())
        },
    )?);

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
    let summary = LcSummary {
        name: d.name.clone(),
        generator: format!("soller {}", env!("CARGO_PKG_VERSION")),
        model: "reconstruction of the LC edge apertures (lc-edge-apertures.md): every dimension is a parameter of the lc section",
        units: LcUnits {
            length: "mm",
            area: "mm2",
            volume: "mm3",
            angle: "deg",
            attenuation: "1/mm",
        },
        lc: lc_file(lc),
        pitch_mm: lc.pitch(),
        film_side_mm: lc.film_side(),
        film_area_mm2: lc.film_area(),
        counts: counts(lc, ms.len()),
        film_mesh: FilmMeshSummary {
            triangles: report.triangles,
            vertices: report.vertices,
            genus: report.genus,
            volume_mm3: report.volume_mm3,
            analytic_volume_mm3: analytic_volume,
            volume_rel_error: (report.volume_mm3 - analytic_volume).abs() / analytic_volume,
            checks: "watertight, 2-manifold, oriented outward, genus = slits, volume: ok",
        },
        transport: TransportSummary {
            shape: [t.rows, t.cols()],
            nnz: t.nnz(),
            pixels,
            pixel_size_mm: t.pixel_size,
            row_sum_min: lo,
            row_sum_max: hi,
        },
        assembly: AssemblySummary { nodes },
        files,
    };
    Ok(LcOutputs {
        figures: LcFigures {
            cut_svg,
            radon_svg,
            counts: summary.counts.clone(),
        },
        summary,
    })
}
