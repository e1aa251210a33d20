//! The two-photon checks that need the whole collimator: the closed-form write time and the
//! wall-collapse slenderness.
//!
//! # Design
//!
//! [`estimate`] counts hatch and contour path per slice from areas and perimeters (no
//! planning, so it holds for parts far too large to plan) plus one stage move per block;
//! [`two_photon_checks`] turns it into a maximum check against
//! `process.two_photon.max_write_time`, next to the collapse check min(H, a)/g.

use crate::model::{Collimator, Lattice, Outline, TwoPhotonSettings};
use crate::units::format_sig;

use super::check::max_check;
use super::{Check, Limit, Limits, Source};

/// Largest slenderness of a lattice wall before it collapses on development, for two-photon
/// resists (IP-Dip, IP-S): free-standing polymer walls beyond about 10:1 are pulled over by
/// capillary forces when the developer dries (the figure the two-photon preset's H/g limit
/// uses; critical-point drying allows more — override `process.max_aspect_wall`).
pub const COLLAPSE_SLENDERNESS: f64 = 10.0;

/// The two-photon checks that need the whole collimator: the estimated write time (closed
/// form, [`estimate`]) against `process.two_photon.max_write_time`, and wall
/// collapse. A lattice wall is held at its base and at the junctions one hole width a apart,
/// so its bending under capillary load is governed by the shorter of its spans: slenderness
/// min(H, a)/g must stay within the free-standing limit (the preset's H/g limit, default
/// [`COLLAPSE_SLENDERNESS`]).
pub fn two_photon_checks(
    c: &crate::model::Collimator,
    s: &TwoPhotonSettings,
    limits: &Limits,
) -> (Vec<Check>, Estimate) {
    let est = estimate(c, s);
    let hours = |v: f64| v / 3600.0;
    let mut t = max_check(
        "write_time",
        "process.two_photon.max_write_time",
        "estimated write time",
        hours(est.write_time_s),
        &Limit {
            value: hours(s.max_write_time_s),
            source: Source::Assumption,
            note: "soller default 24 h; set process.two_photon.max_write_time".into(),
        },
        "h",
    );
    t.message = format!(
        "estimated write time {} h ({} blocks, {} m of written path at {} mm/s) {} the maximum {} h",
        format_sig(hours(est.write_time_s), 3),
        est.blocks,
        format_sig(est.path_length_um * 1e-6, 3),
        format_sig(s.scan_speed_um_s * 1e-3, 3),
        if t.pass { "is within" } else { "exceeds" },
        format_sig(hours(s.max_write_time_s), 3)
    );
    let a = c.hole_width();
    let mut k = max_check(
        "collapse",
        "collimator.wall",
        "wall slenderness min(H, a)/g",
        c.height.min(a) / c.wall,
        &Limit {
            value: limits.max_aspect_wall.value,
            source: limits.max_aspect_wall.source,
            note: "free-standing wall limit (IP-Dip/IP-S, capillary collapse on drying)".into(),
        },
        "1",
    );
    k.what = "wall slenderness min(H, a)/g ≤ free-standing limit (collapse)".into();
    (vec![t, k], est)
}

/// A closed-form write-time estimate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Written path, µm.
    pub path_length_um: f64,
    /// Blocks (stage moves).
    pub blocks: f64,
    /// Write time, s.
    pub write_time_s: f64,
}

/// Micrometres per millimetre.
const UM: f64 = 1000.0;

/// Closed-form write-time estimate for designs too large to plan (the fabrication check):
/// hatch = solid area / hatch distance per slice, contours = hole and outline perimeters per
/// slice, N + 1 slices, plus one stage move per block (outline area / block area, rounded up).
/// The hole count is the area inside the border over the cell area.
pub fn estimate(c: &Collimator, s: &TwoPhotonSettings) -> Estimate {
    let (pitch, a) = (c.pitch, c.hole_width());
    let (cell_area, hole_area, hole_perimeter) = match c.lattice {
        Lattice::Square => (pitch * pitch, a * a, 4.0 * a),
        Lattice::Hexagonal => (
            3f64.sqrt() / 2.0 * pitch * pitch,
            3f64.sqrt() / 2.0 * a * a,
            2.0 * 3f64.sqrt() * a,
        ),
    };
    let b = c.border;
    let (area, perimeter, inner) = match c.outline {
        Outline::Rectangle { width, depth } => (
            width * depth,
            2.0 * (width + depth),
            (width - 2.0 * b).max(0.0) * (depth - 2.0 * b).max(0.0),
        ),
        Outline::Circle { diameter } => {
            let r = diameter / 2.0;
            let pi = std::f64::consts::PI;
            (pi * r * r, 2.0 * pi * r, pi * (r - b).max(0.0).powi(2))
        }
    };
    let holes = inner / cell_area;
    let solid_um2 = (area - holes * hole_area).max(0.0) * UM * UM;
    let n = ((c.height * UM / s.slice_um) - 1e-9).ceil().max(1.0) + 1.0;
    let per_slice = solid_um2 / s.hatch_um + (holes * hole_perimeter + perimeter) * UM;
    let path = per_slice * n;
    let block = (s.field_um - s.overlap_um).max(1e-9);
    let blocks = (area * UM * UM / (block * block)).ceil().max(1.0);
    Estimate {
        path_length_um: path,
        blocks,
        write_time_s: path / s.scan_speed_um_s + blocks * s.stage_move_s,
    }
}
