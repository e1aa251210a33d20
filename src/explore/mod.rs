//! Design exploration: the closed-form figures of a collimator over a grid of one to three
//! varied dimensions, the fabrication verdict of every point, and the Pareto front of light
//! gathering against blur.
//!
//! # Design
//!
//! A pure layer (units, model, optics, solve, fab, geometry): it takes the design's
//! [`Collimator`], its optics settings and process, and a list of [`Range`]s, and returns an
//! [`Exploration`] whose rows serialise to the `--json` `rows[]` and to the CSV
//! ([`write_csv`], which takes `impl Write`). It writes no file; `soller explore` stages them.
//!
//! * Every row recomputes α by **Eq. 1** from its own H, a = w − g and κ = 1/r, whatever was
//!   varied. When α itself is varied, one dimension is *solved* (the one the design leaves
//!   out, or `--solve`): H by [`solve::height_for_alpha`], the wall g = w − a or the pitch
//!   w = a + g from [`solve::hole_for_alpha`]. A solved dimension cannot also be varied.
//!   The same holds when α is not varied but the design gives α and solves a dimension: that
//!   dimension is re-solved at every point from the design's α.
//! * L = NA²·f (Eq. 4–5), b = 2·tan(α/2)·d (Eq. 3), FOV = α + |W·κ| (Eq. 2), exactly the
//!   functions `soller optics --json` uses.
//! * The hole count comes from [`Layout::place`], the same row-wise placement `soller build`
//!   meshes, with no meshing. It depends on the pitch and wall only (outline, border, lattice
//!   and chord tolerance are fixed), so it is computed once per distinct (w, g) pair, the
//!   pairs in parallel (rayon): a grid over height and pitch places one layout per pitch.
//! * Verdicts: every point is judged by [`crate::verdict::assess`], the one verdict the build,
//!   its dry run, `optics` and `solve` read: [`crate::fab::check`] on the point's collimator
//!   (every preset, the design's own process with its overrides, including the two-photon
//!   write time and wall collapse), and whether it collimates from its wave samples. A point
//!   *passes* when it is fabricable (the design's process, or at least one preset when it names
//!   none) and collimates (`geometric`, or `wave` where the wave model shows it). The
//!   `fabrication` cells list the design's process, or every preset when it names none. A point
//!   is **Pareto-optimal** when it passes, has at least one hole, and no other such point has an
//!   effective L ≥ and b ≤ (at the first distance) with one of them strict beyond a relative
//!   tolerance ([`pareto_front`], O(n log n)).
//! * Grid points where Eq. 1 or the geometry is undefined (g ≥ w, a bend tighter than the
//!   hole allows, a distance not above the plate) are not rows: they are listed in
//!   [`Exploration::skipped`] with the reason, so no NaN reaches an output.
//! * The `wave` column ([`WaveCell`]) and the wave samples come from
//!   [`crate::optics::wave_rows`], the optics report's own function, once per distinct (a, H)
//!   over the point's wavelengths, simulated within a budget of [`WAVE_BUDGET`] per
//!   exploration (in row order, so the output is deterministic); past the budget, or where the
//!   grid is too large, the figures are geometric stand-ins labelled `not-simulated` and the
//!   point's collimation is `unverified`. Geometric designs such as the prototype run no
//!   simulation at all, so the 10⁴-point speed goal holds.
//!
//! # Files
//!
//! * `grid`: the varied dimensions, `--vary` parsing and the checks of a [`Spec`].
//! * `evaluate`: one row per grid point ([`explore`]), the hole counts and the verdicts.
//! * `wave_column`: the `wave` column of the rows ([`WaveCell`]).
//! * `pareto`: the Pareto front of L against blur ([`pareto_front`]).
//! * `rows`: the serialisable result ([`Exploration`], [`Row`]).
//! * `csv`: the rows as CSV ([`write_csv`]).
//!
//! [`Collimator`]: crate::model::Collimator
//! [`solve::height_for_alpha`]: crate::solve::height_for_alpha
//! [`solve::hole_for_alpha`]: crate::solve::hole_for_alpha
//! [`Layout::place`]: crate::geometry::layout::Layout::place

mod csv;
mod evaluate;
mod grid;
mod pareto;
mod rows;
mod wave_column;

use thiserror::Error;

use crate::model::InputError;
use crate::wave;

pub use csv::write_csv;
pub use evaluate::{Planned, assemble, explore, finish_rows, hole_count, plan};
pub use grid::{DIM_NAMES, Dim, MAX_POINTS, Range, Spec, VARY_FLAG, check_spec, parse_range};
pub use pareto::pareto_front;
pub use rows::{Blur, Exploration, FabCell, Row, Skipped, Units, Varied};
pub use wave_column::{WAVE_BUDGET, WaveCell, WavePlan};

/// Errors of the exploration layer.
#[derive(Debug, Error)]
pub enum ExploreError {
    /// A bad `--vary` or `--solve` value.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Writing the CSV failed.
    #[error("writing the exploration CSV: {0}")]
    Io(#[source] std::io::Error),
    /// The wave model refused a point (a bug for validated dimensions).
    #[error(transparent)]
    Wave(#[from] wave::WaveError),
    /// The wave rows of a point could not be computed (a bug for validated dimensions).
    #[error(transparent)]
    Optics(Box<crate::optics::OpticsError>),
}
