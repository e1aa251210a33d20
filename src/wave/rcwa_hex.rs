//! 2-D rigorous coupled-wave analysis of a hexagonal (triangular) lattice of hexagonal holes,
//! flats facing the neighbours (the honeycomb), with the normal-vector factorisation.
//!
//! # Geometry and conventions
//!
//! As in [`crate::geometry`]: the holes sit on a triangular lattice of pitch Λ (centre
//! distance) with lattice vectors a₁ = Λ·(1, 0) and a₂ = Λ·(1/2, √3/2); each hole is a regular
//! hexagon of across-flats width a, flats facing ±x (and ±60°), vertices at 30° + 60°·k, so
//! the wall between neighbours is g = Λ − a thick. The unit cell (the Wigner–Seitz cell, a
//! hexagon of across-flats width Λ) has area √3/2·Λ², the hole √3/2·a², so the open fraction
//! is (a/Λ)². Wall index n + iκ, air above and below, exp(−iωt).
//!
//! The plane of incidence is x–z, tilted towards the lattice vector a₁ (the nearest
//! neighbour, across the flats): k_inc = k₀·(sin θ, 0, cos θ); s: E = (0, 1, 0); p: E in the
//! x–z plane. Power conventions as in `rcwa2d` (per unit cell over the power incident on it).
//!
//! # Orders
//!
//! Reciprocal vectors b₁ = (2π/Λ)·(1, −1/√3), b₂ = (2π/Λ)·(0, 2/√3) (aᵢ·bⱼ = 2πδᵢⱼ,
//! |b| = 4π/(√3Λ), 120° apart). Orders G = m·b₁ + n·b₂ with |G|² = |b|²·(m² − mn + n²) are
//! truncated by a circle through the M-th order along each reciprocal axis:
//! m² − mn + n² ≤ M² (`orders` = 2M + 1 counts the orders along one axis, as for the square
//! lattice; the reported totals are the orders inside the circle, ≈ 3.6·M²). The cut is
//! invariant under the lattice's 60° rotations and its mirrors. kx = sin θ + m·λ/Λ,
//! ky = (2n − m)·λ/(√3Λ).
//!
//! # Fourier coefficients (exact)
//!
//! The coefficient of an indicator of a polygon P at G ≠ 0 is, by the divergence theorem,
//! (1/A)·∫_P e^{−iG·r} dA = (i/(A·|G|²))·Σ_edges (G·ν_k)·e^{−iG·c_k}·sinc(G·d_k/2), with d_k the
//! edge vector, c_k its midpoint and ν_k = (d_y, −d_x) the outward normal times the length
//! (counter-clockwise vertices); its area over A at G = 0. ⟦ε⟧ and ⟦1/ε⟧ follow from the hole's
//! hexagon, no sampling grid.
//!
//! # Normal-vector factorisation
//!
//! A hexagon is not separable, so Li's crossed-grating rules do not apply. In the normal-vector
//! formulation (Schuster et al., JOSA A 24, 2880, 2007; Götz et al., Opt. Express 16, 17295,
//! 2008) the in-plane D = ε·E is split along a unit field n(r) that is normal to the hole's
//! walls: the tangential part, continuous across the walls, takes Laurent's ε_∥ = ⟦ε⟧, the
//! normal part the inverse rule ε_⊥ = ⟦1/ε⟧⁻¹, so with Δ = ⟦ε⟧ − ⟦1/ε⟧⁻¹ and the projector
//! 𝒩 = [[⟦n_x²⟧, ⟦n_x n_y⟧], [⟦n_x n_y⟧, ⟦n_y²⟧]]:
//!
//! E_t = ⟦ε⟧·I − ½·(Δ·𝒩 + 𝒩·Δ).
//!
//! Δ·𝒩 alone (fmmax's and Schuster's ordering) is not Hermitian for a lossless wall, so R + T
//! would miss 1 by the truncation error; the symmetrised product keeps E_t Hermitian, and
//! energy is conserved to rounding ([`HexRule::NormalVectorOrdered`] keeps the one-sided form to
//! compare). E_z uses ⟦ε⟧ (E_z is tangential to every wall).
//!
//! **The field n.** The cell is cut into six triangles from its centre to its corners (the
//! rays through the hole's corners); on triangle k, n is the constant normal of the hole's edge
//! k (and of the cell edge k, parallel to it). So n is exactly normal on every wall, the
//! projector n·nᵀ is continuous across the cell edges (where n meets −n of the neighbour, the
//! same projector) and jumps only on the six rays, where the wall's own normal jumps at the
//! corners. Each ⟦n_i n_j⟧ is then a sum of six triangle coefficients, exact in closed form.
//!
//! The rest (P and Q, the single-layer S-matrix, the y → −y mirror classes, the order powers)
//! is `rcwa2d`'s, shared. The x–z plane is a mirror plane of the lattice and the hole
//! ((m, n) ↦ (m, m − n) maps the cut onto itself), so the mirror classes halve the problem as
//! for the square; at θ = 0 the 60° rotation symmetry makes the power independent of the
//! polarisation, so one class serves s and p.

