#!/usr/bin/env bash
# Packs shellmarch into one tarball that runs on any x86-64 Linux with a Vulkan driver, for GPU
# nodes with the driver and nothing else (no Debian packages, no network, maybe no python).
set -euo pipefail

usage() {
  cat <<'EOF'
usage: bash scripts/bundle.sh [--build-dir DIR] [--no-build] [--shared-data DIR] OUTDIR

Writes OUTDIR/shellmarch-VERSION-linux-x86_64.tar.xz (at most 60 MiB; VERSION is
`git describe --always --dirty` of this checkout), which unpacks to shellmarch/:

  bin/shellmarch        shellmarch info|render|view, run by the bundled dynamic loader on the
                        bundled libraries (every one shellmarch needs, glibc and the Vulkan
                        loader included); the Vulkan driver (ICD) is the host's
  bin/mpirun            Open MPI 4.1's mpirun, for one node: bin/mpirun -np N bin/shellmarch ...
  bin/gpu-check.sh      the correctness checks and timings on this machine's device (--help)
  bin/gpu_check_tool    its comparisons and medians
  lib/                  the libraries, Open MPI's components (lib/openmpi) and the Khronos
                        validation layer (share/vulkan/explicit_layer.d)
  data/flange/          the flange of data/flange (5,712 cells, 11 timesteps)
  data/bluntfin/        NASA's blunt fin as tetrahedra (187,395 cells), from the shared data

Everything comes from this machine's build and its Debian packages; nothing is downloaded.

  --build-dir DIR    the build to take shellmarch and gpu_check_tool from (default: build);
                     configured (RelWithDebInfo) if it has no CMakeCache.txt, and both targets
                     built in it unless --no-build
  --no-build         take the two binaries as they are in DIR (an error if either is missing)
  --shared-data DIR  where bluntfin_tet.vtu and PROVENANCE.md are (default: ../shared/data
                     beside this checkout)
EOF
}

