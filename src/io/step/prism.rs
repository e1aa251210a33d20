//! The exact B-rep of a flat plate: the outline swept along +z by H, less one prism per hole,
//! with the top and bottom split into **one face per lattice cell**.
//!
//! # Topology, and why
//!
//! A plate is one planar profile (the outline with one inner wire per hole) swept by H. Written
//! as one top and one bottom face, each face holds N inner wires, and a CAD kernel's face
//! classification grows about as N² (OpenCascade took 19 s for the 1225-hole prototype and did
//! not finish 100 × 100 holes in five minutes). So the top (z = H) and the bottom (z = 0) are
//! cut along the lattice's cell edges, which run in the walls between holes and never cross
//! one:
//!
//! * every cell of the lattice that meets the outline gives one top and one bottom face: the
//!   cell polygon clipped to the outline (a square or hexagon inside, a clipped polygon or a
//!   polygon with circular arcs at the rim), with **at most one inner wire**, its hole;
//! * every cell edge, and every piece of one inside the outline, is **one `EDGE_CURVE` shared
//!   by the two neighbouring faces** (used once in each direction), so the shell stays closed
//!   and sewn without any tolerance;
//! * the outline's side wall is split where cell edges meet it: one planar face per piece of a
//!   rectangle side, one patch of the one `CYLINDRICAL_SURFACE` per arc of a circle outline
//!   (a true circle: `CIRCLE` edges, no chords); each hole has its S planar wall faces.
//!
//! Every face then has a bounded number of edges and inner wires, so the work per face is
//! bounded. All top faces lie on one shared
//! `PLANE`, all bottom faces on another.
//!
//! # What a reader still spends its time on (measured, OpenCascade 8.0.1 through OCP)
//!
//! With this split the import no longer grows as N², but it is neither fast nor quite linear
//! (CPU time n^1.26 in the hole count from 30² to 300², README): a 100 × 100-hole plate
//! (45 816 faces, 40 000 of them hole walls) takes 3.5 s to read and 30 s to transfer with
//! `STEPControl_Reader`'s defaults on an idle core. Profiling the transfer (perf, DWARF
//! stacks) puts 80–90 % of it in the shape healing that `STEPControl_ActorRead` runs on every
//! shape it transfers (`XSAlgo_ShapeProcessor` → `ShapeFix_Shape` → `ShapeFix_Shell` →
//! `ShapeFix_Face` → `ShapeFix_Wire`: self-intersection, notched-edge, gap and vertex-tolerance
//! checks per wire; about 40 % of those samples are `ShapeBuild_ReShape::Apply` and 36 % are
//! `BRep_Tool::CurveOnPlane`, which projects an edge onto its plane afresh on every query).
//! The healing finds nothing to fix: running `ShapeFix_Shape` again on the healed solid takes
//! as long as the first time. It is a cost per face and per wire (≈ 0.5 ms per face inside
//! the shell, 0.12 ms for a lone one-wire face), not something the file does wrong. Variants
//! measured on the 30 × 30 plate (transfer CPU time):
//!
//! | variant | faces | transfer |
//! |---|---|---|
//! | one face per cell (1 inner wire) | 5776 | 2.66 s |
//! | 2 × 2 cells per face (this writer) | 4240 | 2.26 s |
//! | 4 × 4 cells per face | 3856 | 2.27 s |
//! | 8 × 8 cells per face | 3760 | 2.69 s |
//! | 64 × 64 (one top and one bottom face) | 3736 | 4.62 s |
//! | the same solid re-written by OpenCascade's own writer, with `PCURVE`s | 4240 | 2.12 s |
//! | reader parameters `read.step.sequence`, `read.precision.*`, `read.surfacecurve.mode` | 4240 | no change |
//!
//! A second series (2026-12-20, the same 30 × 30 plate, all at load 8–10, so the CPU times
//! are about twice the idle ones) tried **one face per hole wall** instead of four: a
//! degree-1 `B_SPLINE_SURFACE_WITH_KNOTS` through the hole polygon at z = 0 and z = H, closed
//! in u, with a vertical seam edge and `PCURVE`s for every edge on it:
//!
//! | variant | faces | import CPU | OpenCascade's volume (`BRepGProp`) |
//! |---|---|---|---|
//! | four planar faces per hole (this writer) | 4240 | 5.7 s | exact (1.6e-15) |
//! | one tube face, bounded by one closed polyline edge at each end | 1540 | 4.1 s | 6.2 % too large |
//! | one tube face, bounded by the hole's straight edges | 1540 | 8.5 s | 0.47 % too large |
//!
//! OpenCascade integrates a C0 B-spline face as if it were smooth, so a user's mass
//! properties would be wrong, and the tube bounded by straight edges is slower anyway. The
//! walls stay planar.
//!
//! So the grouping stays at 2 × 2 (larger groups add wires per face, and the per-wire checks
//! grow faster than the face count shrinks), and `PCURVE`s are not written (they double the
//! file and saved nothing in the measurement above). What remains is four planar
//! wall faces per hole, which no choice of entities removes while each wall stays one planar
//! face and the solid's volume stays exact in OpenCascade; the 100 × 100 plate misses the
//! issue's 15 s (see the README's table).
//!
//! # Clipping without tolerance creep
//!
//! Each cell edge is clipped to the outline **once**, in a canonical direction (from its lower
//! corner key to its higher), and both neighbouring cells read that result, so they agree on
//! every crossing vertex bit for bit. A corner within [`ON_TOLERANCE`] of the outline counts as
//! on it (it becomes a rim vertex, so no sliver edge is made), and a cell edge that dips into
//! a circle by less than that is treated as missing it (the arc of the cell inside passes just
//! beyond the edge). Crossings within the tolerance of a rectangle corner are that corner.
//! The rim vertices (crossings, corners on the outline, outline corners) are sorted along the
//! outline; consecutive ones bound the side-wall pieces, and a clipped cell's rim path follows
//! exactly those pieces, so side faces and top faces share their edges too.
//!
//! # Orientation and checks
//!
//! Cell loops run counter-clockwise seen from +z (the top face's outer wire), holes clockwise;
//! the bottom face uses the same edges reversed. The side face of a rim piece `a → b`
//! (counter-clockwise along the outline) has the loop `bottom a→b, vertical b, top b→a,
//! vertical a` and its outward normal. The writer counts every edge's uses by direction and
//! refuses a shell in which one is not used exactly once each way ([`StepError::Geometry`]),
//! and checks that the volume enclosed by the written faces (divergence theorem: each face
//! contributes ∫ (x − o)·n dA) equals H × (outline area − holes) to [`VOLUME_REL_TOL`]
//! ([`StepError::Volume`]); a hole wire wound the wrong way is refused by its signed area
//! ([`StepError::Orientation`]).
//!
//! # Memory
//!
//! Ids are assigned as entities are written; the maps from corner and edge keys to ids, and the
//! list of face ids for the shell, grow with the hole count (tens of bytes per hole). Entities
//! are streamed to the writer as they are made.

