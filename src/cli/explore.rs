//! `soller explore DESIGN.json --vary "pitch=1 mm:3 mm:11" [--vary …] [--solve DIM] [--out DIR]
//! [--json]`: the design's closed-form figures over a grid of one to three varied
//! dimensions, with fabrication verdicts and the Pareto front of L against blur. Writes
//! `explore.csv`, `explore.json`, `explore.html` and one resolved design file per Pareto point
//! (`pareto/NNNNN.json`, at most [`MAX_RECIPES`]), all staged together.

use std::path::PathBuf;

use crate::build::{Kind, write_files};
use crate::explore::{self, Dim, ExploreError, Spec};
use crate::report::explore::{Recipe, explore_html};

/// Most Pareto points that get a design file.
pub const MAX_RECIPES: usize = 50;

/// Arguments of `soller explore`.
#[derive(Debug, clap::Args)]
pub struct ExploreArgs {
    /// The design file (JSON).
    pub design: PathBuf,
    /// A varied dimension: NAME=START:STOP:COUNT[:log] with NAME one of alpha, height,
    /// pitch, wall, bend_radius, wavelength (e.g. "pitch=1 mm:3 mm:11",
    /// "pitch=10 um:1 mm:21:log"); one to three times.
    #[arg(
        long,
        value_name = "RANGE",
        allow_hyphen_values = true,
        required = true
    )]
    pub vary: Vec<String>,
    /// The dimension solved from α at each point (height, pitch or wall) [default: the one
    /// the design leaves out, if it gives alpha].
    #[arg(long, value_name = "DIM")]
    pub solve: Option<String>,
    /// Output folder [default: out/<design name>/explore/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Print explore.json to stdout.
    #[arg(long)]
    pub json: bool,
}

fn to_error(e: ExploreError) -> crate::Error {
    match e {
        ExploreError::Input(i) => crate::Error::Input(i),
        ExploreError::Wave(w) => crate::Error::Wave(w),
        ExploreError::Optics(o) => crate::Error::Optics(*o),
        ExploreError::Io(source) => crate::build::StageError::Io {
            path: "explore.csv".into(),
            source,
        }
        .into(),
    }
}

/// The explored design's JSON serialisation, or a stage error naming the file.
fn json_bytes(path: &str, v: &impl serde::Serialize) -> Result<Vec<u8>, crate::Error> {
    let mut b = serde_json::to_vec_pretty(v).map_err(|e| crate::build::StageError::Io {
        path: path.into(),
        source: std::io::Error::other(e),
    })?;
    b.push(b'\n');
    Ok(b)
}

/// Runs `soller explore`.
pub fn run(args: &ExploreArgs) -> Result<u8, crate::Error> {
    let file = crate::design::load_file(&args.design)?;
    let design = crate::design::resolve(&file)?;
    let spec = spec(&file, &design, args)?;
    let e = explore::explore(&spec).map_err(to_error)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&design.name).join("explore"));
    let mut files = Vec::new();
    let mut recipes = Vec::new();
    for r in e.rows.iter().filter(|r| r.pareto).take(MAX_RECIPES) {
        let mut d = design.clone();
        d.name = format!("{}-{:05}", design.name, r.index);
        d.collimator.height = r.height_mm;
        d.collimator.pitch = r.pitch_mm;
        d.collimator.wall = r.wall_mm;
        d.collimator.alpha_deg = r.alpha_deg;
        d.collimator.bend_radius = r.bend_radius_mm;
        if let Some(first) = d.optics.wavelengths.first_mut()
            && e.varied.iter().any(|v| v.name == "wavelength")
        {
            *first = r.wavelength_nm * 1e-6;
        }
        let rel = format!("pareto/{:05}.json", r.index);
        let v = d
            .resolved_json()
            .map_err(|err| crate::build::StageError::Io {
                path: rel.clone(),
                source: std::io::Error::other(err),
            })?;
        files.push((
            rel.clone(),
            json_bytes(&rel, &v)?,
            Kind {
                format: "JSON (design file)",
                unit: "units in every value",
            },
        ));
        let path = out_dir.join(&rel).display().to_string();
        recipes.push(Recipe {
            index: r.index,
            command: format!("soller build {path}"),
            design: path,
        });
    }
    let mut csv = Vec::new();
    explore::write_csv(&e, &mut csv).map_err(to_error)?;
    let json = json_bytes("explore.json", &e)?;
    let html = explore_html(
        &e,
        &design.name,
        &recipes,
        &format!("soller {}", env!("CARGO_PKG_VERSION")),
    );
    files.push((
        "explore.csv".into(),
        csv,
        Kind {
            format: "CSV",
            unit: "mm, deg, nm (in the column names)",
        },
    ));
    files.push((
        "explore.json".into(),
        json.clone(),
        Kind {
            format: "JSON",
            unit: "as named in each key",
        },
    ));
    files.push((
        "explore.html".into(),
        html.into_bytes(),
        Kind {
            format: "HTML (self-contained)",
            unit: "mm, deg",
        },
    ));
    let written = write_files(&out_dir, &files)?;
    if args.json {
        super::print_bytes(&json)?;
    } else {
        println!(
            "{} points: {} rows, {} skipped, {} pass fabrication, {} on the Pareto front",
            e.rows.len() + e.skipped.len(),
            e.rows.len(),
            e.skipped.len(),
            e.rows.iter().filter(|r| r.passes).count(),
            e.rows.iter().filter(|r| r.pareto).count()
        );
        let designs = written
            .iter()
            .filter(|f| f.path.starts_with("pareto/"))
            .count();
        for f in written.iter().filter(|f| !f.path.starts_with("pareto/")) {
            println!("wrote {}", out_dir.join(&f.path).display());
        }
        if designs > 0 {
            println!(
                "wrote {designs} design files of Pareto points in {}",
                out_dir.join("pareto").display()
            );
        }
    }
    Ok(0)
}

/// The grid `soller explore` sweeps for the design `file` (as written) resolved to
/// `design`, with the flags of `args` (its `design` path is not read). The Python package's
/// `Design.explore` calls this, then [`explore::explore`] or its distributed parts.
pub fn spec(
    file: &crate::design::DesignFile,
    design: &crate::design::Design,
    args: &ExploreArgs,
) -> Result<Spec, crate::Error> {
    let vary = args
        .vary
        .iter()
        .map(|s| explore::parse_range(s))
        .collect::<Result<Vec<_>, _>>()?;
    let c = &file.collimator;
    let solved = match &args.solve {
        Some(s) => {
            let d = Dim::parse("--solve", s, s)?;
            Some(d)
        }
        None if c.alpha.is_some() => {
            if c.height.is_none() {
                Some(Dim::Height)
            } else if c.pitch.is_none() {
                Some(Dim::Pitch)
            } else if c.wall.is_none() {
                Some(Dim::Wall)
            } else {
                None
            }
        }
        None => None,
    };
    let spec = Spec {
        collimator: design.collimator.clone(),
        optics: design.optics.clone(),
        process: design.process.clone(),
        two_photon: design.two_photon.unwrap_or_default(),
        chord_tolerance: design.mesh.chord_tolerance,
        solved,
        vary,
    };
    Ok(spec)
}

/// An exploration error as the command line reports it.
pub fn error(e: ExploreError) -> crate::Error {
    to_error(e)
}
