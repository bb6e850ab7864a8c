"""Check a volume grid file (tetrahedra, and prisms and pyramids of viscous layers) with meshio (an
independent reader) and numpy, and print what was found as JSON: counts, the smallest corner
volume (six times, by the determinant) of every cell, the total volume, and whether the faces used
by one cell only are exactly the boundary triangles and quadrilaterals, turned out of the domain.

A prism or pyramid is valid here when the tetrahedron at each of its corners (the corner and its
neighbours along the cell's edges, the usual positive-Jacobian test) is positive; cell orders are
meshio's: a wedge's bottom (0, 1, 2) is turned towards its top (3, 4, 5), node k + 3 above node k;
a pyramid's base (0, 1, 2, 3) is turned towards its apex 4.

Usage: python3 check_volume.py FILE
"""
import json
import sys

import meshio
import numpy as np

m = meshio.read(sys.argv[1])
p = np.asarray(m.points, dtype=float)
# meshio (5.3) reads an ASCII UGRID file's coordinates as float32, which moves a grid's volume by
# about 1e-8 of itself: the coordinates are read again here in double precision (the header's
# first number is the node count, one node per line after it).
if sys.argv[1].endswith(".ugrid") and m.points.dtype != np.float64:
    with open(sys.argv[1], "rb") as f:
        head = f.readline()
        if head.strip() and all(c in b"0123456789 \t\r\n" for c in head):
            n = int(head.split()[0])
            p = np.loadtxt(f, max_rows=n, dtype=np.float64)
            assert p.shape == (n, 3), p.shape


def cells(kind, width):
    blocks = [b.data for b in m.cells if b.type == kind]
    return np.concatenate(blocks).astype(np.int64) if blocks else np.zeros((0, width), dtype=np.int64)


tets, wedges, pyramids = cells("tetra", 4), cells("wedge", 6), cells("pyramid", 5)
if sys.argv[1].endswith(".su2"):
    # SU2 orders cells as VTK does; meshio turns VTU wedges into its own order but passes SU2's
    # through, so turn them here (VTK's wedge triangle (0, 1, 2) faces away from (3, 4, 5)).
    wedges = wedges[:, [0, 2, 1, 3, 5, 4]]
tris, quads = cells("triangle", 3), cells("quad", 4)


def volume6(c, corner):
    a, b, cc, d = (p[c[:, k]] for k in corner)
    return np.einsum("ij,ij->i", np.cross(b - a, cc - a), d - a)


# Corner tetrahedra of each cell kind (node, two neighbours turned positively, third neighbour).
CORNERS = {
    "tetra": [(0, 1, 2, 3)],
    "wedge": [(0, 1, 2, 3), (1, 2, 0, 4), (2, 0, 1, 5), (3, 5, 4, 0), (4, 3, 5, 1), (5, 4, 3, 2)],
    "pyramid": [(0, 1, 3, 4), (1, 2, 0, 4), (2, 3, 1, 4), (3, 0, 2, 4)],
}
# One split of each cell into tetrahedra, for its volume.
SPLITS = {
    "tetra": [(0, 1, 2, 3)],
    "wedge": [(0, 1, 2, 3), (1, 2, 3, 4), (2, 3, 4, 5)],
    "pyramid": [(0, 1, 2, 4), (0, 2, 3, 4)],
}
# Faces of each cell kind, and the cell's nodes as a whole (for a point inside).
FACES = {
    "tetra": [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)],
    "wedge": [(0, 1, 2), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)],
    "pyramid": [(0, 1, 2, 3), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
}

min_corner, volume = np.inf, 0.0
by_width = {3: ([], []), 4: ([], [])}  # face width -> (face node rows, points inside their cells)
for kind, c in (("tetra", tets), ("wedge", wedges), ("pyramid", pyramids)):
    if len(c) == 0:
        continue
    min_corner = min(min_corner, min(volume6(c, k).min() for k in CORNERS[kind]))
    volume += sum(volume6(c, k).sum() for k in SPLITS[kind]) / 6.0
    centre = p[c].mean(axis=1)
    for f in FACES[kind]:
        by_width[len(f)][0].append(c[:, list(f)])
        by_width[len(f)][1].append(centre)


def normal(f):
    if f.shape[1] == 3:
        return np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    return np.cross(p[f[:, 2]] - p[f[:, 0]], p[f[:, 3]] - p[f[:, 1]])


same, outward, crowded = True, 0, 0
for width, given in ((3, tris), (4, quads)):
    rows, inside = by_width[width]
    if not rows:
        same &= len(given) == 0
        continue
    rows, inside = np.concatenate(rows), np.concatenate(inside)
    uniq, index, counts = np.unique(np.sort(rows, axis=1), axis=0, return_index=True, return_counts=True)
    crowded += int((counts > 2).sum())
    once = {tuple(k): i for k, i in zip(uniq[counts == 1], index[counts == 1])}
    keys = [tuple(k) for k in np.sort(given, axis=1)]
    same &= len(once) == len(keys) and all(k in once for k in keys)
    # Each boundary face is turned out of the domain: the inside of its cell is behind it.
    hits = [(j, once[k]) for j, k in enumerate(keys) if k in once]
    if hits:
        f = given[[j for j, _ in hits]]
        x = inside[[i for _, i in hits]]
        outward += int((np.einsum("ij,ij->i", normal(f), x - p[f[:, 0]]) < 0).sum())

print(json.dumps({
    "points": int(len(p)),
    "tetrahedra": int(len(tets)),
    "prisms": int(len(wedges)),
    "pyramids": int(len(pyramids)),
    "triangles": int(len(tris)),
    "quadrilaterals": int(len(quads)),
    "min_volume6": float(min_corner),
    "volume": float(volume),
    "boundary_is_surface": bool(same),
    "faces_used_more_than_twice": crowded,
    "outward_faces": int(outward),
}))
