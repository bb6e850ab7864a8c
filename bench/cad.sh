#!/usr/bin/env bash
# The CAD reading table of docs/geometry.md (README links it): `sourcegrid inspect` beside Open CASCADE (through gmsh 4.15) on
# the vendored STEP and IGES files, runs alternated, the median of each.
#   bench/cad.sh [--runs N]
# Needs the Rust toolchain and Python 3 with pip (the gmsh module is installed if absent).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -c "import gmsh" 2>/dev/null ||
  python3 -m pip install --quiet --disable-pip-version-check "gmsh==4.15.2" >&2
cargo build --release --quiet >&2
exec python3 bench/cad.py "$@"
