#!/usr/bin/env bash
# The fidelity report against the Khronos glTF Sample Viewer (issue 33): writes the scenes
# (make_scenes.py), then compares each with hm_compare, under punctual light only (the *-sun
# files, --env none) and under the uniform environment (the others, uniform.hdr), each with
# Himalaya's default multi-scatter (both) and --multiscatter image-only (the Sample Viewer's
# choice). One hm_compare run per light, so the Sample Viewer prefilters once per run (90-180 s
# on an idle 2-core CPU, about 10 min on a busy one).
# Usage: bench/fidelity/run.sh [BUILD_DIR] [OUT_DIR]   (defaults build, bench-out/fidelity)
# Needs chromium, node and apps/compare/node_modules (scripts/setup.sh). The GPU machine has no
# Chromium, so bench/run_device.sh does not run this.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
out=${2:-bench-out/fidelity}
size=${HM_FIDELITY_SIZE:-256x256}
rm -rf "$out"
python3 bench/fidelity/make_scenes.py "$out/scenes"
sun=() env=()
for f in "$out"/scenes/*.gltf; do
  case "$f" in *-sun.gltf) sun+=("$f") ;; *) env+=("$f") ;; esac
done
common=(--size "$size" --camera 0 --variants "--multiscatter image-only")
"$build/apps/hm_compare" "${sun[@]}" --env none --out "$out/sun" "${common[@]}" || echo "hm_compare (sun) failed: see $out/sun/summary.md"
"$build/apps/hm_compare" "${env[@]}" --env "$out/scenes/uniform.hdr" --out "$out/env" "${common[@]}" ||
  echo "hm_compare (environment) failed: see $out/env/summary.md"
echo "fidelity: $out/sun/summary.md, $out/env/summary.md"
