//! Traced penetration: rays from a point source through the real lattice, with the exact path
//! length through every septum.
//!
//! # Method
//!
//! The lattice is the one the meshes are built on ([`crate::geometry`]): square holes of side
//! d on a square lattice of pitch p = d + t, or pointy-top hexagons of width d across flats on
//! a hexagonal lattice (rows along x). Every lattice cell is the Voronoi cell of its hole
//! centre, and the hole is that cell shrunk by t/2 on every side, so one set of face normals
//! describes both. A ray is a straight line from the source, a distance z in front of the
//! source-side face, to the back face; its projection on the plate is walked cell by cell and
//! clipped against each hole polygon (interval arithmetic, no sampling along the ray), which
//! gives the exact fraction of its length inside holes. Its material path is the rest of its
//! length inside the plate, and it is detected with weight exp(−μ·path).
//!
//! The figures are averages over where the source sits against the holes, as the analytic
//! formulas are. For each lateral displacement D across the plate (a polar grid, radially
//! stretched by a sinh map so that the small angles of the geometric acceptance get most
//! nodes, weighted by the solid angle cos³θ·dA/L²), the average over the source position is
//! taken along chords of one lattice cell parallel to D, in closed form (see [`trace`]).
//! Displacements stop where every ray is attenuated below 10⁻⁶ (crossing walls of
//! thickness t at least every 2p), capped at θ = atan 10. Not modelled: scatter in the
//! septa, K-fluorescence of lead or tungsten, the detector's depth.
//!
//! Deterministic: the same inputs give bit-identical figures.

use serde::Serialize;

use super::Geometry;

/// The quadrature's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TraceSettings {
    /// Radial nodes of the displacement grid.
    pub radial: usize,
    /// Directions per radial node.
    pub angular: usize,
    /// Chords per direction across one lattice cell (the source-position average).
    pub lines: usize,
    /// Radial bins of the PSF.
    pub psf_bins: usize,
}

impl Default for TraceSettings {
    fn default() -> Self {
        TraceSettings {
            radial: 48,
            angular: 32,
            lines: 16,
            psf_bins: 40,
        }
    }
}

/// One radial bin of the PSF in the detector plane, per emitted photon and mm².
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PsfBin {
    /// Bin centre: distance from the source's projection, mm.
    pub radius_mm: f64,
    /// Photons through the holes only (no septum crossed), per emitted photon per mm².
    pub geometric_per_mm2: f64,
    /// Photons that crossed at least one septum, per emitted photon per mm².
    pub penetrating_per_mm2: f64,
}

/// The traced figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Traced {
    /// Detected photons per emitted one that crossed no septum (the geometric efficiency).
    pub geometric_efficiency: f64,
    /// Detected photons per emitted one that crossed at least one septum.
    pub penetrating_efficiency: f64,
    /// penetrating / (geometric + penetrating).
    pub fraction: f64,
    /// The PSF, geometric against penetrating component.
    pub psf: Vec<PsfBin>,
    /// Chords traced in all (each an exact integral over source positions along it).
    pub rays: usize,
    /// Largest lateral displacement across the plate traced, mm.
    pub max_displacement_mm: f64,
}

/// The cell walker: face normals (unit), the half pitch and the hole half-width.
struct Walker {
    normals: Vec<[f64; 2]>,
    pitch: f64,
    half_cell: f64,
    half_hole: f64,
    hexagonal: bool,
}

const SQRT3_2: f64 = 0.866_025_403_784_438_6;

