//! Slicing and bending a flat stream on its way to the output sink.
//!
//! Each flat triangle is cut by the planes it crosses into convex pieces, fanned into
//! triangles, and every vertex is mapped by [`Bend::map`]. Vertices created on a cut (a flat
//! edge crossing a plane) are numbered right after their block's own vertices; the counting
//! pass ([`BendTable::measure`]) records per block how many come before it, so the writing
//! pass can number forward references and announce exact counts.

use std::collections::HashMap;

use super::Bend;
use crate::mesh::{Aabb, MeshError, MeshHeader, MeshSink, Point3, VertexId};

/// What the counting pass learns: per block, its first flat id and the number of crossing
/// vertices created before it; the exact totals and bounding box of the bent mesh.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BendTable {
    /// `(first flat id, flat vertices, crossings created before this block)`.
    blocks: Vec<(u64, u64, u64)>,
    /// Header of the bent mesh.
    pub header: Option<MeshHeader>,
}

impl BendTable {
    /// Runs the counting pass over a flat stream produced by `emit_flat`.
    pub fn measure(
        bend: &Bend,
        emit_flat: impl FnOnce(&mut dyn MeshSink) -> Result<(), MeshError>,
    ) -> Result<BendTable, MeshError> {
        let mut sink = BendSink::new(bend, None, CountSink::default());
        emit_flat(&mut sink)?;
        let BendSink { blocks, out, .. } = sink;
        let table = BendTable {
            blocks: blocks.done,
            header: Some(MeshHeader {
                vertices: out.vertices,
                triangles: out.triangles,
                bbox: out.bbox,
            }),
        };
        Ok(table)
    }
}

/// Counts and boxes what the counting pass would emit.
#[derive(Debug, Default)]
struct CountSink {
    vertices: u64,
    triangles: u64,
    bbox: Aabb,
}

impl MeshSink for CountSink {
    fn begin(&mut self, _h: &MeshHeader) -> Result<(), MeshError> {
        self.bbox = Aabb::empty();
        Ok(())
    }
    fn vertex(&mut self, _id: u32, p: Point3) -> Result<(), MeshError> {
        self.vertices += 1;
        self.bbox.extend(p);
        Ok(())
    }
    fn triangle(&mut self, _ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        self.triangles += 1;
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}

/// Block bookkeeping shared by both passes.
#[derive(Debug, Default)]
struct Blocks {
    /// Finished and current blocks: (first flat id, flat count, crossings before).
    done: Vec<(u64, u64, u64)>,
    /// Crossings created in the current block so far.
    created_here: u64,
    /// Crossings created before the current block.
    created_before: u64,
    /// The last call was a triangle (so the next vertex opens a block).
    after_triangle: bool,
}

/// An edge of the flat mesh (smaller id first) and a cut index.
type CrossKey = (u32, u32, usize);

/// A polygon vertex while slicing: out id, flat position, and the flat edge (if any) that the
/// polygon edge from this vertex to the next one lies on.
#[derive(Debug, Clone, Copy)]
struct PV {
    id: u32,
    p: Point3,
    edge: Option<(u32, u32)>,
}

/// Slices and bends a flat stream on its way to `out`. See the module docs.
pub struct BendSink<'a, S> {
    bend: &'a Bend,
    table: Option<&'a BendTable>,
    out: S,
    blocks: Blocks,
    crossings: HashMap<CrossKey, u32>,
}

impl<'a, S: MeshSink> BendSink<'a, S> {
    /// A bending adapter; `table` is `None` in the counting pass and the measured table in
    /// the real one.
    pub fn new(bend: &'a Bend, table: Option<&'a BendTable>, out: S) -> Self {
        BendSink {
            bend,
            table,
            out,
            blocks: Blocks::default(),
            crossings: HashMap::new(),
        }
    }

    /// The wrapped sink.
    pub fn into_inner(self) -> S {
        self.out
    }

    /// Out id of a flat vertex id; a flat id before the first measured block is
    /// [`MeshError::UnknownVertex`] (never shifted by 0 silently).
    fn out_id(&self, flat: u32) -> Result<u32, MeshError> {
        let before = match self.table {
            Some(t) => {
                let k = t.blocks.partition_point(|b| b.0 <= u64::from(flat));
                match k.checked_sub(1).and_then(|k| t.blocks.get(k)) {
                    Some(b) => b.2,
                    None => {
                        return Err(MeshError::UnknownVertex {
                            id: flat,
                            context: "bend: flat vertex before the first measured block",
                        });
                    }
                }
            }
            // Counting pass: ids are not used, only counted.
            None => 0,
        };
        Ok(VertexId::new(u64::from(flat) + before)?.get())
    }

    fn new_crossing(&mut self, key: CrossKey, p: Point3) -> Result<u32, MeshError> {
        if let Some(id) = self.crossings.remove(&key) {
            return Ok(id);
        }
        let Some(&(start, count, before)) = self.blocks.done.last() else {
            return Err(MeshError::UnknownVertex {
                id: key.0,
                context: "bend: a triangle crossed a cut before any vertex arrived",
            });
        };
        let id = VertexId::new(start + count + before + self.blocks.created_here)?.get();
        self.blocks.created_here += 1;
        self.crossings.insert(key, id);
        let q = self.bend.map(p);
        self.out.vertex(id, q)?;
        Ok(id)
    }

