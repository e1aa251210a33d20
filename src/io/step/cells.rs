//! The clipped cell complex of a flat plate's profile (see [`super::prism`] for the topology
//! and why): every cell edge clipped to the outline once, the rim vertices in order along the
//! outline, each cell's loop, and the merging of a group of cells into one face.

use std::f64::consts::PI;

use rustc_hash::FxHashMap as HashMap;

use super::StepError;
use super::outline::{cross, dist, sub};
use super::prism::{Boundary, ON_TOLERANCE, Profile};
use crate::geometry::lattice::{CellLattice, CornerKey};

// ---------------------------------------------------------------------------------------------
// Topology keys

/// A cell edge: its two corner keys, lower first.
pub(super) type EdgeKey = (CornerKey, CornerKey);

/// A vertex of the profile (each one is written twice, at z = 0 and z = H).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) enum VKey {
    /// A cell corner.
    Corner(CornerKey),
    /// Where a cell edge crosses the outline: first (0) or second (1) crossing in the
    /// canonical direction.
    Crossing(EdgeKey, u8),
    /// A corner of a polygon outline.
    OutlineCorner(usize),
    /// The one vertex of a circle outline that no cell edge crosses.
    Seam,
}

/// A curve between two profile vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum EKey {
    /// A straight segment, endpoints sorted.
    Line(VKey, VKey),
    /// The arc of a circle outline counter-clockwise from the first to the second.
    Arc(VKey, VKey),
}

impl EKey {
    pub(super) fn line(a: VKey, b: VKey) -> (EKey, bool) {
        if a <= b {
            (EKey::Line(a, b), true)
        } else {
            (EKey::Line(b, a), false)
        }
    }
}

/// A cell edge clipped to the outline, in its canonical direction.
#[derive(Debug, Clone, Copy)]
pub(super) struct Clip {
    /// The inside part's end vertices, or `None` when the edge is outside.
    pub(super) inside: Option<(VKey, VKey)>,
}

/// A profile vertex: position, its parameter along the outline when on it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Vertex {
    pub(super) at: [f64; 2],
    pub(super) rim: Option<f64>,
}

/// Ids of a profile vertex's entities.
#[derive(Debug, Clone, Copy)]
pub(super) struct VertexIds {
    pub(super) point_bottom: u64,
    pub(super) point_top: u64,
    pub(super) bottom: u64,
    pub(super) top: u64,
}

/// Ids of an edge's two copies, and its stored direction.
#[derive(Debug, Clone, Copy)]
pub(super) struct EdgeIds {
    pub(super) bottom: u64,
    pub(super) top: u64,
}

/// Running totals of a solid being written.
#[derive(Debug, Default)]
pub(super) struct Acc {
    pub(super) faces: u64,
    pub(super) edges: u64,
    pub(super) vertices: u64,
    /// Σ over faces of ∫ (x − o)·n dA, mm³ (three times the enclosed volume).
    pub(super) flux: f64,
    /// Uses of every entity id as an oriented edge: (forward, backward), saturating; indexed
    /// by id (ids are dense, so a vector beats a map).
    pub(super) uses: Vec<(u8, u8)>,
}

impl Acc {
    pub(super) fn used(&mut self, edge: u64, forward: bool) {
        let i = edge as usize;
        if self.uses.len() <= i {
            self.uses.resize((i + 1).max(2 * self.uses.len()), (0, 0));
        }
        let u = &mut self.uses[i];
        if forward {
            u.0 = u.0.saturating_add(1);
        } else {
            u.1 = u.1.saturating_add(1);
        }
    }

    /// The first edge not used exactly once in each direction, with its uses.
    pub(super) fn unbalanced(&self) -> Option<(usize, (u8, u8))> {
        self.uses
            .iter()
            .enumerate()
            .find(|(_, u)| **u != (0, 0) && **u != (1, 1))
            .map(|(i, u)| (i, *u))
    }
}

