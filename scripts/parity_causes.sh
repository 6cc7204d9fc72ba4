#!/bin/bash
# SwiftShader against lavapipe at like-for-like settings (issue 33, item 4), repeatable: prints
#   1. the demo at 320x180 with --anisotropy 1, in the debug modes and scene variants that isolate
#      each cause of differing pixels (hm_parity), and the demo's differing pixels split by cause
#      (scripts/parity_groups.py causes);
#   2. every stored reference image (tests/reference/) rendered on SwiftShader by the tests and
#      compared with lavapipe's stored image ("[reference]" lines, scripts/parity_groups.py
#      references), unless --demo-only.
# usage: scripts/parity_causes.sh [--demo-only] [BUILD_DIR (default build)]
# Needs hm_parity and hm_render built (and, for 2, the test binaries); writes into
# BUILD_DIR/parity-causes/. About 1 minute for 1 on the 2-core CI machine; 2 runs five test binaries on
# SwiftShader (hm_renderer_tests alone took 21 minutes there under load). Not a GPU benchmark, so
# bench/run_device.sh does not run it: it compares the two CPU implementations.
# Results: bench/results/parity-swiftshader-lavapipe.md.
set -euo pipefail
demo_only=0
if [ "${1:-}" = "--demo-only" ]; then demo_only=1; shift; fi
build=${1:-build}
root=$(cd "$(dirname "$0")/.." && pwd)
out=$build/parity-causes
mkdir -p "$out"
py=/usr/bin/python3  # Debian's, with numpy
groups="$py $root/scripts/parity_groups.py"

# Each job isolates one cause (docs/testing.md, "SwiftShader against lavapipe: the causes").
cat > "$out/jobs.jsonl" <<'EOF'
{"id":"demo"}
{"id":"normals","debug_mode":"normals"}
{"id":"base-color","debug_mode":"base-color"}
{"id":"base-color-640","debug_mode":"base-color","size":[640,360]}
{"id":"no-shadows","no_shadows":true}
{"id":"no-ao-contact","no_ao":true,"no_contact_shadows":true}
{"id":"shadow-4096","shadow_resolution":4096}
{"id":"shadow-bias-0","shadow_bias_slope":0,"shadow_normal_offset":2}
{"id":"msaa4","msaa":"4"}
{"id":"demo-anisotropy-8","anisotropy":8}
EOF
echo "== 1. demo, 320x180, --anisotropy 1: hm_parity --devices vulkan,vulkan-swiftshader"
"$build/apps/hm_parity" --devices vulkan,vulkan-swiftshader --jobs "$out/jobs.jsonl" --size 320x180 --anisotropy 1 \
    --out "$out/demo" 2>&1 | grep '^\[parity\] .* past' || true
echo
echo "The demo's pixels past 5/255 by cause:"
$groups causes "$out/demo" vulkan vulkan-swiftshader
echo
echo "Largest groups of the demo:"
$groups groups "$out/demo/vulkan/demo.png" "$out/demo/vulkan-swiftshader/demo.png" 8
[ $demo_only = 1 ] && exit 0

echo
echo "== 2. stored references (lavapipe's) against SwiftShader renders of the tests"
export HM_TEST_BACKEND=vulkan-swiftshader HM_TEST_PARITY_BACKEND=none HM_TEST_OUTPUT=$out/tests
export VK_ICD_FILENAMES=/usr/lib/chromium/vk_swiftshader_icd.json:/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
logs=()
for t in hm_conformance hm_renderer_tests hm_screen_space_tests hm_punctual_tests hm_numerics_tests; do
    "$build/tests/$t" > "$out/$t.log" 2>&1 || echo "($t: some case failed; its figures are still read)"
    logs+=("$out/$t.log")
done
$groups references "${logs[@]}"
