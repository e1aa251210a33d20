"""2-D RCWA code check: grcwa (PyPI) on a square lattice of square holes at equal truncation.

Reads a JSON list of cases on stdin, each {pitch_um, hole_um, height_um, wavelength_um, n, kappa,
theta_deg, orders_axis}, prints a JSON list of {Ts, Tp, T0s, T0p, Rs, Rp}. grcwa's
parallelogramic truncation (Gmethod=1) keeps the same (2M + 1)² orders as soller's rectangular
one; grcwa factorises ε by the plain Laurent rule, so it is compared with soller's Laurent mode
(a code check of the eigenmodes, the S-matrix and the order powers, not a converged reference).
"""

import json
import sys

import grcwa
import numpy as np

grcwa.set_backend("numpy")


def solve(c):
    p = c["pitch_um"]
    n_axis = c["orders_axis"]
    freq = 1.0 / c["wavelength_um"]
    theta = np.radians(c["theta_deg"])
    nx = c.get("grid", 800)
    x = (np.arange(nx) + 0.5) / nx * p - p / 2
    a = c["hole_um"] / 2
    hole = (np.abs(x)[:, None] < a) & (np.abs(x)[None, :] < a)
    wall = complex(c["n"], c["kappa"]) ** 2
    eps = np.where(hole, 1.0 + 0j, wall)
    out = {}
    for pol in ("s", "p"):
        obj = grcwa.obj(n_axis * n_axis, [p, 0.0], [0.0, p], freq, theta, 0.0, verbose=0)
        obj.Add_LayerUniform(1.0, 1.0)
        obj.Add_LayerGrid(c["height_um"], nx, nx)
        obj.Add_LayerUniform(1.0, 1.0)
        obj.Init_Setup(Gmethod=1)
        if obj.nG != n_axis * n_axis:
            raise SystemExit(f"grcwa kept {obj.nG} orders, not {n_axis}²")
        if pol == "p":
            obj.MakeExcitationPlanewave(1.0, 0.0, 0.0, 0.0, order=0)
        else:
            obj.MakeExcitationPlanewave(0.0, 0.0, 1.0, 0.0, order=0)
        obj.GridLayer_geteps(eps.flatten())
        r, t = obj.RT_Solve(normalize=1)
        _, ti = obj.RT_Solve(normalize=1, byorder=1)
        g = obj.G
        k0 = int(np.argmin(np.abs(g[:, 0]) + np.abs(g[:, 1])))
        out["T" + pol] = float(np.real(t))
        out["T0" + pol] = float(np.real(ti[k0]))
        out["R" + pol] = float(np.real(r))
    return out


print(json.dumps([solve(c) for c in json.load(sys.stdin)]))