/// Reference point of the divergence-theorem volume: below the bottom face, so that every
/// face, the bottom one included, contributes.
pub(super) fn reference_point(height: f64) -> [f64; 3] {
    [0.0, 0.0, -height]
}

pub(super) fn geometry(reason: String) -> StepError {
    StepError::Geometry {
        format: "STEP",
        reason,
    }
}

pub(super) fn check_finite(what: &str, v: f64) -> Result<(), StepError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(geometry(format!("{what} is {v}")))
    }
}

// ---------------------------------------------------------------------------------------------
// Pass 1: the clipped cell complex (no output)

/// The cell complex of a profile: every cell edge's clip and every vertex, and the rim.
pub(super) struct Complex {
    pub(super) boundary: Boundary,
    pub(super) lattice: CellLattice,
    pub(super) tol: f64,
    pub(super) clips: HashMap<EdgeKey, Clip>,
    pub(super) vertices: HashMap<VKey, Vertex>,
    /// The next rim vertex counter-clockwise along the outline.
    pub(super) next_on_rim: HashMap<VKey, VKey>,
    /// Rim vertices in order along the outline.
    pub(super) rim: Vec<VKey>,
    /// Cells `(i, j)` to visit, row by row.
    pub(super) cells: Vec<(i64, i64)>,
}

impl Complex {
    pub(super) fn corner_at(&self, c: CornerKey) -> [f64; 2] {
        self.lattice.corner_position(c)
    }

