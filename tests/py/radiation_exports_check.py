"""Reads soller's simulation exports back with the tools users open them with (issue 25).

Usage: radiation_exports_check.py OUT_DIR  -> JSON on stdout.

* NeXus: runs the shipped nexus/write_nxs.py (h5py) to make an .nxs, reads it back with h5py
  and nexusformat (nxload), checks every field name, type enumeration and unit category
  against the NXcollimator NXDL shipped inside nexusformat, and runs nexusformat's own
  validator (validate_file: its warning and error counts are reported).
* GATE: opengate is not installable here in reasonable size (opengate_core bundles Geant4
  and downloads the Geant4 data sets, over 1 GB, on first import). The snippet is parsed with
  ast, every opengate name and volume attribute it uses is checked against OPENGATE_API
  (transcribed from opengate's source, cited below), and the snippet is executed against a
  recorder of that API whose RepeatParametrisedVolume places copies exactly as
  GateRepeatParameterisation::SetUserInfo does (start + i*translation + of*offset); the
  placed holes are returned.
* McStas: the COMPONENT line's parameters are parsed and checked against
  Collimator_linear's SETTING PARAMETERS (mcstas-comps/optics/Collimator_linear.comp).
"""
import ast
import json
import math
import re
import subprocess
import sys
import tempfile
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
from scipy.spatial import cKDTree
import nexusformat
import nexusformat.nexus as nx
from nexusformat.nexus import validate as nxvalidate

# opengate 10 (OpenGATE/opengate, opengate/geometry/volumes.py and solids.py): the user_info
# of each volume type the snippet may use, plus VolumeBase's own (name, mother, material,
# translation, rotation, build_physical_volume, color).
VOLUME_BASE = {"name", "mother", "material", "translation", "rotation", "build_physical_volume", "color"}
OPENGATE_API = {
    "BoxVolume": {"size"},
    "TubsVolume": {"rmin", "rmax", "dz", "sphi", "dphi"},
    "PolyhedraVolume": {"phi_start", "phi_total", "num_side", "num_zplanes", "zplane", "radius_inner", "radius_outer"},
    "RepeatParametrisedVolume": {"linear_repeat", "offset", "offset_nb", "start"},
}
ADD_VOLUME_TYPES = {"Box": "BoxVolume", "Tubs": "TubsVolume", "Polyhedra": "PolyhedraVolume"}
G4_UNITS = {"mm": 1.0, "deg": math.pi / 180.0, "g_cm3": 6.241509074460763e18}
# McStas Collimator_linear.comp: SETTING PARAMETERS.
MCSTAS_PARAMS = {"xmin", "xmax", "ymin", "ymax", "xwidth", "yheight", "length", "divergence", "transmission", "divergenceV"}


class Volume:
    def __init__(self, type_name, name=None, **kw):
        object.__setattr__(self, "_type", type_name)
        object.__setattr__(self, "_attrs", {"name": name})
        for k, v in kw.items():
            setattr(self, k, v)

    def __setattr__(self, key, value):
        allowed = VOLUME_BASE | OPENGATE_API[self._type]
        if key not in allowed:
            raise AttributeError(f"{self._type} has no user_info '{key}' in opengate")
        self._attrs[key] = value

    def __getattr__(self, key):
        try:
            return self._attrs[key]
        except KeyError:
            raise AttributeError(key)


class Repeat(Volume):
    def __init__(self, repeated_volume, **kw):
        super().__init__("RepeatParametrisedVolume", name=f"{repeated_volume.name}_param", **kw)
        self._attrs["repeated_volume"] = repeated_volume
        self._attrs["mother"] = repeated_volume.mother
        self._attrs["offset"] = [0, 0, 0]
        self._attrs["offset_nb"] = 1
        self._attrs["start"] = "auto"
        repeated_volume._attrs["build_physical_volume"] = False

    def translations(self):
        # GateRepeatParameterisation::SetUserInfo, in its order.
        n = self.linear_repeat
        t = self.translation
        start = self.start
        if start == "auto":
            start = [-(x - 1) * y / 2.0 for x, y in zip(n, t)]
        out = []
        for of in range(self.offset_nb):
            for i in range(n[0]):
                for j in range(n[1]):
                    for k in range(n[2]):
                        out.append([start[c] + [i, j, k][c] * t[c] + of * self.offset[c] for c in range(3)])
        return out


