//! `soller lc DESIGN.json [--out DIR] [--pixels N] [--json]`: the LC film's fabrication
//! files, fibre layout, Radon sampling, light-transport matrix and camera stack.
//!
//! The design may be a full design with an `lc` section or a file with only `name` and `lc`
//! (see [`crate::design::lc_only::load_lc_design`]). Writes the files listed in
//! [`crate::build::lc::FILES`] and `lc_summary.json` into the output folder.

use std::path::PathBuf;

/// Arguments of `soller lc`.
#[derive(Debug, clap::Args)]
pub struct LcArgs {
    /// The design file (JSON) with an `lc` section; `collimator` is optional here.
    pub design: PathBuf,
    /// Output folder [default: out/<design name>/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Image grid of the transport matrix: N × N pixels over the sensing area.
    #[arg(long, value_name = "N", default_value_t = crate::lc::transport::DEFAULT_PIXELS)]
    pub pixels: usize,
    /// Print the summary as JSON instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

/// Runs `soller lc`.
pub fn run(args: &LcArgs) -> Result<u8, crate::Error> {
    let d = crate::design::load_lc_design(&args.design)?;
    let out_dir = super::out_dir(args.out.as_ref(), &d.name)?;
    let start = std::time::Instant::now();
    let outputs = {
        let progress = crate::build::Progress::on_terminal();
        let _line = progress.stage("LC film: light transport, cut, figures");
        crate::build::build_lc(&d, &out_dir, args.pixels)?
    };
    let summary = &outputs.summary;
    let summary_path = out_dir.join("lc_summary.json");
    if args.json {
        let text = crate::build::json_bytes("lc_summary.json", summary)?;
        super::print_bytes(&text)?;
        return Ok(0);
    }
    let c = &summary.counts;
    let lc = &d.lc;
    println!("design        {}", d.name);
    println!(
        "film          {} mm square ({} mm sensing area), {} mm thick, {} layer(s)",
        lc.film_side(),
        lc.sensing_side,
        lc.thickness,
        lc.layers.len()
    );
    println!(
        "apertures     {} ({} per edge, pitch {} mm, neck {} mm, chamber depth {} mm)",
        c.apertures,
        lc.apertures_per_edge,
        lc.pitch(),
        lc.neck_width,
        lc.chamber_depth
    );
    println!(
        "fibres        {} ({} per aperture, {} mm)",
        c.fibres, lc.fibres_per_aperture, lc.fibre_diameter
    );
    println!(
        "measurements  {} ({} samples per fibre)",
        c.measurements, lc.samples_per_fibre
    );
    println!("slits         {} (film genus)", c.slits);
    let t = &summary.transport;
    println!(
        "transport     {} x {} ({}x{} pixels), {} non-zeros",
        t.shape[0], t.shape[1], args.pixels, args.pixels, t.nnz
    );
    let m = &summary.film_mesh;
    println!(
        "checks        film watertight, oriented, genus {}, volume {:.6} mm³ (analytic {:.6} mm³)",
        m.genus.map_or("undefined".to_string(), |g| g.to_string()),
        m.volume_mm3,
        m.analytic_volume_mm3
    );
    for f in &summary.files {
        println!(
            "wrote         {} ({} bytes, {})",
            out_dir.join(&f.path).display(),
            f.bytes,
            f.unit
        );
    }
    println!("wrote         {}", summary_path.display());
    println!("time          {:.3} s", start.elapsed().as_secs_f64());
    Ok(0)
}
