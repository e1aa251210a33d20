//! `soller serve`: the design studio on a local port (see [`crate::serve`] and
//! docs/studio.md).

use std::net::IpAddr;
use std::path::PathBuf;

/// Arguments of `soller serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// The design the page opens with [default: examples/prototype.json, embedded].
    pub design: Option<PathBuf>,
    /// Port to listen on; 0 picks a free one [default: 8717].
    #[arg(long, default_value_t = crate::serve::DEFAULT_PORT)]
    pub port: u16,
    /// Address to bind; anything but a loopback address requires --token.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Bearer token the API requires (`Authorization: Bearer TOKEN`; the page reads it from
    /// its URL's #token= fragment).
    #[arg(long)]
    pub token: Option<String>,
    /// Folder of the jobs' outputs, one folder job-N per job [default: out/studio/].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Open the page in the default browser once listening.
    #[arg(long)]
    pub open: bool,
}

/// Runs `soller serve` until interrupted.
pub fn run(args: &ServeArgs) -> Result<u8, crate::Error> {
    let host: IpAddr = args.host.trim().parse().map_err(|_| {
        crate::model::InputError::new(
            "--host",
            args.host.trim(),
            "must be an IP address (e.g. 127.0.0.1 or ::1)",
        )
    })?;
    let design =
        match &args.design {
            Some(p) => Some(std::fs::read_to_string(p).map_err(|source| {
                crate::design::DesignError::Io {
                    file: p.display().to_string(),
                    source,
                }
            })?),
            None => None,
        };
    let config = crate::serve::Config {
        design,
        host,
        port: args.port,
        out_dir: super::out_dir(args.out.as_ref(), "studio")?,
        token: args.token.clone().filter(|t| !t.is_empty()),
    };
    let open = args.open;
    crate::serve::run(config, |url| {
        if open {
            open_browser(url);
        }
    })
    .map_err(|e| match e {
        crate::serve::ServeError::Input(e) => crate::Error::Input(e),
        crate::serve::ServeError::Design(e) => crate::Error::Design(e),
        crate::serve::ServeError::Io { what, source } => {
            crate::build::StageError::Io { path: what, source }.into()
        }
    })?;
    Ok(0)
}

/// Opens `url` with the desktop's opener (`xdg-open`, `open` on macOS); says so when it
/// cannot.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(opener)
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        eprintln!("warning: --open: {opener}: {e}; open {url} yourself");
    }
}