use faer::Mat;
use faer::c64;

use super::rcwa1d::{Curve, half_orders, inverse, refined_points};
use super::rcwa2d::{Diffraction2d, MAX_ORDERS_AXIS_2D, Operators, Orders, Symmetry, solve_plate};
use super::{WallIndex, WaveError};

const SQRT3: f64 = 1.732_050_807_568_877_2;

/// A hexagonal lattice of hexagonal holes (lengths in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HexLattice {
    /// Pitch Λ: centre distance of neighbouring holes.
    pub pitch: f64,
    /// Hole width a across flats (air), 0 < a < Λ.
    pub hole: f64,
    /// Plate height H.
    pub height: f64,
    /// Vacuum wavelength λ.
    pub wavelength: f64,
    /// Wall index.
    pub wall: WallIndex,
}

impl HexLattice {
    /// Checks the geometry; errors name `pitch`, `hole`, `height`, `wavelength`.
    pub fn new(
        pitch: f64,
        hole: f64,
        height: f64,
        wavelength: f64,
        wall: WallIndex,
    ) -> Result<Self, WaveError> {
        let l = super::Lamellar::new(pitch, hole, height, wavelength, wall)?;
        Ok(HexLattice {
            pitch: l.pitch,
            hole: l.hole,
            height: l.height,
            wavelength: l.wavelength,
            wall: l.wall,
        })
    }

    /// Open fraction: hole area √3/2·a² over cell area √3/2·Λ², (a/Λ)².
    pub fn open_fraction(&self) -> f64 {
        (self.hole / self.pitch).powi(2)
    }

    /// Default half-order count M: ⌈√3/2·Λ/λ⌉ + 3 (every order propagating at normal
    /// incidence, |G| ≤ k₀, plus three evanescent shells).
    pub fn default_half_orders(&self) -> usize {
        (SQRT3 / 2.0 * self.pitch / self.wavelength).ceil() as usize + 3
    }
}

/// How the hexagon's in-plane D = ε·E is factorised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HexRule {
    /// The normal-vector rule, symmetrised: E_t = ⟦ε⟧ − ½(Δ·𝒩 + 𝒩·Δ) (the default; Hermitian
    /// for lossless walls).
    NormalVector,
    /// The one-sided normal-vector rule E_t = ⟦ε⟧ − Δ·𝒩 (Schuster's, fmmax's ordering).
    NormalVectorOrdered,
    /// Laurent's rule E_t = ⟦ε⟧·I (fmmax's `FFT` formulation), for equal-truncation checks.
    Laurent,
}

/// The orders (m, n) with m² − mn + n² ≤ M², in lexicographic order.
pub fn hex_orders(half_orders: usize) -> Vec<(i64, i64)> {
    let m = half_orders as i64;
    let r2 = m * m;
    let lim = 2 * m;
    let mut out = Vec::new();
    for a in -lim..=lim {
        for b in -lim..=lim {
            if a * a - a * b + b * b <= r2 {
                out.push((a, b));
            }
        }
    }
    out
}

