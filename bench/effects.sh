#!/usr/bin/env bash
# What each secondary effect (thesis 3.4) costs a frame: the same orbit rendered plain and with
# each effect, on one rank, in one run, against the thesis' own slowdowns.
#
#   bench/effects.sh
#
# Environment: SHELLMARCH (default build/shellmarch), OUT (default bench/results/DATE_COMMIT_effects,
# the UTC date and HEAD's short hash, with _2, _3, ... if a run took it already), SIZE
# (default 512x512), FRAMES (default 5: the orbit; the first frame is a warm-up and is left out),
# TRAVERSAL (default compute), DATASETS (default "flange bluntfin"), LIGHT (default 1,2,0.5: toward
# the directional light that casts the shadows), AO (default 8: ambient occlusion's rays, of the
# default radius), SHADOW_STEP (default 1: --shadow-step for the shadow and occlusion runs).
# Writes OUT/table.md, and OUT/NAME_EFFECT.png, each orbit's first frame.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=bench/results_folder.sh
source "$root/bench/results_folder.sh"
shellmarch=${SHELLMARCH:-$root/build/shellmarch}
out=${OUT:-$root/$(new_results_folder effects)}
size=${SIZE:-512x512}
frames=${FRAMES:-5}
traversal=${TRAVERSAL:-compute}
datasets=${DATASETS:-flange bluntfin}
light=${LIGHT:-1,2,0.5}
ao=${AO:-8}
step=${SHADOW_STEP:-1}
mkdir -p "$out"

declare -A file=([flange]=$root/data/flange/flange.pvd [bluntfin]=$root/../shared/data/bluntfin_tet.vtu)
declare -A field=([flange]=T [bluntfin]=Density)
declare -A effect=([plain]="" [phong]="--shading phong" [shadows]="--shadows --light $light --shadow-step $step"
                   [ao]="--ao $ao --shadow-step $step")

for name in $datasets; do
  for e in plain phong shadows ao; do
    # shellcheck disable=SC2086
    "$shellmarch" render "${file[$name]}" --field "${field[$name]}" --size "$size" --orbit "$frames" \
      --traversal "$traversal" ${effect[$e]} --out "$out/${name}_${e}_%d.png" --stats "$out/${name}_${e}.json" -q
    mv "$out/${name}_${e}_0.png" "$out/${name}_${e}.png"
    rm -f "$out/${name}_${e}"_[0-9]*.png
  done
done

# shellcheck disable=SC2086
/usr/bin/python3 - "$out" "$size" "$traversal" "$light" "$ao" "$step" $datasets <<'PY' | tee "$out/table.md"
import json, os, statistics, subprocess, sys
out, size, traversal, light, ao, step, names = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7:]
device = json.load(open(f"{out}/{names[0]}_plain.json"))["device"]
def median_ms(name, effect):
    frames = json.load(open(f"{out}/{name}_{effect}.json"))["frames"]
    return statistics.median(f["frame_ms"] for f in frames[1:] or frames)
date = subprocess.run(["date", "-u", "+%F %H:%M UTC"], capture_output=True, text=True).stdout.strip()
print(f"`bench/effects.sh`, {date}, {os.cpu_count()} cores, {device}, {size}, --traversal {traversal}, "
      "median frame over an orbit after a warm-up frame.\n")
print(f"| mesh | plain | gradient shading (`--shading phong`) | slowdown | shadows (`--shadows --light {light} --shadow-step {step}`) "
      f"| slowdown | ambient occlusion (`--ao {ao} --shadow-step {step}`) | slowdown |")
print("|---|---|---|---|---|---|---|---|")
for n in names:
    plain = median_ms(n, "plain")
    cells = [f"{median_ms(n, e):.0f} ms | {median_ms(n, e) / plain:.2f}x" for e in ("phong", "shadows", "ao")]
    print(f"| {n} | {plain:.0f} ms | " + " | ".join(cells) + " |")
print("\nThe thesis (an RTX 8000): gradient shading (section 3.4.1) 113.3 against 70.45 fps on Jets (1.61x), "
      "87.3 against 12.2 fps on Fusion (7.16x); shadows (section 3.5) 141.5 against 104.1 fps on Plasma64 (1.36x), "
      "42.4 against 30.9 fps on Agulhas (1.37x); ambient occlusion (section 3.5) 141.5 against 32.3 fps on Plasma64 "
      "(4.38x), 42.4 against 4.5 fps on Agulhas (9.42x).")
PY
