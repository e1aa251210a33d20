//! The forward operators: H (collimator or bare film) as an FFT convolution, T (the LC light
//! transport) as a sparse matrix, and their composition X = T·H.
//!
//! # H: a shift-invariant kernel on the pixel grid
//!
//! The scene is a plane parallel to the LC at distance d, discretised on the N × N
//! reconstruction grid (pixel Δ = A/N, the same grid as T). Each scene pixel is a square of
//! uniform intensity; each LC pixel integrates the irradiance over its area. For a
//! point-spread function k(t) (irradiance on the LC at lateral offset t from a unit point
//! source), the weight from scene pixel q to LC pixel p is
//!
//! ```text
//! K[p − q] = ∫∫ k(t) · Λ(t_x/Δ − u) · Λ(t_y/Δ − v) dt,   (u, v) = p − q in pixels,
//! ```
//!
//! Λ the unit triangle (the autocorrelation of the pixel box: source box ⊛ detector box).
//! That is exact for a piecewise-constant scene and area-integrating pixels; the integral is
//! taken by the midpoint rule on a sub-pixel grid. (H·p)[r, c] = Σ K[u, v]·p[r − v, c − u]
//! with p = 0 outside the grid (the scene ends where the sensing area ends): the Toeplitz
//! matrix of the paper's Eq. 7, applied as a zero-padded FFT convolution ([`Convolver`],
//! rustfft), never as a dense N² × N² matrix.
//!
//! * **With the collimator** k is the cell-averaged PSF of [`crate::psf`] (lattice
//!   visibility × cos³θ/d², the shift-invariant PSF of the paper's H), sampled at 16 × 16
//!   sub-pixels (or finer, so that a sub-pixel is at most b/32) per kernel pixel; against the
//!   closed-form cell average of a flat square lattice the pixel weights agree to 7·10⁻⁴.
//! * **Without** k = cos³θ/d² = d/(|t|² + d²)^{3/2} over the whole film: every scene point
//!   lights every LC pixel (kernel radius N − 1), 8 × 8 sub-samples per kernel pixel.
//! * **Identity** (for tests): K = δ.
//!
//! Both physical kernels use the isotropic-emitter weight cos³θ/d² of [`crate::psf`]; a
//! Lambertian diffuser would add one more cos θ (under 1 % inside a 15° collimator's PSF,
//! more for the bare film's wide response). Kernel values are in the same relative unit for
//! both, so H·p with and without the collimator can be compared directly.
//!
//! # T and X
//!
//! T is [`crate::lc::transport::Transport`] (CSR). [`Forward`] holds T, its transpose and H's
//! two convolvers; it applies X = T·H and Xᵀ = Hᵀ·Tᵀ to images and forms the Gram matrix
//! G = XᵀX = Hᵀ·(TᵀT)·H (m × m, m = N²) that the inverse needs: TᵀT from the sparse rows, then
//! H applied to its columns twice (G = Hᵀ·(Hᵀ·S)ᵀ with S = TᵀT symmetric).

use std::sync::Arc;

use faer::Mat;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::scene::Image;
use crate::lc::transport::Transport;
use crate::model::{Collimator, InputError};
use crate::psf::{self, Mode, PsfOptions};
use crate::units::format_length;

/// Which optics sit between the scene and the LC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Optics {
    /// The collimator's cell-averaged PSF.
    Collimator,
    /// The bare LC: cos³θ/d² from each scene point over the whole film.
    BareFilm,
    /// No blur at all (H = I): for tests of T and the inverse alone.
    Identity,
}

/// A (2R+1) × (2R+1) kernel: `w[(v + R)·(2R+1) + (u + R)]` is the weight at offset (u, v)
/// pixels (u right, v down, in image indices).
#[derive(Debug, Clone, PartialEq)]
pub struct Kernel {
    /// Radius R in pixels.
    pub radius: usize,
    /// (2R+1)² weights.
    pub w: Vec<f64>,
}

impl Kernel {
    /// The identity (δ) kernel.
    pub fn identity() -> Kernel {
        Kernel {
            radius: 0,
            w: vec![1.0],
        }
    }

