//! The exact B-rep of a flat plate: a planar profile (the outline's wire and one inner wire
//! per hole, every inner wire a translate of one template) swept along +z by H.
//!
//! # Orientation
//!
//! Wires are given in the order they bound the top face (normal +z): the outer wire
//! counter-clockwise, every inner wire clockwise. From that one convention everything follows:
//! the side face of the edge `p_k → p_{k+1}` has outward normal `(d_y, −d_x, 0)` (right of the
//! direction of travel — outward for the outline, into the hole for an inner wire) and loop
//! `bottom_k, vertical_{k+1}, top_k reversed, vertical_k reversed`; the top face uses the top
//! edges forward, the bottom face (normal −z) the bottom edges reversed. Every edge is then used
//! once in each direction. An inner wire wound the wrong way is *still* a consistent, closed
//! shell — of the plate with the hole's prism added instead of removed — so the writer refuses
//! wires by the sign of their shoelace area ([`StepError::Orientation`]), and afterwards checks
//! that the volume enclosed by the written faces (divergence theorem, each planar face
//! contributing `(p − o)·n·area`) equals H × the profile's area ([`StepError::Volume`]).
//!
//! # Streaming
//!
//! Entity ids are assigned sequentially and every block of a hole has the same size, so the
//! long lists at the end (the top and bottom faces' bounds, the shell's faces) are computed,
//! not stored: memory does not grow with the hole count.

use std::io::Write;

use super::part21::{Part21Writer, Real, SharedIds, write_header, write_tail};
use super::{EXACT_BREP, StepError, StepInfo, VOLUME_REL_TOL};
use crate::geometry::Plate;
use crate::model::Outline;

/// The outer wire of a prism.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outer {
    /// A polygon, counter-clockwise seen from +z.
    Polygon(Vec<[f64; 2]>),
    /// A circle of this radius about the origin.
    Circle(f64),
}

/// A prism: a planar profile (outer wire, translates of one inner wire) swept by `height`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Prism {
    pub height: f64,
    pub outer: Outer,
    /// The inner wire relative to each hole centre, in top-face order (clockwise from +z).
    pub hole: Vec<[f64; 2]>,
}

impl Prism {
    pub(crate) fn of_plate(plate: &Plate) -> Prism {
        let lat = plate.layout.lattice;
        let s = lat.sides();
        let outer = match plate.spec().outline {
            Outline::Circle { diameter } => Outer::Circle(diameter / 2.0),
            Outline::Rectangle { .. } => Outer::Polygon(plate.outline.vertices().to_vec()),
        };
        // polygon_vertex is counter-clockwise; the top face's inner wire runs clockwise.
        let hole = (0..s)
            .map(|k| lat.polygon_vertex([0.0, 0.0], lat.hole, (s - k) % s))
            .collect();
        Prism {
            height: plate.spec().height,
            outer,
            hole,
        }
    }
}

