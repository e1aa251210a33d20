//! The sections read from the build's outputs: the mesh section from the typed [`Summary`]
//! (counts, the validator's scalar figures with their units, the files) and the LC section
//! (the Radon sampling SVG inlined with the film's counts; the cut layout is the numbered
//! figure `fig-lc-cut`).

use serde_json::Value;

use super::rows::{FileRow, LcSection, MeshStats};
use super::six_sig;
use crate::build::{LcFigures, Summary};
use crate::report::ReportError;

pub(super) fn scalar(v: &Value) -> String {
    match v {
        Value::Null => "—".into(),
        Value::Bool(b) => if *b { "yes" } else { "no" }.into(),
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => six_sig(x),
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// One row of the validator's table: a readable label, and areas, volumes and lengths in
/// the unit their size calls for.
fn validation_row(key: &str, v: &Value) -> (String, String) {
    use crate::units::{format_area, format_length, format_volume};
    let num = v.as_f64();
    let (label, text) = match (key, num) {
        ("area_mm2", Some(x)) => ("area".to_string(), format_area(x)),
        ("volume_mm3", Some(x)) => ("volume".to_string(), format_volume(x)),
        (k, Some(x)) if k.ends_with("_mm") => (
            k.trim_end_matches("_mm").replace('_', " "),
            format_length(x),
        ),
        (k, _) => (k.replace('_', " "), scalar(v)),
    };
    (label, text)
}

fn opt_int(v: Option<i64>) -> String {
    v.map_or_else(|| "—".to_string(), |g| g.to_string())
}

/// The mesh section of a built design: its counts, the validator's figures and the files.
pub(super) fn mesh_stats(s: &Summary) -> Result<MeshStats, ReportError> {
    let rows = vec![
        ("holes".to_string(), s.holes.to_string()),
        (
            "triangles".to_string(),
            s.triangles
                .map_or_else(|| "no mesh built".to_string(), |t| t.to_string()),
        ),
        (
            "vertices".to_string(),
            s.vertices
                .map_or_else(|| "no mesh built".to_string(), |v| v.to_string()),
        ),
        (
            "genus (= holes for a valid plate)".to_string(),
            opt_int(s.genus),
        ),
        (
            "volume, from the mesh".to_string(),
            s.volume_mm3
                .map_or_else(|| "—".to_string(), crate::units::format_volume),
        ),
        (
            "volume, analytic".to_string(),
            crate::units::format_volume(s.analytic_volume_mm3),
        ),
        (
            "relative volume error".to_string(),
            s.volume_rel_error.map_or_else(|| "—".to_string(), six_sig),
        ),
        (
            "bounding box".to_string(),
            format!(
                "{} to {}",
                crate::units::format_lengths(&s.bbox_mm[0]),
                crate::units::format_lengths(&s.bbox_mm[1])
            ),
        ),
    ];
    // The validator's scalar figures, by name (its report is a flat record).
    let validation = match serde_json::to_value(&s.validation) {
        Ok(Value::Object(m)) => m
            .iter()
            .filter(|(_, v)| !v.is_object() && !v.is_array())
            .map(|(k, v)| validation_row(k, v))
            .collect(),
        Ok(_) => Vec::new(),
        Err(e) => return Err(ReportError::Json(e.to_string())),
    };
    let files = s
        .files
        .iter()
        .map(|f| FileRow {
            path: f.path.clone(),
            bytes: f.bytes.to_string(),
            sha256: f.sha256.clone(),
            format: f.format.to_string(),
            unit: f.unit.to_string(),
        })
        .collect();
    Ok(MeshStats {
        rows,
        validation,
        layout: s.layout.explanation.clone(),
        files,
    })
}

pub(super) fn lc_section(outputs: &LcFigures) -> LcSection {
    let inline = |name: &str, text: &str| -> String {
        // Drop the XML declaration; inside HTML the <svg> element stands on its own.
        let start = text.find("<svg").unwrap_or(0);
        format!(
            "<figure class=\"figure lc\">{}<figcaption>{name}</figcaption></figure>",
            text[start..].trim_end()
        )
    };
    // The cut is a numbered figure of its own (`fig-lc-cut`, drawn at page scale): the
    // cutter's file, 1 unit = 1 mm with hairline strokes, reads as an empty square there.
    let radon = inline("radon_sampling.svg", &outputs.radon_svg);
    LcSection {
        svg: radon,
        counts: outputs.counts.clone(),
        files: crate::build::lc::FILES.to_vec(),
    }
}
