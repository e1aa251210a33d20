"""Independent checks of soller's STEP and 3MF files.

Usage:
  check_cad.py step FILE --faces N --volume V [--rel R]
      OpenCascade (PyPI `cadquery-ocp-novtk`) reads the STEP file; there must be exactly one
      solid, made of closed shells, valid for BRepCheck, with N faces and volume V mm³ within
      relative R (OpenCascade converts lengths to millimetres, so a wrong unit shows as a
      volume off by 10^3k). Reports the time to read and to transfer (read_s, transfer_s,
      import_s), the most wires on one face (max_face_wires), the faces per surface kind
      (face_surfaces: plane, cylinder, ...) and the distinct cylinder radii (cylinder_radii).
  check_cad.py assembly FILE --solids N --volume V --cell-volume C --height H [--bbox ...]
          [--centres JSON]
      The instanced assembly, read by STEPControl_Reader and by STEPCAFControl_Reader (as
      FreeCAD does): N solids (cells + rim) with total volume V, the N − 1 cells of volume C
      each, their centroids at the given lattice positions (x, y) and z = H/2, the bounding
      box; the XCAF tree has one free shape holding the products of --names (default
      collimator, row-1, cell, rim).
  check_cad.py 3mf FILE --vertices N --triangles T --holes G --volume V [--rel R]
      The package is unzipped, its parts parsed as XML (well-formed), the model must be in
      millimetres with one object whose mesh has N vertices (no two equal) and T triangles;
      trimesh (with lxml and networkx) then loads the file and must find a watertight,
      winding-consistent mesh with Euler number 2 − 2·G and volume V within R.

Prints one JSON line with what was measured; exits 1 on any failed check, 2 on bad usage.
"""

import argparse
import json
import sys
import zipfile
import xml.etree.ElementTree as ET

CORE = "{http://schemas.microsoft.com/3dmanufacturing/core/2015/02}"


def fail(msg, found):
    found["error"] = msg
    print(json.dumps(found))
    sys.exit(1)


def rel_err(a, b):
    return abs(a - b) / abs(b)


def check_step(args):
    from OCP.STEPControl import STEPControl_Reader
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopAbs import TopAbs_SOLID, TopAbs_SHELL, TopAbs_FACE
    from OCP.TopoDS import TopoDS
    from OCP.BRep import BRep_Tool
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.GProp import GProp_GProps
    from OCP.BRepGProp import BRepGProp

    import time

    found = {"file": args.file}
    t0 = time.perf_counter()
    reader = STEPControl_Reader()
    status = reader.ReadFile(args.file)
    t1 = time.perf_counter()
    if status != IFSelect_RetDone:
        fail(f"OpenCascade could not read the file (status {status})", found)
    reader.TransferRoots()
    shape = reader.OneShape()
    t2 = time.perf_counter()
    found["read_s"] = t1 - t0
    found["transfer_s"] = t2 - t1
    found["import_s"] = t2 - t0

    def count(s, kind):
        e = TopExp_Explorer(s, kind)
        n = 0
        while e.More():
            n += 1
            e.Next()
        return n

    found["solids"] = count(shape, TopAbs_SOLID)
    found["faces"] = count(shape, TopAbs_FACE)
    if found["solids"] != 1:
        fail("expected exactly one solid", found)
    e = TopExp_Explorer(shape, TopAbs_SOLID)
    solid = TopoDS.Solid(e.Current())
    shells = []
    es = TopExp_Explorer(solid, TopAbs_SHELL)
    while es.More():
        shells.append(BRep_Tool.IsClosed_s(TopoDS.Shell(es.Current())))
        es.Next()
    found["shells"] = len(shells)
    found["shells_closed"] = all(shells)
    from OCP.TopAbs import TopAbs_WIRE

    most = 0
    ef = TopExp_Explorer(solid, TopAbs_FACE)
    while ef.More():
        most = max(most, count(ef.Current(), TopAbs_WIRE))
        ef.Next()
    found["max_face_wires"] = most
    # Surface kinds of the faces, and the distinct cylinder radii (to 1e-9 mm).
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane, GeomAbs_Cylinder

    kinds = {}
    radii = set()
    ef = TopExp_Explorer(solid, TopAbs_FACE)
    while ef.More():
        a = BRepAdaptor_Surface(TopoDS.Face(ef.Current()))
        t = a.GetType()
        name = {GeomAbs_Plane: "plane", GeomAbs_Cylinder: "cylinder"}.get(t, str(t))
        kinds[name] = kinds.get(name, 0) + 1
        if t == GeomAbs_Cylinder:
            radii.add(round(a.Cylinder().Radius(), 9))
        ef.Next()
    found["face_surfaces"] = kinds
    found["cylinder_radii"] = sorted(radii)
    t3 = time.perf_counter()
    found["valid"] = BRepCheck_Analyzer(solid).IsValid()
    found["check_s"] = time.perf_counter() - t3
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(solid, props)
    found["volume_mm3"] = props.Mass()
    found["volume_rel_error"] = rel_err(found["volume_mm3"], args.volume)
    if found["shells"] != 1 or not found["shells_closed"]:
        fail("expected one closed shell", found)
    if not found["valid"]:
        fail("BRepCheck_Analyzer finds the solid invalid", found)
    if found["faces"] != args.faces:
        fail(f"expected {args.faces} faces", found)
    if not found["volume_rel_error"] <= args.rel:
        fail(f"volume differs from {args.volume} by more than {args.rel} relative", found)
    print(json.dumps(found))