/// Shoelace area seen from +z (positive when counter-clockwise).
fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let m = pts.len();
    (0..m)
        .map(|k| {
            let (p, q) = (pts[k], pts[(k + 1) % m]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
        / 2.0
}

fn unit(v: [f64; 2]) -> Option<[f64; 2]> {
    let l = v[0].hypot(v[1]);
    (l.is_finite() && l > 0.0).then(|| [v[0] / l, v[1] / l])
}

/// Direction, vector and side-face normal entities of one wire edge.
#[derive(Debug, Clone, Copy)]
struct EdgeDir {
    d: u64,
    v: u64,
    n: u64,
    /// The outward normal of the side face, (d_y, −d_x).
    normal: [f64; 2],
}

fn write_edge_dirs<W: Write>(
    p: &mut Part21Writer<W>,
    pts: &[[f64; 2]],
) -> Result<Vec<EdgeDir>, StepError> {
    let m = pts.len();
    let mut out = Vec::with_capacity(m);
    for k in 0..m {
        let (a, c) = (pts[k], pts[(k + 1) % m]);
        let d = unit([c[0] - a[0], c[1] - a[1]]).ok_or_else(|| StepError::Geometry {
            format: "STEP",
            reason: format!("wire edge {k} from {a:?} to {c:?} has no length"),
        })?;
        let did = p.direction([d[0], d[1], 0.0])?;
        let v = p.entity(format_args!("VECTOR('',#{did},1.)"))?;
        let n = p.direction([d[1], -d[0], 0.0])?;
        out.push(EdgeDir {
            d: did,
            v,
            n,
            normal: [d[1], -d[0]],
        });
    }
    Ok(out)
}

/// The ids of a written wire that the top and bottom faces and the shell refer to.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WireIds {
    /// First side face; side face k is `first_face + FACE_STRIDE·k`.
    first_face: u64,
    top_bound: u64,
    bottom_bound: u64,
    /// Entities in the block.
    len: u64,
}

/// Entities written per side face (4 oriented edges, loop, bound, placement, plane, face).
const FACE_STRIDE: u64 = 9;

/// Running totals of a solid being written.
#[derive(Debug, Default)]
struct Acc {
    faces: u64,
    edges: u64,
    vertices: u64,
    /// Σ over faces of ∫ (x − o)·n dA, mm³ (three times the enclosed volume).
    flux: f64,
}

/// Reference point of the divergence-theorem volume: below the bottom face, so that every
/// face, the bottom one included, contributes.
fn reference_point(height: f64) -> [f64; 3] {
    [0.0, 0.0, -height]
}

/// Writes the vertices, edges and side faces of one polygon wire (top-face order), translated
/// by `c`, and its top and bottom loops.
#[allow(clippy::too_many_arguments)]
fn write_polygon_wire<W: Write>(
    p: &mut Part21Writer<W>,
    ids: &SharedIds,
    pts: &[[f64; 2]],
    c: [f64; 2],
    dirs: &[EdgeDir],
    h: f64,
    outer: bool,
    acc: &mut Acc,
    scratch: &mut Vec<[u64; 5]>,
) -> Result<WireIds, StepError> {
    let start = p.next_id;
    let m = pts.len();
    let o = reference_point(h);
    // [point bottom, point top, vertex bottom, vertex top, _]
    scratch.clear();
    for q in pts {
        let (x, y) = (c[0] + q[0], c[1] + q[1]);
        let pb = p.point([x, y, 0.0])?;
        let pt = p.point([x, y, h])?;
        let vb = p.entity(format_args!("VERTEX_POINT('',#{pb})"))?;
        let vt = p.entity(format_args!("VERTEX_POINT('',#{pt})"))?;
        scratch.push([pb, pt, vb, vt, 0]);
    }
    // Edges: [bottom, top, vertical] per k, stored in a second pass over scratch.
    let mut edges = Vec::with_capacity(m);
    for k in 0..m {
        let [pb, pt, vb, vt, _] = scratch[k];
        let [_, _, vb1, vt1, _] = scratch[(k + 1) % m];
        let v = dirs[k].v;
        let lb = p.entity(format_args!("LINE('',#{pb},#{v})"))?;
        let eb = p.entity(format_args!("EDGE_CURVE('',#{vb},#{vb1},#{lb},.T.)"))?;
        let lt = p.entity(format_args!("LINE('',#{pt},#{v})"))?;
        let et = p.entity(format_args!("EDGE_CURVE('',#{vt},#{vt1},#{lt},.T.)"))?;
        let lv = p.entity(format_args!("LINE('',#{pb},#{})", ids.up_vector))?;
        let ev = p.entity(format_args!("EDGE_CURVE('',#{vb},#{vt},#{lv},.T.)"))?;
        edges.push([eb, et, ev]);
    }
    // Side face k is the last of its FACE_STRIDE entities.
    let first_face = p.next_id + FACE_STRIDE - 1;
    for k in 0..m {
        let [eb, et, ev] = edges[k];
        let ev1 = edges[(k + 1) % m][2];
        let a = p.oriented_edge(eb, true)?;
        let bb = p.oriented_edge(ev1, true)?;
        let cc = p.oriented_edge(et, false)?;
        let d = p.oriented_edge(ev, false)?;
        let lp = p.entity(format_args!("EDGE_LOOP('',(#{a},#{bb},#{cc},#{d}))"))?;
        let bound = p.entity(format_args!("FACE_OUTER_BOUND('',#{lp},.T.)"))?;
        let ax = p.entity(format_args!(
            "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
            scratch[k][0], dirs[k].n, dirs[k].d
        ))?;
        let pl = p.entity(format_args!("PLANE('',#{ax})"))?;
        let face = p.entity(format_args!("ADVANCED_FACE('',(#{bound}),#{pl},.T.)"))?;
        if face != first_face + FACE_STRIDE * k as u64 {
            return Err(StepError::Geometry {
                format: "STEP",
                reason: format!("side face {k} has id {face}, not as laid out (a bug)"),
            });
        }
        let (q0, q1) = (pts[k], pts[(k + 1) % m]);
        let len = (q1[0] - q0[0]).hypot(q1[1] - q0[1]);
        let n = dirs[k].normal;
        let rel = [c[0] + q0[0] - o[0], c[1] + q0[1] - o[1]];
        acc.flux += (rel[0] * n[0] + rel[1] * n[1]) * len * h;
    }
    let top = (0..m)
        .map(|k| p.oriented_edge(edges[k][1], true))
        .collect::<Result<Vec<_>, _>>()?;
    let top_loop = p.entity_with_list(format_args!("EDGE_LOOP('',"), top.into_iter(), ")")?;
    let kind = if outer {
        "FACE_OUTER_BOUND"
    } else {
        "FACE_BOUND"
    };
    let top_bound = p.entity(format_args!("{kind}('',#{top_loop},.T.)"))?;
    let bottom = (0..m)
        .rev()
        .map(|k| p.oriented_edge(edges[k][0], false))
        .collect::<Result<Vec<_>, _>>()?;
    let bottom_loop = p.entity_with_list(format_args!("EDGE_LOOP('',"), bottom.into_iter(), ")")?;
    let bottom_bound = p.entity(format_args!("{kind}('',#{bottom_loop},.T.)"))?;
    acc.faces += m as u64;
    acc.edges += 3 * m as u64;
    acc.vertices += 2 * m as u64;
    Ok(WireIds {
        first_face,
        top_bound,
        bottom_bound,
        len: p.next_id - start,
    })
}

/// Writes a circular outer wire: two closed circle edges, a seam, one cylindrical face.
fn write_circle_wire<W: Write>(
    p: &mut Part21Writer<W>,
    ids: &SharedIds,
    r: f64,
    h: f64,
    acc: &mut Acc,
) -> Result<WireIds, StepError> {
    let start = p.next_id;
    let pb = p.point([r, 0.0, 0.0])?;
    let pt = p.point([r, 0.0, h])?;
    let vb = p.entity(format_args!("VERTEX_POINT('',#{pb})"))?;
    let vt = p.entity(format_args!("VERTEX_POINT('',#{pt})"))?;
    let ot = p.point([0.0, 0.0, h])?;
    let axb = p.entity(format_args!(
        "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
        ids.origin, ids.up, ids.x_axis
    ))?;
    let cb = p.entity(format_args!("CIRCLE('',#{axb},{})", Real(r)))?;
    let eb = p.entity(format_args!("EDGE_CURVE('',#{vb},#{vb},#{cb},.T.)"))?;
    let axt = p.entity(format_args!(
        "AXIS2_PLACEMENT_3D('',#{ot},#{},#{})",
        ids.up, ids.x_axis
    ))?;
    let ct = p.entity(format_args!("CIRCLE('',#{axt},{})", Real(r)))?;
    let et = p.entity(format_args!("EDGE_CURVE('',#{vt},#{vt},#{ct},.T.)"))?;
    let lv = p.entity(format_args!("LINE('',#{pb},#{})", ids.up_vector))?;
    let ev = p.entity(format_args!("EDGE_CURVE('',#{vb},#{vt},#{lv},.T.)"))?;
    let a = p.oriented_edge(eb, true)?;
    let bb = p.oriented_edge(ev, true)?;
    let cc = p.oriented_edge(et, false)?;
    let d = p.oriented_edge(ev, false)?;
    let lp = p.entity(format_args!("EDGE_LOOP('',(#{a},#{bb},#{cc},#{d}))"))?;
    let bound = p.entity(format_args!("FACE_OUTER_BOUND('',#{lp},.T.)"))?;
    let cyl = p.entity(format_args!("CYLINDRICAL_SURFACE('',#{axb},{})", Real(r)))?;
    let first_face = p.entity(format_args!("ADVANCED_FACE('',(#{bound}),#{cyl},.T.)"))?;
    let top = p.oriented_edge(et, true)?;
    let top_loop = p.entity(format_args!("EDGE_LOOP('',(#{top}))"))?;
    let top_bound = p.entity(format_args!("FACE_OUTER_BOUND('',#{top_loop},.T.)"))?;
    let bottom = p.oriented_edge(eb, false)?;
    let bottom_loop = p.entity(format_args!("EDGE_LOOP('',(#{bottom}))"))?;
    let bottom_bound = p.entity(format_args!("FACE_OUTER_BOUND('',#{bottom_loop},.T.)"))?;
    // ∫ (x − o)·n dA over the lateral surface: R · 2πRH (∫ n dA = 0 over a full turn).
    acc.flux += r * 2.0 * std::f64::consts::PI * r * h;
    acc.faces += 1;
    acc.edges += 3;
    acc.vertices += 2;
    Ok(WireIds {
        first_face,
        top_bound,
        bottom_bound,
        len: p.next_id - start,
    })
}

fn check_finite(what: &str, v: f64) -> Result<(), StepError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(StepError::Geometry {
            format: "STEP",
            reason: format!("{what} is {v}"),
        })
    }
}

