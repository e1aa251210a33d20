//! STEP as a two-level **instanced assembly** (`--format step`): one cell solid placed along
//! each distinct row, the rows placed in the plate, plus one rim solid.
//!
//! # Why
//!
//! An exact single-solid B-rep ([`super::prism`], `--format step-solid`) needs at least
//! four wall faces per hole, and a CAD kernel heals every face on import (OpenCascade about
//! 0.5 ms each), so 100 × 100 holes take tens of seconds. STEP's own answer to repeated
//! geometry is instancing: the reader heals each *distinct* representation once and places
//! the copies. One level (10⁴ placements in one representation) is slow too, because
//! OpenCascade scans every item of the parent representation for each placement (O(n²));
//! two levels (a row of n cells, then the rows) keep every representation at O(√N) items.
//!
//! # Structure
//!
//! Products, each with the usual `PRODUCT` → `PRODUCT_DEFINITION_FORMATION` →
//! `PRODUCT_DEFINITION` → `PRODUCT_DEFINITION_SHAPE` → `SHAPE_DEFINITION_REPRESENTATION`
//! chain, lengths in millimetres:
//!
//! * `cell`: an `ADVANCED_BREP_SHAPE_REPRESENTATION` of one solid, the cell polygon (w × w,
//!   or the hexagon of flat-to-flat w) less its hole, from z = 0 to H, centred on the origin;
//! * `rim`: the outline (a true circle or the rectangle) less the footprints of the
//!   instanced cells, with the holes of the cells that are not instanced, written by
//!   by the exact writer of [`super::prism`] with the instanced cells left out;
//! * `row-<n>`: one `SHAPE_REPRESENTATION` per distinct row
//!   ([`crate::geometry::layout::Instancing`]: rows differ in length in a circle outline, and
//!   a hexagonal lattice's odd rows are offset by half a pitch), holding its cells'
//!   placements;
//! * `collimator`: the rows' placements and the rim's.
//!
//! Each placement is a `NEXT_ASSEMBLY_USAGE_OCCURRENCE` with its `PRODUCT_DEFINITION_SHAPE`,
//! an `ITEM_DEFINED_TRANSFORMATION` from the shared origin placement to the target
//! `AXIS2_PLACEMENT_3D` (a pure translation, listed among the parent representation's items),
//! the (`REPRESENTATION_RELATIONSHIP` + `…_WITH_TRANSFORMATION` +
//! `SHAPE_REPRESENTATION_RELATIONSHIP`) complex entity, and a
//! `CONTEXT_DEPENDENT_SHAPE_REPRESENTATION`.
//!
//! # What it is, and is not
//!
//! The solids touch along shared wall faces; they are not one body. Volume, mass and centroid
//! are exact (each solid's volume is checked against its profile, and the total against the
//! plate's). The summed **surface area is not the plate's**: every wall between two cells,
//! and between a cell and the rim, is counted twice (2.65 × the true area for the prototype).
//! A CAD tool draws every cell seam. For booleans and areas, `--format step-solid`.
//!
//! # Bent plates
//!
//! The bend axis is along y, so a bent plate's cells are congruent along y only, not along
//! x: [`write_bent_assembly`] writes one bent cell solid per column (`cell-<n>`, exact
//! cylinders and radial planes, [`super::bent`]), instanced along y in a `column-<n>`
//! product, the columns placed in `collimator` unmoved, plus the bent rim. That is one
//! distinct solid per column, not one in all. Bent hexagons and bent circle outlines have no
//! exact B-rep (helicoids) and keep their faceted single solid.

use std::io::Write;

use super::cells::geometry;
use super::part21::{Part21Writer, ProductIds, SharedIds, write_header, write_product};
use super::prism::{Boundary, Profile, Solid, write_solid};
use super::{ASSEMBLY, BENT_ASSEMBLY, EXACT_BREP, StepError, StepInfo, VOLUME_REL_TOL};
use crate::geometry::bend::Bend;
use crate::geometry::lattice::CellLattice;
use crate::geometry::layout::{Instancing, Row};
use crate::geometry::{Placement, Plate};
use crate::model::Outline;

