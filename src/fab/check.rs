//! The check of a design's dimensions against one process: one [`Check`] per limit, the
//! verdict and the binding limit.
//!
//! # Design
//!
//! Every check has a margin (value ÷ limit for a minimum, limit ÷ value for a maximum; below
//! 1 fails, within [`AT_LIMIT_TOL`] of a minimum counts as at the limit). The footprint may
//! turn by 90° on the build area. The binding limit is the smallest margin, ties to the
//! earlier check (wall, hole, H/g, H/a, footprint, height, then mask and extra checks).

use serde::Serialize;

use crate::model::{Collimator, Outline};
use crate::units::{format_length, format_sig};

use super::{Limit, Limits, Preset, Source, mask_checks};

/// Relative tolerance of the comparisons (a wall of exactly the minimum passes).
pub const REL_TOL: f64 = 1e-9;

/// Relative distance below a limit that still counts as "at the limit", not a failure: the
/// precision of the inputs. A design given as α = 15.19° (four significant digits) carries a
/// relative uncertainty of 3·10⁻⁴ in the dimensions derived from it; the paper's prototype so
/// given comes out 38 nm (4.8·10⁻⁵) under PolyJet's 800 µm wall, which is the rounding of its
/// input, not a fabrication problem.
pub const AT_LIMIT_TOL: f64 = 1e-4;

/// One check of a design against one limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// `wall`, `hole`, `aspect_wall`, `aspect_hole`, `footprint` or `height`.
    pub id: &'static str,
    /// The design field the check is about, e.g. `collimator.wall`.
    pub field: &'static str,
    /// What is compared, e.g. `wall g ≥ minimum wall`.
    pub what: String,
    /// The design's value (mm, or a bare ratio).
    pub value: f64,
    /// The limit (mm, or a bare ratio).
    pub limit: f64,
    /// `mm` or `1`.
    pub unit: &'static str,
    /// Value ÷ limit for a minimum, limit ÷ value for a maximum: ≥ 1 passes.
    pub margin: f64,
    /// True when the design meets the limit.
    pub pass: bool,
    /// Where the limit comes from.
    pub source: Source,
    /// One line, e.g. `wall g = 1 µm is below the minimum wall 800 µm`.
    pub message: String,
}

/// A design checked against one process.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProcessCheck {
    /// Preset key, e.g. `polyjet`.
    pub process: &'static str,
    /// Readable name.
    pub title: &'static str,
    /// True when this is the design's own process (with its overrides).
    pub selected: bool,
    /// True when every check passes.
    pub pass: bool,
    /// Id of the binding check (smallest margin).
    pub binding: &'static str,
    /// Field of the binding check.
    pub binding_field: &'static str,
    /// One sentence: passes or fails, and which limit binds.
    pub summary: String,
    /// Every check, in order.
    pub checks: Vec<Check>,
    /// Remarks (stitching, bending after printing).
    pub notes: Vec<String>,
    /// The limits used.
    pub limits: Limits,
}

/// The dimensions a process check looks at (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dimensions {
    /// H.
    pub height: f64,
    /// w.
    pub pitch: f64,
    /// g.
    pub wall: f64,
    /// The outline, when known.
    pub outline: Option<Outline>,
    /// Signed bend radius, when bent.
    pub bend_radius: Option<f64>,
}

impl Dimensions {
    /// The dimensions of a collimator.
    pub fn of(c: &Collimator) -> Self {
        Dimensions {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            outline: Some(c.outline),
            bend_radius: c.bend_radius,
        }
    }
}

