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

/// How a solve uses the lattice's mirror symmetry y → −y.
///
/// With the plane of incidence x–z (φ = 0) the structure and the incidence are symmetric
/// under y → −y, so every field is a sum of an even class (E_x even, E_y odd in y: the p
/// incidence) and an odd class (E_x odd, E_y even: s), which never mix. Each class is an
/// N-dimensional problem instead of 2N: two eigenproblems of N instead of one of 2N, ≈ 4×
/// less work. At θ = 0 the 90° rotation of the square cell also maps s onto p, so one class
/// serves both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symmetry {
    /// The mirror classes solved apart (the default).
    MirrorY,
    /// The full 2N problem, both polarisations at once: the reference the reduction is
    /// tested against.
    None,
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
    solve_sym(g, theta, half_orders, rule, Symmetry::MirrorY)
}

/// One column of the symmetry basis U (2N × N_r, orthonormal, real): up to two entries
/// (index into [E_x; E_y], coefficient).
type Column = [(usize, f64); 2];

/// The basis of one mirror class: for E_x each representative order combined with its mirror
/// image with sign `sx`, for E_y with sign −`sx`; an order on ky = 0 enters only where its
/// sign is +1.
fn mirror_basis(orders: &Orders, sx: f64) -> Vec<Column> {
    let n = orders.kx.len();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let mut cols = Vec::with_capacity(n);
    for (offset, sign) in [(0, sx), (n, -sx)] {
        for i in (0..n).filter(|&i| orders.upper[i]) {
            let mirror = orders.mirror[i];
            if mirror == i {
                if sign > 0.0 {
                    cols.push([(offset + i, 1.0), (offset + i, 0.0)]);
                }
            } else {
                cols.push([(offset + i, h), (offset + mirror, sign * h)]);
            }
        }
    }
    cols
}

/// The identity basis of the full problem.
fn full_basis(n: usize) -> Vec<Column> {
    (0..2 * n).map(|i| [(i, 1.0), (i, 0.0)]).collect()
}

/// U_rᵀ·A·U_c for an operator given entry-wise that maps the class spanned by `cols` into the
/// class spanned by `rows` (so this restriction is exact).
fn reduce(rows: &[Column], cols: &[Column], a: impl Fn(usize, usize) -> c64) -> Mat<c64> {
    Mat::from_fn(rows.len(), cols.len(), |k, l| {
        let mut sum = c64::new(0.0, 0.0);
        for &(i, ci) in &rows[k] {
            if ci == 0.0 {
                continue;
            }
            for &(j, cj) in &cols[l] {
                if cj != 0.0 {
                    sum += a(i, j) * (ci * cj);
                }
            }
        }
        sum
    })
}

/// U·x: a reduced field back on the full [E_x; E_y] of 2N entries.
fn expand(basis: &[Column], x: MatRef<'_, c64>, full: usize) -> Mat<c64> {
    let mut out = Mat::<c64>::zeros(full, x.ncols());
    for (k, col) in basis.iter().enumerate() {
        for &(i, c) in col {
            if c != 0.0 {
                for j in 0..x.ncols() {
                    out[(i, j)] += x[(k, j)] * c;
                }
            }
        }
    }
    out
}

/// [`solve_with`] with a chosen [`Symmetry`].
pub fn solve_sym(
    g: &SquareLattice,
    theta: f64,
    half_orders: usize,
    rule: Factorisation,
    symmetry: Symmetry,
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
    let orders = Orders {
        kx: (0..n)
            .map(|i| theta.sin() + ((i / n1) as f64 - m0) * step)
            .collect(),
        ky: (0..n).map(|i| ((i % n1) as f64 - m0) * step).collect(),
        // (m, n) ↔ (m, −n); the representatives have n ≥ 0.
        mirror: (0..n).map(|i| (i / n1) * n1 + (n1 - 1 - i % n1)).collect(),
        upper: (0..n).map(|i| i % n1 >= half_orders).collect(),
        zeroth: half_orders * n1 + half_orders,
    };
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
    let ops = Operators {
        e,
        exx,
        eyy,
        cross: None,
    };
    // The 90° rotation of the square cell maps s onto p at normal incidence.
    solve_plate(
        &orders,
        &ops,
        theta,
        (g.height, g.wavelength),
        symmetry,
        true,
    )
}