/// The solid volume of the plate the assembly represents: the outline's true area (π·R² for a
/// circle) less the holes, times H, mm³.
pub fn placement_volume(placement: &Placement) -> f64 {
    let outline = match placement.spec.outline {
        Outline::Circle { diameter } => std::f64::consts::PI * diameter * diameter / 4.0,
        Outline::Rectangle { .. } => placement.outline.area(),
    };
    (outline - placement.layout.holes as f64 * placement.layout.lattice.hole_area())
        * placement.spec.height
}

/// Writes the instanced assembly of a flat plate into `out`, whose `FILE_NAME` is
/// `file_name`; I/O errors name `path`. Returns what was written and the writer (not
/// flushed). A bent plate is refused ([`StepError::Geometry`]): see [`write_bent_assembly`].
pub fn write_assembly<W: Write>(
    placement: &Placement,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    if placement.spec.bend_radius.is_some() {
        return Err(geometry(
            "a bent plate needs its bend: write it with write_bent_assembly".into(),
        ));
    }
    write(placement, None, out, file_name, path)
}

/// Writes the instanced assembly of a bent plate whose exact B-rep exists
/// ([`super::bent::exact_bend`]: a square lattice in a rectangle). The bend axis is along y,
/// so cells are congruent along y only: one cell solid per column (`cell-<n>`, bent at its
/// x), placed along y in its `column-<n>` product, the columns placed in `collimator`
/// without a move, plus the bent rim. Any other plate is refused ([`StepError::Geometry`]).
pub fn write_bent_assembly<W: Write>(
    plate: &Plate,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    let Some(bend) = super::bent::exact_bend(plate) else {
        return Err(geometry(
            "only a bent square lattice in a rectangle has an exact instanced assembly".into(),
        ));
    };
    write(&plate.placement(), Some(bend), out, file_name, path)
}

fn write<W: Write>(
    placement: &Placement,
    bend: Option<&Bend>,
    out: W,
    file_name: &str,
    path: &str,
) -> Result<(StepInfo, W), StepError> {
    let layout = &placement.layout;
    let lat = layout.lattice;
    let inst = layout.instancing();
    let mut p = Part21Writer::new(out, path);
    let shared = write_header(
        &mut p,
        "Soller collimator, an assembly of touching solids (one cell solid instanced in rows, \
         plus the rim); volume exact, summed surface area includes the internal walls; \
         lengths in millimetres",
        "Soller collimator: an assembly of touching cell solids and the rim, lengths in mm",
        file_name,
    )?;
    let contexts = shared.product_contexts;
    let collimator = ProductIds {
        definition: shared.definition,
        shape: shared.product_shape,
    };

    let one = [Row {
        j: 0,
        holes: (0, 0),
        interior: Some((0, 0)),
    }];
    let height = placement.spec.height;
    // The cell with its one hole, centred on (x, 0).
    let cell_profile = |x: f64| {
        let cell_lattice = CellLattice {
            origin: [x, 0.0],
            ..lat
        };
        let corners: Vec<[f64; 2]> = (0..lat.sides())
            .map(|k| cell_lattice.corner_position(cell_lattice.corner_key(0, 0, k)))
            .collect();
        Profile {
            height,
            boundary: Boundary::Polygon(corners),
            lattice: cell_lattice,
            rows: &one,
            bend,
            instanced: None,
        }
    };
    let rim = write_product(
        &mut p,
        contexts,
        "rim",
        "the outline less the instanced cells",
    )?;
    let rim_profile = Profile {
        instanced: Some(&inst),
        bend,
        ..Profile::of_parts(&placement.spec, layout)
    };
    let (rim_solid, mut p) = write_solid(p, shared, &rim_profile, "rim")?;
    shape_definition(&mut p, rim.shape, rim_solid.representation)?;
    if bend.is_some() {
        return write_columns(p, shared, placement, &inst, (rim, rim_solid), cell_profile);
    }

    let cell = write_product(
        &mut p,
        contexts,
        "cell",
        "one cell: its wall ring less the hole",
    )?;
    let (cell_solid, mut p) = write_solid(p, shared, &cell_profile(0.0), "cell")?;
    shape_definition(&mut p, cell.shape, cell_solid.representation)?;

    // One product per distinct row, its cells placed along x.
    let mut rows = Vec::with_capacity(inst.kinds.len());
    for (n, kind) in inst.kinds.iter().enumerate() {
        let name = format!("row-{}", n + 1);
        let product = write_product(&mut p, contexts, &name, "a row of cells")?;
        let targets = (0..kind.cells)
            .map(|k| placement_axis(&mut p, &shared, [kind.cell_x(&lat, k), 0.0, 0.0]))
            .collect::<Result<Vec<u64>, StepError>>()?;
        let representation = representation(&mut p, &shared, &name, &targets)?;
        shape_definition(&mut p, product.shape, representation)?;
        for (k, &t) in targets.iter().enumerate() {
            let child = (cell, cell_solid.representation);
            let occurrence = format!("{name}.cell-{}", k + 1);
            place(
                &mut p,
                &shared,
                &occurrence,
                child,
                (product, representation),
                t,
            )?;
        }
        rows.push((product, representation));
    }

    // The plate: the rim in place, then every instanced row at its ordinate.
    let rim_at = placement_axis(&mut p, &shared, [0.0, 0.0, 0.0])?;
    let mut targets = vec![rim_at];
    for r in &inst.rows {
        targets.push(placement_axis(&mut p, &shared, [0.0, r.y, 0.0])?);
    }
    let top = representation(&mut p, &shared, "collimator", &targets)?;
    shape_definition(&mut p, collimator.shape, top)?;
    let rim_child = (rim, rim_solid.representation);
    place(&mut p, &shared, "rim", rim_child, (collimator, top), rim_at)?;
    for (r, &t) in inst.rows.iter().zip(&targets[1..]) {
        let name = format!("row-{} (j = {})", r.kind + 1, r.j);
        place(&mut p, &shared, &name, rows[r.kind], (collimator, top), t)?;
    }
    let cells = inst.cells();
    let written = Written {
        volume: cell_solid.volume_mm3 * cells as f64 + rim_solid.volume_mm3,
        solids: 2,
        faces: cell_solid.faces + rim_solid.faces,
        edges: cell_solid.edges + rim_solid.edges,
        vertices: cell_solid.vertices + rim_solid.vertices,
        lines: inst.kinds.len() as u64,
    };
    finish(p, placement, &inst, rim_solid.outline, None, written)
}

