#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer stage: configures build-asan/ (HM_ASAN_BUILD_DIR)
# with -DHM_SANITIZE=ON (-O1 -g1: line tables for the reports, and a build that fits the CI
# budget), builds it and runs ctest there. Any ASan/UBSan report aborts the test
# (halt_on_error), leaks are reported by LeakSanitizer at exit; the only suppressions are leaks
# inside Mesa (tests/reliability/lsan.supp, each one named and justified).
#
# Subset: the vulkan and gl-egl registrations of every backend test plus every device-free test;
# the gl-osmesa, vulkan-swiftshader and webgpu registrations are skipped (-LE "gl-osmesa|vulkan-swiftshader|webgpu")
# to stay inside the CI budget (SwiftShader is a driver under test, not our code). gl-osmesa runs
# the same GL backend code as gl-egl, only the context provider differs. Override with
# HM_ASAN_CTEST_ARGS (e.g. HM_ASAN_CTEST_ARGS= to run everything).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${HM_BUILD_JOBS:-$(nproc)}
ctest_args=${HM_ASAN_CTEST_ARGS--LE gl-osmesa|vulkan-swiftshader|webgpu}
# The Khronos Vulkan layer is left out here (HM_TEST_VALIDATION=gl-only; GL keeps KHR_debug):
# Debian's libVkLayer_khronos_validation.so 1.3.239 leaks about 180 KB of its own state per
# process at exit (LeakSanitizer: every stack starts inside the layer), which is neither ours nor
# Mesa's, and stage 1 already runs the whole suite under the layer. The one test that needs the
# layer's reports ("a deliberate misuse below the RHI ..." on vulkan) therefore runs in stage 1
# only.
export HM_TEST_VALIDATION=gl-only
# Also left to stage 1, which runs them unsanitized (CI budget): the format check (clang-format,
# none of our code runs), the soaks (thousands of repeats of reload, resize and rebuild paths
# that single tests here run under ASan too; their leak and growth checks run in stage 1), and
# the path tracer's convergence and statistics cases that take 8-25 s each here: every raster
# against the path tracer case (a traced truth against a raster frame, both through host code
# the short path-tracer and renderer cases run here), the loop-limiter case, the two
# KHR_materials_volume_scatter slabs, the white metal sphere and the dispersive slab (a shader's
# statistics; the host code they run is the same dispatch loop). About 150 s of serial time
# (2026-12-24), which the suite's new accuracy cases had taken from the CI budget.
exclude="deliberate misuse below the RHI.*\\[vulkan\\]|^format: |^soak|^raster against the path tracer: |^path tracer: a dispatch Mesa's loop limiter"
exclude="$exclude|^path tracer: light scattered once in a KHR_materials_volume_scatter slab|^path tracer: a non-absorbing KHR_materials_volume_scatter slab"
exclude="$exclude|^path tracer: a white metal sphere in a uniform environment|^path tracer: a dispersive volume slab"

start=$(date +%s)
cmake -S . -B ${HM_ASAN_BUILD_DIR:-build-asan} -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS='-O1 -g1' -DCMAKE_C_FLAGS='-O1 -g1' -DHM_SANITIZE=ON -DHM_BUILD_VIEWER=OFF -DHM_BUILD_APPS=OFF >/dev/null
cmake --build ${HM_ASAN_BUILD_DIR:-build-asan} -j "$jobs"
built=$(date +%s)

# allocator_may_return_null: the out-of-memory tests ask the drivers for 1 TiB; lavapipe and
# llvmpipe must see malloc fail (and report VK_ERROR_OUT_OF_*_MEMORY / GL_OUT_OF_MEMORY) instead
# of ASan aborting on the request. Real errors still halt.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:allocator_may_return_null=1:strict_string_checks=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# use_tls=0: LeakSanitizer's tracer crashed ("Tracer caught signal 11") while scanning a stale
# dynamic-TLS range of the main thread (verbosity=1 printed "DTLS 8 at 0x2e2c-0x1800003f2e", not
# a mapping; presumably a driver module's TLS slot gone stale), deterministically for one test under ctest
# ("defect 2: ... [vulkan]", lavapipe then llvmpipe in one process). Not scanning TLS can only
# add leak reports (a block held only from TLS would look unreachable), never hide one.
export LSAN_OPTIONS="suppressions=$root/tests/reliability/lsan.supp:print_suppressions=0:use_tls=0"
cd ${HM_ASAN_BUILD_DIR:-build-asan}
set +e
# shellcheck disable=SC2086
ctest --output-on-failure -j "$(nproc)" --timeout 900 -E "$exclude" $ctest_args
rc=$?
set -e
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s, ctest exit $rc"
exit $rc
