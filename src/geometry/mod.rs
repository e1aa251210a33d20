//! Geometry: from a validated plate to a conforming triangle stream.
use thiserror::Error;

/// Errors when a plate cannot be meshed.
#[derive(Debug, Error)]
pub enum GeometryError {
    /// Input that cannot be meshed.
    #[error("{field} = {value}: {limit}")]
    Input {
        /// The field concerned.
        field: String,
        /// Its value.
        value: String,
        /// The limit.
        limit: String,
    },
}

impl GeometryError {
    /// True when the user can fix this by changing the input.
    pub fn is_input_error(&self) -> bool {
        matches!(self, GeometryError::Input { .. })
    }
}
