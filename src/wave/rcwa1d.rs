//! 1-D rigorous coupled-wave analysis (Fourier modal method) of a lamellar slit lattice.
//!
//! # Geometry and conventions
//!
//! A plate of height H that is periodic along x with period Λ (the pitch) and invariant along
//! y: in every period an air slit of width a centred on x = 0, the rest wall of complex index
//! n + iκ (ε = (n + iκ)²). Air above and below. A unit plane wave arrives from above in the
//! x–z plane at angle θ to the slit axis (z). Time convention exp(−iωt), fields
//! ∝ exp(i(kx·x + kz·z)), so κ > 0 absorbs.
//!
//! * TE (s): E along y (parallel to the slit walls). TM (p): H along y.
//! * Orders m = −M…M, kx_m = sin θ + m·λ/Λ (in units of k₀); N = 2M + 1 orders.
//! * Per-order efficiency: |t_m|²·Re(kz_m)/cos θ (air on both sides, for both polarisations);
//!   the total transmission sums the propagating orders. It is power per period over the
//!   incident power on one period, so it includes the open fraction a/Λ.
//!
//! # Method
//!
//! Inside the plate the field of order m is a sum of N eigenmodes exp(±i·q_j·k₀z):
//!
//! * TE: q² are the eigenvalues of ⟦ε⟧ − Kx² (Laurent's rule is exact here: E_y is continuous).
//! * TM: q² are the eigenvalues of ⟦1/ε⟧⁻¹·(I − Kx·⟦ε⟧⁻¹·Kx) (Li's inverse rule, Lalanne &
//!   Morris 1996, Li 1996): the product (1/ε)·∂ₓH_y is continuous, so it uses ⟦ε⟧⁻¹; the
//!   tangential E_x = (1/ε)·∂_zH_y multiplies a continuous field, so it uses ⟦1/ε⟧ (Laurent).
//!
//! ⟦f⟧ is the Toeplitz matrix of the Fourier coefficients of f. The eigenproblem is faer's
//! complex general eigendecomposition; q takes the root with Im q ≥ 0 (decaying downwards).
//!
//! **Stability (scattering-matrix form).** The modes are written with their exponentials
//! referenced to the interface they grow towards, c⁺·exp(iq·z) and c⁻·exp(−iq·(z − H)), so only
//! the bounded X = exp(iq·k₀H) (|X| ≤ 1) appears: this is the S-matrix of one layer, and it
//! stays well conditioned at any height (no exp(+|q|H) as in the transfer-matrix form). With
//! P = V + Kz·W and M = V − Kz·W (W the modes' field, V their tangential derivative, Kz the
//! air's kz), the interfaces give c⁻ = P⁻¹·M·X·c⁺ and (P − M·X·P⁻¹·M·X)·c⁺ = 2·Kz·δ₀.
//!
//! Limits of the model: a 1-D lattice of slits (the walls are infinitely long along y), the
//! 2-D hole lattice is not this. Wall tops are flat and the walls vertical.

use faer::c64;
use faer::{Mat, MatRef};

use super::{WallIndex, WaveError};

/// Most orders (N = 2M + 1) one solve accepts: a dense N×N complex eigenproblem.
pub const MAX_ORDERS_1D: usize = 1601;

/// Polarisation of the incident plane wave (plane of incidence x–z).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Polarisation {
    /// s: E perpendicular to the plane of incidence (TE, along the slit walls).
    S,
    /// p: E in the plane of incidence (TM, H along the slits).
    P,
}

/// A lamellar slit lattice (lengths in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lamellar {
    /// Period Λ.
    pub pitch: f64,
    /// Slit width a (air), 0 < a < Λ.
    pub hole: f64,
    /// Plate height H.
    pub height: f64,
    /// Vacuum wavelength λ.
    pub wavelength: f64,
    /// Wall index.
    pub wall: WallIndex,
}

/// What one solve gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diffraction {
    /// Power transmitted into all propagating orders, per incident power on one period.
    pub transmission: f64,
    /// Power in the 0th transmitted order.
    pub transmission_0th: f64,
    /// Power reflected into all propagating orders.
    pub reflection: f64,
}

