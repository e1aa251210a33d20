"""Independent 1-D RCWA reference: grcwa (PyPI) on a lamellar slit lattice.

Reads a JSON list of cases on stdin, each {pitch_um, hole_um, height_um, wavelength_um, n, kappa,
theta_deg, pol ("s"|"p"), orders}, prints a JSON list of {T, T0, R}. The slit lattice is a 2-D
grcwa lattice whose y period is so short that every y order is deeply evanescent and circular
truncation keeps only the x orders: a 1-D grating. grcwa uses the plain Laurent rule, so it
is a code check at equal truncation and a converged reference only with many orders.
"""

import json
import sys

import grcwa
import numpy as np

grcwa.set_backend("numpy")


def solve(c):
    lx = c["pitch_um"]
    m = (c["orders"] - 1) // 2
    ly = lx / (4.0 * (m + 2))
    freq = 1.0 / c["wavelength_um"]
    theta = np.radians(c["theta_deg"])
    obj = grcwa.obj(c["orders"], [lx, 0.0], [0.0, ly], freq, theta, 0.0, verbose=0)
    obj.Add_LayerUniform(1.0, 1.0)
    nx = 4000
    obj.Add_LayerGrid(c["height_um"], nx, 1)
    obj.Add_LayerUniform(1.0, 1.0)
    obj.Init_Setup(Gmethod=0)
    g = obj.G
    if np.any(g[:, 1] != 0):
        raise SystemExit("grcwa kept a y order: not a 1-D lattice")
    if c["pol"] == "p":
        obj.MakeExcitationPlanewave(1.0, 0.0, 0.0, 0.0, order=0)
    else:
        obj.MakeExcitationPlanewave(0.0, 0.0, 1.0, 0.0, order=0)
    x = (np.arange(nx) + 0.5) / nx * lx
    x = np.where(x > lx / 2, x - lx, x)
    wall = complex(c["n"], c["kappa"]) ** 2
    eps = np.where(np.abs(x) < c["hole_um"] / 2, 1.0 + 0j, wall)
    obj.GridLayer_geteps(eps.reshape(nx, 1))
    r, t = obj.RT_Solve(normalize=1)
    ri, ti = obj.RT_Solve(normalize=1, byorder=1)
    k0 = int(np.argmin(np.abs(g[:, 0]) + np.abs(g[:, 1])))
    return {"T": float(np.real(t)), "T0": float(np.real(ti[k0])), "R": float(np.real(r))}


print(json.dumps([solve(c) for c in json.load(sys.stdin)]))
