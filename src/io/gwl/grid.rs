//! The block grid: the settings check, the block pitch (a whole number of lattice periods
//! within the write field less the overlap), the slice heights, and [`GwlJob::plan`], which
//! lays the blocks on seams through the holes, visits them in serpentine order, and gives
//! each visit its block file (the shared interior file, or an edge file found by content).

use super::dedupe::Dedupe;
use super::pattern::{Frame, Geometry, Pattern, clip_segment, x_range};
use super::{GwlError, GwlInput, GwlJob, GwlStats, TwoPhotonSettings, UM, Visit, bad, um};
use crate::geometry::outline::OutlinePolygon;
use crate::model::Lattice;

/// Checks the settings on their own (ranges, field within the objective).
pub fn check_settings(s: &TwoPhotonSettings) -> Result<(), GwlError> {
    let p = "process.two_photon";
    for (name, v) in [
        ("field", s.field_um),
        ("objective_field", s.objective_field_um),
        ("slice", s.slice_um),
        ("hatch", s.hatch_um),
        ("laser_power", s.laser_power),
        ("scan_speed", s.scan_speed_um_s),
        ("max_write_time", s.max_write_time_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(
                &format!("{p}.{name}"),
                format!("{v}"),
                "must be positive and finite".into(),
            ));
        }
    }
    for (name, v) in [
        ("overlap", s.overlap_um),
        ("stage_move_time", s.stage_move_s),
        ("find_interface_at", s.find_interface_at_um),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(
                &format!("{p}.{name}"),
                format!("{v}"),
                "must be zero or positive and finite".into(),
            ));
        }
    }
    if s.laser_power > 100.0 {
        return Err(bad(
            &format!("{p}.laser_power"),
            format!("{}", s.laser_power),
            "is a percentage of the scaled laser power: at most 100".into(),
        ));
    }
    if s.field_um > s.objective_field_um * (1.0 + 1e-12) {
        return Err(bad(
            &format!("{p}.field"),
            um(s.field_um),
            format!(
                "exceeds the objective's write field {} (process.two_photon.objective_field)",
                um(s.objective_field_um)
            ),
        ));
    }
    if s.overlap_um >= s.field_um {
        return Err(bad(
            &format!("{p}.overlap"),
            um(s.overlap_um),
            format!(
                "must be smaller than the block (the field is {})",
                um(s.field_um)
            ),
        ));
    }
    Ok(())
}

/// Block pitch (stage step) along x and y for a lattice, µm; errors name the setting.
pub fn block_size(
    kind: Lattice,
    pitch_mm: f64,
    s: &TwoPhotonSettings,
) -> Result<[f64; 2], GwlError> {
    check_settings(s)?;
    let w = pitch_mm * UM;
    let period_y = match kind {
        Lattice::Square => w,
        Lattice::Hexagonal => w * 3f64.sqrt(),
    };
    let avail = s.field_um - s.overlap_um;
    let n = (avail / w + 1e-9).floor();
    let m = (avail / period_y + 1e-9).floor();
    if n < 1.0 || m < 1.0 {
        return Err(bad(
            "process.two_photon.field",
            um(s.field_um),
            format!(
                "a block must hold at least one lattice period ({} × {} with the {} overlap); the field less the overlap is {}",
                um(w),
                um(period_y),
                um(s.overlap_um),
                um(avail)
            ),
        ));
    }
    let b = [n * w, m * period_y];
    if s.overlap_um >= b[0].min(b[1]) {
        return Err(bad(
            "process.two_photon.overlap",
            um(s.overlap_um),
            format!(
                "must be smaller than the block ({} × {})",
                um(b[0]),
                um(b[1])
            ),
        ));
    }
    Ok(b)
}

/// Slice heights 0 … H, µm.
pub(super) fn slices(height_um: f64, slice_um: f64) -> Vec<f64> {
    let n = ((height_um / slice_um) - 1e-9).ceil().max(1.0) as usize;
    (0..=n).map(|k| height_um * k as f64 / n as f64).collect()
}

