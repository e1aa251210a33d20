#!/usr/bin/env python3
"""Independent validation of the meshes `soller build` writes.

Usage:
    validate_mesh.py --summary OUT/summary.json --design DESIGN.json [--stl P] [--glb P]
                     [--formats stl,glb]

Nothing here uses soller's code: the design file is parsed again (exact rational arithmetic),
the expected hole count and volume are derived from it, and the meshes are judged by trimesh
and manifold3d (versions pinned in requirements.txt beside this file and enforced below).

For each mesh file (STL in millimetres z-up; GLB in metres +Y-up) it checks:
  * file integrity: size and sha256 as listed in summary.json `files`; binary-STL size formula;
    GLB container header, asset.version "2.0", float32 positions, indexed triangles;
  * topology (trimesh, after merging bit-identical positions): watertight, winding consistent,
    is_volume, no degenerate or duplicate triangles, no unreferenced vertex,
    euler_number == 2 - 2*holes, triangle and vertex counts as in summary.json;
  * manifold3d: Manifold(Mesh(...)).status() == Error.NoError, genus() == holes, one component,
    volume() vs the analytic volume;
  * geometry: a horizontal slice through the plate, computed here from the triangles, gives
    the outline loop and one loop per hole. Each hole must have the hole shape (square side a,
    or hexagon of flat-to-flat a with area (sqrt3/2)a^2), the centres must lie on the lattice
    (square, or triangular with the flats facing the neighbours, spacing w) and the set must be
    exactly the lattice sites whose hole lies wholly inside the outline shrunk by the border
    (sites within a tiny band of the boundary, or within the chord tolerance for a circle,
    may go either way). For rectangle + square lattice the count per axis is also checked
    against floor((L - 2 border - a)/w) + 1 and the lattice must be centred;
  * volume vs (outline area - holes * hole area) * H, relative 1e-5 (positions are float32).
    Rectangle: the exact area. Circle: the outline loop measured from the mesh must be a polygon
    inscribed in the circle whose edges stay within chord_tolerance of it (so its area lies in
    [pi R^2 (1 - 2 tol/R), pi R^2]); its area is then used;
  * bounding box vs summary.json bbox_mm and vs the design; for GLB the unit and axis
    convention: extents (W, H, D) / 1000 in metres, +Y being the height axis.

Prints one JSON line with the results on stdout; on any failure prints each failure on stderr
and exits 1. Exit 2 means it could not run (bad arguments, wrong tool versions).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import re
import struct
import sys
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent
REL_VOL = 1e-5


def die(msg: str, code: int = 2) -> None:
    sys.stderr.write(f"validate_mesh: {msg}\n")
    sys.exit(code)


# --------------------------------------------------------------------------- environment
def check_versions() -> dict:
    try:
        from importlib.metadata import version

        import manifold3d  # noqa: F401
        import numpy  # noqa: F401
        import trimesh  # noqa: F401
    except Exception as e:  # pragma: no cover - environment problem
        die(f"cannot import trimesh/manifold3d/numpy ({e}); run scripts/setup-test-env.sh")
    pins = {}
    for line in (HERE / "requirements.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, want = line.split("==")
            pins[name] = want
    have = {}
    for name in ("trimesh", "manifold3d", "numpy"):
        have[name] = version(name)
        if have[name] != pins[name] and not os.environ.get("SOLLER_ALLOW_UNPINNED"):
            die(f"{name} {have[name]} installed but {pins[name]} pinned in requirements.txt; "
                "run scripts/setup-test-env.sh (or set SOLLER_ALLOW_UNPINNED=1)")
    return have


# --------------------------------------------------------------------------- design
UNITS = {
    "nm": Fraction(1, 1_000_000),
    "um": Fraction(1, 1000),
    "µm": Fraction(1, 1000),
    "μm": Fraction(1, 1000),
    "mm": Fraction(1),
    "cm": Fraction(10),
    "m": Fraction(1000),
    "in": Fraction(254, 10),
}
QTY = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-zµμ]+)\s*$")


def length_mm(s, field: str) -> Fraction:
    """A length with unit ('1.6 mm', '10 um') as an exact Fraction of millimetres."""
    if not isinstance(s, str):
        die(f"design: {field} = {s!r}: expected a string with a unit, e.g. \"1.6 mm\"")
    m = QTY.match(s)
    if not m or m.group(2) not in UNITS:
        die(f"design: {field} = {s!r}: not a length (units: {', '.join(UNITS)})")
    return Fraction(m.group(1)) * UNITS[m.group(2)]


class Design:
    def __init__(self, d: dict):
        self.name = d.get("name", "?")
        c = d["collimator"]
        for k in ("height", "pitch", "wall"):
            if k not in c:
                die(f"design: collimator.{k} missing (this validator needs height, pitch and wall "
                    "explicitly; it does not solve for alpha)")
        self.H = length_mm(c["height"], "collimator.height")
        self.w = length_mm(c["pitch"], "collimator.pitch")
        self.g = length_mm(c["wall"], "collimator.wall")
        self.a = self.w - self.g
        self.b = length_mm(c.get("border", "0 mm"), "collimator.border")
        self.lattice = c["lattice"]
        if self.lattice not in ("square", "hexagonal"):
            die(f"design: lattice {self.lattice!r}")
        # Bent designs (issue 4): the file holds the bent mesh; the validator maps it back
        # with the inverse of the bend and runs every flat check on that, and checks the bent
        # volume against V_flat·(1 + H/(2r)) within the facets' chord-error bound.
        self.r = None
        if c.get("bend_radius") is not None:
            self.r = float(length_mm(c["bend_radius"], "collimator.bend_radius"))
        o = c["outline"]
        if "rectangle" in o:
            self.outline = "rectangle"
            self.W = length_mm(o["rectangle"]["width"], "outline.rectangle.width")
            self.D = length_mm(o["rectangle"]["depth"], "outline.rectangle.depth")
            self.R = None
        elif "circle" in o:
            self.outline = "circle"
            self.R = length_mm(o["circle"]["diameter"], "outline.circle.diameter") / 2
            self.W = self.D = 2 * self.R
        else:
            die(f"design: unknown outline {o!r}")
        bt = d.get("mesh", {}).get("bend_tolerance")
        # Default: min(1 um, 1 % of the wall), as the design format documents.
        self.bend_tol = (float(length_mm(bt, "mesh.bend_tolerance")) if bt is not None
                         else min(1e-3, 0.01 * float(self.g)))
        tol = d.get("mesh", {}).get("chord_tolerance")
        self.tol = length_mm(tol, "mesh.chord_tolerance") if tol is not None else None
        if self.outline == "circle" and self.tol is None:
            die("design: a circle outline needs mesh.chord_tolerance for validation")

    @property
    def hole_area(self) -> float:
        a = float(self.a)
        return a * a if self.lattice == "square" else math.sqrt(3) / 2 * a * a

    def exact_count_rect_square(self):
        """Holes per axis for the rectangle + square case, exactly (rational arithmetic)."""

        def n(L):
            free = L - 2 * self.b
            if free < self.a:
                return 0
            return int((free - self.a) // self.w) + 1

        return n(self.W), n(self.D)

    def hole_offsets(self, flats_along: str):
        """Vertices of one hole relative to its centre, in our frame (mm)."""
        a = float(self.a)
        if self.lattice == "square":
            h = a / 2
            return [(-h, -h), (h, -h), (h, h), (-h, h)]
        r = a / math.sqrt(3)  # circumradius of a hexagon of flat-to-flat a
        start = 30.0 if flats_along == "x" else 0.0
        return [(r * math.cos(math.radians(start + 60 * k)),
                 r * math.sin(math.radians(start + 60 * k))) for k in range(6)]


# --------------------------------------------------------------------------- result bookkeeping
class Report:
    def __init__(self):
        self.failures: list[str] = []
        self.checks: dict = {}

    def fail(self, where: str, msg: str):
        self.failures.append(f"{where}: {msg}")

    def expect(self, cond, where: str, msg: str):
        if not cond:
            self.fail(where, msg)
        return bool(cond)

    def close(self, got, want, rel, where, what, abs_tol=0.0):
        got, want = float(got), float(want)
        ok = abs(got - want) <= max(rel * abs(want), abs_tol)
        if not ok:
            err = abs(got - want) / abs(want) if want else float("inf")
            self.fail(where, f"{what} = {got!r}, expected {want!r} (rel err {err:.3g} > {rel:g})")
        return ok


# --------------------------------------------------------------------------- loading
def sha256_file(p: Path) -> tuple[int, str]:
    h = hashlib.sha256()
    n = 0
    with open(p, "rb") as f:
        while chunk := f.read(1 << 20):
            n += len(chunk)
            h.update(chunk)
    return n, h.hexdigest()


def check_stl_container(path: Path, rep: Report, summary: dict) -> None:
    import numpy as np

    data = path.read_bytes()
    where = f"{path.name}"
    if len(data) < 84:
        rep.fail(where, f"{len(data)} bytes: too short for a binary STL")
        return
    (count,) = struct.unpack_from("<I", data, 80)
    rep.expect(len(data) == 84 + 50 * count, where,
               f"binary STL size {len(data)} != 84 + 50 x {count} triangles (ASCII or truncated?)")
    rep.expect(count == summary.get("triangles"), where,
               f"STL header says {count} triangles, summary.json says {summary.get('triangles')}")
    if len(data) != 84 + 50 * count:
        return
    rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")]),
                        count=count, offset=84)
    v = rec["v"].astype(np.float64)
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    cl = np.linalg.norm(cross, axis=1)
    stored = rec["n"].astype(np.float64)
    sl = np.linalg.norm(stored, axis=1)
    zero = int(np.sum(sl == 0))
    rep.expect(zero == 0, where, f"{zero} facets have a zero normal")
    good = (sl > 0) & (cl > 0)
    cosang = np.einsum("ij,ij->i", stored[good], cross[good]) / (sl[good] * cl[good])
    bad = int(np.sum(cosang < 0.999))
    rep.expect(bad == 0, where,
               f"{bad} facet normals disagree with the right-hand-rule normal of their vertices")
    rep.checks.setdefault(path.name, {})["stl_normals_ok"] = bad == 0 and zero == 0


def parse_glb(path: Path, rep: Report) -> dict | None:
    data = path.read_bytes()
    where = path.name
    if len(data) < 20 or data[:4] != b"glTF":
        rep.fail(where, "not a GLB file (magic 'glTF' missing)")
        return None
    version, length = struct.unpack_from("<II", data, 4)
    rep.expect(version == 2, where, f"GLB container version {version}, expected 2")
    rep.expect(length == len(data), where, f"GLB header length {length} != file size {len(data)}")
    clen, ctype = struct.unpack_from("<II", data, 12)
    if ctype != 0x4E4F534A:
        rep.fail(where, "first GLB chunk is not JSON")
        return None
    gltf = json.loads(data[20:20 + clen])
    rep.expect(gltf.get("asset", {}).get("version") == "2.0", where,
               f"asset.version = {gltf.get('asset', {}).get('version')!r}, expected '2.0'")
    prims = [p for m in gltf.get("meshes", []) for p in m.get("primitives", [])]
    rep.expect(len(prims) >= 1, where, "no mesh primitive")
    for p in prims:
        rep.expect(p.get("mode", 4) == 4, where, f"primitive mode {p.get('mode')} is not TRIANGLES")
        rep.expect("indices" in p, where, "primitive is not indexed")
        acc = gltf["accessors"][p["attributes"]["POSITION"]]
        rep.expect(acc.get("componentType") == 5126 and acc.get("type") == "VEC3", where,
                   "POSITION is not float32 VEC3")
    return gltf


def load_triangles(path: Path, fmt: str):
    """Vertices (float64, as stored) and faces of every triangle in the file, un-merged."""
    import numpy as np
    import trimesh

    loaded = trimesh.load(str(path), file_type=fmt, process=False, force=None)
    if isinstance(loaded, trimesh.Scene):
        # world-space geometry, with every node transform applied (what a viewer shows)
        meshes = loaded.dump()
        if not meshes:
            return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), 0
        raw_vertices = sum(len(m.vertices) for m in meshes)
        mesh = trimesh.util.concatenate(meshes)
    else:
        mesh = loaded
        raw_vertices = len(mesh.vertices)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64), raw_vertices


def exact_merge(v, f):
    """Merge bit-identical positions and drop unreferenced vertices; returns (v, f, unreferenced)."""
    import numpy as np

    uniq, inv = np.unique(v, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    f2 = inv[f]
    used = np.unique(f2)
    unreferenced = len(uniq) - len(used)
    remap = np.full(len(uniq), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return uniq[used], remap[f2], unreferenced


# --------------------------------------------------------------------------- slice
def slice_loops(v, f, z):
    """Closed loops where the plane Z = z cuts the triangle mesh (list of (k,2) arrays)."""
    import numpy as np

    above = v[:, 2] > z
    fa = above[f]
    cnt = fa.sum(axis=1)
    cut = f[(cnt == 1) | (cnt == 2)]
    if len(cut) == 0:
        return [], None
    # for each cut triangle, the two edges that cross the plane
    seg = []
    for e0, e1 in ((0, 1), (1, 2), (2, 0)):
        a, b = cut[:, e0], cut[:, e1]
        seg.append((above[a] != above[b], a, b))
    ends = []
    for cross, a, b in seg:
        ends.append(np.where(cross[:, None], np.stack([np.minimum(a, b), np.maximum(a, b)], 1), -1))
    ends = np.stack(ends, 1)  # (n,3,2) edge key or -1
    keys = []
    for t in range(len(cut)):
        ks = [tuple(e) for e in ends[t] if e[0] >= 0]
        if len(ks) != 2:
            return None, "a triangle touches the slicing plane in a vertex"
        keys.append(ks)
    adj: dict = {}
    for k0, k1 in keys:
        adj.setdefault(k0, []).append(k1)
        adj.setdefault(k1, []).append(k0)
    bad = sum(1 for n in adj.values() if len(n) != 2)
    if bad:
        return None, f"{bad} slice points do not have exactly two neighbours (open or non-manifold)"

    def point(k):
        p, q = v[k[0]], v[k[1]]
        t = (z - p[2]) / (q[2] - p[2])
        return p[:2] + t * (q[:2] - p[:2])

    seen = set()
    loops = []
    for start in adj:
        if start in seen:
            continue
        loop = [start]
        seen.add(start)
        prev, cur = None, start
        while True:
            n0, n1 = adj[cur]
            nxt = n0 if n0 != prev else n1
            if nxt == start:
                break
            if nxt in seen:
                return None, "slice loops cross"
            seen.add(nxt)
            loop.append(nxt)
            prev, cur = cur, nxt
        loops.append(np.array([point(k) for k in loop]))
    return loops, None


def poly_area_centroid(p):
    import numpy as np

    x, y = p[:, 0], p[:, 1]
    xs, ys = np.roll(x, -1), np.roll(y, -1)
    cr = x * ys - xs * y
    a = cr.sum() / 2
    if a == 0:
        return 0.0, p.mean(axis=0)
    cx = ((x + xs) * cr).sum() / (6 * a)
    cy = ((y + ys) * cr).sum() / (6 * a)
    return abs(a), np.array([cx, cy])


def corner_count(p, eps):
    """Vertices of a loop after dropping collinear ones."""
    import numpy as np

    n = 0
    k = len(p)
    for i in range(k):
        a, b, c = p[i - 1], p[i], p[(i + 1) % k]
        u, w = b - a, c - b
        if abs(u[0] * w[1] - u[1] * w[0]) > eps * np.linalg.norm(u) * np.linalg.norm(w) + 1e-30:
            n += 1
    return n


def check_geometry(v, f, des: Design, rep: Report, where: str):
    """Slice-based checks, in our frame and in mm (v already converted). Returns the number of
    holes the rule expects, the outline area to use, and details."""
    import numpy as np

    w = float(des.w)
    a = float(des.a)
    b = float(des.b)
    z0, z1 = v[:, 2].min(), v[:, 2].max()
    ext = float(max(des.W, des.D))
    eps = max(2e-6 * ext, 1e-7)  # float32 positions: a few ulps at the outline's size
    detail = {}
    zc = z0 + (z1 - z0) * 0.41421356
    loops, err = slice_loops(v, f, zc)
    if loops is None or err:
        rep.fail(where, f"mid-height slice failed: {err}")
        return None, None, detail
    areas = []
    for lp in loops:
        ar, c = poly_area_centroid(lp)
        areas.append((ar, c, lp))
    areas.sort(key=lambda t: -t[0])
    outer_area, outer_c, outer = areas[0]
    holes = areas[1:]
    detail["slice_loops"] = len(loops)
    # ---- outline
    if des.outline == "rectangle":
        bx0, by0 = outer.min(axis=0)
        bx1, by1 = outer.max(axis=0)
        rep.close(bx1 - bx0, float(des.W), 1e-6, where, "outline width (slice)", eps)
        rep.close(by1 - by0, float(des.D), 1e-6, where, "outline depth (slice)", eps)
        rep.close(outer_area, float(des.W * des.D), 1e-6, where, "outline area (slice)", eps * ext)
        outline_area = float(des.W * des.D)
    else:
        R = float(des.R)
        tol = float(des.tol)
        r = np.linalg.norm(outer, axis=1)
        nxt = np.roll(outer, -1, axis=0)
        # distance from the centre to each edge (closest point of the segment)
        d = nxt - outer
        t = np.clip(-(outer * d).sum(1) / np.maximum((d * d).sum(1), 1e-300), 0, 1)
        closest = np.linalg.norm(outer + t[:, None] * d, axis=1)
        corners = corner_count(outer, 1e-9)
        detail["circle_polygon_corners"] = corners
        detail["circle_max_vertex_radius_over_R"] = float(r.max() / R)
        detail["circle_max_chord_deviation_mm"] = float(R - closest.min())
        n_ref = math.ceil(math.pi / math.acos(1 - tol / R))
        detail["circle_segments_ceil_pi_over_acos"] = n_ref
        rep.expect(r.max() <= R + eps, where,
                   f"outline vertex at radius {r.max()!r} mm outside the circle R = {R} mm")
        rep.expect(R - closest.min() <= tol * (1 + 1e-6) + eps, where,
                   f"outline polygon deviates {R - closest.min():.3g} mm from the circle, "
                   f"more than chord_tolerance {tol} mm")
        lo = math.pi * R * R * (1 - 2 * tol / R)
        rep.expect(lo * (1 - 1e-6) <= outer_area <= math.pi * R * R * (1 + 1e-6), where,
                   f"outline area {outer_area} outside [pi R^2 (1 - 2 tol/R), pi R^2] = "
                   f"[{lo}, {math.pi * R * R}]")
        rep.expect(abs(outer_c).max() <= eps, where, f"outline centred at {outer_c.tolist()}, not the origin")
        outline_area = outer_area
    # ---- holes: shape
    ha = des.hole_area
    flats = None
    centres = []
    for ar, c, lp in holes:
        ex = lp.max(axis=0) - lp.min(axis=0)
        ok = abs(ar - ha) <= 1e-4 * ha + eps * a
        if des.lattice == "square":
            ok &= abs(ex[0] - a) <= eps and abs(ex[1] - a) <= eps
            fl = "x"
        else:
            long = 2 * a / math.sqrt(3)
            if abs(ex[0] - a) <= eps and abs(ex[1] - long) <= eps:
                fl = "x"
            elif abs(ex[1] - a) <= eps and abs(ex[0] - long) <= eps:
                fl = "y"
            else:
                fl = None
                ok = False
            # Bent designs: un-bending float32 positions leaves cut vertices ~1e-5 off line.
            ok &= corner_count(lp, 1e-6 if des.r is None else 1e-3) == 6
        if not ok:
            rep.fail(where, f"hole at {c.tolist()} is not a {des.lattice} hole of width {a} mm "
                            f"(area {ar:.6g} vs {ha:.6g}, extents {ex.tolist()})")
            return None, outline_area, detail
        if flats is None:
            flats = fl
        elif fl != flats:
            rep.fail(where, "hexagonal holes with different orientations")
            return None, outline_area, detail
        centres.append(c)
    centres = np.array(centres).reshape(-1, 2)
    nh = len(centres)
    detail["holes_in_slice"] = nh
    # ---- lattice
    if des.lattice == "square":
        e1, e2 = np.array([w, 0.0]), np.array([0.0, w])
    elif flats == "x" or flats is None:  # flats face +-x: neighbours along x
        flats = "x"
        e1, e2 = np.array([w, 0.0]), np.array([w / 2, w * math.sqrt(3) / 2])
    else:
        e1, e2 = np.array([0.0, w]), np.array([w * math.sqrt(3) / 2, w / 2])
    detail["hex_flats_face"] = flats if des.lattice == "hexagonal" else None
    # origin: a centre; if none, the origin (only used for the maximality check)
    if nh:
        origin = centres[np.argmin(np.linalg.norm(centres, axis=1))]
    else:
        origin = np.zeros(2)
    M = np.stack([e1, e2], 1)
    ij = np.linalg.solve(M, (centres - origin).T).T if nh else np.zeros((0, 2))
    ij_r = np.round(ij)
    off = np.abs((ij - ij_r) @ M.T).max() if nh else 0.0
    if not rep.expect(off <= 10 * eps, where,
                      f"hole centres are off the {des.lattice} lattice of pitch {w} mm by up to {off:.3g} mm"):
        return None, outline_area, detail
    ij_r = ij_r.astype(np.int64)
    if nh and len({tuple(t) for t in ij_r}) != nh:
        rep.fail(where, "two holes on one lattice site")
        return None, outline_area, detail
    # ---- placement rule: exactly the sites whose hole lies wholly inside the shrunk outline
    span = int(math.ceil(2 * ext / w)) + 3
    ii, jj = np.meshgrid(np.arange(-span, span + 1), np.arange(-span, span + 1), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    sites = origin + np.outer(ii, e1) + np.outer(jj, e2)
    offs = np.array(des.hole_offsets(flats))
    verts = sites[:, None, :] + offs[None, :, :]
    band = max(1e-6 * ext, 2e-8)
    if des.outline == "rectangle":
        hx, hy = float(des.W) / 2 - b, float(des.D) / 2 - b
        m = np.maximum(np.abs(verts[..., 0]).max(1) - hx, np.abs(verts[..., 1]).max(1) - hy)
        must = m <= -band
        may = m <= band
    else:
        R = float(des.R)
        rr = np.linalg.norm(verts, axis=2).max(1)
        must = rr <= R - b - float(des.tol) - band  # fits in the chord polygon shrunk by b
        may = rr <= R - b + band  # fits in the true circle shrunk by b
    have = {tuple(t) for t in ij_r}
    site_key = list(zip(ii.tolist(), jj.tolist()))
    missing = [sites[k].tolist() for k in range(len(sites)) if must[k] and site_key[k] not in have]
    may_set = {site_key[k] for k in range(len(sites)) if may[k]}
    extra = [centres[k].tolist() for k in range(nh) if tuple(ij_r[k]) not in may_set]
    detail["sites_must"] = int(must.sum())
    detail["sites_ambiguous"] = int((may & ~must).sum())
    if missing:
        rep.fail(where, f"{len(missing)} lattice sites whose hole fits inside the outline less the border "
                        f"have no hole, e.g. at {missing[0]}")
    if extra:
        rep.fail(where, f"{len(extra)} holes do not lie wholly inside the outline less the border, "
                        f"e.g. at {extra[0]}")
    # ---- centring
    if nh:
        cen = centres.mean(axis=0)
        detail["hole_centroid_mm"] = cen.tolist()
        rep.expect(np.abs(cen).max() <= w / 2 + eps, where,
                   f"lattice not centred: mean hole centre at {cen.tolist()} mm")
    expected = nh
    if des.outline == "rectangle" and des.lattice == "square":
        nx, ny = des.exact_count_rect_square()
        expected = nx * ny
        detail["expected_holes_exact"] = [nx, ny]
        rep.expect(nh == expected, where,
                   f"{nh} holes in the slice, the placement rule gives {nx} x {ny} = {expected}")
        if nh == expected and nh:
            i0, i1 = ij_r[:, 0].min(), ij_r[:, 0].max()
            j0, j1 = ij_r[:, 1].min(), ij_r[:, 1].max()
            rep.expect((i1 - i0 + 1, j1 - j0 + 1) == (nx, ny), where,
                       f"holes span {i1 - i0 + 1} x {j1 - j0 + 1} sites, expected {nx} x {ny}")
            mid = origin + (i0 + i1) / 2 * e1 + (j0 + j1) / 2 * e2
            rep.expect(np.abs(mid).max() <= 10 * eps, where,
                       f"square lattice not centred on the outline: centre of the holes at {mid.tolist()} mm")
    return expected, outline_area, detail


# --------------------------------------------------------------------------- one file
def unbend(v, r):
    """Inverse of the bend (x, y, z) -> ((r+z) sin(x/r), y, (r+z) cos(x/r) - r), written
    here from the geometry (LC side on radius r about the axis (0, y, -r), walls radial)."""
    import numpy as np

    s = 1.0 if r > 0 else -1.0
    X, Y, Z = v[:, 0], v[:, 1], v[:, 2] + r
    theta = np.arctan2(s * X, s * Z)
    rho = np.hypot(X, Z)
    return np.stack([r * theta, Y, s * rho - r], 1)


def check_3mf_container(path: Path, rep: Report) -> None:
    """3MF Core package: the OPC parts, one object, unit millimetre."""
    import re
    import zipfile

    where = path.name
    try:
        z = zipfile.ZipFile(path)
    except zipfile.BadZipFile as e:
        rep.fail(where, f"not a ZIP (3MF) package: {e}")
        return
    names = set(z.namelist())
    for part in ("[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"):
        rep.expect(part in names, where, f"3MF part {part} missing")
    if "3D/3dmodel.model" in names:
        head = z.read("3D/3dmodel.model")[:4096].decode("utf-8", "replace")
        m = re.search(r'unit="([a-z]+)"', head)
        rep.expect(m is not None and m.group(1) == "millimeter", where,
                   f"3MF model unit {m.group(1) if m else None!r}, expected 'millimeter'")
        model = z.read("3D/3dmodel.model").decode("utf-8", "replace")
        objects = model.count("<object ")
        rep.expect(objects == 1, where, f"{objects} objects in the 3MF model, expected 1")


def validate_file(path: Path, fmt: str, des: Design, summary: dict, rep: Report) -> None:
    import manifold3d
    import numpy as np
    import trimesh

    where = path.name
    res = rep.checks.setdefault(where, {"format": fmt})
    if fmt == "stl":
        check_stl_container(path, rep, summary)
    elif fmt == "glb":
        if parse_glb(path, rep) is None:
            return
    elif fmt == "3mf":
        check_3mf_container(path, rep)
    else:
        rep.fail(where, f"unknown format {fmt!r}")
        return
    try:
        v, f, raw_vertices = load_triangles(path, fmt)
    except Exception as e:
        rep.fail(where, f"trimesh cannot load it: {type(e).__name__}: {e}")
        return
    res["raw_vertices"] = raw_vertices
    if fmt == "glb":
        # glTF (x, y, z) metres, +Y up  ->  ours (x, -z, y) millimetres, z up
        vm = v  # metres, glTF frame
        v = np.stack([vm[:, 0], -vm[:, 2], vm[:, 1]], 1) * 1000.0
    v, f, unreferenced = exact_merge(v, f)
    rep.expect(unreferenced == 0, where, f"{unreferenced} vertices are not used by any triangle")
    res["triangles"] = int(len(f))
    res["vertices"] = int(len(v))
    rep.expect(len(f) == summary.get("triangles"), where,
               f"{len(f)} triangles, summary.json says {summary.get('triangles')}")
    rep.expect(len(v) == summary.get("vertices"), where,
               f"{len(v)} distinct vertices, summary.json says {summary.get('vertices')}")
    if len(f) == 0:
        rep.fail(where, "no triangles")
        return

    m = trimesh.Trimesh(vertices=v, faces=f, process=False, validate=False)
    holes = summary.get("holes")
    res["is_watertight"] = bool(m.is_watertight)
    res["is_winding_consistent"] = bool(m.is_winding_consistent)
    res["is_volume"] = bool(m.is_volume)
    res["euler_number"] = int(m.euler_number)
    rep.expect(m.is_watertight, where, "trimesh: not watertight")
    rep.expect(m.is_winding_consistent, where, "trimesh: winding not consistent")
    rep.expect(m.is_volume, where, "trimesh: is_volume is False")
    rep.expect(m.euler_number == 2 - 2 * holes, where,
               f"trimesh: euler_number {m.euler_number} != 2 - 2 x {holes} holes")
    degenerate = int(np.sum(m.area_faces <= 0))
    rep.expect(degenerate == 0, where, f"{degenerate} degenerate (zero-area) triangles")
    dup = len(f) - len(np.unique(np.sort(f, axis=1), axis=0))
    rep.expect(dup == 0, where, f"{dup} duplicate triangles")
    vol = float(m.volume)
    res["volume_mm3_trimesh"] = vol
    rep.expect(vol > 0, where, f"trimesh: volume {vol} <= 0 (normals point inwards)")
    v_file = v
    if des.r is not None:
        v_flat = unbend(v, des.r)
        # Un-bent, every vertex lies in the slab 0 <= z <= H (walls carry cut vertices).
        zr = (float(v_flat[:, 2].min()), float(v_flat[:, 2].max()))
        res["unbent_z_range_mm"] = zr
        zeps = 1e-6 * (abs(des.r) + float(des.H))
        rep.expect(abs(zr[0]) <= zeps and abs(zr[1] - float(des.H)) <= zeps, where,
                   f"un-bent z range {zr}, expected [0, {float(des.H)}]")
        flat_m = trimesh.Trimesh(vertices=v_flat, faces=f, process=False, validate=False)
        res["unbent_volume_mm3"] = float(flat_m.volume)

    mm = manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.ascontiguousarray(v, dtype=np.float32),
                                             tri_verts=np.ascontiguousarray(f, dtype=np.uint32)))
    st = mm.status()
    res["manifold_status"] = st.name
    if rep.expect(st == manifold3d.Error.NoError, where, f"manifold3d: status {st.name}"):
        res["manifold_genus"] = int(mm.genus())
        res["manifold_components"] = len(mm.decompose())
        res["volume_mm3_manifold"] = float(mm.volume())
        rep.expect(mm.genus() == holes, where, f"manifold3d: genus {mm.genus()} != {holes} holes")
        rep.expect(res["manifold_components"] == 1, where,
                   f"manifold3d: {res['manifold_components']} connected components, expected 1")
        res["manifold_num_tri"] = int(mm.num_tri())

    # geometry, hole placement, analytic volume (on the un-bent mesh for bent designs)
    if des.r is not None:
        v = v_flat
    expected, outline_area, detail = check_geometry(v, f, des, rep, where)
    res.update(detail)
    if expected is not None:
        rep.expect(holes == expected, where,
                   f"summary.json holes = {holes}, the design's placement rule gives {expected}")
    if outline_area is not None:
        n = expected if expected is not None else holes
        analytic = (outline_area - n * des.hole_area) * float(des.H)
        res["analytic_volume_mm3_python"] = analytic
        rel_vol = REL_VOL
        if des.r is not None:
            # The un-bent mesh is the flat plate, subdivided.
            rep.close(res["unbent_volume_mm3"], analytic, REL_VOL, where, "un-bent volume (mm^3)")
            H, r = float(des.H), des.r
            face = analytic / H
            # Facets are chords of the cylinders, at most bend_tolerance away from them.
            bound = des.bend_tol * face * (1.0 + abs((r + H) / r))
            analytic *= 1.0 + H / (2.0 * r)
            rel_vol = REL_VOL + bound / analytic
            res["analytic_bent_volume_mm3_python"] = analytic
        rep.close(vol, analytic, rel_vol, where, "trimesh volume (mm^3)")
        if "volume_mm3_manifold" in res:
            rep.close(res["volume_mm3_manifold"], analytic, rel_vol, where, "manifold3d volume (mm^3)")
        if fmt == "stl":  # once is enough for the summary's own numbers
            rep.close(float(summary.get("volume_mm3", float("nan"))), analytic, rel_vol, "summary.json",
                      "volume_mm3")
            rep.close(float(summary.get("analytic_volume_mm3", float("nan"))), analytic, REL_VOL,
                      "summary.json", "analytic_volume_mm3")

    # bounding box (of the file's mesh; the extents below are checked on the flat one)
    lo, hi = v_file.min(axis=0), v_file.max(axis=0)
    res["bbox_mm"] = [lo.tolist(), hi.tolist()]
    ext = float(max(des.W, des.D, des.H))
    eps = max(2e-6 * ext, 1e-7)
    sb = summary.get("bbox_mm")
    if rep.expect(isinstance(sb, list) and len(sb) == 2, "summary.json", "bbox_mm missing"):
        d = max(abs(lo - np.array(sb[0])).max(), abs(hi - np.array(sb[1])).max())
        rep.expect(d <= eps, where, f"bbox {res['bbox_mm']} differs from summary.json bbox_mm {sb} "
                                    f"by {d:.3g} mm")
    size = v.max(axis=0) - v.min(axis=0)
    lo, hi = v.min(axis=0), v.max(axis=0)
    H, W, D = float(des.H), float(des.W), float(des.D)
    unit = "m" if fmt == "glb" else "mm"
    k = 1000.0 if fmt == "glb" else 1.0
    names = ("x", "y", "z") if fmt == "stl" else ("x", "-z", "y")  # file axes in our order
    if des.outline == "rectangle":
        want = (W, D)
        for i in (0, 1):
            rep.expect(abs(size[i] - want[i]) <= eps, where,
                       f"extent along file {names[i]} = {size[i] / k:.9g} {unit}, expected "
                       f"{want[i] / k:.9g} {unit} (the outline)")
    else:
        tol = float(des.tol)
        for i in (0, 1):
            rep.expect(W - 2 * tol - eps <= size[i] <= W + eps, where,
                       f"extent along file {names[i]} = {size[i] / k:.9g} {unit}, expected the "
                       f"diameter {W / k:.9g} {unit} within 2 x chord_tolerance")
    rep.expect(abs(size[2] - H) <= eps, where,
               f"extent along file {names[2]} (height axis) = {size[2] / k:.9g} {unit}, expected "
               f"H = {H / k:.9g} {unit}"
               + (" -- GLB must be metres with +Y up" if fmt == "glb" else ""))
    if des.outline == "rectangle":  # (a circle's polygon need not be symmetric: see the slice check)
        rep.expect(abs(lo[0] + hi[0]) <= eps and abs(lo[1] + hi[1]) <= eps, where,
                   f"outline not centred on the origin in the plate plane: bbox {res['bbox_mm']}")


# --------------------------------------------------------------------------- main
def resolve(p: str, base: Path) -> Path | None:
    cands = [Path(p)] if os.path.isabs(p) else [base / p, base / Path(p).name, Path.cwd() / p]
    for c in cands:
        if c.is_file():
            return c
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--summary", required=True, type=Path)
    ap.add_argument("--design", required=True, type=Path, help="the design file given to soller build")
    ap.add_argument("--stl", type=Path)
    ap.add_argument("--glb", type=Path)
    ap.add_argument("--formats", default="stl,glb", help="formats that must be present (default stl,glb)")
    args = ap.parse_args(argv)

    versions = check_versions()
    try:
        summary = json.loads(args.summary.read_text())
    except Exception as e:
        die(f"cannot read {args.summary}: {e}", 1)
    try:
        des = Design(json.loads(args.design.read_text()))
    except (KeyError, TypeError) as e:
        die(f"design {args.design}: missing or bad field {e}")
    rep = Report()
    base = args.summary.parent

    for key in ("holes", "triangles", "vertices", "genus", "volume_mm3", "analytic_volume_mm3",
                "bbox_mm", "files", "optics"):
        rep.expect(key in summary, "summary.json", f"field {key!r} missing")
    if isinstance(summary.get("holes"), int) and summary.get("genus") != summary.get("holes"):
        rep.fail("summary.json", f"genus {summary.get('genus')} != holes {summary.get('holes')}")
    if not isinstance(summary.get("holes"), int):
        rep.fail("summary.json", f"holes = {summary.get('holes')!r} is not an integer")
        summary["holes"] = -1

    # files listed in the summary: sizes and hashes
    listed = {}
    for ent in summary.get("files", []) or []:
        p = resolve(ent.get("path", ""), base)
        if p is None:
            rep.fail("summary.json", f"listed file {ent.get('path')!r} does not exist")
            continue
        listed[p.suffix.lower().lstrip(".")] = p
        n, h = sha256_file(p)
        rep.expect(n == ent.get("bytes"), p.name, f"{n} bytes, summary.json says {ent.get('bytes')}")
        rep.expect(h == ent.get("sha256"), p.name, f"sha256 {h}, summary.json says {ent.get('sha256')}")

    todo = {}
    if args.stl:
        todo["stl"] = args.stl
    if args.glb:
        todo["glb"] = args.glb
    for fmt in [x for x in args.formats.split(",") if x]:
        if fmt not in todo:
            p = listed.get(fmt) or resolve(f"collimator.{fmt}", base)
            if p is None:
                rep.fail("output", f"no {fmt.upper()} file (not in summary.json files, no "
                                   f"collimator.{fmt} beside it)")
            else:
                todo[fmt] = p
    for fmt, p in todo.items():
        if not p.is_file():
            rep.fail("output", f"{p} does not exist")
            continue
        validate_file(p, fmt, des, summary, rep)

    out = {"ok": not rep.failures, "design": des.name, "versions": versions,
           "files": {k: str(v) for k, v in todo.items()}, "checks": rep.checks,
           "failures": rep.failures}
    print(json.dumps(out, default=float))
    for msg in rep.failures:
        sys.stderr.write(f"validate_mesh: FAIL {msg}\n")
    if rep.failures:
        sys.stderr.write(f"validate_mesh: {des.name}: {len(rep.failures)} check(s) failed\n")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
