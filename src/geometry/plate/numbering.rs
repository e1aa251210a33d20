//! Vertex numbering: ids are computed, not looked up.
//!
//! The rim block (outline, then rim holes) comes first, then row by row the corner levels the
//! row is the first to touch and the row's hole vertices; each group is top layer then bottom
//! layer. A corner level is a list of disjoint intervals of corner indices with their id
//! offsets, so the id of any vertex is a short search, and the header (exact counts and
//! bounding box) follows in closed form.

use std::collections::BTreeMap;

use super::{Level, Plate, RowIds, VRef};
use crate::geometry::GeometryError;
use crate::mesh::{Aabb, MeshError, MeshHeader, VertexId};

impl Plate {
    /// Builds the corner levels and assigns every id range.
    pub(super) fn number_vertices(&mut self) -> Result<(), GeometryError> {
        let lat = self.layout.lattice;
        let s = self.sides();
        let mut spans: BTreeMap<i64, Vec<(i64, i64)>> = BTreeMap::new();
        for row in &self.layout.rows {
            let Some((c0, c1)) = row.interior else {
                continue;
            };
            for k in 0..s {
                let (l, k0) = lat.corner_key(c0, row.j, k);
                let (_, k1) = lat.corner_key(c1, row.j, k);
                spans.entry(l).or_default().push((k0, k1));
            }
        }
        let (Some(&lmin), Some(&lmax)) = (spans.keys().next(), spans.keys().next_back()) else {
            // No interior cell: everything is rim.
            self.row_ids = Vec::new();
            return Ok(());
        };
        self.level_min = lmin;
        self.levels = vec![Level::default(); (lmax - lmin + 1) as usize];
        for (l, mut iv) in spans {
            iv.sort_unstable();
            let level = &mut self.levels[(l - lmin) as usize];
            for (lo, hi) in iv {
                match level.intervals.last_mut() {
                    Some(last) if lo <= last.1 + 1 => last.1 = last.1.max(hi),
                    _ => level.intervals.push((lo, hi, 0)),
                }
            }
            let mut off = 0;
            for iv in &mut level.intervals {
                iv.2 = off;
                off += (iv.1 - iv.0 + 1) as u64;
            }
            level.count = off;
        }
        let mut next_id = self.rim_block_len();
        let mut next_level = lmin;
        let mut row_ids = Vec::with_capacity(self.layout.rows.len());
        for row in &self.layout.rows {
            let first = next_level;
            if row.interior.is_some() {
                let top = *lat.levels_of_row(row.j).end();
                while next_level <= top {
                    let level = &mut self.levels[(next_level - lmin) as usize];
                    level.base = next_id;
                    next_id += 2 * level.count;
                    next_level += 1;
                }
            }
            row_ids.push(RowIds {
                levels: (first, next_level - 1),
                holes_base: next_id,
            });
            next_id += 2 * s as u64 * row.interior_count();
        }
        self.row_ids = row_ids;
        if next_id > u64::from(u32::MAX) {
            return Err(GeometryError::TooLarge {
                what: "vertex count (u32 indices)",
                value: next_id,
                limit: u64::from(u32::MAX),
                holes: self.layout.holes,
            });
        }
        Ok(())
    }

    pub(super) fn level(&self, l: i64) -> Option<&Level> {
        self.levels.get(usize::try_from(l - self.level_min).ok()?)
    }

    /// Id of a vertex reference on the top (`bottom = false`) or bottom layer; a corner
    /// outside the numbered levels is [`MeshError::UnknownCorner`] (never vertex 0).
    pub(super) fn id(&self, v: VRef, bottom: bool) -> Result<u32, MeshError> {
        let s = self.sides() as u64;
        let n_o = self.outline.vertices().len() as u64;
        let id = match v {
            VRef::Outline(k) => k as u64 + if bottom { n_o } else { 0 },
            VRef::RimHole(r, k) => {
                2 * n_o + r as u64 * 2 * s + k as u64 + if bottom { s } else { 0 }
            }
            VRef::Corner(key) => {
                let unknown = || MeshError::UnknownCorner {
                    level: key.0,
                    index: key.1,
                };
                let level = self.level(key.0).ok_or_else(unknown)?;
                let off = level.offset(key.1).ok_or_else(unknown)?;
                level.base + off + if bottom { level.count } else { 0 }
            }
        };
        Ok(VertexId::new(id)?.get())
    }

    /// Ids of three vertex references on one layer.
    pub(super) fn ids3(&self, f: [VRef; 3], bottom: bool) -> Result<[u32; 3], MeshError> {
        Ok([
            self.id(f[0], bottom)?,
            self.id(f[1], bottom)?,
            self.id(f[2], bottom)?,
        ])
    }

    /// Position of a vertex reference in the plane.
    pub(super) fn pos2(&self, v: VRef) -> [f64; 2] {
        let lat = &self.layout.lattice;
        match v {
            VRef::Outline(k) => self.outline.vertices()[k],
            VRef::RimHole(r, k) => {
                let (i, j) = self.rim_holes[r];
                lat.polygon_vertex(lat.centre(i, j), lat.hole, k)
            }
            VRef::Corner(key) => lat.corner_position(key),
        }
    }

    pub(super) fn compute_header(&self) -> Result<MeshHeader, GeometryError> {
        let s = self.sides() as u64;
        let n_o = self.outline.vertices().len() as u64;
        let interior = self.layout.interior_count();
        let holes = self.layout.holes;
        let corner_vertices: u64 = self.levels.iter().map(|l| 2 * l.count).sum();
        let vertices = self.rim_block_len() + corner_vertices + interior * 2 * s;
        let triangles =
            2 * self.rim_faces.len() as u64 + 2 * n_o + holes * 2 * s + interior * 4 * s;
        let mut bbox = Aabb::empty();
        for v in self.outline.vertices() {
            bbox.extend([v[0], v[1], 0.0]);
            bbox.extend([v[0], v[1], self.spec.height]);
        }
        if vertices > u64::from(u32::MAX) {
            return Err(GeometryError::TooLarge {
                what: "vertex count (u32 indices)",
                value: vertices,
                limit: u64::from(u32::MAX),
                holes: self.layout.holes,
            });
        }
        Ok(MeshHeader {
            vertices,
            triangles,
            bbox,
        })
    }
}
