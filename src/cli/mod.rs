//! The command line. Each subcommand lives in its own file with its clap `Args` struct and a
//! `run` function that calls the library; this file only dispatches and maps errors to exit
//! codes (2 for bad input, 1 otherwise). Errors are printed as one line on stderr.
//!
//! The doc comments of the `Args` fields are clap's `--help` text, written in the usual usage
//! notation (`[default: out/<design name>/]`, `START:STOP:COUNT[:log]`), which rustdoc would
//! otherwise read as HTML tags and links.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod build;
pub mod camera;
pub mod check;
pub mod explore;
pub mod lc;
pub mod optics;
pub mod psf;
pub mod report;
pub mod schema;
pub mod serve;
pub mod solve;
pub mod wave;

/// What every command's exit code means, shown at the end of `soller --help` (and in the
/// README).
pub const EXIT_CODES_HELP: &str = "\
Exit codes:
  0    success (for check: every check passed)
  1    a check failed (check, a build's own verification) or an I/O error
  2    bad input: a flag, a design file or an input file; one line names the field, the
       value and the limit
  130  interrupted (Ctrl-C), 143 terminated (SIGTERM); temporary files are removed";

/// CAD for optical Söller collimators: optics, inverse design, printable meshes.
#[derive(Debug, Parser)]
#[command(name = "soller", version, about, long_about = None, after_help = EXIT_CODES_HELP)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Every optical figure of a collimator (Eq. 1–6, diffraction, pinhole comparison).
    Optics(optics::OpticsArgs),
    /// Inverse design: find the dimensions that give a target collimation angle.
    Solve(solve::SolveArgs),
    /// Print the JSON Schema of the design-file format.
    Schema(schema::SchemaArgs),
    /// Build from a design file: meshes and fabrication files (STL, GLB, 3MF, STEP, GDSII,
    /// GWL), the resolved design, a summary and the report.
    Build(build::BuildArgs),
    /// Check a mesh file (STL, GLB, 3MF, OBJ or PLY): watertight, oriented, genus, volume.
    Check(check::CheckArgs),
    /// Explore a grid of designs: figures, fabrication and the Pareto front of L against blur.
    Explore(explore::ExploreArgs),
    /// Write the design report: report.html (self-contained), report.md and figures.
    Report(report::ReportArgs),
    /// Simulate the point-spread function: 16-bit PNG, CSV line profile, JSON stats.
    Psf(psf::PsfArgs),
    /// LC film: laser-cut paths, film solid, fibre layout, Radon sampling, transport matrix,
    /// camera stack.
    Lc(lc::LcArgs),
    /// Scalar wave model of one hole: angular transmission T(θ), acceptance, Fresnel number.
    Wave(wave::WaveArgs),
    /// Camera simulation: reconstructions with and without the collimator (Fig. 6), SSIM.
    Camera(camera::CameraArgs),
    /// The design studio: a local web page where a design is edited, seen and built live.
    Serve(serve::ServeArgs),
}

/// Writes `bytes` to standard output in one go. A closed pipe (`soller … | head`) is not an
/// error: the reader has what it wanted, and the command exits as it would have (0 for a
/// success), not killed by SIGPIPE, even when the reader closed before anything was written.
pub(crate) fn print_bytes(bytes: &[u8]) -> Result<(), crate::Error> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match without_sigpipe(|| out.write_all(bytes).and_then(|()| out.flush())) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(crate::build::StageError::Io {
            path: "<stdout>".into(),
            source: e,
        }
        .into()),
        _ => Ok(()),
    }
}

/// Runs `f` with SIGPIPE ignored, so that a write to a closed pipe fails with
/// `BrokenPipe` instead of ending the process ([`main`] restores SIGPIPE's default action for
/// every other write), then restores the default.
fn without_sigpipe<T>(f: impl FnOnce() -> T) -> T {
    #[cfg(unix)]
    // SAFETY: `signal` only changes SIGPIPE's disposition (process-wide); it is called where
    // the command's work is done and no other soller thread writes to a pipe.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
    let r = f();
    #[cfg(unix)]
    // SAFETY: as above, back to the default action `main` set.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    r
}

