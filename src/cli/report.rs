//! `soller report DESIGN.json [--out DIR] [--template T]`: the design report
//! (`report.html`, `report.md`, `figures/*.svg`) without building meshes.

use std::path::PathBuf;

use crate::report::{self, Templates};

/// Arguments of `soller report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The design file (JSON).
    pub design: PathBuf,
    /// Output folder [default: out/<design name>/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Template folder (with report.html.j2 and/or report.md.j2) or one template file
    /// (*.html.j2 or *.md.j2) replacing the built-in one.
    #[arg(long, value_name = "T")]
    pub template: Option<PathBuf>,
    /// Print the written files as JSON (`{"files": [...]}`) instead of one line each.
    #[arg(long)]
    pub json: bool,
}

/// Runs `soller report`.
pub fn run(args: &ReportArgs) -> Result<u8, crate::Error> {
    let design = crate::design::load(&args.design)?;
    let out_dir = super::out_dir(args.out.as_ref(), &design.name)?;
    let templates = match &args.template {
        Some(t) => Templates::from_path(t)?,
        None => Templates::default(),
    };
    let paths = report::write_report_with(&design, &out_dir, &templates)?;
    if args.json {
        let files: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        let text = serde_json::to_string_pretty(&serde_json::json!({ "files": files })).map_err(
            |source| crate::build::BuildError::Json {
                what: "the file list",
                source,
            },
        )?;
        super::print_bytes(format!("{text}\n").as_bytes())?;
        return Ok(0);
    }
    for p in paths {
        println!("wrote {}", p.display());
    }
    Ok(0)
}
