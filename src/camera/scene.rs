//! Scene images on the reconstruction grid: training images with natural-image statistics,
//! procedural test targets, and user PNGs.
//!
//! # Images
//!
//! An [`Image`] is N × N grey values, row-major, row 0 at the top (y = +A/2) and column 0 at
//! the left, the pixel order of [`crate::lc::transport`]. Values are scene intensities in
//! [0, 1] (relative radiant intensity per unit area of the Lambertian scene plane).
//!
//! # Training images: dead leaves
//!
//! The paper trains on 60 000 photographs, which cannot be shipped. We use the **dead-leaves
//! model** (Matheron; Lee, Mumford & Huang 2001): opaque discs with radii drawn from
//! p(r) ∝ r⁻³ between r_min = 1 pixel and r_max = N pixels, uniform centres and uniform grey
//! levels in [0, 1], stacked front to back until every pixel is covered. It is the standard
//! generator of natural-image statistics: the r⁻³ law makes it scale invariant, with a power
//! spectrum close to 1/f² (the 1/f amplitude spectrum of photographs), sharp occlusion edges
//! and a piecewise-flat histogram — unlike a Gaussian 1/f field, which has no edges at all. A
//! leaf never drawn would be background: after [`MAX_LEAVES`] leaves any uncovered pixel takes
//! the grey of one more, infinitely large leaf behind all others (in practice every pixel is
//! covered after a few thousand leaves).
//!
//! Image i of a set uses its own ChaCha8 stream seeded from `(seed, i)`, so a set is the same
//! whatever the thread count, and image i does not depend on how many images are drawn.
//!
//! # Test images (not in the training distribution)
//!
//! * [`usaf_target`]: a USAF-1951-like bar target, four elements of three vertical and three
//!   horizontal bars (bar width 4, 3, 2, 1 pixels at N = 64, scaled with N), white on black.
//! * [`siemens_star`]: 16 black/white spoke pairs inside a disc of radius 0.45·N on grey,
//!   anti-aliased by 8 × 8 supersampling.
//! * a dead-leaves sample drawn from a stream no training image uses.
//! * user PNGs ([`from_png`]): 8- or 16-bit grey, grey-alpha, RGB or RGBA, converted to grey
//!   by Rec. 709 luma on the stored values and resampled to N × N by area averaging.
//!
//! # Why the Gaussian sampler is written here
//!
//! Noise uses the Box–Muller transform on the ChaCha8 stream (two lines, [`gaussian`]) rather
//! than `rand_distr`: its ziggurat sampler's output sequence is not promised to stay the same
//! across versions, and the outputs must be byte-identical for a given seed.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::CameraError;
use crate::model::InputError;

/// Leaves drawn before the remaining pixels (if any) take a background grey.
pub const MAX_LEAVES: usize = 200_000;

/// An N × N grey image, row-major, row 0 at the top; values nominally in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Pixels per side.
    pub n: usize,
    /// N² values.
    pub data: Vec<f64>,
}

impl Image {
    /// An image of zeros.
    pub fn zeros(n: usize) -> Image {
        Image {
            n,
            data: vec![0.0; n * n],
        }
    }

    /// The image rotated by +90° (counter-clockwise as displayed, x right and y up): the
    /// pixel at film position (x, y) moves to (−y, x).
    pub fn rotated_90(&self) -> Image {
        let n = self.n;
        let mut out = Image::zeros(n);
        for r in 0..n {
            for c in 0..n {
                // (x, y) ∝ (c, −r); (−y, x) → column n−1−r... in image indices:
                // new row = n−1−c, new column = r.
                out.data[(n - 1 - c) * n + r] = self.data[r * n + c];
            }
        }
        out
    }
}

/// The random stream of image `index` of the set seeded `seed`.
pub fn stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// A standard normal deviate (Box–Muller; see the module docs).
pub fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // 1 − U ∈ (0, 1] keeps the logarithm finite.
    let u1: f64 = 1.0 - rng.r#gen::<f64>();
    let u2: f64 = rng.r#gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A dead-leaves image of N × N pixels from `rng` (see the module docs).
