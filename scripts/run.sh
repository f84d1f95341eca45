#!/usr/bin/env bash
# Installs the dependencies, builds shellmarch and runs it on the bundled flange (a heat-flow
# series of 11 timesteps). With a display, it opens the viewer on the last timestep. Without one,
# it renders that timestep headless to build/flange.png (timings in build/flange.json), the same
# frame over MPI with the flange cut into 4 clusters on 2 workers (build/flange_mpi.png), and the
# whole series as a movie in one session (build/flange_movie/frame_00.png ... frame_10.png).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j "$(nproc)" --target shellmarch
./build/shellmarch info data/flange/flange.pvd -q
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  exec ./build/shellmarch view data/flange/flange.pvd --field T --timestep 10 "$@"
fi
./build/shellmarch render data/flange/flange.pvd --field T --timestep 10 --size 512x512 \
  --background 0.1,0.1,0.12 --out build/flange.png --stats build/flange.json "$@"
# As root (containers, CI machines) OpenMPI needs to be told that this is intended.
if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
mpirun --oversubscribe -np 3 ./build/shellmarch render data/flange/flange.pvd --field T --timestep 10 --size 512x512 \
  --background 0.1,0.1,0.12 --partition 4 --out build/flange_mpi.png --stats build/flange_mpi.json "$@"
mkdir -p build/flange_movie
./build/shellmarch render data/flange/flange.pvd --field T --timesteps 0:10 --size 512x512 \
  --background 0.1,0.1,0.12 --out 'build/flange_movie/frame_%02d.png' "$@"
echo "wrote build/flange.png, build/flange_mpi.png and build/flange_movie/, with timings in build/flange.json and build/flange_mpi.json"
