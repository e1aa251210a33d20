"""Time OpenCascade's stock STEP import, as FreeCAD and CadQuery run it.

Usage: occ_import.py FILE [FILE ...]

For each file, in a fresh process (so that one file's memory does not slow the next), OCP's
STEPControl_Reader with its default settings (shape healing on) reads the file (ReadFile) and
transfers it to a shape (TransferRoots + OneShape). Prints one JSON line per file:
read_cpu_s, transfer_cpu_s, import_cpu_s (process CPU time), import_wall_s, faces, solids,
volume_mm3 (BRepGProp over the whole shape: the sum over the solids of an assembly).
Run by `cargo bench --bench cad_formats` (the full sizes) and by its smoke run under
`cargo test` (a small plate); it asserts nothing about time.
"""

import json
import subprocess
import sys
import time


def one(path):
    from OCP.STEPControl import STEPControl_Reader
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID
    from OCP.GProp import GProp_GProps
    from OCP.BRepGProp import BRepGProp

    w0, c0 = time.perf_counter(), time.process_time()
    reader = STEPControl_Reader()
    if reader.ReadFile(path) != IFSelect_RetDone:
        print(json.dumps({"file": path, "error": "OpenCascade could not read the file"}))
        sys.exit(1)
    c1 = time.process_time()
    reader.TransferRoots()
    shape = reader.OneShape()
    c2, w2 = time.process_time(), time.perf_counter()

    def count(kind):
        e, n = TopExp_Explorer(shape, kind), 0
        while e.More():
            n += 1
            e.Next()
        return n

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    print(json.dumps({
        "file": path,
        "volume_mm3": props.Mass(),
        "read_cpu_s": c1 - c0,
        "transfer_cpu_s": c2 - c1,
        "import_cpu_s": c2 - c0,
        "import_wall_s": w2 - w0,
        "faces": count(TopAbs_FACE),
        "solids": count(TopAbs_SOLID),
    }), flush=True)


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--one":
        one(sys.argv[2])
        return
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    for path in sys.argv[1:]:
        r = subprocess.run([sys.executable, __file__, "--one", path])
        if r.returncode != 0:
            sys.exit(r.returncode)


if __name__ == "__main__":
    main()
