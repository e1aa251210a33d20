#!/usr/bin/env python3
"""The manifold3d half of the soller-vs-manifold benchmark (see benches/compare.sh).

    manifold_compare.py DESIGN.json --out DIR [--route strips|direct] [--no-glb]

Builds the plate of a rectangle + square-lattice design file with manifold3d's CSG, the way a
script author would, exports it with trimesh, writes DIR/summary.json in soller's layout (so
tests/py/validate_mesh.py can check it) and prints one JSON line of timings.

Routes (measured on the 2-core machine this project runs on):
  direct  CrossSection(outer + every hole contour) -> extrude. One face with n^2 holes:
          manifold's triangulator goes superlinear in the hole count (50 x 50: 1.1 s,
          200 x 200: 140 s, 0.6 GB peak RSS).
  strips  (default, the fastest found) cut the plate along the lines through the hole
          centres into n + 1 comb-shaped strips that have no holes; the
          strips are joined by one batch union (Manifold.batch_boolean Add). 200 x 200: 23 s
          to a mesh, 25 s with STL + GLB export, 1.7 GB peak RSS.
          The strips must be built in place: translating one interior strip leaves ulp-wide
          slivers between neighbours and the union comes out wrong (validate_mesh.py caught
          genus 2449 instead of 2500 at 50 x 50).
  Also tried and rejected: a 3D box minus the composed hole prisms (27 s at 100 x 100, the
  boolean re-triangulates the top face with all holes); a union of 40 000 touching cells
  (wrong result: genus 1, coplanar touching faces are not merged).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "py"))
from validate_mesh import Design  # noqa: E402  (unit parsing only)


class Clock:
    def __init__(self):
        self.t = {}

    def __call__(self, name, f):
        t0 = time.perf_counter()
        r = f()
        self.t[name] = round(time.perf_counter() - t0, 3)
        print(f"manifold_compare: {name:10s} {self.t[name]:9.3f} s", file=sys.stderr, flush=True)
        return r


def rect(x0, y0, x1, y1):
    return np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], dtype=np.float64)


def build_direct(m3, L_x, L_y, xs, ys, h, H, clock):
    polys = [rect(-L_x / 2, -L_y / 2, L_x / 2, L_y / 2)]
    polys += [rect(x - h, y - h, x + h, y + h)[::-1] for x in xs for y in ys]  # holes clockwise
    section = clock("section", lambda: m3.CrossSection(polys, m3.FillRule.Positive))
    return clock("extrude", lambda: m3.Manifold.extrude(section, H))


def build_strips(m3, L_x, L_y, xs, ys, h, H, clock):
    def comb(y0, y1, bottom, top):
        """Strip y0..y1 minus the halves of the holes centred on its edges. Absolute
        coordinates, so neighbouring strips share bit-identical edges (translating one strip
        instead leaves ulp-wide slivers that break the union)."""
        notches = []
        if bottom:
            notches += [rect(x - h, y0, x + h, y0 + h) for x in xs]
        if top:
            notches += [rect(x - h, y1 - h, x + h, y1) for x in xs]
        cs = m3.CrossSection([rect(-L_x / 2, y0, L_x / 2, y1)])
        if notches:
            cs = cs - m3.CrossSection(notches)
        return m3.Manifold.extrude(cs, H)

    def strips():
        cuts = [-L_y / 2] + list(ys) + [L_y / 2]
        k = len(cuts) - 1
        return [comb(cuts[i], cuts[i + 1], i > 0, i < k - 1) for i in range(k)]

    parts = clock("strips", strips)
    return clock("union", lambda: m3.Manifold.batch_boolean(parts, m3.OpType.Add))


def main(argv=None) -> int:
    import manifold3d as m3
    import trimesh

    ap = argparse.ArgumentParser()
    ap.add_argument("design", type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--route", choices=("strips", "direct"), default="strips")
    ap.add_argument("--no-glb", action="store_true")
    args = ap.parse_args(argv)
    raw = json.loads(args.design.read_text())
    des = Design(raw)
    if des.outline != "rectangle" or des.lattice != "square":
        sys.exit("manifold_compare: only rectangle + square lattice designs")
    nx, ny = des.exact_count_rect_square()
    w, h, H = float(des.w), float(des.a) / 2, float(des.H)
    xs = (np.arange(nx) - (nx - 1) / 2) * w
    ys = (np.arange(ny) - (ny - 1) / 2) * w
    L_x, L_y = float(des.W), float(des.D)
    clock = Clock()
    t_all = time.perf_counter()
    build = build_strips if args.route == "strips" else build_direct
    solid = build(m3, L_x, L_y, xs, ys, h, H, clock)
    # Manifold evaluates lazily: num_tri() forces the CSG, so it belongs to the build time.
    clock("evaluate", solid.num_tri)
    # the triangulator leaves zero-area triangles between collinear corners; a printable mesh
    # should not have them, so the fair comparison includes removing them (edge swaps)
    solid = clock("simplify", solid.simplify)
    mesh = clock("to_mesh", solid.to_mesh)
    v = np.asarray(mesh.vert_properties)[:, :3].astype(np.float64)
    f = np.asarray(mesh.tri_verts).astype(np.int64)
    t_mesh = time.perf_counter() - t_all

    args.out.mkdir(parents=True, exist_ok=True)
    stl = args.out / "collimator.stl"
    tm = trimesh.Trimesh(vertices=v, faces=f, process=False)
    clock("stl", lambda: tm.export(str(stl), file_type="stl"))
    files = [stl]
    if not args.no_glb:
        glb = args.out / "collimator.glb"

        def glb_export():
            g = np.stack([v[:, 0], v[:, 2], -v[:, 1]], 1) / 1000.0
            glb.write_bytes(trimesh.Trimesh(vertices=g, faces=f, process=False).export(file_type="glb"))

        clock("glb", glb_export)
        files.append(glb)
    t_total = time.perf_counter() - t_all

    n = nx * ny
    summary = {
        "holes": n, "triangles": int(len(f)), "vertices": int(len(v)), "genus": int(solid.genus()),
        "volume_mm3": float(solid.volume()),
        "analytic_volume_mm3": (L_x * L_y - n * des.hole_area) * H,
        "bbox_mm": [v.min(axis=0).tolist(), v.max(axis=0).tolist()],
        "files": [{"path": p.name, "bytes": p.stat().st_size,
                   "sha256": hashlib.sha256(p.read_bytes()).hexdigest()} for p in files],
        "optics": {}, "generator": f"benches/manifold_compare.py route={args.route}",
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    (args.out / "design.json").write_text(json.dumps(raw, indent=2))
    from importlib.metadata import version

    print(json.dumps({
        "tool": "manifold3d", "version": version("manifold3d"), "route": args.route,
        "holes": n, "triangles": len(f), "status": solid.status().name,
        "genus": int(solid.genus()), "mesh_s": round(t_mesh, 3), "total_s": round(t_total, 3),
        "phases_s": clock.t,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