    pub(super) fn new(profile: &Profile) -> Result<Complex, StepError> {
        let boundary = profile.boundary.clone();
        let lat = profile.lattice;
        let (lo, hi, extent) = match &boundary {
            Boundary::Circle(r) => ([-r, -r], [*r, *r], *r),
            Boundary::Polygon(v) => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for p in v {
                    for c in 0..2 {
                        lo[c] = lo[c].min(p[c]);
                        hi[c] = hi[c].max(p[c]);
                    }
                }
                let e = lo.iter().chain(&hi).fold(0.0f64, |m, x| m.max(x.abs()));
                (lo, hi, e)
            }
        };
        let tol = ON_TOLERANCE * (1.0 + extent);
        let mut cx = Complex {
            boundary,
            lattice: lat,
            tol,
            clips: HashMap::default(),
            vertices: HashMap::default(),
            next_on_rim: HashMap::default(),
            rim: Vec::new(),
            cells: Vec::new(),
        };
        let s = lat.row_spacing();
        let j0 = ((lo[1] - lat.origin[1]) / s).floor() as i64 - 2;
        let j1 = ((hi[1] - lat.origin[1]) / s).ceil() as i64 + 2;
        let sides = lat.sides();
        for j in j0..=j1 {
            let i0 = lat.column_of(lo[0], j).floor() as i64 - 2;
            let i1 = lat.column_of(hi[0], j).ceil() as i64 + 2;
            let deep = profile.instanced.and_then(|n| n.deep(j));
            let mut i = i0 - 1;
            while i < i1 {
                i += 1;
                if let Some((_, b)) = deep.filter(|(a, b)| (*a..=*b).contains(&i)) {
                    i = b; // every edge of these cells is between instanced cells
                    continue;
                }
                let keys: Vec<CornerKey> = (0..sides).map(|k| lat.corner_key(i, j, k)).collect();
                let mut touches = false;
                for k in 0..sides {
                    let e = edge_key(keys[k], keys[(k + 1) % sides]);
                    let clip = match cx.clips.get(&e) {
                        Some(c) => *c,
                        None => {
                            let c = cx.clip_edge(e);
                            cx.clips.insert(e, c);
                            c
                        }
                    };
                    touches |= clip.inside.is_some();
                }
                if touches || cx.contains_outline(i, j) {
                    cx.cells.push((i, j));
                }
            }
        }
        // Polygon corners are rim vertices unless a cell corner sits on them.
        if let Boundary::Polygon(v) = &cx.boundary {
            let v = v.clone();
            for (k, p) in v.iter().enumerate() {
                let taken = cx
                    .vertices
                    .iter()
                    .any(|(key, x)| matches!(key, VKey::Corner(_)) && dist(x.at, *p) <= tol);
                if !taken {
                    cx.vertices.insert(
                        VKey::OutlineCorner(k),
                        Vertex {
                            at: *p,
                            rim: Some(k as f64),
                        },
                    );
                }
            }
        }
        let mut rim: Vec<(f64, VKey)> = cx
            .vertices
            .iter()
            .filter_map(|(k, v)| v.rim.map(|t| (t, *k)))
            .collect();
        if rim.is_empty() {
            // A circle inside one cell: one seam vertex at angle 0.
            if let Boundary::Circle(r) = cx.boundary {
                cx.vertices.insert(
                    VKey::Seam,
                    Vertex {
                        at: [r, 0.0],
                        rim: Some(0.0),
                    },
                );
                rim.push((0.0, VKey::Seam));
            }
        }
        rim.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for w in rim.windows(2) {
            if w[1].0 - w[0].0 <= 0.0 {
                return Err(geometry(format!(
                    "two rim vertices coincide on the outline at parameter {} (a bug)",
                    w[0].0
                )));
            }
        }
        cx.rim = rim.iter().map(|x| x.1).collect();
        for (k, key) in cx.rim.iter().enumerate() {
            cx.next_on_rim.insert(*key, cx.rim[(k + 1) % cx.rim.len()]);
        }
        Ok(cx)
    }

    /// True when the outline lies wholly inside cell `(i, j)` (a tiny plate): a circle when
    /// its centre is at least r inside every cell edge, a polygon when all its corners are
    /// inside. (One point of the outline inside is not enough: a cell can hold a cap of the
    /// disc thinner than the tolerance, which no clipped edge bounds.)
    pub(super) fn contains_outline(&self, i: i64, j: i64) -> bool {
        let lat = self.lattice;
        let n = lat.sides();
        let corners: Vec<[f64; 2]> = (0..n)
            .map(|k| self.corner_at(lat.corner_key(i, j, k)))
            .collect();
        // Distance of `q` inside the line of edge k (positive inside the cell).
        let inside = |k: usize, q: [f64; 2]| {
            let (a, b) = (corners[k], corners[(k + 1) % n]);
            cross(sub(b, a), sub(q, a)) / dist(a, b)
        };
        match &self.boundary {
            Boundary::Circle(r) => (0..n).all(|k| inside(k, [0.0, 0.0]) >= *r),
            Boundary::Polygon(v) => v.iter().all(|q| (0..n).all(|k| inside(k, *q) > 0.0)),
        }
    }

    /// Registers a vertex (first registration wins; all registrations of one key agree).
    pub(super) fn vertex(&mut self, key: VKey, at: [f64; 2], on_rim: bool) -> VKey {
        let rim = on_rim.then(|| self.boundary.param(at));
        self.vertices.entry(key).or_insert(Vertex { at, rim });
        key
    }

    /// A crossing at `p`: a polygon corner when within the tolerance of one.
    pub(super) fn crossing(&mut self, key: VKey, p: [f64; 2]) -> VKey {
        if let Boundary::Polygon(v) = &self.boundary
            && let Some(k) = v.iter().position(|c| dist(*c, p) <= self.tol)
        {
            let c = v[k];
            self.vertices
                .entry(VKey::OutlineCorner(k))
                .or_insert(Vertex {
                    at: c,
                    rim: Some(k as f64),
                });
            return VKey::OutlineCorner(k);
        }
        self.vertex(key, p, true)
    }

    pub(super) fn clip_edge(&mut self, e: EdgeKey) -> Clip {
        let (a, b) = (self.corner_at(e.0), self.corner_at(e.1));
        let (sa, sb) = (self.boundary.inside(a), self.boundary.inside(b));
        let tol = self.tol;
        let on = move |s: f64| s.abs() <= tol;
        let in_ = move |s: f64| s > tol;
        let corner = move |cx: &mut Complex, key: CornerKey, p: [f64; 2], s: f64| {
            cx.vertex(VKey::Corner(key), p, on(s))
        };
        // Both ends inside or on: the whole edge (the outline is convex).
        if (in_(sa) || on(sa)) && (in_(sb) || on(sb)) {
            let va = corner(self, e.0, a, sa);
            let vb = corner(self, e.1, b, sb);
            return Clip {
                inside: Some((va, vb)),
            };
        }
        let Some((t0, t1)) = self.boundary.clip(a, b, self.tol) else {
            return Clip { inside: None };
        };
        let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let start = if in_(sa) || on(sa) {
            corner(self, e.0, a, sa)
        } else {
            self.crossing(VKey::Crossing(e, 0), at(t0))
        };
        let end = if in_(sb) || on(sb) {
            corner(self, e.1, b, sb)
        } else {
            self.crossing(VKey::Crossing(e, 1), at(t1))
        };
        let (pa, pb) = (self.vertices[&start].at, self.vertices[&end].at);
        if start == end || dist(pa, pb) <= self.tol {
            // Only a touching point inside: nothing of the edge is inside.
            return Clip { inside: None };
        }
        Clip {
            inside: Some((start, end)),
        }
    }

    /// The oriented curves of cell `(i, j)`'s clipped face, counter-clockwise, or `None` when
    /// nothing of the cell is inside.
    pub(super) fn cell_loop(&self, i: i64, j: i64) -> Result<Option<Vec<(EKey, bool)>>, StepError> {
        let lat = self.lattice;
        let n = lat.sides();
        let mut segments: Vec<(VKey, VKey)> = Vec::with_capacity(n);
        for k in 0..n {
            let (c0, c1) = (lat.corner_key(i, j, k), lat.corner_key(i, j, (k + 1) % n));
            let e = edge_key(c0, c1);
            let clip = self
                .clips
                .get(&e)
                .ok_or_else(|| geometry(format!("cell edge {e:?} was not clipped (a bug)")))?;
            if let Some((a, b)) = clip.inside {
                segments.push(if c0 == e.0 { (a, b) } else { (b, a) });
            }
        }
        let mut steps = Vec::new();
        if segments.is_empty() {
            // The outline inside this one cell: the whole rim.
            let first = *self
                .rim
                .first()
                .ok_or_else(|| geometry("an outline without rim vertices (a bug)".into()))?;
            self.rim_path(first, first, true, &mut steps)?;
            return Ok(Some(steps));
        }
        for (m, &(a, b)) in segments.iter().enumerate() {
            steps.push(EKey::line(a, b));
            let next = segments[(m + 1) % segments.len()].0;
            if next != b {
                self.rim_path(b, next, false, &mut steps)?;
            }
        }
        Ok(Some(steps))
    }

    /// Appends the rim pieces from `from` counter-clockwise to `to` (all the way round when
    /// `full`).
    pub(super) fn rim_path(
        &self,
        from: VKey,
        to: VKey,
        full: bool,
        steps: &mut Vec<(EKey, bool)>,
    ) -> Result<(), StepError> {
        let mut at = from;
        let mut first = true;
        for _ in 0..=self.rim.len() {
            if at == to && !(full && first) {
                return Ok(());
            }
            first = false;
            let next = *self.next_on_rim.get(&at).ok_or_else(|| {
                geometry(format!(
                    "{at:?} ends a cell's inside part but is not on the rim (a bug)"
                ))
            })?;
            steps.push(self.rim_piece(at, next));
            at = next;
        }
        Err(geometry(format!(
            "the rim path from {from:?} never reaches {to:?} (a bug)"
        )))
    }

    /// The rim piece from `a` to the next rim vertex `b`, forward.
    pub(super) fn rim_piece(&self, a: VKey, b: VKey) -> (EKey, bool) {
        match self.boundary {
            Boundary::Circle(_) => (EKey::Arc(a, b), true),
            Boundary::Polygon(_) => EKey::line(a, b),
        }
    }

    /// Area enclosed by a loop of steps (arcs bulge outward), mm².
    pub(super) fn loop_area(&self, steps: &[(EKey, bool)]) -> f64 {
        let mut area = 0.0;
        for &(e, fwd) in steps {
            let (a, b) = ends(e, fwd);
            let (pa, pb) = (self.vertices[&a].at, self.vertices[&b].at);
            area += cross(pa, pb) / 2.0;
            if let (EKey::Arc(..), Boundary::Circle(r)) = (e, &self.boundary) {
                let t = self.arc_angle(a, b);
                area += r * r / 2.0 * (t - t.sin());
            }
        }
        area
    }

    /// Counter-clockwise angle of the arc from `a` to `b` (a full turn when equal).
    pub(super) fn arc_angle(&self, a: VKey, b: VKey) -> f64 {
        let (ta, tb) = (
            self.vertices[&a].rim.unwrap_or(0.0),
            self.vertices[&b].rim.unwrap_or(0.0),
        );
        let d = tb - ta;
        if d > 0.0 { d } else { d + 2.0 * PI }
    }
}

