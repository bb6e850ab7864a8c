#!/usr/bin/env bash
# The half wing–body (examples/half-wing-body.toml) in OpenFOAM: sourcegrid's Gmsh 2.2 file
# converted by gmshToFoam (its named patches: inlet, outlet, the far field's other sides,
# symmetry, fuselage, wing), checked by checkMesh, and a potential-flow solution by potentialFoam
# (uniform inflow through `inlet`, slip walls, the plane and the far field's sides, p = 0 at
# `outlet`). Needs Debian's `openfoam` package. Prints the patches, checkMesh's figures and the
# solver's last lines; docs/geometry.md quotes them.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${TMPDIR:-/tmp}/sourcegrid-openfoam"
rm -rf "$out" && mkdir -p "$out/case/system" "$out/case/0"
cargo build --release -q -p sourcegrid
target/release/sourcegrid mesh examples/half-wing-body.toml -o "$out/grid"
export WM_PROJECT_DIR=/usr/share/openfoam FOAM_ETC=/usr/share/openfoam/etc
case="$out/case"
head='FoamFile { version 2.0; format ascii; class dictionary; object'
cat > "$case/system/controlDict" <<DICT
$head controlDict; }
application potentialFoam; startFrom startTime; startTime 0; stopAt endTime; endTime 1; deltaT 1;
writeControl timeStep; writeInterval 1; writeFormat ascii; writePrecision 8; timeFormat general;
DICT
cat > "$case/system/fvSchemes" <<DICT
$head fvSchemes; }
ddtSchemes { default steadyState; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; div(div(phi,U)) Gauss linear; }
laplacianSchemes { default Gauss linear limited corrected 0.5; }
interpolationSchemes { default linear; }
snGradSchemes { default limited corrected 0.5; }
DICT
cat > "$case/system/fvSolution" <<DICT
$head fvSolution; }
solvers
{
    Phi { solver GAMG; smoother DIC; tolerance 1e-08; relTol 0.01; }
    p { solver GAMG; smoother DIC; tolerance 1e-08; relTol 0.01; }
}
potentialFlow { nNonOrthogonalCorrectors 4; }
DICT
cat > "$case/0/U" <<DICT
FoamFile { version 2.0; format ascii; class volVectorField; object U; }
dimensions [0 1 -1 0 0 0 0];
internalField uniform (1 0 0);
boundaryField
{
    inlet { type fixedValue; value uniform (1 0 0); }
    outlet { type zeroGradient; }
    "(farfield_.*|symmetry|fuselage|wing)" { type slip; }
}
DICT
cat > "$case/0/p" <<DICT
FoamFile { version 2.0; format ascii; class volScalarField; object p; }
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    outlet { type fixedValue; value uniform 0; }
    "(inlet|farfield_.*|symmetry|fuselage|wing)" { type zeroGradient; }
}
DICT
gmshToFoam "$out/grid/half-wing-body_v2.msh" -case "$case" > "$out/gmshToFoam.log"
python3 crates/sourcegrid/tests/independent/foam_patches.py "$out/grid/half-wing-body_v2.msh"
checkMesh -case "$case" > "$out/checkMesh.log"
grep -E "cells:|Max aspect|non-orthogonality Max|Max skewness|Mesh OK" "$out/checkMesh.log"
potentialFoam -case "$case" -writep > "$out/potentialFoam.log"
grep -E "Solving for Phi|Interpolated velocity error|ExecutionTime" "$out/potentialFoam.log" | tail -3