def check_assembly(args):
    """The instanced STEP assembly, read twice: by the stock STEPControl_Reader (what
    CAD kernels and cadquery use) and by STEPCAFControl_Reader into an XCAF document (what
    FreeCAD's importer uses, with names and the assembly tree)."""
    from OCP.STEPControl import STEPControl_Reader
    from OCP.STEPCAFControl import STEPCAFControl_Reader
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopoDS import TopoDS
    from OCP.GProp import GProp_GProps
    from OCP.BRepGProp import BRepGProp
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib
    from OCP.TDocStd import TDocStd_Document
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.XCAFDoc import XCAFDoc_DocumentTool
    from OCP.TDF import TDF_Label
    from OCP.OCP.collections import Sequence_TDF_Label as TDF_LabelSequence
    from OCP.TDataStd import TDataStd_Name
    import time

    found = {"file": args.file}

    def solids_of(shape):
        out = []
        e = TopExp_Explorer(shape, TopAbs_SOLID)
        while e.More():
            out.append(TopoDS.Solid(e.Current()))
            e.Next()
        return out

    def volume_centre(solid):
        props = GProp_GProps()
        BRepGProp.VolumeProperties_s(solid, props)
        c = props.CentreOfMass()
        return props.Mass(), (c.X(), c.Y(), c.Z())

    def measure(shape, prefix):
        solids = solids_of(shape)
        found[prefix + "solids"] = len(solids)
        vc = [volume_centre(s) for s in solids]
        total = sum(v for v, _ in vc)
        found[prefix + "volume_mm3"] = total
        found[prefix + "volume_rel_error"] = rel_err(total, args.volume)
        if len(solids) != args.solids:
            fail(f"{prefix}: expected {args.solids} solids", found)
        if not found[prefix + "volume_rel_error"] <= args.rel:
            fail(f"{prefix}: volume differs from {args.volume} by more than {args.rel}", found)
        return solids, vc

    # 1. The stock reader.
    t0 = time.perf_counter()
    reader = STEPControl_Reader()
    if reader.ReadFile(args.file) != IFSelect_RetDone:
        fail("STEPControl_Reader could not read the file", found)
    t1 = time.perf_counter()
    reader.TransferRoots()
    shape = reader.OneShape()
    t2 = time.perf_counter()
    found["read_s"] = t1 - t0
    found["transfer_s"] = t2 - t1
    found["import_s"] = t2 - t0
    solids, vc = measure(shape, "")
    found["valid"] = all(BRepCheck_Analyzer(s).IsValid() for s in solids[: args.check_valid])
    if not found["valid"]:
        fail("BRepCheck_Analyzer finds a solid invalid", found)
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    lo, hi = box.CornerMin(), box.CornerMax()
    found["bbox"] = [[lo.X(), lo.Y(), lo.Z()], [hi.X(), hi.Y(), hi.Z()]]
    if args.bbox is not None:
        want = [args.bbox[:3], args.bbox[3:]]
        err = max(abs(a - b) for p, q in zip(found["bbox"], want) for a, b in zip(p, q))
        found["bbox_error_mm"] = err
        if err > 1e-6:
            fail(f"bounding box differs from {want}", found)
    # The cells: every solid of the cell's volume; the rest is the rim.
    cells = [c for v, c in vc if abs(v - args.cell_volume) <= 1e-9 * args.cell_volume]
    found["cells"] = len(cells)
    if len(cells) != args.solids - 1:
        fail(f"expected {args.solids - 1} cell solids of {args.cell_volume} mm3", found)
    if args.centres is not None:
        with open(args.centres) as f:
            want = sorted(tuple(c) for c in json.load(f))
        got = sorted((round(x, 6), round(y, 6)) for x, y, _ in cells)
        want = sorted((round(x, 6), round(y, 6)) for x, y in want)
        found["centres_checked"] = len(want)
        if got != want:
            bad = [c for c in got if c not in set(want)][:3]
            fail(f"cells not at their lattice positions, e.g. {bad}", found)
        zs = {round(z, 9) for _, _, z in cells}
        if zs != {round(args.height / 2, 9)}:
            fail(f"cell centroids at z = {sorted(zs)}, not H/2", found)

    # 2. The XCAF reader, as FreeCAD uses it.
    t0 = time.perf_counter()
    doc = TDocStd_Document(TCollection_ExtendedString("XmlOcaf"))
    caf = STEPCAFControl_Reader()
    caf.SetNameMode(True)
    if caf.ReadFile(args.file) != IFSelect_RetDone:
        fail("STEPCAFControl_Reader could not read the file", found)
    if not caf.Transfer(doc):
        fail("STEPCAFControl_Reader could not transfer the file", found)
    found["caf_import_s"] = time.perf_counter() - t0
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    free = TDF_LabelSequence()
    tool.GetFreeShapes(free)
    found["caf_free_shapes"] = free.Length()
    if free.Length() != 1:
        fail("expected one free shape (the collimator)", found)
    top = free.Value(1)
    names = set()
    seen = set()

    def name_of(label):
        attr = TDataStd_Name()
        if label.FindAttribute(TDataStd_Name.GetID_s(), attr):
            return attr.Get().ToExtString()
        return ""

    def walk(label):
        ref = TDF_Label()
        if tool.IsReference_s(label) and tool.GetReferredShape_s(label, ref):
            label = ref
        key = label.Tag()
        names.add(name_of(label))
        if key in seen:
            return
        seen.add(key)
        comps = TDF_LabelSequence()
        tool.GetComponents_s(label, comps, False)
        for k in range(1, comps.Length() + 1):
            walk(comps.Value(k))

    walk(top)
    found["caf_top_name"] = name_of(top)
    want_names = args.names.split(",")
    found["caf_names"] = sorted(n for n in names if n in want_names)
    for n in want_names:
        if n not in names:
            fail(f"XCAF: no product named {n}", found)
    measure(tool.GetShape_s(top), "caf_")
    print(json.dumps(found))


