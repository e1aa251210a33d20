"""FreeCAD's reading of a STEP file, run inside Debian's FreeCAD: `freecadcmd check_freecad.py`.

freecadcmd passes no arguments to a script, so the file comes in $SOLLER_STEP. `Part.read`
(OpenCascade's STEPControl_Reader with FreeCAD's settings) loads the file; the script
prints one line `SOLLER_JSON {...}` with the time it took, the solids and the volume (mm³),
and the caller asserts on them. FreeCAD 0.20's headless `Import.insert` crashes on
assemblies (measured), so `Part.read` is what a headless check can use.
"""

import json
import os
import time

import FreeCAD
import Part

path = os.environ["SOLLER_STEP"]
t0 = time.perf_counter()
shape = Part.read(path)
t1 = time.perf_counter()
box = shape.BoundBox
print(
    "SOLLER_JSON "
    + json.dumps(
        {
            "freecad": ".".join(FreeCAD.Version()[:3]),
            "file": path,
            "read_s": t1 - t0,
            "solids": len(shape.Solids),
            "volume_mm3": shape.Volume,
            "bbox": [[box.XMin, box.YMin, box.ZMin], [box.XMax, box.YMax, box.ZMax]],
        }
    )
)
