//! Inverse design within a fabrication process: the process's limits fill in what the
//! problem leaves open, and a solution that breaks a limit is an error.
//!
//! # Design
//!
//! [`constrain`] edits the problem before solving (minimum wall, tallest plate) and returns
//! one note per change; the caller then runs [`crate::fab::check_dimensions`] on the solution
//! and reports a failure with [`infeasible`].

use crate::fab::{Limits, ProcessCheck};
use crate::units::{format_length, round_sig};

use super::{Problem, SolveError};

/// Applies a process's limits to an inverse-design problem, before solving:
///
/// * no wall, pitch or minimum wall given: the minimum wall becomes the process's
///   (with α and H, that is the design with the most light: thinnest wall);
/// * only α given (no H, w, g): H becomes the tallest the process allows,
///   min(max H/g × minimum wall, maximum height), which maximises light at that wall
///   (f = a/(2(a + g)) grows with a = H·tan(α/2)).
///
/// Returns one line per change made. The solution must still pass [`crate::fab::check_dimensions`].
pub fn constrain(problem: &mut Problem, limits: &Limits) -> Vec<String> {
    let mut notes = Vec::new();
    if problem.wall.is_none() && problem.pitch.is_none() && problem.min_wall.is_none() {
        if problem.alpha_deg.is_some() && problem.height.is_none() {
            let h =
                (limits.max_aspect_wall.value * limits.min_wall.value).min(limits.max_height.value);
            problem.height = Some(h);
            notes.push(format!(
                "height H = {} = min(max H/g {} × minimum wall {}, maximum height {}): the tallest plate, hence the widest hole and the most light, the process allows",
                format_length(h),
                round_sig(limits.max_aspect_wall.value, 4),
                format_length(limits.min_wall.value),
                format_length(limits.max_height.value)
            ));
        }
        if problem.alpha_deg.is_some() && problem.height.is_some() {
            problem.min_wall = Some(limits.min_wall.value);
            notes.push(format!(
                "minimum wall {} from the process",
                format_length(limits.min_wall.value)
            ));
        }
    }
    notes
}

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