    /// Side 2R + 1.
    pub fn side(&self) -> usize {
        2 * self.radius + 1
    }

    /// Weight at offset (u, v) (0 outside).
    pub fn at(&self, u: isize, v: isize) -> f64 {
        let r = self.radius as isize;
        if u.abs() > r || v.abs() > r {
            return 0.0;
        }
        self.w[((v + r) as usize) * self.side() + (u + r) as usize]
    }

    /// The kernel of Hᵀ: point-reflected.
    pub fn flipped(&self) -> Kernel {
        let mut w = self.w.clone();
        w.reverse();
        Kernel {
            radius: self.radius,
            w,
        }
    }

    /// Sum of the weights.
    pub fn sum(&self) -> f64 {
        self.w.iter().sum()
    }
}

/// The unit triangle Λ(x) = max(0, 1 − |x|).
fn tri(x: f64) -> f64 {
    (1.0 - x.abs()).max(0.0)
}

/// Pixel-integrates a point-spread function sampled on a fine grid: `fine` is
/// `(2(R+1)·s)²` samples, row-major, row 0 at +y, of spacing Δ/s centred on the source,
/// covering offsets ±(R+1)·Δ. Returns K as in the module docs (per unit Δ²).
pub(super) fn integrate(fine: &[f64], radius: usize, s: usize) -> Kernel {
    let nf = 2 * (radius + 1) * s;
    let side = 2 * radius + 1;
    let mut w = vec![0.0; side * side];
    let half = nf as f64 / 2.0;
    // Fine sample i sits at offset (i + 0.5 − nf/2)/s pixels.
    let off: Vec<f64> = (0..nf)
        .map(|i| (i as f64 + 0.5 - half) / s as f64)
        .collect();
    let cell = 1.0 / (s * s) as f64;
    for (j, &oy) in off.iter().enumerate() {
        // Row 0 is +y, so row j sits at y = −off[j]; kernel v runs down the image (v = −y).
        let vy = oy;
        for (i, &ox) in off.iter().enumerate() {
            let k = fine[j * nf + i];
            if k == 0.0 {
                continue;
            }
            let u0 = ox.floor() as isize;
            let v0 = vy.floor() as isize;
            for v in v0..=v0 + 1 {
                let wy = tri(vy - v as f64);
                if wy == 0.0 || v.unsigned_abs() > radius {
                    continue;
                }
                for u in u0..=u0 + 1 {
                    let wx = tri(ox - u as f64);
                    if wx == 0.0 || u.unsigned_abs() > radius {
                        continue;
                    }
                    let idx =
                        (v + radius as isize) as usize * side + (u + radius as isize) as usize;
                    w[idx] += k * wx * wy * cell;
                }
            }
        }
    }
    Kernel { radius, w }
}

/// The collimator kernel at distance `d` on pixels of side `delta` (mm), from the
/// cell-averaged geometric PSF of [`crate::psf`].
pub fn collimator_kernel(c: &Collimator, d: f64, delta: f64) -> Result<Kernel, super::CameraError> {
    collimator_kernel_with(c, d, delta, &psf::Angular::Geometric)
}

/// [`collimator_kernel`] with the PSF's angular response (the wave one for a design that is
/// not geometric, [`psf::angular_response`]); the kernel then reaches out to where T falls to
/// 1 % of T(0) (at most 80°).
pub fn collimator_kernel_with(
    c: &Collimator,
    d: f64,
    delta: f64,
    angular: &psf::Angular,
) -> Result<Kernel, super::CameraError> {
    check_distance(c, d).map_err(super::CameraError::from)?;
    let b = crate::optics::blur_diameter(c.alpha_deg.to_radians(), d);
    let b = match angular {
        psf::Angular::Wave(r) => b.max(2.0 * d * r.angle_below(0.01).min(80f64.to_radians()).tan()),
        _ => b,
    };
    let radius = (b / (2.0 * delta)).ceil() as usize + 1;
    let s = 16usize.max((32.0 * delta / b).ceil() as usize).min(64);
    let nf = 2 * (radius + 1) * s;
    let opts = PsfOptions {
        distance: d,
        pixels: nf,
        window: Some(2.0 * (radius + 1) as f64 * delta),
        offset: [0.0, 0.0],
        mode: Mode::CellAverage { phases: None },
        profile_samples: 3,
        angular: angular.clone(),
    };
    let p = psf::simulate("camera", c, &opts)?;
    // psf irradiance is W/mm² per W/sr; the kernel integrates over offsets in pixel units,
    // so scale by Δ² to get the same unit as the bare-film kernel.
    let fine: Vec<f64> = p.irradiance.iter().map(|v| v * delta * delta).collect();
    Ok(integrate(&fine, radius, s))
}