def check_3mf(args):
    found = {"file": args.file}
    with zipfile.ZipFile(args.file) as z:
        names = z.namelist()
        found["parts"] = names
        for required in ("[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"):
            if required not in names:
                fail(f"missing part {required}", found)
        if z.testzip() is not None:
            fail("a ZIP entry is corrupt", found)
        types = ET.fromstring(z.read("[Content_Types].xml"))
        exts = {d.get("Extension"): d.get("ContentType") for d in types}
        if exts.get("model") != "application/vnd.ms-package.3dmanufacturing-3dmodel+xml":
            fail("content type of .model is wrong", found)
        rels = ET.fromstring(z.read("_rels/.rels"))
        targets = [r.get("Target") for r in rels]
        if "/3D/3dmodel.model" not in targets:
            fail("no relationship to /3D/3dmodel.model", found)
        model = ET.fromstring(z.read("3D/3dmodel.model"))
    found["unit"] = model.get("unit")
    if model.tag != CORE + "model" or found["unit"] != "millimeter":
        fail("root must be a 3MF Core <model unit=\"millimeter\">", found)
    objects = model.findall(f"{CORE}resources/{CORE}object")
    found["objects"] = len(objects)
    if len(objects) != 1:
        fail("expected one object", found)
    verts = objects[0].findall(f"{CORE}mesh/{CORE}vertices/{CORE}vertex")
    tris = objects[0].findall(f"{CORE}mesh/{CORE}triangles/{CORE}triangle")
    found["vertices"] = len(verts)
    found["triangles"] = len(tris)
    coords = {(v.get("x"), v.get("y"), v.get("z")) for v in verts}
    found["distinct_vertices"] = len(coords)
    if len(verts) != args.vertices or len(tris) != args.triangles:
        fail(f"expected {args.vertices} vertices and {args.triangles} triangles", found)
    if len(coords) != len(verts):
        fail("duplicate vertices", found)
    if len(model.findall(f"{CORE}build/{CORE}item")) != 1:
        fail("expected one build item", found)

    import trimesh

    mesh = trimesh.load(args.file, force="mesh", process=False)
    found["trimesh_vertices"] = len(mesh.vertices)
    found["trimesh_faces"] = len(mesh.faces)
    found["watertight"] = bool(mesh.is_watertight)
    found["winding_consistent"] = bool(mesh.is_winding_consistent)
    found["euler_number"] = int(mesh.euler_number)
    found["volume_mm3"] = float(mesh.volume)
    found["volume_rel_error"] = rel_err(found["volume_mm3"], args.volume)
    if found["trimesh_vertices"] != args.vertices or found["trimesh_faces"] != args.triangles:
        fail("trimesh sees different counts", found)
    if not (found["watertight"] and found["winding_consistent"]):
        fail("trimesh: not watertight or winding inconsistent", found)
    if found["euler_number"] != 2 - 2 * args.holes:
        fail(f"euler number must be {2 - 2 * args.holes}", found)
    if not found["volume_rel_error"] <= args.rel:
        fail(f"volume differs from {args.volume} by more than {args.rel} relative", found)
    print(json.dumps(found))


