#!/usr/bin/env python3
"""A stand-in for `soller build`, made with manifold3d and trimesh only.

    make_reference_plate.py DESIGN.json --out DIR [--omit-hole] [--glb-in-mm] [--glb-z-up]

Writes DIR/collimator.stl (binary, mm, z up), DIR/collimator.glb (metres, +Y up),
DIR/design.json and DIR/summary.json in the layout `soller build` promises, so that
validate_mesh.py can be proven on a known-good plate (and, with the flags, on known-bad ones):

  --omit-hole   leave out the hole nearest the origin; the summary is consistent with the mesh,
                so only an independent placement check can catch it
  --glb-in-mm   write the GLB in millimetres instead of metres
  --glb-z-up    write the GLB without the z-up -> +Y-up rotation

Placement: the holes are the lattice sites whose hole lies wholly inside the outline shrunk by
the border. Square lattice: centred, centres at (i - (n-1)/2) w per axis for a rectangle and
at i w for a circle. Hexagonal: rows along x (flats facing +-x), a site at the origin.
A circle outline is the inscribed polygon with N = ceil(pi / acos(1 - tol/R)) sides.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from validate_mesh import Design  # noqa: E402  (only the unit parser; placement is redone here)


def hole_polygon(des: Design, cx: float, cy: float):
    a = float(des.a)
    if des.lattice == "square":
        h = a / 2
        return [(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)]
    r = a / math.sqrt(3)
    return [(cx + r * math.cos(math.radians(30 + 60 * k)), cy + r * math.sin(math.radians(30 + 60 * k)))
            for k in range(6)]


def fits(des: Design, poly, outline_r=None) -> bool:
    b = float(des.b)
    if des.outline == "rectangle":
        hx, hy = float(des.W) / 2 - b, float(des.D) / 2 - b
        return all(abs(x) <= hx and abs(y) <= hy for x, y in poly)
    return all(math.hypot(x, y) <= outline_r - b for x, y in poly)


def centres(des: Design, outline_r=None):
    w = float(des.w)
    ext = float(max(des.W, des.D))
    n = int(math.ceil(ext / w)) + 2
    out = []
    if des.lattice == "square" and des.outline == "rectangle":
        nx, ny = des.exact_count_rect_square()
        for i in range(nx):
            for j in range(ny):
                out.append(((i - (nx - 1) / 2) * w, (j - (ny - 1) / 2) * w))
        return out
    for j in range(-2 * n, 2 * n + 1):
        for i in range(-n, n + 1):
            if des.lattice == "square":
                c = (i * w, j * w)
            else:
                c = ((i + (j % 2) / 2) * w, j * w * math.sqrt(3) / 2)
            if fits(des, hole_polygon(des, *c), outline_r):
                out.append(c)
    return out


def build(des: Design, omit_hole: bool):
    import manifold3d as m3

    H = float(des.H)
    if des.outline == "rectangle":
        outer = m3.CrossSection.square((float(des.W), float(des.D)), center=True)
        outline_area = float(des.W * des.D)
        r_eff = None
    else:
        R, tol = float(des.R), float(des.tol)
        N = math.ceil(math.pi / math.acos(1 - tol / R))
        pts = [(R * math.cos(2 * math.pi * k / N), R * math.sin(2 * math.pi * k / N)) for k in range(N)]
        outer = m3.CrossSection([pts])
        outline_area = outer.area()
        r_eff = R * math.cos(math.pi / N)  # fit in the polygon: use its inscribed circle
    cs = centres(des, r_eff)
    if omit_hole and cs:
        cs.sort(key=lambda c: math.hypot(*c))
        cs = cs[1:]
    if cs:
        holes = m3.CrossSection([hole_polygon(des, *c) for c in cs])
        section = outer - holes
    else:
        section = outer
    # simplify(): manifold's triangulator leaves zero-area triangles between collinear hole
    # corners; simplify() swaps those edges away (same triangle count, same geometry).
    solid = m3.Manifold.extrude(section, H).simplify()
    mesh = solid.to_mesh()
    v = np.asarray(mesh.vert_properties)[:, :3].astype(np.float64)
    f = np.asarray(mesh.tri_verts).astype(np.int64)
    return v, f, len(cs), outline_area, solid


def main(argv=None) -> int:
    import trimesh

    ap = argparse.ArgumentParser()
    ap.add_argument("design", type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--omit-hole", action="store_true")
    ap.add_argument("--glb-in-mm", action="store_true")
    ap.add_argument("--glb-z-up", action="store_true")
    args = ap.parse_args(argv)
    raw = json.loads(args.design.read_text())
    des = Design(raw)
    v, f, n, outline_area, solid = build(des, args.omit_hole)
    args.out.mkdir(parents=True, exist_ok=True)

    stl = args.out / "collimator.stl"
    trimesh.Trimesh(vertices=v, faces=f, process=False).export(str(stl), file_type="stl")
    g = v if args.glb_z_up else np.stack([v[:, 0], v[:, 2], -v[:, 1]], 1)
    g = g if args.glb_in_mm else g / 1000.0
    glb = args.out / "collimator.glb"
    glb.write_bytes(trimesh.Trimesh(vertices=g, faces=f, process=False).export(file_type="glb"))
    (args.out / "design.json").write_text(json.dumps(raw, indent=2))

    files = []
    for p in (stl, glb):
        data = p.read_bytes()
        files.append({"path": p.name, "bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()})
    summary = {
        "holes": n,
        "triangles": int(len(f)),
        "vertices": int(len(v)),
        "genus": n,
        "volume_mm3": float(solid.volume()),
        "analytic_volume_mm3": (outline_area - n * des.hole_area) * float(des.H),
        "bbox_mm": [v.min(axis=0).tolist(), v.max(axis=0).tolist()],
        "files": files,
        "optics": {},
        "generator": "tests/py/make_reference_plate.py (manifold3d)",
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps({"out": str(args.out), "holes": n, "triangles": len(f)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
