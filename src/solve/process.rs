//! The error of a design that breaks a process's limits.
//!
//! # Design
//!
//! The search within a process lives in `search` ([`search`](fn@super::search));
//! [`infeasible`] turns the failing checks of one process, as the verdict gives them, into
//! one line.

use crate::fab::ProcessCheck;

use super::SolveError;

/// The error `soller solve --process` reports when the solution breaks a limit.
pub fn infeasible(check: &ProcessCheck) -> SolveError {
    let failed: Vec<String> = check
        .checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{}: {}", c.field, c.message))
        .collect();
    SolveError::NoSolution(format!(
        "the solution breaks the limits of {}: {}",
        check.title,
        failed.join("; ")
    ))
}