use std::f64::consts::PI;
use std::io::Write;

use super::bent::Bent;
pub use super::cells::GROUP;
use super::cells::{Complex, PlanarFace, check_finite, geometry, merge_loops, reference_point};
use super::faces::{Writer, hole_template};
use super::outline::signed_area;
use super::part21::{Part21Writer, SharedIds, write_brep, write_header, write_tail};
use super::{EXACT_BREP, SINGLE_SOLID, StepError, StepInfo, VOLUME_REL_TOL};
use crate::geometry::bend::Bend;
use crate::geometry::lattice::CellLattice;
use crate::geometry::layout::Instancing;
use crate::geometry::layout::Layout;
use crate::geometry::{Plate, PlateSpec};
use crate::model::Outline;

/// Distance, relative to the outline's size (1 + its largest coordinate), under which a cell
/// corner counts as lying on the outline.
pub const ON_TOLERANCE: f64 = 1e-9;

/// The outline of the profile.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Boundary {
    /// A convex polygon, counter-clockwise seen from +z.
    Polygon(Vec<[f64; 2]>),
    /// A circle of this radius about the origin.
    Circle(f64),
}

/// A flat plate's profile: outline, lattice, the holes per row, and the height.
#[derive(Debug, Clone)]
pub(crate) struct Profile<'a> {
    pub height: f64,
    pub boundary: Boundary,
    pub lattice: CellLattice,
    /// Rows `(j, first, last)` of placed holes.
    pub rows: &'a [crate::geometry::layout::Row],
    /// The bend when the plate is bent ([`super::bent`]).
    pub bend: Option<&'a Bend>,
    /// Cells left out of the solid (an assembly's instanced cells, [`super::assembly`]): the
    /// solid is the rim around them, with a wall face along every edge between a cell left
    /// out and one kept.
    pub instanced: Option<&'a Instancing>,
}

