//! The structured learned inverse: a stationary prior applied by FFT and one symmetric
//! eigendecomposition in the measurement space, for grids where the dense m × m path of
//! [`super::inverse`] does not fit (m = N², 2 GB per matrix at 128², 34 GB at 256²).
//!
//! # The prior: the training set's power spectrum
//!
//! Dead-leaves images are (nearly) stationary, so their second moment Ĉ_ij = E\[p_i p_j\]
//! depends only on the offset i − j: Ĉ is block-Toeplitz with Toeplitz blocks, Ĉ_ij =
//! R(i − j). [`stationary_prior`] estimates the autocorrelation R from the training images'
//! power spectra: each image zero-padded to the F × F torus (F = 2N, so that no offset of the
//! N × N grid wraps), |FFT|² summed over the set, inverse-transformed, and divided by the
//! number of pixel pairs at each offset, (N − |u|)(N − |v|)·n. That is exactly the mean of the
//! dense sample moment PᵀP/n over each of its diagonals (the Toeplitz projection of the
//! dense Ĉ, averaged over positions as well as images, so it is a less noisy estimate from
//! the same images; `tests/camera.rs` checks the identity). R is then embedded in the torus
//! (offsets ±N, which the grid never uses, set to 0) and its spectrum taken: Ĉ is diagonal
//! in that Fourier basis, and Ĉ·x is zero-pad, FFT, multiply, inverse FFT, crop: on the grid
//! exactly the Toeplitz matrix Ĉ_ij = R(i − j). The torus spectrum itself is not positive
//! (about a third of its absolute sum is negative at 16², from the unbiased estimate's noisy
//! long lags and the cut at ±N); clipping it would change Ĉ on the grid, so it is kept as it
//! is. The grid's Ĉ is, like the dense moment it averages, nearly positive semi-definite:
//! A's eigenvalues below zero are rounding-sized, set to 0, and the most negative one
//! relative to the largest is reported ([`Structured::negative`], `camera.json`
//! `configurations[].eigen_negative`).
//!
//! # The solve: one eigendecomposition per configuration
//!
//! With X = T·H (l × m) the sample-covariance inverse of [`super::inverse`] is, in the
//! measurement space,
//!
//! ```text
//! x̂ = Ĉ Xᵀ (A + σ²I)⁻¹ y,   A = X Ĉ Xᵀ   (l × l, l = 6912 for the default film)
//! ```
//!
//! A is formed column by column, matrix-free: column j is T·H·Ĉ·Hᵀ·(row j of T), three FFT
//! filters on the 2N torus with the crop to the grid between them (the scene is zero outside
//! the sensing area, and Ĉ is the prior of the grid only), two columns at once as the real
//! and imaginary parts of one complex FFT (every kernel is real), then symmetrised. Then ONE
//! symmetric eigendecomposition A = QΛQᵀ (faer). Every noise level the run needs (the
//! configuration's own σ² and each of the exposure sweep's levels: 8 per configuration by
//! default) is then (A + σ²I)⁻¹y = Q(Λ + σ²)⁻¹Qᵀy, two l × l matrix-vector products, plus
//! Ĉ·Hᵀ·Tᵀ applied by FFT: no factorisation per level.
//!
//! # Why an eigendecomposition, and not Cholesky per level or CG
//!
//! By operation count a symmetric eigendecomposition with vectors is about 4–5 l³, against
//! l³/3 per Cholesky: 12–15 factorisations, more than the 8 levels of a default run, but
//! flat however many levels the sweep has, and with no per-level work (not measured
//! separately yet: `timings_s.form_a` / `eigen` report the split). Conjugate gradients on
//! A + σ²I need one matrix-free A·v (six FFTs of the torus) per iteration; A's spectrum
//! falls by many decades (the bare film's blur), so at the bright end of the sweep (σ² ≈
//! 10⁻⁷ of the signal power) CG would need, by the usual √κ estimate, thousands of
//! iterations for each of the 24 right-hand sides per configuration (not run): more than
//! forming A once (l/2 = 3456 filter passes). Forming A grows with the number of torus
//! points (N² log N); the eigendecomposition does not grow with N.
//!
//! # Where it stops holding
//!
//! The prior is stationary by construction; dead-leaves discs are centred over a margin of
//! N/4 around the grid, so the true moment is nearly, not exactly, stationary at the border:
//! at 16² on a 288-measurement film the two paths' reconstructions agree to 0.017 SSIM
//! (`tests/camera.rs`); `benches/camera.rs` compares them at the paper's size. A user scene that is far from the dead-leaves statistics is
//! reconstructed with the same prior either way.

