//! Pass 2 of the exact flat or bent B-rep ([`super::prism`] has the topology and why): the
//! entity writer that turns the clipped cell complex into Part 21 entities. It writes each
//! profile vertex and edge once in two copies (LC side z = 0, scene side z = H, or the two
//! cylinders of a bent plate), the vertical or radial edges, each hole's wall faces and
//! inner bounds, the top and bottom face of each cell group and the rim's side faces, and it
//! keeps the running totals (faces, edges, vertices, the divergence-theorem flux and every
//! edge's uses by direction) that [`super::prism::write_profile`] checks at the end.

use rustc_hash::FxHashMap as HashMap;
use std::io::Write;

use super::StepError;
use super::bent::{Along, Bent, along};
use super::cells::{Acc, Complex, EKey, EdgeIds, VKey, VertexIds, ends, geometry, reference_point};
use super::outline::{dist, sub, unit};
use super::part21::{Part21Writer, Real, SharedIds};
use super::prism::Boundary;
use crate::geometry::lattice::CellLattice;

/// Direction and vector entities, shared by all parallel lines.
pub(super) struct Directions {
    cache: HashMap<[i64; 2], (u64, u64)>,
}

impl Directions {
    /// `(DIRECTION, VECTOR)` ids of unit direction `d` (z = 0).
    fn get<W: Write>(
        &mut self,
        p: &mut Part21Writer<W>,
        d: [f64; 2],
    ) -> Result<(u64, u64), StepError> {
        let key = d.map(|c| (c * 1e12).round() as i64);
        if let Some(&ids) = self.cache.get(&key) {
            return Ok(ids);
        }
        let dir = p.direction([d[0], d[1], 0.0])?;
        let v = p.entity(format_args!("VECTOR('',#{dir},1.)"))?;
        self.cache.insert(key, (dir, v));
        Ok((dir, v))
    }
}

/// The writer's state in pass 2.
pub(super) struct Writer<'c, W: Write> {
    pub(super) p: Part21Writer<W>,
    pub(super) shared: SharedIds,
    cx: &'c Complex,
    h: f64,
    dirs: Directions,
    vertex_ids: HashMap<VKey, VertexIds>,
    edge_ids: HashMap<EKey, EdgeIds>,
    verticals: HashMap<VKey, u64>,
    /// `CIRCLE`s of a circle outline at z = 0 and z = H, and its cylinder.
    circle: Option<(u64, u64, u64)>,
    top_plane: u64,
    bottom_plane: u64,
    pub(super) faces: Vec<u64>,
    pub(super) acc: Acc,
    /// The bend, when writing a bent plate.
    pub(super) bent: Option<Bent<'c>>,
}

impl<'c, W: Write> Writer<'c, W> {
    /// A writer over the cell complex `cx` of a plate of height `h`, with the top and bottom
    /// surfaces `(top, bottom)` already written.
    pub(super) fn new(
        p: Part21Writer<W>,
        shared: SharedIds,
        cx: &'c Complex,
        h: f64,
        (top_plane, bottom_plane): (u64, u64),
        bent: Option<Bent<'c>>,
    ) -> Self {
        Writer {
            p,
            shared,
            cx,
            h,
            dirs: Directions {
                cache: HashMap::default(),
            },
            vertex_ids: HashMap::default(),
            edge_ids: HashMap::default(),
            verticals: HashMap::default(),
            circle: None,
            top_plane,
            bottom_plane,
            faces: Vec::new(),
            acc: Acc::default(),
            bent,
        }
    }

    /// The direction, vector and normal entities of each edge of the hole polygon `template`.
    pub(super) fn hole_dirs(
        &mut self,
        template: &[[f64; 2]],
    ) -> Result<Vec<HoleEdgeDir>, StepError> {
        let mut dirs = Vec::with_capacity(template.len());
        for k in 0..template.len() {
            let (a, c) = (template[k], template[(k + 1) % template.len()]);
            let d = unit(sub(c, a)).ok_or_else(|| {
                geometry(format!("hole edge {k} from {a:?} to {c:?} has no length"))
            })?;
            let (direction, vector) = self.dirs.get(&mut self.p, d)?;
            let normal_id = self.p.direction([d[1], -d[0], 0.0])?;
            dirs.push(HoleEdgeDir {
                direction,
                vector,
                normal_id,
                normal: [d[1], -d[0]],
                d,
            });
        }
        Ok(dirs)
    }
}

