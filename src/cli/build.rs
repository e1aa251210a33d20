//! `soller build DESIGN.json [--out DIR] [--format stl,glb] [--json]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use crate::build::{BuildOptions, Format};

/// Arguments of `soller build`.
#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// The design file (JSON).
    pub design: PathBuf,
    /// Output folder [default: out/<design name>/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Formats to write, comma-separated: stl, glb, 3mf, step, gds, gwl.
    #[arg(long, default_value = "stl,glb,3mf,step")]
    pub format: String,
    /// Print summary.json to stdout instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip the design report (report.html, report.md).
    #[arg(long)]
    pub no_report: bool,
    /// Report template: a folder with report.html.j2 / report.md.j2, or one such file.
    #[arg(long, value_name = "PATH")]
    pub template: Option<PathBuf>,
}

/// Runs `soller build`.
pub fn run(args: &BuildArgs) -> Result<u8, crate::Error> {
    let formats = Format::parse_list(&args.format)?;
    let design = crate::design::load(&args.design)?;
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&design.name));
    let opts = BuildOptions {
        out_dir,
        formats,
        progress: !args.quiet && std::io::stderr().is_terminal(),
        report: !args.no_report,
        template: args.template.clone(),
    };
    let start = std::time::Instant::now();
    let outcome = crate::build::build(&design, &opts)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&outcome.summary).unwrap_or_default()
        );
        return Ok(0);
    }
    let s = &outcome.summary;
    println!("design     {}", design.name);
    if let Some(r) = &outcome.report {
        println!(
            "holes      {} (genus {})",
            outcome.holes,
            r.genus.map_or("undefined".into(), |g| g.to_string())
        );
        println!("triangles  {}", r.triangles);
        println!("vertices   {}", r.vertices);
        println!(
            "volume     {:.6} mm³ (analytic {:.6} mm³, relative error {:.1e})",
            r.volume_mm3,
            s["analytic_volume_mm3"].as_f64().unwrap_or(f64::NAN),
            s["volume_rel_error"].as_f64().unwrap_or(f64::NAN)
        );
        println!("checks     watertight, 2-manifold, oriented outward, genus = holes, volume: ok");
    } else {
        println!(
            "holes      {} (no mesh format requested: no mesh built)",
            outcome.holes
        );
    }
    if let Some(t) = s["two_photon"]["write_time_h"].as_f64() {
        println!(
            "two-photon {} blocks ({} interior, {} files), estimated write time {:.2} h",
            s["two_photon"]["blocks"],
            s["two_photon"]["interior_blocks"],
            s["two_photon"]["block_files"],
            t
        );
    }
    if let Some(files) = s["files"].as_array() {
        for f in files {
            println!(
                "wrote      {} ({} bytes, {})",
                outcome
                    .out_dir
                    .join(f["path"].as_str().unwrap_or(""))
                    .display(),
                f["bytes"],
                f["unit"].as_str().unwrap_or("")
            );
        }
    }
    println!(
        "wrote      {}",
        outcome.out_dir.join("summary.json").display()
    );
    println!("time       {:.3} s", start.elapsed().as_secs_f64());
    Ok(0)
}
