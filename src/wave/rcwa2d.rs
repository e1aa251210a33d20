//! 2-D rigorous coupled-wave analysis (Fourier modal method) of a square lattice of square
//! holes: the collimator plate itself, vector fields, crosstalk between holes included.
//!
//! # Geometry and conventions
//!
//! A plate of height H, periodic along x and y with period Λ (the pitch); in every cell an air
//! hole of side a centred on the origin, sides along x and y; the rest wall of complex index
//! n + iκ (ε = (n + iκ)²). Air above and below. Time convention exp(−iωt), fields
//! ∝ exp(i(kx·x + ky·y + kz·z)), so κ > 0 absorbs. The plane of incidence is x–z (tilted towards
//! the lattice vector x̂): k_inc = k₀·(sin θ, 0, cos θ).
//!
//! * s: E = (0, 1, 0); p: E = (cos θ, 0, −sin θ); both |E| = 1. Unpolarised = mean of s and p.
//! * Orders (m, n), |m|, |n| ≤ M (rectangular truncation, N = (2M + 1)² orders):
//!   kx = sin θ + m·λ/Λ, ky = n·λ/Λ (units of k₀).
//! * Order efficiency: |E_m|²·Re(kz_m)/cos θ with E_z from k·E = 0; `transmission` sums the
//!   propagating orders: power per unit cell over the incident power on the cell, so it
//!   includes the open fraction (a/Λ)².
//!
//! # Method
//!
//! With H̃ = Z₀H and z in units of 1/k₀, Maxwell's curl equations for the tangential fields are
//! ∂z E_t = i·P·H_t and ∂z H_t = i·Q·E_t with (Kx, Ky diagonal, ⟦·⟧ Toeplitz matrices)
//!
//! * P = [[Kx·e·Ky, I − Kx·e·Kx], [Ky·e·Ky − I, −Ky·e·Kx]], e = ⟦ε⟧⁻¹ (E_z is tangential to
//!   every wall, so D_z = ⟦ε⟧·E_z by Laurent's rule);
//! * Q = [[−Kx·Ky, Kx² − E_yy], [E_xx − Ky², Ky·Kx]], with Li's (1997) rules for the in-plane
//!   D = ε·E: E_xx = ⌈⌊ε⌋⌉ (inverse rule along x, across which E_x jumps, then Laurent along
//!   y) and E_yy = ⌊⌈ε⌉⌋ (Laurent along x, inverse rule along y). For a rectangular inclusion
//!   both are exact factorisations (L. Li, JOSA A 14, 2758, 1997): the profile along x at
//!   fixed y is either all wall or the slit, so ⌈⌊ε⌋⌉ = ε_w·I + (⟦1/ε⟧ₓ⁻¹ − ε_w·I) ⊗ ⟦rect⟧_y.
//!
//! The modes exp(±i·q·z) have q² the eigenvalues of P·Q (faer's complex general
//! eigendecomposition, Im q ≥ 0), fields W (E_t) and V = Q·W·q⁻¹ (H_t). One eigenproblem per
//! angle serves both polarisations (they differ only in the right-hand side).
//!
//! **Stability (scattering-matrix form).** The plate is one layer between two air half-spaces.
//! The modes are referenced to the interface they grow towards, so only X = exp(iq·k₀H)
//! (|X| ≤ 1) appears — the layer's S-matrix; with A = V + V₀·W and B = V − V₀·W (V₀ the air's
//! H_t/E_t per order): c⁻ = A⁻¹·B·X·c⁺ and (A − B·X·A⁻¹·B·X)·c⁺ = 2·V₀·E_inc. This is the
//! Redheffer product of the two interfaces and the layer written out for one layer; no
//! exp(+|q|H) appears at any height (tested at H = 1 mm).
//!
//! Limits: square holes with vertical walls and flat tops; one wall material; the tilt is
//! towards a lattice vector (φ = 0). A Wood anomaly (an order exactly at grazing, kz = 0) is
//! moved off by a 1e-9 imaginary kz.

use faer::c64;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

use super::rcwa1d::{
    Curve, Diffraction, half_orders, inverse, not_finite, refined_points, root, toeplitz,
};
use super::{WallIndex, WaveError};

/// Most orders per axis (2M + 1) one solve accepts: a dense 2(2M + 1)² complex eigenproblem.
pub const MAX_ORDERS_AXIS_2D: usize = 31;

