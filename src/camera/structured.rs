//! The structured learned inverse: a stationary prior applied by FFT and a Cholesky
//! factorisation per noise level in the measurement space, for grids where the dense m × m path of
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
//! is. The grid's Ĉ is, like the dense moment it averages, nearly positive semi-definite;
//! the ridge of each level (σ², floored at [`RIDGE_FLOOR`] of the signal power) makes
//! A + σ²I positive definite, and a level where it is not is refused ([`Structured::factor`]),
//! never clipped.
//!
//! # The solve: one product per configuration, one Cholesky per noise level
//!
//! With X = T·H (l × m) the sample-covariance inverse of [`super::inverse`] is, in the
//! measurement space,
//!
//! ```text
//! x̂ = Ĉ Xᵀ (A + σ²I)⁻¹ y,   A = X Ĉ Xᵀ   (l × l, l = 6912 for the default film)
//! ```
//!
//! Xᵀ is formed column by column: column j is Hᵀ·(row j of T), one FFT filter on the 2N
//! torus with the crop to the grid, two columns at once as the real and imaginary parts of
//! one complex FFT (every kernel is real); (XĈ)ᵀ = Ĉ·Xᵀ by a second filter. Then A =
//! (XĈ)·Xᵀ is one dense product (faer, lower triangle only, l²·m/2 multiply-adds). Applying
//! the sparse T to each filtered column instead (the first version) streams all of T's
//! non-zeros once per column pair, 3456 times per configuration: memory-bound, and at 128²
//! (T of ≈ 10⁸ non-zeros) slower than the whole product. The product needs Xᵀ and Ĉ·Xᵀ,
//! 2·l·m doubles (1.8 GB at 128², 7.2 GB at 256²), for the time it runs.
//!
//! Every noise level the run needs (the configuration's own σ² and each of the exposure
//! sweep's levels: 8 per configuration by default) is then one Cholesky factorisation of
//! A + σ²I ([`Structured::factor`], l³/3 multiply-adds) and, per image, two triangular
//! solves and Ĉ·Hᵀ·Tᵀ applied by FFT.
//!
//! # Why Cholesky per level, and not one eigendecomposition or CG
//!
//! One symmetric eigendecomposition A = QΛQᵀ would serve every level with matrix-vector
//! work, and by operation count (≈ 4–5 l³ with vectors) costs 12–15 factorisations. Measured
//! (faer 0.24, l = 6912, 2 threads, the same load) it took 119 s against 6.4 s for a
//! Cholesky: its tridiagonal reduction is memory-bound, so it costs ≈ 19 factorisations,
//! 2.3× the 8 of a default run. Conjugate gradients on A + σ²I need one matrix-free A·v per
//! iteration; A's spectrum falls by many decades (the bare film's blur), so at the bright
//! end of the sweep (σ² ≈ 10⁻⁷ of the signal power) CG would need, by the usual √κ
//! estimate, thousands of iterations per right-hand side.
//!
//! # Where it stops holding
//!
//! The prior is stationary by construction; dead-leaves discs are centred over a margin of
//! N/4 around the grid, so the true moment is nearly, not exactly, stationary at the border:
//! at 16² on a 288-measurement film the two paths' reconstructions agree to 0.017 SSIM
//! (`tests/camera.rs`); `benches/camera.rs` compares them at the paper's size. The larger
//! part of the gap is the dense moment's sampling error, not the border: at 64² and 40 dB
//! the worst SSIM difference falls from 0.0335 to 0.0122 when the dense path gets 4× the
//! training images, and an exactly stationary training process leaves it where it was
//! (docs/camera.md). A user scene that is far from the dead-leaves statistics is
//! reconstructed with the same prior either way.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::{Accum, Mat, MatMut, MatRef, Par};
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

/// The measurement-space inverse of one configuration: A = XĈXᵀ (its lower triangle),
/// factored per noise level.
pub struct Structured {
    /// A's lower triangle (the upper is not read).
    a: Mat<f64>,
    ht: Vec<C>,
    /// Mean signal power per measurement, trace(A)/l.
    pub signal_power: f64,
    /// Seconds forming A (the FFT filters and the product).
    pub form_s: f64,
}

impl std::fmt::Debug for Structured {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Structured {{ l: {}, signal_power: {} }}",
            self.a.nrows(),
            self.signal_power
        )
    }
}

/// One noise level's Cholesky factor of A + ridge·I.
pub struct Factor {
    /// L in the lower triangle (the upper is not read).
    l: Mat<f64>,
}