/// The output folder: `--out`, or `out/<design name>/`. An `--out` that names an existing
/// file (not a folder) is refused as bad input.
pub(crate) fn out_dir(
    out: Option<&std::path::PathBuf>,
    name: &str,
) -> Result<std::path::PathBuf, crate::Error> {
    match out {
        Some(p) if p.exists() && !p.is_dir() => Err(crate::model::InputError::new(
            "--out",
            p.display().to_string(),
            "names an existing file; give a folder (created if missing)",
        )
        .into()),
        Some(p) => Ok(p.clone()),
        None => Ok(std::path::PathBuf::from("out").join(name)),
    }
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    ExitCode::from(main_with(std::env::args_os()))
}

/// Runs the command line `args` (program name first) as the binary does, and returns its exit
/// code. The `soller` command installed by the Python wheel calls this, so that it prints the
/// same bytes as the cargo-built binary.
pub fn main_with<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    // A closed stdout (`soller … | head`) ends the program quietly, as for any Unix filter,
    // instead of a panic in `println!`: restore SIGPIPE's default action, which Rust's
    // runtime (and Python's) sets to "ignore".
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL before any soller thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Ctrl-C and SIGTERM remove this run's temporary files and exit 130 / 143.
    if let Err(e) = crate::build::stage::install_interrupt_handler() {
        eprintln!("warning: {e}: an interrupt may leave temporary files behind");
    }
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2).
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = run_command(&cli.command);
    let code = match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    };
    // Rust's stdout is line-buffered: a table that ends without a newline is written now, as
    // the binary's exit would (a host process such as Python does not flush it for us).
    let _ = std::io::Write::flush(&mut std::io::stdout());
    code
}

/// Runs one parsed command; returns its exit code on success.
pub fn run_command(command: &Command) -> Result<u8, crate::Error> {
    match command {
        Command::Optics(a) => optics::run(a),
        Command::Solve(a) => solve::run(a),
        Command::Schema(a) => schema::run(a),
        Command::Build(a) => build::run(a),
        Command::Check(a) => check::run(a),
        Command::Explore(a) => explore::run(a),
        Command::Report(a) => report::run(a),
        Command::Psf(a) => psf::run(a),
        Command::Lc(a) => lc::run(a),
        Command::Wave(a) => wave::run(a),
        Command::Camera(a) => camera::run(a),
        Command::Serve(a) => serve::run(a),
    }
}

/// Parses `args` (without the program name) as one soller command line, for a front end that
/// takes keyword arguments (the Python package) and so shares every flag, default, unit
/// parser and message with the command line. A usage error is one line, as the CLI's first.
pub fn parse_command<I, T>(args: I) -> Result<Command, crate::model::InputError>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let argv =
        std::iter::once(std::ffi::OsString::from("soller")).chain(args.into_iter().map(Into::into));
    Cli::try_parse_from(argv).map(|c| c.command).map_err(|e| {
        use clap::error::{ContextKind, ContextValue};
        let text = e.to_string();
        let first = text
            .lines()
            .next()
            .unwrap_or("invalid arguments")
            .trim_start_matches("error: ")
            .to_string();
        let context = |kind| match e.get(kind) {
            Some(ContextValue::String(s)) => Some(s.clone()),
            Some(ContextValue::Strings(v)) => Some(v.join(", ")),
            _ => None,
        };
        let arg = context(ContextKind::InvalidArg);
        let (field, value) = match (arg, context(ContextKind::InvalidValue)) {
            (Some(a), Some(v)) => (a, v),
            (Some(a), None) => ("arguments".to_string(), a),
            (None, _) => ("arguments".to_string(), String::new()),
        };
        crate::model::InputError::new(field, value, first)
    })
}