    fn emit_piece(&mut self, poly: &[PV]) -> Result<(), MeshError> {
        for i in 1..poly.len().saturating_sub(1) {
            let (a, b, c) = (poly[0], poly[i], poly[i + 1]);
            self.out.triangle(
                [a.id, b.id, c.id],
                [self.bend.map(a.p), self.bend.map(b.p), self.bend.map(c.p)],
            )?;
        }
        Ok(())
    }
}

impl<S: MeshSink> MeshSink for BendSink<'_, S> {
    fn begin(&mut self, _flat: &MeshHeader) -> Result<(), MeshError> {
        let header = match self.table.and_then(|t| t.header) {
            Some(h) => h,
            None => MeshHeader {
                vertices: 0,
                triangles: 0,
                bbox: Aabb::empty(),
            },
        };
        self.blocks = Blocks {
            after_triangle: true,
            ..Blocks::default()
        };
        self.out.begin(&header)
    }

    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        if self.blocks.after_triangle {
            self.blocks.created_before += self.blocks.created_here;
            self.blocks.created_here = 0;
            self.blocks
                .done
                .push((u64::from(id), 0, self.blocks.created_before));
            self.blocks.after_triangle = false;
        }
        if let Some(last) = self.blocks.done.last_mut() {
            last.1 += 1;
        }
        let out = self.out_id(id)?;
        self.out.vertex(out, self.bend.map(p))
    }

    fn triangle(&mut self, ids: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        self.blocks.after_triangle = true;
        let lo = p.iter().map(|q| q[0]).fold(f64::INFINITY, f64::min);
        let hi = p.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        let cuts = self.bend.cuts_between(lo, hi);
        let mut poly: Vec<PV> = (0..3)
            .map(|k| {
                let (a, b) = (ids[k], ids[(k + 1) % 3]);
                Ok(PV {
                    id: self.out_id(a)?,
                    p: p[k],
                    edge: Some((a.min(b), a.max(b))),
                })
            })
            .collect::<Result<_, MeshError>>()?;
        if cuts.is_empty() {
            return self.emit_piece(&poly);
        }
        // Edges on the polygon come from this triangle's own ids, so the lookup cannot miss;
        // if it ever did, the crossing would be placed on a wrong edge: an error, not vertex 0.
        let flat_pos = |id: u32| -> Result<Point3, MeshError> {
            match ids.iter().position(|&i| i == id) {
                Some(k) => Ok(p[k]),
                None => Err(MeshError::UnknownVertex {
                    id,
                    context: "bend: polygon edge end is not a vertex of its triangle",
                }),
            }
        };
        let snap = self.bend.snap;
        for k in cuts {
            let c = self.bend.cuts[k];
            let side = |v: &PV| {
                if v.p[0] < c - snap {
                    -1
                } else if v.p[0] > c + snap {
                    1
                } else {
                    0
                }
            };
            let sides: Vec<i32> = poly.iter().map(side).collect();
            if !sides.contains(&1) {
                break; // nothing right of this cut, nor of any later one
            }
            if !sides.contains(&-1) {
                continue;
            }
            let n = poly.len();
            let mut left: Vec<PV> = Vec::with_capacity(n + 2);
            let mut right: Vec<PV> = Vec::with_capacity(n + 2);
            for i in 0..n {
                let v = poly[i];
                let (sv, sw) = (sides[i], sides[(i + 1) % n]);
                match sv {
                    -1 => left.push(v),
                    1 => right.push(v),
                    _ => {
                        left.push(PV {
                            edge: if sw == -1 { v.edge } else { None },
                            ..v
                        });
                        right.push(PV {
                            edge: if sw == 1 { v.edge } else { None },
                            ..v
                        });
                    }
                }
                if sv * sw == -1 {
                    let Some((ea, eb)) = v.edge else {
                        return Err(MeshError::Protocol(
                            "bend: a cut crossed an internal chord".into(),
                        ));
                    };
                    let (pa, pb) = (flat_pos(ea)?, flat_pos(eb)?);
                    let t = (c - pa[0]) / (pb[0] - pa[0]);
                    let q = [c, pa[1] + t * (pb[1] - pa[1]), pa[2] + t * (pb[2] - pa[2])];
                    let x = self.new_crossing((ea, eb, k), q)?;
                    let on_edge = PV {
                        id: x,
                        p: q,
                        edge: v.edge,
                    };
                    let chord = PV {
                        edge: None,
                        ..on_edge
                    };
                    if sv == -1 {
                        left.push(chord);
                        right.push(on_edge);
                    } else {
                        right.push(chord);
                        left.push(on_edge);
                    }
                }
            }
            self.emit_piece(&left)?;
            poly = right;
        }
        self.emit_piece(&poly)
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        if !self.crossings.is_empty() {
            return Err(MeshError::Protocol(format!(
                "bend: {} crossing vertices were used by one triangle only",
                self.crossings.len()
            )));
        }
        self.out.finish()
    }
}
