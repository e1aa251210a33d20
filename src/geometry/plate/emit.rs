//! Streaming the plate: vertices in id order, and the triangles of each row right after its
//! vertices, so sinks see edges close together and memory stays bounded by one row plus the
//! rim.
//!
//! Interior cells are annuli between the cell polygon and the hole (2·S triangles on top, on
//! the bottom and on the hole wall); walls are vertical quads split in two. A bent plate goes
//! through [`BendSink`] on its way to the sink.

use super::{Plate, RowIds, VRef};
use crate::geometry::bend::{Bend, BendSink};
use crate::geometry::layout::Row;
use crate::mesh::{MeshError, MeshSink, Point3, VertexId};

impl Plate {
    /// Streams the mesh into `sink`.
    pub fn emit<S: MeshSink + ?Sized>(&self, sink: &mut S) -> Result<(), MeshError> {
        self.emit_with_progress(sink, &mut |_| {})
    }

    /// Streams the mesh into `sink`, calling `progress(rows_done)` after each row.
    pub fn emit_with_progress<S: MeshSink + ?Sized>(
        &self,
        sink: &mut S,
        progress: &mut dyn FnMut(usize),
    ) -> Result<(), MeshError> {
        match &self.bend {
            None => self.emit_flat(sink, progress),
            Some((bend, table)) => {
                let mut bent = BendSink::new(bend, Some(table), sink);
                self.emit_flat(&mut bent, progress)
            }
        }
    }

    /// Streams the flat mesh.
    pub(super) fn emit_flat<S: MeshSink + ?Sized>(
        &self,
        sink: &mut S,
        progress: &mut dyn FnMut(usize),
    ) -> Result<(), MeshError> {
        sink.begin(&self.header)?;
        self.emit_rim(sink)?;
        // Rows.
        for (ri, row) in self.layout.rows.iter().enumerate() {
            if let Some(ids) = self.row_ids.get(ri) {
                self.emit_row(sink, row, ids)?;
            }
            progress(ri + 1);
        }
        sink.finish()
    }

    /// Streams a sample of the mesh, for size estimates of formats whose bytes per element
    /// vary (compressed 3MF): the whole rim block (outline and rim-hole vertices, rim faces,
    /// outline and rim-hole walls) into `rim`, then whole rows from the middle of the plate
    /// into `rows` until at least `min_triangles` triangles were sent or the rows run out.
    /// Ids and positions are the real ones (a bent plate's positions bent), but the sample is
    /// not a mesh: no `begin` or `finish`, rows refer to corners they do not send, and a bent
    /// plate's cut vertices and split triangles are missing. Costs the rim plus the sample,
    /// not the holes.
    pub fn emit_sample<S: MeshSink + ?Sized>(
        &self,
        rim: &mut S,
        rows: &mut S,
        min_triangles: u64,
    ) -> Result<(), MeshError> {
        let bend = self.bend.as_ref().map(|(b, _)| b);
        self.emit_rim(&mut Mapped { bend, sink: rim })?;
        let mut out = Mapped { bend, sink: rows };
        let n = self.layout.rows.len();
        let s = self.sides() as u64;
        let mut sent = 0u64;
        for ri in (n / 2..n).chain(0..n / 2) {
            if sent >= min_triangles {
                break;
            }
            let (Some(row), Some(ids)) = (self.layout.rows.get(ri), self.row_ids.get(ri)) else {
                continue;
            };
            self.emit_row(&mut out, row, ids)?;
            sent += 6 * s * row.interior_count();
        }
        Ok(())
    }

    /// The rim block: its vertices (outline top, outline bottom, rim holes top then bottom
    /// each), the rim faces top and bottom, the outline wall and the rim holes' walls.
    fn emit_rim<S: MeshSink + ?Sized>(&self, sink: &mut S) -> Result<(), MeshError> {
        let h = self.spec.height;
        let s = self.sides();
        let lat = &self.layout.lattice;
        let at = |p: [f64; 2], z: f64| [p[0], p[1], z];

        // Rim block vertices: outline top, outline bottom, rim holes (top then bottom each).
        let ov = self.outline.vertices();
        let mut id = 0u64;
        for z in [h, 0.0] {
            for &p in ov {
                sink.vertex(VertexId::new(id)?.get(), at(p, z))?;
                id += 1;
            }
        }
        for &(i, j) in &self.rim_holes {
            let c = lat.centre(i, j);
            for z in [h, 0.0] {
                for k in 0..s {
                    sink.vertex(
                        VertexId::new(id)?.get(),
                        at(lat.polygon_vertex(c, lat.hole, k), z),
                    )?;
                    id += 1;
                }
            }
        }
        // Rim faces, top and bottom.
        for f in &self.rim_faces {
            let p = f.map(|v| self.pos2(v));
            let top = self.ids3(*f, false)?;
            let bot = self.ids3(*f, true)?;
            sink.triangle(top, [at(p[0], h), at(p[1], h), at(p[2], h)])?;
            sink.triangle(
                [bot[0], bot[2], bot[1]],
                [at(p[0], 0.0), at(p[2], 0.0), at(p[1], 0.0)],
            )?;
        }
        // Outline wall.
        let n_o = ov.len();
        for k in 0..n_o {
            let k1 = (k + 1) % n_o;
            let (a, b) = (VRef::Outline(k), VRef::Outline(k1));
            wall_quad(
                sink,
                [self.id(a, true)?, self.id(b, true)?],
                [self.id(a, false)?, self.id(b, false)?],
                [ov[k], ov[k1]],
                h,
            )?;
        }
        // Rim hole walls: the hole boundary runs counter-clockwise, so the wall faces into
        // the hole when walked in reverse.
        for r in 0..self.rim_holes.len() {
            let (i, j) = self.rim_holes[r];
            let c = lat.centre(i, j);
            for k in 0..s {
                let k1 = (k + 1) % s;
                let (a, b) = (VRef::RimHole(r, k), VRef::RimHole(r, k1));
                let (pa, pb) = (
                    lat.polygon_vertex(c, lat.hole, k),
                    lat.polygon_vertex(c, lat.hole, k1),
                );
                wall_quad(
                    sink,
                    [self.id(b, true)?, self.id(a, true)?],
                    [self.id(b, false)?, self.id(a, false)?],
                    [pb, pa],
                    h,
                )?;
            }
        }

        Ok(())
    }

