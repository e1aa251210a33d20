#!/usr/bin/env python3
"""Proves the validators can tell a good mesh from a broken one, before they judge soller.

    selftest.py [--node NODE] [--gltf-validator tests/js/validate_gltf.js] [--keep DIR]

Builds known-good plates with manifold3d (make_reference_plate.py), checks that
validate_mesh.py and validate_gltf.js accept them, then breaks them one way at a time (the
summary kept consistent with the file, so only the intended defect remains) and checks that
each is rejected with the expected message. Exit 0 only when every case behaves.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
DESIGNS = ROOT / "tests" / "designs"
PY = sys.executable


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def reference(design: str, out: Path, *flags) -> Path:
    r = run([PY, str(HERE / "make_reference_plate.py"), str(DESIGNS / f"{design}.json"), "--out", str(out), *flags])
    if r.returncode != 0:
        sys.exit(f"selftest: make_reference_plate failed for {design}:\n{r.stderr}")
    return out


def refresh_summary(out: Path, **changes) -> None:
    """Re-hash the files (so only the intended defect remains) and apply field changes."""
    s = json.loads((out / "summary.json").read_text())
    for ent in s["files"]:
        data = (out / ent["path"]).read_bytes()
        ent["bytes"] = len(data)
        ent["sha256"] = hashlib.sha256(data).hexdigest()
    s.update(changes)
    (out / "summary.json").write_text(json.dumps(s, indent=2))


STL_REC = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def stl_read(p: Path):
    data = p.read_bytes()
    (n,) = struct.unpack_from("<I", data, 80)
    return data[:80], np.frombuffer(data, dtype=STL_REC, count=n, offset=84).copy()


def stl_write(p: Path, header: bytes, rec) -> None:
    p.write_bytes(header + struct.pack("<I", len(rec)) + rec.tobytes())


def glb_split(p: Path):
    data = p.read_bytes()
    jlen = struct.unpack_from("<I", data, 12)[0]
    gltf = json.loads(data[20:20 + jlen])
    rest = data[20 + jlen:]  # BIN chunk with its header
    return gltf, rest


def glb_join(p: Path, gltf: dict, rest: bytes) -> None:
    j = json.dumps(gltf, separators=(",", ":")).encode()
    j += b" " * (-len(j) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + rest
    p.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


# --------------------------------------------------------------------------- the breakages
def drop_triangle_stl(out: Path):
    h, rec = stl_read(out / "collimator.stl")
    stl_write(out / "collimator.stl", h, rec[1:])
    refresh_summary(out, triangles=len(rec) - 1)


def flip_triangle_stl(out: Path):
    h, rec = stl_read(out / "collimator.stl")
    rec["v"][0] = rec["v"][0][[0, 2, 1]]
    rec["n"][0] = -rec["n"][0]  # keep the facet normal consistent with the new winding
    stl_write(out / "collimator.stl", h, rec)
    refresh_summary(out)


def stretch_height_stl(out: Path):
    h, rec = stl_read(out / "collimator.stl")
    rec["v"][..., 2] *= np.float32(1.001)
    stl_write(out / "collimator.stl", h, rec)
    s = json.loads((out / "summary.json").read_text())
    s["bbox_mm"][1][2] *= 1.001
    (out / "summary.json").write_text(json.dumps(s))
    refresh_summary(out)


def touch_stl_header(out: Path):
    p = out / "collimator.stl"
    data = bytearray(p.read_bytes())
    data[0] ^= 0x01  # header text only: geometry intact, hash no longer matches
    p.write_bytes(bytes(data))


def summary_holes_plus_one(out: Path):
    s = json.loads((out / "summary.json").read_text())
    refresh_summary(out, holes=s["holes"] + 1, genus=s["genus"] + 1)


def drop_triangle_glb(out: Path):
    import trimesh

    p = out / "collimator.glb"
    m = trimesh.load(str(p), process=False, force="mesh")
    m = trimesh.Trimesh(vertices=m.vertices, faces=m.faces[1:], process=False)
    p.write_bytes(m.export(file_type="glb"))
    refresh_summary(out)  # triangles left as in the STL: the GLB alone is broken


def wrong_accessor_max_glb(out: Path):
    p = out / "collimator.glb"
    gltf, rest = glb_split(p)
    prim = gltf["meshes"][0]["primitives"][0]
    acc = gltf["accessors"][prim["attributes"]["POSITION"]]
    acc["max"] = [x + 1.0 for x in acc["max"]]
    glb_join(p, gltf, rest)
    refresh_summary(out)


CASES = [
    # name, design, reference flags, breakage, validator, expected rc, expected message part
    ("good square/rectangle", "sq-rect-small", [], None, "mesh", 0, None),
    ("good hexagonal/circle", "hex-circle", [], None, "mesh", 0, None),
    ("good thin wall (g = 1 um)", "sq-thin-wall", [], None, "mesh", 0, None),
    ("good GLB (gltf-validator)", "sq-rect-small", [], None, "gltf", 0, None),
    ("STL: one triangle dropped", "sq-rect-small", [], drop_triangle_stl, "mesh", 1, "collimator.stl: trimesh: not watertight"),
    ("STL: one triangle flipped", "sq-rect-small", [], flip_triangle_stl, "mesh", 1, "winding not consistent"),
    ("STL: height 0.1 % too tall", "sq-rect-small", [], stretch_height_stl, "mesh", 1, "trimesh volume"),
    ("STL: bytes differ from summary sha256", "sq-rect-small", [], touch_stl_header, "mesh", 1, "sha256"),
    ("GLB: one triangle dropped", "hex-rect", [], drop_triangle_glb, "mesh", 1, "collimator.glb: trimesh: not watertight"),
    ("summary: holes + 1", "sq-rect-small", [], summary_holes_plus_one, "mesh", 1, "euler_number"),
    ("mesh+summary: a hole missing (square)", "sq-rect-small", ["--omit-hole"], None, "mesh", 1,
     "the placement rule gives 11 x 6 = 66"),
    ("mesh+summary: a hole missing (hex)", "hex-circle", ["--omit-hole"], None, "mesh", 1,
     "have no hole"),
    ("GLB in millimetres", "sq-rect-small", ["--glb-in-mm"], None, "mesh", 1, "expected H = 0.006 m"),
    ("GLB left z-up", "sq-rect-small", ["--glb-z-up"], None, "mesh", 1, "height axis"),
    ("GLB: POSITION max wrong (gltf-validator)", "sq-rect-small", [], wrong_accessor_max_glb, "gltf", 1,
     "ACCESSOR_MAX_MISMATCH"),
]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", default=os.environ.get("SOLLER_NODE", "node"))
    ap.add_argument("--gltf-validator", default=os.environ.get("SOLLER_GLTF_VALIDATOR",
                                                               str(ROOT / "tests/js/validate_gltf.js")))
    ap.add_argument("--keep", type=Path, help="keep the cases in this folder")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="soller-selftest-")) if not args.keep else args.keep
    passed = failed = 0
    try:
        for k, (name, design, flags, breakage, tool, want_rc, want_msg) in enumerate(CASES):
            out = tmp / f"case{k:02d}"
            if out.exists():
                shutil.rmtree(out)
            reference(design, out, *flags)
            if breakage:
                breakage(out)
            if tool == "mesh":
                r = run([PY, str(HERE / "validate_mesh.py"), "--summary", str(out / "summary.json"),
                         "--design", str(DESIGNS / f"{design}.json")])
            else:
                r = run([args.node, args.gltf_validator, str(out / "collimator.glb")])
            fails = [ln for ln in r.stderr.splitlines() if " FAIL " in ln or " error " in ln]
            got_msg = any(want_msg in ln for ln in r.stderr.splitlines()) if want_msg else True
            ok = r.returncode == want_rc and got_msg
            first = fails[0].split(": ", 1)[1] if fails else "(no failure)"
            verdict = "ok  " if ok else "BAD "
            print(f"selftest: {verdict} {name:42s} rc={r.returncode} (want {want_rc})  {first}")
            if not ok:
                failed += 1
                sys.stdout.write(f"---- stdout\n{r.stdout}\n---- stderr\n{r.stderr}\n")
                if want_msg and not got_msg:
                    print(f"selftest:      expected a message containing {want_msg!r}")
            else:
                passed += 1
    finally:
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"selftest: {passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
