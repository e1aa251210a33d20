//! The typed [`Summary`] of a built plate (counts, volumes, bend, layout, validation, files,
//! optics and fabrication) and the warnings that do not stop the build (a bend past 180°).
//!
//! The parts a build adds later (STEP, LC, lithography, camera, warnings) start empty and are
//! filled by the pipeline in `build_with`.

use super::summary::{self, BendSummary, Candidate, LayoutSummary, Units};
use super::{FileEntry, Summary};
use crate::design::Design;
use crate::evaluate::Evaluation;
use crate::geometry::{PartCounts, Plate};
use crate::validate::MeshReport;

/// Width of the flat plate along x (the bend direction), mm.
fn header_width(plate: &Plate) -> f64 {
    let v = plate.outline.vertices();
    let lo = v.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let hi = v.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

pub(super) fn summary_of(
    design: &Design,
    ev: &Evaluation,
    report: Option<&MeshReport>,
    files: Vec<FileEntry>,
    optics: crate::optics::OpticsReport,
) -> Summary {
    let placement = &ev.placement;
    let plate = ev.plate.as_ref();
    let header = plate.map(Plate::header);
    let parts: Option<PartCounts> = plate.map(Plate::part_counts);
    let spec = &placement.spec;
    let layout = &placement.layout;
    let analytic = plate.map_or_else(|| placement.flat_volume(), Plate::analytic_volume);
    let bend = plate.and_then(|p| p.bend().map(|b| (p, b))).map(|(plate, b)| BendSummary {
        radius_mm: b.radius,
        curvature_per_mm: 1.0 / b.radius,
        angle_deg: b.angle(header_width(plate)).to_degrees(),
        axis: "parallel to y, through (0, y, -r); LC side on radius r, scene side on r + H",
        cuts: b.cuts.len(),
        cut_spacing_mm: b.spacing,
        tolerance_mm: spec.bend_tolerance,
        max_sagitta_mm: b.sagitta,
        flat_volume_mm3: plate.flat_volume(),
        volume_error_bound_mm3: plate.volume_error_bound(),
        note: "analytic volume = V_flat·(1 + H/(2r)); the mesh's facets are chords, so its volume may differ by at most volume_error_bound_mm3",
    });
    let fabrication = ev.figures.assessment.fabrication.clone();
    Summary {
        name: design.name.clone(),
        generator: format!("soller {}", env!("CARGO_PKG_VERSION")),
        units: Units {
            length: "mm",
            volume: "mm3",
            area: "mm2",
            angle: "deg",
        },
        holes: layout.holes,
        triangles: header.map(|h| h.triangles),
        vertices: header.map(|h| h.vertices),
        genus: report.and_then(|r| r.genus),
        euler_characteristic: report.map(|r| r.euler_characteristic),
        volume_mm3: report.map(|r| r.volume_mm3),
        analytic_volume_mm3: analytic,
        volume_rel_error: report.map(|r| (r.volume_mm3 - analytic).abs() / analytic),
        bbox_mm: header.map_or_else(|| placement.flat_bbox(), |h| [h.bbox.min, h.bbox.max]),
        bend,
        outline: summary::outline_summary(placement),
        outline_area_mm2: placement.outline.area(),
        hole_area_mm2: layout.lattice.hole_area(),
        layout: LayoutSummary {
            explanation: layout.explain(spec.border),
            rows: layout.rows.len(),
            origin_mm: layout.lattice.origin,
            candidates: layout
                .candidates
                .iter()
                .map(|&(origin_mm, holes)| Candidate { origin_mm, holes })
                .collect(),
            interior_cells: layout.interior_count(),
            rim_holes: layout.holes - layout.interior_count(),
            rim_triangles_per_face: parts.map(|p| p.rim_triangles),
        },
        validation: report.cloned(),
        files,
        optics,
        warnings: Vec::new(),
        step: None,
        fabrication,
        verdicts: ev.figures.assessment.verdicts(),
        lc: None,
        radiation: ev.figures.radiation.clone(),
        litho: None,
        two_photon: None,
        camera: None,
    }
}
