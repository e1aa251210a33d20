//! `soller schema`: prints the JSON Schema of the design-file format (generated with
//! `schemars` from the very types the parser uses, so it cannot drift from what is accepted).

/// Arguments of `soller schema`.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {
    /// Accepted for symmetry with every other command: the schema is JSON already.
    #[arg(long)]
    pub json: bool,
}

/// Runs `soller schema`; returns the exit code on success.
pub fn run(_args: &SchemaArgs) -> Result<u8, crate::Error> {
    let schema = crate::design::schema()
        .and_then(|s| serde_json::to_string_pretty(&s))
        .map_err(|source| crate::build::BuildError::Json {
            what: "the design schema",
            source,
        })?;
    super::print_bytes(format!("{schema}\n").as_bytes())?;
    Ok(0)
}
