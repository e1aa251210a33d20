//! Quantities with units (skeleton; see owner).
use thiserror::Error;
/// Errors parsing a quantity.
#[derive(Debug, Error)]
pub enum UnitError {
    /// Placeholder.
    #[error("{field}: {msg}")]
    Invalid {
        /// Field.
        field: String,
        /// Message.
        msg: String,
    },
}
