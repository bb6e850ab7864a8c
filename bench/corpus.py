#!/usr/bin/env python3
"""The real-CAD corpus (#28): every public file in cad/ meshed with a minimal case — the file, a
far field placed round it when the file is a body alone, nothing else — and a table of what came
out: counts, quality against the corpus's bar, the grid's area against the model's, seconds, or
the refusal. Writes docs/corpus.md.

    python3 bench/corpus.py [--binary target/release/sourcegrid] [--timeout 600]
"""
import argparse, datetime, json, os, re, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (file in cad/, far field line or None when the file closes a domain itself, what it is)
CORPUS = [
    ("sphere-rational.igs", 'farfield = { kind = "sphere", size = 5 }', "one rational NURBS sphere (OCC)"),
    ("cube-bounded-surfaces.igs", 'farfield = { kind = "sphere", size = 5 }', "a box of bounded surfaces (143/141)"),
    ("cube_filet.stp", 'farfield = { kind = "sphere", size = 5 }', "a filleted cube's fillets alone (STEP): an open shell"),
    ("nested-assembly.stp", 'farfield = { kind = "box", size = 3 }', "three placed bodies (STEP assembly)"),
    ("seam-cylinder-in-box.stp", None, "a cylinder in a box, a seam edge (STEP)"),
    ("hemisph-cyl.igs", None, "hemisphere–cylinder half model with its far field (IGES)"),
    ("hemisph-cyl.stp", None, "the same as STEP"),
    ("onera-m6-sharp-te.igs", None, "ONERA M6 half wing, symmetry plane, far field (IGES)"),
    ("onera-m6-sharp-te.stp", None, "the same as STEP"),
    ("Block.stp", 'farfield = { kind = "box", size = 3 }', "a 533-face machined block (STEP)"),
    ("split-edge-box.igs", 'farfield = { kind = "box", size = 3 }', "a box with an edge split 0.01 from its corner (this project's)"),
    ("two-spheres-gap.igs", 'farfield = { kind = "box", size = 3 }', "two spheres 1e-3 apart (this project's)"),
    ("cylinder-own-rims.igs", 'farfield = { kind = "box", size = 3 }', "a cylinder whose rims are given twice, 7e-5 apart (this project's)"),
    ("degree-12-top-box.igs", 'farfield = { kind = "box", size = 3 }', "a box whose top is a degree-12 patch trimmed along its domain's edges (this project's)"),
    ("box-pcurves-off.igs", 'farfield = { kind = "box", size = 3 }', "a box whose parameter-space trims are 1e-2 off, PREF = 0 (this project's)"),
    ("blunt-base-wing.igs", 'farfield = { kind = "box", size = 3 }', "a wing whose trailing edge is a base 1e-3 of the chord high (this project's)"),
]

# Files whose right answer is a refusal: what the refusal must name.
REFUSALS = {
    # 25 fillet and corner faces with the cube's six flat faces absent from the file (Open
    # CASCADE reads the same open shell): the domain is not closed.
    "cube_filet.stp": "not closed",
}

# The bar for a corpus grid.
MIN_DIHEDRAL = 10.0
UNIT_RANGE = 0.90
AREA = 0.005


def run(binary, name, farfield, timeout):
    with tempfile.TemporaryDirectory() as tmp:
        case = os.path.join(tmp, "case.toml")
        with open(case, "w") as f:
            f.write('[geometry]\nfile = "%s"\n' % os.path.join(ROOT, "cad", name))
            if farfield:
                f.write(farfield + "\n")
        out = os.path.join(tmp, "out")
        t = time.monotonic()
        try:
            p = subprocess.run([binary, "mesh", case, "-o", out], capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"outcome": "timeout", "seconds": timeout}
        seconds = time.monotonic() - t
        row = {"exit": p.returncode, "seconds": seconds}
        report = os.path.join(out, "report.json")
        if p.returncode != 0 or not os.path.exists(report):
            errors = [l for l in p.stderr.splitlines() if l.startswith("error")]
            message = errors[0] if errors else (p.stderr.strip().splitlines() or [""])[-1]
            # The case file is a temporary one: its path and the key say nothing here.
            message = re.sub(r"^error: \S*case\.toml(:\d+:\d+)?: (`[^`]*`: )?", "", message)
            row["outcome"] = "refused" if p.returncode == 2 else "failed (exit %d)" % p.returncode
            row["message"] = message if len(message) <= 200 else message[:200] + " …"
            return row
        r = json.load(open(report))
        q = r["quality"]
        row.update(
            outcome="meshed",
            triangles=r["triangles"],
            tetrahedra=r["tetrahedra"],
            valid=r["valid"],
            min_dihedral=q.get("min_dihedral_deg"),
            min_angle=q.get("min_angle_deg"),
            unit=q.get("metric_edge_length", {}).get("fraction_in_unit_range"),
            **file_area(binary, name, r),
        )
        return row


