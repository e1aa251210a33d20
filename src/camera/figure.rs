//! `fig-camera.svg`: the paper's Fig. 6 for one design.
//!
//! Columns: the ground truth (blue frame, as in the paper), then one column per distance.
//! For each test image four rows: the optical image on the sensor plane without the
//! collimator, its reconstruction, the sensor image with the collimator, its
//! reconstruction. Every panel is labelled with its SSIM against the truth. Panels are the
//! 8-bit PNGs (2× nearest-neighbour upscale) embedded as data URIs, so the SVG stands alone.

use std::fmt::Write as _;

use base64::Engine as _;

use super::CameraError;
use super::metrics::png8_scaled;
use super::scene::Image;

/// One panel: an image and its label.
pub struct Panel<'a> {
    /// The image (values in [0, 1]; clipped).
    pub image: &'a Image,
    /// Label under it.
    pub label: String,
}

/// One test image's block: the truth and, per distance, the four panels
/// (sensor bare, reconstruction bare, sensor collimator, reconstruction collimator).
pub struct Block<'a> {
    /// Test image name.
    pub name: String,
    /// The ground truth.
    pub truth: &'a Image,
    /// Per distance, the four panels.
    pub columns: Vec<[Panel<'a>; 4]>,
}

const ROW_NAMES: [&str; 4] = [
    "sensor, no collimator",
    "reconstruction, no collimator",
    "sensor, collimator",
    "reconstruction, collimator",
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Renders the figure; `distances` label the columns (mm), `title` heads it.
pub fn svg(title: &str, distances: &[f64], blocks: &[Block<'_>]) -> Result<String, CameraError> {
    let n = blocks.first().map_or(64, |b| b.truth.n).max(1);
    let scale = 128usize.div_ceil(n).max(2);
    let img_px = (n * scale) as f64;
    let (left, top, gap, label_h) = (170.0, 64.0, 16.0, 16.0);
    let cell_w = img_px + gap;
    let cell_h = img_px + label_h + gap;
    let width = (left + cell_w * (distances.len() + 1) as f64 + gap).max(820.0);
    let height = top + cell_h * (4 * blocks.len()) as f64 + gap * blocks.len() as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let (head, rest) = title.split_once(": ").unwrap_or((title, ""));
    let _ = writeln!(
        s,
        r#"<text x="{gap}" y="18" font-size="14" font-weight="bold">{}</text>"#,
        esc(head)
    );
    let _ = writeln!(s, r#"<text x="{gap}" y="34">{}</text>"#, esc(rest));
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">ground truth</text>"#,
        left + img_px / 2.0,
        top - 8.0
    );
    for (k, d) in distances.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">d = {} mm</text>"#,
            left + cell_w * (k + 1) as f64 + img_px / 2.0,
            top - 8.0,
            d
        );
    }
    let b64 = |img: &Image| -> Result<String, CameraError> {
        Ok(base64::engine::general_purpose::STANDARD.encode(png8_scaled(img, scale)?))
    };
    for (bi, block) in blocks.iter().enumerate() {
        let y0 = top + (cell_h * 4.0 + gap) * bi as f64;
        let _ = writeln!(
            s,
            r#"<image x="{left}" y="{y0}" width="{img_px}" height="{img_px}" image-rendering="pixelated" href="data:image/png;base64,{}"/>"#,
            b64(block.truth)?
        );
        let _ = writeln!(
            s,
            r##"<rect x="{left}" y="{y0}" width="{img_px}" height="{img_px}" fill="none" stroke="#1f5fd6" stroke-width="3"/>"##
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            left + img_px / 2.0,
            y0 + img_px + 12.0,
            esc(&block.name)
        );
        for (r, name) in ROW_NAMES.iter().enumerate() {
            let y = y0 + cell_h * r as f64;
            let _ = writeln!(
                s,
                r#"<text x="{gap}" y="{}">{}</text>"#,
                y + img_px / 2.0,
                esc(name)
            );
            for (k, col) in block.columns.iter().enumerate() {
                let x = left + cell_w * (k + 1) as f64;
                let p = &col[r];
                let _ = writeln!(
                    s,
                    r#"<image x="{x}" y="{y}" width="{img_px}" height="{img_px}" image-rendering="pixelated" href="data:image/png;base64,{}"/>"#,
                    b64(p.image)?
                );
                let _ = writeln!(
                    s,
                    r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                    x + img_px / 2.0,
                    y + img_px + 12.0,
                    esc(&p.label)
                );
            }
        }
    }
    s.push_str("</svg>\n");
    Ok(s)
}