impl GwlJob {
    /// Plans the job: block grid, files, patterns and figures. Errors name the setting.
    pub fn plan(input: &GwlInput, s: &TwoPhotonSettings) -> Result<GwlJob, GwlError> {
        let lat = input.layout.lattice;
        let block = block_size(lat.kind, lat.pitch, s)?;
        let height_um = input.height * UM;
        let outline: Vec<[f64; 2]> = match input.outline {
            OutlinePolygon::Rectangle { width, depth, .. } => {
                let (x, y) = (width / 2.0 * UM, depth / 2.0 * UM);
                vec![[-x, -y], [x, -y], [x, y], [-x, y]]
            }
            OutlinePolygon::Circle { vertices, .. } => {
                vertices.iter().map(|p| [p[0] * UM, p[1] * UM]).collect()
            }
        };
        let hex = lat.kind == Lattice::Hexagonal;
        let hole: Vec<[f64; 2]> = lat
            .polygon_offsets(lat.hole)
            .iter()
            .map(|p| [p[0] * UM, p[1] * UM])
            .collect();
        let hole_half_h = hole.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
        let geo = Geometry {
            layout: input.layout,
            outline,
            hole,
            hole_half_h,
            w: lat.pitch * UM,
            s: lat.row_spacing() * UM,
            origin: [lat.origin[0] * UM, lat.origin[1] * UM],
            hex,
        };
        // Seams: through hole centres (x: w/4 off the centres on the hexagonal lattice).
        let seam_x = geo.origin[0] + if geo.hex { geo.w / 4.0 } else { 0.0 };
        let period_y = if geo.hex { 2.0 * geo.s } else { geo.w };
        let (xmin, xmax, ymin, ymax) = geo.outline.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p[0]), b.max(p[0]), c.min(p[1]), d.max(p[1])),
        );
        // Anchor the grid on the seam line just outside the outline's low edge (any seam
        // line of the lattice will do), so the first blocks cover the edge, not a sliver.
        let ia0 = ((xmin - seam_x) / geo.w).floor() as i64;
        let rows_per_period = if geo.hex { 2 } else { 1 };
        let ja0 = ((ymin - geo.origin[1]) / period_y).floor() as i64 * rows_per_period;
        let x_ref = seam_x + ia0 as f64 * geo.w;
        let y_ref = geo.origin[1] + ja0 as f64 * geo.s;
        let cols_per_block = (block[0] / geo.w).round() as i64;
        let rows_per_block = (block[1] / geo.s).round() as i64;
        let shift = [
            if geo.hex { geo.w / 4.0 } else { 0.0 } + block[0] / 2.0,
            block[1] / 2.0,
        ];
        let r_local = [
            -block[0] / 2.0 - s.overlap_um / 2.0,
            block[0] / 2.0 + s.overlap_um / 2.0,
            -block[1] / 2.0 - s.overlap_um / 2.0,
            block[1] / 2.0 + s.overlap_um / 2.0,
        ];
        let (kx0, ky0) = (0i64, 0i64);
        let kx1 = ((xmax - x_ref) / block[0]).ceil() as i64;
        let ky1 = ((ymax - y_ref) / block[1]).ceil() as i64;
        let half_ov = s.overlap_um / 2.0;
        let mut visits = Vec::new();
        let mut files: Vec<(String, Pattern, f64)> = Vec::new();
        let mut interior_file: Option<usize> = None;
        let zs = slices(height_um, s.slice_um);
        let visit_length = |p: &Pattern| (0..zs.len()).map(|k| p.slice_length(k)).sum::<f64>();
        let mut interior_blocks = 0u64;
        // Edge blocks with identical patterns (a rectangle's sides) share a file too.
        let mut edge_files = Dedupe::default();
        let mut edge_count = 0usize;
        for (row, ky) in (ky0..ky1).enumerate() {
            let cols: Vec<i64> = if row % 2 == 0 {
                (kx0..kx1).collect()
            } else {
                (kx0..kx1).rev().collect()
            };
            for kx in cols {
                let x0 = x_ref + kx as f64 * block[0];
                let y0 = y_ref + ky as f64 * block[1];
                let r = [
                    x0 - half_ov,
                    x0 + block[0] + half_ov,
                    y0 - half_ov,
                    y0 + block[1] + half_ov,
                ];
                let centre = [x0 + block[0] / 2.0, y0 + block[1] / 2.0];
                let frame = Frame {
                    r_abs: r,
                    r_local,
                    centre,
                    anchor: (ia0 + kx * cols_per_block, ja0 + ky * rows_per_block),
                    shift,
                };
                // Skip blocks that miss the outline.
                let meets = (0..geo.outline.len()).any(|k| {
                    clip_segment(geo.outline[k], geo.outline[(k + 1) % geo.outline.len()], r)
                        .is_some()
                }) || x_range(&geo.outline, centre[1])
                    .is_some_and(|(a, b)| a <= centre[0] && centre[0] <= b);
                if !meets {
                    continue;
                }
                let file = if geo.is_interior(r) {
                    interior_blocks += 1;
                    match interior_file {
                        Some(f) => f,
                        None => {
                            let p = geo.pattern(&frame, s.hatch_um);
                            let len = visit_length(&p);
                            files.push(("block_interior.gwl".into(), p, len));
                            interior_file = Some(files.len() - 1);
                            edge_files
                                .insert(files[files.len() - 1].1.quantized(), files.len() - 1);
                            files.len() - 1
                        }
                    }
                } else {
                    let p = geo.pattern(&frame, s.hatch_um);
                    let key = p.quantized();
                    match edge_files.find(&key) {
                        Some(f) => f,
                        None => {
                            let len = visit_length(&p);
                            files.push((format!("block_{edge_count}.gwl"), p, len));
                            edge_count += 1;
                            edge_files.insert(key, files.len() - 1);
                            files.len() - 1
                        }
                    }
                };
                visits.push(Visit { at: centre, file });
            }
        }
        let path: f64 = visits.iter().map(|v| files[v.file].2).sum();
        let stats = GwlStats {
            blocks: visits.len() as u64,
            interior_blocks,
            block_files: files.len() as u64,
            block_um: block,
            slices: zs.len() as u64,
            slice_um: if zs.len() > 1 { zs[1] - zs[0] } else { 0.0 },
            path_length_um: path,
            write_time_s: path / s.scan_speed_um_s + visits.len() as f64 * s.stage_move_s,
        };
        Ok(GwlJob {
            name: input.name.to_string(),
            settings: *s,
            visits,
            files,
            slices: zs,
            stats,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_end_at_the_top() {
        let z = slices(6.0, 0.3);
        assert_eq!(z.len(), 21);
        assert_eq!(z[0], 0.0);
        assert!((z[20] - 6.0).abs() < 1e-12);
        let z = slices(1.0, 0.3);
        assert_eq!(z.len(), 5);
        assert!(z.windows(2).all(|p| p[1] - p[0] <= 0.3 + 1e-12));
    }

    #[test]
    fn blocks_hold_whole_periods_and_fit_the_field() {
        let s = TwoPhotonSettings::default();
        let b = block_size(Lattice::Square, 0.02, &s).unwrap();
        assert_eq!(b, [280.0, 280.0]);
        assert!(b[0] + s.overlap_um <= s.field_um);
        let b = block_size(Lattice::Hexagonal, 0.02, &s).unwrap();
        assert!((b[1] - 8.0 * 20.0 * 3f64.sqrt()).abs() < 1e-9);
        assert!(block_size(Lattice::Square, 0.4, &s).is_err());
    }
}
