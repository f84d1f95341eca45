#!/usr/bin/env bash
# shellmarch's correctness checks and timings on this machine's Vulkan device, from an unpacked
# bundle (scripts/bundle.sh puts this script in its bin/). Needs bash and coreutils, no python.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: bin/gpu-check.sh [--quick] [--frames N] OUTDIR

Run from an unpacked shellmarch bundle (scripts/bundle.sh). Prints the Vulkan devices
(shellmarch info --devices, where this build has it), then on the device shellmarch takes:

  1. checks: each traversal (ray-query, pipeline, compute; one the device lacks is skipped)
     renders each bundled mesh (flange, bluntfin) at 512x512 with the Khronos validation layer
     on, and must match the CPU reference (render --reference) within 1/255 in every channel
     (--out-raw, premultiplied float32 RGBA) in all but 1 in 10,000 pixels (a ray that grazes
     an edge may leave by another face on the CPU), with no validation error;
  2. timings: each traversal at 512, 1024 and 2048 square, an orbit of N frames
     (--orbit N --stats), the median frame_ms of all frames but the first (a warm-up).

Writes OUTDIR/gpu-check.json, OUTDIR/gpu-check.md (a table: mesh, size, traversal, median ms,
max error vs reference, result) and each run's log under OUTDIR/runs/. Sized to take under
8 minutes on a GPU (not yet timed on one); lavapipe on 2 cores takes about 50 s with --quick.

  --quick     the flange at 512x512 only
  --frames N  orbit frames per timing, the first a warm-up (default 6, at least 2)

Exit status: 0 if every check and timing that the device can run passed, 1 if any failed,
2 for bad arguments or a bundle that is not whole.
EOF
}

say() { echo "gpu-check: $*" >&2; }
bad() { say "$*"; exit 2; }

quick=0
frames=6
out=""
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --quick) quick=1 ;;
    --frames) [ $# -ge 2 ] || bad "--frames needs a number"; frames=$2; shift ;;
    -*) bad "unknown option '$1' (see --help)" ;;
    *) [ -z "$out" ] || bad "one OUTDIR only, got '$out' and '$1'"; out=$1 ;;
  esac
  shift
done
[ -n "$out" ] || { usage >&2; bad "no OUTDIR given"; }
if ! [[ $frames =~ ^[0-9]{1,4}$ ]] || [ "$frames" -lt 2 ]; then bad "--frames: expected a whole number from 2, got '$frames'"; fi
root=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)
sm=$root/bin/shellmarch
tool=$root/bin/gpu_check_tool
if [ ! -x "$sm" ] || [ ! -x "$tool" ] || [ ! -d "$root/data" ]; then
  bad "no bin/shellmarch, bin/gpu_check_tool and data/ beside this script: run it from an unpacked bundle (scripts/bundle.sh)"
fi
mkdir -p "$out/runs" 2>/dev/null || bad "cannot make the output folder '$out'"
probe=$(mktemp "$out/.probe.XXXXXX" 2>/dev/null) || bad "the output folder '$out' is not writable"
rm -f "$probe"
limit=()
command -v timeout >/dev/null && limit=(timeout -k 10 600)

# The validation layer, where the bundle has it: on for the checks, off for the timings.
layers=$root/share/vulkan/explicit_layer.d
validation=off
if [ -f "$layers/VkLayer_khronos_validation.json" ]; then
  export VK_LAYER_PATH="$layers${VK_LAYER_PATH:+:$VK_LAYER_PATH}"
  validation=on
fi

# name|file|field|timestep
meshes=("flange|data/flange/flange.pvd|T|10")
sizes=(512)
if [ "$quick" = 0 ]; then
  meshes+=("bluntfin|data/bluntfin/bluntfin_tet.vtu|Density|")
  sizes+=(1024 2048)
fi
check=512
traversals=(ray-query pipeline compute)

