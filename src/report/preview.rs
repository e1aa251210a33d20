//! The report's 3D preview: the plate's own mesh, streamed from [`Plate::emit`] into a small
//! software rasteriser (isometric orthographic camera, back-face culling, z-buffer, flat
//! Lambert shading), encoded as PNG and embedded as a data URI in an SVG that adds the scale
//! bar and labels.
//!
//! Two views: the whole plate, and a close-up of a small plate with the same cells, rim,
//! height and bend (a few cells across plus the border), which shows what the whole view is
//! too small to resolve. Bent plates are rendered bent (the mesh is the bent mesh).
//!
//! Why hand-written rather than `tiny-skia`: a painter's sort over ~10⁶ triangles is slower
//! and wrong for interpenetrating depth orders, and a z-buffer of 560 × 360 floats with
//! edge-function filling is ~150 lines with no dependency; the PNG goes through the `png`
//! crate already used for the PSF images.
//!
//! Cost: one emit pass over the whole mesh (two when bent: extent, then raster). Beyond
//! [`WHOLE_VIEW_MAX_HOLES`] holes the whole view is not rendered (the caption says so) and
//! only the close-up, built from the corner cells alone, is shown, to keep the report < 2 s.
//!
//! The SVG carries the projection (`data-projection="scale u0 v0"`, pixel = (u·scale − u0,
//! v0 − v·scale) with u = (x + y)/√2, v = (−x + y + 2z)/√6) so tests can project the plate's
//! bounding box themselves and compare it with the drawn silhouette.

use std::fmt::Write as _;

use base64::Engine;

use super::svg::{esc, px};
use crate::geometry::{Plate, PlateSpec};
use crate::mesh::{MeshError, MeshHeader, MeshSink, Point3};
use crate::model::{Collimator, MeshSettings, Outline};
use crate::units::format_length;

/// Most holes for which the whole plate is rendered from its full mesh.
pub const WHOLE_VIEW_MAX_HOLES: u64 = 100_000;
/// Image width, px.
pub const WIDTH: usize = 520;
/// Image height, px.
pub const HEIGHT: usize = 340;
/// Margin around the drawing, px.
const MARGIN: f64 = 12.0;
/// Background grey level.
pub const BACKGROUND: u8 = 255;

const S2: f64 = std::f64::consts::SQRT_2;
const S6: f64 = 2.449_489_742_783_178;

/// Screen coordinates (u right, v up) and depth (towards the viewer) of a point; the camera
/// looks from (1, −1, 1).
pub fn project(p: Point3) -> (f64, f64, f64) {
    let [x, y, z] = p;
    (
        (x + y) / S2,
        (-x + y + 2.0 * z) / S6,
        (x - y + z) / 3f64.sqrt(),
    )
}

/// One rendered view.
#[derive(Debug, Clone)]
pub struct View {
    /// PNG bytes (8-bit RGB).
    pub png: Vec<u8>,
    /// Pixels per mm.
    pub scale: f64,
    /// Pixel offsets: column = u·scale − u0, row = v0 − v·scale.
    pub offset: (f64, f64),
    /// Triangles drawn (front-facing).
    pub triangles: u64,
}

struct Extent {
    lo: (f64, f64),
    hi: (f64, f64),
}

impl MeshSink for Extent {
    fn begin(&mut self, _: &MeshHeader) -> Result<(), MeshError> {
        Ok(())
    }
    fn vertex(&mut self, _: u32, p: Point3) -> Result<(), MeshError> {
        let (u, v, _) = project(p);
        self.lo = (self.lo.0.min(u), self.lo.1.min(v));
        self.hi = (self.hi.0.max(u), self.hi.1.max(v));
        Ok(())
    }
    fn triangle(&mut self, _: [u32; 3], _: [Point3; 3]) -> Result<(), MeshError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}

struct Raster {
    scale: f64,
    offset: (f64, f64),
    rgb: Vec<u8>,
    depth: Vec<f64>,
    drawn: u64,
}

impl Raster {
    fn to_px(&self, p: Point3) -> (f64, f64, f64) {
        let (u, v, d) = project(p);
        (
            u * self.scale - self.offset.0,
            self.offset.1 - v * self.scale,
            d,
        )
    }
}