say() { echo "bundle.sh: $*" >&2; }
die() { say "$*"; exit 1; }

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=build
do_build=1
shared=$repo/../shared/data
out=""
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --build-dir) [ $# -ge 2 ] || die "--build-dir needs a folder"; build=$2; shift ;;
    --no-build) do_build=0 ;;
    --shared-data) [ $# -ge 2 ] || die "--shared-data needs a folder"; shared=$2; shift ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) [ -z "$out" ] || die "one OUTDIR only, got '$out' and '$1'"; out=$1 ;;
  esac
  shift
done
[ -n "$out" ] || { usage >&2; die "no OUTDIR given"; }
mkdir -p "$out" 2>/dev/null || die "cannot make the output folder '$out'"
out=$(cd "$out" && pwd)
probe=$(mktemp "$out/.bundle-probe.XXXXXX" 2>/dev/null) || die "the output folder '$out' is not writable"
rm -f "$probe"
[[ $build == /* ]] || build=$repo/$build
[ -f "$shared/bluntfin_tet.vtu" ] || die "no bluntfin_tet.vtu in $shared (give the shared data folder with --shared-data)"

if [ "$do_build" = 1 ]; then
  if [ ! -f "$build/CMakeCache.txt" ]; then
    say "configuring $build (RelWithDebInfo)"
    cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >&2
  fi
  say "building shellmarch and gpu_check_tool in $build"
  cmake --build "$build" -j "$(nproc)" --target shellmarch gpu_check_tool >&2
fi
for b in shellmarch gpu_check_tool; do
  [ -x "$build/$b" ] || die "no $build/$b (build it, or leave out --no-build)"
done
# A sanitizer or fuzzing build would bring its runtime along and run many times slower.
if grep -q -E '^SHELLMARCH_(SANITIZE|FUZZ):BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  die "$build is a sanitizer or fuzzing build: bundle a release build (RelWithDebInfo or Release)"
fi

version=$(git -C "$repo" describe --always --dirty 2>/dev/null || echo unknown)
name=shellmarch-$version-linux-x86_64
tarball=$out/$name.tar.xz
stage=$(mktemp -d "$out/.bundle-stage.XXXXXX")
trap 'rm -rf "$stage"' EXIT
root=$stage/shellmarch
mkdir -p "$root"/{bin,libexec,lib/openmpi,lib/pmix,lib/hwloc,share/openmpi,share/pmix,share/vulkan/explicit_layer.d,etc/openmpi,etc/pmix,data}

# The programs, without their debugging information (RelWithDebInfo's shellmarch: 31 MB, 3 MB without).
for b in shellmarch gpu_check_tool; do strip --strip-debug -o "$root/libexec/$b" "$build/$b"; done

# Open MPI as the binary was linked with it: its components, help texts and settings. The network
# fabrics' components (UCX, libfabric, PSM, InfiniBand verbs) and OpenSHMEM's are left out: they
# need the fabric's own libraries from the host, and shellmarch's ranks talk over shared memory
# or TCP.
# A library's path from ldconfig's cache (/sbin may not be on PATH). awk reads the whole listing
# (about 100 KB): leaving at the first match would end ldconfig with SIGPIPE, which pipefail
# turned into a silent exit of this script in some runs.
cached_library() { "$(command -v ldconfig || echo /sbin/ldconfig)" -p | awk -v n="$1" '$1 == n && /x86-64/ && !found {print $NF; found = 1}'; }
ompi_path() { ompi_info --parsable --path "$1" | sed -n "s/^path:$1://p"; }
command -v ompi_info >/dev/null || die "no ompi_info (Debian: openmpi-bin)"
pkglibdir=$(ompi_path pkglibdir)
pkgdatadir=$(ompi_path pkgdatadir)
sysconfdir=$(ompi_path sysconfdir)
bindir=$(ompi_path bindir)
[ -d "$pkglibdir" ] || die "Open MPI's components are not at '$pkglibdir'"
components=0
for c in "$pkglibdir"/mca_*.so; do
  case ${c##*/} in
    *ucx* | *ofi* | *psm* | *openib* | mca_atomic_* | mca_memheap_* | mca_scoll_* | mca_spml_* | mca_sshmem_*) continue ;;
  esac
  cp "$c" "$root/lib/openmpi/"
  components=$((components + 1))
done
cp "$pkgdatadir"/help-*.txt "$root/share/openmpi/"
cp "$sysconfdir/openmpi-mca-params.conf" "$root/etc/openmpi/"
for b in orterun orted; do cp "$bindir/$b" "$root/libexec/"; done
# mpirun's PMIx (the external libpmix.so.2 of mca_pmix_ext3x) and its own plugins and texts; its
# settings file only names the plugins' folder, which the launcher gives.
pmix=$(readlink -f "$(cached_library libpmix.so.2)")
pmix_root=$(dirname "$(dirname "$pmix")")
[ -d "$pmix_root/lib/pmix" ] || die "PMIx's plugins are not in $pmix_root/lib/pmix"
cp "$pmix_root"/lib/pmix/*.so "$root/lib/pmix/"
cp "$pmix_root"/share/pmix/help-*.txt "$root/share/pmix/"

# The Khronos validation layer, found by the library name its manifest gives, which the bundled
# manifest gives relative to itself.
layer_json=/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json
[ -f "$layer_json" ] || die "no $layer_json (Debian: vulkan-validationlayers)"
layer_name=$(sed -n 's/.*"library_path": *"\([^"]*\)".*/\1/p' "$layer_json")
layer_lib=$(cached_library "${layer_name##*/}")
[ -f "$layer_lib" ] || die "the validation layer's $layer_name is not in ldconfig's cache"
cp "$layer_lib" "$root/lib/"
sed "s|\"library_path\": *\"[^\"]*\"|\"library_path\": \"../../../lib/${layer_lib##*/}\"|" "$layer_json" \
  >"$root/share/vulkan/explicit_layer.d/${layer_json##*/}"

# Every library that any of these loads (ldd's closure), glibc and its dynamic loader among them,
# each under the name it is asked for; only the kernel's vdso is not a file.
objects=("$root"/libexec/* "$root"/lib/openmpi/*.so "$root"/lib/pmix/*.so "$root/lib/${layer_lib##*/}")
declare -A libs=()
for o in "${objects[@]}"; do
  listing=$(ldd "$o") || die "ldd $o failed"
  if grep -q 'not found' <<<"$listing"; then die "$o needs libraries this machine lacks: $(grep 'not found' <<<"$listing" | tr -s ' \t\n' ' ')"; fi
  while read -r soname _ path _; do
    case $soname in
      linux-vdso.so.*) ;;
      /*) libs[${soname##*/}]=$soname ;;  # the dynamic loader: "/lib64/ld-linux-x86-64.so.2 (0x...)"
      *) libs[$soname]=$path ;;
    esac
  done <<<"$listing"
done
say "bundling ${#libs[@]} libraries and $components Open MPI components"
for soname in "${!libs[@]}"; do cp -L "${libs[$soname]}" "$root/lib/$soname"; done
for need in ld-linux-x86-64.so.2 libc.so.6 libvulkan.so.1 libmpi.so.40; do
  [ -f "$root/lib/$need" ] || die "$need is not among the libraries found"
done

