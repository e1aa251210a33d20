//! Edge tally shared by the closed, oriented and edge-manifold invariants.
//!
//! # Design
//!
//! Every undirected edge `lo – hi` (`lo < hi`) is summarised by two use counts: `fwd` uses
//! `lo → hi` and `rev` uses `hi → lo`. [`classify`] hands the counts to each edge
//! invariant's judgement in turn (`closed`, `oriented`, `edge_manifold`); exactly one of
//! them claims any edge that is not a clean pair `(1, 1)`.
//!
//! The two checkers obtain the counts differently:
//!
//! * in memory (`full.rs`), by sorting each vertex's incident edges, so every edge is
//!   counted exactly;
//! * streaming, with the [`Frontier`]: a hash map of edges seen once, dropped as soon as
//!   their twin arrives; edges with any other history stay ("sticky") until the end, when
//!   [`Frontier::drain_sorted`] returns them in id order for classification.

use rustc_hash::FxHashMap;

use super::{Findings, closed, duplicate, edge_manifold, oriented};

/// Edge counters for the report.
#[derive(Debug, Default)]
pub(super) struct EdgeCounts {
    /// Distinct undirected edges.
    pub edges: u64,
    /// Edges with one use.
    pub boundary: u64,
    /// Edges used twice in the same direction.
    pub inconsistent: u64,
    /// Edges used three or more times.
    pub non_manifold: u64,
}

/// Classifies one undirected edge `lo – hi` from its use counts; updates the counters and
/// records a problem if it is not a clean pair.
pub(super) fn classify(lo: u32, hi: u32, fwd: u32, rev: u32, c: &mut EdgeCounts, f: &mut Findings) {
    if (fwd, rev) == (1, 1) {
        return;
    }
    if closed::judge_edge(lo, hi, fwd, rev, c, f) || oriented::judge_edge(lo, hi, fwd, rev, c, f) {
        return;
    }
    edge_manifold::judge_edge(lo, hi, fwd, rev, c, f);
}

/// State of an undirected edge `lo – hi` in the streaming frontier.
#[derive(Debug, Clone, Copy)]
pub(super) struct EdgeState {
    /// Uses `lo → hi`.
    pub fwd: u16,
    /// Uses `hi → lo`.
    pub rev: u16,
    /// The edge had more than a single clean pair of uses: keep it until the end.
    sticky: bool,
    /// Vertex opposite the edge in the first triangle that used it.
    first_opp: u32,
    /// Index of that triangle.
    first_tri: u64,
}

/// The streaming form of the edge tally (see the module docs).
#[derive(Debug, Default)]
pub(super) struct Frontier {
    open: FxHashMap<u64, EdgeState>,
    peak: usize,
    /// Edges closed as a clean pair (they left the map).
    pub paired: u64,
}

impl Frontier {
    /// Edges currently in the map.
    pub fn len(&self) -> usize {
        self.open.len()
    }

    /// Largest number of edges the map held at once.
    pub fn peak(&self) -> usize {
        self.peak
    }

    /// Records the use `a → b` by triangle `tri` whose third vertex is `opp`; returns the
    /// index of an earlier triangle this one duplicates, if the edge shows it.
    #[inline]
    pub fn use_edge(&mut self, a: u32, b: u32, opp: u32, tri: u64) -> Option<u64> {
        let (lo, hi, fwd) = if a < b { (a, b, true) } else { (b, a, false) };
        let key = (u64::from(lo) << 32) | u64::from(hi);
        let mut duplicate_of = None;
        match self.open.entry(key) {
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(EdgeState {
                    fwd: u16::from(fwd),
                    rev: u16::from(!fwd),
                    sticky: false,
                    first_opp: opp,
                    first_tri: tri,
                });
                if self.open.len() > self.peak {
                    self.peak = self.open.len();
                }
            }
            std::collections::hash_map::Entry::Occupied(mut e) => {
                let st = e.get_mut();
                if duplicate::stream_repeats_first(st.fwd + st.rev, st.first_opp, opp) {
                    duplicate_of = Some(st.first_tri);
                }
                if fwd {
                    st.fwd = st.fwd.saturating_add(1);
                } else {
                    st.rev = st.rev.saturating_add(1);
                }
                if st.fwd == 1 && st.rev == 1 && !st.sticky {
                    e.remove();
                    self.paired += 1;
                } else {
                    st.sticky = true;
                }
            }
        }
        duplicate_of
    }

    /// Empties the map; returns the remaining edges as `(lo, hi, state)` in id order.
    pub fn drain_sorted(&mut self) -> Vec<(u32, u32, EdgeState)> {
        let mut rest: Vec<(u64, EdgeState)> = self.open.drain().collect();
        rest.sort_unstable_by_key(|e| e.0);
        rest.into_iter()
            .map(|(key, st)| ((key >> 32) as u32, key as u32, st))
            .collect()
    }
}
