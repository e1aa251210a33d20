//! `soller build DESIGN.json [--out DIR] [--format stl,glb] [--json]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use crate::build::{BuildOptions, Format};
use crate::camera::CameraOptions;
use crate::report::{ReportAttachment, Templates};

/// Arguments of `soller build`.
#[derive(Debug, clap::Args)]
pub struct BuildArgs {
    /// The design file (JSON).
    pub design: PathBuf,
    /// Output folder [default: out/<design name>/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Formats to write, comma-separated: stl, glb, 3mf, step (an instanced assembly of
    /// touching cell solids, opens in seconds), step-solid (one solid, for booleans and
    /// areas), gds (GDSII mask layout), gwl (two-photon write job), gate, nexus, mcstas
    /// (simulation exports of a design with a `radiation` section); `+step` adds STEP (any
    /// `+name` adds a format) to the defaults.
    #[arg(long, default_value = crate::build::DEFAULT_FORMATS)]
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
    /// Print the holes, triangles, vertices and every file's size, and write nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Write even when the files exceed the output limit (20 GB or the free space of the
    /// target file system, whichever is smaller).
    #[arg(long)]
    pub allow_large: bool,
    /// Skip the camera simulation (camera/) that a design with an `lc` section gets.
    #[arg(long)]
    pub no_camera: bool,
    /// Training images of the camera simulation.
    #[arg(long, value_name = "N", default_value_t = crate::camera::DEFAULT_TRAINING)]
    pub camera_train: usize,
    /// Reconstruction grid of the camera simulation, pixels per side.
    #[arg(long, value_name = "N", default_value_t = crate::camera::DEFAULT_PIXELS)]
    pub camera_pixels: usize,
    /// Lower the output limit to SIZE (e.g. "50 MB", "2 GB", "1500000 B"; decimal kB, MB, GB,
    /// TB or binary KiB, MiB, GiB): a larger build is refused before writing, exit code 2.
    /// `--allow-large` lifts every limit.
    #[arg(long, value_name = "SIZE")]
    pub max_output: Option<String>,
}

/// The camera simulation `soller build` runs: at the design's distances, unless `--no-camera`
/// or the design has no `lc` section.
pub fn camera_options(args: &BuildArgs, design: &crate::design::Design) -> Option<CameraOptions> {
    (!args.no_camera && design.lc.is_some()).then(|| CameraOptions {
        training: args.camera_train,
        pixels: args.camera_pixels,
        ..CameraOptions::new(design.optics.distances.clone())
    })
}

/// Parses `--max-output`: a byte count with a unit (a bare integer is bytes).
pub fn parse_size(s: &str) -> Result<u64, crate::model::InputError> {
    let bad = |why: &str| crate::model::InputError::new("--max-output", s.trim(), why);
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let x: f64 = num
        .parse()
        .map_err(|_| bad("expected a size such as \"50 MB\" or \"2 GB\""))?;
    let factor: f64 = match unit.trim() {
        "" | "B" => 1.0,
        "kB" | "KB" => 1e3,
        "MB" => 1e6,
        "GB" => 1e9,
        "TB" => 1e12,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        _ => return Err(bad("unknown unit (B, kB, MB, GB, TB, KiB, MiB, GiB)")),
    };
    let bytes = x * factor;
    if !(1.0..1.8e19).contains(&bytes) {
        return Err(bad("must be at least 1 B and below 18 EB"));
    }
    Ok(bytes as u64)
}

/// Runs `soller build`.
pub fn run(args: &BuildArgs) -> Result<u8, crate::Error> {
    let design = crate::design::load(&args.design)?;
    let opts = options(&design, args)?;
    if args.dry_run {
        let camera = camera_options(args, &design);
        return dry_run(&design, &opts, !args.no_report, camera.as_ref(), args.json);
    }
    let start = std::time::Instant::now();
    let outcome = build_design(&design, args, &opts)?;
    let s = &outcome.summary;
    if args.json {
        let text = crate::build::json_bytes("summary.json", s)?;
        super::print_bytes(&text)?;
        return Ok(0);
    }
    print_summary(&design, &outcome, start)
}

/// The build options of `args` for `design`: formats, output folder and output limit.
pub fn options(
    design: &crate::design::Design,
    args: &BuildArgs,
) -> Result<BuildOptions, crate::Error> {
    let formats = Format::parse_list(&args.format)?;
    let max_output = args.max_output.as_deref().map(parse_size).transpose()?;
    let out_dir = super::out_dir(args.out.as_ref(), &design.name)?;
    let opts = BuildOptions {
        limit_bytes: (!args.allow_large).then(|| {
            let limit = crate::build::preflight::output_limit(&out_dir);
            max_output.map_or(limit, |m| m.min(limit))
        }),
        out_dir,
        formats,
        progress: !args.quiet && std::io::stderr().is_terminal(),
    };
    Ok(opts)
}

/// Builds `design` as `soller build` does with the flags of `args` (its `design` path is not
/// read; `--dry-run` is not looked at): every file staged and renamed atomically. The Python
/// package's `Design.build` calls this.
pub fn build_design(
    design: &crate::design::Design,
    args: &BuildArgs,
    opts: &BuildOptions,
) -> Result<crate::build::BuildOutcome, crate::Error> {
    let report = if args.no_report {
        None
    } else {
        Some(ReportAttachment {
            templates: match &args.template {
                Some(t) => Templates::from_path(t)?,
                None => Templates::default(),
            },
        })
    };
    let camera = camera_options(args, design);
    Ok(crate::build::build_with_camera(
        design,
        opts,
        report.as_ref().map(|r| r as &dyn crate::build::Attachment),
        camera.as_ref(),
    )?)
}