class Recorder:
    def __init__(self):
        self.volumes = {}
        self.materials = {}
        outer = self

        class Db:
            def add_material_weights(self, *args):
                outer.materials[args[0]] = args

        class Vm:
            material_database = Db()

            def add_volume(self, v):
                if v.name in outer.volumes:
                    raise ValueError(f"volume {v.name} added twice")
                outer.volumes[v.name] = v
                return v

        self.volume_manager = Vm()

    def add_volume(self, type_name, name):
        return self.volume_manager.add_volume(Volume(ADD_VOLUME_TYPES[type_name], name=name))


def fake_opengate(recorder):
    og = types.ModuleType("opengate")
    og.g4_units = types.SimpleNamespace(**G4_UNITS)
    og.Simulation = lambda: recorder
    geometry = types.ModuleType("opengate.geometry")
    volumes = types.ModuleType("opengate.geometry.volumes")
    volumes.BoxVolume = lambda **kw: Volume("BoxVolume", **kw)
    volumes.TubsVolume = lambda **kw: Volume("TubsVolume", **kw)
    volumes.PolyhedraVolume = lambda **kw: Volume("PolyhedraVolume", **kw)
    volumes.RepeatParametrisedVolume = lambda repeated_volume, **kw: Repeat(repeated_volume, **kw)
    og.geometry = geometry
    geometry.volumes = volumes
    return {"opengate": og, "opengate.geometry": geometry, "opengate.geometry.volumes": volumes}


def check_gate(path):
    src = path.read_text(encoding="utf-8")
    tree = ast.parse(src)
    imported = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported += [(node.module, a.name) for a in node.names]
        elif isinstance(node, ast.Import):
            imported += [(a.name, None) for a in node.names]
    for mod, name in imported:
        assert mod in ("opengate", "opengate.geometry.volumes"), mod
        assert name is None or name in OPENGATE_API, name
    rec = Recorder()
    saved = {k: sys.modules.get(k) for k in ("opengate", "opengate.geometry", "opengate.geometry.volumes")}
    sys.modules.update(fake_opengate(rec))
    try:
        ns = {"__name__": "soller_gate"}
        exec(compile(tree, str(path), "exec"), ns)
        plate, repeaters = ns["add_collimator"](rec, mother="world", name="collimator")
    finally:
        for k, v in saved.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v
    mm = G4_UNITS["mm"]
    holes = []
    hole_shapes = set()
    for rep in repeaters:
        hole = rep.repeated_volume
        assert hole.mother == plate.name and rep.mother == plate.name
        assert hole.build_physical_volume is False
        if hole._type == "PolyhedraVolume":
            shape = ("hexagon", hole.num_side, round(hole.phi_start / G4_UNITS["deg"], 9),
                     round(hole.radius_outer[0] * 2 / mm, 9), round((hole.zplane[1] - hole.zplane[0]) / mm, 9))
        else:
            shape = ("square", 4, 0.0, round(hole.size[0] / mm, 9), round(hole.size[2] / mm, 9))
        hole_shapes.add(shape)
        holes += [[p[0] / mm, p[1] / mm, p[2] / mm] for p in rep.translations()]
    # Nearest-neighbour distances (the pitch), with scipy's k-d tree.
    pts = np.array([[h[0], h[1]] for h in holes])
    dist, _ = cKDTree(pts).query(pts, k=2)
    nn = dist[:, 1]
    ys = sorted(set(round(h[1], 6) for h in holes))
    row_min = min(b - a for a, b in zip(ys, ys[1:])) if len(ys) > 1 else None
    unique = len(set((round(h[0], 6), round(h[1], 6)) for h in holes))
    mat = rec.materials[plate.material]
    return {
        "plate_type": plate._type,
        "plate_size_mm": [v / mm for v in plate.size] if plate._type == "BoxVolume" else [plate.rmax * 2 / mm, plate.rmax * 2 / mm, plate.dz * 2 / mm],
        "material": {"elements": mat[1], "weights": mat[2], "density_g_cm3": mat[3] / G4_UNITS["g_cm3"]},
        "hole_shapes": sorted(hole_shapes),
        "holes": len(holes),
        "unique_positions": unique,
        "x_range_mm": [min(h[0] for h in holes), max(h[0] for h in holes)],
        "y_range_mm": [min(h[1] for h in holes), max(h[1] for h in holes)],
        "nearest_neighbour_mm": [float(nn.min()), float(nn.max())],
        "min_row_step_mm": row_min,
        "repeated_volumes": len(repeaters),
    }