/// What an assembly holds, for [`finish`].
struct Written {
    /// Volume of all the solids placed, mm³.
    volume: f64,
    /// Distinct solids written (shells).
    solids: u64,
    /// Faces written.
    faces: u64,
    /// Edges written.
    edges: u64,
    /// Vertices written.
    vertices: u64,
    /// Row or column products.
    lines: u64,
}

/// Writes the trailer, checks the total volume against the plate's (times the bend's factor
/// 1 + H/(2r) when `bend` is its radius) and reports.
fn finish<W: Write>(
    mut p: Part21Writer<W>,
    placement: &Placement,
    inst: &Instancing,
    outline: &'static str,
    bend: Option<f64>,
    w: Written,
) -> Result<(StepInfo, W), StepError> {
    p.raw("ENDSEC;\nEND-ISO-10303-21;\n")?;
    let entities = p.next_id - 1;
    let cells = inst.cells();
    let h = placement.spec.height;
    let expected = placement_volume(placement) * bend.map_or(1.0, |r| 1.0 + h / (2.0 * r));
    let rel = (w.volume - expected).abs() / expected.abs();
    if rel.is_nan() || rel > VOLUME_REL_TOL {
        return Err(StepError::Volume {
            brep_mm3: w.volume,
            profile_mm3: expected,
            rel,
        });
    }
    let (out, bytes, sha256) = p.out.finish();
    Ok((
        StepInfo {
            format: "STEP AP214 (ISO 10303-21)",
            solid_kind: EXACT_BREP,
            unit: "mm",
            outline,
            structure: if bend.is_some() {
                BENT_ASSEMBLY
            } else {
                ASSEMBLY
            },
            solids: cells + 1,
            shells: w.solids,
            cell_instances: cells,
            row_products: w.lines,
            faces: w.faces,
            edges: w.edges,
            vertices: w.vertices,
            entities,
            volume_mm3: w.volume,
            bytes,
            sha256,
        },
        out,
    ))
}

