#!/usr/bin/env bash
# Regenerate the small "flange" test data set of shellmarch from Debian's OpenFOAM packages.
#
# The OpenFOAM v1912 tutorial basic/laplacianFoam/flange (transient heat conduction in an
# ANSYS-meshed flange; Debian package openfoam-examples, GPL-3+) is meshed with ansysToFoam,
# solved with laplacianFoam and exported with foamToVTK. The internal volume mesh of every
# STRIDE-th written time step is then rewritten with VTK as zlib-compressed, appended-binary
# XML .vtu files holding the point field T only, next to this script:
#
#   flange.pvd             ParaView collection (time series) of the files below
#   flange_NNN.vtu         NNN = 000, 001, ... in time order
#
# Usage: data/flange/make_flange.sh        (about 10 s on one core)
#
# Needs the Debian 12 packages openfoam, openfoam-examples and python3-vtk9. When they are
# missing and the script runs as root it installs them with apt-get; otherwise it says how.
# Deterministic: the same packages give byte-identical output. The work folder is a fresh
# temporary directory, removed on exit.

set -euo pipefail

# Keep every STRIDE-th of the tutorial's 31 written steps (t = 0, 0.1, ..., 3 s):
# 3 -> 11 steps, t = 0, 0.3, ..., 3.0 (all 31 steps would be about 3.6 MB).
STRIDE=3

OUT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd -P)"
TUTORIAL=/usr/share/doc/openfoam-examples/examples/basic/laplacianFoam/flange
PACKAGES=(openfoam openfoam-examples python3-vtk9)

die() { echo "make_flange.sh: error: $*" >&2; exit 1; }
trap 'echo "make_flange.sh: error: command failed (exit $?) at line $LINENO: $BASH_COMMAND" >&2' ERR

# --- 1. packages -------------------------------------------------------------------------------
missing_packages() {
    local p
    for p in "${PACKAGES[@]}"; do
        [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)" = installed ] \
            || printf '%s\n' "$p"
    done
}
command -v dpkg-query >/dev/null || die "dpkg-query not found: this script expects Debian 12 (bookworm)"
mapfile -t missing < <(missing_packages)
if [ "${#missing[@]}" -gt 0 ]; then
    install_cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${PACKAGES[*]}"
    if [ "$(id -u)" -eq 0 ]; then
        echo "make_flange.sh: installing missing packages: ${missing[*]}"
        apt-get update || die "apt-get update failed"
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${PACKAGES[@]}" \
            || die "could not install ${PACKAGES[*]}"
        mapfile -t missing < <(missing_packages)
        [ "${#missing[@]}" -eq 0 ] || die "still missing after install: ${missing[*]}"
    else
        die "missing Debian packages: ${missing[*]}
  install them as root with:
    $install_cmd"
    fi
fi
for tool in ansysToFoam laplacianFoam foamToVTK gunzip; do
    command -v "$tool" >/dev/null || die "'$tool' not found on PATH"
done
[ -d "$TUTORIAL" ] || die "tutorial case not found: $TUTORIAL (package openfoam-examples)"

# Python with VTK: Debian's python3-vtk9 lives in /usr/bin/python3 (a python3 earlier on PATH,
# e.g. from pyenv, may lack it).
PYTHON=
for py in /usr/bin/python3 python3; do
    if "$py" -c 'import vtkmodules.vtkIOXML' >/dev/null 2>&1; then PYTHON=$py; break; fi
done
[ -n "$PYTHON" ] || die "no python3 that can 'import vtkmodules.vtkIOXML' (package python3-vtk9)"

# --- 2. OpenFOAM environment ---------------------------------------------------------------------
# Debian installs the binaries in /usr/bin and the libraries in the system library path, so
# WM_PROJECT_DIR is all the applications need (they look up etc/controlDict and etc/cellModels
# under it). Debian's etc/bashrc is not needed, and it fails under 'set -u'.
export WM_PROJECT_DIR=/usr/share/openfoam
[ -f "$WM_PROJECT_DIR/etc/controlDict" ] || die "$WM_PROJECT_DIR/etc/controlDict not found (package openfoam)"
export LC_ALL=C

