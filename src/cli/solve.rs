//! `soller solve` (skeleton; see owner).

/// Arguments of `soller solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {}

/// Runs `soller solve`; returns the exit code on success.
pub fn run(_args: &SolveArgs) -> Result<u8, crate::Error> {
    Ok(0)
}
