#!/usr/bin/env bash
# Where an MPI frame's time goes: integrate, compact (device prefix sum, compaction, read-back),
# exchange, composite, gather, the compositing share
# of the frame (thesis 5.x: under 22.7%) and the bytes exchanged, at 1 and more ranks, in one run.
#
#   bench/mpi_share.sh FILE FIELD SIZE RANKS... [-- RENDER OPTIONS]
#   e.g. bench/mpi_share.sh ../shared/data/motorBike_100.vtu p 512x512 1 2 4 -- --partition 8
#
# Environment: SHELLMARCH (default build/shellmarch), OUT (default bench/results/DATE_COMMIT_mpi,
# the UTC date and HEAD's short hash, with _2, _3, ... if a run took it already), RUNS (default 3;
# the table has each rank count's median frame). Writes each run's stats, OUT/ranksN_runR.json,
# OUT/table.md and OUT/scaling.png (the phases stacked per rank count, thesis figure 5.4); the
# frames go to bench/out/mpi_NAME_SIZE/.
# Each run renders two frames (--orbit 2) and the table has the second, past the first frame's
# buffer set-up. frame_ms is rank 0's time from the frame message to the gathered image, every
# rank having built its BVH first; compositing share = 1 - (slowest rank's integrate) / frame_ms. Ranks beyond the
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
# shellcheck source=bench/results_folder.sh
source "$root/bench/results_folder.sh"
shellmarch=${SHELLMARCH:-$root/build/shellmarch}
out=${OUT:-$root/$(new_results_folder mpi)}
frames=$root/bench/out/mpi_$(basename "${file%.*}")_$size
runs=${RUNS:-3}
mkdir -p "$out" "$frames"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

for n in "${ranks[@]}"; do
  for run in $(seq 1 "$runs"); do
    mpirun --oversubscribe --mca mpi_yield_when_idle 1 -np "$n" "$shellmarch" render "$file" --field "$field" \
      --size "$size" --orbit 2 "${extra[@]}" --out "$frames/ranks${n}_%d.png" --stats "$out/ranks${n}_run${run}.json" -q
  done
done

/usr/bin/python3 - "$out" "$runs" "$file" "$size" "${ranks[@]}" <<'PY' | tee "$out/table.md"
import json, os, statistics, subprocess, sys
out, runs, file, size, ranks = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5:]
rows = []
for n in ranks:
    stats = [json.load(open(f"{out}/ranks{n}_run{r}.json")) for r in range(1, runs + 1)]
    s = sorted(stats, key=lambda x: x["frames"][-1]["frame_ms"])[len(stats) // 2]
    f = s["frames"][-1]
    f["work_ms"] = sum(r["integrate_ms"] for r in s["ranks"])
    rows.append((n, f))
print("| ranks | integrate (slowest rank) | compact | exchange | composite | gather | frame | compositing share | integrate, all ranks | bytes exchanged | fragments |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for n, f in rows:
    print(f"| {n} | {f['integrate_ms']:.0f} ms | {f['compact_ms']:.1f} ms | {f['exchange_ms']:.1f} ms | {f['composite_ms']:.1f} ms | "
          f"{f['gather_ms']:.1f} ms | {f['frame_ms']:.0f} ms | {100 * f['compositing_share']:.1f}% | {f['work_ms']:.0f} ms | "
          f"{f['bytes_exchanged']:,} | {f['fragments']:,} |")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
# Thesis figure 5.4: each rank count's frame as its phases stacked, and the integrate work summed
# over the ranks (on fewer cores than ranks, the measure that stays meaningful).
fig, ax = plt.subplots(figsize=(6.4, 4.6))
x = range(len(rows))
bottom = [0.0] * len(rows)
for key, label in [("integrate_ms", "integrate (slowest rank)"), ("compact_ms", "compact"), ("exchange_ms", "exchange"),
                   ("composite_ms", "composite"), ("gather_ms", "gather")]:
    v = [f[key] for _, f in rows]
    ax.bar(x, v, bottom=bottom, label=label)
    bottom = [b + y for b, y in zip(bottom, v)]
ax.plot(x, [f["work_ms"] for _, f in rows], "k--o", label="integrate, summed over the ranks")
for i, (_, f) in enumerate(rows):
    ax.text(i, bottom[i], f"{100 * f['compositing_share']:.0f}%", ha="center", va="bottom", fontsize=8)
ax.set_xticks(list(x))
ax.set_xticklabels([n for n, _ in rows])
ax.set_xlabel("ranks (above each bar: the compositing share of the frame)")
ax.set_ylabel("ms, median of %d runs" % runs)
ax.set_title("%s, %s" % (os.path.basename(file), size))
ax.legend(fontsize=8)
cores = os.cpu_count()
fig.text(0.01, 0.005, "bench/mpi_share.sh, %d cores, %s" % (cores, subprocess.run(["date", "-u", "+%F"], capture_output=True, text=True).stdout.strip()),
         fontsize=6)
fig.tight_layout(rect=(0, 0.03, 1, 1))
fig.savefig(os.path.join(out, "scaling.png"), dpi=120)
PY
