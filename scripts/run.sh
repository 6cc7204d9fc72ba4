#!/usr/bin/env bash
# The main job: install, build, and render the built-in demo scene headless to out/demo.png on
# both backends (and open the viewer instead when a display exists and HM_VIEWER=1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
mkdir -p out
if [ -n "${DISPLAY:-}" ] && [ "${HM_VIEWER:-0}" = 1 ] && [ -x build/apps/hm_viewer ]; then
  exec build/apps/hm_viewer "$@"
fi
build/apps/hm_render --backend vulkan --output out/demo.png --timings --explain-passes "$@"
build/apps/hm_render --backend gl --output out/demo-gl.png "$@"
echo "wrote out/demo.png (vulkan) and out/demo-gl.png (gl)"