use std::sync::Arc;

use faer::{Mat, Side};
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::CameraError;
use super::inverse::{RIDGE_FLOOR, training_batches};
use super::operator::{Forward, Kernel};
use crate::model::InputError;

type C = Complex64;
const ZERO: C = C::new(0.0, 0.0);

/// Images per task while summing power spectra (a fixed split, so the sum is the same bytes
/// for any thread count).
const CHUNK: usize = 16;

/// 2-D FFTs on the F × F torus (F = 2N) of an N × N grid.
struct Torus {
    n: usize,
    f: usize,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

/// One thread's buffers.
struct Work {
    buf: Vec<C>,
    spec: Vec<C>,
    scratch: Vec<C>,
}

impl Torus {
    fn new(n: usize) -> Torus {
        let f = 2 * n;
        let mut planner = FftPlanner::new();
        Torus {
            n,
            f,
            fwd: planner.plan_fft_forward(f),
            inv: planner.plan_fft_inverse(f),
        }
    }

    fn work(&self) -> Work {
        let len = self
            .fwd
            .get_inplace_scratch_len()
            .max(self.inv.get_inplace_scratch_len());
        Work {
            buf: vec![ZERO; self.f * self.f],
            spec: vec![ZERO; self.f * self.f],
            scratch: vec![ZERO; len],
        }
    }

    /// Forward FFT of `w.buf` (row-major, rows ≥ `rows_in` zero) into `w.spec`, stored
    /// transposed (`spec[c·F + r]` = frequency (r, c)).
    fn forward(&self, w: &mut Work, rows_in: usize) {
        let f = self.f;
        self.fwd
            .process_with_scratch(&mut w.buf[..rows_in * f], &mut w.scratch);
        transpose(&w.buf, &mut w.spec, f, f);
        self.fwd.process_with_scratch(&mut w.spec, &mut w.scratch);
    }

    /// Inverse FFT (unnormalised) of the transposed spectrum `w.spec` into rows < `rows_out`
    /// of `w.buf` (row-major); `w.spec` is overwritten.
    fn inverse(&self, w: &mut Work, rows_out: usize) {
        let f = self.f;
        self.inv.process_with_scratch(&mut w.spec, &mut w.scratch);
        transpose(&w.spec, &mut w.buf, f, rows_out);
        self.inv
            .process_with_scratch(&mut w.buf[..rows_out * f], &mut w.scratch);
    }

    /// The transposed, 1/F²-scaled spectrum of a real F × F torus image (row-major).
    fn spectrum(&self, img: &[f64]) -> Vec<C> {
        let mut w = self.work();
        for (z, &v) in w.buf.iter_mut().zip(img) {
            *z = C::new(v, 0.0);
        }
        self.forward(&mut w, self.f);
        let scale = 1.0 / (self.f * self.f) as f64;
        w.spec.iter().map(|z| z * scale).collect()
    }

    /// A kernel of [`Kernel`]'s convention on the torus (offsets beyond ±(N − 1) never
    /// connect two grid pixels and are dropped); `flip` gives the transpose's kernel.
    fn kernel(&self, k: &Kernel, flip: bool) -> Vec<C> {
        let (f, r) = (self.f, k.radius as isize);
        let reach = r.min(self.n as isize - 1);
        let mut img = vec![0.0; f * f];
        for v in -reach..=reach {
            for u in -reach..=reach {
                let (row, col) = if flip { (-v, -u) } else { (v, u) };
                let at =
                    row.rem_euclid(f as isize) as usize * f + col.rem_euclid(f as isize) as usize;
                img[at] = k.at(u, v);
            }
        }
        self.spectrum(&img)
    }

