//! `soller optics`: every optical figure of a collimator (Eq. 1–6, diffraction, pinhole
//! comparison), as a table or one JSON object.
//!
//! Quantities are taken as text and parsed here with [`crate::units`], so that every error
//! is one line naming the flag, the value and the rule (clap's own value errors span several
//! lines).

use std::path::PathBuf;

use crate::optics::{self, HoleShape, OpticsInput, OpticsReport};
use crate::units;
use crate::wave::WallIndex;

/// Hole shape flag values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HoleArg {
    /// Square holes on a square lattice (the paper's).
    Square,
    /// Hexagonal holes on a hexagonal lattice (honeycomb).
    Hexagon,
    /// Round holes on a square lattice.
    Circle,
}

impl From<HoleArg> for HoleShape {
    fn from(h: HoleArg) -> Self {
        match h {
            HoleArg::Square => HoleShape::Square,
            HoleArg::Hexagon => HoleShape::Hexagon,
            HoleArg::Circle => HoleShape::Circle,
        }
    }
}

/// Arguments of `soller optics`.
#[derive(Debug, clap::Args)]
pub struct OpticsArgs {
    /// Design file (JSON) to evaluate; --height, --pitch, --wall, --bend-radius, --width and
    /// --hole given as well replace the design's resolved values (α is recomputed by Eq. 1).
    #[arg(long, value_name = "FILE")]
    pub design: Option<PathBuf>,
    /// Collimator height H, with unit (e.g. "6 mm").
    #[arg(
        long,
        value_name = "LENGTH",
        required_unless_present = "design",
        allow_hyphen_values = true
    )]
    pub height: Option<String>,
    /// Hole pitch w = hole + wall, with unit (e.g. "1.6 mm").
    #[arg(
        long,
        value_name = "LENGTH",
        required_unless_present = "design",
        allow_hyphen_values = true
    )]
    pub pitch: Option<String>,
    /// Wall thickness g, with unit (e.g. "800 um").
    #[arg(
        long,
        value_name = "LENGTH",
        required_unless_present = "design",
        allow_hyphen_values = true
    )]
    pub wall: Option<String>,
    /// Signed bend radius of the LC side: positive convex, negative concave (e.g. "-150 mm").
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub bend_radius: Option<String>,
    /// Width W of the plate along the bend, for β = W·κ (Eq. 2).
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub width: Option<String>,
    /// Hole shape [default: square].
    #[arg(long, value_enum)]
    pub hole: Option<HoleArg>,
    /// Wavelength for the diffraction check; repeatable [default: 450 nm, 550 nm, 650 nm].
    #[arg(long = "wavelength", value_name = "LENGTH", allow_hyphen_values = true)]
    pub wavelengths: Vec<String>,
    /// Emitter distance from the LC plane for the blur table; repeatable [default: 3 cm, 13 cm].
    #[arg(long = "distance", value_name = "LENGTH", allow_hyphen_values = true)]
    pub distances: Vec<String>,
    /// Complex refractive index of the walls for the wave model, n+κi [default: the design's
    /// optics.wall_index, else 1.5+0.05i, black resin].
    #[arg(long, value_name = "N+Ki", allow_hyphen_values = true)]
    pub wall_index: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also tabulate α against curvature (Fig. 9) for this height, H/20 and H/800 at the
    /// design's flat α.
    #[arg(long)]
    pub sweep_bend: bool,
}

/// A positive length within the documented range of its kind (docs/design-format.md,
/// "Length ranges"): wavelengths 1 nm … 1 mm, distances up to 10¹² mm, every plate length
/// 1 nm … 10 m. `field` names the flag or design key; its name picks the kind.
pub(crate) fn ranged_length(field: &str, s: &str) -> Result<f64, crate::Error> {
    use crate::model::{MAX_DISTANCE, MAX_PLATE_LENGTH, MAX_WAVELENGTH, MIN_LENGTH};
    let mm = units::parse_positive_length(field, s)?;
    let max = if field.contains("wavelength") {
        MAX_WAVELENGTH
    } else if field.contains("distance") {
        MAX_DISTANCE
    } else {
        MAX_PLATE_LENGTH
    };
    Ok(crate::model::check_length_range(
        field, s, mm, MIN_LENGTH, max,
    )?)
}

/// Parses repeated length flags, or returns `None` when none was given.
pub(crate) fn parse_list(flag: &str, values: &[String]) -> Result<Option<Vec<f64>>, crate::Error> {
    if values.is_empty() {
        return Ok(None);
    }
    let v = values
        .iter()
        .map(|s| ranged_length(flag, s))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Some(v))
}

/// Parses an optional positive length flag (a plate length: 1 nm … 10 m).
pub(crate) fn opt_positive(flag: &str, v: &Option<String>) -> Result<Option<f64>, crate::Error> {
    v.as_ref().map(|s| ranged_length(flag, s)).transpose()
}