/// The bare-film kernel at distance `d` for an N-pixel grid of pixel side `delta`:
/// cos³θ/d² over every offset of the grid (radius N − 1).
pub fn bare_kernel(d: f64, delta: f64, n: usize) -> Kernel {
    let radius = n.saturating_sub(1);
    let s = 8;
    let nf = 2 * (radius + 1) * s;
    let half = nf as f64 / 2.0;
    let step = delta / s as f64;
    let mut fine = vec![0.0; nf * nf];
    fine.par_chunks_mut(nf).enumerate().for_each(|(j, row)| {
        let y = (half - j as f64 - 0.5) * step;
        for (i, v) in row.iter_mut().enumerate() {
            let x = (i as f64 + 0.5 - half) * step;
            let r2 = x * x + y * y + d * d;
            *v = d / (r2 * r2.sqrt()) * delta * delta;
        }
    });
    integrate(&fine, radius, s)
}

/// Refuses a scene at or below the collimator's top.
pub fn check_distance(c: &Collimator, d: f64) -> Result<(), InputError> {
    if !(d.is_finite() && d > c.height) {
        return Err(InputError::new(
            "--distances",
            format_length(d),
            format!(
                "must exceed the collimator height {} (the scene is above the plate)",
                format_length(c.height)
            ),
        ));
    }
    Ok(())
}

/// Smallest 2^a·3^b ≥ n (sizes rustfft handles fastest).
fn fft_size(n: usize) -> usize {
    let mut best = usize::MAX;
    let mut p2 = 1usize;
    while p2 < 2 * n.max(1) {
        let mut p = p2;
        while p < n {
            p *= 3;
        }
        best = best.min(p);
        p2 *= 2;
    }
    best
}

/// Linear (zero-padded) 2-D convolution of N × N images with one kernel, by FFT.
pub struct Convolver {
    n: usize,
    radius: usize,
    f: usize,
    spectrum: Vec<Complex64>,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for Convolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Convolver {{ n: {}, radius: {}, fft: {} }}",
            self.n, self.radius, self.f
        )
    }
}

impl Convolver {
    /// Plans the convolution of N × N images with `k`.
    pub fn new(k: &Kernel, n: usize) -> Convolver {
        let f = fft_size(n + 2 * k.radius);
        let mut planner = FftPlanner::new();
        let fwd = planner.plan_fft_forward(f);
        let inv = planner.plan_fft_inverse(f);
        let side = k.side();
        let mut spectrum = vec![Complex64::new(0.0, 0.0); f * f];
        for v in 0..side {
            for u in 0..side {
                spectrum[v * f + u] = Complex64::new(k.w[v * side + u], 0.0);
            }
        }
        let mut conv = Convolver {
            n,
            radius: k.radius,
            f,
            spectrum: Vec::new(),
            fwd,
            inv,
        };
        conv.fft2(&mut spectrum, true);
        let scale = 1.0 / (f * f) as f64;
        for z in &mut spectrum {
            *z *= scale;
        }
        conv.spectrum = spectrum;
        conv
    }