impl Structured {
    /// Forms A = X·Ĉ·Xᵀ for `fwd` under `prior`; refuses a film that measures nothing.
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
        let ht = torus.kernel(&fwd.h.kernel, true);
        // Xᵀ and (XĈ)ᵀ, N² × l column-major: column j is Hᵀ·(row j of T), and Ĉ of that.
        let mut xt = vec![0.0; nn * l];
        let mut zt = vec![0.0; nn * l];
        xt.par_chunks_mut(2 * nn)
            .zip(zt.par_chunks_mut(2 * nn))
            .enumerate()
            .for_each_init(
                || {
                    let v = || vec![0.0; nn];
                    (torus.work(), v(), v(), v(), v())
                },
                |(w, ra, rb, x_spare, z_spare), (p, (xs, zs))| {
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
                    // The last chunk of an odd l holds one column; its partner is a spare.
                    let two = xs.len() == 2 * nn;
                    let (xa, xb) = if two {
                        xs.split_at_mut(nn)
                    } else {
                        (xs, &mut x_spare[..])
                    };
                    let (za, zb) = if two {
                        zs.split_at_mut(nn)
                    } else {
                        (zs, &mut z_spare[..])
                    };
                    torus.filter_pair(w, &[&ht], ra, rb, xa, xb);
                    torus.filter_pair(w, &[&prior.spectrum], xa, xb, za, zb);
                },
            );
        let x = MatRef::from_column_major_slice(&xt, nn, l);
        let z = MatRef::from_column_major_slice(&zt, nn, l);
        // A = (XĈ)·Xᵀ = Zᵀ-columns against Xᵀ-columns, lower triangle only (half the work).
        let mut a = Mat::<f64>::zeros(l, l);
        triangular::matmul(
            a.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Replace,
            z.transpose(),
            BlockStructure::Rectangular,
            x,
            BlockStructure::Rectangular,
            1.0,
            Par::rayon(0),
        );
        drop(xt);
        drop(zt);
        let form_s = t0.elapsed().as_secs_f64();
        let trace: f64 = (0..l).map(|i| a[(i, i)]).sum();
        let ps = trace / l.max(1) as f64;
        if !(ps.is_finite() && ps > 0.0) {
            return Err(CameraError::Solve(format!(
                "the training signal power is {ps}: the film measures nothing"
            )));
        }
        Ok(Structured {
            a,
            ht,
            signal_power: ps,
            form_s,
        })
    }

    /// The Cholesky factor of A + `ridge`·I. Errors when that is not positive definite:
    /// the stationary prior on the grid is only nearly positive semi-definite, so a ridge
    /// below the magnitude of its most negative eigenvalue cannot be used (nothing is
    /// clipped or raised silently).
    pub fn factor(&self, ridge: f64) -> Result<Factor, CameraError> {
        let n = self.a.nrows();
        // One copy of A (382 MB at l = 6912), shifted and factored in place.
        let mut l = self.a.clone();
        for i in 0..n {
            l[(i, i)] += ridge;
        }
        let par = Par::rayon(0);
        let scratch = llt::factor::cholesky_in_place_scratch::<f64>(n, par, Default::default());
        let mut mem = MemBuffer::try_new(scratch).map_err(|_| {
            CameraError::Solve(format!(
                "no memory for the Cholesky factorisation's scratch ({n} values)"
            ))
        })?;
        // No dynamic regularisation (the default): a pivot ≤ 0 is an error, not raised.
        llt::factor::cholesky_in_place(
            l.as_mut(),
            Default::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| {
            CameraError::Solve(format!(
                "X C X^T + {ridge:e} I is not positive definite ({e:?}): the stationary prior's covariance on the grid has an eigenvalue below -{ridge:e}; use --inverse dense (up to 96 px) or a noisier level"
            ))
        })?;
        Ok(Factor { l })
    }

    /// The ridge for noise variance `sigma2` (σ², floored at [`RIDGE_FLOOR`] times the
    /// signal power as in the dense path).
    pub fn ridge(&self, sigma2: f64) -> f64 {
        sigma2.max(RIDGE_FLOOR * self.signal_power)
    }

    /// x̂ = Ĉ·Xᵀ·(A + ridge·I)⁻¹·y, with `factor` the Cholesky factor of A + ridge·I.
    /// Errors when `y` does not hold one value per measurement.
    pub fn reconstruct(
        &self,
        prior: &Prior,
        fwd: &Forward<'_>,
        y: &[f64],
        factor: &Factor,
    ) -> Result<Vec<f64>, CameraError> {
        let l = self.a.nrows();
        if y.len() != l {
            return Err(CameraError::Solve(format!(
                "{} measurements given to an inverse of {l}",
                y.len()
            )));
        }
        let mut u = y.to_vec();
        // L·Lᵀ·u = y: two triangular solves on L's lower triangle (no scratch needed).
        llt::solve::solve_in_place(
            factor.l.as_ref(),
            MatMut::from_column_major_slice_mut(&mut u, l, 1),
            Par::rayon(0),
            MemStack::new(&mut []),
        );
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
        Ok(out)
    }
}
