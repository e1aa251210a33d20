//! Inverse design: the dimensions that give a target collimation angle α (Eq. 1), optionally
//! a target light gathering L or transmitted fraction f (Eq. 5–6), or the most light under a
//! minimum wall thickness.
//!
//! # Design
//!
//! * Flat plates have closed forms: a = H·tan(α/2), H = a/tan(α/2).
//! * With curvature κ ≠ 0, Eq. 1 is inverted numerically by bisection on a bracket that is
//!   proven to contain the root: α grows monotonically with a on (0, 2/|κ|) from 0 to 180°,
//!   and falls monotonically with H from 180° towards 2·asin(a·|κ|/2) (reached as H → ∞ for
//!   κ > 0, and at H → |r| for κ < 0, where the plate would reach the centre of curvature).
//!   Bisection runs until the bracket cannot shrink in `f64`, so the result reproduces α to
//!   rounding error.
//! * L → f: f = sqrt(L)/NA with NA = sin(α/2); a design exists only for L < NA²/4 (f < 1/2).
//!   f → a: a = 2·f·g/(1 − 2f) (from f = a/(2(a + g))).
//! * "Most light" for fixed α and H: a = H·tan(α/2) (or its bent inverse) is fixed, NA is
//!   fixed by α, and f = a/(2(a + g)) decreases as g grows, so L = (NA·f)² is largest at the
//!   thinnest allowed wall: g = min-wall, w = a + min-wall.
//! * All four of α, H, w, g given: accepted when Eq. 1 reproduces α within
//!   [`ALPHA_TOLERANCE_DEG`]; the geometry then wins (α is recomputed from H, w, g).
//! * Within a fabrication process ([`search`](fn@search)): every free dimension is searched
//!   within the process's limits and each candidate is judged by a verdict the caller passes
//!   in (this layer sits below the evaluation and cannot judge); the passing design with the
//!   most effective light wins, or the error names the limits that conflict.
//!
//! # Files
//!
//! * `inverse`: the inverses of Eq. 1, 5 and 6 ([`hole_for_alpha`], [`height_for_alpha`], …).
//! * `problem`: the problem and its solution ([`Problem`], [`Solution`], [`Labels`]).
//! * `solver`: which combination of given quantities is solved how ([`solve`]).
//! * `search`: inverse design within a fabrication process: every free dimension searched,
//!   each candidate judged by the caller's verdict ([`search`](fn@search), [`Verdict`]).
//! * `process`: the error of a design that breaks a process's limits ([`infeasible`]).
//! * `report`: what `soller solve --json` prints ([`SolveReport`]).

mod inverse;
mod problem;
mod process;
mod report;
mod search;
mod solver;

use thiserror::Error;

use crate::optics::OpticsError;

pub use inverse::{
    height_for_alpha, hole_for_alpha, hole_for_transmission, transmission_for_light_gathering,
};
pub use problem::{Labels, Problem, Solution};
pub use process::infeasible;
pub use report::SolveReport;
pub use search::{
    Candidate, Found, Judged, PER_DECADE, TIE_REL, Verdict, WaveVerdict, search, thinnest_wall,
};
pub use solver::solve;

/// Tolerance on α when α, H, w and g are all given: 0.01°, enough for the paper's printed
/// 15.19° (exact 15.1893°) and tight enough to catch a real contradiction.
pub const ALPHA_TOLERANCE_DEG: f64 = 0.01;

/// Errors when an inverse-design problem has no solution.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolveError {
    /// The targets cannot be met by any geometry.
    #[error("no design: {0}")]
    NoSolution(String),
    /// Over-determined input that contradicts itself.
    #[error("inconsistent input: {0}")]
    Inconsistent(String),
    /// Not enough (or an unsupported set of) quantities.
    #[error("{0}")]
    Underdetermined(String),
    /// The geometry found or given has undefined optics.
    #[error(transparent)]
    Optics(#[from] OpticsError),
}
