"""The Python module against the command line: the same grid (counts, report), the same sizing
field (to 1e-12 of `sourcegrid size`), the same refusals. Needs the module installed
(`pip install ./python`) and the binary built (`cargo build --release`, or SOURCEGRID_BIN)."""

import csv
import io
import json
import os
import pathlib
import subprocess
import tomllib

import numpy as np
import pytest

import sourcegrid

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SOURCEGRID_BIN", str(ROOT / "target" / "release" / "sourcegrid"))


def coarse_case(tmp_path):
    """The sphere-in-box example, coarse (seconds), as a file and as a dict."""
    text = (ROOT / "examples" / "sphere-in-box.toml").read_text()
    text = text.replace("spacing = 0.05", "spacing = 0.3").replace("max_spacing = 0.8", "max_spacing = 1.6")
    path = tmp_path / "ball.toml"
    path.write_text(text)
    return path, tomllib.loads(text)


def cli_report(case, out):
    p = subprocess.run([BIN, "mesh", str(case), "-o", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return json.loads((out / "report.json").read_text())


def test_mesh_gives_the_command_lines_grid(tmp_path):
    case, table = coarse_case(tmp_path)
    theirs = cli_report(case, tmp_path / "cli")
    for given in (str(case), case, table):
        g = sourcegrid.mesh(given, threads=2)
        assert g.report["valid"] is True
        assert g.points.shape == (theirs["nodes"], 3) and g.points.dtype == np.float64
        assert g.tetrahedra.shape == (theirs["tetrahedra"], 4)
        assert g.triangles.shape == (theirs["triangles"], 3)
        assert g.prisms.shape == (0, 6) and g.pyramids.shape == (0, 5) and g.quadrilaterals.shape == (0, 4)
        assert g.triangle_tags.shape == (theirs["triangles"],)
        assert [name for name, _ in g.tags] == ["sphere", "farfield"]
        assert g.report["tetrahedra"] == theirs["tetrahedra"]
        assert g.report["quality"]["min_dihedral_deg"] == theirs["quality"]["min_dihedral_deg"]
        # Every tetrahedron positive, 0-based indices in range.
        p = g.points[g.tetrahedra]
        v = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
        assert v.min() > 0 and g.tetrahedra.min() == 0 and g.tetrahedra.max() < len(g.points)
    # One thread gives the same grid (the determinism the command line promises).
    one = sourcegrid.mesh(table, threads=1)
    assert np.array_equal(one.points, g.points) and np.array_equal(one.tetrahedra, g.tetrahedra)


def test_write_gives_the_files_the_command_line_writes(tmp_path):
    case, _ = coarse_case(tmp_path)
    cli_report(case, tmp_path / "cli")
    g = sourcegrid.mesh(case)
    (tmp_path / "py").mkdir()
    files = g.write(tmp_path / "py" / "ball.ugrid")
    assert [pathlib.Path(f).name for f in files] == ["ball.ugrid", "ball.mapbc"]
    assert (tmp_path / "py" / "ball.ugrid").read_bytes() == (tmp_path / "cli" / "ball.ugrid").read_bytes()
    with pytest.raises(sourcegrid.InputError, match="suffix"):
        g.write(tmp_path / "py" / "ball.xyz")


def test_the_sizing_field_is_the_command_lines_to_1e_12(tmp_path):
    case, table = coarse_case(tmp_path)
    rng = np.random.default_rng(7)
    points = rng.uniform(-4.0, 4.0, size=(500, 3))
    csv_path = tmp_path / "p.csv"
    np.savetxt(csv_path, points, delimiter=",", fmt="%.17g")
    p = subprocess.run([BIN, "size", str(case), "--points", str(csv_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = [r for r in csv.reader(io.StringIO(p.stdout)) if r and not r[0].startswith("x")]
    cli = np.array([[float(v) for v in r] for r in rows])
    for given in (case, table):
        q = sourcegrid.SizingField(given).query(points)
        assert q["spacing"].shape == (500,) and q["direction"].shape == (500, 3) and q["metric"].shape == (500, 3, 3)
        close = lambda a, b: np.all(np.abs(a - b) <= 1e-12 * np.maximum(1.0, np.abs(b)))
        assert close(q["spacing"], cli[:, 3]) and close(q["secondary_spacing"], cli[:, 4])
        assert close(q["direction"], cli[:, 5:8])
        m = q["metric"]
        upper = np.stack([m[:, 0, 0], m[:, 0, 1], m[:, 0, 2], m[:, 1, 1], m[:, 1, 2], m[:, 2, 2]], axis=1)
        assert close(upper, cli[:, 8:14]) and close(m, np.transpose(m, (0, 2, 1)))
    with pytest.raises(sourcegrid.InputError, match="k × 3"):
        sourcegrid.SizingField(case).query(np.zeros((4, 2)))


def test_bad_input_raises_the_command_lines_message(tmp_path):
    case, table = coarse_case(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text(case.read_text().replace("growth = 0.15", "growth = -1"))
    p = subprocess.run([BIN, "mesh", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2
    with pytest.raises(sourcegrid.InputError) as e:
        sourcegrid.mesh(bad)
    assert str(e.value) in p.stderr
    assert isinstance(e.value, ValueError)
    table["sizing"]["growth"] = -1
    with pytest.raises(sourcegrid.InputError, match="growth"):
        sourcegrid.mesh(table)
    with pytest.raises(sourcegrid.InputError, match="cannot read"):
        sourcegrid.mesh(tmp_path / "absent.toml")