    fn fft2(&self, buf: &mut [Complex64], forward: bool) {
        let f = self.f;
        let plan = if forward { &self.fwd } else { &self.inv };
        let mut scratch = vec![Complex64::new(0.0, 0.0); plan.get_inplace_scratch_len()];
        for row in buf.chunks_mut(f) {
            plan.process_with_scratch(row, &mut scratch);
        }
        let mut col = vec![Complex64::new(0.0, 0.0); f];
        for c in 0..f {
            for r in 0..f {
                col[r] = buf[r * f + c];
            }
            plan.process_with_scratch(&mut col, &mut scratch);
            for r in 0..f {
                buf[r * f + c] = col[r];
            }
        }
    }

    /// Convolves two images at once (one as the real, one as the imaginary part: the kernel
    /// is real). Inputs and outputs are N² row-major.
    pub fn apply_pair(&self, a: &[f64], b: &[f64], out_a: &mut [f64], out_b: &mut [f64]) {
        let (n, f, r) = (self.n, self.f, self.radius);
        let mut buf = vec![Complex64::new(0.0, 0.0); f * f];
        for row in 0..n {
            for c in 0..n {
                buf[row * f + c] = Complex64::new(a[row * n + c], b[row * n + c]);
            }
        }
        self.fft2(&mut buf, true);
        for (z, k) in buf.iter_mut().zip(&self.spectrum) {
            *z *= k;
        }
        self.fft2(&mut buf, false);
        for row in 0..n {
            for c in 0..n {
                let z = buf[(row + r) * f + c + r];
                out_a[row * n + c] = z.re;
                out_b[row * n + c] = z.im;
            }
        }
    }

    /// Convolves one image.
    pub fn apply(&self, a: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; a.len()];
        let mut dummy = vec![0.0; a.len()];
        let zeros = vec![0.0; a.len()];
        self.apply_pair(a, &zeros, &mut out, &mut dummy);
        out
    }

    /// Convolves every column of an m × m matrix (m = N²) in place, in parallel.
    pub fn apply_columns(&self, m: &mut Mat<f64>) {
        let nn = self.n * self.n;
        let cols = m.ncols();
        let mut pairs: Vec<(usize, Vec<f64>, Vec<f64>)> = (0..cols.div_ceil(2))
            .map(|p| (p, Vec::new(), Vec::new()))
            .collect();
        pairs.par_iter_mut().for_each(|(p, oa, ob)| {
            let ja = 2 * *p;
            let jb = ja + 1;
            let a = m.col_as_slice(ja);
            let zeros;
            let b = if jb < cols {
                m.col_as_slice(jb)
            } else {
                zeros = vec![0.0; nn];
                &zeros
            };
            *oa = vec![0.0; nn];
            *ob = vec![0.0; nn];
            self.apply_pair(a, b, oa, ob);
        });
        for (p, oa, ob) in pairs {
            m.col_as_slice_mut(2 * p).copy_from_slice(&oa);
            if 2 * p + 1 < cols {
                m.col_as_slice_mut(2 * p + 1).copy_from_slice(&ob);
            }
        }
    }
}

/// The blur H and its transpose.
#[derive(Debug)]
pub struct Blur {
    /// Which optics.
    pub optics: Optics,
    /// The kernel of H.
    pub kernel: Kernel,
    conv: Convolver,
    conv_t: Convolver,
    /// A bent plate's field-dependent H (geometric response), which then replaces `kernel`.
    patch: Option<super::patchwork::Patchwork>,
}

impl Blur {
    /// H for `optics` at distance `d` over an N grid of pixel `delta`.
    pub fn new(
        optics: Optics,
        c: &Collimator,
        d: f64,
        delta: f64,
        n: usize,
    ) -> Result<Blur, super::CameraError> {
        Blur::with_angular(optics, c, d, delta, n, &psf::Angular::Geometric)
    }