def nxdl_fields():
    base = Path(nexusformat.__file__).parent / "definitions" / "base_classes" / "NXcollimator.nxdl.xml"
    root = ET.parse(base).getroot()
    ns = {"n": "http://definition.nexusformat.org/nxdl/3.1"}
    fields = {}
    for f in root.findall("n:field", ns):
        items = [i.get("value") for i in f.findall("n:enumeration/n:item", ns)]
        fields[f.get("name")] = {"type": f.get("type"), "units": f.get("units"), "enumeration": items}
    return fields


UNIT_CATEGORY = {"NX_ANGLE": {"degrees", "rad"}, "NX_LENGTH": {"mm", "m"}, "NX_FREQUENCY": {"Hz"}}


def check_nexus(out_dir):
    spec = out_dir / "nexus" / "NXcollimator.json"
    nxs = Path(tempfile.mkdtemp()) / "collimator.nxs"
    subprocess.run([sys.executable, str(out_dir / "nexus" / "write_nxs.py"), str(spec), str(nxs)], check=True)
    nxdl = nxdl_fields()
    got = {}
    with h5py.File(nxs, "r") as h:
        g = h["entry/instrument/collimator"]
        assert g.attrs["NX_class"] == "NXcollimator"
        note = json.loads(g["soller/data"][()].decode())
        for name, d in g.items():
            if name == "soller":
                assert d.attrs["NX_class"] == "NXnote"
                continue
            v = d[()]
            v = v.decode() if isinstance(v, bytes) else float(v)
            units = d.attrs.get("units")
            rule = nxdl[name]  # KeyError: a field NXcollimator does not define
            if rule["enumeration"]:
                assert v in rule["enumeration"], (name, v)
            if rule["units"]:
                assert units in UNIT_CATEGORY[rule["units"]], (name, units)
            got[name] = {"value": v, "units": units}
    tree = nx.nxload(str(nxs))
    via_nexusformat = float(tree["entry/instrument/collimator/soller_angle"])
    summary = nxvalidate.validate_file(str(nxs))
    return {"fields": got, "note": note, "nexusformat_soller_angle": via_nexusformat, "validator": list(summary) if summary else None}


def check_mcstas(out_dir):
    text = (out_dir / "mcstas" / "collimator_linear.instr").read_text(encoding="utf-8")
    m = re.search(r"COMPONENT\s+(\w+)\s*=\s*Collimator_linear\((.*)\)\s*\nAT \(0, 0, 0\) RELATIVE PREVIOUS", text)
    assert m, text
    params = {}
    for part in m.group(2).split(","):
        k, v = part.split("=")
        params[k.strip()] = float(v)
    unknown = set(params) - MCSTAS_PARAMS
    assert not unknown, unknown
    return params


if __name__ == "__main__":
    out = Path(sys.argv[1])
    res = {"h5py": h5py.__version__, "nexusformat": nexusformat.__version__}
    if (out / "gate").exists():
        res["gate"] = check_gate(out / "gate" / "collimator.py")
    if (out / "nexus").exists():
        res["nexus"] = check_nexus(out)
    if (out / "mcstas").exists():
        res["mcstas"] = check_mcstas(out)
    print(json.dumps(res))