impl<'a> Profile<'a> {
    pub(crate) fn of_plate(plate: &'a Plate) -> Profile<'a> {
        Profile {
            bend: plate.bend(),
            ..Profile::of_parts(plate.spec(), &plate.layout)
        }
    }

    /// The flat profile of a spec and its placed holes.
    pub(crate) fn of_parts(spec: &PlateSpec, layout: &'a Layout) -> Profile<'a> {
        let boundary = match spec.outline {
            Outline::Circle { diameter } => Boundary::Circle(diameter / 2.0),
            Outline::Rectangle { width, depth } => {
                let (x, y) = (width / 2.0, depth / 2.0);
                Boundary::Polygon(vec![[-x, -y], [x, -y], [x, y], [-x, y]])
            }
        };
        Profile {
            height: spec.height,
            boundary,
            lattice: layout.lattice,
            rows: &layout.rows,
            bend: None,
            instanced: None,
        }
    }

    fn is_instanced(&self, i: i64, j: i64) -> bool {
        self.instanced.is_some_and(|n| n.contains(i, j))
    }

    /// The first and last column of row `j` with a hole.
    fn holes_of_row(&self, j: i64) -> Option<(i64, i64)> {
        let first = self.rows.first()?;
        usize::try_from(j - first.j)
            .ok()
            .and_then(|k| self.rows.get(k))
            .filter(|r| r.j == j)
            .map(|r| r.holes)
    }

    fn has_hole(&self, i: i64, j: i64) -> bool {
        self.holes_of_row(j).is_some_and(|(a, b)| a <= i && i <= b)
    }
}

/// Writes the exact B-rep of `profile` as a whole file (see the module docs).
pub(crate) fn write_profile<W: Write>(
    profile: &Profile,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    let mut p = Part21Writer::new(out, path);
    let shared = write_header(
        &mut p,
        "Soller collimator, exact B-rep, lengths in millimetres",
        "Soller collimator, lengths in mm",
        file_name,
    )?;
    let (solid, mut p) = write_solid(p, shared, profile, "collimator")?;
    let entities = write_tail(&mut p, &shared, solid.representation)?;
    let (out, bytes, sha256) = p.out.finish();
    Ok((
        StepInfo {
            format: "STEP AP214 (ISO 10303-21)",
            solid_kind: EXACT_BREP,
            unit: "mm",
            outline: solid.outline,
            structure: SINGLE_SOLID,
            solids: 1,
            shells: 1,
            cell_instances: 0,
            row_products: 0,
            faces: solid.faces,
            edges: solid.edges,
            vertices: solid.vertices,
            entities,
            volume_mm3: solid.volume_mm3,
            bytes,
            sha256,
        },
        out,
    ))
}

/// One solid written by [`write_solid`]: its representation and its counts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Solid {
    /// The `ADVANCED_BREP_SHAPE_REPRESENTATION` holding it.
    pub representation: u64,
    /// How the outline is represented: `"polygon"` or `"circle (exact)"`.
    pub outline: &'static str,
    /// Faces, edges and vertices written.
    pub faces: u64,
    /// Edges written.
    pub edges: u64,
    /// Vertices written.
    pub vertices: u64,
    /// The volume enclosed by its faces (divergence theorem), mm³.
    pub volume_mm3: f64,
}

/// Writes the exact B-rep of `profile` into `p` (after its header), as one
/// `ADVANCED_BREP_SHAPE_REPRESENTATION` named `name`; checks that its shell is closed and
/// that its volume is the profile's.
pub(crate) fn write_solid<W: Write>(
    mut p: Part21Writer<W>,
    shared: SharedIds,
    profile: &Profile,
    name: &str,
) -> Result<(Solid, Part21Writer<W>), StepError> {
    let h = profile.height;
    check_finite("height", h)?;
    if h <= 0.0 {
        return Err(geometry(format!("height {h} mm is not positive")));
    }
    let outline_area = match &profile.boundary {
        Boundary::Polygon(v) => {
            for q in v {
                check_finite("an outline vertex coordinate", q[0] + q[1])?;
            }
            signed_area(v)
        }
        Boundary::Circle(r) => {
            check_finite("the outline radius", *r)?;
            PI * r * r
        }
    };
    if outline_area.is_nan() || outline_area <= 0.0 {
        return Err(StepError::Orientation {
            wire: "outer wire (outline)".into(),
            signed_area_mm2: outline_area,
            expected: "positive (counter-clockwise)",
        });
    }
    let template = hole_template(&profile.lattice);
    let hole_area = signed_area(&template);
    if hole_area.is_nan() || hole_area >= 0.0 {
        return Err(StepError::Orientation {
            wire: "inner wire (the hole polygon every hole is a translate of)".into(),
            signed_area_mm2: hole_area,
            expected: "negative (clockwise): the top face's inner wires run clockwise",
        });
    }
    let cx = Complex::new(profile)?;

    let bent = match profile.bend {
        Some(b) => Some(Bent::new(&mut p, b, h)?),
        None => None,
    };
    let (top_plane, bottom_plane) = match &bent {
        Some(b) => (b.scene, b.lc),
        None => {
            let top_centre = p.point([0.0, 0.0, h])?;
            let top_axis = p.entity(format_args!(
                "AXIS2_PLACEMENT_3D('',#{top_centre},#{},#{})",
                shared.up, shared.x_axis
            ))?;
            let top_plane = p.entity(format_args!("PLANE('',#{top_axis})"))?;
            let bottom_axis = p.entity(format_args!(
                "AXIS2_PLACEMENT_3D('',#{},#{},#{})",
                shared.origin, shared.down, shared.x_axis
            ))?;
            (
                top_plane,
                p.entity(format_args!("PLANE('',#{bottom_axis})"))?,
            )
        }
    };
    let mut w = Writer::new(p, shared, &cx, h, (top_plane, bottom_plane), bent);
    let hole_dirs = w.hole_dirs(&template)?;

    let lat = profile.lattice;
    let hole_radius = lat.polygon_vertex([0.0, 0.0], lat.hole, 0);
    let hole_radius = hole_radius[0].hypot(hole_radius[1]);
    let mut holes = 0u64;
    let mut profile_area = 0.0;
    // Cells grouped GROUP × GROUP by (i, j): one face per group where their union is one loop.
    let mut groups: std::collections::BTreeMap<(i64, i64), Vec<(i64, i64)>> =
        std::collections::BTreeMap::new();
    for &(i, j) in cx.cells.iter().filter(|c| !profile.is_instanced(c.0, c.1)) {
        groups
            .entry((i.div_euclid(GROUP), j.div_euclid(GROUP)))
            .or_default()
            .push((i, j));
    }
    for members in groups.values() {
        let mut parts = Vec::with_capacity(members.len());
        for &(i, j) in members {
            let Some(steps) = cx.cell_loop(i, j)? else {
                continue;
            };
            let area = cx.loop_area(&steps);
            if area <= cx.tol * lat.pitch {
                continue; // a cell that only touches the outline
            }
            let centre = profile.has_hole(i, j).then(|| lat.centre(i, j));
            if let Some(c) = centre {
                check_finite("a hole centre coordinate", c[0] + c[1])?;
                // The hole must lie inside the clipped cell, away from the outline.
                if cx.boundary.inside(c) <= hole_radius + cx.tol {
                    let worst = template
                        .iter()
                        .map(|q| cx.boundary.inside([c[0] + q[0], c[1] + q[1]]))
                        .fold(f64::INFINITY, f64::min);
                    if worst <= cx.tol {
                        return Err(geometry(format!(
                            "the hole of cell ({i}, {j}) at {c:?} reaches the outline \
                             ({worst} mm inside): a border of zero leaves no rim"
                        )));
                    }
                }
            }
            parts.push((steps, area, centre));
        }
        if parts.is_empty() {
            continue;
        }
        // The union's boundary when it is one loop; otherwise every cell on its own.
        let faces: Vec<PlanarFace> = match merge_loops(parts.iter().map(|p| p.0.as_slice())) {
            Some(outer) => vec![(
                outer,
                parts.iter().filter_map(|p| p.2).collect(),
                parts.iter().map(|p| p.1).sum(),
            )],
            None => parts
                .into_iter()
                .map(|(steps, area, c)| (steps, c.into_iter().collect(), area))
                .collect(),
        };
        for (outer, centres, area) in faces {
            let mut inner = Vec::with_capacity(centres.len());
            for c in &centres {
                inner.push(w.hole(*c, &template, &hole_dirs)?);
            }
            holes += centres.len() as u64;
            w.cell_faces(&outer, &inner)?;
            let face_area = area + centres.len() as f64 * hole_area;
            // Top: (H − o_z)·A along +z; bottom: (0 − o_z)·(−1)·A along −z.
            let o = reference_point(h);
            w.acc.flux += match &w.bent {
                Some(b) => b.sides_flux(face_area),
                None => (h - o[2]) * face_area + o[2] * face_area,
            };
            profile_area += face_area;
        }
    }
    let mut placed: u64 = profile.rows.iter().map(|r| r.hole_count()).sum();
    // The walls around the cells left out: the edges of each that its neighbour does not
    // share with another cell left out, traversed as the kept neighbour's loop runs.
    let mut left_out = 0.0;
    if let Some(n) = profile.instanced {
        let sides = lat.sides();
        let cell_area = signed_area(&lat.polygon_offsets(lat.pitch));
        for r in &n.rows {
            let deep = n.deep(r.j).unwrap_or((1, 0));
            left_out += (deep.1 - deep.0 + 1).max(0) as f64 * cell_area;
            let skip = deep.0..=deep.1;
            for i in (r.columns.0..=r.columns.1).filter(|i| !skip.contains(i)) {
                let steps = cx.cell_loop(i, r.j)?.unwrap_or_default();
                if steps.len() != sides {
                    return Err(geometry(format!(
                        "instanced cell ({i}, {}) is not wholly inside the outline (a bug)",
                        r.j
                    )));
                }
                for (k, &(e, fwd)) in steps.iter().enumerate() {
                    let (ni, nj) = lat.neighbour(i, r.j, k);
                    if !n.contains(ni, nj) {
                        let (a, b) = super::cells::ends(e, !fwd);
                        w.wall_face(a, b, (e, !fwd))?;
                    }
                }
                left_out += cell_area;
            }
            // Every instanced cell is one with a hole (the interior is among the placed).
            let with_holes = profile.holes_of_row(r.j).map_or(0, |(a, b)| {
                (r.columns.1.min(b) - r.columns.0.max(a) + 1).max(0)
            });
            placed = placed.saturating_sub(with_holes as u64);
        }
    }
    if holes != placed {
        return Err(geometry(format!(
            "{holes} holes were written but {placed} are placed (a bug)"
        )));
    }
    for k in 0..cx.rim.len() {
        let (a, b) = (cx.rim[k], cx.rim[(k + 1) % cx.rim.len()]);
        w.side_face(a, b)?;
    }
    if let Some((edge, u)) = w.acc.unbalanced() {
        return Err(geometry(format!(
            "edge #{edge} is used {} times forward and {} times backward: the shell is not \
             closed (a bug)",
            u.0, u.1
        )));
    }
    let faces = std::mem::take(&mut w.faces);
    let representation = write_brep(&mut w.p, &w.shared, name, faces.iter().copied())?;

    let volume = w.acc.flux / 3.0;
    let factor = w.bent.as_ref().map_or(1.0, Bent::volume_factor);
    let kept = outline_area - left_out;
    let expected = h * (kept - holes as f64 * hole_area.abs()) * factor;
    let rel = (volume - expected).abs() / expected.abs();
    let area_rel = (profile_area - (kept + holes as f64 * hole_area)).abs() / outline_area;
    if rel.is_nan() || rel > VOLUME_REL_TOL || area_rel > VOLUME_REL_TOL {
        return Err(StepError::Volume {
            brep_mm3: volume,
            profile_mm3: expected,
            rel,
        });
    }
    Ok((
        Solid {
            representation,
            outline: match cx.boundary {
                Boundary::Polygon(_) => "polygon",
                Boundary::Circle(_) => "circle (exact)",
            },
            faces: w.acc.faces,
            edges: w.acc.edges,
            vertices: w.acc.vertices,
            volume_mm3: volume,
        },
        w.p,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::PlateSpec;
    use crate::io::step::{SCHEMA, exact_volume};
    use crate::model::Lattice;

    fn plate(lattice: Lattice, outline: Outline, border: f64) -> Plate {
        Plate::new(PlateSpec {
            lattice,
            pitch: 1.6,
            wall: 0.8,
            height: 6.0,
            outline,
            border,
            chord_tolerance: 0.01,
            bend_radius: None,
            bend_tolerance: 0.001,
        })
        .unwrap()
    }

    fn write(p: &Plate) -> (StepInfo, String) {
        let (info, bytes) =
            write_profile(&Profile::of_plate(p), Vec::new(), "t.step", "<test>").unwrap();
        (info, String::from_utf8(bytes).unwrap())
    }

    /// Every face holds at most one inner wire, and the volume is the analytic one (the
    /// writer itself refuses an unclosed shell).
    fn check(p: &Plate) -> (StepInfo, String) {
        let (info, text) = write(p);
        let v = exact_volume(p);
        assert!(
            (info.volume_mm3 - v).abs() <= 1e-12 * v,
            "{} vs {v}",
            info.volume_mm3
        );
        let mut faces = String::new();
        let mut in_face = false;
        for line in text.lines() {
            in_face |= line.contains("ADVANCED_FACE(");
            if in_face {
                faces.push_str(line);
                if line.ends_with(';') {
                    // #f=ADVANCED_FACE('',(#b0,#b1,…),#surface,.T.);
                    let bounds = faces.matches('#').count() - 2;
                    assert!(bounds as i64 <= 1 + GROUP * GROUP, "{faces}");
                    faces.clear();
                    in_face = false;
                }
            }
        }
        assert!(text.contains("SI_UNIT(.MILLI.,.METRE.)") && text.contains(SCHEMA));
        assert_eq!(info.entities, text.matches(";\n#").count() as u64);
        (info, text)
    }

    /// A 8 × 8 mm square with 1.6 mm cells and a 0.4 mm border: cell edges lie exactly on the
    /// outline, the degenerate case of the clipping.
    #[test]
    fn cell_edges_on_the_outline() {
        let p = plate(
            Lattice::Square,
            Outline::Rectangle {
                width: 8.0,
                depth: 8.0,
            },
            0.4,
        );
        assert_eq!(p.holes(), 25);
        let (info, _) = check(&p);
        // 3 × 3 groups of 2 × 2 cells (top + bottom), 25 × 4 hole walls, 4 × 5 rim pieces.
        assert_eq!(info.faces, 9 * 2 + 25 * 4 + 20);
    }

    #[test]
    fn hexagons_in_a_circle_and_squares_in_a_rectangle() {
        check(&plate(
            Lattice::Hexagonal,
            Outline::Circle { diameter: 17.0 },
            0.7,
        ));
        check(&plate(
            Lattice::Square,
            Outline::Rectangle {
                width: 13.3,
                depth: 9.1,
            },
            0.5,
        ));
        check(&plate(
            Lattice::Hexagonal,
            Outline::Rectangle {
                width: 11.0,
                depth: 7.0,
            },
            0.6,
        ));
        check(&plate(
            Lattice::Square,
            Outline::Circle { diameter: 12.0 },
            0.9,
        ));
    }

    /// Regression: in this 90 mm disc (hexagons, pitch 0.6 mm) the cell at angle 0 holds a
    /// cap of the disc thinner than the tolerance, crossed by none of its edges. It was taken
    /// for a cell holding the whole outline (one point of the circle lay inside it), so its
    /// face ran all the way round the rim and the shell did not close, in both STEP writers.
    #[test]
    fn a_sub_tolerance_cap_is_not_the_whole_outline() {
        let p = Plate::new(PlateSpec {
            lattice: Lattice::Hexagonal,
            pitch: 0.6,
            wall: 0.2,
            height: 2.0,
            outline: Outline::Circle { diameter: 90.0 },
            border: 1.0,
            chord_tolerance: 0.01,
            bend_radius: None,
            bend_tolerance: 0.001,
        })
        .unwrap();
        let profile = Profile::of_plate(&p);
        let cx = Complex::new(&profile).unwrap();
        assert!(cx.cells.iter().all(|&(i, j)| !cx.contains_outline(i, j)));
        let (info, _) = crate::io::step::write_instanced(&p, Vec::new(), "a", "<t>").unwrap();
        let v = exact_volume(&p);
        assert!((info.volume_mm3 - v).abs() <= 1e-9 * v);
    }

    /// One hole in a disc smaller than its cell: the whole circle is one arc on a seam vertex.
    #[test]
    fn a_disc_inside_one_cell() {
        let p = plate(Lattice::Square, Outline::Circle { diameter: 1.58 }, 0.2);
        assert_eq!(p.holes(), 1);
        let (info, text) = check(&p);
        assert_eq!(info.faces, 2 + 4 + 1);
        assert_eq!(text.matches("CIRCLE(").count(), 2);
    }
}
