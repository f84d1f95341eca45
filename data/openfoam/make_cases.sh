#!/usr/bin/env bash
# Writes the OpenFOAM cases that tests read, from the tutorials Debian ships (packages openfoam
# and openfoam-examples, v1912). Run once by a developer; its output is committed, since CI does
# not install OpenFOAM (400 MB). Compressed ASCII (writeCompression on) keeps the cases small.
#
#   flange/      the laplacianFoam flange tutorial: 5,340 hexahedra and 372 prisms from
#                ansysToFoam, T at times 0 to 0.3, decomposed by decomposePar into 4
#                processor directories (hierarchical 2 2 1: non-convex pieces of a non-convex part).
#   flange_poly/ the same mesh turned polyhedral by polyDualMesh, T solved again on it, times 0
#                to 0.1, reconstructed only.
#
# Usage: data/openfoam/make_cases.sh [OUT_DIR]   (default: beside this script)
set -euo pipefail
out=$(cd "${1:-$(dirname "$0")}" && pwd)
tutorial=/usr/share/doc/openfoam-examples/examples/basic/laplacianFoam/flange
[ -d "$tutorial" ] || { echo "make_cases.sh: needs openfoam and openfoam-examples (apt-get install --no-install-recommends openfoam openfoam-examples)" >&2; exit 1; }
export WM_PROJECT_DIR=/usr/share/openfoam
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The tutorial's case with the mesh converted and written compressed, ready for a solver.
flange_case() {
  local dir=$1 end=$2
  cp -r "$tutorial" "$dir"
  sed -i "s/^endTime .*/endTime $end;/; s/^writeCompression .*/writeCompression on;/; s/^startFrom .*/startFrom startTime;/" \
    "$dir/system/controlDict"
  gunzip "$dir/flange.ans.gz"
  (cd "$dir" && ansysToFoam flange.ans -scale 0.001 > log.ansysToFoam 2>&1) || { tail "$dir/log.ansysToFoam" >&2; exit 1; }
}

run() {  # run DIR LOG COMMAND...
  local dir=$1 log=$2
  shift 2
  (cd "$dir" && "$@" > "$log" 2>&1) || { tail -20 "$dir/$log" >&2; exit 1; }
}

flange_case "$work/flange" 0.3
run "$work/flange" log.laplacianFoam laplacianFoam
cat > "$work/flange/system/decomposeParDict" <<'DICT'
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains 4;
method hierarchical;
coeffs { n (2 2 1); }
DICT
run "$work/flange" log.decomposePar decomposePar -time '0:'

flange_case "$work/flange_poly" 0.1
run "$work/flange_poly" log.polyDualMesh polyDualMesh 60 -overwrite
run "$work/flange_poly" log.laplacianFoam laplacianFoam

for case in flange flange_poly; do
  rm -rf "${out:?}/$case"
  mkdir -p "$out/$case"
  (cd "$work/$case" && cp -r constant system [0-9]* "$out/$case/" && if ls -d processor* >/dev/null 2>&1; then cp -r processor* "$out/$case/"; fi)
  # Only what a reader needs: the mesh, and T at each time.
  find "$out/$case" \( -name '*ProcAddressing*' -o -name 'faceZones*' -o -name 'uniform' -o -name 'log.*' \) -prune -exec rm -rf {} +
  find "$out/$case" -path '*/[0-9]*/*' ! -name 'T.gz' ! -name 'T' -exec rm -rf {} +
  : > "$out/$case/$case.foam"   # the empty marker file that ParaView users open
done
du -sh "$out"/flange "$out"/flange_poly