impl Walker {
    fn new(g: &Geometry) -> Walker {
        let hexagonal = g.hexagonal;
        let normals = if hexagonal {
            (0..6)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::FRAC_PI_3;
                    [a.cos(), a.sin()]
                })
                .collect()
        } else {
            vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]
        };
        let pitch = g.hole_mm + g.septa_mm;
        Walker {
            normals,
            pitch,
            half_cell: pitch / 2.0,
            half_hole: g.hole_mm / 2.0,
            hexagonal,
        }
    }

    /// Lattice basis vectors.
    fn basis(&self) -> ([f64; 2], [f64; 2]) {
        let p = self.pitch;
        if self.hexagonal {
            ([p, 0.0], [p / 2.0, p * SQRT3_2])
        } else {
            ([p, 0.0], [0.0, p])
        }
    }

    /// The hole centre nearest to `r` (the Voronoi cell holding it).
    fn nearest(&self, r: [f64; 2]) -> [f64; 2] {
        let p = self.pitch;
        if !self.hexagonal {
            return [(r[0] / p).round() * p, (r[1] / p).round() * p];
        }
        let (a1, a2) = self.basis();
        let j = r[1] / a2[1];
        let i = (r[0] - j * a2[0]) / p;
        let (i0, j0) = (i.floor(), j.floor());
        let mut best = [0.0, 0.0];
        let mut bd = f64::INFINITY;
        for di in 0..2 {
            for dj in 0..2 {
                let (ii, jj) = (i0 + di as f64, j0 + dj as f64);
                let c = [ii * a1[0] + jj * a2[0], jj * a2[1]];
                let d = (c[0] - r[0]).powi(2) + (c[1] - r[1]).powi(2);
                if d < bd {
                    bd = d;
                    best = c;
                }
            }
        }
        best
    }

    /// The fraction of the segment r0 + s·dr, s ∈ [0, 1], that lies inside holes.
    fn open_fraction(&self, r0: [f64; 2], dr: [f64; 2]) -> f64 {
        let mut v = Vec::new();
        self.hole_intervals(r0, dr, &mut v);
        v.iter().map(|(a, b)| b - a).sum::<f64>().min(1.0)
    }

    /// The parameter intervals [s₀, s₁] ⊂ [0, 1] of the segment r0 + s·dr inside holes, in
    /// order, into `out` (cleared first).
    fn hole_intervals(&self, r0: [f64; 2], dr: [f64; 2], out: &mut Vec<(f64, f64)>) {
        out.clear();
        let at = |s: f64| [r0[0] + s * dr[0], r0[1] + s * dr[1]];
        let mut s = 0.0_f64;
        let mut c = self.nearest(r0);
        let len = dr[0].hypot(dr[1]);
        let max_steps = 8 + (4.0 * len / self.pitch) as usize;
        for _ in 0..max_steps {
            let (mut exit, mut lo, mut hi) = (1.0_f64, s, 1.0_f64);
            let rel = [r0[0] - c[0], r0[1] - c[1]];
            for n in &self.normals {
                let a = n[0] * rel[0] + n[1] * rel[1];
                let rate = n[0] * dr[0] + n[1] * dr[1];
                if rate > 0.0 {
                    exit = exit.min((self.half_cell - a) / rate);
                    hi = hi.min((self.half_hole - a) / rate);
                } else if rate < 0.0 {
                    lo = lo.max((self.half_hole - a) / rate);
                } else if a > self.half_hole {
                    hi = f64::NEG_INFINITY;
                }
            }
            let exit = exit.max(s);
            let top = hi.min(exit);
            if top > lo {
                match out.last_mut() {
                    // A hole never spans two cells; this only joins round-off splits.
                    Some(last) if lo - last.1 < 1e-12 => last.1 = top,
                    _ => out.push((lo, top)),
                }
            }
            if exit >= 1.0 {
                return;
            }
            s = exit;
            c = self.nearest(at(s + 1e-9));
        }
    }
}

/// ∫₀ˣ of the hole indicator along a line whose hole intervals are `iv` (absolute lengths).
fn cumulative(iv: &[(f64, f64)], x: f64) -> f64 {
    iv.iter().map(|&(a, b)| (b.min(x) - a).max(0.0)).sum()
}

