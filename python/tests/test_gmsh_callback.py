"""examples/python/gmsh_size_callback.py on a coarse sphere-in-box: Gmsh, sized by sourcegrid's
field through its size callback, makes a valid grid whose edges have about unit length in that
field's metric (the callback, not Gmsh's own sizes, set them), and the script's table has both
meshers measured by `sourcegrid check --case`."""

import json
import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("gmsh")

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SOURCEGRID_BIN", str(ROOT / "target" / "release" / "sourcegrid"))


def test_gmsh_meshes_to_sourcegrids_field(tmp_path):
    text = (ROOT / "examples" / "sphere-in-box.toml").read_text()
    case = tmp_path / "ball.toml"
    case.write_text(text.replace("spacing = 0.05", "spacing = 0.2").replace("max_spacing = 0.8", "max_spacing = 1.6"))
    script = ROOT / "examples" / "python" / "gmsh_size_callback.py"
    p = subprocess.run(
        [sys.executable, str(script), str(case), "--binary", BIN, "-o", str(tmp_path / "out"), "--json"],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    gmsh_row, ours = json.loads(p.stdout)
    assert gmsh_row["mesher"].startswith("Gmsh") and ours["mesher"] == "sourcegrid"
    assert gmsh_row["valid"] and ours["valid"]
    # Edges of about unit length in the case's metric: the callback sized Gmsh's grid.
    assert 0.8 < gmsh_row["median edge (metric)"] < 1.6, gmsh_row
    assert 0.9 < ours["median edge (metric)"] < 1.1, ours
    assert ours["tetrahedra"] / 4 < gmsh_row["tetrahedra"] < ours["tetrahedra"] * 4
