//! The layout checks of the mask processes (deep X-ray and UV mask lithography), which apply
//! to the GDSII mask `collimator.gds`.
//!
//! # Design
//!
//! The holes layer draws the holes, so the smallest feature is the hole a and the smallest
//! space the wall g; the part's larger side must fit the mask field, and the resist aspect
//! ratio is H over the smaller of a and g. The checks share `check`'s margin rules.

use crate::model::Outline;

use super::check::{max_check, min_check};
use super::{Check, Dimensions, MaskLimits};

/// The mask checks (deep X-ray, UV mask): smallest feature (the hole a, drawn on the holes
/// layer), smallest space (the wall g), the part's larger side against the mask field, and
/// the resist aspect ratio H / min(a, g).
pub fn mask_checks(m: &MaskLimits, dims: &Dimensions) -> Vec<Check> {
    let a = dims.pitch - dims.wall;
    let g = dims.wall;
    let mut v = vec![
        min_check(
            "mask_feature",
            "collimator.pitch",
            "mask feature (hole a)",
            a,
            &m.min_feature,
        ),
        min_check(
            "mask_space",
            "collimator.wall",
            "mask space (wall g)",
            g,
            &m.min_space,
        ),
    ];
    if let Some(o) = dims.outline {
        let side = match o {
            Outline::Rectangle { width, depth } => width.max(depth),
            Outline::Circle { diameter } => diameter,
        };
        v.push(max_check(
            "mask_field",
            "collimator.outline",
            "part extent on the mask (larger side)",
            side,
            &m.field,
            "mm",
        ));
    }
    v.push(max_check(
        "mask_aspect",
        "collimator.height",
        "resist aspect ratio H/min(a, g)",
        dims.height / a.min(g),
        &m.max_aspect,
        "1",
    ));
    v
}