/// A square lattice of square holes (lengths in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquareLattice {
    /// Period Λ along x and y.
    pub pitch: f64,
    /// Hole side a (air), 0 < a < Λ.
    pub hole: f64,
    /// Plate height H.
    pub height: f64,
    /// Vacuum wavelength λ.
    pub wavelength: f64,
    /// Wall index.
    pub wall: WallIndex,
}

/// Both polarisations of one 2-D solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diffraction2d {
    /// s-polarised incidence.
    pub s: Diffraction,
    /// p-polarised incidence.
    pub p: Diffraction,
}

impl SquareLattice {
    /// Checks the geometry; errors name `pitch`, `hole`, `height`, `wavelength`.
    pub fn new(
        pitch: f64,
        hole: f64,
        height: f64,
        wavelength: f64,
        wall: WallIndex,
    ) -> Result<Self, WaveError> {
        let l = super::Lamellar::new(pitch, hole, height, wavelength, wall)?;
        Ok(SquareLattice {
            pitch: l.pitch,
            hole: l.hole,
            height: l.height,
            wavelength: l.wavelength,
            wall: l.wall,
        })
    }

    /// Open fraction (a/Λ)².
    pub fn open_fraction(&self) -> f64 {
        (self.hole / self.pitch).powi(2)
    }

    /// Default half-order count per axis M: ⌈Λ/λ⌉ + 3 (every propagating order at normal
    /// incidence plus three evanescent ones each side for the walls' edges).
    pub fn default_half_orders(&self) -> usize {
        (self.pitch / self.wavelength).ceil() as usize + 3
    }
}

/// kz = sqrt(1 − kx² − ky²) in air, Im ≥ 0; kept off zero (Wood anomaly) by 1e-9·i.
fn kz_air(kx: f64, ky: f64) -> c64 {
    let v = 1.0 - kx * kx - ky * ky;
    let kz = if v >= 0.0 {
        c64::new(v.sqrt(), 0.0)
    } else {
        c64::new(0.0, (-v).sqrt())
    };
    if kz.norm() < 1e-9 {
        c64::new(0.0, 1e-9)
    } else {
        kz
    }
}

/// ε_w·I + f(x-block) ⊗ g(y-block) over the order index i = ix·n1 + iy.
fn kron_plus(eps_w: c64, fx: MatRef<'_, c64>, gy: MatRef<'_, c64>) -> Mat<c64> {
    let n1 = fx.nrows();
    let n = n1 * n1;
    Mat::from_fn(n, n, |i, j| {
        let d = if i == j { eps_w } else { c64::new(0.0, 0.0) };
        d + fx[(i / n1, j / n1)] * gy[(i % n1, j % n1)]
    })
}

/// How the in-plane D = ε·E is factorised in Fourier space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factorisation {
    /// Li's (1997) rules, E_xx = ⌈⌊ε⌋⌉ and E_yy = ⌊⌈ε⌉⌋: exact for rectangular holes, the
    /// default.
    Li,
    /// The plain Laurent rule E_xx = E_yy = ⟦ε⟧ (as grcwa and inkstone): converges slowly at
    /// index contrast; kept to compare with those codes at equal truncation.
    Laurent,
}

/// Solves the lattice at angle θ (radians, |θ| < 90°) with (2M + 1)² orders, for s and p,
/// with Li's factorisation.
pub fn solve(
    g: &SquareLattice,
    theta: f64,
    half_orders: usize,
) -> Result<Diffraction2d, WaveError> {
    solve_with(g, theta, half_orders, Factorisation::Li)
}