impl<W: Write> Writer<'_, W> {
    /// The LC-side and scene-side positions of profile point `at`.
    fn place(&self, at: [f64; 2]) -> ([f64; 3], [f64; 3]) {
        match &self.bent {
            Some(b) => (b.point(at, 0.0), b.point(at, self.h)),
            None => ([at[0], at[1], 0.0], [at[0], at[1], self.h]),
        }
    }

    /// On a bent plate, writes the two copies (LC side, scene side) of the profile segment
    /// `pa → pb` of direction `d` between the given vertices: circle arcs about the axis
    /// along x, lines parallel to the axis along y. `None` when flat.
    fn bent_edge(
        &mut self,
        pa: [f64; 2],
        pb: [f64; 2],
        d: [f64; 2],
        bottom: (u64, u64),
        top: (u64, u64),
    ) -> Result<Option<EdgeIds>, StepError> {
        let Some(b) = self.bent.as_mut() else {
            return Ok(None);
        };
        let p = &mut self.p;
        let (cb, ct, sense) = match along(d)? {
            Along::X(s) => (
                b.circle(p, pa[1], false)?,
                b.circle(p, pa[1], true)?,
                s > 0.0,
            ),
            Along::Y(s) => {
                let (_, v) = self.dirs.get(p, [0.0, s])?;
                let (qb, qt) = (b.point(pa, 0.0), b.point(pa, self.h));
                let pb3 = p.point(qb)?;
                let pt3 = p.point(qt)?;
                let lb = p.entity(format_args!("LINE('',#{pb3},#{v})"))?;
                let lt = p.entity(format_args!("LINE('',#{pt3},#{v})"))?;
                (lb, lt, true)
            }
        };
        let _ = pb;
        let sense = super::part21::logical(sense);
        let eb = p.entity(format_args!(
            "EDGE_CURVE('',#{},#{},#{cb},{sense})",
            bottom.0, bottom.1
        ))?;
        let et = p.entity(format_args!(
            "EDGE_CURVE('',#{},#{},#{ct},{sense})",
            top.0, top.1
        ))?;
        Ok(Some(EdgeIds {
            bottom: eb,
            top: et,
        }))
    }

    fn vertex(&mut self, key: VKey) -> Result<VertexIds, StepError> {
        if let Some(&ids) = self.vertex_ids.get(&key) {
            return Ok(ids);
        }
        let at = self.cx.vertices[&key].at;
        let (qb, qt) = self.place(at);
        let p = &mut self.p;
        let point_bottom = p.point(qb)?;
        let point_top = p.point(qt)?;
        let bottom = p.entity(format_args!("VERTEX_POINT('',#{point_bottom})"))?;
        let top = p.entity(format_args!("VERTEX_POINT('',#{point_top})"))?;
        let ids = VertexIds {
            point_bottom,
            point_top,
            bottom,
            top,
        };
        self.acc.vertices += 2;
        self.vertex_ids.insert(key, ids);
        Ok(ids)
    }

    fn edge(&mut self, e: EKey) -> Result<EdgeIds, StepError> {
        if let Some(&ids) = self.edge_ids.get(&e) {
            return Ok(ids);
        }
        let (a, b) = ends(e, true);
        let (va, vb) = (self.vertex(a)?, self.vertex(b)?);
        let ids = match e {
            EKey::Line(..) => {
                let (pa, pb) = (self.cx.vertices[&a].at, self.cx.vertices[&b].at);
                let d = unit(sub(pb, pa))
                    .ok_or_else(|| geometry(format!("edge {a:?}–{b:?} has no length")))?;
                if let Some(ids) =
                    self.bent_edge(pa, pb, d, (va.bottom, vb.bottom), (va.top, vb.top))?
                {
                    self.acc.edges += 2;
                    self.edge_ids.insert(e, ids);
                    return Ok(ids);
                }
                let (_, v) = self.dirs.get(&mut self.p, d)?;
                let p = &mut self.p;
                let lb = p.entity(format_args!("LINE('',#{},#{v})", va.point_bottom))?;
                let bottom = p.entity(format_args!(
                    "EDGE_CURVE('',#{},#{},#{lb},.T.)",
                    va.bottom, vb.bottom
                ))?;
                let lt = p.entity(format_args!("LINE('',#{},#{v})", va.point_top))?;
                let top = p.entity(format_args!(
                    "EDGE_CURVE('',#{},#{},#{lt},.T.)",
                    va.top, vb.top
                ))?;
                EdgeIds { bottom, top }
            }
            EKey::Arc(..) => {
                if self.bent.is_some() {
                    return Err(geometry(
                        "a bent circle outline has no exact B-rep (a bug)".into(),
                    ));
                }
                let (cb, ct, _) = self.circle()?;
                let p = &mut self.p;
                let bottom = p.entity(format_args!(
                    "EDGE_CURVE('',#{},#{},#{cb},.T.)",
                    va.bottom, vb.bottom
                ))?;
                let top = p.entity(format_args!(
                    "EDGE_CURVE('',#{},#{},#{ct},.T.)",
                    va.top, vb.top
                ))?;
                EdgeIds { bottom, top }
            }
        };
        self.acc.edges += 2;
        self.edge_ids.insert(e, ids);
        Ok(ids)
    }

    fn circle(&mut self) -> Result<(u64, u64, u64), StepError> {
        if let Some(c) = self.circle {
            return Ok(c);
        }
        let Boundary::Circle(r) = self.cx.boundary else {
            return Err(geometry("an arc on a polygon outline (a bug)".into()));
        };
        let s = &self.shared;
        let (origin, up, x_axis) = (s.origin, s.up, s.x_axis);
        let p = &mut self.p;
        let axis_bottom = p.entity(format_args!(
            "AXIS2_PLACEMENT_3D('',#{origin},#{up},#{x_axis})"
        ))?;
        let cb = p.entity(format_args!("CIRCLE('',#{axis_bottom},{})", Real(r)))?;
        let top_centre = p.point([0.0, 0.0, self.h])?;
        let axis_top = p.entity(format_args!(
            "AXIS2_PLACEMENT_3D('',#{top_centre},#{up},#{x_axis})"
        ))?;
        let ct = p.entity(format_args!("CIRCLE('',#{axis_top},{})", Real(r)))?;
        let cyl = p.entity(format_args!(
            "CYLINDRICAL_SURFACE('',#{axis_bottom},{})",
            Real(r)
        ))?;
        self.circle = Some((cb, ct, cyl));
        Ok((cb, ct, cyl))
    }

    fn vertical(&mut self, key: VKey) -> Result<u64, StepError> {
        if let Some(&id) = self.verticals.get(&key) {
            return Ok(id);
        }
        let v = self.vertex(key)?;
        let up = match self.bent.as_mut() {
            Some(b) => b.radial(&mut self.p, self.cx.vertices[&key].at[0])?,
            None => self.shared.up_vector,
        };
        let p = &mut self.p;
        let line = p.entity(format_args!("LINE('',#{},#{up})", v.point_bottom))?;
        let id = p.entity(format_args!(
            "EDGE_CURVE('',#{},#{},#{line},.T.)",
            v.bottom, v.top
        ))?;
        self.acc.edges += 1;
        self.verticals.insert(key, id);
        Ok(id)
    }

    fn oriented(&mut self, edge: u64, forward: bool) -> Result<u64, StepError> {
        self.acc.used(edge, forward);
        self.p.oriented_edge(edge, forward)
    }

    /// Writes a loop of oriented edges and its bound; returns the bound's id.
    fn bound(&mut self, edges: &[(u64, bool)], outer: bool) -> Result<u64, StepError> {
        let mut oe = Vec::with_capacity(edges.len());
        for &(e, f) in edges {
            oe.push(self.oriented(e, f)?);
        }
        let lp = self
            .p
            .entity_with_list(format_args!("EDGE_LOOP('',"), oe.into_iter(), ")")?;
        let kind = if outer {
            "FACE_OUTER_BOUND"
        } else {
            "FACE_BOUND"
        };
        self.p.entity(format_args!("{kind}('',#{lp},.T.)"))
    }

    /// Writes hole wire of cell centre `c` (vertices, edges, wall faces) and returns its top and
    /// bottom inner bounds.
    pub(super) fn hole(
        &mut self,
        c: [f64; 2],
        template: &[[f64; 2]],
        dirs: &[HoleEdgeDir],
    ) -> Result<(u64, u64), StepError> {
        let m = template.len();
        let h = self.h;
        let o = reference_point(h);
        let mut pts = Vec::with_capacity(m);
        for q in template {
            let (qb, qt) = self.place([c[0] + q[0], c[1] + q[1]]);
            let p = &mut self.p;
            let pb = p.point(qb)?;
            let pt = p.point(qt)?;
            let vb = p.entity(format_args!("VERTEX_POINT('',#{pb})"))?;
            let vt = p.entity(format_args!("VERTEX_POINT('',#{pt})"))?;
            pts.push((pb, pt, vb, vt));
        }
        // Per edge k: [bottom, top, vertical at k].
        let mut edges = Vec::with_capacity(m);
        for k in 0..m {
            let (pb, pt, vb, vt) = pts[k];
            let (_, _, vb1, vt1) = pts[(k + 1) % m];
            let v = dirs[k].vector;
            let q0 = [c[0] + template[k][0], c[1] + template[k][1]];
            let q1 = [
                c[0] + template[(k + 1) % m][0],
                c[1] + template[(k + 1) % m][1],
            ];
            let up = match self.bent.as_mut() {
                Some(b) => b.radial(&mut self.p, q0[0])?,
                None => self.shared.up_vector,
            };
            let (eb, et) = match self.bent_edge(q0, q1, dirs[k].d, (vb, vb1), (vt, vt1))? {
                Some(ids) => (ids.bottom, ids.top),
                None => {
                    let p = &mut self.p;
                    let lb = p.entity(format_args!("LINE('',#{pb},#{v})"))?;
                    let eb = p.entity(format_args!("EDGE_CURVE('',#{vb},#{vb1},#{lb},.T.)"))?;
                    let lt = p.entity(format_args!("LINE('',#{pt},#{v})"))?;
                    let et = p.entity(format_args!("EDGE_CURVE('',#{vt},#{vt1},#{lt},.T.)"))?;
                    (eb, et)
                }
            };
            let p = &mut self.p;
            let lv = p.entity(format_args!("LINE('',#{pb},#{up})"))?;
            let ev = p.entity(format_args!("EDGE_CURVE('',#{vb},#{vt},#{lv},.T.)"))?;
            edges.push([eb, et, ev]);
        }
        for k in 0..m {
            let [eb, et, ev] = edges[k];
            let ev1 = edges[(k + 1) % m][2];
            let bound = self.bound(&[(eb, true), (ev1, true), (et, false), (ev, false)], true)?;
            let (q0, q1) = (template[k], template[(k + 1) % m]);
            let n = dirs[k].normal;
            let q = [c[0] + q0[0], c[1] + q0[1]];
            let normal = match &self.bent {
                Some(b) => {
                    let bn = b.normal(n, q[0])?;
                    self.p.direction(bn)?
                }
                None => dirs[k].normal_id,
            };
            let p = &mut self.p;
            let ax = p.entity(format_args!(
                "AXIS2_PLACEMENT_3D('',#{},#{normal},#{})",
                pts[k].0, dirs[k].direction
            ))?;
            let pl = p.entity(format_args!("PLANE('',#{ax})"))?;
            let face = p.entity(format_args!("ADVANCED_FACE('',(#{bound}),#{pl},.T.)"))?;
            self.faces.push(face);
            let len = dist(q0, q1);
            self.acc.flux += match &self.bent {
                Some(b) => b.wall_flux(n, q, len),
                None => {
                    let rel = [q[0] - o[0], q[1] - o[1]];
                    (rel[0] * n[0] + rel[1] * n[1]) * len * h
                }
            };
        }
        self.acc.faces += m as u64;
        self.acc.edges += 3 * m as u64;
        self.acc.vertices += 2 * m as u64;
        let top: Vec<(u64, bool)> = (0..m).map(|k| (edges[k][1], true)).collect();
        let top_bound = self.bound(&top, false)?;
        let bottom: Vec<(u64, bool)> = (0..m).rev().map(|k| (edges[k][0], false)).collect();
        let bottom_bound = self.bound(&bottom, false)?;
        Ok((top_bound, bottom_bound))
    }

    /// Writes the top and bottom faces bounded by `steps`, with the holes' inner bounds
    /// `(top, bottom)`.
    pub(super) fn cell_faces(
        &mut self,
        steps: &[(EKey, bool)],
        holes: &[(u64, u64)],
    ) -> Result<(), StepError> {
        let mut top = Vec::with_capacity(steps.len());
        let mut bottom = Vec::with_capacity(steps.len());
        for &(e, fwd) in steps {
            let ids = self.edge(e)?;
            top.push((ids.top, fwd));
            bottom.push((ids.bottom, !fwd));
        }
        bottom.reverse();
        let outer_top = self.bound(&top, true)?;
        let outer_bottom = self.bound(&bottom, true)?;
        let (top_sense, bottom_sense) = match &self.bent {
            Some(b) => (b.scene_sense(), !b.scene_sense()),
            None => (true, true),
        };
        for (outer, level, plane, sense) in [
            (outer_top, 0, self.top_plane, top_sense),
            (outer_bottom, 1, self.bottom_plane, bottom_sense),
        ] {
            let bounds = std::iter::once(outer).chain(
                holes
                    .iter()
                    .map(move |h| if level == 0 { h.0 } else { h.1 }),
            );
            let face = self.p.entity_with_list(
                format_args!("ADVANCED_FACE('',"),
                bounds,
                &format!(",#{plane},{})", super::part21::logical(sense)),
            )?;
            self.faces.push(face);
        }
        self.acc.faces += 2;
        Ok(())
    }

    /// Writes the side face of the rim piece `a → b`.
    pub(super) fn side_face(&mut self, a: VKey, b: VKey) -> Result<(), StepError> {
        let piece = self.cx.rim_piece(a, b);
        self.wall_face(a, b, piece)
    }

    /// Writes the wall face standing on the profile curve `e` from `a` to `b` (used in
    /// direction `fwd` by the top face it bounds), whose outward normal points to the right
    /// of `a → b`: a rim piece, or an edge between a kept cell and an instanced one.
    pub(super) fn wall_face(
        &mut self,
        a: VKey,
        b: VKey,
        (e, fwd): (EKey, bool),
    ) -> Result<(), StepError> {
        let ids = self.edge(e)?;
        let (va, vb) = (self.vertical(a)?, self.vertical(b)?);
        let bound = self.bound(
            &[(ids.bottom, fwd), (vb, true), (ids.top, !fwd), (va, false)],
            true,
        )?;
        let (pa, pb) = (self.cx.vertices[&a].at, self.cx.vertices[&b].at);
        let h = self.h;
        let o = reference_point(h);
        let surface = match (e, &self.cx.boundary) {
            (EKey::Arc(..), &Boundary::Circle(r)) => {
                let t = self.cx.arc_angle(a, b);
                // ∫ (x − o)·n dA over the patch: (x − o)·n = r, area r·Δθ·H.
                self.acc.flux += r * r * t * h;
                self.circle()?.2
            }
            (EKey::Arc(..), Boundary::Polygon(_)) => {
                return Err(geometry("an arc on a polygon outline (a bug)".into()));
            }
            (EKey::Line(..), _) => {
                let d = unit(sub(pb, pa))
                    .ok_or_else(|| geometry(format!("wall {a:?}–{b:?} has no length")))?;
                let (d, n3) = match &self.bent {
                    Some(bent) => {
                        let d = match along(d)? {
                            Along::X(s) => [s, 0.0],
                            Along::Y(s) => [0.0, s],
                        };
                        let n = [d[1], -d[0]];
                        self.acc.flux += bent.wall_flux(n, pa, dist(pa, pb));
                        (d, bent.normal(n, pa[0])?)
                    }
                    None => {
                        let n = [d[1], -d[0]];
                        self.acc.flux +=
                            ((pa[0] - o[0]) * n[0] + (pa[1] - o[1]) * n[1]) * dist(pa, pb) * h;
                        (d, [n[0], n[1], 0.0])
                    }
                };
                let (dir, _) = self.dirs.get(&mut self.p, d)?;
                let normal = self.p.direction(n3)?;
                let point = self.vertex(a)?.point_bottom;
                let ax = self.p.entity(format_args!(
                    "AXIS2_PLACEMENT_3D('',#{point},#{normal},#{dir})"
                ))?;
                self.p.entity(format_args!("PLANE('',#{ax})"))?
            }
        };
        let face = self
            .p
            .entity(format_args!("ADVANCED_FACE('',(#{bound}),#{surface},.T.)"))?;
        self.faces.push(face);
        self.acc.faces += 1;
        Ok(())
    }
}

/// Direction, vector and side-face normal entities of one hole-template edge.
#[derive(Debug, Clone, Copy)]
pub(super) struct HoleEdgeDir {
    direction: u64,
    vector: u64,
    normal_id: u64,
    /// The outward normal of the wall face (into the hole), (d_y, −d_x).
    normal: [f64; 2],
    /// The edge's unit direction.
    d: [f64; 2],
}

/// The hole polygon relative to its centre, in top-face order (clockwise from +z).
pub(super) fn hole_template(lat: &CellLattice) -> Vec<[f64; 2]> {
    let s = lat.sides();
    // polygon_vertex is counter-clockwise; the top face's inner wire runs clockwise.
    (0..s)
        .map(|k| lat.polygon_vertex([0.0, 0.0], lat.hole, (s - k) % s))
        .collect()
}
