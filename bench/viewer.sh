#!/usr/bin/env bash
# The viewer's numbers (issue 9), under Xvfb on this machine: frames per second while the camera
# spins, at the reduced level and at full resolution, in a 768x512 window (SIZE=WxH for
# another); further arguments go to `shellmarch view` (--traversal ray-query, say). The figures
# are printed and added to OUT/viewer.txt (OUT: default bench/results/DATE_COMMIT_viewer, the UTC
# date and HEAD's short hash; runs on the same day and commit add to the same file).
#   bash bench/viewer.sh [MESH FIELD [RANKS [VIEW OPTIONS...]]]   (default: the bundled flange, T, 1 rank)
set -euo pipefail
cd "$(dirname "$0")/.."
mesh=${1:-data/flange/flange.pvd}
field=${2:-T}
ranks=${3:-1}
shift $(($# < 3 ? $# : 3))
size=${SIZE:-768x512}
# shellcheck source=bench/results_folder.sh
source bench/results_folder.sh
results=${OUT:-$(results_folder viewer)}
mkdir -p "$results"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cat > "$out/spin.txt" <<'SCRIPT'
wait-frame
spin 45 10
wait-frame
reduce off
spin 45 10
wait-frame
quit
SCRIPT
run=(./build/shellmarch)
if [ "$ranks" -gt 1 ]; then
  if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
  run=(mpirun --oversubscribe -np "$ranks" ./build/shellmarch)
fi
xvfb-run -a -s "-screen 0 1280x1024x24" "${run[@]}" view "$mesh" --field "$field" --size "$size" \
  --script "$out/spin.txt" --stats "$out/spin.json" -q "$@"
python3 - "$out/spin.json" "$mesh" "$ranks" "$size $*" <<'PY' | tee -a "$results/viewer.txt"
import json, sys
frames = json.load(open(sys.argv[1]))["frames"]
# The spin at reduced resolution: its reduced frames; then at full resolution: the level-0
# frames after the last reduced one, leaving out the final frame once the spin stops.
reduced = [f for f in frames if f["level"] > 0]
last = frames.index(reduced[-1])
full = [f for f in frames[last + 1:] if f["level"] == 0][1:-1]
def fps(fs):
    if len(fs) < 2: return float("nan")
    return (len(fs) - 1) / (fs[-1]["t_s"] - fs[0]["t_s"])
def median(xs):
    xs = sorted(xs); return xs[len(xs) // 2] if xs else float("nan")
print(f"{sys.argv[2]}, {sys.argv[3]} rank(s), window {sys.argv[4]}:")
level = median([f["level"] for f in reduced])
size = next(f for f in reduced if f["level"] == level)
print(f"  reduced (median level {level}, {size['width']}x{size['height']}): "
      f"{fps(reduced):.1f} fps, median frame {median([f['frame_ms'] for f in reduced]):.0f} ms over {len(reduced)} frames")
refine = frames[last + 1]["t_s"] - reduced[-1]["t_s"]
print(f"  the full frame followed the last reduced one after {refine:.2f} s")
print(f"  full resolution: {fps(full):.2f} fps, median frame {median([f['frame_ms'] for f in full]):.0f} ms over {len(full)} frames")
PY