# The launchers: each runs its program in libexec/ through the bundled loader, the bundle's
# libraries first (a host LD_LIBRARY_PATH after them, for drivers found only through it), then
# the host's ld.so.cache and system folders, where the Vulkan loader finds the driver the host's
# ICD manifest names and that driver finds its own libraries.
launcher() {
  local program=$1 extra=$2
  cat <<EOF
#!/bin/sh
# Runs libexec/$program with the bundled dynamic loader and libraries (scripts/bundle.sh).
self=\$0
while [ -L "\$self" ]; do
  link=\$(readlink "\$self")
  case \$link in /*) self=\$link ;; *) self=\${self%/*}/\$link ;; esac
done
case \$self in */*) ;; *) self=./\$self ;; esac
root=\$(cd "\${self%/*}/.." && pwd -P)
# Open MPI and PMIx look for their components, help texts and settings under the bundle, not in
# /usr; hwloc for its plugins (there are none: hwloc does without them).
export OPAL_PREFIX="\$root" OPAL_EXEC_PREFIX="\$root" OPAL_BINDIR="\$root/bin" OPAL_LIBDIR="\$root/lib" \\
  OPAL_PKGLIBDIR="\$root/lib/openmpi" OPAL_DATAROOTDIR="\$root/share" OPAL_DATADIR="\$root/share" \\
  OPAL_PKGDATADIR="\$root/share/openmpi" OPAL_SYSCONFDIR="\$root/etc/openmpi" \\
  PMIX_PKGLIBDIR="\$root/lib/pmix" PMIX_PKGDATADIR="\$root/share/pmix" PMIX_SYSCONFDIR="\$root/etc/pmix" \\
  PMIX_MCA_mca_base_component_path="\$root/lib/pmix" HWLOC_PLUGINS_PATH="\$root/lib/hwloc"
$extra
exec "\$root/lib/ld-linux-x86-64.so.2" --library-path "\$root/lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}" \\
  --argv0 "\$0" "\$root/libexec/$program" "\$@"
EOF
}
# One process without mpirun is a singleton: isolated, it starts no orted of its own. (The
# variable is expanded by the launcher, not here.)
# shellcheck disable=SC2016
launcher shellmarch ': "${OMPI_MCA_ess_singleton_isolated:=1}"; export OMPI_MCA_ess_singleton_isolated' >"$root/bin/shellmarch"
launcher gpu_check_tool "" >"$root/bin/gpu_check_tool"
launcher orterun "" >"$root/bin/mpirun"
launcher orted "" >"$root/bin/orted"
cp "$repo/scripts/gpu-check.sh" "$root/bin/gpu-check.sh"
chmod 755 "$root"/bin/*

# The data: the flange, and a larger mesh with its provenance note from the shared data.
cp -r "$repo/data/flange" "$root/data/flange"
mkdir -p "$root/data/bluntfin"
cp "$shared/bluntfin_tet.vtu" "$root/data/bluntfin/"
{
  echo "# bluntfin_tet.vtu"
  echo
  echo "From the shared data of shellmarch's tests and benchmarks (PROVENANCE.md there); none of it"
  echo "was made by shellmarch. Its entry there:"
  echo
  grep -m 1 '^| file ' "$shared/PROVENANCE.md"
  grep -m 1 '^|---' "$shared/PROVENANCE.md"
  grep -m 1 'bluntfin_tet.vtu' "$shared/PROVENANCE.md"
} >"$root/data/bluntfin/PROVENANCE.md"

echo "$version" >"$root/VERSION"
cat >"$root/README.txt" <<EOF
shellmarch $version for x86-64 Linux, with every library it needs but the Vulkan driver.

  bin/shellmarch render data/flange/flange.pvd --field T --timestep 10 --out flange.png
  bin/shellmarch info data/bluntfin/bluntfin_tet.vtu
  bin/mpirun -np 3 bin/shellmarch render data/flange/flange.pvd --partition 4 --out flange_mpi.png
  bin/gpu-check.sh --quick OUTDIR     (then without --quick: both meshes at 512, 1024 and 2048 square)

The Vulkan driver is the host's, found as the Vulkan loader always finds it (the manifests in
/usr/share/vulkan/icd.d and /etc/vulkan/icd.d, or VK_DRIVER_FILES / VK_ICD_FILENAMES).
As root, mpirun wants OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1.
EOF

say "packing $tarball"
rm -f "$tarball"
tar -C "$stage" --owner=0 --group=0 --numeric-owner --sort=name -cf - shellmarch | xz -T0 -6 >"$tarball.part"
mv "$tarball.part" "$tarball"
bytes=$(stat -c %s "$tarball")
limit=$((60 * 1024 * 1024))
say "$(du -sh "$root" | cut -f1) unpacked, $((bytes / 1024)) KiB packed: $tarball"
[ "$bytes" -le "$limit" ] || die "the tarball is $bytes bytes, over the 60 MiB ($limit bytes) it may take"
echo "$tarball"