pub fn dead_leaves(n: usize, rng: &mut ChaCha8Rng) -> Image {
    let mut img = Image::zeros(n);
    let mut covered = vec![false; n * n];
    let mut left = n * n;
    let nf = n as f64;
    let (rmin, rmax) = (1.0f64, nf.max(1.0));
    // Inverse CDF of p(r) ∝ r⁻³ on [rmin, rmax].
    let k = 1.0 - (rmin / rmax).powi(2);
    let margin = 0.25 * nf;
    let mut leaves = 0;
    while left > 0 && leaves < MAX_LEAVES {
        leaves += 1;
        let u: f64 = rng.r#gen::<f64>();
        let r = rmin / (1.0 - u * k).sqrt();
        let cx = -margin + rng.r#gen::<f64>() * (nf + 2.0 * margin);
        let cy = -margin + rng.r#gen::<f64>() * (nf + 2.0 * margin);
        let grey: f64 = rng.r#gen::<f64>();
        let lo = |c: f64| ((c - r - 0.5).ceil().max(0.0)) as usize;
        let hi = |c: f64| ((c + r - 0.5).floor().min(nf - 1.0)) as isize;
        let (c0, c1, r0, r1) = (lo(cx), hi(cx), lo(cy), hi(cy));
        if c1 < c0 as isize || r1 < r0 as isize {
            continue;
        }
        let r2 = r * r;
        for row in r0..=r1 as usize {
            let dy = row as f64 + 0.5 - cy;
            for col in c0..=c1 as usize {
                let dx = col as f64 + 0.5 - cx;
                let p = row * n + col;
                if !covered[p] && dx * dx + dy * dy <= r2 {
                    covered[p] = true;
                    img.data[p] = grey;
                    left -= 1;
                }
            }
        }
    }
    if left > 0 {
        let grey: f64 = rng.r#gen::<f64>();
        for (v, c) in img.data.iter_mut().zip(&covered) {
            if !c {
                *v = grey;
            }
        }
    }
    img
}

/// A USAF-1951-like bar target (see the module docs).
pub fn usaf_target(n: usize) -> Image {
    let mut img = Image::zeros(n);
    let s = n as f64 / 64.0;
    let px = |v: f64| (v * s).round() as usize;
    // (bar width, x, y) in pixels at N = 64.
    let elements = [
        (4.0, 4.0, 4.0),
        (3.0, 4.0, 28.0),
        (2.0, 4.0, 47.0),
        (1.0, 30.0, 47.0),
    ];
    let mut fill = |x0: usize, y0: usize, w: usize, h: usize| {
        for r in y0..(y0 + h).min(n) {
            for c in x0..(x0 + w).min(n) {
                img.data[r * n + c] = 1.0;
            }
        }
    };
    for (w, x, y) in elements {
        let bw = px(w).max(1);
        let (x0, y0) = (px(x), px(y));
        for b in 0..3 {
            // Three vertical bars, 5·w long, w apart.
            fill(x0 + 2 * b * bw, y0, bw, 5 * bw);
            // Three horizontal bars to the right, after a gap of w.
            fill(x0 + 6 * bw, y0 + 2 * b * bw, 5 * bw, bw);
        }
    }
    img
}