    /// [`Blur::new`] with the collimator PSF's angular response ([`psf::angular_response`]).
    pub fn with_angular(
        optics: Optics,
        c: &Collimator,
        d: f64,
        delta: f64,
        n: usize,
        angular: &psf::Angular,
    ) -> Result<Blur, super::CameraError> {
        check_distance(c, d).map_err(super::CameraError::from)?;
        if optics == Optics::Collimator
            && !matches!(angular, psf::Angular::Wave(_))
            && let Some(p) = super::patchwork::Patchwork::new(c, d, delta, n)?
        {
            let mut blur = Blur::from_kernel(optics, p.apex_kernel().clone(), n);
            blur.patch = Some(p);
            return Ok(blur);
        }
        let kernel = match optics {
            Optics::Collimator => collimator_kernel_with(c, d, delta, angular)?,
            Optics::BareFilm => bare_kernel(d, delta, n),
            Optics::Identity => Kernel::identity(),
        };
        Ok(Blur::from_kernel(optics, kernel, n))
    }

    /// H from a given kernel.
    pub fn from_kernel(optics: Optics, kernel: Kernel, n: usize) -> Blur {
        let conv = Convolver::new(&kernel, n);
        let conv_t = Convolver::new(&kernel.flipped(), n);
        Blur {
            optics,
            kernel,
            conv,
            conv_t,
            patch: None,
        }
    }

    /// The stated approximation of a bent plate's patchwork H, if H is one.
    pub fn approximation(&self) -> Option<String> {
        self.patch.as_ref().map(|p| p.approximation())
    }

    /// Hᵀ applied to every column of an m × m matrix in place.
    fn apply_t_columns(&self, m: &mut Mat<f64>) {
        match &self.patch {
            Some(p) => p.apply_t_columns(m),
            None => self.conv_t.apply_columns(m),
        }
    }

    /// H·p.
    pub fn apply(&self, p: &Image) -> Image {
        Image {
            n: p.n,
            data: match &self.patch {
                Some(pw) => pw.apply(&p.data),
                None => self.conv.apply(&p.data),
            },
        }
    }

    /// Hᵀ·q.
    pub fn apply_t(&self, q: &[f64]) -> Vec<f64> {
        match &self.patch {
            Some(pw) => pw.apply_t(q),
            None => self.conv_t.apply(q),
        }
    }
}

/// T in both orientations.
#[derive(Debug, Clone)]
pub struct Sparse {
    /// T (rows = measurements).
    pub t: Transport,
    /// Tᵀ as CSR: for each pixel, (measurement, value).
    tt_ptr: Vec<usize>,
    tt_row: Vec<u32>,
    tt_val: Vec<f64>,
}

impl Sparse {
    /// Wraps T and builds its transpose.
    pub fn new(t: Transport) -> Sparse {
        let m = t.cols();
        let mut count = vec![0usize; m + 1];
        for &c in &t.col {
            count[c as usize + 1] += 1;
        }
        for i in 0..m {
            count[i + 1] += count[i];
        }
        let mut next = count.clone();
        let mut tt_row = vec![0u32; t.nnz()];
        let mut tt_val = vec![0.0; t.nnz()];
        for j in 0..t.rows {
            let (cols, vals) = t.row(j);
            for (&c, &v) in cols.iter().zip(vals) {
                let k = next[c as usize];
                tt_row[k] = j as u32;
                tt_val[k] = v;
                next[c as usize] += 1;
            }
        }
        Sparse {
            t,
            tt_ptr: count,
            tt_row,
            tt_val,
        }
    }

    /// T·x.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        (0..self.t.rows)
            .map(|j| {
                let (c, v) = self.t.row(j);
                c.iter().zip(v).map(|(&c, &v)| v * x[c as usize]).sum()
            })
            .collect()
    }

    /// Tᵀ·y.
    pub fn apply_t(&self, y: &[f64]) -> Vec<f64> {
        (0..self.t.cols())
            .map(|p| {
                let (a, b) = (self.tt_ptr[p], self.tt_ptr[p + 1]);
                self.tt_row[a..b]
                    .iter()
                    .zip(&self.tt_val[a..b])
                    .map(|(&j, &v)| v * y[j as usize])
                    .sum()
            })
            .collect()
    }

    /// S = TᵀT (m × m, dense), column by column in parallel.
    pub fn gram(&self) -> Mat<f64> {
        let m = self.t.cols();
        let cols: Vec<Vec<f64>> = (0..m)
            .into_par_iter()
            .map(|p| {
                let mut col = vec![0.0; m];
                let (a, b) = (self.tt_ptr[p], self.tt_ptr[p + 1]);
                for (&j, &v) in self.tt_row[a..b].iter().zip(&self.tt_val[a..b]) {
                    let (c, w) = self.t.row(j as usize);
                    for (&q, &wq) in c.iter().zip(w) {
                        col[q as usize] += v * wq;
                    }
                }
                col
            })
            .collect();
        let mut s = Mat::<f64>::zeros(m, m);
        for (p, col) in cols.into_iter().enumerate() {
            s.col_as_slice_mut(p).copy_from_slice(&col);
        }
        s
    }
}

