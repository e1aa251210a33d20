//! Inverse design (skeleton; see owner).
use thiserror::Error;
/// Errors in solving.
#[derive(Debug, Error)]
pub enum SolveError {
    /// Placeholder.
    #[error("{0}")]
    NoSolution(String),
}
