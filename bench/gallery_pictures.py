"""The stretched cases' rows and pictures of docs/gallery.md: each case meshed (two threads,
timed with its peak memory), measured by `sourcegrid check --case`, and drawn by `sourcegrid
render` from the case and the files the run wrote.

    python3 bench/gallery_pictures.py BINARY WORK

BINARY is a release `sourcegrid`; WORK a folder for the grids (a case whose report.json is
already there is not meshed again). Writes docs/img/<picture>.png and prints one line of
figures per case, in the order of the gallery's table.
"""
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs/img"
# Below the wing-body's tail, where the three Mach-angle cylinders pass.
TAIL = ["--cut", "y=0.01", "--zoom", "2.5", "--center", "14,0,-5"]

# Each case: its file, and its pictures as (PNG, what is drawn: "case" or "grid", arguments;
# `--case` added for the cuts coloured in the case's metric).
CASES = [
    ("examples/ripple.toml", [
        ("fig5-ripple-iso", "case", ["--view", "iso"]),
        ("fig5-ripple-top", "case", ["--view=-z"]),
        ("fig5-ripple-cut", "grid", ["--cut", "x=2.1", "--zoom", "3"]),
        ("fig5-ripple-cut-metric", "metric", ["--cut", "x=2.1", "--zoom", "3"]),
    ]),
    ("docs/cases/fig10-cone-tangential.toml", [
        ("fig10-tangential-cut", "grid", ["--cut", "z=0"]),
        ("fig10-tangential-cut-metric", "metric", ["--cut", "z=0"]),
    ]),
    ("docs/cases/fig10-cone-tangential-half.toml", [
        ("fig10f-half-plane", "case", ["--view", "y"]),
    ]),
    ("examples/wing-body.toml", [
        ("gallery-wing-body-surface", "case", ["--view", "iso"]),
        ("gallery-wing-body-field", "case", ["--field", "spacing", "--cut", "y=0"]),
        ("gallery-wing-body-symmetry", "grid", ["--view", "y"]),
        ("gallery-wing-body-cut", "grid", TAIL),
        ("gallery-wing-body-cut-metric", "metric", TAIL),
    ]),
    ("docs/cases/wing-body-ratio20.toml", [
        ("gallery-wing-body-20-symmetry", "grid", ["--view", "y"]),
        ("gallery-wing-body-20-cut", "grid", TAIL),
        ("gallery-wing-body-20-cut-metric", "metric", TAIL),
    ]),
    ("docs/cases/wing-body-ratio80.toml", [
        ("gallery-wing-body-80-symmetry", "grid", ["--view", "y"]),
        ("gallery-wing-body-80-cut-metric", "metric", TAIL),
        # The far field's corner (x_max, z_max), sheared to a 6.8° wedge by the metric.
        ("gallery-wing-body-80-corner-metric", "metric", ["--cut", "y=6", "--zoom", "2", "--center", "19,6,1"]),
    ]),
    ("docs/cases/wake-cone-ratio40.toml", [
        ("gallery-wake-cone-40-cut-metric", "metric", ["--cut", "z=0", "--zoom", "1.5", "--center", "5,0,0"]),
    ]),
    ("docs/cases/torus-circumferential.toml", [
        ("gallery-torus-circumferential-cut-metric", "metric", ["--cut", "z=0.01"]),
    ]),
]


def run(args):
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(map(str, args))}: {out.stderr}")
    return out


def mesh(binary, case, out):
    """The case meshed into `out` (unless done), with /usr/bin/time's seconds and peak KB."""
    report = out / "report.json"
    if not report.exists():
        out.mkdir(parents=True, exist_ok=True)
        t = run(["/usr/bin/time", "-f", "%e %M", binary, "mesh", case, "--threads", "2", "-o", out])
        (out / "time").write_text(t.stderr.strip().splitlines()[-1])
    seconds, kb = (out / "time").read_text().split()
    return json.loads(report.read_text()), float(seconds), int(kb)


def figures(name, r, seconds, kb):
    q = r["quality"]
    m = q["metric_dihedral"]
    s = r["seconds"]
    surface = q.get("surface_metric_edge_length") or {}
    return (f"{name}: nodes {r['nodes']} triangles {r['triangles']} tetrahedra {r['tetrahedra']} "
            f"seconds {s['surface']:.2f} / {s['volume']:.1f} (run {seconds:.0f}, {kb // 1024} MB) "
            f"least dihedral {q['min_dihedral_deg']:.1f}° metric {m['min_deg']:.1f}° "
            f"below 15° {m['tetrahedra_below_15_deg']} (on sheared boundary edges "
            f"{m['tetrahedra_below_15_deg_in_boundary_wedges']}, wedge {m['boundary_wedge_min_deg']:.1f}°) "
            f"unit {100 * q['metric_edge_length']['fraction_in_unit_range']:.1f} % "
            f"surface {100 * surface.get('fraction_in_unit_range', float('nan')):.1f} % valid {r['valid']}")


def main():
    binary, work = sys.argv[1], Path(sys.argv[2]).resolve()
    for rel, pictures in CASES:
        case = ROOT / rel
        name = case.stem
        r, seconds, kb = mesh(binary, case, work / name)
        print(figures(name, r, seconds, kb), flush=True)
        grid = work / name / f"{name}.ugrid"
        for png, what, args in pictures:
            source = [case] if what == "case" else [grid]
            extra = ["--case", case] if what == "metric" else []
            run([binary, "render", *source, *args, *extra, "-o", IMG / f"{png}.png"])
    # The ripple's source without its stretching, for the picture beside the stretched one.
    text = re.sub(r"^stretch = .*\n", "", (ROOT / "examples/ripple.toml").read_text(), flags=re.M)
    with tempfile.TemporaryDirectory() as tmp:
        plain = Path(tmp) / "ripple.toml"
        plain.write_text(text.replace('"ripple.igs"', f'"{ROOT / "examples/ripple.igs"}"'))
        run([binary, "render", plain, "--view", "iso", "-o", IMG / "fig5-ripple-unstretched.png"])


if __name__ == "__main__":
    main()
