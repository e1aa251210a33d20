//! `soller check` (skeleton; see owner).

/// Arguments of `soller check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {}

/// Runs `soller check`; returns the exit code on success.
pub fn run(_args: &CheckArgs) -> Result<u8, crate::Error> {
    Ok(0)
}
