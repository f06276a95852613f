#!/usr/bin/env bash
# Installs the Debian 12 packages lightwarp needs (only those missing) and builds it.
# Idempotent: a second run with nothing changed only re-checks and re-runs ninja.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
  glslang-dev glslang-tools libglm-dev libglfw3-dev libimgui-dev libopenimageio-dev openimageio-tools libtinygltf-dev nlohmann-json3-dev libstb-dev libmeshoptimizer-dev
  libgtest-dev libbenchmark-dev
  clang libclang-rt-14-dev  # the sanitizer and fuzzing build (scripts/sanitize.sh)
  xvfb xauth  # lightwarp view's tests (xvfb-run)
  chromium  # the gallery page's test (headless: tests/test_gallery_page.cpp)
  # The Python module (docs/python.md) against Debian's python3, its tests and examples.
  python3 python3-dev pybind11-dev python3-numpy python3-pytest python3-openimageio python3-matplotlib
)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if ((${#missing[@]})); then
  echo "lightwarp: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_type="${LIGHTWARP_BUILD_TYPE:-RelWithDebInfo}"
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$build_type" >/dev/null
fi
cmake --build build