/// Traces the collimator `g` with septa of attenuation `mu_per_mm`, the source at `z` (mm)
/// from the source-side face and the detector plane `gap` behind the back face.
///
/// For each lateral displacement D (a polar grid), the average over the source position is
/// exact along lines: a fundamental cell of the lattice is cut into `lines` chords parallel
/// to D; along a chord the material on the window [x, x + |D|] is piecewise linear in x, so
/// ∫ exp(−μ·path) dx is summed in closed form. Only the chord offsets (midpoint rule) and the
/// D grid are quadratures, both of piecewise-smooth functions. The source distance z moves
/// only the PSF (where a ray lands), since the average over positions does not depend on it.
pub fn trace(g: &Geometry, mu_per_mm: f64, z: f64, gap: f64, s: &TraceSettings) -> Traced {
    let w = Walker::new(g);
    let l = g.length_mm;
    let t = g.septa_mm;
    let cutoff = 13.8; // ln 10⁶
    let lmax = (2.0 * w.pitch * (cutoff / (mu_per_mm * t) + 1.0)).min(10.0 * l);
    let l0 = g.hole_mm.min(lmax);
    let a = (lmax / l0).asinh();
    let (a1, a2) = w.basis();
    let cell_area = (a1[0] * a2[1] - a1[1] * a2[0]).abs();
    let n_r = s.radial.max(1);
    let n_phi = s.angular.max(1);
    let n_q = s.lines.max(1);
    let r_g = g.hole_mm * (l + z + gap) / l;
    let bin = 4.0 * r_g / s.psf_bins.max(1) as f64;
    let mut psf_geo = vec![0.0; s.psf_bins];
    let mut psf_pen = vec![0.0; s.psf_bins];
    let (mut geo, mut pen) = (0.0, 0.0);
    let mut iv = Vec::new();
    let mut breaks = Vec::new();
    let corners = [[0.0, 0.0], a1, a2, [a1[0] + a2[0], a1[1] + a2[1]]];
    // Lattice coordinates: (α, β) = B⁻¹ r.
    let det = a1[0] * a2[1] - a2[0] * a1[1];
    let inv = |r: [f64; 2]| {
        [
            (r[0] * a2[1] - r[1] * a2[0]) / det,
            (a1[0] * r[1] - a1[1] * r[0]) / det,
        ]
    };
    for i in 0..n_r {
        let u = (i as f64 + 0.5) / n_r as f64;
        let rho = l0 * (a * u).sinh();
        let drho = l0 * a * (a * u).cosh() / n_r as f64;
        let path = l.hypot(rho);
        let kappa = mu_per_mm * path / rho;
        let cos = l / path;
        let ring = rho * drho * std::f64::consts::TAU / n_phi as f64;
        let weight = ring * cos.powi(3) / (l * l) / (4.0 * std::f64::consts::PI);
        let (mut g_d, mut p_d) = (0.0, 0.0);
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * std::f64::consts::TAU / n_phi as f64;
            let e = [phi.cos(), phi.sin()];
            let perp = [-e[1], e[0]];
            let qs: Vec<f64> = corners
                .iter()
                .map(|c| c[0] * perp[0] + c[1] * perp[1])
                .collect();
            let qmin = qs.iter().copied().fold(f64::INFINITY, f64::min);
            let qmax = qs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let dq = (qmax - qmin) / n_q as f64;
            let (ie, ip) = (inv(e), inv(perp));
            for k in 0..n_q {
                let q = qmin + (k as f64 + 0.5) * dq;
                // The chord of the cell on the line q·perp + x·e.
                let o = [ip[0] * q, ip[1] * q];
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                for c in 0..2 {
                    if ie[c].abs() < 1e-15 {
                        if !(0.0..=1.0).contains(&o[c]) {
                            hi = f64::NEG_INFINITY;
                        }
                        continue;
                    }
                    let (x0, x1) = (-o[c] / ie[c], (1.0 - o[c]) / ie[c]);
                    lo = lo.max(x0.min(x1));
                    hi = hi.min(x0.max(x1));
                }
                if hi <= lo {
                    continue;
                }
                let chord = hi - lo;
                let start = [q * perp[0] + lo * e[0], q * perp[1] + lo * e[1]];
                let span = chord + rho;
                w.hole_intervals(start, [span * e[0], span * e[1]], &mut iv);
                for v in iv.iter_mut() {
                    *v = (v.0 * span, v.1 * span);
                }
                breaks.clear();
                breaks.push(0.0);
                breaks.push(chord);
                for &(p0, p1) in &iv {
                    for b in [p0, p1, p0 - rho, p1 - rho] {
                        if b > 0.0 && b < chord {
                            breaks.push(b);
                        }
                    }
                }
                breaks.sort_by(f64::total_cmp);
                let m_at = |x: f64| rho - (cumulative(&iv, x + rho) - cumulative(&iv, x));
                for pair in breaks.windows(2) {
                    let (x0, x1) = (pair[0], pair[1]);
                    if x1 - x0 <= 0.0 {
                        continue;
                    }
                    let (m0, m1) = (m_at(x0).max(0.0), m_at(x1).max(0.0));
                    if m0.max(m1) <= 1e-12 * rho.max(1e-9) {
                        g_d += (x1 - x0) * dq;
                    } else {
                        let (e0, e1) = ((-kappa * m0).exp(), (-kappa * m1).exp());
                        let dm = kappa * (m1 - m0);
                        p_d += dq
                            * if dm.abs() > 1e-9 {
                                (x1 - x0) * (e0 - e1) / dm
                            } else {
                                (x1 - x0) * 0.5 * (e0 + e1)
                            };
                    }
                }
            }
        }
        // Mean over the cell of each component, times the ring's solid angle.
        let (gd, pd) = (weight * g_d / cell_area, weight * p_d / cell_area);
        geo += gd;
        pen += pd;
        // Spread the node over the bins its ring covers on the detector, by area.
        let mag = (z + l + gap) / l;
        let (r_lo, r_hi) = (
            mag * l0 * (a * i as f64 / n_r as f64).sinh(),
            mag * l0 * (a * (i + 1) as f64 / n_r as f64).sinh(),
        );
        let ring_area = r_hi * r_hi - r_lo * r_lo;
        let first = (r_lo / bin) as usize;
        for b in first..psf_geo.len() {
            let (b0, b1) = (b as f64 * bin, (b + 1) as f64 * bin);
            if b0 >= r_hi {
                break;
            }
            let (o0, o1) = (b0.max(r_lo), b1.min(r_hi));
            let share = (o1 * o1 - o0 * o0) / ring_area;
            psf_geo[b] += gd * share;
            psf_pen[b] += pd * share;
        }
    }
    let psf = (0..s.psf_bins)
        .map(|b| {
            let (r0, r1) = (b as f64 * bin, (b + 1) as f64 * bin);
            let ring = std::f64::consts::PI * (r1 * r1 - r0 * r0);
            PsfBin {
                radius_mm: (r0 + r1) / 2.0,
                geometric_per_mm2: psf_geo[b] / ring,
                penetrating_per_mm2: psf_pen[b] / ring,
            }
        })
        .collect();
    Traced {
        geometric_efficiency: geo,
        penetrating_efficiency: pen,
        fraction: if geo + pen > 0.0 {
            pen / (geo + pen)
        } else {
            0.0
        },
        psf,
        rays: n_r * n_phi * n_q,
        max_displacement_mm: lmax,
    }
}

