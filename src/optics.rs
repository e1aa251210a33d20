//! Optics (skeleton; see owner).
use thiserror::Error;
/// Errors in optics.
#[derive(Debug, Error)]
pub enum OpticsError {
    /// Placeholder.
    #[error("{0}")]
    Invalid(String),
}
