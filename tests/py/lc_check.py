"""Independent checks of soller's LC outputs (run by tests/lc_external.rs).

usage: lc_check.py OUT_DIR EXPECT.json

EXPECT.json holds what the Rust test derived from the design, not from the files:
  slits, film_side_mm, film_volume_mm3, thickness_mm, layers (names in order),
  collimator: null or {"genus": G, "volume_mm3": V, "height_mm": H}.

Checks, each failing loudly:
  * lc_cut.dxf (ezdxf): exactly 1 closed LWPOLYLINE on layer OUTLINE and `slits` closed
    LWPOLYLINEs on layer SLITS, nothing else in model space; $INSUNITS = 4 (mm); the outline
    spans the film side.
  * lc_cut.svg (xml.etree): 1 path in group "outline", `slits` paths in group "slits", every
    path closed (ends with Z); width/height in mm.
  * lc.stl, lc.glb (trimesh and manifold3d): watertight, consistently wound, genus = slits,
    volume = film area x thickness (to 1e-6), positive.
  * assembly.glb (trimesh scene and manifold3d): one node per part, named; each part's mesh in
    its scene transform is watertight with the expected genus and volume; the LC layers are
    stacked under the collimator at z = -(i+1) t .. -i t (glTF Y), each with its own material.
"""

import json
import sys
import xml.etree.ElementTree as ET

import ezdxf
import manifold3d
import numpy as np
import trimesh

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what)
    else:
        print("ok:  ", what)


def genus_of(mesh):
    # Single-component closed surface: chi = 2 - 2g.
    return (2 - mesh.euler_number) // 2


def manifold_genus_volume(vertices, faces):
    m = manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.ascontiguousarray(vertices, dtype=np.float32),
            tri_verts=np.ascontiguousarray(faces, dtype=np.uint32),
        )
    )
    return m.status(), m.genus(), m.volume()


def check_solid(label, mesh, genus, volume, rel=1e-6):
    check(mesh.is_watertight, f"{label}: trimesh watertight")
    check(mesh.is_winding_consistent, f"{label}: trimesh winding consistent")
    g = genus_of(mesh)
    check(g == genus, f"{label}: trimesh genus {g} == {genus}")
    check(
        abs(mesh.volume - volume) <= rel * abs(volume),
        f"{label}: trimesh volume {mesh.volume!r} == {volume!r} (rel {rel})",
    )
    status, mg, mv = manifold_genus_volume(mesh.vertices, mesh.faces)
    check(str(status).endswith("NoError"), f"{label}: manifold3d status {status}")
    check(mg == genus, f"{label}: manifold3d genus {mg} == {genus}")
    # manifold3d works in float32: allow 1e-5.
    check(
        abs(mv - volume) <= 1e-5 * abs(volume),
        f"{label}: manifold3d volume {mv!r} == {volume!r}",
    )


def main():
    out, expect_path = sys.argv[1], sys.argv[2]
    with open(expect_path) as f:
        ex = json.load(f)
    slits = ex["slits"]
    side = ex["film_side_mm"]
    vol = ex["film_volume_mm3"]
    t = ex["thickness_mm"]

    # DXF.
    doc = ezdxf.readfile(f"{out}/lc_cut.dxf")
    msp = list(doc.modelspace())
    outline = [e for e in msp if e.dxftype() == "LWPOLYLINE" and e.dxf.layer == "OUTLINE"]
    slit_pl = [e for e in msp if e.dxftype() == "LWPOLYLINE" and e.dxf.layer == "SLITS"]
    check(len(msp) == 1 + slits, f"dxf: {len(msp)} entities == {1 + slits}")
    check(len(outline) == 1, f"dxf: {len(outline)} outline polylines == 1")
    check(len(slit_pl) == slits, f"dxf: {len(slit_pl)} slit polylines == {slits}")
    check(all(e.closed for e in outline + slit_pl), "dxf: every polyline closed")
    check(doc.header.get("$INSUNITS") == 4, "dxf: $INSUNITS = 4 (mm)")
    if outline:
        pts = np.array([p[:2] for p in outline[0].get_points()])
        span = pts.max(axis=0) - pts.min(axis=0)
        check(np.allclose(span, [side, side], rtol=0, atol=1e-9), f"dxf: outline spans {span} == {side}")
        check(len(pts) == 4, "dxf: outline has 4 vertices")
    # Every slit lies inside the outline.
    inside = all(
        np.all(np.abs(np.array([p[:2] for p in e.get_points()])) < side / 2) for e in slit_pl
    )
    check(inside, "dxf: every slit inside the outline")

    # SVG.
    ns = {"svg": "http://www.w3.org/2000/svg"}
    root = ET.parse(f"{out}/lc_cut.svg").getroot()
    groups = {g.get("id"): g for g in root.findall("svg:g", ns)}
    n_out = len(groups["outline"].findall("svg:path", ns)) if "outline" in groups else -1
    n_sl = len(groups["slits"].findall("svg:path", ns)) if "slits" in groups else -1
    all_paths = root.findall(".//svg:path", ns)
    check(n_out == 1, f"svg: {n_out} outline paths == 1")
    check(n_sl == slits, f"svg: {n_sl} slit paths == {slits}")
    check(len(all_paths) == 1 + slits, f"svg: {len(all_paths)} paths == {1 + slits}")
    check(all(p.get("d").strip().endswith("Z") for p in all_paths), "svg: every path closed")
    check(root.get("width", "").endswith("mm"), "svg: width in mm")

    # Film solids.
    stl = trimesh.load(f"{out}/lc.stl", force="mesh")
    check_solid("lc.stl", stl, slits, vol)
    glb = trimesh.load(f"{out}/lc.glb", force="mesh")
    check_solid("lc.glb (m^3 -> mm^3)", glb.copy().apply_scale(1000.0), slits, vol)

    # Assembly.
    scene = trimesh.load(f"{out}/assembly.glb", force="scene")
    nodes = scene.graph.nodes_geometry
    names = ([] if ex["collimator"] is None else ["collimator"]) + [
        f"lc layer {i}: {n}" for i, n in enumerate(ex["layers"])
    ]
    check(sorted(nodes) == sorted(names), f"assembly: nodes {sorted(nodes)} == {sorted(names)}")
    materials = set()
    for name in names:
        if name not in nodes:
            continue
        transform, geom = scene.graph[name]
        mesh = scene.geometry[geom].copy()
        mesh.apply_transform(transform)
        mesh.apply_scale(1000.0)
        materials.add(mesh.visual.material.name if hasattr(mesh.visual, "material") else None)
        # glTF Y up: soller z = glTF Y.
        zlo, zhi = mesh.bounds[0][1], mesh.bounds[1][1]
        if name == "collimator":
            c = ex["collimator"]
            check_solid("assembly collimator", mesh, c["genus"], c["volume_mm3"])
            check(abs(zlo) < 1e-6 and abs(zhi - c["height_mm"]) < 1e-4, f"assembly collimator z {zlo}..{zhi}")
        else:
            i = int(name.split(":")[0].split()[-1])
            check_solid(f"assembly {name}", mesh, slits, vol)
            check(
                abs(zlo + (i + 1) * t) < 1e-5 and abs(zhi + i * t) < 1e-5,
                f"assembly {name}: z {zlo:.6f}..{zhi:.6f} == {-(i + 1) * t}..{-i * t}",
            )
    check(len(materials) == len(names), f"assembly: one material per node ({materials})")

    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        sys.exit(1)
    print("all LC checks passed")


if __name__ == "__main__":
    main()