impl Lamellar {
    /// Checks the geometry; errors name `pitch`, `hole`, `height`, `wavelength`.
    pub fn new(
        pitch: f64,
        hole: f64,
        height: f64,
        wavelength: f64,
        wall: WallIndex,
    ) -> Result<Self, WaveError> {
        let pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(WaveError::input(field, format!("{v} mm"), "must be > 0"))
            }
        };
        pos("pitch", pitch)?;
        pos("hole", hole)?;
        pos("height", height)?;
        pos("wavelength", wavelength)?;
        if hole >= pitch {
            return Err(WaveError::input(
                "hole",
                format!("{} µm", hole * 1e3),
                format!(
                    "must be < the pitch {} µm (walls need a width)",
                    pitch * 1e3
                ),
            ));
        }
        Ok(Lamellar {
            pitch,
            hole,
            height,
            wavelength,
            wall,
        })
    }

    /// Open fraction a/Λ.
    pub fn open_fraction(&self) -> f64 {
        self.hole / self.pitch
    }

    /// Default half-order count M: 2·Λ/λ + 10 (all propagating orders twice over, plus
    /// evanescent ones for the walls' edges).
    pub fn default_half_orders(&self) -> usize {
        (2.0 * self.pitch / self.wavelength).ceil() as usize + 10
    }
}

/// Fourier coefficient k of f(x) = f_wall + (f_air − f_wall)·[|x| < a/2] over one period.
fn coefficient(k: i64, f_wall: c64, f_air: c64, fill: f64) -> c64 {
    let step = if k == 0 {
        fill
    } else {
        let x = std::f64::consts::PI * k as f64;
        (x * fill).sin() / x
    };
    let base = if k == 0 { f_wall } else { c64::new(0.0, 0.0) };
    base + (f_air - f_wall) * step
}

pub(super) fn toeplitz(n: usize, f_wall: c64, f_air: c64, fill: f64) -> Mat<c64> {
    let coef: Vec<c64> = (0..2 * n)
        .map(|i| coefficient(i as i64 - n as i64, f_wall, f_air, fill))
        .collect();
    Mat::from_fn(n, n, |i, j| coef[i + n - j])
}

pub(super) fn not_finite(what: &str) -> WaveError {
    WaveError::NotFinite { what: what.into() }
}

pub(super) fn inverse(m: MatRef<'_, c64>) -> Mat<c64> {
    let n = m.nrows();
    soller_kernels::lu_solve(m, Mat::<c64>::identity(n, n).as_ref())
}

/// kz = sqrt(1 − kx²) in air, Im ≥ 0.
fn kz_air(kx: f64) -> c64 {
    let v = 1.0 - kx * kx;
    if v >= 0.0 {
        c64::new(v.sqrt(), 0.0)
    } else {
        c64::new(0.0, (-v).sqrt())
    }
}

/// The root q of q² with Im q ≥ 0 (and Re q ≥ 0 when Im q = 0).
pub(super) fn root(q2: c64) -> c64 {
    let q = q2.sqrt();
    if q.im < 0.0 || (q.im == 0.0 && q.re < 0.0) {
        -q
    } else {
        q
    }
}

