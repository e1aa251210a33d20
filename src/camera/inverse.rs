//! The learned linear inverse X⁻¹ of the paper's Eq. 8–9, solved the fast way.
//!
//! # What the paper does
//!
//! n training images P (n × m), their measurements L = P·Xᵀ + E (n × l), and the least-squares
//! fit P = L·Y, Y = (LᵀL)⁻¹LᵀP, X⁻¹ = Yᵀ (Eq. 9). With n = 60 000, m = 4096 and l = 6912 that
//! is an l × l system whose normal matrix alone costs n·l² ≈ 3·10¹² multiply-adds.
//!
//! # What we solve (the sample-covariance form, in m-space)
//!
//! With Ĉ = PᵀP/n the training images' second-moment matrix (m × m), Gaussian noise of
//! variance σ² and ridge λ = n·σ², ridge regression on the noise-free measurements gives
//! exactly
//!
//! ```text
//! Y = (LᵀL + nσ²I)⁻¹LᵀP = (X Ĉ Xᵀ + σ²I)⁻¹ X Ĉ,   X⁻¹ = Ĉ Xᵀ (X Ĉ Xᵀ + σ²I)⁻¹,
//! ```
//!
//! which is also what the paper's noisy regression converges to as n grows (E\[LᵀL\]/n =
//! XĈXᵀ + σ²I, E\[LᵀP\]/n = XĈ): the noise is averaged analytically instead of sampled. By the
//! push-through identity X⁻¹ = (Ĉ·G + σ²I)⁻¹·Ĉ·Xᵀ with G = XᵀX, so the only dense system is
//! m × m (the smaller space, m = 4096 < l = 6912), factored once per optics and distance by
//! faer's partial-pivoting LU (Ĉ·G is not symmetric; Ĉ may be singular when n < m, the LU
//! does not care). Ĉ is accumulated in batches of training images (n never needs to be held
//! in memory) and shared by every configuration. A reconstruction is p̂ = (ĈG + σ²I)⁻¹·Ĉ·Xᵀy:
//! X⁻¹ itself (m × l) is never formed. [`ridge_regression`] is the direct fit, for tests and
//! small problems, solved in whichever of the l- or n-space is smaller.
//!
//! σ² = P_s / 10^(SNR/10), P_s = trace(Ĉ·G)/l the mean training-signal power per measurement.
//! For noise-free runs (SNR = ∞) the ridge is floored at 10⁻¹² · P_s so the system stays
//! regular; the floor is reported.

use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Accum, Mat, MatRef, Par, Side};
use rayon::prelude::*;

use super::CameraError;
use super::operator::Forward;
use super::scene::{self, Image};

/// Images generated per batch while accumulating Ĉ.
pub const BATCH: usize = 512;

/// Relative ridge floor for noise-free runs (times the mean signal power).
pub const RIDGE_FLOOR: f64 = 1e-12;

/// The training set's second-moment matrix Ĉ = PᵀP/n (m × m) of `count` dead-leaves images
/// of N × N pixels from `seed` (image i from stream i). Only the lower triangle is
/// accumulated (a symmetric rank-k update, half the multiply-adds of a full product), then
/// mirrored.
pub fn training_moment(n: usize, count: usize, seed: u64) -> Mat<f64> {
    training_moment_timed(n, count, seed).0
}

/// [`training_moment`] with the seconds spent generating the images and multiplying.
pub fn training_moment_timed(n: usize, count: usize, seed: u64) -> (Mat<f64>, f64, f64) {
    let m = n * n;
    let mut c = Mat::<f64>::zeros(m, m);
    let mut t_mul = 0.0;
    let t_gen = training_batches(n, count, seed, |imgs| {
        let t0 = std::time::Instant::now();
        // Pᵀ of the batch (m × b), column i = image i.
        let pt = Mat::<f64>::from_fn(m, imgs.len(), |j, i| imgs[i].data[j]);
        triangular::matmul(
            c.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Add,
            pt.as_ref(),
            BlockStructure::Rectangular,
            pt.transpose(),
            BlockStructure::Rectangular,
            1.0,
            Par::rayon(0),
        );
        t_mul += t0.elapsed().as_secs_f64();
    });
    let scale = 1.0 / count.max(1) as f64;
    for j in 0..m {
        for i in j..m {
            let v = c[(i, j)] * scale;
            c[(i, j)] = v;
            c[(j, i)] = v;
        }
    }
    (c, t_gen, t_mul)
}

/// Calls `each` on the `count` training images of N × N pixels from `seed` (image i from
/// stream i, generated in parallel), [`BATCH`] at a time; returns the seconds spent
/// generating them.
pub fn training_batches(n: usize, count: usize, seed: u64, mut each: impl FnMut(&[Image])) -> f64 {
    let mut t_gen = 0.0;
    let mut start = 0;
    while start < count {
        let b = BATCH.min(count - start);
        let t0 = std::time::Instant::now();
        let imgs: Vec<Image> = (start..start + b)
            .into_par_iter()
            .map(|i| scene::dead_leaves(n, &mut scene::stream(seed, i as u64)))
            .collect();
        t_gen += t0.elapsed().as_secs_f64();
        each(&imgs);
        start += b;
    }
    t_gen
}