impl MeshSink for Raster {
    fn begin(&mut self, _: &MeshHeader) -> Result<(), MeshError> {
        Ok(())
    }
    fn vertex(&mut self, _: u32, _: Point3) -> Result<(), MeshError> {
        Ok(())
    }
    fn triangle(&mut self, _: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len == 0.0 {
            return Ok(());
        }
        let n = [n[0] / len, n[1] / len, n[2] / len];
        // Back faces (normal away from the camera at (1, −1, 1)) are hidden in a closed mesh.
        if n[0] - n[1] + n[2] <= 0.0 {
            return Ok(());
        }
        let light = [0.35, -0.55, 0.76];
        let lambert = (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]).max(0.0);
        let shade = 0.28 + 0.72 * lambert;
        let colour = [
            (70.0 + 150.0 * shade) as u8,
            (90.0 + 140.0 * shade) as u8,
            (120.0 + 125.0 * shade) as u8,
        ];
        let q = [self.to_px(p[0]), self.to_px(p[1]), self.to_px(p[2])];
        let (w, h) = (WIDTH as f64, HEIGHT as f64);
        let x0 = q
            .iter()
            .map(|t| t.0)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0);
        let x1 = q
            .iter()
            .map(|t| t.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(w - 1.0);
        let y0 = q
            .iter()
            .map(|t| t.1)
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0);
        let y1 = q
            .iter()
            .map(|t| t.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(h - 1.0);
        if x0 > x1 || y0 > y1 {
            return Ok(());
        }
        let area = (q[1].0 - q[0].0) * (q[2].1 - q[0].1) - (q[2].0 - q[0].0) * (q[1].1 - q[0].1);
        if area.abs() < 1e-12 {
            return Ok(());
        }
        self.drawn += 1;
        let edge = |a: (f64, f64, f64), b: (f64, f64, f64), x: f64, y: f64| {
            (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
        };
        for yi in y0 as usize..=y1 as usize {
            for xi in x0 as usize..=x1 as usize {
                let (x, y) = (xi as f64 + 0.5, yi as f64 + 0.5);
                let w0 = edge(q[1], q[2], x, y) / area;
                let w1 = edge(q[2], q[0], x, y) / area;
                let w2 = 1.0 - w0 - w1;
                // Inclusive edges (−ε) so shared edges leave no cracks.
                if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                    continue;
                }
                let d = w0 * q[0].2 + w1 * q[1].2 + w2 * q[2].2;
                let k = yi * WIDTH + xi;
                if d > self.depth[k] {
                    self.depth[k] = d;
                    self.rgb[3 * k..3 * k + 3].copy_from_slice(&colour);
                }
            }
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}

/// Errors of the preview.
#[derive(Debug, thiserror::Error)]
pub enum PreviewError {
    /// The plate could not be laid out.
    #[error(transparent)]
    Geometry(#[from] crate::geometry::GeometryError),
    /// The mesh stream failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// PNG encoding failed.
    #[error("preview PNG: {0}")]
    Png(String),
}

/// Renders a plate.
pub fn render(plate: &Plate) -> Result<View, PreviewError> {
    let mut ext = Extent {
        lo: (f64::INFINITY, f64::INFINITY),
        hi: (f64::NEG_INFINITY, f64::NEG_INFINITY),
    };
    if plate.bend().is_some() {
        plate.emit(&mut ext)?;
    } else {
        // Flat: the mesh fills its bounding box's projection, so its corners suffice.
        let b = plate.header().bbox;
        for i in 0..8 {
            let p = [
                if i & 1 == 0 { b.min[0] } else { b.max[0] },
                if i & 2 == 0 { b.min[1] } else { b.max[1] },
                if i & 4 == 0 { b.min[2] } else { b.max[2] },
            ];
            ext.vertex(0, p)?;
        }
    }
    let du = (ext.hi.0 - ext.lo.0).max(1e-12);
    let dv = (ext.hi.1 - ext.lo.1).max(1e-12);
    let scale = ((WIDTH as f64 - 2.0 * MARGIN) / du).min((HEIGHT as f64 - 2.0 * MARGIN) / dv);
    // Centre the drawing.
    let u0 = (ext.lo.0 + ext.hi.0) / 2.0 * scale - WIDTH as f64 / 2.0;
    let v0 = (ext.lo.1 + ext.hi.1) / 2.0 * scale + HEIGHT as f64 / 2.0;
    let mut r = Raster {
        scale,
        offset: (u0, v0),
        rgb: vec![BACKGROUND; WIDTH * HEIGHT * 3],
        depth: vec![f64::NEG_INFINITY; WIDTH * HEIGHT],
        drawn: 0,
    };
    plate.emit(&mut r)?;
    let mut png = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png, WIDTH as u32, HEIGHT as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| PreviewError::Png(e.to_string()))?;
        w.write_image_data(&r.rgb)
            .map_err(|e| PreviewError::Png(e.to_string()))?;
    }
    Ok(View {
        png,
        scale,
        offset: (u0, v0),
        triangles: r.drawn,
    })
}

