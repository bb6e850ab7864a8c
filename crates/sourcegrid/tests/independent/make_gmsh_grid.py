"""Make a grid with Gmsh (another mesher): a sphere of radius 1 in the box [-4, 4]^3, sized by
the law h = min(H0 + 0.15 max(r - 1, 0), 0.8), written as .msh 4.1 ASCII, and the same grid
as binary .msh 4.1 when a second path is given.

Usage: python3 make_gmsh_grid.py OUT.msh H0 [OUT-BINARY.msh]
"""
import sys

import gmsh

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
box = gmsh.model.occ.addBox(-4, -4, -4, 8, 8, 8)
ball = gmsh.model.occ.addSphere(0, 0, 0, 1)
gmsh.model.occ.cut([(3, box)], [(3, ball)])
gmsh.model.occ.synchronize()
f = gmsh.model.mesh.field
f.add("MathEval", 1)
f.setString(1, "F", f"Min({sys.argv[2]} + 0.15*Max(Sqrt(x*x+y*y+z*z)-1, 0), 0.8)")
f.setAsBackgroundMesh(1)
for k in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"):
    gmsh.option.setNumber("Mesh." + k, 0)
gmsh.model.mesh.generate(3)
gmsh.option.setNumber("Mesh.Binary", 0)
gmsh.write(sys.argv[1])
if len(sys.argv) > 3:
    gmsh.option.setNumber("Mesh.Binary", 1)
    gmsh.write(sys.argv[3])
gmsh.finalize()