/// Parses an optional bend-radius flag (|r| ≤ 10¹² mm).
pub(crate) fn opt_radius(flag: &str, v: &Option<String>) -> Result<Option<f64>, crate::Error> {
    use crate::model::MAX_BEND_RADIUS;
    let Some(s) = v else {
        return Ok(None);
    };
    let r = units::parse_nonzero_length(flag, s)?;
    if r.abs() > MAX_BEND_RADIUS {
        return Err(crate::model::InputError::new(
            flag,
            s.trim(),
            format!(
                "|bend radius| must be at most {}; omit it for a flat plate",
                units::format_length(MAX_BEND_RADIUS)
            ),
        )
        .into());
    }
    Ok(Some(r))
}

/// Prints a report as JSON (one object) or as the table.
pub(crate) fn print_report<T: serde::Serialize>(
    value: &T,
    table: impl FnOnce() -> String,
    json: bool,
) -> Result<(), crate::Error> {
    if json {
        let s =
            serde_json::to_string_pretty(value).map_err(|e| optics::OpticsError::NotFinite {
                what: format!("report ({e})"),
            })?;
        println!("{s}");
    } else {
        print!("{}", table());
    }
    Ok(())
}

/// Names the flag in an optics error: `flag` for errors about the bend, the flag of the
/// quantity for range errors.
pub(crate) fn bend_context(
    e: optics::OpticsError,
    flag: &str,
    given: &Option<String>,
) -> crate::Error {
    match (&e, given) {
        (
            optics::OpticsError::BadBend { .. } | optics::OpticsError::HoleTooWideForBend { .. },
            Some(v),
        ) => crate::model::InputError {
            field: flag.to_string(),
            value: v.trim().to_string(),
            limit: e.to_string(),
        }
        .into(),
        (
            optics::OpticsError::InvalidInput {
                field,
                value,
                limit,
            },
            _,
        ) => {
            let flag = match field.as_str() {
                "distance" => "--distance",
                "wavelength" => "--wavelength",
                "width" => "--width",
                "height" => "--height",
                "pitch" => "--pitch",
                "wall" => "--wall",
                "hole" => "--pitch",
                "wall_index" => "--wall-index",
                other => other,
            };
            crate::model::InputError {
                field: flag.to_string(),
                value: value.clone(),
                limit: limit.clone(),
            }
            .into()
        }
        _ => e.into(),
    }
}

/// Builds the report `soller optics` prints.
pub fn report_for_args(args: &OpticsArgs) -> Result<OpticsReport, crate::Error> {
    let wavelengths = parse_list("--wavelength", &args.wavelengths)?;
    let distances = parse_list("--distance", &args.distances)?;
    let wall_index = parse_wall_index(&args.wall_index)?;
    if let Some(path) = &args.design {
        let d = crate::design::load(path)?;
        let mut input = optics::input_for(&d.collimator, &d.optics);
        if let Some(v) = opt_positive("--height", &args.height)? {
            input.height = v;
        }
        if let Some(v) = opt_positive("--pitch", &args.pitch)? {
            input.pitch = v;
        }
        if let Some(v) = opt_positive("--wall", &args.wall)? {
            input.wall = v;
        }
        if let Some(v) = opt_radius("--bend-radius", &args.bend_radius)? {
            input.bend_radius = Some(v);
        }
        if let Some(v) = opt_positive("--width", &args.width)? {
            input.width = Some(v);
        }
        if let Some(h) = args.hole {
            input.hole = h.into();
        }
        check_wall_below_pitch(args, input.wall, input.pitch)?;
        if let Some(w) = wavelengths {
            input.wavelengths = w;
        }
        if let Some(ds) = distances {
            input.distances = ds;
        }
        let wall = wall_index.unwrap_or(d.optics.wall_index);
        return optics::report_with_wall(&input, wall)
            .map_err(|e| bend_context(e, "--bend-radius", &args.bend_radius));
    }
    let req = |flag: &str, v: &Option<String>| -> Result<f64, crate::Error> {
        match v {
            Some(s) => ranged_length(flag, s),
            None => {
                Err(crate::design::DesignError::Incomplete(format!("{flag} is required")).into())
            }
        }
    };
    let height = req("--height", &args.height)?;
    let pitch = req("--pitch", &args.pitch)?;
    let wall = req("--wall", &args.wall)?;
    check_wall_below_pitch(args, wall, pitch)?;
    let input = OpticsInput {
        height,
        pitch,
        wall,
        bend_radius: opt_radius("--bend-radius", &args.bend_radius)?,
        width: opt_positive("--width", &args.width)?,
        hole: args.hole.unwrap_or(HoleArg::Square).into(),
        wavelengths: wavelengths.unwrap_or_else(|| optics::DEFAULT_WAVELENGTHS.to_vec()),
        distances: distances.unwrap_or_else(|| optics::DEFAULT_DISTANCES.to_vec()),
    };
    optics::report_with_wall(&input, wall_index.unwrap_or(WallIndex::BLACK_RESIN))
        .map_err(|e| bend_context(e, "--bend-radius", &args.bend_radius))
}