    /// Two N × N images through `filters` in turn (each a transposed spectrum), cropped to
    /// the grid after each: the linear convolutions, without wrap-around.
    fn filter_pair(
        &self,
        w: &mut Work,
        filters: &[&[C]],
        a: &[f64],
        b: &[f64],
        out_a: &mut [f64],
        out_b: &mut [f64],
    ) {
        let (n, f) = (self.n, self.f);
        w.buf.fill(ZERO);
        for r in 0..n {
            for c in 0..n {
                w.buf[r * f + c] = C::new(a[r * n + c], b[r * n + c]);
            }
        }
        for filter in filters {
            self.forward(w, n);
            for (z, k) in w.spec.iter_mut().zip(filter.iter()) {
                *z *= k;
            }
            self.inverse(w, n);
            // Crop: zero the columns ≥ N of the rows kept (rows ≥ N stay zero).
            for r in 0..n {
                w.buf[r * f + n..(r + 1) * f].fill(ZERO);
            }
        }
        for r in 0..n {
            for c in 0..n {
                let z = w.buf[r * f + c];
                out_a[r * n + c] = z.re;
                out_b[r * n + c] = z.im;
            }
        }
    }
}

/// `dst` (rows_out × cols of the transpose) = the first `rows_out` rows of `src`ᵀ, `src`
/// being f × f: dst\[r·f + c\] = src\[c·f + r\] for r < rows_out. Blocked for the cache.
fn transpose(src: &[C], dst: &mut [C], f: usize, rows_out: usize) {
    const B: usize = 16;
    for r0 in (0..rows_out).step_by(B) {
        for c0 in (0..f).step_by(B) {
            for r in r0..(r0 + B).min(rows_out) {
                for c in c0..(c0 + B).min(f) {
                    dst[r * f + c] = src[c * f + r];
                }
            }
        }
    }
}

/// The stationary training prior Ĉ (see the module docs).
pub struct Prior {
    torus: Torus,
    /// Ĉ's spectrum on the torus (transposed, 1/F²-scaled).
    spectrum: Vec<C>,
    /// The autocorrelation R before clipping, row-major on the torus (offset (v, u) at
    /// `[(v mod F)·F + (u mod F)]`, 0 at offsets ±N).
    autocorrelation: Vec<f64>,
}

impl std::fmt::Debug for Prior {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Prior {{ n: {} }}", self.torus.n)
    }
}

/// The stationary prior of `count` dead-leaves images of N × N pixels from `seed` (image i
/// from stream i, the same images as [`super::inverse::training_moment`]), with the seconds
/// spent generating the images and transforming them.
pub fn stationary_prior(n: usize, count: usize, seed: u64) -> (Prior, f64, f64) {
    let torus = Torus::new(n);
    let f = torus.f;
    let mut power = vec![0.0; f * f];
    let mut t_fft = 0.0;
    let t_gen = training_batches(n, count, seed, |imgs| {
        let t0 = std::time::Instant::now();
        let parts: Vec<Vec<f64>> = imgs
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut w = torus.work();
                let mut acc = vec![0.0; f * f];
                for pair in chunk.chunks(2) {
                    w.buf.fill(ZERO);
                    for r in 0..n {
                        for c in 0..n {
                            let a = pair[0].data[r * n + c];
                            let b = pair.get(1).map_or(0.0, |p| p.data[r * n + c]);
                            w.buf[r * f + c] = C::new(a, b);
                        }
                    }
                    torus.forward(&mut w, n);
                    // |Z(k)|² = |A(k)|² + |B(k)|² + a cross term odd in k, which the
                    // symmetrisation below removes.
                    for (s, z) in acc.iter_mut().zip(&w.spec) {
                        *s += z.norm_sqr();
                    }
                }
                acc
            })
            .collect();
        for part in parts {
            for (p, v) in power.iter_mut().zip(part) {
                *p += v;
            }
        }
        t_fft += t0.elapsed().as_secs_f64();
    });
    let t0 = std::time::Instant::now();
    // Symmetrise, P(k) = (S(k) + S(−k)) / 2 (transposed layout: index c·F + r), and take the
    // inverse transform: Σ_x p(x)·p(x + δ) summed over the images, times F².
    let neg = |i: usize| (f - i) % f;
    let mut w = torus.work();
    for c in 0..f {
        for r in 0..f {
            let s = 0.5 * (power[c * f + r] + power[neg(c) * f + neg(r)]);
            w.spec[c * f + r] = C::new(s, 0.0);
        }
    }
    torus.inverse(&mut w, f);
    let mut acf = vec![0.0; f * f];
    let scale = 1.0 / ((f * f) as f64 * count.max(1) as f64);
    for (i, a) in acf.iter_mut().enumerate() {
        let (r, c) = (i / f, i % f);
        let off = |k: usize| {
            if k < n {
                Some(k)
            } else if k > n {
                Some(f - k)
            } else {
                None
            }
        };
        if let (Some(dv), Some(du)) = (off(r), off(c)) {
            *a = w.buf[i].re * scale / ((n - dv) * (n - du)) as f64;
        }
    }
    // R is even, so its spectrum is real: drop the rounding-sized imaginary parts.
    let spectrum = torus
        .spectrum(&acf)
        .iter()
        .map(|z| C::new(z.re, 0.0))
        .collect();
    t_fft += t0.elapsed().as_secs_f64();
    (
        Prior {
            torus,
            spectrum,
            autocorrelation: acf,
        },
        t_gen,
        t_fft,
    )
}

