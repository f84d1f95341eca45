#!/usr/bin/env bash
# The performance comparison of issue 10 in one command: shellmarch against ParaView 5.11's Projected
# Tetra, Resample To Image and Bunyk ray cast on the same meshes, camera, transfer function, opacity
# unit distance, image size and orbit, each image's error against the VTK oracle, into a new folder
# bench/results/DATE_COMMIT/ (table.md, results.json, frame_time_DATASET.png).
#
#   bash bench/run.sh                    (from any folder; the full run takes hours on 2 cores)
#   DATASETS="bluntfin flange" SIZES="256" FRAMES=4 bash bench/run.sh
#
# Environment (all optional):
#   DATASETS      names from: bluntfin flange motorbike wavelet (default: all four), or FILE:FIELD entries
#   SIZES         square sizes (N) or WxH (default: 256 512 1024)
#   FRAMES        orbit frames per (dataset, size), the first a warm-up (default: 5)
#   TRAVERSALS    how shellmarch runs, each a column, from ray-query pipeline compute (the marcher
#                 with that --traversal), auto (no --traversal: the default's choice) and point-query
#                 (--sampler point-query, the baseline)
#                 (default: ray-query compute)
#   PEERS         from: projected resample bunyk (default: all three; "" for none)
#   PEER_LIMIT_S  seconds each ParaView process (one per dataset, size, peer) may take (default: 300)
#   ORACLE        the oracle program (default: build/bench_oracle_image; error columns say
#                 'oracle not built' without it); ORACLE_LIMIT_S its limit per image (default: 1800)
#   OPACITY       the opacity ramp's top value, per unit distance (default: 0.6)
#   SHELLMARCH    the shellmarch binary (default: build/shellmarch)
#   RESULTS       output folder (default: bench/results/DATE_COMMIT, the UTC date and HEAD's short
#                 hash, with _2, _3, ... if a run took it already); intermediate files go to bench/out/run/
#                 (remade each run), the oracle's images to bench/out/oracle/ (kept: keyed on their inputs)
#
# Datasets: bluntfin (../shared/data/bluntfin_tet.vtu, Density), flange (data/flange/flange.pvd, T,
# timestep 10; ParaView and the oracle read its flange_010.vtu), motorbike
# (../shared/data/motorBike_100.vtu, p), wavelet (the 61^3 wavelet tetrahedralised, 1.08M tets,
# RTData; made once into bench/.data/wavelet_tet.vtu by bench/paraview_wavelet.py).
# View, transfer function, unit distance and dt: see bench/report.py.
set -euo pipefail

bench=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(dirname "$bench")
# Shell quoting for the recorded commands, readable: 'a b' rather than a\ b.
quote() { if [[ $1 =~ ^[A-Za-z0-9_./:,=%+-]+$ ]]; then printf '%s' "$1"; else printf "'%s'" "${1//\'/\'\\\'\'}"; fi; }
invocation=""
for v in DATASETS SIZES FRAMES TRAVERSALS PEERS PEER_LIMIT_S ORACLE ORACLE_LIMIT_S OPACITY SHELLMARCH RESULTS; do
  if [ -n "${!v+x}" ]; then invocation+="$v=$(quote "${!v}") "; fi
