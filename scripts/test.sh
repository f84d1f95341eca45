#!/usr/bin/env bash
# Installs the dependencies, builds shellmarch twice (release, and ASan+UBSan), and runs the
# tests: everything in the release build, the unit tests in the sanitizer build; then builds the
# libFuzzer targets with clang and runs the transfer-function, session and viewer-action ones for
# 30 s each.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
jobs=$(nproc)

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j "$jobs"
(cd build && ctest --output-on-failure -j "$jobs")

# The benchmark once, on the smallest dataset at one size and one frame, so that it cannot rot
# (no ParaView, no timing checked): every traversal must render and meet the oracle.
RESULTS=build/bench-smoke DATASETS=flange SIZES=64 FRAMES=1 PEERS= TRAVERSALS="ray-query pipeline compute" \
  bash bench/run.sh >build/bench-smoke.log
if grep -E -q 'failed|missing|no image' build/bench-smoke/table.md; then cat build/bench-smoke/table.md; exit 1; fi

cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSHELLMARCH_SANITIZE=ON
cmake --build build-asan -j "$jobs"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j "$jobs" -L unit)

CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHELLMARCH_FUZZ=ON
cmake --build build-fuzz -j "$jobs" --target fuzz_mesh fuzz_transfer_function fuzz_session fuzz_view_actions make_cgns
bash tests/fuzz/run.sh build-fuzz 30 mesh transfer_function session view_actions