/// Checks the winding of the profile's wires; returns (outer area, hole area), both signed.
fn check_profile(prism: &Prism) -> Result<(f64, f64), StepError> {
    check_finite("height", prism.height)?;
    if prism.height <= 0.0 {
        return Err(StepError::Geometry {
            format: "STEP",
            reason: format!("height {} mm is not positive", prism.height),
        });
    }
    let outer_area = match &prism.outer {
        Outer::Polygon(v) => {
            for q in v {
                check_finite("an outline vertex coordinate", q[0] + q[1])?;
            }
            signed_area(v)
        }
        Outer::Circle(r) => {
            check_finite("the outline radius", *r)?;
            std::f64::consts::PI * r * r
        }
    };
    if outer_area.is_nan() || outer_area <= 0.0 {
        return Err(StepError::Orientation {
            wire: "outer wire (outline)".into(),
            signed_area_mm2: outer_area,
            expected: "positive (counter-clockwise)",
        });
    }
    for q in &prism.hole {
        check_finite("a hole vertex offset", q[0] + q[1])?;
    }
    let hole_area = signed_area(&prism.hole);
    if hole_area.is_nan() || hole_area >= 0.0 {
        return Err(StepError::Orientation {
            wire: "inner wire (the hole polygon every hole is a translate of)".into(),
            signed_area_mm2: hole_area,
            expected: "negative (clockwise): the top face's inner wires run clockwise",
        });
    }
    Ok((outer_area, hole_area))
}

