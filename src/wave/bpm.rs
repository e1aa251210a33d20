//! One run of the split-step angular-spectrum beam propagation through a hole.
//!
//! # Design
//!
//! [`propagate_with`] builds the half and full medium screens (wall phase and absorption,
//! the quadratic absorbing layer at the grid edges) and the exact diffraction propagator
//! once, then applies half medium, diffraction, half medium (Strang splitting) per step with
//! rustfft. The exit power is the flux the aperture field radiates, from its zero-padded
//! spectrum; T is that over the plane wave's flux through the entrance (see the `wave`
//! module doc for the model).

use std::f64::consts::PI;

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

use super::grid::smooth_size;
use super::{Grid, Hole, WaveError};

/// Checks an incidence angle: finite and |θ| < 90°.
pub fn check_angle(theta_rad: f64) -> Result<f64, WaveError> {
    if theta_rad.is_finite() && theta_rad.abs() < PI / 2.0 {
        Ok(theta_rad)
    } else {
        Err(WaveError::input(
            "angle",
            format!("{} deg", theta_rad.to_degrees()),
            "must be finite and |θ| < 90°",
        ))
    }
}

/// The outcome of one propagation.
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    /// T = exit power / incident power.
    pub transmission: f64,
    /// Plane-wave flux through the entrance aperture, a·cos θ (unit amplitude).
    pub incident_power: f64,
    /// Flux radiated by the exit aperture.
    pub exit_power: f64,
    /// Propagating power (|kx| < k₀) of the whole grid at the entrance, Σ|Û|²·dx/N.
    pub grid_power_entrance: f64,
    /// The same at the exit (before truncation to the aperture).
    pub grid_power_exit: f64,
    /// The field in the exit aperture, one sample per hole cell.
    pub exit_field: Vec<Complex64>,
    /// x of each exit-field sample, mm.
    pub exit_x: Vec<f64>,
    /// Cell width, mm.
    pub dx: f64,
    /// Vacuum wavenumber k₀, 1/mm.
    pub k0: f64,
}

impl Propagation {
    /// Far-field radiant intensity of the exit aperture at angle φ (radians from the axis),
    /// power per radian: k₀·cos²φ·|Û(k₀ sin φ)|²/(2π), Û the aperture field's Fourier
    /// transform. Integrates over φ ∈ (−90°, 90°) to [`Propagation::exit_power`].
    pub fn far_field(&self, phi_rad: f64) -> f64 {
        let kx = self.k0 * phi_rad.sin();
        let mut s = Complex64::new(0.0, 0.0);
        for (u, &x) in self.exit_field.iter().zip(&self.exit_x) {
            s += u * Complex64::from_polar(1.0, -kx * x);
        }
        let s = s * self.dx;
        self.k0 * phi_rad.cos().powi(2) * s.norm_sqr() / (2.0 * PI)
    }
}

/// Propagates a unit plane wave at incidence `theta_rad` through `hole` on `grid` (one
/// BPM run). See the module doc for the model and the definition of T.
pub fn propagate(hole: &Hole, grid: &Grid, theta_rad: f64) -> Result<Propagation, WaveError> {
    propagate_with(hole, grid, theta_rad, true)
}