/// The refined half-order count for the convergence estimate: the smallest M' > M whose
/// circle holds at least 1.5× the orders of M's.
pub fn refined_half_orders_hex(m: usize) -> usize {
    let n = hex_orders(m).len();
    let mut hi = m + 1;
    while 2 * hex_orders(hi).len() < 3 * n {
        hi += 1;
    }
    hi
}

/// ∫ over the polygon (counter-clockwise `v`) of e^{−iq·r} dA.
fn polygon_transform(v: &[[f64; 2]], q: [f64; 2]) -> c64 {
    let q2 = q[0] * q[0] + q[1] * q[1];
    let k = v.len();
    if q2 == 0.0 {
        let twice: f64 = (0..k)
            .map(|i| {
                let (p, r) = (v[i], v[(i + 1) % k]);
                p[0] * r[1] - r[0] * p[1]
            })
            .sum();
        return c64::new(twice / 2.0, 0.0);
    }
    let mut sum = c64::new(0.0, 0.0);
    for i in 0..k {
        let (p, r) = (v[i], v[(i + 1) % k]);
        let d = [r[0] - p[0], r[1] - p[1]];
        let c = [(r[0] + p[0]) / 2.0, (r[1] + p[1]) / 2.0];
        let qn = q[0] * d[1] - q[1] * d[0];
        let half = (q[0] * d[0] + q[1] * d[1]) / 2.0;
        let sinc = if half == 0.0 { 1.0 } else { half.sin() / half };
        let phase = -(q[0] * c[0] + q[1] * c[1]);
        sum += c64::new(phase.cos(), phase.sin()) * (qn * sinc);
    }
    sum * c64::new(0.0, 1.0 / q2)
}

/// The vertices of a hexagon of across-flats width `w` (units of Λ), counter-clockwise from
/// 30°.
fn hexagon(w: f64) -> [[f64; 2]; 6] {
    let r = w / SQRT3;
    std::array::from_fn(|k| {
        let t = (30.0 + 60.0 * k as f64).to_radians();
        [r * t.cos(), r * t.sin()]
    })
}

/// G·Λ of order (m, n).
fn g_of(m: i64, n: i64) -> [f64; 2] {
    let s = 2.0 * std::f64::consts::PI;
    [s * m as f64, s * (2 * n - m) as f64 / SQRT3]
}

/// Fourier coefficients (over the unit cell) of a geometry, tabulated for every difference
/// of two orders.
struct Coefficients {
    /// Largest |Δm|, |Δn|.
    span: i64,
    /// The hole's indicator, ⟦n_x²⟧, ⟦n_x n_y⟧, ⟦n_y²⟧ per (Δm, Δn).
    table: Vec<[c64; 4]>,
}

impl Coefficients {
    fn new(fill: f64, span: i64) -> Self {
        let area = SQRT3 / 2.0;
        let hole = hexagon(fill);
        let cell = hexagon(1.0);
        let side = (2 * span + 1) as usize;
        let mut table = Vec::with_capacity(side * side);
        for dm in -span..=span {
            for dn in -span..=span {
                let q = g_of(dm, dn);
                let mut c = [
                    polygon_transform(&hole, q) / area,
                    c64::new(0.0, 0.0),
                    c64::new(0.0, 0.0),
                    c64::new(0.0, 0.0),
                ];
                for k in 0..6 {
                    let tri = [[0.0, 0.0], cell[k], cell[(k + 1) % 6]];
                    let f = polygon_transform(&tri, q) / area;
                    let t = (60.0 + 60.0 * k as f64).to_radians();
                    let (nx, ny) = (t.cos(), t.sin());
                    c[1] += f * (nx * nx);
                    c[2] += f * (nx * ny);
                    c[3] += f * (ny * ny);
                }
                table.push(c);
            }
        }
        Coefficients { span, table }
    }