/// Solves the lattice for one angle θ (radians, |θ| < 90°), one polarisation and N = 2M + 1
/// orders.
pub fn solve(
    g: &Lamellar,
    pol: Polarisation,
    theta: f64,
    half_orders: usize,
) -> Result<Diffraction, WaveError> {
    super::check_angle(theta)?;
    let n = 2 * half_orders + 1;
    if n > MAX_ORDERS_1D {
        return Err(WaveError::input(
            "orders",
            n.to_string(),
            format!("at most {MAX_ORDERS_1D} orders (a dense N×N eigenproblem)"),
        ));
    }
    let m0 = half_orders;
    let fill = g.open_fraction();
    let eps_w = {
        let w = c64::new(g.wall.n, g.wall.kappa);
        w * w
    };
    let one = c64::new(1.0, 0.0);
    let kx: Vec<f64> = (0..n)
        .map(|i| theta.sin() + (i as f64 - m0 as f64) * g.wavelength / g.pitch)
        .collect();
    let kz: Vec<c64> = kx.iter().map(|&k| kz_air(k)).collect();
    let eps = toeplitz(n, eps_w, one, fill);
    // The eigen-matrix and, for TM, ⟦1/ε⟧ (the factor in V).
    let (a, inv_eps) = match pol {
        Polarisation::S => {
            let a = Mat::from_fn(n, n, |i, j| {
                eps[(i, j)]
                    - if i == j {
                        c64::new(kx[i] * kx[i], 0.0)
                    } else {
                        c64::new(0.0, 0.0)
                    }
            });
            (a, None)
        }
        Polarisation::P => {
            let e_inv = inverse(eps.as_ref());
            let inv_toe = toeplitz(n, one / eps_w, one, fill);
            let inner = Mat::from_fn(n, n, |i, j| {
                let d = if i == j { one } else { c64::new(0.0, 0.0) };
                d - e_inv[(i, j)] * (kx[i] * kx[j])
            });
            let a = soller_kernels::lu_solve(inv_toe.as_ref(), inner.as_ref());
            (a, Some(inv_toe))
        }
    };
    let evd = soller_kernels::eigen(a.as_ref()).map_err(|_| not_finite("eigendecomposition"))?;
    let w = evd.vectors;
    let q: Vec<c64> = evd.values.iter().map(|&l| root(l)).collect();
    // V = W·Q (TE) or ⟦1/ε⟧·W·Q (TM).
    let wq = Mat::from_fn(n, n, |i, j| w[(i, j)] * q[j]);
    let v = match &inv_eps {
        Some(t) => t * &wq,
        None => wq,
    };
    let d = 2.0 * std::f64::consts::PI * g.height / g.wavelength;
    let x: Vec<c64> = q
        .iter()
        .map(|&qj| (c64::new(0.0, 1.0) * qj * d).exp())
        .collect();
    let p = Mat::from_fn(n, n, |i, j| v[(i, j)] + kz[i] * w[(i, j)]);
    let mm = Mat::from_fn(n, n, |i, j| v[(i, j)] - kz[i] * w[(i, j)]);
    // B = P⁻¹·M·X; c⁻ = B·c⁺; (P − M·X·B)·c⁺ = 2·Kz·δ₀.
    let mx = Mat::from_fn(n, n, |i, j| mm[(i, j)] * x[j]);
    let b = soller_kernels::lu_solve(p.as_ref(), mx.as_ref());
    let sys = &p - &mx * &b;
    let mut rhs = Mat::<c64>::zeros(n, 1);
    rhs[(m0, 0)] = kz[m0] * 2.0;
    let cp = soller_kernels::lu_solve(sys.as_ref(), rhs.as_ref());
    let cm = &b * &cp;
    let xcp = Mat::from_fn(n, 1, |i, _| x[i] * cp[(i, 0)]);
    let xcm = Mat::from_fn(n, 1, |i, _| x[i] * cm[(i, 0)]);
    let r = &w * (&cp + &xcm);
    let t = &w * (&xcp + &cm);
    let cos = theta.cos();
    let (mut tt, mut rr, mut t0) = (0.0, 0.0, 0.0);
    for i in 0..n {
        if kz[i].im == 0.0 {
            let rm = if i == m0 { r[(i, 0)] - one } else { r[(i, 0)] };
            let et = t[(i, 0)].norm_sqr() * kz[i].re / cos;
            tt += et;
            rr += rm.norm_sqr() * kz[i].re / cos;
            if i == m0 {
                t0 = et;
            }
        }
    }
    if !(tt.is_finite() && rr.is_finite() && t0.is_finite()) {
        return Err(not_finite("transmission"));
    }
    Ok(Diffraction {
        transmission: tt,
        transmission_0th: t0,
        reflection: rr,
    })
}

/// Convergence rule: a value is converged when refining the orders from N to about 1.5 N
/// changes it by at most `CONVERGENCE_REL`·T + `CONVERGENCE_ABS`.
pub const CONVERGENCE_REL: f64 = 0.01;
/// Absolute floor of the convergence rule (for T near 0).
pub const CONVERGENCE_ABS: f64 = 1e-5;

/// One angle of a [`Curve`]: the refined (≈ 1.5 N orders) values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// θ, radians.
    pub theta: f64,
    /// Unpolarised transmission, the mean of s and p.
    pub transmission: f64,
    /// s (TE) transmission.
    pub transmission_s: f64,
    /// p (TM) transmission.
    pub transmission_p: f64,
    /// Unpolarised 0th-order transmission.
    pub transmission_0th: f64,
    /// Largest change of T, T_s, T_p or T_0th between N and the refined order count.
    pub delta: f64,
    /// Whether every one of those changes passes the convergence rule.
    pub converged: bool,
}

/// T(θ) of a lattice with its convergence estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The coarse order count N.
    pub orders_coarse: usize,
    /// The refined order count (≈ 1.5 N) the values come from.
    pub orders: usize,
    /// One point per angle, in the order given.
    pub points: Vec<CurvePoint>,
}