/// The close-up plate: the same cells, height, border and bend, `cells` pitches across plus
/// the border on each side (a disc of that diameter for a circular outline).
pub fn closeup_collimator(c: &Collimator, cells: f64) -> Collimator {
    let side = 2.0 * c.border + cells * c.pitch;
    let mut s = c.clone();
    s.outline = match c.outline {
        Outline::Rectangle { width, depth } => Outline::Rectangle {
            width: side.min(width),
            depth: side.min(depth),
        },
        Outline::Circle { diameter } => Outline::Circle {
            diameter: side.min(diameter),
        },
    };
    s
}

fn nice_bar(mm: f64) -> f64 {
    let raw = mm / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r < 2.0 {
        1.0
    } else if r < 5.0 {
        2.0
    } else {
        5.0
    };
    m * mag
}

fn view_svg(id: &str, title: &str, v: &View, x: f64) -> String {
    let b64 = base64::engine::general_purpose::STANDARD.encode(&v.png);
    let visible_mm = (WIDTH as f64 - 2.0 * MARGIN) / v.scale;
    let bar = nice_bar(visible_mm);
    let bar_px = bar * v.scale;
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<g id="{id}" transform="translate({} 0)" data-projection="{} {} {}" data-image-size="{WIDTH} {HEIGHT}" data-triangles="{}"><text x="{}" y="16" font-size="13" text-anchor="middle">{}</text><image x="0" y="24" width="{WIDTH}" height="{HEIGHT}" href="data:image/png;base64,{b64}"/><g class="scale-bar" data-length-mm="{}" data-length-px="{}"><line x1="16" y1="{}" x2="{}" y2="{}" stroke="#1a1a1a" stroke-width="3"/><text x="16" y="{}" font-size="12">{} (along the horizontal)</text></g></g>"##,
        px(x),
        v.scale,
        v.offset.0,
        v.offset.1,
        v.triangles,
        px(WIDTH as f64 / 2.0),
        esc(title),
        bar,
        px(bar_px),
        px(24.0 + HEIGHT as f64 + 14.0),
        px(16.0 + bar_px),
        px(24.0 + HEIGHT as f64 + 14.0),
        px(24.0 + HEIGHT as f64 + 30.0),
        esc(&format_length(bar))
    );
    s
}

/// The preview figure: whole plate (when at most [`WHOLE_VIEW_MAX_HOLES`]) and the close-up,
/// side by side, with a note when the whole view is left out.
pub fn preview_svg(c: &Collimator, mesh: &MeshSettings) -> Result<(String, String), PreviewError> {
    // The row-wise count first: laying out a huge plate only to skip it would cost seconds.
    let holes = crate::explore::hole_count(c, c.pitch, c.wall, mesh.chord_tolerance);
    let close = Plate::new(PlateSpec::new(&closeup_collimator(c, 5.0), mesh))?;
    let close_view = render(&close)?;
    let (width, mut body, note) = if holes <= WHOLE_VIEW_MAX_HOLES {
        let v = render(&Plate::new(PlateSpec::new(c, mesh))?)?;
        (
            2.0 * WIDTH as f64 + 24.0,
            view_svg("preview-whole", "whole plate", &v, 0.0),
            String::new(),
        )
    } else {
        (
            WIDTH as f64,
            String::new(),
            format!(
                " The whole plate ({holes} holes) is not rendered: beyond {WHOLE_VIEW_MAX_HOLES} holes only the close-up, built from the corner cells alone, is drawn."
            ),
        )
    };
    let x = if body.is_empty() {
        0.0
    } else {
        WIDTH as f64 + 24.0
    };
    body.push_str(&view_svg(
        "preview-corner",
        &format!(
            "close-up: {} holes of the same cells and rim",
            close.holes()
        ),
        &close_view,
        x,
    ));
    let svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="Helvetica, Arial, sans-serif">{body}</svg>"#,
        px(width),
        HEIGHT + 64,
        px(width),
        HEIGHT + 64
    );
    Ok((svg, note))
}

/// Most triangles of the studio's 3D preview: past it, the preview is the close-up region.
pub const GLB_TRIANGLE_BUDGET: u64 = 400_000;

/// Cells across the representative region of a preview past [`GLB_TRIANGLE_BUDGET`].
pub const GLB_REGION_CELLS: f64 = 8.0;