/// Refuses g ≥ w, naming the flag that was given (or the design's value).
fn check_wall_below_pitch(args: &OpticsArgs, wall: f64, pitch: f64) -> Result<(), crate::Error> {
    if wall < pitch {
        return Ok(());
    }
    let (field, value) = match (&args.wall, &args.pitch) {
        (Some(g), _) => ("--wall", g.trim().to_string()),
        (None, Some(w)) => ("--pitch", w.trim().to_string()),
        (None, None) => ("collimator.wall", units::format_length(wall)),
    };
    let limit = if field == "--pitch" {
        format!(
            "must be more than the wall = {}",
            units::format_length(wall)
        )
    } else {
        let of = if args.pitch.is_some() || args.design.is_none() {
            "--pitch"
        } else {
            "the design's pitch"
        };
        format!("must be less than {of} = {}", units::format_length(pitch))
    };
    Err(crate::model::InputError {
        field: field.into(),
        value,
        limit,
    }
    .into())
}

/// Parses an optional `--wall-index` flag.
pub(crate) fn parse_wall_index(v: &Option<String>) -> Result<Option<WallIndex>, crate::Error> {
    Ok(v.as_ref()
        .map(|s| WallIndex::parse("--wall-index", s))
        .transpose()?)
}

/// The radiation figures of `--design`'s `radiation` section for the collimator the optics
/// report describes (the design's, or the flags' overrides); `None` without one.
pub fn radiation_for_args(
    args: &OpticsArgs,
    r: &OpticsReport,
) -> Result<Option<crate::radiation::RadiationReport>, crate::Error> {
    let Some(path) = &args.design else {
        return Ok(None);
    };
    let Some(settings) = crate::design::load(path)?.radiation else {
        return Ok(None);
    };
    let i = &r.inputs;
    if i.hole_shape == HoleShape::Circle {
        return Err(crate::model::InputError::new(
            "--hole",
            "circle",
            "the radiation figures need square or hexagonal holes (no round-hole lattice)",
        )
        .into());
    }
    let g = crate::radiation::Geometry {
        length_mm: i.height_mm,
        hole_mm: i.hole_mm,
        septa_mm: i.wall_mm,
        hexagonal: i.hole_shape == HoleShape::Hexagon,
    };
    let field = if args.height.is_some() {
        "--height"
    } else {
        "collimator.height"
    };
    crate::design::resolve::radiation::check(&settings, &g, field)?;
    Ok(Some(
        crate::evaluate::radiation(&settings, &g).map_err(crate::evaluate::EvaluateError::from)?,
    ))
}

/// Runs `soller optics`; returns the exit code on success.
pub fn run(args: &OpticsArgs) -> Result<u8, crate::Error> {
    let r = report_for_args(args)?;
    if !args.sweep_bend {
        let rad = radiation_for_args(args, &r)?;
        if args.json {
            let not_finite = |e: serde_json::Error| optics::OpticsError::NotFinite {
                what: format!("report ({e})"),
            };
            let v = crate::evaluate::optics_json(&r, rad.as_ref()).map_err(not_finite)?;
            println!("{}", serde_json::to_string_pretty(&v).map_err(not_finite)?);
        } else {
            print!("{}", optics::render_table(&r));
            if let Some(rad) = &rad {
                println!();
                print!("{}", crate::radiation::render_table(rad));
            }
        }
        return Ok(0);
    }
    let i = &r.inputs;
    let heights = optics::sweep_heights(i.height_mm);
    let kappa = i.bend_radius_mm.map_or(0.0, |r| 1.0 / r);
    let kmax = optics::sweep_kappa_max(kappa, i.width_mm);
    let rows = optics::bend_sweep(r.alpha_flat_deg.to_radians(), &heights, kmax, 16);
    if args.json {
        let not_finite = |e: serde_json::Error| optics::OpticsError::NotFinite {
            what: format!("report ({e})"),
        };
        let mut v = serde_json::to_value(&r).map_err(not_finite)?;
        v["bend_sweep"] = serde_json::json!({
            "alpha_flat_deg": r.alpha_flat_deg,
            "heights_mm": heights,
            "rows": rows,
            "equation": "Eq. 1 with a = H·tan(α₀/2) per height",
        });
        println!("{}", serde_json::to_string_pretty(&v).map_err(not_finite)?);
        return Ok(0);
    }
    println!("{}", optics::render_table(&r));
    println!();
    println!(
        "α against curvature (Fig. 9), flat α₀ = {:.4}°, Eq. 1 with a = H·tan(α₀/2):",
        r.alpha_flat_deg
    );
    let mut head = format!("{:>14}", "κ (1/mm)");
    for h in heights {
        head.push_str(&format!(
            "  {:>22}",
            format!("H = {}", units::format_length(h))
        ));
    }
    println!("{head}");
    for row in rows {
        let mut line = format!("{:>14.6}", row.curvature_per_mm);
        for (a, q) in row.alpha_deg.iter().zip(&row.ratio) {
            let cell = match (a, q) {
                (Some(a), Some(q)) => format!("{a:.4}° ({:+.3} %)", (q - 1.0) * 100.0),
                _ => "no solution".to_string(),
            };
            line.push_str(&format!("  {cell:>22}"));
        }
        println!("{line}");
    }
    Ok(0)
}
