//! The four alignment marks in the border (cross, square or none) and the TEXT label
//! `name H=… w=… g=… alpha=…`, both on the marks layer.
//!
//! The marks sit at the border's middle line (rectangle corners, or the diagonals of a
//! circle); the label is centred on the lower border, its height a third of the border.

use super::cells::{Cell, Poly, round_pts, to_i32};
use super::{GdsInput, GdsOptions, Label, MarkStyle};
use crate::geometry::outline::OutlinePolygon;
use crate::model::InputError;

/// Alignment marks and the label; returns the label record.
pub(super) fn marks(
    input: &GdsInput,
    opts: &GdsOptions,
    top: &mut Cell,
) -> Result<Label, InputError> {
    let b = input.border;
    let size = opts.mark_size.unwrap_or((b / 2.0).min(0.2));
    if !(size.is_finite() && size > 0.0 && size <= b) {
        return Err(InputError::new(
            "litho.marks.size",
            crate::units::format_length(size),
            format!(
                "must be positive and at most the border ({})",
                crate::units::format_length(b)
            ),
        ));
    }
    let (centres, label_at): (Vec<[f64; 2]>, [f64; 2]) = match input.outline {
        OutlinePolygon::Rectangle { width, depth, .. } => {
            let (x, y) = (width / 2.0 - b / 2.0, depth / 2.0 - b / 2.0);
            (vec![[-x, -y], [x, -y], [x, y], [-x, y]], [0.0, -y])
        }
        OutlinePolygon::Circle { inradius, .. } => {
            let q = (inradius - b / 2.0) / std::f64::consts::SQRT_2;
            (
                vec![[-q, -q], [q, -q], [q, q], [-q, q]],
                [0.0, -(inradius - b / 2.0)],
            )
        }
    };
    let h = size / 2.0;
    let t = size / 10.0;
    let layer = opts.layers.marks;
    for c in centres {
        match opts.marks {
            MarkStyle::None => {}
            MarkStyle::Square => {
                top.add_convex(layer, &[[-h, -h], [h, -h], [h, h], [-h, h]], [-c[0], -c[1]])?
            }
            MarkStyle::Cross => {
                let cross = [
                    [t, -h],
                    [t, -t],
                    [h, -t],
                    [h, t],
                    [t, t],
                    [t, h],
                    [-t, h],
                    [-t, t],
                    [-h, t],
                    [-h, -t],
                    [-t, -t],
                    [-t, -h],
                ];
                let pts: Vec<[f64; 2]> = cross.iter().map(|p| [p[0] + c[0], p[1] + c[1]]).collect();
                let q = round_pts("litho.marks.size", &pts)?;
                top.polys.push(Poly { layer, pts: q });
            }
        }
    }
    let um = |mm: f64| crate::units::sig(mm * 1e3, 6);
    let text = format!(
        "{} H={}um w={}um g={}um alpha={}deg",
        ascii_name(input.name),
        um(input.height),
        um(input.layout.lattice.pitch),
        um(input.wall),
        crate::units::sig(input.alpha_deg, 6)
    );
    let at = [
        to_i32("litho.label", label_at[0])?,
        to_i32("litho.label", label_at[1])?,
    ];
    // Text height about a third of the border, in µm (MAG is in user units).
    Ok((text, at, (b / 3.0 * 1e3).max(1e-3), layer))
}

pub(super) fn ascii_name(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_graphic() { c } else { '_' })
        .collect()
}