pub(super) fn min_check(
    id: &'static str,
    field: &'static str,
    name: &str,
    value: f64,
    lim: &Limit,
) -> Check {
    let margin = value / lim.value;
    let pass = margin >= 1.0 - AT_LIMIT_TOL;
    let message = if pass && margin < 1.0 - REL_TOL {
        format!(
            "{name} = {} is at the minimum {} (within {} %, the precision of the inputs)",
            format_length(value),
            format_length(lim.value),
            AT_LIMIT_TOL * 100.0
        )
    } else if pass {
        format!(
            "{name} = {} meets the minimum {} (margin ×{})",
            format_length(value),
            format_length(lim.value),
            format_sig(margin, 3)
        )
    } else {
        format!(
            "{name} = {} is below the minimum {} ({})",
            format_length(value),
            format_length(lim.value),
            lim.source.label()
        )
    };
    Check {
        id,
        field,
        what: format!("{name} ≥ minimum"),
        value,
        limit: lim.value,
        unit: "mm",
        margin,
        pass,
        source: lim.source,
        message,
    }
}

pub(super) fn max_check(
    id: &'static str,
    field: &'static str,
    name: &str,
    value: f64,
    lim: &Limit,
    unit: &'static str,
) -> Check {
    let margin = lim.value / value;
    let pass = margin >= 1.0 - REL_TOL;
    let show = |v: f64| {
        if unit == "mm" {
            format_length(v)
        } else {
            format_sig(v, 4)
        }
    };
    let message = if pass {
        format!(
            "{name} = {} is within the maximum {} (margin ×{})",
            show(value),
            show(lim.value),
            format_sig(margin, 3)
        )
    } else {
        format!(
            "{name} = {} exceeds the maximum {} ({})",
            show(value),
            show(lim.value),
            lim.source.label()
        )
    };
    Check {
        id,
        field,
        what: format!("{name} ≤ maximum"),
        value,
        limit: lim.value,
        unit,
        margin,
        pass,
        source: lim.source,
        message,
    }
}

/// Checks dimensions against one process's limits.
pub fn check_dimensions(preset: Preset, limits: &Limits, dims: &Dimensions) -> ProcessCheck {
    check_dimensions_with(preset, limits, dims, Vec::new())
}

