//! A simulated PSF and its files: the 16-bit grey PNG, the CSV line profile and the JSON
//! statistics, all built in memory.
//!
//! # Design
//!
//! [`Psf`] is the result of `simulate`: the irradiance and visibility images, the profile and
//! the figures. The encoders are deterministic (the PNG has no time chunk, the CSV prints
//! fixed-precision exponents), so the same design gives the same bytes; the caller stages the
//! files.

use super::field::FieldImage;
use super::{PsfError, PsfStats};

/// `values` (n × n, row-major) as a grey PNG, `bits` = 8 or 16 per pixel, white = `peak`,
/// linear. Deterministic (no time chunks).
pub fn grey_png(values: &[f64], n: usize, peak: f64, bits: u8) -> Result<Vec<u8>, PsfError> {
    let scale = |v: f64, max: f64| {
        if peak > 0.0 {
            (v / peak * max).round().clamp(0.0, max)
        } else {
            0.0
        }
    };
    let mut data = Vec::with_capacity(n * n * 2);
    let depth = if bits == 16 {
        for &v in values {
            data.extend_from_slice(&(scale(v, 65535.0) as u16).to_be_bytes());
        }
        png::BitDepth::Sixteen
    } else {
        for &v in values {
            data.push(scale(v, 255.0) as u8);
        }
        png::BitDepth::Eight
    };
    let mut out = Vec::new();
    {
        let side = u32::try_from(n).map_err(|e| PsfError::Png(e.to_string()))?;
        let mut enc = png::Encoder::new(&mut out, side, side);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(depth);
        let mut w = enc
            .write_header()
            .map_err(|e| PsfError::Png(e.to_string()))?;
        w.write_image_data(&data)
            .map_err(|e| PsfError::Png(e.to_string()))?;
        w.finish().map_err(|e| PsfError::Png(e.to_string()))?;
    }
    Ok(out)
}

impl FieldImage {
    /// The image as a PNG, grey, `bits` = 8 or 16 per pixel, white = its own peak
    /// irradiance, linear.
    pub fn png(&self, bits: u8) -> Result<Vec<u8>, PsfError> {
        let peak = self.irradiance.iter().copied().fold(0.0, f64::max);
        grey_png(&self.irradiance, self.n, peak, bits)
    }
}

/// A simulated PSF.
#[derive(Debug, Clone, PartialEq)]
pub struct Psf {
    /// Pixels per side.
    pub n: usize,
    /// Pixel size, mm.
    pub pixel: f64,
    /// Irradiance, row-major, row 0 at +v (top of the image), W/mm².
    pub irradiance: Vec<f64>,
    /// Visibility (fraction of emitter positions whose ray passes), same layout.
    pub visibility: Vec<f64>,
    /// Line profile along x through the foot point: (x mm, irradiance W/mm², visibility).
    pub profile: Vec<(f64, f64, f64)>,
    /// The figures.
    pub stats: PsfStats,
    /// A bent plate's field-dependent PSF images (geometric response): the emitter above the
    /// apex and above the field's edge, on one window; empty for a flat plate.
    pub field: Vec<FieldImage>,
}

impl Psf {
    /// The image as a PNG, grey, `bits` = 8 or 16 per pixel, white = the peak irradiance,
    /// linear. Deterministic (no time chunks).
    pub fn png(&self, bits: u8) -> Result<Vec<u8>, PsfError> {
        grey_png(
            &self.irradiance,
            self.n,
            self.stats.peak_irradiance_w_per_mm2,
            bits,
        )
    }

    /// The line profile as CSV: a comment line with the units, a header, one row per sample.
    pub fn profile_csv(&self) -> String {
        use std::fmt::Write;
        let s = &self.stats;
        let mut out = format!(
            "# soller PSF line profile along x through the emitter's foot point; design {}, d = {} mm, {}; irradiance in W/mm2 for a 1 W/sr emitter\nx_mm,irradiance_w_per_mm2,visibility\n",
            s.design, s.distance_mm, s.mode
        );
        for &(x, w, v) in &self.profile {
            let _ = writeln!(out, "{x:.9e},{w:.9e},{v:.9e}");
        }
        out
    }

    /// The blur map of a bent plate as CSV (`psf.json`'s `field.map`), `None` when flat.
    pub fn field_csv(&self) -> Option<String> {
        use std::fmt::Write;
        let f = self.stats.field.as_ref()?;
        let mut out = format!(
            "# soller blur map of a bent plate across the film; design {}, d = {} mm, r = {} mm; emitters on the flat plane z = d; film positions are arc lengths; Eq. 3 b = {} mm; {}\nfield_x_mm,centre_u_mm,hole_tilt_deg,support_u_from_mm,support_u_to_mm,support_u_mm,support_v_mm\n",
            self.stats.design, f.distance_mm, f.bend_radius_mm, f.eq3_blur_diameter_mm, f.method
        );
        for p in &f.map {
            let _ = writeln!(
                out,
                "{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
                p.field_x_mm,
                p.centre_u_mm,
                p.hole_tilt_deg,
                p.support_u_from_mm,
                p.support_u_to_mm,
                p.support_u_mm,
                p.support_v_mm
            );
        }
        Some(out)
    }

    /// The output files in memory, by file name: `psf.png` (16-bit grey), `psf-profile.csv`
    /// and `psf.json`; for a bent plate also `psf-field-apex.png`, `psf-field-edge.png` (16-bit
    /// grey, each white at its own peak) and `psf-field.csv` (the blur map). The caller
    /// stages them.
    pub fn files(&self) -> Result<Vec<(&'static str, Vec<u8>)>, PsfError> {
        let mut j =
            serde_json::to_string_pretty(&self.stats).map_err(|e| PsfError::Json(e.to_string()))?;
        j.push('\n');
        let mut files = vec![
            ("psf.png", self.png(16)?),
            ("psf-profile.csv", self.profile_csv().into_bytes()),
            ("psf.json", j.into_bytes()),
        ];
        for (name, img) in ["psf-field-apex.png", "psf-field-edge.png"]
            .into_iter()
            .zip(&self.field)
        {
            files.push((name, img.png(16)?));
        }
        if let Some(csv) = self.field_csv() {
            files.push(("psf-field.csv", csv.into_bytes()));
        }
        Ok(files)
    }
}
