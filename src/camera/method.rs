//! Which learned inverse a run uses, and the one interface [`super::run`] calls for both:
//! the dense sample-covariance path of [`super::inverse`] (the reference, m-space LU per
//! noise level) or the structured path of [`super::structured`] (stationary prior by FFT,
//! a Cholesky factorisation per noise level in the measurement space).
//!
//! `auto` (the default) takes the dense path up to [`AUTO_DENSE_PIXELS`] (the paper's 64 × 64,
//! where it is the reference the structured path is checked against) and the structured
//! path above it, where the dense m × m matrices (m = N²) stop being practical: 4 × 0.7 GB
//! at 96², 4 × 2.1 GB and hours of LU at 128².

use faer::Mat;

use super::CameraError;
use super::inverse::{self, Inverse};
use super::operator::{Forward, Sparse};
use super::structured::{self, Prior, Structured};
use crate::model::InputError;

/// `auto` takes the dense path up to this grid (pixels per side), the structured one above.
pub const AUTO_DENSE_PIXELS: usize = 64;
/// Largest grid of the dense path (its m × m matrices then take 4 × 0.7 GB).
pub const DENSE_MAX_PIXELS: usize = 96;

/// How the learned inverse is solved (`--inverse`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InverseMethod {
    /// Dense up to [`AUTO_DENSE_PIXELS`], structured above.
    #[default]
    Auto,
    /// The dense sample-covariance path ([`super::inverse`]).
    Dense,
    /// The stationary prior and the measurement-space Cholesky per noise level
    /// ([`super::structured`]).
    Structured,
}

impl InverseMethod {
    /// Parses `auto`, `dense` or `structured`.
    pub fn parse(s: &str) -> Result<InverseMethod, InputError> {
        match s.trim() {
            "auto" => Ok(InverseMethod::Auto),
            "dense" => Ok(InverseMethod::Dense),
            "structured" => Ok(InverseMethod::Structured),
            other => Err(InputError::new(
                "--inverse",
                other,
                "must be auto, dense or structured",
            )),
        }
    }

    /// The method `auto` stands for on an N grid (others stay as they are).
    pub fn resolve(self, pixels: usize) -> InverseMethod {
        match self {
            InverseMethod::Auto if pixels <= AUTO_DENSE_PIXELS => InverseMethod::Dense,
            InverseMethod::Auto => InverseMethod::Structured,
            m => m,
        }
    }

    /// Its name, as `--inverse` takes it.
    pub fn label(self) -> &'static str {
        match self {
            InverseMethod::Auto => "auto",
            InverseMethod::Dense => "dense",
            InverseMethod::Structured => "structured",
        }
    }

    /// What it solves, in words (`camera.json`'s `inverse`).
    pub fn describe(self) -> &'static str {
        match self {
            InverseMethod::Structured => {
                "structured: stationary prior C from the training set's power spectrum (autocorrelation R(i - j), applied by FFT on the 2N torus), X^T and C X^T formed by FFT, A = (X C) X^T one matrix product in the measurement space (l x l, faer); each noise level one Cholesky factorisation, x = C X^T (A + sigma^2 I)^-1 y"
            }
            _ => {
                "dense: sample-covariance form X^-1 = C X^T (X C X^T + sigma^2 I)^-1 = (C G + sigma^2 I)^-1 C X^T, C = P^T P / n, G = X^T X (ridge regression with lambda = n sigma^2 on noise-free measurements), LU in the m-space per noise level (faer)"
            }
        }
    }
}

/// What the training images give: the dense second moment (with S = TᵀT, which its Gram
/// matrices need) or the stationary prior.
pub enum Training {
    /// Ĉ = PᵀP/n and S = TᵀT, both m × m.
    Dense {
        /// Ĉ.
        c: Mat<f64>,
        /// S = TᵀT.
        s: Mat<f64>,
    },
    /// The stationary prior.
    Structured(Prior),
}

