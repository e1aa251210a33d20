//! Mesh invariant checks (skeleton; see owner).
use thiserror::Error;
/// A failed invariant.
#[derive(Debug, Error)]
pub enum ValidationError {
    /// Placeholder.
    #[error("wrong genus: expected {expected}, found {found}")]
    WrongGenus {
        /// Expected.
        expected: i64,
        /// Found.
        found: i64,
    },
}
