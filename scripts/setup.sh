#!/usr/bin/env bash
# Installs everything shellmarch needs to build, run and test, from Debian's packages only.
# Idempotent: safe to run again on a machine that already has everything.
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# Mesa 25 from bookworm-backports: its lavapipe has VK_KHR_acceleration_structure and
# VK_KHR_ray_query; Debian 12's own Mesa 22 does not.
backports=/etc/apt/sources.list.d/bookworm-backports.sources
if [ ! -f "$backports" ]; then
  $SUDO tee "$backports" >/dev/null <<'SRC'
Types: deb
URIs: http://deb.debian.org/debian
Suites: bookworm-backports
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
fi

packages=(
  build-essential cmake pkg-config ninja-build
  libvulkan-dev vulkan-validationlayers vulkan-tools glslang-tools glslang-dev spirv-tools
  libglfw3-dev libglm-dev libimgui-dev
  libopenmpi-dev openmpi-bin
  libvtk9-dev libmetis-dev libcgns-dev
  libgtest-dev nlohmann-json3-dev libcli11-dev libstb-dev
  xvfb xauth xdotool
  clang-14 libclang-rt-14-dev
  python3 python3-numpy python3-pil
)

missing=()
for p in "${packages[@]}" mesa-vulkan-drivers; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
mesa_version=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)
case "$mesa_version" in 2[5-9].*) ;; *) missing+=(mesa-vulkan-drivers) ;; esac

if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${packages[@]}"
  $SUDO apt-get install -y -q --no-install-recommends -t bookworm-backports \
    mesa-vulkan-drivers libdrm2 libgl1-mesa-dri
fi

mesa_version=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)
case "$mesa_version" in
  2[5-9].*) ;;
  *) echo "setup.sh: mesa-vulkan-drivers is $mesa_version; shellmarch needs Mesa 25 from bookworm-backports" >&2; exit 1 ;;
esac
echo "setup.sh: all dependencies present (mesa-vulkan-drivers $mesa_version)"
