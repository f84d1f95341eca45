#!/usr/bin/env bash
# Writes the Fluent cases that tests read, from the OpenFOAM flange beside them (data/openfoam,
# reconstructed) with Debian's OpenFOAM (v1912): foamMeshToFluent writes the mesh, foamDataToFluent
# T at t = 0.3 (as Fluent's TEMPERATURE). Run once by a developer; its output is committed, since
# CI does not install OpenFOAM.
#
#   flange.cas, flange.dat              the flange's 5,340 hexahedra and 372 prisms, one cell zone
#                                       (foamMeshToFluent writes one), ASCII
#   flange_zones.cas, flange_zones.dat  the same with its cells cut by number into two cell zones,
#                                       'fluid-1' (cells 1 to 2,856) and 'fluid-2', and the .dat's
#                                       cell values cut alike
#
# Usage: data/fluent/make_cases.sh [OUT_DIR]   (default: beside this script)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$(cd "${1:-$here}" && pwd)
command -v foamMeshToFluent >/dev/null || { echo "make_cases.sh: needs openfoam (apt-get install --no-install-recommends openfoam)" >&2; exit 1; }
export WM_PROJECT_DIR=/usr/share/openfoam
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cp -r "$here/../openfoam/flange" "$work/flange"
rm -rf "$work"/flange/processor*
cat > "$work/flange/system/foamDataToFluentDict" <<'DICT'
FoamFile { version 2.0; format ascii; class dictionary; object foamDataToFluentDict; }
T 3;
DICT
(cd "$work/flange" && foamMeshToFluent > log.mesh 2>&1 && foamDataToFluent -time 0.3 > log.data 2>&1) || {
  tail -20 "$work"/flange/log.* >&2
  exit 1
}
cp "$work/flange/fluentInterface/flange.msh" "$out/flange.cas"
cp "$work/flange/fluentInterface/flange0.3.dat" "$out/flange.dat"

# Two cell zones: the cell section (12 (1 1 1650 1 0)(types)) becomes two, zone 1 and zone 3, with
# a zone line for the new one; the .dat's cell values of zone 1 are cut at the same cell.
python3 - "$out/flange.cas" "$out/flange.dat" "$out/flange_zones.cas" "$out/flange_zones.dat" <<'PY'
import re, sys
cas, dat, cas_out, dat_out = sys.argv[1:]
text = open(cas).read()
m = re.search(r"\(12 \(1 1 ([0-9a-f]+) 1 0\)\(\n(.*?)\)\)", text, re.S)
cells = int(m.group(1), 16)
types = m.group(2).split()
assert len(types) == cells, (len(types), cells)
cut = cells // 2
def section(zone, first, last, values):
    return "(12 (%x %x %x 1 0)(\n %s\n))" % (zone, first, last, " ".join(values))
text = text[:m.start()] + section(1, 1, cut, types[:cut]) + "\n" + section(3, cut + 1, cells, types[cut:]) + text[m.end():]
text = text.replace("(39 (1 fluid fluid-1)())", "(39 (1 fluid fluid-1)())\n(39 (3 fluid fluid-2)())")
open(cas_out, "w").write(text)
data = open(dat).read()
m = re.search(r"\(300 \(3 1 1 0 0 1 (\d+)\)\(\n(.*?)\)\)", data, re.S)
values = m.group(2).split()
assert len(values) == cells and int(m.group(1)) == cells
data = data[:m.start()] + "(300 (3 1 1 0 0 1 %d)(\n%s\n))\n(300 (3 3 1 0 0 %d %d)(\n%s\n))" % (
    cut, "\n".join(values[:cut]), cut + 1, cells, "\n".join(values[cut:])) + data[m.end():]
open(dat_out, "w").write(data)
PY
du -sh "$out"/flange*.cas "$out"/flange*.dat