/// The material path of one ray through the plate, mm: from lateral entry point `entry`
/// (on the source-side face, hole centre at the origin) with lateral displacement `dr` across
/// the plate. For checks against the analytic septal path.
pub fn material_path(g: &Geometry, entry: [f64; 2], dr: [f64; 2]) -> f64 {
    let w = Walker::new(g);
    (1.0 - w.open_fraction(entry, dr)) * g.length_mm.hypot(dr[0].hypot(dr[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom(hexagonal: bool) -> Geometry {
        Geometry {
            length_mm: 35.0,
            hole_mm: 1.5,
            septa_mm: 0.2,
            hexagonal,
        }
    }

    #[test]
    fn straight_rays_through_holes_and_walls() {
        for hex in [false, true] {
            let g = geom(hex);
            // Down the hole axis: no material. Down a wall (x = p/2 is a wall's midline for
            // both lattices): the whole length.
            assert_eq!(material_path(&g, [0.0, 0.0], [0.0, 0.0]), 0.0);
            assert!((material_path(&g, [0.85, 0.0], [0.0, 0.0]) - 35.0).abs() < 1e-12);
            // Along x through the hole centres: walls of thickness t every pitch.
            let n = 10.0;
            let p = 1.7;
            let m = material_path(&g, [0.0, 0.0], [n * p, 0.0]);
            let expect = n * 0.2 / (n * p) * 35.0_f64.hypot(n * p);
            assert!((m - expect).abs() < 1e-9, "hex {hex}: {m} vs {expect}");
        }
    }

    #[test]
    fn nearest_centre_is_the_voronoi_cell() {
        let w = Walker::new(&geom(true));
        for &(x, y) in &[
            (0.1, 0.2),
            (0.84, 0.0),
            (0.86, 0.0),
            (0.85, 1.47),
            (-3.3, 4.1),
        ] {
            let c = w.nearest([x, y]);
            for n in &w.normals {
                let a = n[0] * (x - c[0]) + n[1] * (y - c[1]);
                assert!(a <= w.half_cell + 1e-12);
            }
        }
    }
}
