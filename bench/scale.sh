#!/usr/bin/env bash
# How the cost grows with the grid: sourcegrid beside Gmsh 4.15's HXT on the sphere in a box at
# about 0.3 M to 50 M tetrahedra, one thread and two, whole processes with their peak memory.
# Prints the table in Markdown with the machine and the date. Not a test: a full run takes hours.
#   bench/scale.sh [--runs N] [--sizes 0.3M,1M,3M,10M,50M] [--budget SECONDS]
# Needs the Rust toolchain and Python 3 with pip (the gmsh module is installed if absent).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -c "import gmsh" 2>/dev/null ||
  python3 -m pip install --quiet --disable-pip-version-check "gmsh==4.15.2" >&2
cargo build --release --quiet >&2
exec python3 bench/scale.py "$@"