/// The orders of one 2-D solve, in units of k₀, with their mirror map y → −y.
pub(super) struct Orders {
    /// kx per order (sin θ included).
    pub(super) kx: Vec<f64>,
    /// ky per order.
    pub(super) ky: Vec<f64>,
    /// The index of each order's mirror image (ky → −ky); itself where ky = 0.
    pub(super) mirror: Vec<usize>,
    /// Whether the order represents its mirror pair in the symmetry basis (ky > 0, or
    /// ky = 0); the basis follows the index order of these.
    pub(super) upper: Vec<bool>,
    /// The index of the 0th order.
    pub(super) zeroth: usize,
}

/// The plate's permittivity in the order basis: ⟦ε⟧⁻¹ for E_z and the in-plane tensor
/// D = [[E_xx, E_xy], [E_yx, E_yy]]·E (`cross` = (E_xy, E_yx), `None` where zero).
pub(super) struct Operators {
    /// ⟦ε⟧⁻¹ (E_z = ⟦ε⟧⁻¹·D_z).
    pub(super) e: Mat<c64>,
    /// E_xx.
    pub(super) exx: Mat<c64>,
    /// E_yy.
    pub(super) eyy: Mat<c64>,
    /// (E_xy, E_yx), absent for a diagonal factorisation.
    pub(super) cross: Option<(Mat<c64>, Mat<c64>)>,
}

