//! The JSON Schema (draft 2020-12) of the design-file format, generated from the file types
//! by `schemars`, so that it describes exactly what the parser accepts.

use super::file::DesignFile;

/// The JSON Schema of the design-file format (draft 2020-12), as `soller schema` prints it.
pub fn schema() -> Result<serde_json::Value, serde_json::Error> {
    let s = schemars::schema_for!(DesignFile);
    serde_json::to_value(&s)
}