    fn emit_row<S: MeshSink + ?Sized>(
        &self,
        sink: &mut S,
        row: &Row,
        ids: &RowIds,
    ) -> Result<(), MeshError> {
        let Some((c0, c1)) = row.interior else {
            return Ok(());
        };
        let h = self.spec.height;
        let s = self.sides();
        let lat = &self.layout.lattice;
        // Corner levels first touched by this row.
        for l in ids.levels.0..=ids.levels.1 {
            let Some(level) = self.level(l) else {
                continue;
            };
            let mut id = level.base;
            for z in [h, 0.0] {
                for &(lo, hi, _) in &level.intervals {
                    for k in lo..=hi {
                        let p = lat.corner_position((l, k));
                        sink.vertex(VertexId::new(id)?.get(), [p[0], p[1], z])?;
                        id += 1;
                    }
                }
            }
        }
        let mut hole = [[0.0; 2]; 6];
        let mut corner = [[0.0; 2]; 6];
        let mut cid = [[0u32; 6]; 2];
        for i in c0..=c1 {
            let c = lat.centre(i, row.j);
            let base = VertexId::new(ids.holes_base + (i - c0) as u64 * 2 * s as u64)?;
            // The hole's 2·S ids `base ..= base + 2S − 1` all fit u32 (checked here once),
            // so the u32 sums below cannot wrap.
            base.offset(2 * s as u64 - 1)?;
            let base = base.get();
            for k in 0..s {
                hole[k] = lat.polygon_vertex(c, lat.hole, k);
                let key = lat.corner_key(i, row.j, k);
                corner[k] = lat.corner_position(key);
                cid[0][k] = self.id(VRef::Corner(key), false)?;
                cid[1][k] = self.id(VRef::Corner(key), true)?;
            }
            for (layer, z) in [(0u32, h), (1u32, 0.0)] {
                for (k, p) in hole.iter().enumerate().take(s) {
                    sink.vertex(base + layer * s as u32 + k as u32, [p[0], p[1], z])?;
                }
            }
            let ht = |k: usize| base + k as u32;
            let hb = |k: usize| base + (s + k) as u32;
            for k in 0..s {
                let k1 = (k + 1) % s;
                let (o0, o1, i0, i1) = (corner[k], corner[k1], hole[k], hole[k1]);
                // Top annulus trapezoid, counter-clockwise seen from +z.
                sink.triangle(
                    [cid[0][k], cid[0][k1], ht(k1)],
                    [[o0[0], o0[1], h], [o1[0], o1[1], h], [i1[0], i1[1], h]],
                )?;
                sink.triangle(
                    [cid[0][k], ht(k1), ht(k)],
                    [[o0[0], o0[1], h], [i1[0], i1[1], h], [i0[0], i0[1], h]],
                )?;
                // Bottom, reversed.
                sink.triangle(
                    [cid[1][k], hb(k1), cid[1][k1]],
                    [
                        [o0[0], o0[1], 0.0],
                        [i1[0], i1[1], 0.0],
                        [o1[0], o1[1], 0.0],
                    ],
                )?;
                sink.triangle(
                    [cid[1][k], hb(k), hb(k1)],
                    [
                        [o0[0], o0[1], 0.0],
                        [i0[0], i0[1], 0.0],
                        [i1[0], i1[1], 0.0],
                    ],
                )?;
                // Hole wall, facing into the hole.
                wall_quad(sink, [hb(k1), hb(k)], [ht(k1), ht(k)], [i1, i0], h)?;
            }
        }
        Ok(())
    }
}

/// A vertical quad over the segment `p[0] → p[1]`, facing to the right of that direction
/// (outward for a counter-clockwise outer boundary). `bottom`/`top` are the ids at z = 0 and
/// z = h.
fn wall_quad<S: MeshSink + ?Sized>(
    sink: &mut S,
    bottom: [u32; 2],
    top: [u32; 2],
    p: [[f64; 2]; 2],
    h: f64,
) -> Result<(), MeshError> {
    let b0: Point3 = [p[0][0], p[0][1], 0.0];
    let b1: Point3 = [p[1][0], p[1][1], 0.0];
    let t0: Point3 = [p[0][0], p[0][1], h];
    let t1: Point3 = [p[1][0], p[1][1], h];
    sink.triangle([bottom[0], bottom[1], top[1]], [b0, b1, t1])?;
    sink.triangle([bottom[0], top[1], top[0]], [b0, t1, t0])
}

/// Passes a sample on with its positions bent (or unchanged when flat).
struct Mapped<'a, S: ?Sized> {
    bend: Option<&'a Bend>,
    sink: &'a mut S,
}

impl<S: MeshSink + ?Sized> MeshSink for Mapped<'_, S> {
    fn begin(&mut self, header: &crate::mesh::MeshHeader) -> Result<(), MeshError> {
        self.sink.begin(header)
    }
    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        let p = self.bend.map_or(p, |b| b.map(p));
        self.sink.vertex(id, p)
    }
    fn triangle(&mut self, ids: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        let p = self.bend.map_or(p, |b| p.map(|q| b.map(q)));
        self.sink.triangle(ids, p)
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        self.sink.finish()
    }
}