impl Prior {
    /// Grid N.
    pub fn pixels(&self) -> usize {
        self.torus.n
    }

    /// The estimated R at offset (u right, v down), pixels; 0 beyond
    /// ±(N − 1).
    pub fn autocorrelation(&self, u: isize, v: isize) -> f64 {
        let (n, f) = (self.torus.n as isize, self.torus.f as isize);
        if u.abs() >= n || v.abs() >= n {
            return 0.0;
        }
        self.autocorrelation[(v.rem_euclid(f) * f + u.rem_euclid(f)) as usize]
    }

    /// Ĉ·x for an N² image (row-major), by FFT.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let nn = x.len();
        let mut w = self.torus.work();
        let (mut out, mut dummy) = (vec![0.0; nn], vec![0.0; nn]);
        self.torus.filter_pair(
            &mut w,
            &[&self.spectrum],
            x,
            &vec![0.0; nn],
            &mut out,
            &mut dummy,
        );
        out
    }
}

/// The measurement-space inverse of one configuration: the eigendecomposition of A = XĈXᵀ.
pub struct Structured {
    q: Mat<f64>,
    lambda: Vec<f64>,
    ht: Vec<C>,
    /// Mean signal power per measurement, trace(A)/l.
    pub signal_power: f64,
    /// A's most negative eigenvalue over its largest (0 when none is negative); those
    /// eigenvalues are used as 0.
    pub negative: f64,
    /// Seconds forming A (the FFT filters).
    pub form_s: f64,
    /// Seconds in the eigendecomposition.
    pub eigen_s: f64,
}

impl std::fmt::Debug for Structured {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Structured {{ l: {}, signal_power: {} }}",
            self.lambda.len(),
            self.signal_power
        )
    }
}