/// The bent plate's columns: per instanced column, its bent cell solid and the column
/// product placing it along y; the collimator places the rim and the columns unmoved.
fn write_columns<'a, W: Write>(
    mut p: Part21Writer<W>,
    shared: SharedIds,
    placement: &Placement,
    inst: &Instancing,
    (rim, rim_solid): (ProductIds, Solid),
    cell_profile: impl Fn(f64) -> Profile<'a>,
) -> Result<(StepInfo, W), StepError> {
    let lat = placement.layout.lattice;
    let contexts = shared.product_contexts;
    // No instanced cell (a plate of one ring of holes): the rim alone.
    let lo = inst.rows.iter().map(|r| r.columns.0).min().unwrap_or(1);
    let hi = inst.rows.iter().map(|r| r.columns.1).max().unwrap_or(0);
    let mut columns = Vec::new();
    let mut w = Written {
        volume: rim_solid.volume_mm3,
        solids: 1,
        faces: rim_solid.faces,
        edges: rim_solid.edges,
        vertices: rim_solid.vertices,
        lines: 0,
    };
    for i in lo..=hi {
        let rows: Vec<_> = inst
            .rows
            .iter()
            .filter(|r| r.columns.0 <= i && i <= r.columns.1)
            .collect();
        let Some(first) = rows.first() else {
            continue;
        };
        let n = columns.len() + 1;
        let x = lat.centre(i, first.j)[0];
        let cell_name = format!("cell-{n}");
        let cell = write_product(&mut p, contexts, &cell_name, "one bent cell of a column")?;
        let (solid, q) = write_solid(p, shared, &cell_profile(x), &cell_name)?;
        p = q;
        shape_definition(&mut p, cell.shape, solid.representation)?;
        let name = format!("column-{n}");
        let about = "a column of cells along the bend axis";
        let product = write_product(&mut p, contexts, &name, about)?;
        let targets = rows
            .iter()
            .map(|r| placement_axis(&mut p, &shared, [0.0, r.y, 0.0]))
            .collect::<Result<Vec<u64>, StepError>>()?;
        let representation = representation(&mut p, &shared, &name, &targets)?;
        shape_definition(&mut p, product.shape, representation)?;
        let parent = (product, representation);
        for (r, &t) in rows.iter().zip(&targets) {
            let occurrence = format!("{name}.cell (j = {})", r.j);
            place(
                &mut p,
                &shared,
                &occurrence,
                (cell, solid.representation),
                parent,
                t,
            )?;
        }
        w.volume += solid.volume_mm3 * rows.len() as f64;
        w.solids += 1;
        w.faces += solid.faces;
        w.edges += solid.edges;
        w.vertices += solid.vertices;
        w.lines += 1;
        columns.push(parent);
    }
    let collimator = ProductIds {
        definition: shared.definition,
        shape: shared.product_shape,
    };
    let targets = (0..=columns.len())
        .map(|_| placement_axis(&mut p, &shared, [0.0, 0.0, 0.0]))
        .collect::<Result<Vec<u64>, StepError>>()?;
    let top = representation(&mut p, &shared, "collimator", &targets)?;
    shape_definition(&mut p, collimator.shape, top)?;
    let rim_child = (rim, rim_solid.representation);
    place(
        &mut p,
        &shared,
        "rim",
        rim_child,
        (collimator, top),
        targets[0],
    )?;
    for (k, (c, &t)) in columns.iter().zip(&targets[1..]).enumerate() {
        let name = format!("column-{}", k + 1);
        place(&mut p, &shared, &name, *c, (collimator, top), t)?;
    }
    let bend = placement.spec.bend_radius;
    finish(p, placement, inst, rim_solid.outline, bend, w)
}

/// `SHAPE_DEFINITION_REPRESENTATION` tying a product's shape to its representation.
fn shape_definition<W: Write>(
    p: &mut Part21Writer<W>,
    shape: u64,
    representation: u64,
) -> Result<u64, StepError> {
    p.entity(format_args!(
        "SHAPE_DEFINITION_REPRESENTATION(#{shape},#{representation})"
    ))
}

