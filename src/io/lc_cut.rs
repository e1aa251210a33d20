//! Laser-cutter files of the film: `lc_cut.svg` and `lc_cut.dxf`.
//!
//! Both hold closed paths in millimetres: one for the outline and one per slit, the outline
//! on its own layer/colour (blue, DXF layer `OUTLINE`, colour 5) and the slits on another
//! (red, DXF layer `SLITS`, colour 1), so a cutter can run the slits before the outline.
//! The DXF (AutoCAD 2000, `$INSUNITS` = 4 mm, `$MEASUREMENT` = metric) is written with the
//! `dxf` crate as closed LWPOLYLINEs in the film frame (y up). The SVG has `width`/`height`
//! in mm and a viewBox in mm with y flipped (SVG's y points down), so it shows the film as
//! seen from the collimator side; its strokes are 0.05 mm hairlines, unfilled.
//!
//! Both are deterministic: the DXF's creation/update dates are pinned to the format's epoch
//! (1900-01-01) and its GUIDs to the nil GUID, so no timestamp or random id is written.

use std::fmt::Write as _;

use chrono::TimeZone;
use dxf::entities::{Entity, EntityType, LwPolyline};
use dxf::enums::{AcadVersion, DrawingUnits, Units};
use dxf::tables::Layer;
use dxf::{Color, Drawing, LwPolylineVertex};

use crate::lc::LcError;
use crate::lc::cut::{P2, Sheet};

/// DXF layer of the outline.
pub const OUTLINE_LAYER: &str = "OUTLINE";
/// DXF layer of the slits.
pub const SLITS_LAYER: &str = "SLITS";

fn num(v: f64) -> String {
    // Shortest round-trip decimal, without a negative zero.
    format!("{}", v + 0.0)
}

fn path_d(poly: &[P2]) -> String {
    let mut d = String::new();
    for (i, p) in poly.iter().enumerate() {
        let _ = write!(
            d,
            "{}{} {} ",
            if i == 0 { "M" } else { "L" },
            num(p[0]),
            num(-p[1])
        );
    }
    d.push('Z');
    d
}

/// `lc_cut.svg`: the outline path and one path per slit (see the module docs).
pub fn cut_svg(sheet: &Sheet, name: &str) -> String {
    let outer = sheet.outline[1][0];
    let margin = 1.0;
    let side = 2.0 * (outer + margin);
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}mm" height="{w}mm" viewBox="{o} {o} {w} {w}">"#,
        w = num(side),
        o = num(-(outer + margin))
    );
    let _ = writeln!(
        s,
        "<title>{} LC film cut: {} slits</title>",
        crate::io::xml::escape(name),
        sheet.slits.len()
    );
    let _ = writeln!(
        s,
        "<desc>Units: millimetres (1 user unit = 1 mm). Film frame with y up, drawn with y flipped. Blue: outline; red: slits (closed paths, cut through).</desc>"
    );
    let _ = writeln!(
        s,
        r##"<g id="outline" fill="none" stroke="#0000ff" stroke-width="0.05">"##
    );
    let _ = writeln!(
        s,
        r#"<path id="outline-0" d="{}"/>"#,
        path_d(&sheet.outline)
    );
    let _ = writeln!(s, "</g>");
    let _ = writeln!(
        s,
        r##"<g id="slits" fill="none" stroke="#ff0000" stroke-width="0.05">"##
    );
    for (i, sl) in sheet.slits.iter().enumerate() {
        let _ = writeln!(s, r#"<path id="slit-{i}" d="{}"/>"#, path_d(&sl.polygon));
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(s, "</svg>");
    s
}

fn polyline(poly: &[P2], layer: &str) -> Entity {
    let mut lw = LwPolyline::default();
    lw.set_is_closed(true);
    lw.vertices = poly
        .iter()
        .map(|p| LwPolylineVertex {
            x: p[0] + 0.0,
            y: p[1] + 0.0,
            ..Default::default()
        })
        .collect();
    let mut e = Entity::new(EntityType::LwPolyline(lw));
    e.common.layer = layer.to_string();
    e
}

/// `lc_cut.dxf`: the outline and the slits as closed LWPOLYLINEs (see the module docs).
pub fn cut_dxf(sheet: &Sheet) -> Result<Vec<u8>, LcError> {
    let mut d = Drawing::new();
    d.header.version = AcadVersion::R2000;
    d.header.default_drawing_units = Units::Millimeters;
    d.header.drawing_units = DrawingUnits::Metric;
    let epoch_local = chrono::Local
        .with_ymd_and_hms(1900, 1, 1, 0, 0, 0)
        .earliest()
        .ok_or_else(|| LcError::Dxf("no local time for the DXF epoch".into()))?;
    let epoch_utc = chrono::Utc
        .with_ymd_and_hms(1900, 1, 1, 0, 0, 0)
        .earliest()
        .ok_or_else(|| LcError::Dxf("no UTC time for the DXF epoch".into()))?;
    d.header.creation_date = epoch_local;
    d.header.update_date = epoch_local;
    d.header.creation_date_universal = epoch_utc;
    d.header.update_date_universal = epoch_utc;
    d.header.fingerprint_guid = Default::default();
    d.header.version_guid = Default::default();
    d.add_layer(Layer {
        name: OUTLINE_LAYER.into(),
        color: Color::from_index(5),
        ..Default::default()
    });
    d.add_layer(Layer {
        name: SLITS_LAYER.into(),
        color: Color::from_index(1),
        ..Default::default()
    });
    d.add_entity(polyline(&sheet.outline, OUTLINE_LAYER));
    for s in &sheet.slits {
        d.add_entity(polyline(&s.polygon, SLITS_LAYER));
    }
    let mut out = Vec::new();
    d.save(&mut out)
        .map_err(|e| LcError::Dxf(format!("writing DXF: {e}")))?;
    Ok(out)
}
