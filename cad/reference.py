#!/usr/bin/env python3
"""Independent reference values for the public CAD files in this folder: Open CASCADE's own
readers (IGES, STEP) and mass properties, through the gmsh Python module 4.15 (pip install
gmsh==4.15.2). Writes reference.json beside this script: per file, OCC's face areas in OCC's face
order, their total, and the volume and bounding box (xmin, ymin, zmin, xmax, ymax, zmax) of
each solid. The tests compare sourcegrid's reading with
these values, so they run without Python.

usage: python3 cad/reference.py        (rewrites cad/reference.json)
"""
import json
import pathlib

import gmsh

here = pathlib.Path(__file__).resolve().parent
out = {"generator": None, "files": {}}
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
out["generator"] = f"Open CASCADE through gmsh {gmsh.__version__} (gmsh.model.occ.importShapes, getMass)"
files = sorted(p for p in here.rglob("*") if p.suffix.lower() in (".igs", ".iges", ".stp", ".step"))
for path in files:
    gmsh.clear()
    gmsh.model.occ.importShapes(str(path))
    gmsh.model.occ.synchronize()
    faces = [gmsh.model.occ.getMass(2, t) for _, t in gmsh.model.getEntities(2)]
    solids = [gmsh.model.occ.getMass(3, t) for _, t in gmsh.model.getEntities(3)]
    boxes = [list(gmsh.model.occ.getBoundingBox(3, t)) for _, t in gmsh.model.getEntities(3)]
    out["files"][str(path.relative_to(here))] = {
        "faces": faces,
        "area": sum(faces),
        "solid_volumes": solids,
        "solid_boxes": boxes,
    }
gmsh.finalize()
(here / "reference.json").write_text(json.dumps(out, indent=1) + "\n")
print(f"wrote {here / 'reference.json'}: {len(files)} files")
