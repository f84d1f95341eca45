#!/usr/bin/env bash
# The viewer soak (issue 35): `shellmarch view` on MESH under Xvfb with validation on, driven by a
# random script (bench_soak_script, seed SEED) for MINUTES, at RANKS ranks (under mpirun above 1).
# Every rank's VmRSS goes to OUT/rss.csv every STEP seconds; then Escape ends the viewer as a
# person would. Fails unless every rank exits 0, stderr has no Vulkan validation error and each
# rank's RSS at the end is within 5% of its RSS at minute 1; the report also goes to
# OUT/report.md. STATS=1 counts the frames shown (view --stats, which keeps an entry a frame on
# rank 0). OUT: default bench/results/DATE_COMMIT_soak_ranksRANKS (the UTC date and HEAD's short
# hash, with _2, _3, ... if a run took it already). Not a ctest: it takes MINUTES.
#   MINUTES=20 RANKS=1 SEED=1 STEP=5 STATS=0 OUT=DIR bash bench/soak.sh [MESH]
set -euo pipefail
cd "$(dirname "$0")/.."
mesh=${1:-data/flange/flange.pvd}
minutes=${MINUTES:-20}
ranks=${RANKS:-1}
step=${STEP:-5}
# shellcheck source=bench/results_folder.sh
source bench/results_folder.sh
out=${OUT:-$(new_results_folder "soak_ranks$ranks")}
mkdir -p "$out"
work=$(mktemp -d)

# The mesh's fields and ranges, so that every action is one the viewer can run on it.
./build/shellmarch info "$mesh" --json -q >"$work/info.json"
read -r timesteps fields < <(python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
print(j["timesteps"], " ".join("%s:%r:%r" % (f["name"], *f["range"]) for f in j["fields"]))' "$work/info.json")
# Twenty actions a second outlast any frame rate this machine gives, so the script never runs out.
# shellcheck disable=SC2086
./build/bench_soak_script "${SEED:-1}" $((minutes * 60 * 20)) "$work" "$ranks" "$timesteps" $fields >"$work/script.txt"

n=150
while [ -e /tmp/.X$n-lock ]; do n=$((n + 1)); done
Xvfb :$n -screen 0 1280x1024x24 -nolisten tcp >/dev/null 2>&1 &
xvfb=$!
trap 'kill $xvfb 2>/dev/null; rm -rf "$work"' EXIT
for _ in $(seq 100); do [ -e /tmp/.X11-unix/X$n ] && break; sleep 0.1; done
export DISPLAY=:$n SHELLMARCH_VALIDATION=1

run=(./build/shellmarch)
extra=()
[ "${STATS:-0}" = 1 ] && extra+=(--stats "$out/stats.json")
if [ "$ranks" -gt 1 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  run=(mpirun --oversubscribe -np "$ranks" ./build/shellmarch)
  extra+=(--partition 4)  # as tests/app/test_viewer.cpp runs it: clusters for every worker
fi
"${run[@]}" view "$mesh" --size 768x480 --script "$work/script.txt" "${extra[@]}" \
  >"$out/stdout.log" 2>"$out/stderr.log" &
viewer=$!

# Each rank's pid: the viewer itself, or mpirun's children by their OMPI_COMM_WORLD_RANK.
declare -A pid_of=()
for _ in $(seq 600); do
  if [ "$ranks" -eq 1 ]; then pid_of[0]=$viewer; else
    for p in $(pgrep -P "$viewer" || true); do
      r=$(tr '\0' '\n' </proc/"$p"/environ 2>/dev/null | sed -n 's/^OMPI_COMM_WORLD_RANK=//p')
      [ -n "$r" ] && pid_of[$r]=$p
    done
  fi
  [ ${#pid_of[@]} -eq "$ranks" ] && break
  sleep 0.1
done

echo "t_s,rank,rss_kb" >"$out/rss.csv"
start=$SECONDS
while [ $((SECONDS - start)) -lt $((minutes * 60)) ] && kill -0 "$viewer" 2>/dev/null; do
  for r in "${!pid_of[@]}"; do
    rss=$(awk '/^VmRSS/ {print $2}' /proc/"${pid_of[$r]}"/status 2>/dev/null || true)
    [ -n "$rss" ] && echo "$((SECONDS - start)),$r,$rss" >>"$out/rss.csv"
  done
  sleep "$step"
done
if kill -0 "$viewer" 2>/dev/null; then
  window=$(xdotool search --name '^shellmarch - ' | head -1)
  xdotool mousemove --window "$window" 500 300 key Escape
fi
status=0
wait "$viewer" || status=$?

python3 - "$out" "$status" "$minutes" <<'PY' | tee "$out/report.md"
import collections, csv, json, sys
out, status, minutes = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rss = collections.defaultdict(list)  # rank: [(t_s, kB)]
for row in csv.DictReader(open(f"{out}/rss.csv")):
    rss[int(row["rank"])].append((int(row["t_s"]), int(row["rss_kb"])))
ranks = sorted(rss)
def at(r, t):  # the first sample at or after t seconds, else the last
    return next((kb for s, kb in rss[r] if s >= t), rss[r][-1][1])
print("minute | " + " | ".join(f"rank {r} RSS MiB" for r in ranks))
print("---|" + "---|" * len(ranks))
for m in range(minutes + 1):
    print(f"{m} | " + " | ".join(f"{at(r, 60 * m) / 1024:.1f}" for r in ranks))
failed = status != 0
for r in ranks:
    one, end = at(r, 60), rss[r][-1][1]
    peak = max(kb for s, kb in rss[r] if s >= 60) if rss[r][-1][0] >= 60 else end
    growth = 100.0 * (end - one) / one
    print(f"rank {r}: {one / 1024:.1f} MiB at minute 1, {end / 1024:.1f} at the end ({growth:+.2f}%), peak after minute 1 {peak / 1024:.1f}")
    failed |= growth > 5.0
errors = sum("Vulkan validation error" in line for line in open(f"{out}/stderr.log"))
try:
    frames = json.load(open(f"{out}/stats.json"))["frames"]
    full = [f for f in frames if f["level"] == 0]
    print(f"{len(frames)} frames shown ({len(full)} at full resolution), the last at {frames[-1]['t_s']:.0f} s")
except (OSError, ValueError, IndexError, KeyError):
    print("frames not counted (STATS=1 counts them)")
print(f"exit status {status}, {errors} validation errors")
sys.exit(1 if failed or errors else 0)
PY