/// [`propagate`] with the absorbing boundary optionally off (for conservation checks).
pub fn propagate_with(
    hole: &Hole,
    grid: &Grid,
    theta_rad: f64,
    absorbing_boundary: bool,
) -> Result<Propagation, WaveError> {
    let theta = check_angle(theta_rad)?;
    let n = grid.points;
    let k0 = 2.0 * PI / hole.wavelength;
    let dz = grid.dz;
    let dx = grid.dx;
    let range = grid.hole_range();
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(n);
    let mut scratch = vec![
        Complex64::new(0.0, 0.0);
        fwd.get_inplace_scratch_len()
            .max(inv.get_inplace_scratch_len())
    ];

    // Half medium step per cell: wall phase and absorption, absorbing layer at the edges.
    let w = hole.wall;
    let wall_half = Complex64::from_polar(
        (-k0 * w.kappa * dz / 2.0).exp(),
        k0 * (w.n - 1.0) * dz / 2.0,
    );
    let layer = grid.absorber_cells as f64 * dx;
    let sigma_max = if layer > 0.0 { 45.0 / layer } else { 0.0 };
    let half: Vec<Complex64> = (0..n)
        .map(|j| {
            if range.contains(&j) {
                return Complex64::new(1.0, 0.0);
            }
            let mut h = wall_half;
            if absorbing_boundary {
                let depth = if j < grid.absorber_cells {
                    (grid.absorber_cells - j) as f64 - 0.5
                } else if j >= n - grid.absorber_cells {
                    (j - (n - grid.absorber_cells)) as f64 + 0.5
                } else {
                    0.0
                };
                if depth > 0.0 {
                    let s = depth / grid.absorber_cells as f64;
                    h *= (-sigma_max * s * s * dz / 2.0).exp();
                }
            }
            h
        })
        .collect();
    let full: Vec<Complex64> = half.iter().map(|h| h * h).collect();
    // Diffraction step, with the 1/N of the inverse FFT folded in.
    let inv_n = 1.0 / n as f64;
    let prop: Vec<Complex64> = (0..n)
        .map(|k| {
            let kx = Grid::kx(k, n, dx);
            let q = k0 * k0 - kx * kx;
            if q >= 0.0 {
                Complex64::from_polar(inv_n, (q.sqrt() - k0) * dz)
            } else {
                Complex64::new(inv_n * (-(-q).sqrt() * dz).exp(), 0.0)
            }
        })
        .collect();

    let kx0 = k0 * theta.sin();
    let mut u: Vec<Complex64> = (0..n)
        .map(|j| {
            if range.contains(&j) {
                Complex64::from_polar(1.0, kx0 * grid.x(j))
            } else {
                Complex64::new(0.0, 0.0)
            }
        })
        .collect();
    let propagating_power = |v: &[Complex64], scratch: &mut [Complex64]| -> f64 {
        let mut s = v.to_vec();
        fwd.process_with_scratch(&mut s, scratch);
        (0..n)
            .filter(|&k| Grid::kx(k, n, dx).abs() < k0)
            .map(|k| s[k].norm_sqr())
            .sum::<f64>()
            * dx
            / n as f64
    };
    let grid_power_entrance = propagating_power(&u, &mut scratch);

    for (v, h) in u.iter_mut().zip(&half) {
        *v *= h;
    }
    for step in 0..grid.steps {
        fwd.process_with_scratch(&mut u, &mut scratch);
        for (v, p) in u.iter_mut().zip(&prop) {
            *v *= p;
        }
        inv.process_with_scratch(&mut u, &mut scratch);
        let screen = if step + 1 == grid.steps { &half } else { &full };
        for (v, h) in u.iter_mut().zip(screen) {
            *v *= h;
        }
    }
    let grid_power_exit = propagating_power(&u, &mut scratch);

    // Exit aperture: zero-padded spectrum of the aperture field, flux of the propagating part.
    let exit_field: Vec<Complex64> = u[range.clone()].to_vec();
    let exit_x: Vec<f64> = range.clone().map(|j| grid.x(j)).collect();
    let m = smooth_size(4 * n);
    let mut padded = vec![Complex64::new(0.0, 0.0); m];
    padded[..exit_field.len()].copy_from_slice(&exit_field);
    let fwd_m = planner.plan_fft_forward(m);
    let mut scratch_m = vec![Complex64::new(0.0, 0.0); fwd_m.get_inplace_scratch_len()];
    fwd_m.process_with_scratch(&mut padded, &mut scratch_m);
    let exit_power = (0..m)
        .map(|k| {
            let kx = Grid::kx(k, m, dx);
            let q = 1.0 - (kx / k0).powi(2);
            if q > 0.0 {
                padded[k].norm_sqr() * q.sqrt()
            } else {
                0.0
            }
        })
        .sum::<f64>()
        * dx
        / m as f64;
    let incident_power = grid.hole_cells as f64 * dx * theta.cos();
    let transmission = exit_power / incident_power;
    if !transmission.is_finite() {
        return Err(WaveError::NotFinite {
            what: "transmission".into(),
        });
    }
    Ok(Propagation {
        transmission,
        incident_power,
        exit_power,
        grid_power_entrance,
        grid_power_exit,
        exit_field,
        exit_x,
        dx,
        k0,
    })
}