/// Writes the prism with one inner wire per centre. See the module docs.
pub(crate) fn write_prism<W: Write>(
    prism: &Prism,
    centres: impl Iterator<Item = [f64; 2]>,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    let (outer_area, hole_area) = check_profile(prism)?;
    let h = prism.height;
    let mut p = Part21Writer::new(out, path);
    let shared = write_header(
        &mut p,
        "Soller collimator, exact B-rep, lengths in millimetres",
        file_name,
    )?;
    let mut acc = Acc::default();
    let mut scratch = Vec::new();
    let (outer_ids, outer_faces, outline) = match &prism.outer {
        Outer::Polygon(v) => {
            let dirs = write_edge_dirs(&mut p, v)?;
            let ids = write_polygon_wire(
                &mut p,
                &shared,
                v,
                [0.0, 0.0],
                &dirs,
                h,
                true,
                &mut acc,
                &mut scratch,
            )?;
            (ids, v.len() as u64, "polygon")
        }
        Outer::Circle(r) => (
            write_circle_wire(&mut p, &shared, *r, h, &mut acc)?,
            1,
            "circle (exact)",
        ),
    };
    let hole_dirs = write_edge_dirs(&mut p, &prism.hole)?;
    let mut first: Option<WireIds> = None;
    let mut holes = 0u64;
    for centre in centres {
        check_finite("a hole centre coordinate", centre[0] + centre[1])?;
        let ids = write_polygon_wire(
            &mut p,
            &shared,
            &prism.hole,
            centre,
            &hole_dirs,
            h,
            false,
            &mut acc,
            &mut scratch,
        )?;
        let f = *first.get_or_insert(ids);
        let shift = holes * f.len;
        if ids.first_face != f.first_face + shift || ids.top_bound != f.top_bound + shift {
            return Err(StepError::Geometry {
                format: "STEP",
                reason: format!("hole block {holes} is not laid out like the first (a bug)"),
            });
        }
        holes += 1;
    }
    let stride = first.map_or(0, |f| f.len);
    let nth = |i: u64, id: u64| id + i * stride;
    let f = first.unwrap_or(outer_ids);
    let n_holes = if first.is_some() { holes } else { 0 };
    let profile_area = outer_area + n_holes as f64 * hole_area;
    let o = reference_point(h);

    let ot = p.point([0.0, 0.0, h])?;
    let axt = p.entity(format_args!(
        "AXIS2_PLACEMENT_3D('',#{ot},#{},#{})",
        shared.up, shared.x_axis
    ))?;
    let plt = p.entity(format_args!("PLANE('',#{axt})"))?;
    let top = p.entity_with_list(
        format_args!("ADVANCED_FACE('',"),
        std::iter::once(outer_ids.top_bound).chain((0..n_holes).map(|i| nth(i, f.top_bound))),
        &format!(",#{plt},.T.)"),
    )?;
    let axb = p.entity(format_args!(
        "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
        shared.origin, shared.down, shared.x_axis
    ))?;
    let plb = p.entity(format_args!("PLANE('',#{axb})"))?;
    let bottom = p.entity_with_list(
        format_args!("ADVANCED_FACE('',"),
        std::iter::once(outer_ids.bottom_bound).chain((0..n_holes).map(|i| nth(i, f.bottom_bound))),
        &format!(",#{plb},.T.)"),
    )?;
    // Top: (h − o_z)·A along +z; bottom: (0 − o_z)·(−1)·A along −z.
    acc.flux += (h - o[2]) * profile_area + o[2] * profile_area;
    acc.faces += 2;
    let s = prism.hole.len() as u64;
    let faces = (0..outer_faces)
        .map(|k| outer_ids.first_face + FACE_STRIDE * k)
        .chain(
            (0..n_holes).flat_map(|i| (0..s).map(move |k| nth(i, f.first_face) + FACE_STRIDE * k)),
        )
        .chain([top, bottom]);
    let entities = write_tail(&mut p, &shared, faces)?;

    let volume = acc.flux / 3.0;
    let expected = h * (outer_area - n_holes as f64 * hole_area.abs());
    let rel = (volume - expected).abs() / expected.abs();
    if rel.is_nan() || rel > VOLUME_REL_TOL {
        return Err(StepError::Volume {
            brep_mm3: volume,
            profile_mm3: expected,
            rel,
        });
    }
    let (w, bytes, sha256) = p.out.finish();
    Ok((
        StepInfo {
            format: "STEP AP214 (ISO 10303-21)",
            solid_kind: EXACT_BREP,
            unit: "mm",
            outline,
            solids: 1,
            shells: 1,
            faces: acc.faces,
            edges: acc.edges,
            vertices: acc.vertices,
            entities,
            volume_mm3: volume,
            bytes,
            sha256,
        },
        w,
    ))
}

