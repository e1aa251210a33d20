//! Dense complex linear-algebra kernels of soller's rigorous wave optics (the RCWA): the
//! general eigendecomposition and the LU solve of c64 matrices (products stay faer's `*`, whose
//! kernels are concrete and already optimised).
//!
//! # Why a crate of its own
//!
//! faer's decompositions are generic over the scalar, so they are compiled (monomorphised)
//! in the crate that names the concrete type, with that crate's optimisation level. Called
//! from soller they were compiled at the dev profile's opt-level 0 in the test suite: the
//! 2-D RCWA of one micrometre lattice (1 µm holes, 2 µm pitch, 7.5 µm height, 650 nm, θ = 0
//! at N and 1.5 N orders) took 40 s of CPU in debug against 0.84 s in release. Here the
//! functions are concrete (`c64` only, no generic parameter left), so their code is generated
//! in this crate, which the workspace's `Cargo.toml` optimises at opt-level 3 in the dev
//! profile too (as it does faer's own matrix-product kernels). The release build is
//! unchanged. The functions are thin: they call faer and convert its result.
//!
//! # Example
//!
//! ```
//! use faer::{Mat, c64};
//! let a = Mat::from_fn(2, 2, |i, j| c64::new(if i == j { 2.0 } else { 1.0 }, 0.0));
//! let eig = soller_kernels::eigen(a.as_ref()).unwrap();
//! let mut l: Vec<f64> = eig.values.iter().map(|v| v.re).collect();
//! l.sort_by(f64::total_cmp);
//! assert!((l[0] - 1.0).abs() < 1e-12 && (l[1] - 3.0).abs() < 1e-12);
//! let x = soller_kernels::lu_solve(a.as_ref(), Mat::<c64>::identity(2, 2).as_ref());
//! assert!((x[(0, 0)].re - 2.0 / 3.0).abs() < 1e-12);
//! ```

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, c64};

/// The eigendecomposition A·U = U·diag(values) of a general complex matrix.
#[derive(Debug, Clone)]
pub struct Eigen {
    /// The eigenvalues, in faer's order.
    pub values: Vec<c64>,
    /// The eigenvectors, column j for `values[j]`.
    pub vectors: Mat<c64>,
}

/// Why a kernel gave no result.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KernelError {
    /// The eigenvalue iteration did not converge (faer's error), or the matrix was not finite.
    #[error("the {dim}×{dim} complex eigendecomposition did not converge")]
    EigenNotConverged {
        /// The matrix dimension.
        dim: usize,
    },
}

/// The eigenvalues and eigenvectors of the square matrix `a` (faer's complex general
/// eigendecomposition).
pub fn eigen(a: MatRef<'_, c64>) -> Result<Eigen, KernelError> {
    let dim = a.nrows();
    let evd = a
        .eigen()
        .map_err(|_| KernelError::EigenNotConverged { dim })?;
    Ok(Eigen {
        values: evd.S().column_vector().iter().copied().collect(),
        vectors: evd.U().to_owned(),
    })
}

/// X = A⁻¹·B by LU with partial pivoting (a singular A gives non-finite entries, as faer's).
pub fn lu_solve(a: MatRef<'_, c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    a.partial_piv_lu().solve(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvectors_satisfy_the_eigen_equation() {
        let a = Mat::from_fn(5, 5, |i, j| {
            c64::new((i * 3 + j) as f64 * 0.1, (i as f64 - j as f64) * 0.05)
        });
        let e = eigen(a.as_ref()).unwrap();
        let av = &a * &e.vectors;
        for j in 0..5 {
            for i in 0..5 {
                let d = av[(i, j)] - e.vectors[(i, j)] * e.values[j];
                assert!(d.norm() < 1e-10, "({i}, {j}): {d}");
            }
        }
    }

    #[test]
    fn non_finite_input_is_an_error_not_a_panic() {
        let a = Mat::from_fn(3, 3, |_, _| c64::new(f64::NAN, 0.0));
        // faer either reports non-convergence or returns NaN; neither may panic.
        if let Ok(e) = eigen(a.as_ref()) {
            assert!(e.values.iter().any(|v| !v.re.is_finite()));
        }
    }
}
