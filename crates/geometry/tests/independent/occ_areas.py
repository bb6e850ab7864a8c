#!/usr/bin/env python3
"""Independent face areas of an IGES file: Open CASCADE's IGES reader and surface mass
properties, through the gmsh Python module (pip install gmsh). Prints one line `area A` per
face (Open CASCADE may print its own messages too)."""
import sys

import gmsh

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.occ.importShapes(sys.argv[1])
gmsh.model.occ.synchronize()
for dim, tag in gmsh.model.getEntities(2):
    print("area", repr(gmsh.model.occ.getMass(dim, tag)))
gmsh.finalize()
