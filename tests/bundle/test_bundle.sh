#!/usr/bin/env bash
# ctest bundle_portable (label bundle): scripts/bundle.sh packs BUILD_DIR's shellmarch, and the
# unpacked bundle, run in a bare environment (no LD_LIBRARY_PATH, only lavapipe's ICD named),
#   - resolves every library shellmarch needs inside itself,
#   - renders the flange bit-identical to BUILD_DIR/shellmarch,
#   - passes bin/gpu-check.sh --quick, which writes gpu-check.json and gpu-check.md;
# and the tarball is at most 60 MiB. Bad arguments to both scripts end with a message and a
# non-zero status.
#
#   bash tests/bundle/test_bundle.sh BUILD_DIR SHARED_DATA_DIR
set -euo pipefail
build=$(cd "${1:?usage: test_bundle.sh BUILD_DIR SHARED_DATA_DIR}" && pwd)
shared=${2:?usage: test_bundle.sh BUILD_DIR SHARED_DATA_DIR}
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/shellmarch-bundle-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "test_bundle: FAIL: $*" >&2; exit 1; }
step() { echo "test_bundle: [$((SECONDS - start)) s] $*" >&2; }
start=$SECONDS

icds=(/usr/share/vulkan/icd.d/lvp_icd*.json)
icd=${icds[0]}
[ -f "$icd" ] || fail "no lavapipe ICD manifest in /usr/share/vulkan/icd.d"
bare=(env -i PATH=/usr/bin:/bin VK_ICD_FILENAMES="$icd")

step "bad arguments"
if bash "$repo/scripts/bundle.sh" >/dev/null 2>&1; then fail "bundle.sh without OUTDIR exited 0"; fi
touch "$work/a-file"
if bash "$repo/scripts/bundle.sh" --no-build "$work/a-file/out" >/dev/null 2>"$work/err"; then
  fail "bundle.sh with an OUTDIR that cannot be made exited 0"
fi
grep -q "cannot make the output folder" "$work/err" || fail "bundle.sh's message for a bad OUTDIR: $(cat "$work/err")"
bash "$repo/scripts/bundle.sh" --help | grep -q "usage: bash scripts/bundle.sh" || fail "bundle.sh --help"
rc=0
bash "$repo/scripts/gpu-check.sh" >/dev/null 2>&1 || rc=$?
[ $rc -eq 2 ] || fail "gpu-check.sh without OUTDIR: exit $rc, not 2"

step "bundling $build"
tarball=$(bash "$repo/scripts/bundle.sh" --build-dir "$build" --no-build --shared-data "$shared" "$work/out" | tail -n 1) ||
  fail "bundle.sh exited with status $? (its messages are above)"
[ -f "$tarball" ] || fail "bundle.sh wrote no tarball"
[[ ${tarball##*/} =~ ^shellmarch-.+-linux-x86_64\.tar\.xz$ ]] || fail "tarball name ${tarball##*/}"
bytes=$(stat -c %s "$tarball")
[ "$bytes" -le $((60 * 1024 * 1024)) ] || fail "the tarball is $bytes bytes, over 60 MiB"
step "tarball: $((bytes / 1024)) KiB"
tar -C "$work" -xJf "$tarball"
b=$work/shellmarch
for f in bin/shellmarch bin/mpirun bin/gpu-check.sh bin/gpu_check_tool lib/ld-linux-x86-64.so.2 lib/libvulkan.so.1 \
  lib/libVkLayer_khronos_validation.so share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json \
  data/flange/flange.pvd data/bluntfin/bluntfin_tet.vtu data/bluntfin/PROVENANCE.md; do
  [ -e "$b/$f" ] || fail "the bundle has no $f"
done

step "every library inside the bundle"
"${bare[@]}" "$b/lib/ld-linux-x86-64.so.2" --library-path "$b/lib" --list "$b/libexec/shellmarch" >"$work/list" ||
  fail "the bundled ld.so cannot list libexec/shellmarch: $(cat "$work/list")"
outside=$(grep -v -e 'linux-vdso' -e "=> $b/lib/" "$work/list" || true)
[ -z "$outside" ] || fail "libraries from outside the bundle: $outside"

step "the flange, bundle against build"
render=(render --field T --timestep 10 --size 256x256 -q)
"${bare[@]}" "$b/bin/shellmarch" "${render[@]}" "$b/data/flange/flange.pvd" --out-raw "$work/bundle.raw" ||
  fail "the bundle's shellmarch render failed"
"${bare[@]}" "$build/shellmarch" "${render[@]}" "$repo/data/flange/flange.pvd" --out-raw "$work/build.raw" ||
  fail "$build/shellmarch render failed"
cmp -s "$work/bundle.raw" "$work/build.raw" || fail "the bundle's image differs from the build's"

step "gpu-check.sh --quick"
"${bare[@]}" "$b/bin/gpu-check.sh" --quick "$work/check" >"$work/check.log" 2>&1 ||
  { cat "$work/check.log" >&2; fail "gpu-check.sh --quick failed"; }
for f in gpu-check.json gpu-check.md; do [ -s "$work/check/$f" ] || fail "gpu-check.sh wrote no $f"; done
cat "$work/check/gpu-check.md"
grep -q '"passed": true' "$work/check/gpu-check.json" || fail "gpu-check.json does not say passed"
grep -q '"validation": "on"' "$work/check/gpu-check.json" || fail "gpu-check ran without the validation layer"
for t in ray-query pipeline compute; do
  grep -q "| flange | 512x512 | $t | [0-9.]* | [0-9.e-]* | pass |" "$work/check/gpu-check.md" ||
    fail "gpu-check.md has no passing row for $t on lavapipe"
done
step "passed"
