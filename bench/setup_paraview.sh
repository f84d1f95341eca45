#!/usr/bin/env bash
# Makes ParaView 5.11's pvbatch usable for bench/run.sh, from Debian 12's packages.
#
# Debian's python3-paraview conflicts with python3-vtk9, and installing it removes libvtk9-dev
# (which shellmarch builds against), so it is never installed: its .deb is downloaded and unpacked
# into bench/.paraview/root instead, and pvbatch is run with
#   PYTHONPATH=bench/.paraview/root/usr/lib/python3/dist-packages
# which puts ParaView's own paraview/ and vtkmodules/ packages ahead of python3-vtk9's.
# The paraview package itself (pvbatch, the libraries) installs alongside libvtk9-dev without
# removing anything, and xvfb-run gives pvbatch the X display its OpenGL needs.
#
# Idempotent: installs and unpacks only what is missing, then checks that
# `from paraview.simple import *` works in a pvbatch script. Prints the PYTHONPATH to use.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
dir="$here/.paraview"
root="$dir/root"
pypath="$root/usr/lib/python3/dist-packages"

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

# Refuse to go on if python3-paraview got installed some other way: it has removed libvtk9-dev.
if installed python3-paraview; then
  echo "setup_paraview: python3-paraview is installed; it conflicts with python3-vtk9/libvtk9-dev." >&2
  echo "setup_paraview: remove it (apt-get remove python3-paraview) and reinstall libvtk9-dev python3-vtk9." >&2
  exit 1
fi

missing=()
for p in paraview xvfb xauth; do installed "$p" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  # Simulate first: never let this install remove a package (libvtk9-dev above all).
  if ! $SUDO apt-get install -s --no-install-recommends "${missing[@]}" >/dev/null 2>&1; then
    $SUDO apt-get update
  fi
  if $SUDO apt-get install -s --no-install-recommends "${missing[@]}" | grep -q '^Remv '; then
    echo "setup_paraview: installing ${missing[*]} would remove packages; refusing:" >&2
    $SUDO apt-get install -s --no-install-recommends "${missing[@]}" | grep '^Remv ' >&2
    exit 1
  fi
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The python modules, unpacked (not installed) from the python3-paraview .deb that matches the
# installed paraview.
want=$(dpkg-query -W -f='${Version}' paraview)
stamp="$dir/unpacked-version"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || [ ! -f "$pypath/paraview/simple.py" ]; then
  mkdir -p "$dir"
  rm -rf "$root"
  rm -f "$dir"/python3-paraview_*.deb
  (cd "$dir" && apt-get download "python3-paraview=$want" 2>/dev/null || {
    $SUDO apt-get update && apt-get download "python3-paraview=$want"
  })
  dpkg -x "$dir"/python3-paraview_*.deb "$root"
  echo "$want" >"$stamp"
fi

# Check: pvbatch runs, and its python finds paraview.simple in the unpacked tree.
pvbatch --version
check=$(mktemp --suffix=.py)
trap 'rm -f "$check"' EXIT
cat >"$check" <<'PY'
from paraview.simple import *
import paraview
print("setup_paraview: paraview.simple from", paraview.__file__)
PY
PYTHONPATH="$pypath" xvfb-run -a pvbatch "$check" 2>&1 | grep -v '^$'
echo "PYTHONPATH=$pypath"