/// s and p through one plate of `(height, wavelength)` between air half-spaces,
/// for any lattice whose orders and operators are given (the module doc's P, Q and S-matrix;
/// Q's diagonal blocks take −E_yx and +E_xy when the tensor has cross terms). With
/// [`Symmetry::MirrorY`] the even class gives p and the odd class s; `normal_s_is_p` takes s
/// from p at θ = 0, valid when the truncated lattice has a rotation symmetry of order ≥ 3
/// (then the power of a normally incident wave is independent of its polarisation).
pub(super) fn solve_plate(
    orders: &Orders,
    ops: &Operators,
    theta: f64,
    (height, wavelength): (f64, f64),
    symmetry: Symmetry,
    normal_s_is_p: bool,
) -> Result<Diffraction2d, WaveError> {
    let (kx, ky) = (&orders.kx, &orders.ky);
    let n = kx.len();
    let zero = c64::new(0.0, 0.0);
    let one = c64::new(1.0, 0.0);
    let kz: Vec<c64> = (0..n).map(|i| kz_air(kx[i], ky[i])).collect();
    let (e, exx, eyy) = (&ops.e, &ops.exx, &ops.eyy);
    let delta = |i: usize, j: usize| if i == j { one } else { zero };
    let p = |i: usize, j: usize| {
        let (bi, bj, i, j) = (i / n, j / n, i % n, j % n);
        match (bi, bj) {
            (0, 0) => e[(i, j)] * (kx[i] * ky[j]),
            (0, _) => delta(i, j) - e[(i, j)] * (kx[i] * kx[j]),
            (1, 0) => e[(i, j)] * (ky[i] * ky[j]) - delta(i, j),
            _ => -e[(i, j)] * (ky[i] * kx[j]),
        }
    };
    let q = |i: usize, j: usize| {
        let (bi, bj, i, j) = (i / n, j / n, i % n, j % n);
        match (bi, bj, &ops.cross) {
            (0, 0, None) => delta(i, j) * (-kx[i] * ky[i]),
            (0, 0, Some((_, eyx))) => delta(i, j) * (-kx[i] * ky[i]) - eyx[(i, j)],
            (0, _, _) => delta(i, j) * (kx[i] * kx[i]) - eyy[(i, j)],
            (1, 0, _) => exx[(i, j)] - delta(i, j) * (ky[i] * ky[i]),
            (_, _, None) => delta(i, j) * (kx[i] * ky[i]),
            (_, _, Some((exy, _))) => delta(i, j) * (kx[i] * ky[i]) + exy[(i, j)],
        }
    };
    // V₀ per order: H_t = V₀·E_t for a downward plane wave in air.
    let v0s: Vec<[c64; 4]> = (0..n)
        .map(|i| {
            let k = kz[i];
            [
                c64::new(-kx[i] * ky[i], 0.0) / k,
                c64::new(kx[i] * kx[i] - 1.0, 0.0) / k,
                c64::new(1.0 - ky[i] * ky[i], 0.0) / k,
                c64::new(kx[i] * ky[i], 0.0) / k,
            ]
        })
        .collect();
    let v0 = |i: usize, j: usize| {
        let (bi, bj, i, j) = (i / n, j / n, i % n, j % n);
        if i == j { v0s[i][2 * bi + bj] } else { zero }
    };
    // Incident tangential E at order 0: column 0 s (E_y = 1), column 1 p (E_x = cos θ).
    let i0 = orders.zeroth;
    let mut inc = Mat::<c64>::zeros(2 * n, 2);
    inc[(n + i0, 0)] = one;
    inc[(i0, 1)] = c64::new(theta.cos(), 0.0);
    let d = 2.0 * std::f64::consts::PI * height / wavelength;
    // Reflected and transmitted tangential E (2N × 2) for the incidences `cols` of `inc`.
    // `basis` spans the class's E_t, `basis_h` its H_t (H is a pseudovector: under y → −y its
    // x component takes the opposite sign to E's), so P, Q and V₀ map between the two.
    let class = |basis: &[Column],
                 basis_h: &[Column],
                 cols: &[usize]|
     -> Result<(Mat<c64>, Mat<c64>), WaveError> {
        let pr = reduce(basis, basis_h, p);
        let qr = reduce(basis_h, basis, q);
        let v0r = reduce(basis_h, basis, v0);
        let pq = &pr * &qr;
        let evd =
            soller_kernels::eigen(pq.as_ref()).map_err(|_| not_finite("eigendecomposition"))?;
        let w = evd.vectors;
        let qz: Vec<c64> = evd.values.iter().map(|&l| root(l)).collect();
        let m2 = basis.len();
        let qw = &qr * &w;
        let v = Mat::from_fn(m2, m2, |i, j| qw[(i, j)] / qz[j]);
        let v0w = &v0r * &w;
        let x: Vec<c64> = qz
            .iter()
            .map(|&qj| (c64::new(0.0, 1.0) * qj * d).exp())
            .collect();
        let a = &v + &v0w;
        let bx = Mat::from_fn(m2, m2, |i, j| (v[(i, j)] - v0w[(i, j)]) * x[j]);
        let bm = soller_kernels::lu_solve(a.as_ref(), bx.as_ref());
        let sys = &a - &bx * &bm;
        let inc_r = Mat::from_fn(m2, cols.len(), |k, c| {
            basis[k]
                .iter()
                .filter(|&&(_, ck)| ck != 0.0)
                .map(|&(i, ck)| inc[(i, cols[c])] * (2.0 * ck))
                .sum::<c64>()
        });
        let rhs = &v0r * &inc_r;
        let cp = soller_kernels::lu_solve(sys.as_ref(), rhs.as_ref());
        let cm = &bm * &cp;
        let xcp = Mat::from_fn(m2, cols.len(), |i, k| x[i] * cp[(i, k)]);
        let xcm = Mat::from_fn(m2, cols.len(), |i, k| x[i] * cm[(i, k)]);
        let r = expand(basis, (&w * (&cp + &xcm)).as_ref(), 2 * n);
        let t = expand(basis, (&w * (&xcp + &cm)).as_ref(), 2 * n);
        let r = Mat::from_fn(2 * n, cols.len(), |i, c| r[(i, c)] - inc[(i, cols[c])]);
        Ok((r, t))
    };
    let cos = theta.cos();
    let power = |f: MatRef<'_, c64>, k: usize, i: usize| -> f64 {
        let (ex, ey) = (f[(i, k)], f[(n + i, k)]);
        let ez = (ex * kx[i] + ey * ky[i]) / kz[i];
        (ex.norm_sqr() + ey.norm_sqr() + ez.norm_sqr()) * kz[i].re / cos
    };
    let pol =
        |r: MatRef<'_, c64>, t: MatRef<'_, c64>, k: usize| -> Result<Diffraction, WaveError> {
            let (mut tt, mut rr, mut t0) = (0.0, 0.0, 0.0);
            for i in (0..n).filter(|&i| kz[i].im == 0.0) {
                let et = power(t, k, i);
                tt += et;
                rr += power(r, k, i);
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
    match symmetry {
        Symmetry::None => {
            let full = full_basis(n);
            let (r, t) = class(&full, &full, &[0, 1])?;
            Ok(Diffraction2d {
                s: pol(r.as_ref(), t.as_ref(), 0)?,
                p: pol(r.as_ref(), t.as_ref(), 1)?,
            })
        }
        Symmetry::MirrorY => {
            let even = mirror_basis(orders, 1.0);
            let odd = mirror_basis(orders, -1.0);
            let (r, t) = class(&even, &odd, &[1])?;
            let p_pol = pol(r.as_ref(), t.as_ref(), 0)?;
            let s_pol = if theta == 0.0 && normal_s_is_p {
                p_pol
            } else {
                let (r, t) = class(&odd, &even, &[0])?;
                pol(r.as_ref(), t.as_ref(), 0)?
            };
            Ok(Diffraction2d { s: s_pol, p: p_pol })
        }
    }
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

/// Assertions the 2-D solvers' unit tests share.
#[cfg(test)]
pub(super) mod checks {
    use super::Diffraction2d;

    /// T = T_0th = 1 and R = 0 for s and p (a plate of air).
    pub(in crate::wave) fn transmits_everything(d: &Diffraction2d) {
        for x in [d.s, d.p] {
            assert!((x.transmission - 1.0).abs() < 1e-9, "{d:?}");
            assert!((x.transmission_0th - 1.0).abs() < 1e-9, "{d:?}");
            assert!(x.reflection < 1e-18);
        }
    }

    /// T, T_0th and R of s and p equal to 1e-9 (a reduced problem against the full one).
    pub(in crate::wave) fn same_solution(label: &str, full: &Diffraction2d, half: &Diffraction2d) {
        for (a, b) in [(full.s, half.s), (full.p, half.p)] {
            for (x, y) in [
                (a.transmission, b.transmission),
                (a.transmission_0th, b.transmission_0th),
                (a.reflection, b.reflection),
            ] {
                assert!((x - y).abs() < 1e-9, "{label}: {full:?} vs {half:?}");
            }
        }
    }

    /// s and p differ (the mirror classes are not trivially equal).
    pub(in crate::wave) fn polarisations_differ(d: &Diffraction2d) {
        assert!((d.s.transmission - d.p.transmission).abs() > 1e-4, "{d:?}");
    }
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
        checks::transmits_everything(&solve(&g, 0.2, 3).unwrap());
    }

    /// The mirror-class solves equal the full 2N problem (s and p, T, T_0th, R) on lossy and
    /// lossless walls, at oblique incidence of either sign and at normal incidence (where s is
    /// taken from p by the 90° rotation), for both factorisations.
    #[test]
    fn mirror_classes_equal_the_full_problem() {
        let cases = [
            (1.5, 0.05, 0.0, Factorisation::Li),
            (1.5, 0.05, 0.17, Factorisation::Li),
            (1.5, 0.0, -0.4, Factorisation::Li),
            (1.0, 0.3, 0.17, Factorisation::Laurent),
        ];
        for (n, kappa, theta, rule) in cases {
            let g = lattice(n, kappa, 2e-3);
            let full = solve_sym(&g, theta, 3, rule, Symmetry::None).unwrap();
            let half = solve_sym(&g, theta, 3, rule, Symmetry::MirrorY).unwrap();
            checks::same_solution(&format!("{n}+{kappa}i {theta} {rule:?}"), &full, &half);
            // The classes are not trivially equal: s and p differ off normal incidence.
            if theta != 0.0 && kappa > 0.0 {
                checks::polarisations_differ(&half);
            }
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
