#!/usr/bin/env python3
"""The README's CAD reading table (called by bench/cad.sh): `sourcegrid inspect FILE` beside Open
CASCADE (through the gmsh module) doing the same work on the same file — read it, build the
B-rep, and compute every face's area (gmsh.model.occ.importShapes, synchronize, getMass of each
face). Each file RUNS times, the two readers alternated run by run; the median wall time of
each (process start to exit for sourcegrid, the three calls for OCC, Python's start excluded).
sourcegrid runs on one thread and on two (RAYON_NUM_THREADS); OCC's import is sequential.
"""
import argparse
import datetime
import os
import pathlib
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
BIN = ROOT / "target/release/sourcegrid"
FILES = ["onera-m6-sharp-te.stp", "Block.stp", "hemisph-cyl.stp", "cube_filet.stp", "onera-m6-sharp-te.igs"]
OCC = """
import sys, time, gmsh
gmsh.initialize(); gmsh.option.setNumber("General.Terminal", 0)
t = time.perf_counter()
gmsh.model.occ.importShapes(sys.argv[1]); gmsh.model.occ.synchronize()
faces = gmsh.model.getEntities(2)
area = sum(gmsh.model.occ.getMass(2, f) for _, f in faces)
print(time.perf_counter() - t, len(faces), area)
"""


def ours(path, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    t = time.perf_counter()
    subprocess.run([BIN, "inspect", path], check=True, stdout=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t


def occ(path):
    p = subprocess.run([sys.executable, "-c", OCC, path], check=True, capture_output=True, text=True)
    return float(p.stdout.strip().splitlines()[-1].split()[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    sys.path.insert(0, str(ROOT / "bench"))
    from run import machine
    import gmsh
    rows = []
    for name in FILES:
        path = ROOT / "cad" / name
        times = {"1": [], "2": [], "occ": []}
        for k in range(a.runs):  # alternated run by run
            times["1"].append(ours(path, 1))
            times["occ"].append(occ(path))
            times["2"].append(ours(path, 2))
            print(f"{name}, run {k + 1}: " + ", ".join(f"{m} {v[-1]:.2f} s" for m, v in times.items()), file=sys.stderr)
        med = {m: statistics.median(v) for m, v in times.items()}
        rows.append((name, med["1"], med["2"], med["occ"]))
    print(f"Machine: {machine()}; {datetime.date.today().isoformat()}; sourcegrid release build, Open CASCADE "
          f"through gmsh {gmsh.__version__} (PyPI); median of {a.runs} alternated runs each (`bench/cad.sh`).")
    print()
    print("| file | sourcegrid, 1 thread | sourcegrid, 2 threads | Open CASCADE | OCC vs sourcegrid (2 threads) |")
    print("|---|---|---|---|---|")
    for name, one, two, o in rows:
        print(f"| {name} | {one:.2f} s | {two:.2f} s | {o:.2f} s | {o / two:.2f}× |")


if __name__ == "__main__":
    main()
