//! The faceted B-rep of any closed, consistently oriented triangle mesh: one planar
//! `ADVANCED_FACE` per triangle, one `EDGE_CURVE` per mesh edge shared by its two triangles,
//! one `VERTEX_POINT` per mesh vertex. Coplanar triangles are not merged.

use std::io::Write;

use super::part21::{Part21Writer, write_brep, write_header, write_tail};
use super::{FACETED_BREP, SINGLE_SOLID, StepError, StepInfo};
use crate::mesh::{IndexedMesh, Point3};

/// Writes a closed, outward-oriented triangle mesh as a faceted B-rep into `out`.
///
/// Refuses a mesh that is not a closed 2-manifold with consistent winding (an edge not used
/// exactly once in each direction), has a degenerate triangle, or encloses a non-positive
/// volume (inside out).
pub fn write_faceted_step<W: Write>(
    mesh: &IndexedMesh,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    let bad = |reason: String| StepError::Geometry {
        format: "STEP",
        reason,
    };
    let n = mesh.positions.len();
    for (i, q) in mesh.positions.iter().enumerate() {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(bad(format!("vertex {i} is {q:?}")));
        }
    }
    // Undirected edges in order of first use → (edge index, uses from low to high id, uses
    // from high to low id). The use counters saturate at u8::MAX: a count that wrapped could
    // come back to 1 and let a broken mesh pass the once-each-way check below.
    let mut edge_of: rustc_hash::FxHashMap<(u32, u32), (u32, u8, u8)> =
        rustc_hash::FxHashMap::default();
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (from, to) = (tri[k], tri[(k + 1) % 3]);
            if from as usize >= n || to as usize >= n || from == to {
                return Err(bad(format!("triangle {t} {tri:?} has a bad vertex index")));
            }
            let key = (from.min(to), from.max(to));
            let next = u32::try_from(edges.len()).map_err(|_| {
                bad(format!(
                    "the mesh has more than {} edges, the most this writer indexes",
                    u32::MAX
                ))
            })?;
            let uses = edge_of.entry(key).or_insert((next, 0, 0));
            if uses.0 == next {
                edges.push(key);
            }
            if from < to {
                uses.1 = uses.1.saturating_add(1);
            } else {
                uses.2 = uses.2.saturating_add(1);
            }
        }
    }
    let times = |u: u8| {
        if u == u8::MAX {
            format!("{u} or more")
        } else {
            u.to_string()
        }
    };
    if let Some((k, u)) = edge_of.iter().find(|(_, u)| u.1 != 1 || u.2 != 1) {
        return Err(bad(format!(
            "edge {k:?} is used {} times forward and {} times backward; a faceted B-rep needs \
             a closed, consistently oriented mesh (once each way)",
            times(u.1),
            times(u.2)
        )));
    }
    let mut p = Part21Writer::new(out, path);
    let shared = write_header(
        &mut p,
        "Soller collimator, faceted B-rep (planar triangles), lengths in millimetres",
        "Soller collimator, lengths in mm",
        file_name,
    )?;
    let sub = |a: Point3, b: Point3| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let mut point = Vec::with_capacity(n);
    let mut vertex = Vec::with_capacity(n);
    for &q in &mesh.positions {
        let pt = p.point(q)?;
        point.push(pt);
        vertex.push(p.entity(format_args!("VERTEX_POINT('',#{pt})"))?);
    }
    // Edge: direction, vector, line, edge curve; keep the curve and direction ids.
    let mut edge_ids = Vec::with_capacity(edges.len());
    for &(a, e) in &edges {
        let d = sub(mesh.positions[e as usize], mesh.positions[a as usize]);
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if l.is_nan() || l <= 0.0 {
            return Err(bad(format!("edge ({a}, {e}) has no length")));
        }
        let dir = p.direction([d[0] / l, d[1] / l, d[2] / l])?;
        let v = p.entity(format_args!("VECTOR('',#{dir},1.)"))?;
        let line = p.entity(format_args!("LINE('',#{},#{v})", point[a as usize]))?;
        let ec = p.entity(format_args!(
            "EDGE_CURVE('',#{},#{},#{line},.T.)",
            vertex[a as usize], vertex[e as usize]
        ))?;
        edge_ids.push((ec, dir));
    }
    let o = [0.0; 3];
    let mut flux = 0.0;
    // Each triangle writes 9 entities, its face last.
    let first_face = p.next_id + 8;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let q = tri.map(|i| mesh.positions[i as usize]);
        let (u, v) = (sub(q[1], q[0]), sub(q[2], q[0]));
        let cr = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let l = (cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]).sqrt();
        if l.is_nan() || l <= 0.0 {
            return Err(bad(format!("triangle {t} {tri:?} is degenerate")));
        }
        let r = sub(q[0], o);
        flux += (r[0] * cr[0] + r[1] * cr[1] + r[2] * cr[2]) / 2.0;
        let normal = p.direction([cr[0] / l, cr[1] / l, cr[2] / l])?;
        let mut oe = [0u64; 3];
        let mut ref_dir = 0;
        for k in 0..3 {
            let (a, e) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(e), a.max(e));
            let idx = edge_of.get(&key).map(|x| x.0 as usize).ok_or_else(|| {
                bad(format!(
                    "edge {key:?} of triangle {t} was not indexed (a bug)"
                ))
            })?;
            let (ec, dir) = edge_ids[idx];
            if k == 0 {
                ref_dir = dir;
            }
            oe[k] = p.oriented_edge(ec, a < e)?;
        }
        let lp = p.entity(format_args!(
            "EDGE_LOOP('',(#{},#{},#{}))",
            oe[0], oe[1], oe[2]
        ))?;
        let bound = p.entity(format_args!("FACE_OUTER_BOUND('',#{lp},.T.)"))?;
        let ax = p.entity(format_args!(
            "AXIS2_PLACEMENT_3D('',#{},#{normal},#{ref_dir})",
            point[tri[0] as usize]
        ))?;
        let pl = p.entity(format_args!("PLANE('',#{ax})"))?;
        let face = p.entity(format_args!("ADVANCED_FACE('',(#{bound}),#{pl},.T.)"))?;
        if face != first_face + 9 * t as u64 {
            return Err(bad(format!(
                "face {t} has id {face}, not as laid out (a bug)"
            )));
        }
    }
    let volume = flux / 3.0;
    if volume.is_nan() || volume <= 0.0 {
        return Err(bad(format!(
            "the mesh encloses {volume} mm³: it is inside out or empty"
        )));
    }
    let nt = mesh.triangles.len() as u64;
    let representation = write_brep(
        &mut p,
        &shared,
        "collimator",
        (0..nt).map(|t| first_face + 9 * t),
    )?;
    let entities = write_tail(&mut p, &shared, representation)?;
    let (w, bytes, sha256) = p.out.finish();
    Ok((
        StepInfo {
            format: "STEP AP214 (ISO 10303-21)",
            solid_kind: FACETED_BREP,
            unit: "mm",
            outline: "triangles",
            structure: SINGLE_SOLID,
            solids: 1,
            shells: 1,
            cell_instances: 0,
            row_products: 0,
            faces: nt,
            edges: edges.len() as u64,
            vertices: n as u64,
            entities,
            volume_mm3: volume,
            bytes,
            sha256,
        },
        w,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit cube as a triangle mesh: 12 faces, 18 edges, 8 vertices, V = 1.
    #[test]
    fn faceted_cube_and_refusals() {
        let positions: Vec<Point3> = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles: Vec<[u32; 3]> = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        let mesh = IndexedMesh {
            positions,
            triangles,
        };
        let (info, _) = write_faceted_step(&mesh, Vec::new(), "c.step", "<t>").unwrap();
        assert_eq!((info.faces, info.edges, info.vertices), (12, 18, 8));
        assert!((info.volume_mm3 - 1.0).abs() < 1e-15);
        let mut flipped = mesh.clone();
        for t in &mut flipped.triangles {
            t.swap(1, 2);
        }
        let e = write_faceted_step(&flipped, Vec::new(), "c.step", "<t>").unwrap_err();
        assert!(e.to_string().contains("inside out"), "{e}");
        let mut open = mesh.clone();
        open.triangles.pop();
        let e = write_faceted_step(&open, Vec::new(), "c.step", "<t>").unwrap_err();
        assert!(e.to_string().contains("0 times backward"), "{e}");
    }
}
