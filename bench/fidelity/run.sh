#!/usr/bin/env bash
# The fidelity report against the Khronos glTF Sample Viewer (issue 33): writes the scenes
# (make_scenes.py), then compares each with hm_compare, under punctual light only (the *-sun
# files, --env none) and under the uniform environment (the others, uniform.hdr), each with
# Himalaya's defaults and with the Sample Viewer's choices (the variants below). One hm_compare
# run per light, so the Sample Viewer prefilters once per run (90-180 s on an idle 2-core CPU,
# about 10 min on a busy one; HM_FIDELITY_REUSE=1 reuses an earlier run's viewer images).
# Usage: bench/fidelity/run.sh [BUILD_DIR] [OUT_DIR]   (defaults build, bench-out/fidelity)
# Himalaya renders on the default Vulkan device (lavapipe here); with
# VK_ICD_FILENAMES=/usr/lib/chromium/vk_swiftshader_icd.json on SwiftShader, the rasterizer under the
# Sample Viewer's WebGL (ANGLE), which then covers the same silhouette pixels (copy an earlier
# OUT_DIR and set HM_FIDELITY_REUSE=1 to keep its viewer images).
# Needs chromium, node and apps/compare/node_modules (scripts/setup.sh). The GPU machine has no
# Chromium, so bench/run_device.sh does not run this.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-bench-out/fidelity}
size=${HM_FIDELITY_SIZE:-256x256}
[ "${HM_FIDELITY_REUSE:-0}" = 1 ] || rm -rf "$out"
python3 bench/fidelity/make_scenes.py "$out/scenes"
sun=() env=()
for f in "$out"/scenes/*.gltf; do
  case "$f" in *-sun.gltf) sun+=("$f") ;; *) env+=("$f") ;; esac
done
# Variants: the Sample Viewer's multi-scatter choice, and all four of its choices that differ
# from Himalaya's defaults (--ibl-fresnel roughness, --iridescence-angle view and
# --multiscatter-model fdez-aguera as well).
common=(--size "$size" --camera 0 --variants "--multiscatter image-only;--multiscatter image-only --ibl-fresnel roughness --iridescence-angle view --multiscatter-model fdez-aguera")
# HM_FIDELITY_REUSE=1 keeps the Sample Viewer's images of an earlier run of the same scenes.
[ "${HM_FIDELITY_REUSE:-0}" = 1 ] && common+=(--reuse-viewer)
"$build/apps/hm_compare" "${sun[@]}" --env none --out "$out/sun" "${common[@]}" || echo "hm_compare (sun) failed: see $out/sun/summary.md"
"$build/apps/hm_compare" "${env[@]}" --env "$out/scenes/uniform.hdr" --out "$out/env" "${common[@]}" ||
  echo "hm_compare (environment) failed: see $out/env/summary.md"
echo "fidelity: $out/sun/summary.md, $out/env/summary.md"