/// A top (and bottom) face to write: its outer loop, its holes' centres, its area without
/// the holes.
pub(super) type PlanarFace = (Vec<(EKey, bool)>, Vec<[f64; 2]>, f64);

/// Cells merged into one top (and one bottom) face: GROUP × GROUP of them, so a face holds
/// at most GROUP² inner wires.
pub const GROUP: i64 = 2;

/// The start and end of a curve used in direction `fwd`.
pub(super) fn ends(e: EKey, fwd: bool) -> (VKey, VKey) {
    let (a, b) = match e {
        EKey::Line(a, b) | EKey::Arc(a, b) => (a, b),
    };
    if fwd { (a, b) } else { (b, a) }
}

/// The boundary of the union of cell loops: steps used in both directions (shared edges) are
/// dropped and the rest chained into one loop. `None` when the rest is not one simple loop
/// (cells that meet only at a corner, or not at all).
pub(super) fn merge_loops<'s>(
    loops: impl Iterator<Item = &'s [(EKey, bool)]>,
) -> Option<Vec<(EKey, bool)>> {
    let mut count: HashMap<EKey, (u32, u32)> = HashMap::default();
    let mut order = Vec::new();
    for l in loops {
        for &(e, fwd) in l {
            let c = count.entry(e).or_insert((0, 0));
            if fwd {
                c.0 += 1;
            } else {
                c.1 += 1;
            }
            order.push((e, fwd));
        }
    }
    let rest: Vec<(EKey, bool)> = order
        .into_iter()
        .filter(|(e, _)| count.get(e).is_some_and(|c| *c == (1, 0) || *c == (0, 1)))
        .collect();
    if rest.is_empty() || count.values().any(|c| c.0 > 1 || c.1 > 1) {
        return None;
    }
    let mut from: HashMap<VKey, usize> = HashMap::default();
    for (k, &(e, fwd)) in rest.iter().enumerate() {
        if from.insert(ends(e, fwd).0, k).is_some() {
            return None; // two boundary steps leave one vertex: a pinch
        }
    }
    let mut out = Vec::with_capacity(rest.len());
    let mut k = 0;
    for _ in 0..rest.len() {
        out.push(rest[k]);
        let end = ends(rest[k].0, rest[k].1).1;
        k = *from.get(&end)?;
        if k == 0 {
            break;
        }
    }
    (out.len() == rest.len() && k == 0).then_some(out)
}

pub(super) fn edge_key(a: CornerKey, b: CornerKey) -> EdgeKey {
    if a <= b { (a, b) } else { (b, a) }
}