def file_area(binary, name, report):
    """The grid's area on the file's own faces against their trimmed area, relative: the area its
    triangles cover on the surfaces (the bar: a check of the trims) and their flat area (short by
    the chordal deficit of the spacing). The far field a case adds (its faces numbered after the
    file's) is the case's, not the model's."""
    none = {"covered": None, "flat": None, "faces_off": None, "trims_off": None}
    p = subprocess.run([binary, "inspect", os.path.join(ROOT, "cad", name)], capture_output=True, text=True)
    if p.returncode != 0:
        return none
    model_faces = json.loads(p.stdout)["faces"]
    n = len(model_faces)
    faces = [f for f in report.get("faces", []) if f["id"] <= n]
    model = sum(f["model_area"] for f in faces)
    if model <= 0:
        return none
    relative = lambda key: (sum(f[key] for f in faces) - model) / model
    return {
        "covered": relative("covered_area"),
        "flat": relative("area"),
        # Faces named by the per-face checks: the covered area off the trimmed one by more than
        # the face's allowed difference, and the trims against the model-space edges.
        "faces_off": sum(abs(f["covered_area"] - f["model_area"]) > f["allowed_difference"] for f in faces),
        "trims_off": sum(not f["trims"]["agree"] for f in model_faces),
    }


def verdict(name, row):
    if name in REFUSALS:
        ok = row["outcome"] == "refused" and REFUSALS[name] in row.get("message", "")
        return "refused, as it should be" if ok else "should be refused (%s), %s" % (REFUSALS[name], row["outcome"])
    if row["outcome"] != "meshed":
        return row["outcome"]
    bad = []
    if not row["valid"]:
        bad.append("invalid")
    if row["min_dihedral"] is not None and row["min_dihedral"] < MIN_DIHEDRAL:
        bad.append("dihedral < %g°" % MIN_DIHEDRAL)
    if row["unit"] is not None and row["unit"] < UNIT_RANGE:
        bad.append("unit range < %d %%" % (100 * UNIT_RANGE))
    if row["covered"] is not None and abs(row["covered"]) > AREA:
        bad.append("area off > %g %%" % (100 * AREA))
    return "meets the bar" if not bad else ", ".join(bad)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "sourcegrid"))
    ap.add_argument("--timeout", type=float, default=600)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "corpus.md"))
    a = ap.parse_args()
    rows = []
    for name, far, what in CORPUS:
        row = run(a.binary, name, far, a.timeout)
        print(name, json.dumps(row), file=sys.stderr)
        rows.append((name, far, what, row))
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    with open(a.out, "w") as f:
        f.write("# The real-CAD corpus\n\n")
        f.write(
            "Every public CAD file in `cad/` meshed with a minimal case: the file, and a far field "
            "placed round it (`size`) where the file is a body alone — no sources, no other key. The bar "
            "(issue #28): a valid grid, no tetrahedron below %g°, at least %d %% of edges in the unit range, "
            "the area the surface grid covers on the file's faces within %g %% of their trimmed area (each "
            "triangle refined twice on its surface and extrapolated, so that the measure is of the trims, not "
            "of the spacing; the triangles' flat area, short of it by the chordal deficit of a 15° curvature "
            "angle, is shown beside; a far field the case adds is the case's, not the model's). Two columns "
            "count the faces the per-face checks name (docs/geometry.md, docs/surface.md): those whose "
            "covered area is off their trimmed area by more than 1e-4 of it (or the tolerance's share), and "
            "those whose trims and model-space edges bound different vector areas. Regenerate with "
            "`python3 bench/corpus.py` (release build).\n\n" % (MIN_DIHEDRAL, 100 * UNIT_RANGE, 100 * AREA)
        )
        f.write("Machine: %s, %d cores; %s.\n\n" % (cpu, os.cpu_count(), datetime.date.today().isoformat()))
        f.write("| file | what | far field | triangles | tetrahedra | least dihedral | least surface angle | unit range | area covered, the file's faces | flat area, the file's faces | faces off their area | faces whose trims disagree | seconds | outcome |\n")
        f.write("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n")
        for name, far, what, r in rows:
            ff = far.split("=", 1)[1].strip() if far else "the file's"
            if r["outcome"] == "meshed":
                cells = [
                    str(r["triangles"]), str(r["tetrahedra"]),
                    "%.1f°" % r["min_dihedral"] if r["min_dihedral"] is not None else "–",
                    "%.1f°" % r["min_angle"] if r["min_angle"] is not None else "–",
                    "%.1f %%" % (100 * r["unit"]) if r["unit"] is not None else "–",
                    "%+.2e" % r["covered"] if r["covered"] is not None else "–",
                    "%+.2e" % r["flat"] if r["flat"] is not None else "–",
                    str(r["faces_off"]) if r["faces_off"] is not None else "–",
                    str(r["trims_off"]) if r["trims_off"] is not None else "–",
                ]
            else:
                cells = ["–"] * 9
            out = verdict(name, r) + (": " + r["message"].replace("|", "\\|") if r.get("message") else "")
            f.write("| %s | %s | `%s` | %s | %.1f | %s |\n" % (name, what, ff, " | ".join(cells), r["seconds"], out))
    print("wrote", a.out, file=sys.stderr)


if __name__ == "__main__":
    main()