/// A Siemens star: 16 spoke pairs (see the module docs).
pub fn siemens_star(n: usize) -> Image {
    let mut img = Image::zeros(n);
    let nf = n as f64;
    let radius = 0.45 * nf;
    let spokes = 16.0;
    let ss = 8;
    for r in 0..n {
        for c in 0..n {
            let mut acc = 0.0;
            for i in 0..ss {
                for j in 0..ss {
                    let x = c as f64 + (j as f64 + 0.5) / ss as f64 - nf / 2.0;
                    let y = nf / 2.0 - (r as f64 + (i as f64 + 0.5) / ss as f64);
                    acc += if x.hypot(y) > radius {
                        0.5
                    } else {
                        let phase = (y.atan2(x) / std::f64::consts::TAU * 2.0 * spokes).floor();
                        if (phase as i64).rem_euclid(2) == 0 {
                            1.0
                        } else {
                            0.0
                        }
                    };
                }
            }
            img.data[r * n + c] = acc / (ss * ss) as f64;
        }
    }
    img
}

/// Decodes a PNG (`bytes`; `name` for messages, the `--image` value) into an N × N grey image.
pub fn from_png(name: &str, bytes: &[u8], n: usize) -> Result<Image, CameraError> {
    let bad = |why: String| -> CameraError {
        InputError::new(
            "--image",
            name,
            format!("must be a readable PNG file: {why}"),
        )
        .into()
    };
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| bad(e.to_string()))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| bad("image too large".into()))?;
    if size > 1 << 30 {
        return Err(bad(format!("{size} bytes decoded is over the 1 GiB limit")));
    }
    let mut buf = vec![0u8; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| bad(e.to_string()))?;
    let (w, h) = (info.width as usize, info.height as usize);
    if w == 0 || h == 0 {
        return Err(bad("empty image".into()));
    }
    let sixteen = info.bit_depth == png::BitDepth::Sixteen;
    let max = if sixteen { 65535.0 } else { 255.0 };
    let channels = info.color_type.samples();
    let sample = |i: usize| -> f64 {
        if sixteen {
            u16::from_be_bytes([buf[2 * i], buf[2 * i + 1]]) as f64 / max
        } else {
            buf[i] as f64 / max
        }
    };
    let stride = info.line_size / if sixteen { 2 } else { 1 };
    let grey = |x: usize, y: usize| -> f64 {
        let base = y * stride + x * channels;
        match channels {
            1 | 2 => sample(base),
            _ => 0.2126 * sample(base) + 0.7152 * sample(base + 1) + 0.0722 * sample(base + 2),
        }
    };
    // Area-average resampling: target pixel (r, c) covers source [c·w/N, (c+1)·w/N) × …
    let mut img = Image::zeros(n);
    let (sx, sy) = (w as f64 / n as f64, h as f64 / n as f64);
    for r in 0..n {
        let (y0, y1) = (r as f64 * sy, (r + 1) as f64 * sy);
        for c in 0..n {
            let (x0, x1) = (c as f64 * sx, (c + 1) as f64 * sx);
            let mut acc = 0.0;
            let mut area = 0.0;
            for y in (y0.floor() as usize)..(y1.ceil() as usize).min(h) {
                let wy = (y1.min(y as f64 + 1.0) - y0.max(y as f64)).max(0.0);
                for x in (x0.floor() as usize)..(x1.ceil() as usize).min(w) {
                    let wx = (x1.min(x as f64 + 1.0) - x0.max(x as f64)).max(0.0);
                    acc += wx * wy * grey(x, y);
                    area += wx * wy;
                }
            }
            img.data[r * n + c] = if area > 0.0 { acc / area } else { 0.0 };
        }
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_leaves_cover_and_stay_in_range() {
        let img = dead_leaves(32, &mut stream(1, 0));
        assert!(img.data.iter().all(|v| (0.0..=1.0).contains(v)));
        let distinct: std::collections::BTreeSet<u64> =
            img.data.iter().map(|v| v.to_bits()).collect();
        assert!(distinct.len() > 10, "{} grey levels", distinct.len());
    }

    #[test]
    fn rotation_four_times_is_identity() {
        let img = dead_leaves(9, &mut stream(3, 1));
        let r = img.rotated_90().rotated_90().rotated_90().rotated_90();
        assert_eq!(r, img);
        assert_ne!(img.rotated_90(), img);
    }
}