/// X = T·H for one optics and distance.
#[derive(Debug)]
pub struct Forward<'a> {
    /// T.
    pub t: &'a Sparse,
    /// H.
    pub h: Blur,
}

impl Forward<'_> {
    /// The optical image on the sensor, H·p.
    pub fn sensor(&self, p: &Image) -> Image {
        self.h.apply(p)
    }

    /// X·p = T·(H·p).
    pub fn apply(&self, p: &Image) -> Vec<f64> {
        self.t.apply(&self.h.apply(p).data)
    }

    /// Xᵀ·y = Hᵀ·(Tᵀ·y).
    pub fn apply_t(&self, y: &[f64]) -> Vec<f64> {
        self.h.apply_t(&self.t.apply_t(y))
    }

    /// G = XᵀX = Hᵀ·S·H given S = TᵀT.
    pub fn gram(&self, s: &Mat<f64>) -> Mat<f64> {
        if self.h.optics == Optics::Identity {
            return s.clone();
        }
        // Hᵀ·S, then (Hᵀ·S)ᵀ = S·H, then Hᵀ·S·H.
        let mut a = s.clone();
        self.h.apply_t_columns(&mut a);
        let mut g = a.transpose().to_owned();
        self.h.apply_t_columns(&mut g);
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_sizes() {
        assert_eq!(fft_size(64), 64);
        assert_eq!(fft_size(65), 72);
        assert_eq!(fft_size(190), 192);
        assert_eq!(fft_size(1), 1);
    }

    #[test]
    fn fft_convolution_matches_direct() {
        let n = 7;
        let k = Kernel {
            radius: 2,
            w: (0..25).map(|i| (i as f64 * 0.37).sin()).collect(),
        };
        let p: Vec<f64> = (0..n * n).map(|i| (i as f64 * 0.91).cos()).collect();
        let conv = Convolver::new(&k, n);
        let got = conv.apply(&p);
        for r in 0..n as isize {
            for c in 0..n as isize {
                let mut want = 0.0;
                for v in -2..=2isize {
                    for u in -2..=2isize {
                        let (rr, cc) = (r - v, c - u);
                        if (0..n as isize).contains(&rr) && (0..n as isize).contains(&cc) {
                            want += k.at(u, v) * p[(rr * n as isize + cc) as usize];
                        }
                    }
                }
                let g = got[(r * n as isize + c) as usize];
                assert!((g - want).abs() < 1e-12, "{r},{c}: {g} vs {want}");
            }
        }
    }

    #[test]
    fn transpose_is_adjoint() {
        let n = 6;
        let k = Kernel {
            radius: 1,
            w: vec![0.1, 0.5, 0.2, 0.3, 1.0, 0.7, 0.0, 0.4, 0.9],
        };
        let b = Blur::from_kernel(Optics::Collimator, k, n);
        let x: Vec<f64> = (0..36).map(|i| (i as f64).sin()).collect();
        let y: Vec<f64> = (0..36).map(|i| (i as f64 * 1.3).cos()).collect();
        let hx = b.apply(&Image { n, data: x.clone() }).data;
        let hty = b.apply_t(&y);
        let a: f64 = hx.iter().zip(&y).map(|(a, b)| a * b).sum();
        let c: f64 = x.iter().zip(&hty).map(|(a, b)| a * b).sum();
        assert!((a - c).abs() < 1e-12);
    }
}
