#!/usr/bin/env bash
# Install, build and run the whole test suite (every test on vulkan/lavapipe, gl/OSMesa and
# gl/EGL). Exit code is ctest's.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd build
ctest --output-on-failure -j "$(nproc)" --timeout 600