done
invocation+="bash bench/run.sh"
# Paths given in the environment are taken from the folder run.sh is started in.
from_cwd() {
  local p=$1
  [[ $p == /* ]] || p=$(realpath -m "$PWD/$p")
  case $p in "$repo"/*) echo "${p#"$repo"/}" ;; *) echo "$p" ;; esac
}
for v in ORACLE SHELLMARCH RESULTS; do
  if [ -n "${!v:-}" ]; then printf -v "$v" '%s' "$(from_cwd "${!v}")"; fi
done
entries=""
for d in ${DATASETS-}; do
  if [[ $d == *:* ]]; then d="$(from_cwd "${d%:*}"):${d##*:}"; fi
  entries+="$d "
done
[ -n "${DATASETS+x}" ] && DATASETS=$entries
cd "$repo"  # every path below is relative to the repository, as the recorded commands are
# shellcheck source=bench/results_folder.sh
source bench/results_folder.sh

datasets=${DATASETS-bluntfin flange motorbike wavelet}
sizes=${SIZES-256 512 1024}
frames=${FRAMES:-5}
traversals=${TRAVERSALS-ray-query compute}
peers=${PEERS-projected resample bunyk}
limit=${PEER_LIMIT_S:-300}
oracle=${ORACLE:-build/bench_oracle_image}
oracle_limit=${ORACLE_LIMIT_S:-1800}
opacity=${OPACITY:-0.6}
shellmarch=${SHELLMARCH:-build/shellmarch}
# shellcheck disable=SC2119  # no KIND: run.sh's folders are DATE_COMMIT alone
results=${RESULTS:-$(new_results_folder)}
run=bench/out/run
py=/usr/bin/python3  # Debian's python: numpy, PIL and matplotlib come with the paraview package
pypath=bench/.paraview/root/usr/lib/python3/dist-packages

say() { echo "run.sh: $*" >&2; }
die() { say "$*"; exit 1; }
[[ $frames =~ ^[1-9][0-9]*$ ]] || die "FRAMES: expected a positive number, got '$frames'"
[[ $limit =~ ^[1-9][0-9]*$ ]] || die "PEER_LIMIT_S: expected a positive number of seconds, got '$limit'"
[ -x "$shellmarch" ] || die "no shellmarch binary at $shellmarch (build it first, or set SHELLMARCH)"
[ -n "${ORACLE:-}" ] && [ ! -x "$oracle" ] && die "ORACLE=$oracle is not an executable"

# name -> "shellmarch file|field|timestep or empty|file for ParaView and the oracle"
declare -A spec=(
  [bluntfin]="../shared/data/bluntfin_tet.vtu|Density||../shared/data/bluntfin_tet.vtu"
  [flange]="data/flange/flange.pvd|T|10|data/flange/flange_010.vtu"
  [motorbike]="../shared/data/motorBike_100.vtu|p||../shared/data/motorBike_100.vtu"
  [wavelet]="bench/.data/wavelet_tet.vtu|RTData||bench/.data/wavelet_tet.vtu"
)
declare -A mapper=([projected]="Projected tetra" [resample]="Resample To Image" [bunyk]="Bunyk ray cast")
names=()
for d in $datasets; do
  if [[ $d == *:* ]]; then  # FILE:FIELD
    name=$(basename "${d%:*}"); name=${name%.*}
    spec[$name]="${d%:*}|${d##*:}||${d%:*}"
    d=$name
  fi
  [ -n "${spec[$d]:-}" ] || die "DATASETS: unknown '$d' (known: ${!spec[*]}, or FILE:FIELD)"
  IFS='|' read -r file _ _ pvfile <<<"${spec[$d]}"
  if [ "$d" != wavelet ]; then
    for f in "$file" "$pvfile"; do [ -f "$f" ] || die "$d: no file $f"; done
  fi
  names+=("$d")
done
for p in $peers; do [ -n "${mapper[$p]:-}" ] || die "PEERS: unknown '$p' (known: ${!mapper[*]})"; done
size_list=()
for s in $sizes; do
  [[ $s =~ ^[0-9]+$ ]] && s=${s}x$s
  [[ $s =~ ^[1-9][0-9]*x[1-9][0-9]*$ ]] || die "SIZES: expected N or WxH, got '$s'"
  size_list+=("$s")
done
if [ ${#names[@]} -eq 0 ] || [ ${#size_list[@]} -eq 0 ]; then die "nothing to run: DATASETS or SIZES is empty"; fi

# Without peers ParaView is not needed: the view comes from shellmarch info's bounds and ranges.
if [ -n "$peers" ] && { [ ! -f "$pypath/paraview/simple.py" ] || ! command -v pvbatch >/dev/null || ! command -v xvfb-run >/dev/null; }; then
  bash bench/setup_paraview.sh >&2
fi
# xvfb-run -a takes the first free X display from -n on; a random start keeps clear of the Xvfb
# servers that the tests start (:99 first). An X server that fails to come up (a loaded machine
# can see that several times in a row) is retried on another display, each try waiting longer,
# with Xvfb's own messages kept in LOG.xvfb.
xvfb() {
  local try log=$1
  shift
  for try in 1 2 3 4 5; do
    PYTHONPATH="$pypath" xvfb-run -a -n $((100 + RANDOM % 800)) -e "$log.xvfb" "$@" >"$log" 2>&1 && return 0
    local rc=$?
    grep -q -e 'bad X server connection' -e '^xvfb-run: error' "$log" || return $rc
    say "X server failed to start (try $try of 5; Xvfb said: $(tail -n 1 "$log.xvfb" 2>/dev/null)); again in $((5 * try)) s"
    sleep $((5 * try))
  done
  return "$rc"
}
# Commands are written to $run/commands.txt as they run, shell-quoted: to rerun one by hand.
record() {
  local a line=""
  for a in "$@"; do line+="$(quote "$a") "; done
  echo "${line% }" >>"$run/commands.txt"
}

rm -rf "$run"
mkdir -p "$run" "$results"
: >"$run/cases.tsv"
: >"$run/commands.txt"
echo "$invocation" >"$run/invocation.txt"
date -u '+%Y-%m-%d %H:%M UTC' >"$run/date.txt"
echo "$limit" >"$run/limit_s.txt"
echo "$frames" >"$run/frames.txt"
{
  cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -n 1)
  mesa=$(vulkaninfo --summary 2>/dev/null | sed -n 's/^[[:space:]]*driverInfo *= *//p' | head -n 1 || true)
  rev=$(git rev-parse --short HEAD 2>/dev/null || echo '?')
  [ -n "$(git status --porcelain -- app renderer shaders 2>/dev/null)" ] && rev="$rev + uncommitted changes"
  printf '%s cores (nproc)%s; Vulkan driver: %s; ParaView %s; shellmarch %s' "$(nproc)" "${cpu:+, $cpu}" \
    "${mesa:-?}" "$(command pvbatch --version 2>/dev/null | sed -n 's/^paraview version //p' | head -n 1)" "$rev"
} >"$run/machine.txt"
if [ -x "$oracle" ]; then say "oracle: $oracle"; else say "oracle: none at $oracle: error columns will say 'oracle not built'"; fi

for d in "${names[@]}"; do
  IFS='|' read -r file field timestep pvfile <<<"${spec[$d]}"
  if [ "$d" = wavelet ] && [ ! -f "$file" ]; then
    say "wavelet: making $file (once)"
    mkdir -p "$(dirname "$file")"
    record env PYTHONPATH="$pypath" xvfb-run -a pvbatch bench/paraview_wavelet.py "$file"
    xvfb "$run/wavelet.log" pvbatch bench/paraview_wavelet.py "$file" ||
      { tail -n 20 "$run/wavelet.log" >&2; die "wavelet: bench/paraview_wavelet.py failed"; }
  fi
  dd=$run/$d
  mkdir -p "$dd"
  "$shellmarch" info "$file" --json -q >"$dd/info.json" || die "$d: shellmarch info $file failed"
  if [ -n "$peers" ]; then
    record env PYTHONPATH="$pypath" xvfb-run -a pvbatch bench/paraview_bounds.py "$pvfile"
    xvfb "$dd/bounds.log" pvbatch bench/paraview_bounds.py "$pvfile" || true
    grep '^{' "$dd/bounds.log" | tail -n 1 >"$dd/bounds.json" || true
    [ -s "$dd/bounds.json" ] || { tail -n 20 "$dd/bounds.log" >&2; die "$d: bench/paraview_bounds.py $pvfile failed"; }
  fi
  read -r camera unit_distance dt < <("$py" bench/report.py view "$dd" "$field" "$opacity") ||
    die "$d: no view (bench/report.py view)"
  say "$d: $file, field $field${timestep:+, timestep $timestep}; camera $camera; unit distance $unit_distance; dt $dt"

  for size in "${size_list[@]}"; do
    cd_=$dd/$size
    mkdir -p "$cd_"
    printf '%s\t%s\t%s\n' "$d" "$size" "$cd_" >>"$run/cases.tsv"
    w=${size%x*}
    h=${size#*x}

    for t in $traversals; do
      case $t in
        ray-query) k=sm; how=(--traversal ray-query) ;;
        pipeline) k=smp; how=(--traversal pipeline) ;;
        compute) k=smc; how=(--traversal compute) ;;
        point-query) k=smq; how=(--sampler point-query) ;;
        auto) k=sma; how=() ;;
        *) die "TRAVERSALS: auto, ray-query, pipeline, compute or point-query, not '$t'" ;;
      esac
      say "$d $size: shellmarch ${how[*]}, $frames orbit frames"
      sm_cmd=("$shellmarch" render "$file" --field "$field" ${timestep:+--timestep "$timestep"} --size "$size"
              --camera "$camera" --tf "$dd/tf.json" --dt "$dt" --unit-distance "$unit_distance" --orbit "$frames"
              "${how[@]}" --stats "$cd_/${k}_stats.json" --out "$cd_/${k}_%d.png" -q)
      record "${sm_cmd[@]}"
      if "${sm_cmd[@]}" >"$cd_/$k.log" 2>&1; then echo ok >"$cd_/$k.status"; else
        echo "failed (rc $?)" >"$cd_/$k.status"; say "$d $size: shellmarch ${how[*]} failed:"; tail -n 20 "$cd_/$k.log" >&2
      fi
    done

    if [ -x "$oracle" ]; then
      # The oracle's image is the same for the same inputs: kept across runs, keyed on them.
      or_cmd=("$oracle" "$pvfile" "$field" "$size" "$camera" "$dd/tf.json" "$dt" "$unit_distance" "$cd_/oracle.raw")
      key=$(printf '%s\n' "${or_cmd[@]:1:7}" | cat - "$dd/tf.json" "$oracle" | sha1sum | cut -c1-16)
      cache=bench/out/oracle/$d-$size-$key
      record "${or_cmd[@]}"
      if [ -f "$cache.raw" ]; then
        say "$d $size: oracle image from $cache.raw"
        cp "$cache.raw" "$cd_/oracle.raw"; cp "$cache.json" "$cd_/oracle.json"; echo ok >"$cd_/oracle.status"
      else
        say "$d $size: VTK oracle (limit ${oracle_limit} s)"
        rc=0
        timeout -k 10 "$oracle_limit" "${or_cmd[@]}" >"$cd_/oracle.log" 2>&1 || rc=$?
        if [ $rc -eq 0 ]; then
          echo ok >"$cd_/oracle.status"
          grep '^{' "$cd_/oracle.log" | tail -n 1 >"$cd_/oracle.json"
          mkdir -p bench/out/oracle
          cp "$cd_/oracle.raw" "$cache.raw"; cp "$cd_/oracle.json" "$cache.json"
        elif [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
          echo "oracle over limit (${oracle_limit} s)" >"$cd_/oracle.status"; say "$d $size: oracle over its limit"
        else
          echo "oracle failed (rc $rc)" >"$cd_/oracle.status"; say "$d $size: oracle failed:"; tail -n 5 "$cd_/oracle.log" >&2
        fi
      fi
    fi

    for p in $peers; do
      say "$d $size: ParaView ${mapper[$p]}, $frames orbit frames (limit $limit s)"
      pv_cmd=(bench/paraview_volume.py "$pvfile" "$field" "$w" "$h" "$camera" "$dd/tf.json" "$unit_distance" "$frames"
              --mapper "${mapper[$p]}" --screenshot "$cd_/pv_$p.png" --json "$cd_/pv_$p.json")
      record env PYTHONPATH="$pypath" xvfb-run -a timeout -k 10 "$limit" pvbatch "${pv_cmd[@]}"
      rc=0
      xvfb "$cd_/pv_$p.log" timeout -k 10 "$limit" pvbatch "${pv_cmd[@]}" || rc=$?
      if [ $rc -eq 0 ] && [ -s "$cd_/pv_$p.json" ]; then
        echo ok >"$cd_/pv_$p.status"
      elif [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
        echo "over limit (${limit} s)" >"$cd_/pv_$p.status"; say "$d $size: ${mapper[$p]} ran past ${limit} s"
      else
        echo "failed (rc $rc)" >"$cd_/pv_$p.status"; say "$d $size: ${mapper[$p]} failed:"; tail -n 20 "$cd_/pv_$p.log" >&2
      fi
    done
  done
done

"$py" bench/report.py table "$run" "$results" || die "bench/report.py table failed"
say "table and plots in $results/; all outputs in $run/"
