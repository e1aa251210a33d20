//! `soller optics` (skeleton; see owner).

/// Arguments of `soller optics`.
#[derive(Debug, clap::Args)]
pub struct OpticsArgs {}

/// Runs `soller optics`; returns the exit code on success.
pub fn run(_args: &OpticsArgs) -> Result<u8, crate::Error> {
    Ok(0)
}