/// The readable summary of a finished build.
fn print_summary(
    design: &crate::design::Design,
    outcome: &crate::build::BuildOutcome,
    start: std::time::Instant,
) -> Result<u8, crate::Error> {
    let s = &outcome.summary;
    let mut out = format!("design     {}\n", design.name);
    out += &verdict_line(&s.verdicts);
    match &outcome.report {
        Some(r) => {
            out += &format!(
                "holes      {} (genus {})\n",
                s.holes,
                r.genus.map_or("undefined".into(), |g| g.to_string())
            );
            out += &format!("triangles  {}\n", r.triangles);
            out += &format!("vertices   {}\n", r.vertices);
            out += &format!(
                "volume     {} (analytic {}, relative error {})\n",
                crate::units::format_volume(r.volume_mm3),
                crate::units::format_volume(s.analytic_volume_mm3),
                s.volume_rel_error.map_or_else(
                    || "not computed".to_string(),
                    |e| crate::units::format_number(crate::units::round_sig(e, 2))
                )
            );
            out +=
                "checks     watertight, 2-manifold, oriented outward, genus = holes, volume: ok\n";
        }
        None => {
            out += &format!(
                "holes      {} (no mesh format requested: no mesh built)\n",
                s.holes
            )
        }
    }
    if let Some(tp) = &s.two_photon
        && let Some(t) = tp["write_time_h"].as_f64()
    {
        out += &format!(
            "two-photon {} blocks ({} interior, {} files), estimated write time {:.2} h\n",
            tp["blocks"], tp["interior_blocks"], tp["block_files"], t
        );
    }
    if let Some(lc) = &s.lc {
        for f in &lc.files {
            out += &format!(
                "wrote      {} ({} bytes, {})\n",
                outcome.out_dir.join(&f.path).display(),
                f.bytes,
                f.unit
            );
        }
    }
    for f in s.camera.iter().flat_map(|c| &c.files) {
        out += &format!(
            "wrote      {} ({} bytes, {})\n",
            outcome.out_dir.join(&f.path).display(),
            f.bytes,
            f.format
        );
    }
    for f in &s.files {
        out += &format!(
            "wrote      {} ({} bytes, {})\n",
            outcome.out_dir.join(&f.path).display(),
            f.bytes,
            f.unit
        );
    }
    out += &format!(
        "wrote      {}\n",
        outcome.out_dir.join("summary.json").display()
    );
    out += &format!("time       {:.3} s\n", start.elapsed().as_secs_f64());
    super::print_bytes(out.as_bytes())?;
    Ok(0)
}

/// The evaluation's verdict in one line, as the build and its dry run print it.
fn verdict_line(v: &crate::evaluate::Verdicts) -> String {
    format!("verdict    {}\n", v.sentence())
}

/// The evaluation a build of `design` with `opts` runs before writing, and its refusal (a
/// format that cannot hold the mesh, the output limit), which the build and its dry run exit
/// with. The Python package's `Design.evaluate` calls this.
pub fn evaluation(
    design: &crate::design::Design,
    opts: &BuildOptions,
    report: bool,
    camera: Option<&CameraOptions>,
) -> Result<(crate::evaluate::Evaluation, Result<(), crate::Error>), crate::Error> {
    let request = opts.request(report, camera);
    let ev = crate::evaluate::prepare(design, &request)?;
    let refusal = ev.check(&request).map_err(crate::Error::from);
    Ok((ev, refusal))
}

/// `--dry-run`: the plan, as a table or as JSON (summary.json's keys, without digests).
fn dry_run(
    design: &crate::design::Design,
    opts: &BuildOptions,
    report: bool,
    camera: Option<&CameraOptions>,
    json: bool,
) -> Result<u8, crate::Error> {
    use crate::units::format_bytes;
    // The same evaluation the build runs: the plan is printed, then its refusals (a format
    // that cannot hold the mesh, the output limit) exit as the build would, with code 2.
    let (ev, refusal) = evaluation(design, opts, report, camera)?;
    let plan = &ev.plan;
    if json {
        let text = crate::build::json_bytes("the plan", &ev.statement())?;
        super::print_bytes(&text)?;
        refusal?;
        return Ok(0);
    }
    let mut out = format!("design     {} (dry run: nothing written)\n", plan.name);
    out += &verdict_line(&ev.figures.assessment.verdicts());
    out += &format!("holes      {}\n", plan.holes);
    match (plan.triangles, plan.vertices) {
        (Some(t), Some(v)) => {
            out += &format!("triangles  {t}\n");
            out += &format!("vertices   {v}\n");
        }
        _ => out += "mesh       none (no mesh format requested: no mesh built)\n",
    }
    for f in &plan.files {
        out += &format!(
            "would write {} ({}{}){}\n",
            opts.out_dir.join(&f.path).display(),
            if f.exact { "" } else { "about " },
            format_bytes(f.bytes),
            f.refused
                .as_ref()
                .map_or_else(String::new, |r| format!(" — refused: {r}"))
        );
    }
    out += &format!("total      {}", format_bytes(plan.total_bytes));
    match opts.limit_bytes {
        Some(limit) if plan.total_bytes > limit => {
            out += &format!(
                " — over the output limit of {}: a build would be refused without --allow-large\n",
                format_bytes(limit)
            )
        }
        Some(limit) => out += &format!(" (output limit {})\n", format_bytes(limit)),
        None => out += "\n",
    }
    super::print_bytes(out.as_bytes())?;
    refusal?;
    Ok(0)
}