    fn get(&self, dm: i64, dn: i64, which: usize) -> c64 {
        let side = 2 * self.span + 1;
        self.table[((dm + self.span) * side + dn + self.span) as usize][which]
    }
}

/// Solves the lattice at angle θ (radians, |θ| < 90°) with the orders inside the circle of
/// half-order count M ([`hex_orders`]), for s and p, with the normal-vector rule.
pub fn solve(g: &HexLattice, theta: f64, half_orders: usize) -> Result<Diffraction2d, WaveError> {
    solve_sym(
        g,
        theta,
        half_orders,
        HexRule::NormalVector,
        Symmetry::MirrorY,
    )
}

/// [`solve`] with a chosen [`HexRule`] and [`Symmetry`].
pub fn solve_sym(
    g: &HexLattice,
    theta: f64,
    half_orders: usize,
    rule: HexRule,
    symmetry: Symmetry,
) -> Result<Diffraction2d, WaveError> {
    super::check_angle(theta)?;
    let n1 = 2 * half_orders + 1;
    if n1 > MAX_ORDERS_AXIS_2D {
        return Err(WaveError::input(
            "orders",
            n1.to_string(),
            format!(
                "at most {MAX_ORDERS_AXIS_2D} orders per reciprocal axis (a dense 2N×2N \
                 eigenproblem, N ≈ 0.9·orders²)"
            ),
        ));
    }
    let mn = hex_orders(half_orders);
    let n = mn.len();
    let span = mn
        .iter()
        .map(|&(a, b)| a.abs().max(b.abs()))
        .max()
        .unwrap_or(0)
        * 2;
    let coef = Coefficients::new(g.hole / g.pitch, span);
    let index = |a: i64, b: i64| mn.binary_search(&(a, b)).ok();
    let step = g.wavelength / g.pitch;
    let mut mirror = Vec::with_capacity(n);
    for &(a, b) in &mn {
        mirror.push(index(a, a - b).ok_or(super::rcwa1d::not_finite("mirror order"))?);
    }
    let orders = Orders {
        kx: mn
            .iter()
            .map(|&(a, _)| theta.sin() + a as f64 * step)
            .collect(),
        ky: mn
            .iter()
            .map(|&(a, b)| (2 * b - a) as f64 * step / SQRT3)
            .collect(),
        mirror,
        upper: mn.iter().map(|&(a, b)| 2 * b >= a).collect(),
        zeroth: index(0, 0).ok_or(super::rcwa1d::not_finite("0th order"))?,
    };
    let zero = c64::new(0.0, 0.0);
    let one = c64::new(1.0, 0.0);
    let eps_w = {
        let w = c64::new(g.wall.n, g.wall.kappa);
        w * w
    };
    // ⟦f⟧ of f = f_wall + (f_air − f_wall)·[hole].
    let toeplitz = |f_wall: c64, f_air: c64| {
        Mat::from_fn(n, n, |i, j| {
            let (dm, dn) = (mn[i].0 - mn[j].0, mn[i].1 - mn[j].1);
            let base = if i == j { f_wall } else { zero };
            base + (f_air - f_wall) * coef.get(dm, dn, 0)
        })
    };
    let eps = toeplitz(eps_w, one);
    let e = inverse(eps.as_ref());
    let ops = match rule {
        HexRule::Laurent => Operators {
            e,
            exx: eps.clone(),
            eyy: eps,
            cross: None,
        },
        HexRule::NormalVector | HexRule::NormalVectorOrdered => {
            let eta_inv = inverse(toeplitz(one / eps_w, one).as_ref());
            let delta = &eps - &eta_inv;
            let proj = |which: usize| {
                Mat::from_fn(n, n, |i, j| {
                    coef.get(mn[i].0 - mn[j].0, mn[i].1 - mn[j].1, which)
                })
            };
            let (nxx, nxy, nyy) = (proj(1), proj(2), proj(3));
            let product = |p: &Mat<c64>| -> Mat<c64> {
                match rule {
                    HexRule::NormalVectorOrdered => &delta * p,
                    _ => {
                        let (a, b) = (&delta * p, p * &delta);
                        Mat::from_fn(n, n, |i, j| (a[(i, j)] + b[(i, j)]) * 0.5)
                    }
                }
            };
            let dxx = product(&nxx);
            let dxy = product(&nxy);
            let dyy = product(&nyy);
            Operators {
                e,
                exx: &eps - &dxx,
                eyy: &eps - &dyy,
                cross: Some((-&dxy, -&dxy)),
            }
        }
    };
    solve_plate(
        &orders,
        &ops,
        theta,
        (g.height, g.wavelength),
        symmetry,
        true,
    )
}