rows=$out/runs/rows.tsv
{
  printf '#version\t%s\n' "$(cat "$root/VERSION" 2>/dev/null || echo unknown)"
  printf '#date\t%s\n' "$(date -u '+%Y-%m-%d %H:%M UTC')"
  printf '#mode\t%s, %s orbit frames a timing\n' "$([ "$quick" = 1 ] && echo "quick (flange, 512x512)" || echo full)" "$frames"
  printf '#validation\t%s\n' "$validation"
} >"$rows"
row() { printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$@" >>"$rows"; }

say "devices:"
if "$sm" info --devices >"$out/runs/devices.txt" 2>"$out/runs/devices.err"; then
  sed 's/^/  /' "$out/runs/devices.txt" >&2
  printf '#devices\t%s\n' "$(paste -s -d ';' "$out/runs/devices.txt")" >>"$rows"
else
  say "  shellmarch info --devices is unavailable in this build"
fi

device=""
for m in "${meshes[@]}"; do
  IFS='|' read -r mesh file field timestep <<<"$m"
  input=("$root/$file" --field "$field" ${timestep:+--timestep "$timestep"} -q)
  base=$out/runs/$mesh
  say "$mesh: CPU reference at ${check}x$check"
  if ! "${limit[@]}" "$sm" render "${input[@]}" --size "${check}x$check" --reference --out-raw "$base.reference.raw" \
      >"$base.reference.log" 2>&1; then
    say "$mesh: the CPU reference failed: $(tail -n 1 "$base.reference.log")"
    row "$mesh" "${check}x$check" reference "" "" fail "the CPU reference failed"
    continue
  fi
  for t in "${traversals[@]}"; do
    run=$base.$t
    err=""
    checked=fail
    note=""
    rc=0
    SHELLMARCH_VALIDATION=$([ "$validation" = on ] && echo 1 || echo 0) "${limit[@]}" "$sm" render "${input[@]}" \
      --size "${check}x$check" --traversal "$t" --out-raw "$run.raw" >"$run.check.log" 2>&1 || rc=$?
    if [ $rc -eq 2 ] && grep -q -e "--traversal $t: .* has no" "$run.check.log"; then
      say "$mesh $t: not on this device"
      row "$mesh" "${check}x$check" "$t" "" "" skipped "not on this device"
      continue
    elif [ $rc -ne 0 ]; then
      note="render failed (rc $rc): $(tail -n 1 "$run.check.log" | tr '\t' ' ')"
    elif compared=$("$tool" compare "$base.reference.raw" "$run.raw" 2>"$run.compare.log"); then
      read -r err over pixels <<<"$compared"
      checked=pass
      [ "$over" = 0 ] || note="$over of $pixels pixels over 1/255"
      rm -f "$run.raw"
    elif [ -n "$compared" ]; then
      read -r err over pixels <<<"$compared"
      note="$over of $pixels pixels over 1/255"
    else
      note="compare failed: $(tail -n 1 "$run.compare.log")"
    fi
    say "$mesh ${check}x$check $t vs reference: ${err:-no image}, $checked${note:+ ($note)}"
    for s in "${sizes[@]}"; do
      size=${s}x$s
      result=pass
      ms=""
      tnote=""
      rc=0
      "${limit[@]}" "$sm" render "${input[@]}" --size "$size" --traversal "$t" --orbit "$frames" --stats "$run.$s.json" \
        >"$run.$s.log" 2>&1 || rc=$?
      if [ $rc -ne 0 ]; then
        result=fail
        tnote="timing run failed (rc $rc): $(tail -n 1 "$run.$s.log" | tr '\t' ' ')"
      elif ! ms=$("$tool" median "$run.$s.json" 2>&1); then
        result=fail
        tnote="no timing: $ms"
        ms=""
      else
        [ -n "$device" ] || device=$("$tool" device "$run.$s.json" 2>/dev/null) || device=""
      fi
      if [ "$s" = "$check" ]; then
        [ "$checked" = pass ] || result=fail
        row "$mesh" "$size" "$t" "$ms" "$err" "$result" "$note${note:+${tnote:+; }}$tnote"
      else
        row "$mesh" "$size" "$t" "$ms" "" "$result" "$tnote"
      fi
      say "$mesh $size $t: ${ms:-?} ms median of $((frames - 1)) frames, $result"
    done
  done
done
printf '#device\t%s\n' "${device:-unknown (no run finished)}" >>"$rows"
[ -n "$device" ] || row all "" "" "" "" fail "no traversal rendered on this device"

status=0
"$tool" report "$rows" "$out/gpu-check.json" "$out/gpu-check.md" || status=$?
[ $status -le 1 ] || bad "gpu_check_tool report failed"
cat "$out/gpu-check.md"
say "wrote $out/gpu-check.json and $out/gpu-check.md: $([ $status -eq 0 ] && echo "every check passed" || echo "FAILURES")"
exit "$status"
