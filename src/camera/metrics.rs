//! Image quality (SSIM, PSNR) and 16-bit grey PNGs.
//!
//! # SSIM exactly as Wang et al. 2004
//!
//! [`ssim`] is the `iqa` crate's SSIM (feature `ssim`): an 11 × 11 Gaussian window with
//! σ = 1.5 normalised to sum 1, K1 = 0.01, K2 = 0.03, L the dynamic range, the mean of the
//! SSIM map over every position where the window fits (the "valid" region) — the same number
//! as scikit-image's `structural_similarity(..., gaussian_weights=True, sigma=1.5,
//! use_sample_covariance=False, data_range=1)` (its reflect-padded map cropped by 5 pixels
//! each side), which `tests/camera.rs` checks to 1e-6.
//!
//! `iqa` takes 8- or 16-bit samples, so an image is first **clipped to [0, 1] and quantised to
//! 16 bits** ([`quantise`]): the very samples written to the PNG. SSIM with L = 65535 on
//! those integers equals SSIM with data range 1 on the values k/65535, so the score is the one
//! a user computes from the PNGs. PSNR is `iqa`'s on the same samples: 10·log10(1/MSE) for
//! data range 1, `None` for identical images (infinite).

use super::CameraError;
use super::scene::Image;

/// Clips to [0, 1] and quantises to 16 bits (round to nearest). NaN maps to 0.
pub fn quantise(img: &Image) -> Vec<u16> {
    img.data
        .iter()
        .map(|&v| {
            let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
            (v * 65535.0).round() as u16
        })
        .collect()
}

fn gray16(img: &Image) -> Result<iqa::Image<iqa::Gray16>, CameraError> {
    iqa::Image::gray16(img.n as u32, img.n as u32, quantise(img))
        .map_err(|e| CameraError::Metric(e.to_string()))
}

/// Mean SSIM of `test` against `truth` (see the module docs). Images must be at least 11 × 11.
pub fn ssim(truth: &Image, test: &Image) -> Result<f64, CameraError> {
    iqa::ssim(&gray16(truth)?, &gray16(test)?, iqa::SsimOptions::default())
        .map_err(|e| CameraError::Metric(e.to_string()))
}

/// PSNR in dB for data range 1, `None` when the quantised images are identical.
pub fn psnr(truth: &Image, test: &Image) -> Result<Option<f64>, CameraError> {
    let v = iqa::psnr(&gray16(truth)?, &gray16(test)?, iqa::PsnrOptions::default())
        .map_err(|e| CameraError::Metric(e.to_string()))?;
    Ok(v.is_finite().then_some(v))
}

/// A 16-bit grey PNG of the quantised image.
pub fn png16(img: &Image) -> Result<Vec<u8>, CameraError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.n as u32, img.n as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        let mut w = enc
            .write_header()
            .map_err(|e| CameraError::Png(e.to_string()))?;
        let bytes: Vec<u8> = quantise(img).iter().flat_map(|v| v.to_be_bytes()).collect();
        w.write_image_data(&bytes)
            .map_err(|e| CameraError::Png(e.to_string()))?;
        w.finish().map_err(|e| CameraError::Png(e.to_string()))?;
    }
    Ok(out)
}

/// An 8-bit grey PNG, upscaled by `scale` (nearest neighbour), for the figure.
pub fn png8_scaled(img: &Image, scale: usize) -> Result<Vec<u8>, CameraError> {
    let n = img.n;
    let s = scale.max(1);
    let q: Vec<u8> = img
        .data
        .iter()
        .map(|&v| {
            let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
            (v * 255.0).round() as u8
        })
        .collect();
    let side = n * s;
    let mut px = vec![0u8; side * side];
    for r in 0..side {
        for c in 0..side {
            px[r * side + c] = q[(r / s) * n + c / s];
        }
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, side as u32, side as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| CameraError::Png(e.to_string()))?;
        w.write_image_data(&px)
            .map_err(|e| CameraError::Png(e.to_string()))?;
        w.finish().map_err(|e| CameraError::Png(e.to_string()))?;
    }
    Ok(out)
}
