//! `soller build` (skeleton; see owner).

/// Arguments of `soller build`.
#[derive(Debug, clap::Args)]
pub struct BuildArgs {}

/// Runs `soller build`; returns the exit code on success.
pub fn run(_args: &BuildArgs) -> Result<u8, crate::Error> {
    Ok(0)
}
