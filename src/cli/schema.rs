//! `soller schema` (skeleton; see owner).

/// Arguments of `soller schema`.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {}

/// Runs `soller schema`; returns the exit code on success.
pub fn run(_args: &SchemaArgs) -> Result<u8, crate::Error> {
    Ok(0)
}
