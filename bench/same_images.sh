#!/usr/bin/env bash
# Whether two shellmarch binaries make the same images, byte for byte, for a change that must not
# alter behaviour (a restructuring): the bench orbit (bench/run.sh without peers or oracle, every
# traversal lavapipe has, and the point-query baseline), then single raw frames over the options
# whose parsing and set-up a change may touch: fragment modes, compositors, lighting, shadows and
# occlusion, a session file, 3 ranks.
#
#   bash bench/same_images.sh OLD_BINARY NEW_BINARY [OUTDIR]     (default OUTDIR: bench/out/same)
#
# Prints one line per image pair that differs, and a count; exits 1 if any differ or fail.
set -euo pipefail

[ $# -ge 2 ] || { echo "usage: bash bench/same_images.sh OLD_BINARY NEW_BINARY [OUTDIR]" >&2; exit 2; }
old=$(realpath "$1"); new=$(realpath "$2")
bench=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$bench")
out=$(realpath -m "${3:-$repo/bench/out/same}")
rm -rf "$out"; mkdir -p "$out/old" "$out/new"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
shared=$repo/../shared/data

# The bench orbit, once per binary.
for side in old new; do
  bin=${side}
  SHELLMARCH=$([ $side = old ] && echo "$old" || echo "$new") DATASETS="bluntfin flange motorbike" SIZES=256 FRAMES=4 \
    TRAVERSALS="ray-query compute point-query auto" PEERS="" ORACLE=/bin/false RESULTS="$out/$bin/results" \
    bash "$bench/run.sh" >"$out/$bin/run.log" 2>&1 || { echo "bench/run.sh with the $side binary failed: $out/$bin/run.log" >&2; exit 1; }
  mv "$repo/bench/out/run" "$out/$bin/orbit"
done

# Single frames: name, then render's arguments after the file.
flange=$repo/data/flange/flange.pvd
cat >"$out/session.json" <<'EOF'
{
  "shellmarch_session": 1,
  "camera": {"eye": [0.073, 0.040, 0.111], "look_at": [0.0, -0.0025, -0.0107], "up": [0.0, 1.0, 0.0], "fovy_deg": 30.0},
  "field": "T", "timestep": 10, "size": [80, 96], "dt": 0.0004, "unit_distance": 0.0043,
  "fragments": "fixed:4:drop", "compositor": "deep", "background": [0.1, 0.2, 0.3], "opacity_scale": 0.7,
  "shading": {"model": "phong", "ambient": 0.25, "diffuse": 0.6, "specular": 0.3, "shininess": 20.0, "light": [0.0, 0.0, 0.4],
              "point_light": true, "shadows": true, "ao_rays": 2, "ao_radius": 0.01, "shadow_step": 2.0},
  "transfer_functions": {
    "T": {"Name": "Cool to Warm", "ColorSpace": "Diverging", "NanColor": [1.0, 1.0, 0.0],
          "RGBPoints": [300.0, 0.23, 0.299, 0.754, 400.0, 0.865, 0.865, 0.865, 500.0, 0.706, 0.016, 0.150],
          "Points": [300.0, 0.0, 0.5, 0.0, 500.0, 1.0, 0.5, 0.0]}
  }
}
EOF
cases=(
  "plain|$flange --timestep 10"
  "two-pass|$flange --timestep 10 --fragments two-pass"
  "fixed-drop|$flange --timestep 10 --fragments fixed:3:drop --background 0.2,0.3,0.4"
  "single|$flange --timestep 10 --compositor single"
  "camera-tf-range|$flange --timestep 4 --camera 0.1,0.05,0.1:0,0,0:0,1,0:40 --tf-range 320,480 --dt 0.0003 --unit-distance 0.002"
  "phong-dir|$flange --timestep 10 --shading phong --phong 0.2,0.6,0.4,30 --light 1,0.5,0.2"
  "phong-point-shadows|$flange --timestep 10 --shading phong --light point:0.05,0.1,0.1 --shadows --shadow-step 2"
  "ao|$flange --timestep 10 --ao 4 --ao-radius 0.01"
  "session|--session $out/session.json $flange"
  "bluntfin-compute|$shared/bluntfin_tet.vtu --traversal compute"
  "bluntfin-point-query|$shared/bluntfin_tet.vtu --sampler point-query"
  "reference|$flange --timestep 10 --reference"
  "mpi3|$flange --timestep 10 --fragments two-pass"
  "mpi3-single|$flange --timestep 10 --compositor single"
)
for c in "${cases[@]}"; do
  name=${c%%|*}; read -r -a args <<<"${c#*|}"
  [[ $name == mpi3* ]] && launch=(mpirun --oversubscribe --mca mpi_yield_when_idle 1 -np 3) || launch=()
  size=(--size 96x80); [ "$name" = session ] && size=()
  for side in old new; do
    bin=$([ $side = old ] && echo "$old" || echo "$new")
    "${launch[@]}" "$bin" render "${args[@]}" "${size[@]}" --out-raw "$out/$side/$name.raw" -q >"$out/$side/$name.log" 2>&1 ||
      echo "failed (rc $?)" >>"$out/$side/$name.log"
  done
done

differ=0; same=0
while IFS= read -r f; do
  rel=${f#"$out/old/"}
  if [ ! -f "$out/new/$rel" ]; then echo "missing with the new binary: $rel"; differ=$((differ + 1))
  elif ! cmp -s "$f" "$out/new/$rel"; then echo "differs: $rel"; differ=$((differ + 1))
  else same=$((same + 1)); fi
done < <(find "$out/old" -name '*.png' -o -name '*.raw' | sort)
failed=$(grep -l '^failed' "$out"/old/*.log "$out"/new/*.log 2>/dev/null || true)
[ -z "$failed" ] || { echo "runs that failed:"; echo "$failed"; differ=$((differ + 1)); }
echo "$same images identical, $differ differ or failed ($out)"
[ $differ -eq 0 ]