# --- 3. run the case in a temporary folder --------------------------------------------------------
WORK="$(mktemp -d "${TMPDIR:-/tmp}/make_flange.XXXXXX")"
cleanup() { rm -rf "$WORK"; }
trap cleanup EXIT

CASE="$WORK/flange"
cp -r "$TUTORIAL" "$CASE"
chmod -R u+w "$CASE"
# Debian gzips the larger tutorial files (here flange.ans).
find "$CASE" -type f -name '*.gz' -exec gunzip -f {} +
[ -f "$CASE/flange.ans" ] || die "flange.ans missing after gunzip"

run() {  # run <log name> <command...>: log to the work folder, show the log on failure
    local log="$CASE/log.$1"; shift
    echo "make_flange.sh: running $*"
    if ! (cd "$CASE" && "$@") >"$log" 2>&1; then
        tail -n 40 "$log" >&2
        die "'$*' failed (log above)"
    fi
}
run ansysToFoam   ansysToFoam flange.ans -scale 0.001
run laplacianFoam laplacianFoam
run foamToVTK     foamToVTK -no-boundary -no-lagrangian -fields '(T)'

SERIES="$CASE/VTK/flange.vtm.series"
[ -f "$SERIES" ] || die "foamToVTK did not write $SERIES"

# --- 4. gather the internal mesh, point data T only, into OUT_DIR --------------------------------
STAGE="$WORK/out"
mkdir "$STAGE"
"$PYTHON" - "$SERIES" "$STAGE" "$STRIDE" <<'PY'
import json, os, re, sys
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader, vtkXMLUnstructuredGridWriter
from vtkmodules.vtkCommonDataModel import vtkFieldData

series, stage, stride = sys.argv[1], sys.argv[2], int(sys.argv[3])
vtk_dir = os.path.dirname(series)
with open(series) as f:
    entries = json.load(f)["files"]
if len(entries) != 31:
    sys.exit("expected 31 time steps in %s, found %d" % (series, len(entries)))
entries = entries[::stride]

def internal_vtu(vtm):
    """Path of the internal-mesh piece named in a foamToVTK .vtm file."""
    with open(os.path.join(vtk_dir, vtm)) as f:
        m = re.search(r"""<DataSet\s+name=['"]internal['"]\s+file=['"]([^'"]+)['"]""", f.read())
    if not m:
        sys.exit("no internal mesh in " + vtm)
    return os.path.join(vtk_dir, m.group(1))

pvd = ['<?xml version="1.0"?>',
       '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
       '  <Collection>']
for i, e in enumerate(entries):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(internal_vtu(e["name"]))
    r.Update()
    if r.GetErrorCode():
        sys.exit("could not read " + internal_vtu(e["name"]))
    g = r.GetOutput()
    pd = g.GetPointData()
    if pd.GetArray("T") is None:
        sys.exit("no point field T in " + e["name"])
    for name in [pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())]:
        if name != "T":
            pd.RemoveArray(name)
    g.GetCellData().Initialize()          # drop cell data
    g.SetFieldData(vtkFieldData())        # drop TimeValue; the .pvd carries the time
    name = "flange_%03d.vtu" % i
    w = vtkXMLUnstructuredGridWriter()
    w.SetFileName(os.path.join(stage, name))
    w.SetInputData(g)
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    w.SetCompressorTypeToZLib()
    w.SetHeaderTypeToUInt32()
    if w.Write() != 1:
        sys.exit("could not write " + name)
    pvd.append('    <DataSet timestep="%s" part="0" file="%s"/>' % (repr(e["time"]), name))
pvd += ['  </Collection>', '</VTKFile>', '']
with open(os.path.join(stage, "flange.pvd"), "w") as f:
    f.write("\n".join(pvd))
print("make_flange.sh: wrote %d steps" % len(entries))
PY

# Replace the previous output (only the files this script makes).
rm -f "$OUT_DIR"/flange.pvd "$OUT_DIR"/flange_[0-9][0-9][0-9].vtu
cp "$STAGE"/flange.pvd "$STAGE"/flange_[0-9][0-9][0-9].vtu "$OUT_DIR"/
echo "make_flange.sh: done: $(ls "$STAGE" | wc -l) files in $OUT_DIR ($(du -ch "$OUT_DIR"/flange.pvd "$OUT_DIR"/flange_*.vtu | tail -n 1 | cut -f1))"
