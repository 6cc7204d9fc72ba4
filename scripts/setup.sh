#!/usr/bin/env bash
# Installs everything Himalaya needs on a fresh Debian 12 machine (run as root) and configures
# + builds into build/. Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers spirv-tools
  glslang-dev glslang-tools spirv-cross libspirv-cross-c-shared-dev
  libosmesa6-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libglfw3-dev libimgui-dev libglm-dev libtinygltf-dev libstb-dev libtinyexr-dev libopenexr-dev libdraco-dev
  libwebp-dev  # EXT_texture_webp (scene/src/image.cpp)
  libmeshoptimizer-dev  # EXT_ / KHR_meshopt_compression (scene/src/gltf_meshopt.cpp)
  catch2 xvfb xauth imagemagick
  python3  # tests/apps/hm_render_hostile_test.sh writes its malformed HDR and EXR files with it
  nlohmann-json3-dev  # hm_render --jobs's job lines and manifest, hm_parity's summary
  python3-dev pybind11-dev python3-numpy  # the himalaya Python module (python/) and its test
  python3-distributed  # python3 -m himalaya.dask_render: fan-out on Dask's scheduler
  clang  # libFuzzer target (scripts/fuzz.sh, tests/fuzz/)
  clang-format  # scripts/format.sh and the format test
  # SwiftShader's Vulkan driver, an implementation independent of Mesa, for the
  # vulkan-swiftshader test backend (/usr/lib/chromium/libvk_swiftshader.so). chromium-common
  # ships it without the browser (31 MB download, no GPU or X libraries needed by the driver).
  chromium-common
  # hm_compare (issue 33): the Khronos glTF Sample Viewer's engine runs in Debian's Chromium,
  # headless, WebGL2 on SwiftShader; node runs its driver (apps/compare/sample_viewer.mjs).
  chromium
)
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
# Node.js and npm are needed as commands, not as Debian's packages: a machine may already have
# another build (NodeSource's nodejs provides npm and conflicts with Debian's npm package, so asking
# apt for npm there fails with "held broken packages"). Debian's are installed only when absent.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then missing+=(nodejs npm); fi
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# hm_compare's npm packages (@khronosgroup/gltf-viewer, puppeteer-core, which never downloads a
# browser, and fast-png), pinned by apps/compare/package-lock.json, into apps/compare/node_modules.
if [ ! -d apps/compare/node_modules/puppeteer-core ] || [ apps/compare/package-lock.json -nt apps/compare/node_modules ]; then
  (cd apps/compare && npm ci --no-audit --no-fund --loglevel=error)
fi
# What a backend needs beyond the packages above, from its own folder (rhi_webgpu/setup.sh: Dawn
# from the npm registry). Each runs in the repository root, like this script.
for backend_setup in rhi_*/setup.sh; do
  if [ -f "$backend_setup" ]; then
    bash "$backend_setup"
  fi
done

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo ${HM_CMAKE_ARGS:-}
cmake --build build -j "$(nproc)"