/// Mean signal power per measurement, trace(Ĉ·G)/l (Ĉ and G symmetric).
///
/// The column dot products run in parallel, but they are summed in column order on one
/// thread: a rayon `sum()` adds in whatever order work stealing produced, so the last bit
/// (and every file downstream of σ²) would differ between runs.
pub fn signal_power(c: &Mat<f64>, g: &Mat<f64>, measurements: usize) -> f64 {
    let m = c.nrows();
    let columns: Vec<f64> = (0..m)
        .into_par_iter()
        .map(|j| {
            let (a, b) = (c.col_as_slice(j), g.col_as_slice(j));
            a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
        })
        .collect();
    let tr: f64 = columns.iter().sum();
    tr / measurements.max(1) as f64
}

/// The learned inverse for one configuration.
pub struct Inverse {
    lu: PartialPivLu<f64>,
    /// Noise variance σ² of the measurements (0 when noise-free).
    pub sigma2: f64,
    /// The ridge used (σ², or the floor when noise-free).
    pub ridge: f64,
    /// Mean signal power per measurement.
    pub signal_power: f64,
}

impl std::fmt::Debug for Inverse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Inverse {{ sigma2: {}, ridge: {} }}",
            self.sigma2, self.ridge
        )
    }
}

/// Ĉ·G for one configuration, kept so that the inverse can be factored at several noise
/// levels (the exposure sweep) without multiplying again.
pub struct Normal {
    a: Mat<f64>,
    /// Mean signal power per measurement, trace(Ĉ·G)/l.
    pub signal_power: f64,
}

impl Normal {
    /// Ĉ·G and the signal power; refuses a film that measures nothing.
    pub fn new(c: &Mat<f64>, g: &Mat<f64>, measurements: usize) -> Result<Normal, CameraError> {
        let m = c.nrows();
        let ps = signal_power(c, g, measurements);
        if !(ps.is_finite() && ps > 0.0) {
            return Err(CameraError::Solve(format!(
                "the training signal power is {ps}: the film measures nothing"
            )));
        }
        let mut a = Mat::<f64>::zeros(m, m);
        matmul(a.as_mut(), Accum::Replace, c, g, 1.0, Par::rayon(0));
        Ok(Normal {
            a,
            signal_power: ps,
        })
    }

    /// Factors Ĉ·G + σ²I for measurements of noise variance `sigma2` (signal units², 0 for
    /// noise-free: the ridge is then floored at [`RIDGE_FLOOR`] times the signal power).
    pub fn factor(&self, sigma2: f64) -> Inverse {
        let m = self.a.nrows();
        let ridge = sigma2.max(RIDGE_FLOOR * self.signal_power);
        let mut a = self.a.clone();
        for i in 0..m {
            a[(i, i)] += ridge;
        }
        Inverse {
            lu: a.partial_piv_lu(),
            sigma2,
            ridge,
            signal_power: self.signal_power,
        }
    }

    /// σ² of measurements at `snr_db` relative to the signal power (∞: 0).
    pub fn sigma2_at_snr(&self, snr_db: f64) -> f64 {
        if snr_db.is_infinite() {
            0.0
        } else {
            self.signal_power / 10f64.powf(snr_db / 10.0)
        }
    }
}

impl Inverse {
    /// Factors Ĉ·G + σ²I for measurements at `snr_db` (∞ for noise-free).
    pub fn learn(
        c: &Mat<f64>,
        g: &Mat<f64>,
        measurements: usize,
        snr_db: f64,
    ) -> Result<Inverse, CameraError> {
        let normal = Normal::new(c, g, measurements)?;
        Ok(normal.factor(normal.sigma2_at_snr(snr_db)))
    }

    /// p̂ = (ĈG + σ²I)⁻¹·Ĉ·Xᵀ·y.
    pub fn reconstruct(&self, c: &Mat<f64>, fwd: &Forward<'_>, y: &[f64]) -> Vec<f64> {
        let xty = fwd.apply_t(y);
        let m = xty.len();
        let v = Mat::<f64>::from_fn(m, 1, |i, _| xty[i]);
        let rhs = c * &v;
        let p = self.lu.solve(&rhs);
        (0..m).map(|i| p[(i, 0)]).collect()
    }
}

/// Direct ridge regression P ≈ L·Y (P n × m, L n × l): Y = (LᵀL + λI)⁻¹LᵀP, solved by
/// Cholesky in the l-space when l ≤ n, else as Lᵀ(LLᵀ + λI)⁻¹P in the n-space. Returns Y
/// (l × m); X⁻¹ = Yᵀ. λ = 0 is allowed when the system is regular.
pub fn ridge_regression(
    p: MatRef<'_, f64>,
    l: MatRef<'_, f64>,
    lambda: f64,
) -> Result<Mat<f64>, CameraError> {
    let (n, lw) = (l.nrows(), l.ncols());
    let fail = |e: faer::linalg::solvers::LltError| {
        CameraError::Solve(format!("normal equations not positive definite: {e:?}"))
    };
    if lw <= n {
        let mut a = l.transpose() * l;
        for i in 0..lw {
            a[(i, i)] += lambda;
        }
        let b = l.transpose() * p;
        Ok(a.llt(Side::Lower).map_err(fail)?.solve(&b))
    } else {
        let mut k = l * l.transpose();
        for i in 0..n {
            k[(i, i)] += lambda;
        }
        let z = k.llt(Side::Lower).map_err(fail)?.solve(p);
        Ok(l.transpose() * z)
    }
}
