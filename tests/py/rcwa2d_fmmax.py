"""Independent 2-D RCWA reference: fmmax (PyPI, JAX) on a square lattice of square holes.

Reads a JSON list of cases on stdin, each {pitch_um, hole_um, height_um, wavelength_um, n,
kappa, theta_deg, terms, formulation ("fft" | "jones_direct" | "pol" | "normal"...),
truncation ("circular" | "parallelogramic")}, prints a JSON list of {Ts, Tp, T0s, T0p, Rs, Rp}:
transmitted / reflected power over all propagating orders and the 0th order, per incident
power, for s (E along y) and p (E in the x–z plane of incidence) incidence.

fmmax's vector formulations (Jones, normal-vector fields) handle the field components normal
to the hole walls, so they converge at index contrast; "fft" is the plain Laurent rule.
The incident polarisation is read off the fields of fmmax's own ambient eigenmodes (the one
with E_y at the 0th order is s), not assumed.
"""

import json
import sys

import jax

jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import fmmax  # noqa: E402


def powers(amb, plate, height, nt):
    """{Ts, Tp, T0s, T0p, Rs, Rp, terms} of one plate of `height` between two ambient layers
    (fmmax's solved eigenmodes), s told from p by the ambient modes' own fields."""
    s = fmmax.stack_s_matrix([amb, plate, amb], [jnp.asarray(0.0), jnp.asarray(height), jnp.asarray(0.0)])
    a0 = jnp.zeros((2 * nt, 2), dtype=complex).at[0, 0].set(1.0).at[nt, 1].set(1.0)
    zero = jnp.zeros_like(a0)
    (ex, ey, _), _ = fmmax.fields_from_wave_amplitudes(a0, zero, amb)
    s_col = 0 if abs(ey[0, 0]) > abs(ex[0, 0]) else 1
    inc, _ = fmmax.amplitude_poynting_flux(a0, zero, amb)
    inc = np.asarray(jnp.sum(inc, axis=0))
    t_amp = s.s11 @ a0
    r_amp = s.s21 @ a0
    tf, _ = fmmax.amplitude_poynting_flux(t_amp, jnp.zeros_like(t_amp), amb)
    _, rf = fmmax.amplitude_poynting_flux(jnp.zeros_like(r_amp), r_amp, amb)
    tf, rf = np.asarray(tf), np.asarray(rf)
    # Propagating orders only carry flux; evanescent ones give zero.
    t_tot = np.sum(tf, axis=0) / inc
    t0 = (tf[0] + tf[nt]) / inc
    r_tot = -np.sum(rf, axis=0) / inc
    p_col = 1 - s_col
    return {
        "Ts": float(t_tot[s_col]),
        "Tp": float(t_tot[p_col]),
        "T0s": float(t0[s_col]),
        "T0p": float(t0[p_col]),
        "Rs": float(r_tot[s_col]),
        "Rp": float(r_tot[p_col]),
        "terms": int(nt),
    }


def solve(c):
    pitch = c["pitch_um"]
    lattice = fmmax.LatticeVectors(u=pitch * fmmax.X, v=pitch * fmmax.Y)
    truncation = {
        "circular": fmmax.Truncation.CIRCULAR,
        "parallelogramic": fmmax.Truncation.PARALLELOGRAMIC,
    }[c.get("truncation", "circular")]
    expansion = fmmax.generate_expansion(lattice, c["terms"], truncation)
    wl = jnp.asarray(c["wavelength_um"])
    theta = np.radians(c["theta_deg"])
    kin = fmmax.plane_wave_in_plane_wavevector(
        wl, jnp.asarray(theta), jnp.asarray(0.0), jnp.asarray(1.0 + 0j)
    )
    amb = fmmax.eigensolve_isotropic_media(
        wl, kin, lattice, jnp.asarray([[1.0 + 0j]]), expansion
    )
    grid = c.get("grid", 400)
    x = (np.arange(grid) + 0.5) / grid * pitch - pitch / 2
    hole = (np.abs(x)[:, None] < c["hole_um"] / 2) & (np.abs(x)[None, :] < c["hole_um"] / 2)
    wall = complex(c["n"], c["kappa"]) ** 2
    eps = jnp.asarray(np.where(hole, 1.0 + 0j, wall))
    formulation = fmmax.Formulation(c.get("formulation", "jones_direct"))
    plate = fmmax.eigensolve_isotropic_media(
        wl, kin, lattice, eps, expansion, formulation=formulation
    )
    return powers(amb, plate, c["height_um"], expansion.num_terms)


if __name__ == "__main__":
    print(json.dumps([solve(c) for c in json.load(sys.stdin)]))
