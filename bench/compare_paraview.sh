#!/usr/bin/env bash
# Times shellmarch against ParaView 5.11's Projected Tetra volume rendering on the same mesh, view,
# transfer function, opacity unit distance and image size, in one run, and prints a markdown table.
#
#   bench/compare_paraview.sh FILE FIELD [SIZE]        (SIZE: WxH, default 512x512)
#
# Environment (all optional):
#   SHELLMARCH  the shellmarch binary (default: build/shellmarch)
#   OUT         output folder (default: bench/out/NAME_SIZE, or NAME_SIZE_opacityX with OPACITY); gets tf.json, the images, stats, table.md
#   CAMERA      ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy (default: shellmarch's default view of the bounds:
#               fovy 30, bounding sphere filling the view, eye along (0.6, 0.35, 1), up +y)
#   OPACITY     the opacity ramp's top value, per unit distance (default 0.6)
#   RUNS        shellmarch runs (default 3); the table has their median
#   PV_RUNS     pvbatch runs (default 1); PV_FRAMES timed frames each after one warm-up (default 3);
#               the table has the median over all timed frames and the median first frame
#
# Both sides use: a cool-to-warm colour map (RGB interpolation) over the field's range from
# `shellmarch info --json`, an opacity ramp 0 -> OPACITY (0.6) over the same range, the opacity unit distance
# bounds diagonal / cbrt(cells) (ParaView's and shellmarch's default), a black background.
# shellmarch samples at dt = bounds diagonal / 500; Projected Tetra integrates each tetrahedron
# exactly along the ray and has no dt.
#
# Timings: shellmarch integrate_ms is the frame's marching time on the Vulkan device (GPU timestamps);
# total_ms is the whole process: loading, shells/BVH, device set-up, marching, compositing.
# ParaView frame_ms is Render(view) plus glFinish for a frame after the first (the camera is marked
# modified so the cells are sorted again); first_ms is the first Render (data delivery,
# tetrahedralization, mapper set-up); load_ms the reader alone.
set -euo pipefail