/// A target placement: the axes of the world frame moved to `at`.
fn placement_axis<W: Write>(
    p: &mut Part21Writer<W>,
    shared: &SharedIds,
    at: [f64; 3],
) -> Result<u64, StepError> {
    let point = p.point(at)?;
    p.entity(format_args!(
        "AXIS2_PLACEMENT_3D('',#{point},#{},#{})",
        shared.up, shared.x_axis
    ))
}

/// An assembly's `SHAPE_REPRESENTATION`: the origin placement and the targets.
fn representation<W: Write>(
    p: &mut Part21Writer<W>,
    shared: &SharedIds,
    name: &str,
    targets: &[u64],
) -> Result<u64, StepError> {
    let name = super::part21::string_body(name);
    p.entity_with_list(
        format_args!("SHAPE_REPRESENTATION('{name}',"),
        std::iter::once(shared.world).chain(targets.iter().copied()),
        &format!(",#{})", shared.context),
    )
}

/// One placement of `child` (product, representation) in `parent` at the target placement
/// `target`: the five entities of the module docs.
fn place<W: Write>(
    p: &mut Part21Writer<W>,
    shared: &SharedIds,
    name: &str,
    (child, child_rep): (ProductIds, u64),
    (parent, parent_rep): (ProductIds, u64),
    target: u64,
) -> Result<(), StepError> {
    let name = super::part21::string_body(name);
    let transformation = p.entity(format_args!(
        "ITEM_DEFINED_TRANSFORMATION('','',#{},#{target})",
        shared.world
    ))?;
    let relationship = p.entity(format_args!(
        "(REPRESENTATION_RELATIONSHIP('','',#{child_rep},#{parent_rep})\
         REPRESENTATION_RELATIONSHIP_WITH_TRANSFORMATION(#{transformation})\
         SHAPE_REPRESENTATION_RELATIONSHIP())"
    ))?;
    let usage = p.entity(format_args!(
        "NEXT_ASSEMBLY_USAGE_OCCURRENCE('{name}','{name}','',#{},#{},$)",
        parent.definition, child.definition
    ))?;
    let shape = p.entity(format_args!(
        "PRODUCT_DEFINITION_SHAPE('placement','',#{usage})"
    ))?;
    p.entity(format_args!(
        "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION(#{relationship},#{shape})"
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::PlateSpec;
    use crate::model::Lattice;

    fn placement(lattice: Lattice, outline: Outline, border: f64) -> Placement {
        Placement::new(PlateSpec {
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

    /// The counts a wrong structure would miss: a 10 × 10 square lattice in a rectangle is one
    /// row product of 10 cells placed 10 times, 101 solids; the volume is (A − 100 a²)·H.
    #[test]
    fn square_rectangle_is_one_row_product() {
        // 10 holes need 9·1.6 + 0.8 + 2·1 = 17.2 mm.
        let pl = placement(
            Lattice::Square,
            Outline::Rectangle {
                width: 17.5,
                depth: 17.5,
            },
            1.0,
        );
        let (info, bytes) = write_assembly(&pl, Vec::new(), "a.step", "<test>").unwrap();
        let text = String::from_utf8(bytes).unwrap();
        assert_eq!(info.cell_instances, 100);
        assert_eq!(info.solids, 101);
        assert_eq!(info.row_products, 1);
        let v = (17.5 * 17.5 - 100.0 * 0.64) * 6.0;
        assert!(
            (info.volume_mm3 - v).abs() < 1e-9 * v,
            "{}",
            info.volume_mm3
        );
        // 10 cells in the row, 10 rows and the rim in the plate.
        assert_eq!(text.matches("NEXT_ASSEMBLY_USAGE_OCCURRENCE(").count(), 21);
        assert_eq!(text.matches("MANIFOLD_SOLID_BREP(").count(), 2);
        for name in ["'collimator'", "'cell'", "'rim'", "'row-1'"] {
            assert!(text.contains(&format!("PRODUCT({name},")), "{name}");
        }
        assert!(text.contains("MANIFOLD_SOLID_BREP('cell',"));
    }

    #[test]
    fn hexagons_and_circles_are_exact() {
        for (lattice, outline, b) in [
            (Lattice::Hexagonal, Outline::Circle { diameter: 30.0 }, 0.9),
            (Lattice::Square, Outline::Circle { diameter: 25.0 }, 0.9),
            (
                Lattice::Hexagonal,
                Outline::Rectangle {
                    width: 21.0,
                    depth: 13.0,
                },
                0.6,
            ),
        ] {
            let pl = placement(lattice, outline, b);
            let (info, _) = write_assembly(&pl, Vec::new(), "a.step", "<test>").unwrap();
            let v = placement_volume(&pl);
            assert!(
                (info.volume_mm3 - v).abs() < 1e-9 * v,
                "{lattice:?} {outline:?}"
            );
            assert!(info.cell_instances > 0 && info.cell_instances <= pl.layout.holes);
            assert!(info.row_products >= 2, "{lattice:?} {outline:?}");
        }
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Random plates (either lattice and outline, flat or a bent square lattice in a
        /// rectangle of either sign): the assembly writes (its shells closed, each solid's
        /// volume its profile's), and its volume is the single solid's, written by the other
        /// writer, to 1e-9.
        #[test]
        fn the_assembly_holds_the_single_solids_volume(
            hex in any::<bool>(),
            circle in any::<bool>(),
            bent in any::<bool>(),
            w in 0.5f64..2.0,
            gf in 0.1f64..0.8,
            h in 0.3f64..5.0,
            size in 4.0f64..16.0,
            bf in 0.3f64..2.0,
            rf in 2.0f64..30.0,
            concave in any::<bool>(),
        ) {
            let bent = bent && !hex && !circle;
            let g = gf * w;
            let r = if concave { -(h + rf * size) } else { rf * size };
            let plate = Plate::new(PlateSpec {
                lattice: if hex { Lattice::Hexagonal } else { Lattice::Square },
                pitch: w,
                wall: g,
                height: h,
                outline: if circle {
                    Outline::Circle { diameter: size }
                } else {
                    Outline::Rectangle { width: size, depth: size * 0.8 }
                },
                border: bf * g,
                chord_tolerance: 0.01,
                bend_radius: bent.then_some(r),
                bend_tolerance: 0.001,
            });
            let Ok(plate) = plate else { return Ok(()) };
            let (info, _) = crate::io::step::write_instanced(&plate, Vec::new(), "a", "<t>")
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let (single, _) = crate::io::step::write_step(&plate, Vec::new(), "a", "<t>")
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let rel = (info.volume_mm3 - single.volume_mm3).abs() / single.volume_mm3;
            prop_assert!(rel < 1e-9, "{} vs {}", info.volume_mm3, single.volume_mm3);
            prop_assert!(info.cell_instances <= plate.holes());
            prop_assert_eq!(info.solids, info.cell_instances + 1);
        }
    }

    /// A plate with no interior cell (one ring of holes, border < wall) is the rim alone,
    /// flat and bent.
    #[test]
    fn no_instanced_cell_leaves_the_rim() {
        for bend_radius in [None, Some(50.0)] {
            let plate = Plate::new(PlateSpec {
                lattice: Lattice::Square,
                pitch: 1.6,
                wall: 0.8,
                height: 6.0,
                // 2 × 2 holes that just fit (1.6 + 0.8 + 2 · 0.3 = 3 mm), whose cells reach
                // 0.1 mm past the outline: none is interior.
                outline: Outline::Rectangle {
                    width: 3.0,
                    depth: 3.0,
                },
                border: 0.3,
                chord_tolerance: 0.01,
                bend_radius,
                bend_tolerance: 0.001,
            })
            .unwrap();
            assert_eq!(plate.holes(), 4);
            let (info, _) =
                crate::io::step::write_instanced(&plate, Vec::new(), "a", "<t>").unwrap();
            assert_eq!(
                (info.cell_instances, info.solids),
                (0, 1),
                "{bend_radius:?}"
            );
            let v = crate::io::step::exact_volume(&plate);
            assert!((info.volume_mm3 - v).abs() < 1e-9 * v);
        }
    }

    #[test]
    fn bent_plates_are_refused() {
        let mut pl = placement(
            Lattice::Square,
            Outline::Rectangle {
                width: 10.0,
                depth: 10.0,
            },
            1.0,
        );
        pl.spec.bend_radius = Some(100.0);
        assert!(write_assembly(&pl, Vec::new(), "a", "<test>").is_err());
    }
}
