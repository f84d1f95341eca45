#!/usr/bin/env bash
# Installs the dependencies, builds shellmarch and runs it on the bundled flange data.
# Rendering (a window with a display, frames on disk without) arrives with the marcher; until
# then this shows what shellmarch builds from the data.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j "$(nproc)" --target shellmarch
./build/shellmarch info data/flange/flange.pvd "$@"
