#!/usr/bin/env bash
# Runs libFuzzer targets for SECONDS each (default 30) from seed corpora made of real files:
#   bash tests/fuzz/run.sh BUILD_DIR [SECONDS [TARGET...]]   (targets: mesh transfer_function session view_actions)
# BUILD_DIR is a clang build configured with -DSHELLMARCH_FUZZ=ON. A target that crashes, trips a
# sanitizer or throws anything but InputError fails the run; its reproducer is left in
# BUILD_DIR/fuzz/findings/. Prints each target's executions per second.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "$1" && pwd)
seconds=${2:-30}
targets=("${@:3}")
[ ${#targets[@]} -gt 0 ] || targets=(mesh transfer_function session view_actions)
shared=$root/../shared/data
work=$build/fuzz
rm -rf "$work/corpus" "$work/cgns"
mkdir -p "$work/cgns" "$work/corpus/mesh" "$work/corpus/transfer_function" "$work/corpus/session" "$work/corpus/view_actions" \
  "$work/findings"

# Mesh seeds: the format byte (0 .vtu, 1 .vtk, 2 .pvd, 5 .cgns) and the file.
seed() { { printf "\\$(printf '%03o' "$1")"; cat "$2"; } >"$work/corpus/mesh/$(basename "$2").$1"; }
seed 0 "$root/data/flange/flange_000.vtu"
[ -f "$shared/spx.vtk" ] && seed 1 "$shared/spx.vtk"
seed 2 "$root/data/flange/flange.pvd"
printf '# vtk DataFile Version 3.0\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\nPOINT_DATA 4\nSCALARS f float\nLOOKUP_TABLE default\n0 1 2 3\n' >"$work/corpus/mesh/tet.vtk.raw"
seed 1 "$work/corpus/mesh/tet.vtk.raw" && rm "$work/corpus/mesh/tet.vtk.raw"
# Claims the pre-read checks refuse (issue 35): a FIELD block of the point data, a short
# CELL_TYPES, a short SCALARS, and a DataArray's NumberOfComponents.
text_seed() { printf '%b' "$3" >"$work/corpus/mesh/$2" && seed "$1" "$work/corpus/mesh/$2" && rm "$work/corpus/mesh/$2"; }
tet='# vtk DataFile Version 3.0\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\n'
text_seed 1 field_in_point_data.vtk "${tet}CELL_TYPES 1\n10\nPOINT_DATA 4\nFIELD FieldData 1\nf 2 4 float\n0 1 2 3 4 5 6 7\n"
text_seed 1 short_cell_types.vtk "${tet/CELLS 1 5/CELLS 2 10}4 0 1 2 3\nCELL_TYPES 1\n10\n"
text_seed 1 short_scalars.vtk "${tet}CELL_TYPES 1\n10\nPOINT_DATA 4\nSCALARS f float 2\nLOOKUP_TABLE default\n0 1 2\n"
text_seed 0 components.vtu '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">\n<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1">\n<PointData><DataArray type="Float32" Name="U" NumberOfComponents="2" format="ascii">0 1 2 3 4 5 6 7</DataArray></PointData>\n<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>\n<Cells><DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3</DataArray><DataArray type="Int64" Name="offsets" format="ascii">4</DataArray><DataArray type="UInt8" Name="types" format="ascii">10</DataArray></Cells>\n</Piece></UnstructuredGrid></VTKFile>\n'
# Large offsets (issue 35): Float64 points at UTM coordinates, a field near 1e5 varying by
# hundredths, and one spanning more than a float.
text_seed 0 utm.vtu '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian">\n<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1">\n<PointData><DataArray type="Float64" Name="p" format="ascii">100000.01 100000.02 100000.005 100000.015</DataArray><DataArray type="Float64" Name="w" format="ascii">-1.8e38 1.8e38 0 1e38</DataArray></PointData>\n<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">512345.678 4234567.891 1234.5 512345.679 4234567.891 1234.5 512345.678 4234567.892 1234.5 512345.678 4234567.891 1234.501</DataArray></Points>\n<Cells><DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3</DataArray><DataArray type="Int64" Name="offsets" format="ascii">4</DataArray><DataArray type="UInt8" Name="types" format="ascii">10</DataArray></Cells>\n</Piece></UnstructuredGrid></VTKFile>\n'

# A quadratic tetrahedron (VTK type 24), cut into eight linear ones (issue 37).
text_seed 1 tet10.vtk '# vtk DataFile Version 3.0\ntet10\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 10 float\n0 0 0 1 0 0 0 1 0 0 0 1 0.5 0 0 0.5 0.5 0 0 0.5 0 0 0 0.5 0.5 0 0.5 0 0.5 0.5\nCELLS 1 11\n10 0 1 2 3 4 5 6 7 8 9\nCELL_TYPES 1\n24\nPOINT_DATA 10\nSCALARS f float\nLOOKUP_TABLE default\n0 1 2 3 0.5 1.5 1 1.5 2 2.5\n'
# A 20-node hexahedron (VTK type 25), completed with face and body centres and cut into eight.
text_seed 1 hex20.vtk '# vtk DataFile Version 3.0\nhex20\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 20 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 0.5 0 0 1 0.5 0 0.5 1 0 0 0.5 0 0.5 0 1 1 0.5 1 0.5 1 1 0 0.5 1 0 0 0.5 1 0 0.5 1 1 0.5 0 1 0.5\nCELLS 1 21\n20 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19\nCELL_TYPES 1\n25\nPOINT_DATA 20\nSCALARS f float\nLOOKUP_TABLE default\n0 1 2 1 1 2 3 2 0.5 1.5 1.5 0.5 1.5 2.5 2.5 1.5 0.5 1.5 2.5 1.5\n'

# OpenFOAM (3) and EnSight (4) cases: a second byte picks the file replaced (in name order; for
# EnSight only its .case), a seed per file with its own bytes (issue 37).
case_seeds() {
  local format=$1 dir=$2 i=0
  while IFS= read -r file; do
    { printf "\\$(printf '%03o' "$format")\\$(printf '%03o' "$i")"; cat "$dir/$file"; } >"$work/corpus/mesh/$(basename "$dir").$i"
    i=$((i + 1))
  done < <(cd "$dir" && find . -type f ! -path ./constant/polyMesh/boundary | sed 's|^\./||' | LC_ALL=C sort)
}
case_seeds 3 "$here/foam_case"
{ printf '\004\000'; cat "$here/ensight_case/mesh.case"; } >"$work/corpus/mesh/ensight_case.0"
# CGNS (5): the files make_cgns writes, built in the same build (issue 37).
"$build/tests/make_cgns" "$work/cgns"
for file in tiny steady structured broken/section_gap; do seed 5 "$work/cgns/$file.cgns"; done

printf '[{"Name":"seed","ColorSpace":"Diverging","RGBPoints":[0,0.23,0.3,0.75, 0.5,0.86,0.86,0.86, 1,0.7,0.016,0.15],"Points":[0,0,0.5,0, 1,1,0.5,0],"NanColor":[1,1,0]}]\n' \
  >"$work/corpus/transfer_function/cool_to_warm.json"
cp "$here/seed_session.json" "$work/corpus/session/"
# The action generator reads any bytes as a script: one seed of every byte value starts it off.
printf "$(printf '\\%03o' $(seq 0 255))" >"$work/corpus/view_actions/bytes"

status=0
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
for target in "${targets[@]}"; do
  log=$work/$target.log
  if "$build/fuzz_$target" -seed=1 -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
      -artifact_prefix="$work/findings/$target-" "$work/corpus/$target" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
    echo "fuzz_$target: no finding in ${seconds} s, $runs runs, $((runs / seconds)) per second"
  else
    echo "fuzz_$target: FINDING (see $log and $work/findings/)" >&2
    grep -E '^==|ERROR|terminate|what\(\)' "$log" | head -20 >&2
    status=1
  fi
done
exit $status
