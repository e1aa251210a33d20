//! The forward operator H of a bent plate: a locally shift-invariant patchwork of the
//! field-dependent PSF.
//!
//! # Approximation, stated
//!
//! A bent plate's PSF depends on where on the film it is measured ([`crate::psf::field`]):
//! the holes tilt radially, so the PSF of a scene point widens and shifts with its position
//! along the bend. H is cut into [`ZONES`] bands of the grid along the bend (x, the columns);
//! a scene pixel in band z is blurred by the exact cell-averaged PSF of an emitter at the
//! band's centre X_z on the scene plane, as a function of the film's arc-length offset from
//! the scene pixel (so the PSF's displacement from the scene point is kept, its change within
//! one band is not):
//!
//! ```text
//! H·p = Σ_z K_z ⊛ (M_z ⊙ p),   Hᵀ·q = Σ_z M_z ⊙ (K_zᵀ ⊛ q)
//! ```
//!
//! with M_z the band's 0/1 mask over scene pixels and K_z pixel-integrated as in
//! [`super::operator`] (a triangle weight per axis on a sub-pixel grid). The film is the
//! N × N grid in arc length, as for the flat plate. Along y nothing varies (the bend is
//! uniform along its axis). The wave angular response keeps the apex PSF everywhere.

use faer::Mat;
use rayon::prelude::*;

use super::CameraError;
use super::operator::{Convolver, Kernel, integrate};
use crate::model::Collimator;
use crate::psf::field::BentApertures;

/// Bands of the patchwork along the bend (odd: the middle one is centred on the apex).
pub const ZONES: usize = 5;

/// One band: its scene-pixel mask, kernel and convolvers.
struct Zone {
    centre_mm: f64,
    mask: Vec<f64>,
    kernel: Kernel,
    conv: Convolver,
    conv_t: Convolver,
}

/// H of a bent plate as [`ZONES`] locally shift-invariant bands.
pub struct Patchwork {
    n: usize,
    zones: Vec<Zone>,
}

impl std::fmt::Debug for Patchwork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let centres: Vec<f64> = self.zones.iter().map(|z| z.centre_mm).collect();
        write!(f, "Patchwork {{ n: {}, centres_mm: {centres:?} }}", self.n)
    }
}

impl Patchwork {
    /// The patchwork H of the bent collimator `c` for scenes at distance `d` on an N-pixel
    /// grid of pixel side `delta` (mm); `None` when `c` is flat.
    pub fn new(
        c: &Collimator,
        d: f64,
        delta: f64,
        n: usize,
    ) -> Result<Option<Patchwork>, CameraError> {
        let Some(bent) = BentApertures::of(c) else {
            return Ok(None);
        };
        super::operator::check_distance(c, d).map_err(CameraError::from)?;
        if (d + bent.radius()).abs() < 1e-9 {
            return Err(CameraError::from(crate::model::InputError::new(
                "--distances",
                crate::units::format_length(d),
                "an emitter at the centre of curvature of a concave plate sees every hole edge-on",
            )));
        }
        let side = n as f64 * delta;
        let b = crate::optics::blur_diameter(c.alpha_deg.to_radians(), d);
        let s = 16usize.max((32.0 * delta / b).ceil() as usize).min(64);
        let zones = (0..ZONES)
            .map(|z| {
                let x = ((z as f64 + 0.5) / ZONES as f64 - 0.5) * side;
                let fp = bent.point(x, d);
                let reach = (fp.support_u_from_mm - x)
                    .abs()
                    .max((fp.support_u_to_mm - x).abs())
                    .max(fp.support_v_mm / 2.0);
                let radius = (reach / delta).ceil() as usize + 1;
                let nf = 2 * (radius + 1) * s;
                let step = delta / s as f64;
                let half = nf as f64 / 2.0;
                let mut fine = vec![0.0; nf * nf];
                fine.par_chunks_mut(nf).enumerate().for_each(|(j, row)| {
                    let v = (half - j as f64 - 0.5) * step;
                    for (i, k) in row.iter_mut().enumerate() {
                        let u = (i as f64 + 0.5 - half) * step;
                        *k = bent.at([x, 0.0, d], x + u, v).1 * delta * delta;
                    }
                });
                let kernel = integrate(&fine, radius, s);
                let mask: Vec<f64> = (0..n * n)
                    .map(|k| {
                        let col = k % n;
                        let zone = ((col as f64 + 0.5) * ZONES as f64 / n as f64) as usize;
                        f64::from(u8::from(zone.min(ZONES - 1) == z))
                    })
                    .collect();
                Zone {
                    centre_mm: x,
                    mask,
                    conv: Convolver::new(&kernel, n),
                    conv_t: Convolver::new(&kernel.flipped(), n),
                    kernel,
                }
            })
            .collect();
        Ok(Some(Patchwork { n, zones }))
    }

    /// The middle band's kernel (centred on the apex).
    pub fn apex_kernel(&self) -> &Kernel {
        &self.zones[ZONES / 2].kernel
    }

    /// The approximation, stated for `camera.json`.
    pub fn approximation(&self) -> String {
        let centres: Vec<String> = self
            .zones
            .iter()
            .map(|z| crate::units::format_length(z.centre_mm))
            .collect();
        format!(
            "bent plate: H is a locally shift-invariant patchwork of {ZONES} bands along the bend; a scene pixel in a band is blurred by the exact field-dependent PSF of an emitter at the band's centre (x = {}), so the PSF's change within one band is neglected",
            centres.join(", ")
        )
    }

