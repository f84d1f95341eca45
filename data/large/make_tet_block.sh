#!/usr/bin/env bash
# Writes a large non-convex tetrahedral mesh for preprocessing benchmarks: a block with two
# crossing cylindrical holes, meshed by gmsh (Debian package gmsh). Not committed: it is large.
#
# Usage: data/large/make_tet_block.sh OUT.vtk|OUT.vtu [MESH_SIZE]
#   MESH_SIZE 0.0066 (the default) gives 2.9 million tetrahedra (about 3.5 minutes on one core);
#   0.012 gives half a million.
#   OUT.vtu gets a point field f = sin(6x) cos(5y) + z, to render (VTK's Python, python3-vtk9).
set -euo pipefail
out=${1:?usage: make_tet_block.sh OUT.vtk [MESH_SIZE]}
size=${2:-0.0066}
command -v gmsh >/dev/null || { echo "make_tet_block.sh: needs gmsh (apt-get install --no-install-recommends gmsh)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/block.geo" <<GEO
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 0.6, 0.4};
Cylinder(2) = {-0.1, 0.3, 0.2, 1.2, 0, 0, 0.12};
Cylinder(3) = {0.5, -0.1, 0.2, 0, 0.8, 0, 0.1};
BooleanDifference(4) = { Volume{1}; Delete; }{ Volume{2, 3}; Delete; };
Physical Volume("block") = {4};
Mesh.MeshSizeMin = $size;
Mesh.MeshSizeMax = $size;
Mesh.SaveAll = 0;
GEO
mesh=$out
[[ $out == *.vtu ]] && mesh=$work/block.vtk
gmsh -3 -nt 1 -format vtk -bin "$work/block.geo" -o "$mesh" > "$work/gmsh.log" 2>&1 \
  || { tail -20 "$work/gmsh.log" >&2; exit 1; }
if [[ $out == *.vtu ]]; then
  /usr/bin/python3 - "$mesh" "$out" <<'PY'
import math, sys
import vtk
reader = vtk.vtkUnstructuredGridReader()
reader.SetFileName(sys.argv[1])
reader.Update()
grid = reader.GetOutput()
f = vtk.vtkFloatArray()
f.SetName("f")
for i in range(grid.GetNumberOfPoints()):
    x, y, z = grid.GetPoint(i)
    f.InsertNextValue(math.sin(6 * x) * math.cos(5 * y) + z)
grid.GetPointData().AddArray(f)
writer = vtk.vtkXMLUnstructuredGridWriter()
writer.SetFileName(sys.argv[2])
writer.SetInputData(grid)
writer.Write()
PY
fi
grep -E "tetrahedra|Info    : [0-9]+ nodes" "$work/gmsh.log" | tail -3