impl Structured {
    /// Forms A = X·Ĉ·Xᵀ for `fwd` under `prior` and decomposes it; refuses a film that
    /// measures nothing.
    pub fn new(prior: &Prior, fwd: &Forward<'_>) -> Result<Structured, CameraError> {
        let torus = &prior.torus;
        let (n, l) = (torus.n, fwd.t.t.rows);
        let nn = n * n;
        if l == 0 {
            return Err(CameraError::Solve("the film has no measurements".into()));
        }
        // The prior and A are formed with one shift-invariant kernel; a bent plate's
        // patchwork H has one per band, which this path would silently replace by the first.
        if fwd.h.approximation().is_some() {
            return Err(CameraError::Input(InputError::new(
                "--inverse",
                "structured",
                "the structured inverse needs a shift-invariant H, and a bent plate's H is a patchwork of bands; use --inverse dense (up to 96 px)",
            )));
        }
        let t0 = std::time::Instant::now();
        let h = torus.kernel(&fwd.h.kernel, false);
        let ht = torus.kernel(&fwd.h.kernel, true);
        let filters: [&[C]; 3] = [&ht, &prior.spectrum, &h];
        let mut cols = vec![0.0; l * l];
        cols.par_chunks_mut(2 * l).enumerate().for_each_init(
            || {
                (
                    torus.work(),
                    vec![0.0; nn],
                    vec![0.0; nn],
                    vec![0.0; nn],
                    vec![0.0; nn],
                )
            },
            |(w, ra, rb, oa, ob), (p, out)| {
                let row = |j: usize, dst: &mut Vec<f64>| {
                    dst.fill(0.0);
                    if j < l {
                        let (c, v) = fwd.t.t.row(j);
                        for (&c, &v) in c.iter().zip(v) {
                            dst[c as usize] = v;
                        }
                    }
                };
                row(2 * p, ra);
                row(2 * p + 1, rb);
                torus.filter_pair(w, &filters, ra, rb, oa, ob);
                let (first, second) = out.split_at_mut(l.min(out.len()));
                first.copy_from_slice(&fwd.t.apply(oa));
                if !second.is_empty() {
                    second.copy_from_slice(&fwd.t.apply(ob));
                }
            },
        );
        let a = Mat::<f64>::from_fn(l, l, |i, j| 0.5 * (cols[j * l + i] + cols[i * l + j]));
        drop(cols);
        let form_s = t0.elapsed().as_secs_f64();
        let trace: f64 = (0..l).map(|i| a[(i, i)]).sum();
        let ps = trace / l.max(1) as f64;
        if !(ps.is_finite() && ps > 0.0) {
            return Err(CameraError::Solve(format!(
                "the training signal power is {ps}: the film measures nothing"
            )));
        }
        let t0 = std::time::Instant::now();
        let evd = a
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| CameraError::Solve(format!("eigendecomposition of X C X^T: {e:?}")))?;
        drop(a);
        let raw: Vec<f64> = evd.S().column_vector().iter().copied().collect();
        let top = raw.iter().fold(0.0f64, |a, &v| a.max(v));
        let low = raw.iter().fold(0.0f64, |a, &v| a.min(v));
        let negative = if top > 0.0 { -low / top } else { 0.0 };
        let lambda: Vec<f64> = raw.iter().map(|v| v.max(0.0)).collect();
        let q = evd.U().to_owned();
        Ok(Structured {
            q,
            lambda,
            ht,
            signal_power: ps,
            negative,
            form_s,
            eigen_s: t0.elapsed().as_secs_f64(),
        })
    }

    /// The ridge for noise variance `sigma2` (σ², floored at [`RIDGE_FLOOR`] times the
    /// signal power as in the dense path).
    pub fn ridge(&self, sigma2: f64) -> f64 {
        sigma2.max(RIDGE_FLOOR * self.signal_power)
    }

    /// x̂ = Ĉ·Xᵀ·(A + ridge·I)⁻¹·y.
    pub fn reconstruct(&self, prior: &Prior, fwd: &Forward<'_>, y: &[f64], ridge: f64) -> Vec<f64> {
        let l = self.lambda.len();
        let yv = Mat::<f64>::from_fn(l, 1, |i, _| y[i]);
        let mut t = self.q.transpose() * &yv;
        for (i, lam) in self.lambda.iter().enumerate() {
            t[(i, 0)] /= lam + ridge;
        }
        let u = &self.q * &t;
        let u: Vec<f64> = (0..l).map(|i| u[(i, 0)]).collect();
        let z = fwd.t.apply_t(&u);
        let nn = z.len();
        let torus = &prior.torus;
        let mut w = torus.work();
        let (mut out, mut dummy) = (vec![0.0; nn], vec![0.0; nn]);
        torus.filter_pair(
            &mut w,
            &[&self.ht, &prior.spectrum],
            &z,
            &vec![0.0; nn],
            &mut out,
            &mut dummy,
        );
        out
    }
}
