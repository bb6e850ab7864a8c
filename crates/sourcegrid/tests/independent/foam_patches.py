"""Convert a Gmsh 2.2 .msh file with OpenFOAM's gmshToFoam (an independent reader) in a scratch
case, run checkMesh on it, and print JSON: the patches of constant/polyMesh/boundary with their
face counts, checkMesh's cell count and whether it says "Mesh OK.".

Usage: python3 foam_patches.py FILE.msh   (OpenFOAM from Debian's `openfoam` package)
"""
import json
import os
import re
import subprocess
import sys
import tempfile

ETC = "/usr/share/openfoam/etc"
env = dict(os.environ, WM_PROJECT_DIR=os.path.dirname(ETC), FOAM_ETC=ETC)
HEADER = "FoamFile { version 2.0; format ascii; class dictionary; object %s; }\n"
DICTS = {
    "controlDict": "application checkMesh; startFrom startTime; startTime 0; stopAt endTime; endTime 1;"
    " deltaT 1; writeControl timeStep; writeInterval 1;\n",
    "fvSchemes": "ddtSchemes { default steadyState; } gradSchemes { default Gauss linear; }"
    " divSchemes { default none; } laplacianSchemes { default Gauss linear corrected; }"
    " interpolationSchemes { default linear; } snGradSchemes { default corrected; }\n",
    "fvSolution": "solvers { }\n",
}


def run(*args):
    done = subprocess.run(args, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{args[0]} failed: {done.stdout[-2000:]}{done.stderr[-2000:]}")
    return done.stdout


with tempfile.TemporaryDirectory() as case:
    os.makedirs(os.path.join(case, "system"))
    for name, text in DICTS.items():
        with open(os.path.join(case, "system", name), "w") as f:
            f.write(HEADER % name + text)
    run("gmshToFoam", sys.argv[1], "-case", case)
    with open(os.path.join(case, "constant", "polyMesh", "boundary")) as f:
        boundary = f.read()
    patches = {}
    for m in re.finditer(r"\n\s*(\w+)\s*\n\s*\{([^}]*)\}", boundary):
        faces = re.search(r"nFaces\s+(\d+)", m.group(2))
        if faces:
            patches[m.group(1)] = int(faces.group(1))
    report = run("checkMesh", "-case", case)
    cells = int(re.search(r"cells:\s+(\d+)", report).group(1))

print(json.dumps({"patches": patches, "cells": cells, "mesh_ok": "Mesh OK." in report}))