    /// H·p for an N² image.
    pub fn apply(&self, p: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; p.len()];
        for z in &self.zones {
            let masked: Vec<f64> = p.iter().zip(&z.mask).map(|(a, m)| a * m).collect();
            for (o, v) in out.iter_mut().zip(z.conv.apply(&masked)) {
                *o += v;
            }
        }
        out
    }

    /// Hᵀ·q for an N² image.
    pub fn apply_t(&self, q: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; q.len()];
        for z in &self.zones {
            for ((o, v), m) in out.iter_mut().zip(z.conv_t.apply(q)).zip(&z.mask) {
                *o += v * m;
            }
        }
        out
    }

    /// Hᵀ applied to every column of an m × m matrix (m = N²) in place, in parallel.
    pub fn apply_t_columns(&self, m: &mut Mat<f64>) {
        let nn = self.n * self.n;
        let cols = m.ncols();
        let pairs: Vec<(usize, Vec<f64>, Vec<f64>)> = (0..cols.div_ceil(2))
            .into_par_iter()
            .map(|p| {
                let (ja, jb) = (2 * p, 2 * p + 1);
                let zeros = vec![0.0; nn];
                let a = m.col_as_slice(ja);
                let b = if jb < cols {
                    m.col_as_slice(jb)
                } else {
                    &zeros
                };
                let (mut oa, mut ob) = (vec![0.0; nn], vec![0.0; nn]);
                let (mut ta, mut tb) = (vec![0.0; nn], vec![0.0; nn]);
                for z in &self.zones {
                    z.conv_t.apply_pair(a, b, &mut ta, &mut tb);
                    for k in 0..nn {
                        oa[k] += ta[k] * z.mask[k];
                        ob[k] += tb[k] * z.mask[k];
                    }
                }
                (p, oa, ob)
            })
            .collect();
        for (p, oa, ob) in pairs {
            m.col_as_slice_mut(2 * p).copy_from_slice(&oa);
            if 2 * p + 1 < cols {
                m.col_as_slice_mut(2 * p + 1).copy_from_slice(&ob);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype's lattice (H 6 mm, pitch 1.6 mm, wall 0.8 mm, flat α = 2·atan(a/H)) on a
    /// 60 mm square plate, bent to radius `r`.
    fn bent(r: f64) -> Collimator {
        let outline = crate::model::Outline::Rectangle {
            width: 60.0,
            depth: 60.0,
        };
        Collimator {
            height: 6.0,
            pitch: 1.6,
            wall: 0.8,
            alpha_deg: 2.0 * (0.8f64 / 6.0).atan().to_degrees(),
            lattice: crate::model::Lattice::Square,
            border: crate::model::default_border(&outline),
            outline,
            bend_radius: Some(r),
        }
    }

    #[test]
    fn transpose_is_adjoint_and_flat_has_none() {
        let (n, delta) = (10, 2.0);
        let pw = Patchwork::new(&bent(60.0), 30.0, delta, n)
            .unwrap()
            .unwrap();
        let x: Vec<f64> = (0..n * n).map(|i| (i as f64 * 0.7).sin()).collect();
        let y: Vec<f64> = (0..n * n).map(|i| (i as f64 * 1.3).cos()).collect();
        let a: f64 = pw.apply(&x).iter().zip(&y).map(|(a, b)| a * b).sum();
        let c: f64 = x.iter().zip(&pw.apply_t(&y)).map(|(a, b)| a * b).sum();
        assert!((a - c).abs() < 1e-12 * a.abs().max(1.0), "{a} vs {c}");
        // Columns: Hᵀ applied column by column equals apply_t.
        let mut m = Mat::<f64>::zeros(n * n, 3);
        for k in 0..n * n {
            m[(k, 0)] = y[k];
            m[(k, 2)] = x[k];
        }
        pw.apply_t_columns(&mut m);
        let (ty, tx) = (pw.apply_t(&y), pw.apply_t(&x));
        for k in 0..n * n {
            assert!((m[(k, 0)] - ty[k]).abs() < 1e-12);
            assert!(m[(k, 1)].abs() < 1e-15);
            assert!((m[(k, 2)] - tx[k]).abs() < 1e-12);
        }
        let mut flat = bent(60.0);
        flat.bend_radius = None;
        assert!(Patchwork::new(&flat, 30.0, delta, n).unwrap().is_none());
    }

    #[test]
    fn edge_bands_see_a_displaced_psf() {
        // Convex r = 60 mm, d = 30 mm: the hole aimed at an emitter at x sits at
        // r·atan(x/(d + r)) < x, so an edge band's kernel is centred towards the apex, the
        // apex band's on the scene pixel.
        let (n, delta) = (20, 3.0);
        let pw = Patchwork::new(&bent(60.0), 30.0, delta, n)
            .unwrap()
            .unwrap();
        let centroid = |k: &Kernel| {
            let r = k.radius as isize;
            let (mut s, mut w) = (0.0, 0.0);
            for v in -r..=r {
                for u in -r..=r {
                    s += u as f64 * k.at(u, v);
                    w += k.at(u, v);
                }
            }
            s / w
        };
        assert!(centroid(pw.apex_kernel()).abs() < 1e-9);
        let edge = &pw.zones[ZONES - 1];
        let x = edge.centre_mm;
        let shift = (60.0 * (x / 90.0).atan() - x) / delta;
        let c = centroid(&edge.kernel);
        assert!(c < -0.5 && (c - shift).abs() < 0.5, "{c} vs {shift}");
    }
}