/// T(θ) for s and p at the orders of half-order count M (`orders` = 2M + 1 per reciprocal
/// axis, odd ≥ 3; default from [`HexLattice::default_half_orders`]) and at ≥ 1.5× as many
/// ([`refined_half_orders_hex`]), in parallel over angles. The [`Curve`]'s counts are the total
/// orders inside the circles.
pub fn curve(
    g: &HexLattice,
    angles_rad: &[f64],
    orders: Option<usize>,
) -> Result<Curve, WaveError> {
    let m = half_orders(orders, g.default_half_orders())?;
    let m_hi = refined_half_orders_hex(m);
    let points = refined_points(angles_rad, m, m_hi, |t, k| {
        let d = solve(g, t, k)?;
        Ok((d.s, d.p))
    })?;
    Ok(Curve {
        orders_coarse: hex_orders(m).len(),
        orders: hex_orders(m_hi).len(),
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::super::rcwa2d::checks;
    use super::*;

    fn lattice(n: f64, kappa: f64, height: f64) -> HexLattice {
        HexLattice::new(1.2e-3, 0.8e-3, height, 500e-6, WallIndex { n, kappa }).unwrap()
    }

    #[test]
    fn uniform_air_transmits_everything() {
        let g = lattice(1.0, 0.0, 2e-3);
        checks::transmits_everything(&solve(&g, 0.2, 3).unwrap());
    }

    /// The closed-form coefficients against a midpoint sum over the rhombic unit cell
    /// (independent of the edge formula), and the identities of the cell's six triangles:
    /// they tile the cell (zero at every G ≠ 0) and the projector has unit trace.
    #[test]
    fn coefficients_match_a_direct_sum() {
        let fill = 0.7;
        let c = Coefficients::new(fill, 3);
        let k = 600;
        for (dm, dn) in [(0, 0), (1, 0), (1, 1), (2, -1), (3, 1)] {
            let q = g_of(dm, dn);
            let mut sum = c64::new(0.0, 0.0);
            for i in 0..k {
                for j in 0..k {
                    let (s, t) = ((i as f64 + 0.5) / k as f64, (j as f64 + 0.5) / k as f64);
                    let mut r = [s + t / 2.0, t * SQRT3 / 2.0];
                    // Fold into the Wigner–Seitz cell by the nearest lattice point.
                    let mut best = (f64::MAX, r);
                    for a in -1..=1 {
                        for b in -1..=1 {
                            let p = [
                                r[0] - a as f64 - b as f64 / 2.0,
                                r[1] - b as f64 * SQRT3 / 2.0,
                            ];
                            let d2 = p[0] * p[0] + p[1] * p[1];
                            if d2 < best.0 {
                                best = (d2, p);
                            }
                        }
                    }
                    r = best.1;
                    let inside = [0.0f64, 60.0, 120.0].iter().all(|t| {
                        let t = t.to_radians();
                        (r[0] * t.cos() + r[1] * t.sin()).abs() < fill / 2.0
                    });
                    if inside {
                        let ph = -(q[0] * r[0] + q[1] * r[1]);
                        sum += c64::new(ph.cos(), ph.sin());
                    }
                }
            }
            let direct = sum / (k * k) as f64;
            let exact = c.get(dm, dn, 0);
            assert!(
                (direct - exact).norm() < 2e-3,
                "{dm},{dn}: {direct:?} vs {exact:?}"
            );
            let trace = c.get(dm, dn, 1) + c.get(dm, dn, 3);
            let want = if (dm, dn) == (0, 0) { 1.0 } else { 0.0 };
            assert!(
                (trace - c64::new(want, 0.0)).norm() < 1e-12,
                "{dm},{dn}: {trace:?}"
            );
        }
        assert!((c.get(0, 0, 0).re - fill * fill).abs() < 1e-12);
    }

    #[test]
    fn the_cut_is_symmetric_and_refines_by_one_and_a_half() {
        for m in 1usize..12 {
            let o = hex_orders(m);
            for &(a, b) in &o {
                assert!(o.binary_search(&(a, a - b)).is_ok());
                assert!(o.binary_search(&(-b, a - b)).is_ok(), "60° rotation");
            }
            let (n, hi) = (o.len(), hex_orders(refined_half_orders_hex(m)).len());
            assert!(2 * hi >= 3 * n && hi < 3 * n, "{m}: {n} → {hi}");
        }
        assert_eq!(hex_orders(1).len(), 7);
        assert_eq!(hex_orders(3).len(), 37);
    }

    /// The mirror-class solves equal the full 2N problem (s and p, T, T_0th, R) on lossy and
    /// lossless walls, at oblique incidence of either sign and at normal incidence (where s is
    /// taken from p by the 60° rotation symmetry), for every rule.
    #[test]
    fn mirror_classes_equal_the_full_problem() {
        let cases = [
            (1.5, 0.05, 0.0, HexRule::NormalVector),
            (1.5, 0.05, 0.17, HexRule::NormalVector),
            (1.5, 0.0, -0.4, HexRule::NormalVector),
            (1.5, 0.05, 0.17, HexRule::NormalVectorOrdered),
            (1.0, 0.3, 0.0, HexRule::Laurent),
        ];
        for (n, kappa, theta, rule) in cases {
            let g = lattice(n, kappa, 2e-3);
            let full = solve_sym(&g, theta, 3, rule, Symmetry::None).unwrap();
            let half = solve_sym(&g, theta, 3, rule, Symmetry::MirrorY).unwrap();
            checks::same_solution(&format!("{n}+{kappa}i {theta} {rule:?}"), &full, &half);
            if theta != 0.0 && kappa > 0.0 {
                checks::polarisations_differ(&half);
            }
        }
    }

    /// The hexagon's geometric T against a direct count of the points of the hole that are
    /// still inside it after the shift H·tan θ across the flats.
    #[test]
    fn hexagon_geometric_transmission_is_the_overlap() {
        let inside = |x: f64, y: f64| {
            [0.0f64, 60.0, 120.0].iter().all(|t| {
                let t = t.to_radians();
                (x * t.cos() + y * t.sin()).abs() < 0.5
            })
        };
        let k = 800;
        for shift in [0.0, 0.1, 0.37, 0.8, 1.2] {
            let (mut all, mut kept) = (0usize, 0usize);
            for i in 0..k {
                for j in 0..k {
                    let (x, y) = (
                        (i as f64 + 0.5) / k as f64 - 0.5,
                        (j as f64 + 0.5) / k as f64 * 1.2 - 0.6,
                    );
                    if inside(x, y) {
                        all += 1;
                        kept += usize::from(inside(x - shift, y));
                    }
                }
            }
            let direct = kept as f64 / all as f64;
            let theta = (shift * 1e-3 / 7.5e-3f64).atan();
            let t = super::super::transmission_geometric_hexagon(1e-3, 7.5e-3, theta);
            assert!((t - direct).abs() < 3e-3, "{shift}: {t} vs {direct}");
        }
    }

    #[test]
    fn too_many_orders_are_named() {
        let g = lattice(1.5, 0.0, 1e-3);
        assert_eq!(solve(&g, 0.0, 16).unwrap_err().field(), Some("orders"));
    }
}
