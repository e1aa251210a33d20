//! `soller schema`: prints the JSON Schema of the design-file format (generated with
//! `schemars` from the very types the parser uses, so it cannot drift from what is accepted).

/// Arguments of `soller schema`.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {}

/// Runs `soller schema`; returns the exit code on success.
pub fn run(_args: &SchemaArgs) -> Result<u8, crate::Error> {
    // Serialising a `serde_json::Value` cannot fail.
    let s = serde_json::to_string_pretty(&crate::design::schema()).unwrap_or_default();
    println!("{s}");
    Ok(0)
}
