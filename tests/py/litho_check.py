#!/usr/bin/env python3
"""Independent checks of soller's micro-fabrication outputs (issue 10).

    litho_check.py gds OUT_DIR [--flat-limit N]   KLayout + gdstk read collimator.gds
    litho_check.py gwl OUT_DIR                    a GWL parser written here rebuilds the job

OUT_DIR is a `soller build` folder: the expected figures come from its summary.json (holes,
hole area, outline, the litho section with H, w, g, border, layer map, two-photon settings).
Prints one JSON object of measured figures; exits 1 with a message on the first failed check.
Nothing here shares code with soller's writers.
"""
import json
import math
import os
import sys


def fail(msg):
    print(f"litho_check: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def load_summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


# --------------------------------------------------------------------------- GDS

def hier_count(layout, cell_index, layer, memo):
    """Shapes on `layer` in a cell, counted through the hierarchy (array multiplicity)."""
    if cell_index in memo:
        return memo[cell_index]
    cell = layout.cell(cell_index)
    n = cell.shapes(layer).size()
    for inst in cell.each_inst():
        mult = inst.na * inst.nb if inst.is_regular_array() else 1
        n += mult * hier_count(layout, inst.cell_index, layer, memo)
    memo[cell_index] = n
    return n


def gdstk_count(cell, layer, datatype, memo):
    import gdstk
    if cell.name in memo:
        return memo[cell.name]
    n = sum(1 for p in cell.polygons if p.layer == layer and p.datatype == datatype)
    for ref in cell.references:
        rep = ref.repetition
        mult = rep.size if rep is not None and rep.size > 0 else 1
        n += mult * gdstk_count(ref.cell, layer, datatype, memo)
    memo[cell.name] = n
    return n


def check_gds(out, flat_limit):
    import klayout.db as db
    import gdstk

    s = load_summary(out)
    lit = s["litho"]
    path = os.path.join(out, "collimator.gds")
    size = os.path.getsize(path)
    holes = s["holes"]
    res = {"bytes": size, "holes_summary": holes}

    ly = db.Layout()
    ly.read(path)
    if abs(ly.dbu - 0.001) > 1e-12:
        fail(f"database unit {ly.dbu} um, expected 0.001 um (1 nm)")
    tops = [c.name for c in ly.top_cells()]
    if tops != ["COLLIMATOR"]:
        fail(f"top cells {tops}, expected ['COLLIMATOR']")
    top = ly.top_cell()
    lm = lit["layers"]
    L = {k: ly.find_layer(v["layer"], v["datatype"]) for k, v in lm.items()}
    for k in ("holes", "walls", "outline"):
        if L[k] is None:
            fail(f"layer {k} {lm[k]} missing")
    n_kl = hier_count(ly, top.cell_index(), L["holes"], {})
    res["holes_klayout"] = n_kl
    if n_kl != holes:
        fail(f"KLayout counts {n_kl} holes through the hierarchy, summary says {holes}")
    # Every AREF is rectangular (no skewed arrays) and within the GDSII limits.
    arrays = 0
    for ci in ly.each_cell_top_down():
        for inst in ly.cell(ci).each_inst():
            if inst.is_regular_array():
                arrays += 1
                a, b = inst.a, inst.b
                # Rectangular: one step along x, the other along y (KLayout keeps the row
                # step in `a`).
                rect = (a.y == 0 and b.x == 0) or (a.x == 0 and b.y == 0)
                if not rect:
                    fail(f"skewed array: a={a}, b={b}")
                if inst.na > 32767 or inst.nb > 32767:
                    fail(f"array {inst.na} x {inst.nb} exceeds 32767")
    res["arrays"] = arrays

    # gdstk: a second reader.
    lib = gdstk.read_gds(path)
    if abs(lib.unit - 1e-6) > 1e-18 or abs(lib.precision - 1e-9) > 1e-21:
        fail(f"gdstk reads unit {lib.unit}, precision {lib.precision}")
    gtops = lib.top_level()
    if [c.name for c in gtops] != ["COLLIMATOR"]:
        fail(f"gdstk top level {[c.name for c in gtops]}")
    n_gd = gdstk_count(gtops[0], lm["holes"]["layer"], lm["holes"]["datatype"], {})
    res["holes_gdstk"] = n_gd
    if n_gd != holes:
        fail(f"gdstk counts {n_gd} holes, summary says {holes}")
    for c in lib.cells:
        for p in c.polygons:
            if len(p.points) >= 8190:
                fail(f"polygon with {len(p.points)} vertices in {c.name}")

    # Label and marks.
    texts = [sh.text.string for sh in top.shapes(L["marks"]).each() if sh.is_text()]
    if not any(s["name"] in t and "H=" in t and "alpha=" in t for t in texts):
        fail(f"no label with name, H and alpha on the marks layer: {texts}")
    res["label"] = texts[0] if texts else None

    # Bounding box of the holes inside the outline less the border (hierarchical, cheap).
    border_nm = lit["border_mm"] * 1e6
    sag_nm = lit.get("outline_sagitta_mm", 0.0) * 1e6
    hb = top.bbox_per_layer(L["holes"])
    ob = top.bbox_per_layer(L["outline"])
    tol = 2.0
    if (hb.left < ob.left + border_nm - sag_nm - tol or hb.right > ob.right - border_nm + sag_nm + tol
            or hb.bottom < ob.bottom + border_nm - sag_nm - tol or hb.top > ob.top - border_nm + sag_nm + tol):
        fail(f"holes bbox {hb} not inside the outline {ob} less the border {border_nm} nm")

    if holes > flat_limit:
        res["flat_checks"] = f"skipped: {holes} holes > --flat-limit {flat_limit}"
        print(json.dumps(res))
        return
    it = top.begin_shapes_rec
    rh = db.Region(it(L["holes"]))
    rw = db.Region(it(L["walls"]))
    ro = db.Region(it(L["outline"]))
    rh_m = rh.merged()
    hole_area_nm2 = s["hole_area_mm2"] * 1e12
    a_nm = (lit["pitch_mm"] - lit["wall_mm"]) * 1e6
    g_nm = lit["wall_mm"] * 1e6
    area = rh_m.area()
    want = holes * hole_area_nm2
    # Rounding the hole's vertices to the 1 nm grid changes its area by < perimeter x 1 nm.
    per = (4.0 if lit["lattice"] == "square" else 2.0 * math.sqrt(3)) * a_nm
    res["merged_hole_area_rel_error"] = abs(area - want) / want
    if abs(area - want) > holes * per * 1.0:
        fail(f"merged hole area {area} nm^2 != holes x hole area {want} nm^2 (holes overlap?)")
    sp = rh_m.space_check(int(round(g_nm)) - 2)
    if sp.count() != 0:
        e = list(sp.each())[0]
        fail(f"space_check(g = {g_nm} nm) finds {sp.count()} violations, e.g. {e}")
    # Projection metric: a hexagon is a wide across its flats; the Euclidean metric would
    # measure between non-opposite edges near a corner, which is not a width.
    wd = rh_m.width_check(int(round(a_nm)) - 2, False, db.Metrics.Projection)
    if wd.count() != 0:
        fail(f"width_check(a = {a_nm} nm) finds {wd.count()} violations")
    res["space_check_g_violations"] = 0
    res["width_check_a_violations"] = 0
    # Every hole inside the outline less the border (circles: less the sagitta too).
    inner = ro.merged().sized(-int(math.floor(border_nm - sag_nm - 2)))
    outside = rh_m - inner
    if not outside.is_empty():
        fail(f"{outside.count()} hole pieces outside the outline less the border")
    # Walls: the outline less the holes, without overlaps.
    o_area = ro.merged().area()
    w_area = rw.merged().area()
    overlap = (rw.merged() & rh_m).area()
    wsum = rw.area()  # unmerged: pieces counted separately
    perim_nm = ro.merged().perimeter() + holes * per
    res["walls_area_rel_error"] = abs(w_area + area - o_area) / o_area
    if abs(w_area + area - o_area) > 2.0 * perim_nm:
        fail(f"walls {w_area} + holes {area} != outline {o_area} nm^2")
    if overlap > perim_nm:
        fail(f"walls overlap holes by {overlap} nm^2")
    if abs(wsum - w_area) > 2.0 * perim_nm:
        fail(f"wall pieces overlap each other: sum {wsum} vs merged {w_area} nm^2")
    outside_w = rw.merged() - ro.merged()
    if outside_w.area() > perim_nm:
        fail(f"walls extend outside the outline by {outside_w.area()} nm^2")
    print(json.dumps(res))


# --------------------------------------------------------------------------- GWL

def parse_gwl(job_dir):
    """Returns (settings, segments): segments are (x0, y0, x1, y1, z) in absolute um, built from
    the stage positions of job.gwl and the relative coordinates of each included block."""
    settings = {}
    segs = []
    blocks = []
    sx = sy = None

    def run_block(name, x0, y0):
        pts = []
        out = []
        maxr = 0.0
        with open(os.path.join(job_dir, name)) as f:
            for line in f:
                line = line.split("%", 1)[0].strip()
                if not line:
                    continue
                if line == "Write":
                    if len(pts) < 2:
                        fail(f"{name}: a Write with {len(pts)} points")
                    for p, q in zip(pts, pts[1:]):
                        if abs(p[2] - q[2]) > 1e-9:
                            fail(f"{name}: a trajectory leaves its slice")
                        out.append((p[0] + x0, p[1] + y0, q[0] + x0, q[1] + y0, p[2]))
                    pts = []
                    continue
                parts = line.split()
                if len(parts) != 3:
                    fail(f"{name}: unexpected line {line!r}")
                x, y, z = map(float, parts)
                maxr = max(maxr, abs(x), abs(y))
                pts.append((x, y, z))
        if pts:
            fail(f"{name}: points after the last Write")
        return out, maxr

    cache = {}
    with open(os.path.join(job_dir, "job.gwl")) as f:
        for line in f:
            line = line.split("%", 1)[0].strip()
            if not line:
                continue
            parts = line.split()
            cmd = parts[0]
            if cmd == "StageGotoX":
                sx = float(parts[1])
            elif cmd == "StageGotoY":
                sy = float(parts[1])
            elif cmd == "include":
                if sx is None or sy is None:
                    fail("include before any stage move")
                name = parts[1]
                if name not in cache:
                    cache[name] = run_block(name, 0.0, 0.0)
                rel, maxr = cache[name]
                blocks.append((name, sx, sy, maxr))
                segs.extend((a + sx, b + sy, c + sx, d + sy, z) for a, b, c, d, z in rel)
            elif cmd in ("GalvoScanMode", "PiezoScanMode", "ContinuousMode", "PulsedMode"):
                settings[cmd] = True
            elif cmd in ("LaserPower", "ScanSpeed", "FindInterfaceAt", "PowerScaling"):
                settings[cmd] = float(parts[1])
            else:
                fail(f"job.gwl: unexpected command {line!r}")
    return settings, segs, blocks


def check_gwl(out):
    import numpy as np

    s = load_summary(out)
    lit = s["litho"]
    tp = s["two_photon"]
    job = os.path.join(out, "gwl")
    settings, segs, blocks = parse_gwl(job)
    for k in ("LaserPower", "ScanSpeed", "FindInterfaceAt"):
        if k not in settings:
            fail(f"job.gwl sets no {k}")
    if not (settings.get("GalvoScanMode") or settings.get("PiezoScanMode")):
        fail("job.gwl sets no scan mode")
    H = lit["height_mm"] * 1e3
    w = lit["pitch_mm"] * 1e3
    g = lit["wall_mm"] * 1e3
    a = w - g
    hatch = tp["hatch_um"]
    field = tp["field_um"]
    S = np.array([[p[0], p[1], p[2], p[3], p[4]] for p in segs])
    zs = np.unique(np.round(S[:, 4], 6))
    res = {"segments": len(segs), "blocks": len(blocks), "files": len(set(b[0] for b in blocks)),
           "z_min": float(zs.min()), "z_max": float(zs.max()), "slices": len(zs)}
    if abs(zs.min()) > 1e-6 or abs(zs.max() - H) > 1e-6:
        fail(f"z range {zs.min()}..{zs.max()} um, expected 0..{H}")
    maxr = max(b[3] for b in blocks)
    res["max_block_half_extent_um"] = maxr
    if maxr > field / 2 + 1e-6:
        fail(f"a block reaches {maxr} um from its stage position, beyond half the {field} um field")
    if len(zs) > 1 and np.max(np.diff(zs)) > tp["slice_um"] + 1e-6:
        fail("slice distance above the setting")

    # Mid-height slices: the two nearest slices (one hatched along x, one along y).
    mid = zs[np.argsort(np.abs(zs - H / 2))[:2]]
    # Hole centres from the mask, read by gdstk (not from soller's summary): the job must leave
    # exactly the mask's holes open.
    import gdstk
    lm = lit["layers"]["holes"]
    lib = gdstk.read_gds(os.path.join(out, "collimator.gds"))
    top = lib.top_level()[0].copy("flat").flatten()
    polys = [p for p in top.polygons if p.layer == lm["layer"] and p.datatype == lm["datatype"]]
    if len(polys) != s["holes"]:
        fail(f"gdstk flattens {len(polys)} holes, summary says {s['holes']}")
    centres = np.array([p.points.mean(axis=0) for p in polys])
    rng = np.random.default_rng(1)
    pick = rng.choice(len(centres), size=min(400, len(centres)), replace=False)
    hole_pts = centres[pick]
    # Wall cores: midpoints between a hole and its nearest neighbours at one pitch.
    wall_pts = []
    for c in hole_pts:
        d = np.hypot(centres[:, 0] - c[0], centres[:, 1] - c[1])
        for k in np.where(np.abs(d - w) < 1e-3)[0]:
            wall_pts.append((c + centres[k]) / 2)
    wall_pts = np.array(wall_pts)
    if len(wall_pts) == 0:
        fail("no neighbouring holes to sample walls between")

    def dist_to_segments(P, seg):
        x0, y0, x1, y1 = seg[:, 0], seg[:, 1], seg[:, 2], seg[:, 3]
        dx, dy = x1 - x0, y1 - y0
        L2 = np.maximum(dx * dx + dy * dy, 1e-18)
        out = np.empty(len(P))
        for k, (px, py) in enumerate(P):
            t = np.clip(((px - x0) * dx + (py - y0) * dy) / L2, 0, 1)
            d = np.hypot(x0 + t * dx - px, y0 + t * dy - py)
            out[k] = d.min() if len(d) else np.inf
        return out

    worst_wall = 0.0
    for z in mid:
        seg = S[np.abs(S[:, 4] - z) < 1e-6]
        # Only segments near the sampled points matter; the full distance is exact anyway.
        dw = dist_to_segments(wall_pts, seg)
        worst_wall = max(worst_wall, float(dw.max()))
        if dw.max() > hatch:
            k = int(np.argmax(dw))
            fail(f"wall core at {wall_pts[k]} um, z = {z}: nearest written line {dw[k]} um > hatch {hatch} um")
        # Hole cores (the hole less a hatch-wide margin) are never crossed.
        dh = dist_to_segments(hole_pts, seg)
        inr = a / 2  # inradius of the hole: half the side (square), half across flats (hexagon)
        if dh.min() < inr - hatch:
            k = int(np.argmin(dh))
            fail(f"a line passes {dh[k]} um from the hole centre {hole_pts[k]} (inradius {inr} um)")
    res["worst_wall_core_distance_um"] = worst_wall
    res["wall_samples"] = len(wall_pts)
    res["hole_samples"] = len(hole_pts)
    length = float(np.hypot(S[:, 2] - S[:, 0], S[:, 3] - S[:, 1]).sum())
    res["path_length_um"] = length
    want = tp["path_length_um"]
    if abs(length - want) > 1e-6 * want + 1e-3:
        fail(f"rebuilt path length {length} um != summary {want} um")
    print(json.dumps(res))


def main():
    if len(sys.argv) < 3:
        fail(__doc__)
    mode, out = sys.argv[1], sys.argv[2]
    flat_limit = 200_000
    if "--flat-limit" in sys.argv:
        flat_limit = int(sys.argv[sys.argv.index("--flat-limit") + 1])
    if mode == "gds":
        check_gds(out, flat_limit)
    elif mode == "gwl":
        check_gwl(out)
    else:
        fail(f"unknown mode {mode}")


if __name__ == "__main__":
    main()