/// [`solve`] with a chosen [`Factorisation`].
pub fn solve_with(
    g: &SquareLattice,
    theta: f64,
    half_orders: usize,
    rule: Factorisation,
) -> Result<Diffraction2d, WaveError> {
    super::check_angle(theta)?;
    let n1 = 2 * half_orders + 1;
    if n1 > MAX_ORDERS_AXIS_2D {
        return Err(WaveError::input(
            "orders",
            n1.to_string(),
            format!(
                "at most {MAX_ORDERS_AXIS_2D} orders per axis (a dense 2N×2N eigenproblem, \
                 N = orders²)"
            ),
        ));
    }
    let n = n1 * n1;
    let zero = c64::new(0.0, 0.0);
    let one = c64::new(1.0, 0.0);
    let fill = g.hole / g.pitch;
    let eps_w = {
        let w = c64::new(g.wall.n, g.wall.kappa);
        w * w
    };
    let step = g.wavelength / g.pitch;
    let m0 = half_orders as f64;
    let kx: Vec<f64> = (0..n)
        .map(|i| theta.sin() + ((i / n1) as f64 - m0) * step)
        .collect();
    let ky: Vec<f64> = (0..n).map(|i| ((i % n1) as f64 - m0) * step).collect();
    let kz: Vec<c64> = (0..n).map(|i| kz_air(kx[i], ky[i])).collect();
    // ⟦rect⟧ (1 in the hole) and ⟦1/ε⟧⁻¹ − ε_w·I of the slit profile, along one axis.
    let rect = toeplitz(n1, zero, one, fill);
    let slit = {
        let inv = inverse(toeplitz(n1, one / eps_w, one, fill).as_ref());
        Mat::from_fn(n1, n1, |i, j| {
            inv[(i, j)] - if i == j { eps_w } else { zero }
        })
    };
    let rect_w = Mat::from_fn(n1, n1, |i, j| rect[(i, j)] * (one - eps_w));
    let laurent = kron_plus(eps_w, rect_w.as_ref(), rect.as_ref());
    let e = inverse(laurent.as_ref());
    let (exx, eyy) = match rule {
        Factorisation::Li => (
            kron_plus(eps_w, slit.as_ref(), rect.as_ref()),
            kron_plus(eps_w, rect.as_ref(), slit.as_ref()),
        ),
        Factorisation::Laurent => (laurent.clone(), laurent),
    };
    let delta = |i: usize, j: usize| if i == j { one } else { zero };
    let p = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let (bi, bj, i, j) = (i / n, j / n, i % n, j % n);
        match (bi, bj) {
            (0, 0) => e[(i, j)] * (kx[i] * ky[j]),
            (0, _) => delta(i, j) - e[(i, j)] * (kx[i] * kx[j]),
            (1, 0) => e[(i, j)] * (ky[i] * ky[j]) - delta(i, j),
            _ => -e[(i, j)] * (ky[i] * kx[j]),
        }
    });
    let q = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let (bi, bj, i, j) = (i / n, j / n, i % n, j % n);
        match (bi, bj) {
            (0, 0) => delta(i, j) * (-kx[i] * ky[i]),
            (0, _) => delta(i, j) * (kx[i] * kx[i]) - eyy[(i, j)],
            (1, 0) => exx[(i, j)] - delta(i, j) * (ky[i] * ky[i]),
            _ => delta(i, j) * (kx[i] * ky[i]),
        }
    });
    let pq = &p * &q;
    let evd = pq.eigen().map_err(|_| not_finite("eigendecomposition"))?;
    let w = evd.U().to_owned();
    let qz: Vec<c64> = evd.S().column_vector().iter().map(|&l| root(l)).collect();
    let m2 = 2 * n;
    let qw = &q * &w;
    let v = Mat::from_fn(m2, m2, |i, j| qw[(i, j)] / qz[j]);
    // V₀ per order: H_t = V₀·E_t for a downward plane wave in air.
    let v0 = |i: usize| -> [c64; 4] {
        let k = kz[i];
        [
            c64::new(-kx[i] * ky[i], 0.0) / k,
            c64::new(kx[i] * kx[i] - 1.0, 0.0) / k,
            c64::new(1.0 - ky[i] * ky[i], 0.0) / k,
            c64::new(kx[i] * ky[i], 0.0) / k,
        ]
    };
    let v0s: Vec<[c64; 4]> = (0..n).map(v0).collect();
    let v0w = Mat::from_fn(m2, m2, |i, j| {
        let (b, r) = (i / n, i % n);
        let c = v0s[r];
        if b == 0 {
            c[0] * w[(r, j)] + c[1] * w[(n + r, j)]
        } else {
            c[2] * w[(r, j)] + c[3] * w[(n + r, j)]
        }
    });
    let d = 2.0 * std::f64::consts::PI * g.height / g.wavelength;
    let x: Vec<c64> = qz
        .iter()
        .map(|&qj| (c64::new(0.0, 1.0) * qj * d).exp())
        .collect();
    let a = &v + &v0w;
    let bx = Mat::from_fn(m2, m2, |i, j| (v[(i, j)] - v0w[(i, j)]) * x[j]);
    let a_lu = a.partial_piv_lu();
    let bm = a_lu.solve(&bx);
    let sys = &a - &bx * &bm;
    // Incident tangential E at order 0: column 0 s, column 1 p.
    let i0 = half_orders * n1 + half_orders;
    let mut inc = Mat::<c64>::zeros(m2, 2);
    inc[(n + i0, 0)] = one;
    inc[(i0, 1)] = c64::new(theta.cos(), 0.0);
    let c = v0s[i0];
    let rhs = Mat::from_fn(m2, 2, |i, k| {
        let (ex, ey) = (inc[(i0, k)], inc[(n + i0, k)]);
        if i == i0 {
            (c[0] * ex + c[1] * ey) * 2.0
        } else if i == n + i0 {
            (c[2] * ex + c[3] * ey) * 2.0
        } else {
            zero
        }
    });
    let cp = sys.partial_piv_lu().solve(&rhs);
    let cm = &bm * &cp;
    let xcp = Mat::from_fn(m2, 2, |i, k| x[i] * cp[(i, k)]);
    let xcm = Mat::from_fn(m2, 2, |i, k| x[i] * cm[(i, k)]);
    let r = &w * (&cp + &xcm) - &inc;
    let t = &w * (&xcp + &cm);
    let cos = theta.cos();
    let power = |f: MatRef<'_, c64>, k: usize, i: usize| -> f64 {
        let (ex, ey) = (f[(i, k)], f[(n + i, k)]);
        let ez = (ex * kx[i] + ey * ky[i]) / kz[i];
        (ex.norm_sqr() + ey.norm_sqr() + ez.norm_sqr()) * kz[i].re / cos
    };
    let pol = |k: usize| -> Result<Diffraction, WaveError> {
        let (mut tt, mut rr, mut t0) = (0.0, 0.0, 0.0);
        for i in (0..n).filter(|&i| kz[i].im == 0.0) {
            let et = power(t.as_ref(), k, i);
            tt += et;
            rr += power(r.as_ref(), k, i);
            if i == i0 {
                t0 = et;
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
    };
    Ok(Diffraction2d {
        s: pol(0)?,
        p: pol(1)?,
    })
}

/// The refined per-axis order count for the convergence estimate: the smallest odd count
/// with at least 1.5× the orders (2M + 1)², i.e. ≈ √1.5 per axis.
pub fn refined_half_orders(m: usize) -> usize {
    let n1 = 2 * m + 1;
    let mut hi = m + 1;
    while (2 * hi + 1).pow(2) * 2 < 3 * n1 * n1 {
        hi += 1;
    }
    hi
}

/// T(θ) for s and p at N = (2M + 1)² orders (`orders` per axis, odd ≥ 3; default from
/// [`SquareLattice::default_half_orders`]) and at ≥ 1.5 N ([`refined_half_orders`]), in
/// parallel over angles. The [`Curve`]'s counts are the total orders (per axis squared).
pub fn curve(
    g: &SquareLattice,
    angles_rad: &[f64],
    orders: Option<usize>,
) -> Result<Curve, WaveError> {
    let m = half_orders(orders, g.default_half_orders())?;
    let m_hi = refined_half_orders(m);
    let points = refined_points(angles_rad, m, m_hi, |t, k| {
        let d = solve(g, t, k)?;
        Ok((d.s, d.p))
    })?;
    Ok(Curve {
        orders_coarse: (2 * m + 1).pow(2),
        orders: (2 * m_hi + 1).pow(2),
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: f64, kappa: f64, height: f64) -> SquareLattice {
        SquareLattice::new(2e-3, 1e-3, height, 550e-6, WallIndex { n, kappa }).unwrap()
    }

    #[test]
    fn uniform_air_transmits_everything() {
        let g = lattice(1.0, 0.0, 7.5e-3);
        let d = solve(&g, 0.2, 3).unwrap();
        for x in [d.s, d.p] {
            assert!((x.transmission - 1.0).abs() < 1e-9, "{d:?}");
            assert!((x.transmission_0th - 1.0).abs() < 1e-9, "{d:?}");
            assert!(x.reflection < 1e-18);
        }
    }

    #[test]
    fn refinement_is_at_least_one_and_a_half() {
        for m in 1usize..12 {
            let (n, hi) = ((2 * m + 1).pow(2), (2 * refined_half_orders(m) + 1).pow(2));
            assert!(2 * hi >= 3 * n && hi < 3 * n, "{m}: {n} → {hi}");
        }
    }

    #[test]
    fn too_many_orders_are_named() {
        let g = lattice(1.5, 0.0, 1e-3);
        assert_eq!(solve(&g, 0.0, 16).unwrap_err().field(), Some("orders"));
    }
}