def main():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("step")
    s.add_argument("file")
    s.add_argument("--faces", type=int, required=True)
    s.add_argument("--volume", type=float, required=True)
    s.add_argument("--rel", type=float, default=1e-6)
    a = sub.add_parser("assembly")
    a.add_argument("file")
    a.add_argument("--solids", type=int, required=True)
    a.add_argument("--volume", type=float, required=True)
    a.add_argument("--cell-volume", type=float, required=True)
    a.add_argument("--height", type=float, required=True)
    a.add_argument("--rel", type=float, default=1e-9)
    a.add_argument("--bbox", type=float, nargs=6)
    a.add_argument("--centres", help="JSON list of the expected [x, y] cell centres")
    a.add_argument("--check-valid", type=int, default=50, help="solids checked by BRepCheck")
    a.add_argument("--names", default="collimator,cell,rim,row-1",
                   help="products the XCAF tree must name, comma-separated")
    t = sub.add_parser("3mf")
    t.add_argument("file")
    t.add_argument("--vertices", type=int, required=True)
    t.add_argument("--triangles", type=int, required=True)
    t.add_argument("--holes", type=int, required=True)
    t.add_argument("--volume", type=float, required=True)
    t.add_argument("--rel", type=float, default=1e-9)
    args = p.parse_args()
    if args.cmd == "step":
        check_step(args)
    elif args.cmd == "assembly":
        check_assembly(args)
    else:
        check_3mf(args)


if __name__ == "__main__":
    main()