/// T(θ) for s and p at N orders (`orders`, odd ≥ 3; default from
/// [`Lamellar::default_half_orders`]) and at about 1.5 N, in parallel over angles and
/// polarisations (deterministic: each solve is independent and collected in order).
pub fn curve(g: &Lamellar, angles_rad: &[f64], orders: Option<usize>) -> Result<Curve, WaveError> {
    let m = half_orders(orders, g.default_half_orders())?;
    let m_hi = (3 * m).div_ceil(2);
    let points = refined_points(angles_rad, m, m_hi, |t, k| {
        Ok((
            solve(g, Polarisation::S, t, k)?,
            solve(g, Polarisation::P, t, k)?,
        ))
    })?;
    Ok(Curve {
        orders_coarse: 2 * m + 1,
        orders: 2 * m_hi + 1,
        points,
    })
}

/// The half-order count M of an `orders` option (N = 2M + 1, odd ≥ 3), or `default`.
pub(super) fn half_orders(orders: Option<usize>, default: usize) -> Result<usize, WaveError> {
    match orders {
        Some(n) if n < 3 || n % 2 == 0 => Err(WaveError::input(
            "orders",
            n.to_string(),
            "must be odd and ≥ 3",
        )),
        Some(n) => Ok((n - 1) / 2),
        None => Ok(default),
    }
}

/// The points of a [`Curve`]: `solve(θ, M)` gives (s, p) at half-order count M; every angle is
/// solved at `m` and `m_hi`, in parallel (collected in order, so deterministic), and the
/// refined values are reported with the change between the two as the convergence estimate.
pub(super) fn refined_points<F>(
    angles_rad: &[f64],
    m: usize,
    m_hi: usize,
    solve: F,
) -> Result<Vec<CurvePoint>, WaveError>
where
    F: Fn(f64, usize) -> Result<(Diffraction, Diffraction), WaveError> + Sync,
{
    use rayon::prelude::*;
    let jobs: Vec<(f64, usize)> = angles_rad
        .iter()
        .flat_map(|&t| [(t, m), (t, m_hi)])
        .collect();
    let out: Vec<(Diffraction, Diffraction)> = jobs
        .par_iter()
        .map(|&(t, k)| solve(t, k))
        .collect::<Result<_, _>>()?;
    let ok = |lo: f64, hi: f64| (hi - lo).abs() <= CONVERGENCE_REL * hi.abs() + CONVERGENCE_ABS;
    Ok(angles_rad
        .iter()
        .zip(out.chunks_exact(2))
        .map(|(&theta, c)| {
            let ((s0, p0), (s1, p1)) = (c[0], c[1]);
            let pairs = [
                (
                    (s0.transmission + p0.transmission) / 2.0,
                    (s1.transmission + p1.transmission) / 2.0,
                ),
                (s0.transmission, s1.transmission),
                (p0.transmission, p1.transmission),
                (
                    (s0.transmission_0th + p0.transmission_0th) / 2.0,
                    (s1.transmission_0th + p1.transmission_0th) / 2.0,
                ),
            ];
            CurvePoint {
                theta,
                transmission: pairs[0].1,
                transmission_s: s1.transmission,
                transmission_p: p1.transmission,
                transmission_0th: pairs[3].1,
                delta: pairs.iter().map(|(a, b)| (a - b).abs()).fold(0.0, f64::max),
                converged: pairs.iter().all(|&(a, b)| ok(a, b)),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: f64, kappa: f64, height: f64) -> Lamellar {
        Lamellar::new(2e-3, 1e-3, height, 550e-6, WallIndex { n, kappa }).unwrap()
    }

    #[test]
    fn uniform_air_transmits_everything() {
        let g = lattice(1.0, 0.0, 7.5e-3);
        for pol in [Polarisation::S, Polarisation::P] {
            let d = solve(&g, pol, 0.2, 8).unwrap();
            assert!((d.transmission - 1.0).abs() < 1e-10, "{d:?}");
            assert!((d.transmission_0th - 1.0).abs() < 1e-10, "{d:?}");
            assert!(d.reflection < 1e-20);
        }
    }

    #[test]
    fn bad_geometry_is_named() {
        let e = Lamellar::new(1e-3, 1e-3, 1e-3, 5e-4, WallIndex::BLACK_RESIN).unwrap_err();
        assert_eq!(e.field(), Some("hole"));
        let g = lattice(1.5, 0.0, 1e-3);
        assert_eq!(
            solve(&g, Polarisation::S, 0.0, 900).unwrap_err().field(),
            Some("orders")
        );
    }
}