if [ $# -lt 2 ] || [ $# -gt 3 ]; then
  sed -n '2,10p' "$0" >&2
  exit 2
fi
file=$(readlink -f "$1")
field=$2
size=${3:-512x512}
width=${size%x*}
height=${size#*x}

bench=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$bench")
shellmarch=${SHELLMARCH:-$repo/build/shellmarch}
runs=${RUNS:-3}
pv_runs=${PV_RUNS:-1}
pv_frames=${PV_FRAMES:-3}
name=$(basename "$file")
name=${name%.*}
out=${OUT:-$bench/out/${name}_${size}${OPACITY:+_opacity$OPACITY}}
mkdir -p "$out"
out=$(readlink -f "$out")
py=/usr/bin/python3  # Debian's python: numpy and PIL come with the paraview package

pypath=$bench/.paraview/root/usr/lib/python3/dist-packages
if [ ! -f "$pypath/paraview/simple.py" ] || ! command -v pvbatch >/dev/null; then
  bash "$bench/setup_paraview.sh" >&2
fi
pvbatch() { PYTHONPATH="$pypath" xvfb-run -a pvbatch "$@"; }
last_json() { grep '^{' | tail -n 1; }

[ -x "$shellmarch" ] || { echo "compare_paraview: no shellmarch binary at $shellmarch (build it first)" >&2; exit 1; }

echo "compare_paraview: $name, field $field, $size, output in $out" >&2
"$shellmarch" info "$file" --json >"$out/info.json"
pvbatch "$bench/paraview_bounds.py" "$file" 2>"$out/bounds.err" | last_json >"$out/bounds.json"

# Camera, unit distance, dt and the transfer function, from the bounds and the field's range.
read -r camera unit_distance dt cells < <("$py" - "$out" "$field" "${CAMERA:-}" "${OPACITY:-0.6}" <<'PY'
import json, math, sys
out, field, camera, opacity = sys.argv[1:5]
info = json.load(open(out + "/info.json"))
b = json.load(open(out + "/bounds.json"))["bounds"]
f = [x for x in info["fields"] if x["name"] == field]
if not f:
    sys.exit("compare_paraview: no field %r; fields: %s" % (field, [x["name"] for x in info["fields"]]))
lo, hi = f[0]["range"]
if not hi > lo:
    hi = lo + 1.0
cells = info["cell_count"]
mn, mx = b[0::2], b[1::2]
diag = math.sqrt(sum((q - p) ** 2 for p, q in zip(mn, mx)))
if not camera:
    centre = [0.5 * (p + q) for p, q in zip(mn, mx)]
    fovy = 30.0
    dist = 0.5 * diag / math.sin(math.radians(fovy) / 2)
    d = [0.6, 0.35, 1.0]
    n = math.sqrt(sum(v * v for v in d))
    eye = [c + dist * v / n for c, v in zip(centre, d)]
    g = lambda v: ",".join("%.9g" % x for x in v)
    camera = "%s:%s:0,1,0:%g" % (g(eye), g(centre), fovy)
mid = 0.5 * (lo + hi)
tf = [{"Name": "bench cool to warm", "ColorSpace": "RGB",
       "RGBPoints": [lo, 0.231373, 0.298039, 0.752941, mid, 0.865003, 0.865003, 0.865003,
                     hi, 0.705882, 0.0156863, 0.14902],
       "Points": [lo, 0.0, 0.5, 0.0, hi, float(opacity), 0.5, 0.0]}]
json.dump(tf, open(out + "/tf.json", "w"), indent=1)
print(camera, "%.9g" % (diag / cells ** (1 / 3)), "%.9g" % (diag / 500), cells)
PY
)
echo "compare_paraview: camera $camera, unit distance $unit_distance, dt $dt" >&2

# shellmarch: RUNS separate processes, one frame each.
sm_cmd=("$shellmarch" render "$file" --field "$field" --size "$size" --camera "$camera" --tf "$out/tf.json"
        --dt "$dt" --unit-distance "$unit_distance" -q)
for i in $(seq 1 "$runs"); do
  "${sm_cmd[@]}" --stats "$out/shellmarch_stats_$i.json" --out "$out/shellmarch.png"
done
printf '%q ' "${sm_cmd[@]}" --stats "$out/shellmarch_stats_N.json" --out "$out/shellmarch.png" >"$out/commands.txt"
echo >>"$out/commands.txt"

# ParaView: PV_RUNS pvbatch processes, one warm-up frame and PV_FRAMES timed frames each.
pv_cmd=("$bench/paraview_volume.py" "$file" "$field" "$width" "$height" "$camera" "$out/tf.json"
        "$unit_distance" "$pv_frames" --screenshot "$out/paraview.png")
for i in $(seq 1 "$pv_runs"); do
  pvbatch "${pv_cmd[@]}" --json "$out/paraview_$i.json" >"$out/paraview_$i.log" 2>&1 || {
    cat "$out/paraview_$i.log" >&2
    exit 1
  }
done
printf 'PYTHONPATH=%q xvfb-run -a pvbatch ' "$pypath" >>"$out/commands.txt"
printf '%q ' "${pv_cmd[@]}" --json "$out/paraview_N.json" >>"$out/commands.txt"
echo >>"$out/commands.txt"

"$py" - "$out" "$name" "$size" "$runs" "$pv_runs" <<'PY'
import glob, json, statistics, sys
out, name, size, runs, pv_runs = sys.argv[1:6]
med = statistics.median
sm = [json.load(open(p)) for p in sorted(glob.glob(out + "/shellmarch_stats_*.json"))][: int(runs)]
pv = [json.load(open("%s/paraview_%d.json" % (out, i + 1))) for i in range(int(pv_runs))]
info = json.load(open(out + "/info.json"))
integrate = [s["frames"][0]["integrate_ms"] for s in sm]
total = [s["frames"][0]["total_ms"] for s in sm]
frames = [t for p in pv for t in p["frames_ms"]]
first = [p["first_ms"] for p in pv]
load = [p["load_ms"] for p in pv]
diff = None
try:
    import numpy as np
    from PIL import Image
    a = np.asarray(Image.open(out + "/shellmarch.png").convert("RGB")).astype(np.float64)
    b = np.asarray(Image.open(out + "/paraview.png").convert("RGB")).astype(np.float64)
    if a.shape == b.shape:
        diff = float(np.abs(a - b).mean())
        Image.fromarray(np.concatenate([b, a], axis=1).astype(np.uint8)).save(out + "/paraview_vs_shellmarch.png")
except ImportError:
    pass
result = {
    "mesh": name, "cells": info["cell_count"], "size": size, "device": sm[0]["device"],
    "paraview_gl_renderer": pv[0].get("gl_renderer"), "paraview_gl_version": pv[0].get("gl_version"), "paraview_mapper": pv[0]["mapper"],
    "dt": sm[0]["dt"], "unit_distance": sm[0]["unit_distance"], "camera": pv[0]["camera"],
    "shellmarch_integrate_ms": integrate, "shellmarch_total_ms": total,
    "shellmarch_fragments": sm[0]["frames"][0]["fragments"],
    "paraview_frames_ms": frames, "paraview_first_ms": first, "paraview_load_ms": load,
    "shellmarch_integrate_ms_median": med(integrate), "shellmarch_total_ms_median": med(total),
    "paraview_frame_ms_median": med(frames), "paraview_first_ms_median": med(first),
    "ratio_paraview_over_shellmarch": med(frames) / med(integrate),
    "image_mean_abs_diff_0_255": diff,
}
json.dump(result, open(out + "/results.json", "w"), indent=1)
lines = [
    "| mesh | cells | size | shellmarch integrate_ms | shellmarch total_ms | ParaView frame_ms | ParaView first_ms | ratio ParaView/shellmarch | image mean abs diff (0-255) |",
    "|---|---:|---|---:|---:|---:|---:|---:|---:|",
    "| %s | %d | %s | %.1f | %.1f | %.1f | %.1f | %.3f | %s |" % (
        name, info["cell_count"], size, med(integrate), med(total), med(frames), med(first),
        med(frames) / med(integrate), "%.2f" % diff if diff is not None else "n/a"),
]
lines.append("")
lines.append("shellmarch: median of %d runs (integrate %s ms; total %s ms) on %s. ParaView Projected tetra on %s: "
             "median of %d timed frames after a warm-up in %d pvbatch run(s) (%s ms; first frame %s ms; load %s ms). "
             "ratio = ParaView frame_ms / shellmarch integrate_ms (above 1: shellmarch is faster)." % (
                 len(integrate), ", ".join("%.1f" % v for v in integrate), ", ".join("%.1f" % v for v in total),
                 sm[0]["device"], pv[0].get("gl_renderer", "?"), len(frames), len(pv), ", ".join("%.1f" % v for v in frames),
                 ", ".join("%.1f" % v for v in first), ", ".join("%.1f" % v for v in load)))
text = "\n".join(lines) + "\n"
open(out + "/table.md", "w").write(text)
print(text, end="")
print("images: %s/shellmarch.png %s/paraview.png%s" % (
    out, out, " %s/paraview_vs_shellmarch.png (ParaView left)" % out if diff is not None else ""))
PY
