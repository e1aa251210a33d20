//! `soller psf DESIGN.json [--distance D] [--pixels N] [--window W] [--single] …`: simulates
//! the point-spread function by exact visibility and writes `psf.png` (16-bit grey),
//! `psf-profile.csv` and `psf.json`.

use std::path::PathBuf;

use crate::psf::{self, Mode, PsfOptions};
use crate::units;

/// Arguments of `soller psf`.
#[derive(Debug, clap::Args)]
pub struct PsfArgs {
    /// The design file (JSON).
    pub design: PathBuf,
    /// Emitter distance from the LC, with unit [default: the design's first distance].
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub distance: Option<String>,
    /// Image size in pixels per side.
    #[arg(long, default_value_t = 255)]
    pub pixels: usize,
    /// Full image width, with unit [default: 1.4 × Eq. 3's b].
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// One emitter above a hole centre instead of the cell average.
    #[arg(long)]
    pub single: bool,
    /// Emitter positions per axis for the sampled cell average [default: the exact
    /// autocorrelation on flat plates, an automatic count otherwise].
    #[arg(long)]
    pub phases: Option<usize>,
    /// Offset of the emitter's foot point from a hole centre along x, with unit.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub offset_x: Option<String>,
    /// Offset along y, with unit.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub offset_y: Option<String>,
    /// Samples of the line profile.
    #[arg(long, default_value_t = 2001)]
    pub profile_samples: usize,
    /// Output folder [default: out/<design name>/psf-<distance>/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Print psf.json to stdout.
    #[arg(long)]
    pub json: bool,
}

/// Runs `soller psf`.
pub fn run(args: &PsfArgs) -> Result<u8, crate::Error> {
    let design = crate::design::load(&args.design)?;
    let (p, distance) = simulate(&design, args)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(&design.name).join(format!(
            "psf-{}",
            units::length_to_string(distance).replace(' ', "")
        ))
    });
    let kind = |format| crate::build::Kind {
        format,
        unit: "mm (W/mm2 for irradiance)",
    };
    let files: Vec<(String, Vec<u8>, crate::build::Kind)> = p
        .files()?
        .into_iter()
        .map(|(name, bytes)| {
            let k = if name.ends_with(".png") {
                kind("PNG, 16-bit grey")
            } else if name.ends_with(".csv") {
                kind("CSV")
            } else {
                kind("JSON")
            };
            (name.to_string(), bytes, k)
        })
        .collect();
    crate::build::write_files(&out, &files)?;
    let paths: Vec<PathBuf> = files.iter().map(|(n, _, _)| out.join(n)).collect();
    if args.json {
        let json = files
            .iter()
            .find(|(n, _, _)| n == "psf.json")
            .map(|(_, b, _)| b.as_slice())
            .unwrap_or_default();
        super::print_bytes(json)?;
    } else {
        let s = &p.stats;
        println!(
            "design       {} at d = {}",
            s.design,
            units::format_length(s.distance_mm)
        );
        println!("mode         {}; {}", s.mode, s.method);
        println!(
            "support      {} along x, {} along y; Eq. 3 b = {} ({:+.2} pixels of {})",
            units::format_length(s.support_x_mm),
            units::format_length(s.support_y_mm),
            units::format_length(s.eq3_blur_diameter_mm),
            s.support_error_pixels,
            units::format_length(s.pixel_mm)
        );
        println!(
            "fraction     {} per axis (x), {} (y); Eq. 5 f = {}",
            units::sig(s.transmitted_fraction_x, 6),
            units::sig(s.transmitted_fraction_y, 6),
            units::sig(s.eq5_transmission_1d, 6)
        );
        println!(
            "light        {} of an open plane's, {} of an open b × b square's; Eq. 6 L = {}",
            units::sig(s.light_gathered_vs_open_plane, 6),
            units::sig(s.light_gathered_vs_open_support, 6),
            units::sig(s.eq6_light_gathering, 6)
        );
        match &s.approximation {
            Some(a) => println!("angular      {a}"),
            None => {
                println!("angular      geometric ray visibility (Eq. 1–6 hold at every wavelength)")
            }
        }
        if let Some(f) = s.wave_fwhm_at_distance_mm {
            println!(
                "wave FWHM    {} = 2·d·tan(FWHM/2) of the wave acceptance",
                units::format_length(f)
            );
        }
        if let Some(f) = &s.field {
            println!(
                "field        along the bend {} at the apex, {} at the edge (x = {}); across {} and {}; Eq. 3 b = {}",
                units::format_length(f.apex.support_u_mm),
                units::format_length(f.edge.support_u_mm),
                units::format_length(f.field_edge_mm),
                units::format_length(f.apex.support_v_mm),
                units::format_length(f.edge.support_v_mm),
                units::format_length(f.eq3_blur_diameter_mm)
            );
        }
        for n in s
            .notes
            .iter()
            .filter(|n| Some(*n) != s.approximation.as_ref())
        {
            println!("note         {n}");
        }
        for path in paths {
            println!("wrote        {}", path.display());
        }
    }
    Ok(0)
}

/// The PSF `soller psf` draws for `design` with the flags of `args` (its `design` path is not
/// read), and the emitter distance, mm. The Python package's `Design.psf` calls this.
pub fn simulate(
    design: &crate::design::Design,
    args: &PsfArgs,
) -> Result<(psf::Psf, f64), crate::Error> {
    let distance = match &args.distance {
        Some(s) => units::parse_positive_length("--distance", s)?,
        None => design.optics.distances.first().copied().unwrap_or(30.0),
    };
    let mut o = PsfOptions::new(distance);
    o.pixels = args.pixels;
    o.profile_samples = args.profile_samples;
    o.window = args
        .window
        .as_ref()
        .map(|s| units::parse_positive_length("--window", s))
        .transpose()?;
    let off = |flag: &str, v: &Option<String>| -> Result<f64, crate::Error> {
        Ok(v.as_ref()
            .map(|s| units::parse_length(flag, s))
            .transpose()?
            .unwrap_or(0.0))
    };
    o.offset = [
        off("--offset-x", &args.offset_x)?,
        off("--offset-y", &args.offset_y)?,
    ];
    o.mode = if args.single {
        Mode::Single
    } else {
        Mode::CellAverage {
            phases: args.phases,
        }
    };
    // The wave angular response when the design is not geometric (module doc of psf).
    o.angular = psf::angular_response(&design.collimator, &design.optics)?;
    let p = design.psf(&o).map_err(|e| match e {
        psf::PsfError::OutOfRange {
            field,
            value,
            limit,
        } if !field.starts_with("--") => psf::PsfError::OutOfRange {
            field: format!("--{}", field.replace(' ', "-")),
            value,
            limit,
        },
        other => other,
    })?;
    Ok((p, distance))
}
