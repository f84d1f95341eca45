#!/usr/bin/env bash
# Installs the dependencies, builds shellmarch and renders the bundled flange: its last
# timestep, headless, to build/flange.png (with timings in build/flange.json), then the same
# frame over MPI, the flange cut into 4 clusters on 2 workers (build/flange_mpi.png). The
# interactive viewer (for machines with a display) is not built yet, so this writes frames either way.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j "$(nproc)" --target shellmarch
./build/shellmarch info data/flange/flange.pvd -q
./build/shellmarch render data/flange/flange.pvd --field T --timestep 10 --size 512x512 \
  --background 0.1,0.1,0.12 --out build/flange.png --stats build/flange.json "$@"
# As root (containers, CI machines) OpenMPI needs to be told that this is intended.
if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
mpirun --oversubscribe -np 3 ./build/shellmarch render data/flange/flange.pvd --field T --timestep 10 --size 512x512 \
  --background 0.1,0.1,0.12 --partition 4 --out build/flange_mpi.png --stats build/flange_mpi.json "$@"
echo "wrote build/flange.png and build/flange_mpi.png, with timings in build/flange.json and build/flange_mpi.json"
