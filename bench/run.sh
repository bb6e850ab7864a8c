#!/usr/bin/env bash
# The README's performance table: sourcegrid beside Gmsh 4.15 (its Delaunay and HXT volume
# meshers) on the same geometry and the same size law, one thread and two, runs alternated, the
# median of each. Prints the table in Markdown with the machine and the date.
#   bench/run.sh [--runs N] [--case NAME]...   (N runs per configuration, default 3; all cases)
# Needs the Rust toolchain and Python 3 with pip (the gmsh module is installed if absent).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -c "import gmsh" 2>/dev/null ||
  python3 -m pip install --quiet --disable-pip-version-check "gmsh==4.15.2" >&2
cargo build --release --quiet >&2
exec python3 bench/run.py "$@"
