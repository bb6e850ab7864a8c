#!/usr/bin/env python3
"""Gmsh meshes with sourcegrid's sizing field: its size callback answers from
`sourcegrid.SizingField.query`, so Gmsh's grid follows the case's sources (the paper's growth
law, strengths, stretching's spacing). Both grids are then measured the same way, by
`sourcegrid check GRID --case CASE`, and printed side by side.

The geometry is built in Gmsh's OpenCASCADE kernel from the case's `[geometry]`: its far-field
box and its sphere primitives (the sphere-in-box example and cases like it). Gmsh answers the
isotropic spacing only: the callback has no direction to stretch along.

usage: gmsh_size_callback.py [CASE.toml] [--binary target/release/sourcegrid] [-o DIR]
                             [--threads N] [--json]
needs: pip install ./python gmsh
"""

import argparse
import json
import pathlib
import subprocess
import sys
import time
import tomllib

import gmsh
import numpy as np

import sourcegrid

ROOT = pathlib.Path(__file__).resolve().parents[2]


def build_geometry(case):
    """The case's far-field box less its spheres, in Gmsh's OpenCASCADE kernel."""
    g = case["geometry"]
    far = g.get("farfield", {})
    if far.get("kind") != "box" or "min" not in far:
        sys.exit("this example builds a far-field box given by min and max, and sphere primitives")
    lo, hi = far["min"], far["max"]
    box = gmsh.model.occ.addBox(*lo, *(h - l for h, l in zip(hi, lo)))
    spheres = [p for p in g.get("primitive", []) if p.get("kind") == "sphere"]
    if len(spheres) != len(g.get("primitive", [])):
        sys.exit("this example builds sphere primitives only")
    tools = [(3, gmsh.model.occ.addSphere(*p["center"], p["radius"])) for p in spheres]
    if tools:
        gmsh.model.occ.cut([(3, box)], tools)
    gmsh.model.occ.synchronize()


def gmsh_grid(case_path, case, out, threads):
    """Gmsh's grid of the case with the sizing field as its size callback: (file, seconds, calls)."""
    field = sourcegrid.SizingField(case_path)
    calls = [0]

    def size(dim, tag, x, y, z, lc):
        calls[0] += 1
        return float(field.query(np.array([[x, y, z]]))["spacing"][0])

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", threads)
        t0 = time.monotonic()
        build_geometry(case)
        # The callback alone sets the size: no size from points, curvature or the boundary.
        for key in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"):
            gmsh.option.setNumber("Mesh." + key, 0)
        gmsh.model.mesh.setSizeCallback(size)
        gmsh.model.mesh.generate(3)
        seconds = time.monotonic() - t0
        path = out / "gmsh.msh"
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return path, seconds, calls[0]


def ours(binary, case_path, out, threads):
    """sourcegrid's grid of the case (its UGRID), on `threads` threads: (file, seconds)."""
    t0 = time.monotonic()
    cmd = [binary, "mesh", str(case_path), "-o", str(out), "--threads", str(threads)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(p.stderr)
    seconds = time.monotonic() - t0
    return out / (case_path.stem + ".ugrid"), seconds


def measured(binary, grid, case_path):
    p = subprocess.run([binary, "check", str(grid), "--case", str(case_path)], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(p.stderr)
    return json.loads(p.stdout)


def row(name, check, seconds):
    q = check["quality"]
    m = q["metric_edge_length"]
    return {
        "mesher": name,
        "valid": check["valid"],
        "tetrahedra": check["tetrahedra"],
        "seconds": round(seconds, 2),
        "least dihedral": round(q["min_dihedral_deg"], 1),
        "tetrahedra below 15°": q["tetrahedra_below_15_deg"],
        "edges in the unit range": round(m["fraction_in_unit_range"], 3),
        "median edge (metric)": round(m["median"], 3),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case", nargs="?", default=str(ROOT / "examples" / "sphere-in-box.toml"))
    ap.add_argument("--binary", default=str(ROOT / "target" / "release" / "sourcegrid"))
    ap.add_argument("-o", "--out", default="gmsh-callback-out")
    ap.add_argument("--threads", type=int, default=1, help="threads for both meshers")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON, not a table")
    a = ap.parse_args()
    case_path = pathlib.Path(a.case).resolve()
    case = tomllib.loads(case_path.read_text())
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    theirs, t_gmsh, calls = gmsh_grid(case_path, case, out, a.threads)
    mine, t_ours = ours(a.binary, case_path, out / "sourcegrid", a.threads)
    rows = [
        row("Gmsh %s, sourcegrid's field as its size callback (%d calls)" % (gmsh.__version__, calls),
            measured(a.binary, theirs, case_path), t_gmsh),
        row("sourcegrid", measured(a.binary, mine, case_path), t_ours),
    ]
    if a.json:
        print(json.dumps(rows, indent=1))
        return
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(str(r[k]) for k in keys) + " |")


if __name__ == "__main__":
    main()
