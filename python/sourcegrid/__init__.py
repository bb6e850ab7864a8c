"""sourcegrid from Python: source-controlled unstructured grids for aerodynamic CFD.

    import sourcegrid
    grid = sourcegrid.mesh("case.toml")             # or a dict of the case file's tables
    grid.points, grid.tetrahedra, grid.triangles    # numpy arrays, 0-based
    grid.report["quality"]["min_dihedral_deg"]      # report.json as a dict
    grid.write("out/case.ugrid")                    # any format by its suffix
    field = sourcegrid.SizingField("case.toml")
    field.query(points)["spacing"]                  # the field at a k x 3 array of points

Bad input raises `InputError` (a ValueError) with the command line's message; anything else
`MeshError` (a RuntimeError).
"""

from ._sourcegrid import Grid, InputError, MeshError, SizingField, mesh

__all__ = ["Grid", "InputError", "MeshError", "SizingField", "mesh"]