/// [`check_dimensions`] plus `extra` checks (the two-photon write time and wall collapse),
/// which take part in the pass verdict and the choice of the binding limit.
pub fn check_dimensions_with(
    preset: Preset,
    limits: &Limits,
    dims: &Dimensions,
    extra: Vec<Check>,
) -> ProcessCheck {
    let a = dims.pitch - dims.wall;
    let h = dims.height;
    let mut checks = vec![
        min_check(
            "wall",
            "collimator.wall",
            "wall g",
            dims.wall,
            &limits.min_wall,
        ),
        min_check(
            "hole",
            "collimator.pitch",
            "hole a = w − g",
            a,
            &limits.min_hole,
        ),
        max_check(
            "aspect_wall",
            "collimator.height",
            "wall aspect ratio H/g",
            h / dims.wall,
            &limits.max_aspect_wall,
            "1",
        ),
        max_check(
            "aspect_hole",
            "collimator.height",
            "hole aspect ratio H/a",
            h / a,
            &limits.max_aspect_hole,
            "1",
        ),
    ];
    let mut notes = Vec::new();
    if let Some(outline) = dims.outline {
        let (w, d) = match outline {
            Outline::Rectangle { width, depth } => (width, depth),
            Outline::Circle { diameter } => (diameter, diameter),
        };
        // The part may be turned by 90° on the build area: use the better orientation.
        let (bx, by) = (limits.max_width.value, limits.max_depth.value);
        let m1 = (bx / w).min(by / d);
        let m2 = (bx / d).min(by / w);
        let (lim, val) = if m1 >= m2 {
            if bx / w <= by / d { (bx, w) } else { (by, d) }
        } else if bx / d <= by / w {
            (bx, d)
        } else {
            (by, w)
        };
        let src = if limits.max_width.source == Source::Design
            || limits.max_depth.source == Source::Design
        {
            Source::Design
        } else {
            limits.max_width.source
        };
        let mut c = max_check(
            "footprint",
            "collimator.outline",
            "part footprint (its tighter side)",
            val,
            &Limit {
                value: lim,
                source: src,
                note: String::new(),
            },
            "mm",
        );
        c.what = format!(
            "footprint {} × {} fits {} × {}",
            format_length(w),
            format_length(d),
            format_length(bx),
            format_length(by)
        );
        checks.push(c);
        if let Some(field) = &limits.write_field {
            let n = (w / field.value).ceil() * (d / field.value).ceil();
            if n > 1.0 {
                notes.push(format!(
                    "the part ({} × {}) exceeds the {} write field: about {} stitched fields, each seam a possible wall defect",
                    format_length(w),
                    format_length(d),
                    format_length(field.value),
                    format_sig(n, 3)
                ));
            }
        }
    }
    checks.push(max_check(
        "height",
        "collimator.height",
        "plate height H",
        h,
        &limits.max_height,
        "mm",
    ));
    if let Some(m) = &limits.mask {
        checks.extend(mask_checks(m, dims));
    }
    checks.extend(extra);
    if let Some(r) = dims.bend_radius {
        notes.push(format!(
            "bent design (r = {}): the checks apply to the flat plate; bending after fabrication strains the walls",
            format_length(r)
        ));
    }
    // Binding: the smallest margin; ties go to the earlier check.
    let mut bi = 0;
    for (i, c) in checks.iter().enumerate() {
        if c.margin < checks[bi].margin {
            bi = i;
        }
    }
    let pass = checks.iter().all(|c| c.pass);
    let b = &checks[bi];
    let summary = if pass {
        format!(
            "passes {}; the binding limit is {} ({})",
            preset.title(),
            b.what,
            b.message
        )
    } else {
        let failed: Vec<&str> = checks.iter().filter(|c| !c.pass).map(|c| c.id).collect();
        let others: Vec<&str> = failed.into_iter().filter(|id| *id != b.id).collect();
        let also = if others.is_empty() {
            String::new()
        } else {
            format!(" (also failing: {})", others.join(", "))
        };
        format!(
            "fails {} on {}: {}{also}",
            preset.title(),
            b.field,
            b.message
        )
    };
    ProcessCheck {
        process: preset.key(),
        title: preset.title(),
        selected: false,
        pass,
        binding: b.id,
        binding_field: b.field,
        summary,
        notes,
        limits: limits.clone(),
        checks,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dims(h: f64, w: f64, g: f64) -> Dimensions {
        Dimensions {
            height: h,
            pitch: w,
            wall: g,
            outline: Some(Outline::Rectangle {
                width: 60.0,
                depth: 60.0,
            }),
            bend_radius: None,
        }
    }

    #[test]
    fn binding_is_smallest_margin() {
        let p = Preset::Polyjet;
        // Prototype: g = a = 0.8 = minimum (margin 1), H/g = 7.5 vs 10 (margin 1.33).
        let c = check_dimensions(p, &p.limits(), &dims(6.0, 1.6, 0.8));
        assert!(c.pass, "{c:?}");
        assert_eq!(c.binding, "wall");
        // A 9 mm plate: H/g = 11.25 > 10 fails on the aspect ratio, wall still fine.
        let c = check_dimensions(p, &p.limits(), &dims(9.0, 1.6, 0.8));
        assert!(!c.pass);
        assert_eq!(c.binding, "aspect_wall");
        assert_eq!(c.binding_field, "collimator.height");
    }

    #[test]
    fn footprint_may_turn() {
        let p = Preset::Polyjet; // 490 × 390
        let mut d = dims(6.0, 1.6, 0.8);
        d.outline = Some(Outline::Rectangle {
            width: 300.0,
            depth: 450.0,
        });
        let c = check_dimensions(p, &p.limits(), &d);
        let f = c.checks.iter().find(|c| c.id == "footprint").unwrap();
        assert!(f.pass, "{f:?}");
        d.outline = Some(Outline::Rectangle {
            width: 400.0,
            depth: 400.0,
        });
        let c = check_dimensions(p, &p.limits(), &d);
        assert!(!c.pass);
        assert_eq!(c.binding, "footprint");
    }
}
