#!/usr/bin/env bash
# Where an MPI frame's time goes: integrate, compact (device prefix sum, compaction, read-back),
# exchange, composite, gather, the compositing share
# of the frame (thesis 5.x: under 22.7%) and the bytes exchanged, at 1 and more ranks, in one run.
#
#   bench/mpi_share.sh FILE FIELD SIZE RANKS... [-- RENDER OPTIONS]
#   e.g. bench/mpi_share.sh ../shared/data/motorBike_100.vtu p 512x512 1 2 4 -- --partition 8
#
# Environment: SHELLMARCH (default build/shellmarch), OUT (default bench/out/mpi_NAME_SIZE),
# RUNS (default 3; the table has each rank count's median frame).
# frame_ms is rank 0's time from the frame message to the gathered image, every rank having built
# its BVH first; compositing share = 1 - (slowest rank's integrate) / frame_ms. Ranks beyond the
# cores share them: on a 2-core machine the integrate times of 3 workers overlap.
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n '2,6p' "$0" >&2
  exit 2
fi
file=$(readlink -f "$1")
field=$2
size=$3
shift 3
ranks=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do ranks+=("$1"); shift; done
[ $# -gt 0 ] && shift
extra=("$@")

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
shellmarch=${SHELLMARCH:-$root/build/shellmarch}
out=${OUT:-$root/bench/out/mpi_$(basename "${file%.*}")_$size}
runs=${RUNS:-3}
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

for n in "${ranks[@]}"; do
  for run in $(seq 1 "$runs"); do
    mpirun --oversubscribe --mca mpi_yield_when_idle 1 -np "$n" "$shellmarch" render "$file" --field "$field" \
      --size "$size" "${extra[@]}" --out "$out/ranks${n}.png" --stats "$out/ranks${n}_run${run}.json" -q
  done
done

python3 - "$out" "$runs" "${ranks[@]}" <<'PY' | tee "$out/table.md"
import json, statistics, sys
out, runs, ranks = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
print("| ranks | integrate (slowest rank) | compact | exchange | composite | gather | frame | compositing share | bytes exchanged | fragments |")
print("|---|---|---|---|---|---|---|---|---|---|")
for n in ranks:
    frames = [json.load(open(f"{out}/ranks{n}_run{r}.json"))["frames"][0] for r in range(1, runs + 1)]
    f = sorted(frames, key=lambda x: x["frame_ms"])[len(frames) // 2]
    print(f"| {n} | {f['integrate_ms']:.0f} ms | {f['compact_ms']:.1f} ms | {f['exchange_ms']:.1f} ms | {f['composite_ms']:.1f} ms | "
          f"{f['gather_ms']:.1f} ms | {f['frame_ms']:.0f} ms | {100 * f['compositing_share']:.1f}% | "
          f"{f['bytes_exchanged']:,} | {f['fragments']:,} |")
PY
