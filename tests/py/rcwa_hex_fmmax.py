"""Independent 2-D RCWA reference: fmmax (PyPI, JAX) on a hexagonal (triangular) lattice of
hexagonal holes, flats facing the neighbours (the honeycomb).

Reads a JSON list of cases on stdin, each {pitch_um, hole_um, height_um, wavelength_um, n,
kappa, theta_deg, terms, formulation ("fft" | "jones_direct" | "jones" | "normal" | "pol"),
grid, supersample}, prints a JSON list of {Ts, Tp, T0s, T0p, Rs, Rp, terms}: transmitted /
reflected power over all propagating orders and the 0th order, per incident power, for s (E
along y) and p (E in the x-z plane of incidence) incidence.

Geometry (as src/geometry/lattice.rs and src/wave/rcwa_hex.rs): lattice vectors
u = pitch·(1, 0), v = pitch·(1/2, √3/2); the hole is a regular hexagon of across-flats width
`hole_um` centred on the lattice points, flats facing ±x (vertices at 30° + 60°·k). The plane
of incidence is x-z, tilted towards u. The permittivity grid samples the unit cell along u
and v (fmmax's convention), each pixel the mean of `supersample`² sub-samples (area-weighted
ε), so the skewed staircase of the hexagon's edges is smoothed.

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

from rcwa2d_fmmax import powers  # noqa: E402  (the S-matrix and the order powers)


def hole_fraction(pitch, hole, grid, ss):
    """Fraction of each pixel of the (u, v) grid inside a hexagonal hole."""
    u = np.array([pitch, 0.0])
    v = np.array([pitch / 2, pitch * np.sqrt(3) / 2])
    f = (np.arange(grid * ss) + 0.5) / (grid * ss)
    a, b = np.meshgrid(f, f, indexing="ij")
    x = a * u[0] + b * v[0]
    y = a * u[1] + b * v[1]
    inside = np.zeros_like(x, dtype=bool)
    normals = [(np.cos(t), np.sin(t)) for t in np.radians([0.0, 60.0, 120.0])]
    for i in (-1, 0, 1, 2):
        for j in (-1, 0, 1, 2):
            px = x - (i * u[0] + j * v[0])
            py = y - (i * u[1] + j * v[1])
            ok = np.ones_like(inside)
            for nx, ny in normals:
                ok &= np.abs(px * nx + py * ny) < hole / 2
            inside |= ok
    return inside.reshape(grid, ss, grid, ss).mean(axis=(1, 3))


def solve(c):
    pitch = c["pitch_um"]
    lattice = fmmax.LatticeVectors(
        u=jnp.asarray([pitch, 0.0]), v=jnp.asarray([pitch / 2, pitch * np.sqrt(3) / 2])
    )
    expansion = fmmax.generate_expansion(lattice, c["terms"], fmmax.Truncation.CIRCULAR)
    wl = jnp.asarray(c["wavelength_um"])
    theta = np.radians(c["theta_deg"])
    kin = fmmax.plane_wave_in_plane_wavevector(
        wl, jnp.asarray(theta), jnp.asarray(0.0), jnp.asarray(1.0 + 0j)
    )
    amb = fmmax.eigensolve_isotropic_media(
        wl, kin, lattice, jnp.asarray([[1.0 + 0j]]), expansion
    )
    frac = hole_fraction(pitch, c["hole_um"], c.get("grid", 400), c.get("supersample", 4))
    wall = complex(c["n"], c["kappa"]) ** 2
    eps = jnp.asarray(frac * 1.0 + (1.0 - frac) * wall)
    formulation = fmmax.Formulation(c.get("formulation", "jones_direct"))
    plate = fmmax.eigensolve_isotropic_media(
        wl, kin, lattice, eps, expansion, formulation=formulation
    )
    return powers(amb, plate, c["height_um"], expansion.num_terms)


print(json.dumps([solve(c) for c in json.load(sys.stdin)]))