impl Training {
    /// Learns from `count` images of N × N pixels from `seed` by `method` (resolved);
    /// returns the seconds generating images and computing the moment or spectrum.
    pub fn learn(
        method: InverseMethod,
        sparse: &Sparse,
        n: usize,
        count: usize,
        seed: u64,
    ) -> (Training, f64, f64) {
        match method {
            InverseMethod::Structured => {
                let (p, tg, tm) = structured::stationary_prior(n, count, seed);
                (Training::Structured(p), tg, tm)
            }
            _ => {
                let (c, tg, tm) = inverse::training_moment_timed(n, count, seed);
                (
                    Training::Dense {
                        c,
                        s: sparse.gram(),
                    },
                    tg,
                    tm,
                )
            }
        }
    }

    /// The solver of one configuration.
    pub fn solver(&self, fwd: &Forward<'_>) -> Result<Solver<'_>, CameraError> {
        match self {
            Training::Dense { c, s } => {
                let g = fwd.gram(s);
                Ok(Solver::Dense(inverse::Normal::new(c, &g, fwd.t.t.rows)?, c))
            }
            Training::Structured(p) => Ok(Solver::Structured(Structured::new(p, fwd)?, p)),
        }
    }
}

/// One configuration's inverse, ready for any noise level.
pub enum Solver<'a> {
    /// Ĉ·G and Ĉ.
    Dense(inverse::Normal, &'a Mat<f64>),
    /// A = XĈXᵀ and the prior.
    Structured(Structured, &'a Prior),
}

/// The inverse at one noise level.
pub struct Level {
    /// Noise variance σ² (0 when noise-free).
    pub sigma2: f64,
    /// The ridge used (σ², or the floor when noise-free).
    pub ridge: f64,
    factor: LevelFactor,
}

/// A level's factorisation: the dense path's LU, or the structured path's Cholesky.
enum LevelFactor {
    Lu(Inverse),
    Llt(structured::Factor),
}

impl Solver<'_> {
    /// Seconds forming A (structured only).
    pub fn structured_timings(&self) -> Option<f64> {
        match self {
            Solver::Structured(s, _) => Some(s.form_s),
            Solver::Dense(..) => None,
        }
    }

    /// Mean signal power per measurement.
    pub fn signal_power(&self) -> f64 {
        match self {
            Solver::Dense(n, _) => n.signal_power,
            Solver::Structured(s, _) => s.signal_power,
        }
    }

    /// σ² of measurements at `snr_db` relative to the signal power (∞: 0).
    pub fn sigma2_at_snr(&self, snr_db: f64) -> f64 {
        if snr_db.is_infinite() {
            0.0
        } else {
            self.signal_power() / 10f64.powf(snr_db / 10.0)
        }
    }

    /// The inverse at noise variance `sigma2`: an LU on the dense path, a Cholesky
    /// factorisation of A + ridge·I on the structured one (which errors when that is not
    /// positive definite).
    pub fn level(&self, sigma2: f64) -> Result<Level, CameraError> {
        Ok(match self {
            Solver::Dense(n, _) => {
                let inv = n.factor(sigma2);
                Level {
                    sigma2,
                    ridge: inv.ridge,
                    factor: LevelFactor::Lu(inv),
                }
            }
            Solver::Structured(s, _) => {
                let ridge = s.ridge(sigma2);
                Level {
                    sigma2,
                    ridge,
                    factor: LevelFactor::Llt(s.factor(ridge)?),
                }
            }
        })
    }

    /// The reconstruction of measurements `y` at `level` (a level of this solver).
    pub fn reconstruct(
        &self,
        level: &Level,
        fwd: &Forward<'_>,
        y: &[f64],
    ) -> Result<Vec<f64>, CameraError> {
        match (self, &level.factor) {
            (Solver::Dense(_, c), LevelFactor::Lu(lu)) => Ok(lu.reconstruct(c, fwd, y)),
            (Solver::Structured(s, p), LevelFactor::Llt(f)) => s.reconstruct(p, fwd, y, f),
            _ => Err(CameraError::Solve(
                "a noise level of one inverse was used with another".into(),
            )),
        }
    }
}
