#!/usr/bin/env bash
# ctest's way into tf_roundtrip.py: runs it under pvbatch with the ParaView that
# bench/setup_paraview.sh unpacks, or exits 77 (skipped) where that has not been run.
# Usage: tf_roundtrip.sh PATH/TO/tf_tool
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
pypath="$here/../../bench/.paraview/root/usr/lib/python3/dist-packages"
for program in pvbatch xvfb-run; do
  if ! command -v "$program" >/dev/null; then
    echo "SKIP: $program is not installed; run bash bench/setup_paraview.sh"
    exit 77
  fi
done
if [ ! -f "$pypath/paraview/simple.py" ]; then
  echo "SKIP: ParaView's python modules are not unpacked; run bash bench/setup_paraview.sh"
  exit 77
fi
PYTHONPATH="$pypath" exec xvfb-run -a pvbatch "$here/tf_roundtrip.py" "$1"
