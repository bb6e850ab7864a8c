#!/usr/bin/env python3
"""How the cost grows with the grid (called by bench/scale.sh): the sphere of radius 1 in the box
[-4, 4]^3 with h = min(sp + 0.15 d, 0.8) (d the distance to the sphere), sp chosen for about
0.3 M, 1 M, 3 M, 10 M and 50 M tetrahedra; sourcegrid and Gmsh HXT on the same law, one thread
and two, the meshers alternated run by run, the median of each.

Whole processes are timed (`sourcegrid mesh` with its checks, measures and UGRID; Gmsh's Python
process with its CAD and its .msh), with their peak resident memory (/usr/bin/time), and each
grid is measured once by `sourcegrid check GRID --case CASE` (least dihedral angle, edges of
unit length in the law). A configuration whose first run takes longer than --budget seconds is
not run again at larger sizes.
"""
import argparse
import datetime
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from run import BIN, ROOT, SPHERE, machine, measure, spaced  # noqa: E402

# sp → about how many tetrahedra (sourcegrid's counts; Gmsh's grids hold fewer).
SIZES = {"0.3M": 0.05, "1M": 0.025, "3M": 0.0135, "10M": 0.0071, "50M": 0.0029}


def case_text(sp):
    """examples/sphere-in-box.toml (sp = 0.05) at the surface spacing sp, writing UGRID only."""
    text = (ROOT / "examples/sphere-in-box.toml").read_text()
    for old, new in [("spacing = 0.05", f"spacing = {sp}"), ("min_spacing = 0.01", f"min_spacing = {min(0.01, sp / 2)}"),
                     ('formats = ["ugrid", "vtu"]', 'formats = ["ugrid"]')]:
        if old not in text:
            sys.exit(f"examples/sphere-in-box.toml no longer has `{old}`")
        text = text.replace(old, new)
    return text


def timed(args):
    """Wall seconds and peak resident bytes of a process, and its stdout."""
    p = subprocess.run(["/usr/bin/time", "-f", "%e %M", *map(str, args)], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(map(str, args))}: {p.stderr}")
    seconds, kb = p.stderr.strip().splitlines()[-1].split()
    return float(seconds), int(kb) * 1024, p.stdout


def ours(case, threads, out):
    t, rss, _ = timed([BIN, "mesh", case, "--threads", threads, "-o", out, "--log-level", "error"])
    n = json.loads((out / "report.json").read_text())["tetrahedra"]
    return t, rss, n, out / "case.ugrid"


def hxt(sp, threads, out):
    law = f"Min({sp} + 0.15*{SPHERE}, 0.8)"
    grid = out / "peer.msh"
    t, rss, stdout = timed([sys.executable, ROOT / "bench/gmsh_peer.py", "--box", 4, "--radius", 1, "--size", law,
                            "--alg", 10, "--threads", threads, "-o", grid])
    return t, rss, json.loads(stdout.strip().splitlines()[-1])["tetrahedra"], grid


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sizes", default="0.3M,1M,3M,10M,50M", help="of " + ", ".join(SIZES))
    ap.add_argument("--budget", type=float, default=1200.0, help="seconds a first run may take at the last size")
    a = ap.parse_args()
    import gmsh
    rows, over = [], set()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for size in a.sizes.split(","):
            sp = SIZES[size]
            case = tmp / f"{size}" / "case.toml"
            case.parent.mkdir()
            case.write_text(case_text(sp))
            configs = [(m, th) for th in ("1", "2") for m in ("sourcegrid", "Gmsh HXT") if (m, th) not in over]
            seen = {c: [] for c in configs}
            for k in range(a.runs):
                for m, th in configs:  # alternated run by run
                    if k > 0 and (m, th) in over:
                        continue
                    out = tmp / size / f"{m}-{th}-{k}".replace(" ", "_")
                    out.mkdir()
                    t, rss, n, grid = ours(case, th, out) if m == "sourcegrid" else hxt(sp, th, out)
                    if k == 0:
                        q = measure(grid, case)
                        seen[(m, th)].append((t, rss, n, q))
                    else:
                        seen[(m, th)].append((t, rss, n, None))
                    if k == 0 and t > a.budget:
                        over.add((m, th))
                    for f in out.iterdir():
                        f.unlink()
                    print(f"{size}, {m}, {th} thread(s), run {k + 1}: {n} tetrahedra, {t:.1f} s, "
                          f"{rss / 2**20:.0f} MB", file=sys.stderr, flush=True)
            for (m, th), runs in seen.items():
                t = statistics.median(r[0] for r in runs)
                rss = max(r[1] for r in runs)
                n = runs[0][2]
                rows.append((size, m, th, n, t, rss, runs[0][3], len(runs)))
    print(f"Machine: {machine()}; {datetime.date.today().isoformat()}; sourcegrid release build, gmsh "
          f"{gmsh.__version__} (PyPI) HXT; whole processes, median of up to {a.runs} alternated runs "
          f"(`bench/scale.sh --sizes {a.sizes}`).")
    print()
    print("| size | mesher | threads | tetrahedra | seconds | tetrahedra/s | s per M tetrahedra | peak memory "
          "| bytes per tetrahedron | least dihedral | edges of unit length | runs |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for size, m, th, n, t, rss, (valid, dihedral, unit), runs in rows:
        flag = "" if valid else " (invalid)"
        print(f"| {size} | {m} | {th} | {spaced(n)} | {t:.1f} | {n / t / 1000:.0f} k | {t / n * 1e6:.1f} "
              f"| {rss / 2**20:.0f} MB | {rss / n:.0f} | {dihedral:.1f}°{flag} | {100 * unit:.1f} % | {runs} |")


if __name__ == "__main__":
    main()
