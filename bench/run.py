#!/usr/bin/env python3
"""The README's performance table (called by bench/run.sh): sourcegrid and Gmsh on the same
geometry and size law, each configuration RUNS times with the meshers alternated run by run,
the median time of each; every grid measured the same way afterwards, by `sourcegrid check GRID
--case CASE` (least dihedral angle, the fraction of edges of unit length in the case's field).

Times are the meshing alone: sourcegrid's report.json seconds without its checks and measures,
Gmsh's model.mesh.generate(3) with the CAD built (bench/gmsh_peer.py); neither writes files in it.
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
BIN = ROOT / "target/release/sourcegrid"

# Each case: a case file and the same law as a Gmsh MathEval expression (SPEC §2: Δs0 + Γ·r per
# source, the least of them, clamped to [Δs_min, Δs_max]); the box half-width and sphere radius.
SPHERE = "Max(Sqrt(x*x+y*y+z*z)-1, 0)"
LINE_T = "Min(Max((x-1.2)/2.6, 0), 1)"
CASES = [
    {
        "name": "sphere in a box",
        "case": "examples/sphere-in-box.toml",
        "law": f"Min(0.05 + 0.15*{SPHERE}, 0.8)",
        "box": 4, "radius": 1,
    },
    {
        "name": "sphere in a box, wake line and ball sources",
        "case": "docs/cases/volume-bench.toml",
        "law": "Min(Min(Min(0.04 + 0.15*{s}, 0.03 + 0.03*{t} + 0.15*Sqrt((x-1.2-2.6*{t})^2+y*y+z*z)),"
               " 0.065 + 0.15*Max(Sqrt(x*x+y*y+z*z)-1.6, 0)), 0.8)".format(s=SPHERE, t=LINE_T),
        "box": 4, "radius": 1,
    },
]
MESHERS = [("sourcegrid", None), ("Gmsh Delaunay", 1), ("Gmsh HXT", 10)]


def run_ours(case, threads, out):
    subprocess.run([BIN, "mesh", ROOT / case, "-o", out, "--threads", str(threads)],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    r = json.loads((out / "report.json").read_text())
    s = r["seconds"]
    grid = next(out.glob("*.ugrid"))
    return s["total"] - s.get("checks", 0) - s.get("measures", 0), r["tetrahedra"], grid


def run_gmsh(c, alg, threads, out):
    grid = out / "peer.msh"
    p = subprocess.run([sys.executable, ROOT / "bench/gmsh_peer.py", "--box", str(c["box"]),
                        "--radius", str(c["radius"]), "--size", c["law"], "--alg", str(alg),
                        "--threads", str(threads), "-o", grid],
                       check=True, capture_output=True, text=True)
    r = json.loads(p.stdout.strip().splitlines()[-1])
    return r["seconds"], r["tetrahedra"], grid


def measure(grid, case):
    p = subprocess.run([BIN, "check", grid, "--case", ROOT / case], check=True, capture_output=True, text=True)
    q = json.loads(p.stdout)
    return q["valid"], q["quality"]["min_dihedral_deg"], q["quality"]["metric_edge_length"]["fraction_in_unit_range"]


def spaced(n):
    """An integer with its thousands apart: 1 021 961."""
    return f"{n:,}".replace(",", " ")


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
        mem = next(int(l.split()[1]) for l in open("/proc/meminfo") if l.startswith("MemTotal")) / 2**20
    except OSError:
        mem = float("nan")
    return f"{cpu}, {os.cpu_count()} cores, {mem:.0f} GiB"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--case", action="append", help="only the cases of these names (default: all)")
    a = ap.parse_args()
    import gmsh
    version = gmsh.__version__
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for ci, c in enumerate(CASES):
            if a.case and c["name"] not in a.case:
                continue
            for threads in (1, 2):
                times = {m: [] for m, _ in MESHERS}
                seen = {}
                for k in range(a.runs):
                    for m, alg in MESHERS:  # alternated run by run
                        out = tmp / f"{ci}-{m}-{threads}-{k}".replace(" ", "_")
                        out.mkdir()
                        t, n, grid = run_ours(c["case"], threads, out) if alg is None else run_gmsh(c, alg, threads, out)
                        times[m].append(t)
                        if m not in seen:
                            seen[m] = (n, measure(grid, c["case"]))
                        print(f"{c['name']}, {m}, {threads} thread(s), run {k + 1}: {n} tetrahedra, {t:.2f} s",
                              file=sys.stderr)
                ours = statistics.median(times["sourcegrid"])
                for m, _ in MESHERS:
                    n, (valid, dihedral, unit) = seen[m]
                    t = statistics.median(times[m])
                    rows.append((c["name"], m, threads, n, t, n / t, t / ours, valid, dihedral, unit))
    print(f"Machine: {machine()}; {datetime.date.today().isoformat()}; sourcegrid release build, "
          f"gmsh {version} (PyPI); median of {a.runs} alternated runs each (`bench/run.sh{''.join(f' --case {x!r}' for x in a.case or [])}`).")
    print()
    print("| case | mesher | threads | tetrahedra | seconds | tetrahedra/s | time vs sourcegrid "
          "| least dihedral | edges of unit length |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, m, threads, n, t, rate, ratio, valid, dihedral, unit in rows:
        flag = "" if valid else " (invalid)"
        print(f"| {name} | {m} | {threads} | {spaced(n)} | {t:.2f} | {rate / 1000:.0f} k | {ratio:.2f}× "
              f"| {dihedral:.1f}°{flag} | {100 * unit:.1f} % |")


if __name__ == "__main__":
    main()