/// The volume the faces of a prism enclose, without the winding check: what a writer that
/// trusts its input would produce (used to show what a wrong winding does).
#[cfg(test)]
fn unchecked_prism_volume(prism: &Prism, holes: u64) -> f64 {
    let outer = match &prism.outer {
        Outer::Polygon(v) => signed_area(v),
        Outer::Circle(r) => std::f64::consts::PI * r * r,
    };
    prism.height * (outer + holes as f64 * signed_area(&prism.hole))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::step::SCHEMA;

    fn square(c: [f64; 2], half: f64, ccw: bool) -> Vec<[f64; 2]> {
        let mut v = vec![
            [c[0] - half, c[1] - half],
            [c[0] + half, c[1] - half],
            [c[0] + half, c[1] + half],
            [c[0] - half, c[1] + half],
        ];
        if !ccw {
            v.reverse();
        }
        v
    }

    fn write(prism: &Prism, centres: &[[f64; 2]]) -> Result<(StepInfo, Vec<u8>), StepError> {
        write_prism(
            prism,
            centres.iter().copied(),
            Vec::new(),
            "t.step",
            "<test>",
        )
    }

    /// A 10 × 10 × 2 block with two 2 × 2 holes: V = (100 − 8)·2 = 184 mm³ by hand.
    #[test]
    fn prism_counts_and_volume() {
        let prism = Prism {
            height: 2.0,
            outer: Outer::Polygon(square([0.0, 0.0], 5.0, true)),
            hole: square([0.0, 0.0], 1.0, false),
        };
        let (info, bytes) = write(&prism, &[[-2.0, 0.0], [2.5, 1.0]]).unwrap();
        assert_eq!(info.faces, 2 + 4 + 2 * 4);
        assert_eq!(info.edges, 3 * 4 + 2 * 3 * 4);
        assert_eq!(info.vertices, 2 * 4 + 2 * 2 * 4);
        assert!(
            (info.volume_mm3 - 184.0).abs() < 1e-12,
            "{}",
            info.volume_mm3
        );
        let s = String::from_utf8(bytes).unwrap();
        assert_eq!(s.matches("ADVANCED_FACE(").count(), 14);
        assert_eq!(s.matches("EDGE_CURVE(").count(), 36);
        assert!(s.contains("SI_UNIT(.MILLI.,.METRE.)") && s.contains(SCHEMA));
        assert_eq!(info.entities, s.matches(";\n#").count() as u64); // "DATA;\n#1" counts the first
    }

    /// The failure the module guards against: an inner wire wound counter-clockwise still gives
    /// a closed, consistent shell — of the block *plus* the hole's prism (V = (100 + 4)·2 =
    /// 208 mm³, not 192) — and the writer refuses it.
    #[test]
    fn wrong_winding_inner_wire_is_refused() {
        let wrong = Prism {
            height: 2.0,
            outer: Outer::Polygon(square([0.0, 0.0], 5.0, true)),
            hole: square([0.0, 0.0], 1.0, true),
        };
        assert!((unchecked_prism_volume(&wrong, 1) - 208.0).abs() < 1e-12);
        let e = write(&wrong, &[[0.0, 0.0]]).unwrap_err();
        match e {
            StepError::Orientation {
                signed_area_mm2, ..
            } => assert!((signed_area_mm2 - 4.0).abs() < 1e-12),
            other => panic!("expected an orientation error, got {other}"),
        }
        let right = Prism {
            hole: square([0.0, 0.0], 1.0, false),
            ..wrong.clone()
        };
        assert!((unchecked_prism_volume(&right, 1) - 192.0).abs() < 1e-12);
        assert!((write(&right, &[[0.0, 0.0]]).unwrap().0.volume_mm3 - 192.0).abs() < 1e-12);
        // A clockwise outline is refused too.
        let bad_outer = Prism {
            outer: Outer::Polygon(square([0.0, 0.0], 5.0, false)),
            ..right
        };
        assert!(matches!(
            write(&bad_outer, &[]).unwrap_err(),
            StepError::Orientation { .. }
        ));
    }
}