/// The studio's 3D preview: a GLB of the plate, or past the triangle budget of a
/// representative region of it (the same cells, rim, height and bend), which it says.
#[derive(Debug, Clone)]
pub struct PreviewGlb {
    /// The GLB file.
    pub bytes: Vec<u8>,
    /// True when the GLB is the close-up region, not the whole plate.
    pub region: bool,
    /// Triangles in the GLB.
    pub triangles: u64,
    /// Holes in the GLB.
    pub holes: u64,
    /// Holes of the whole plate (the row-wise count).
    pub plate_holes: u64,
    /// One sentence saying what the GLB shows.
    pub note: String,
}

/// The 3D preview of `c` as a GLB (the plate's own mesh, the same stream as `collimator.glb`):
/// the whole plate when its mesh has at most `budget` triangles, otherwise the close-up of
/// [`GLB_REGION_CELLS`] cells across ([`closeup_collimator`]).
pub fn preview_glb(
    c: &Collimator,
    mesh: &MeshSettings,
    budget: u64,
) -> Result<PreviewGlb, PreviewError> {
    let plate_holes = crate::explore::hole_count(c, c.pitch, c.wall, mesh.chord_tolerance);
    // A plate with more holes than triangles in the budget is over it whatever its cells.
    let whole = if plate_holes <= budget {
        let p = Plate::new(PlateSpec::new(c, mesh))?;
        (p.header().triangles <= budget).then_some(p)
    } else {
        None
    };
    let (plate, region) = match whole {
        Some(p) => (p, false),
        None => (
            Plate::new(PlateSpec::new(
                &closeup_collimator(c, GLB_REGION_CELLS),
                mesh,
            ))?,
            true,
        ),
    };
    let bytes = glb_bytes(&plate)?;
    let triangles = plate.header().triangles;
    let holes = plate.holes();
    let note = if region {
        format!(
            "representative region: {holes} of the plate's {plate_holes} holes (the same cells, rim, height and bend), since the whole plate is over the preview's budget of {budget} triangles"
        )
    } else {
        format!("whole plate: {holes} holes, {triangles} triangles")
    };
    Ok(PreviewGlb {
        bytes,
        region,
        triangles,
        holes,
        plate_holes,
        note,
    })
}

/// The plate's GLB in memory (an anonymous scratch file, since the writer seeks with two
/// handles on one file).
fn glb_bytes(plate: &Plate) -> Result<Vec<u8>, PreviewError> {
    use std::io::{Read, Seek};
    let io = |source: std::io::Error| MeshError::Io {
        path: "<preview glb>".into(),
        source,
    };
    let file = tempfile::tempfile().map_err(io)?;
    let second = file.try_clone().map_err(io)?;
    let mut glb =
        crate::io::glb::GlbWriter::new(file, second, "collimator").with_path("preview.glb");
    plate.emit(&mut glb)?;
    let (mut file, _) = glb.into_inner();
    file.rewind().map_err(io)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).map_err(io)?;
    Ok(bytes)
}

#[cfg(test)]
mod glb_tests {
    use super::*;

    fn prototype() -> crate::design::Design {
        crate::design::parse_str(include_str!("../../examples/prototype.json")).unwrap()
    }

    #[test]
    fn a_plate_within_the_budget_is_previewed_whole() {
        let d = prototype();
        let p = preview_glb(&d.collimator, &d.mesh, GLB_TRIANGLE_BUDGET).unwrap();
        assert!(!p.region);
        // (60 − 2·2 − 0.8)/1.6 + 1 = 35 holes per axis.
        assert_eq!((p.holes, p.plate_holes), (1225, 1225));
        let mesh = crate::io::glb::read_glb_bytes(&p.bytes, "preview").unwrap();
        assert_eq!(mesh.triangles.len() as u64, p.triangles);
        assert!(p.note.starts_with("whole plate: 1225 holes"));
    }

    #[test]
    fn a_plate_over_the_budget_is_a_region_that_says_so() {
        let d = prototype();
        let whole = preview_glb(&d.collimator, &d.mesh, GLB_TRIANGLE_BUDGET).unwrap();
        let p = preview_glb(&d.collimator, &d.mesh, whole.triangles - 1).unwrap();
        assert!(p.region);
        assert!(p.triangles < whole.triangles);
        // 8 cells plus the border: (2·2 + 8·1.6 − 2·2 − 0.8)/1.6 + 1 = 8 holes per axis.
        assert_eq!((p.holes, p.plate_holes), (64, 1225));
        assert!(
            p.note
                .starts_with("representative region: 64 of the plate's 1225 holes"),
            "{}",
            p.note
        );
        let mesh = crate::io::glb::read_glb_bytes(&p.bytes, "preview").unwrap();
        assert_eq!(mesh.triangles.len() as u64, p.triangles);
    }
}
