#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer stage: configures build-asan/ (HM_ASAN_BUILD_DIR)
# with -DHM_SANITIZE=ON (-O1 -g1: line tables for the reports, and a build that fits the CI
# budget), builds it and runs ctest there. Any ASan/UBSan report aborts the test
# (halt_on_error), leaks are reported by LeakSanitizer at exit; the only suppressions are leaks
# inside Mesa (tests/reliability/lsan.supp, each one named and justified).
#
# Subset: the vulkan and gl-egl registrations of every backend test plus every device-free test;
# the gl-osmesa and vulkan-swiftshader registrations are skipped (-LE "gl-osmesa|vulkan-swiftshader")
# to stay inside the CI budget (SwiftShader is a driver under test, not our code). gl-osmesa runs
# the same GL backend code as gl-egl, only the context provider differs. Override with
# HM_ASAN_CTEST_ARGS (e.g. HM_ASAN_CTEST_ARGS= to run everything).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${HM_BUILD_JOBS:-$(nproc)}
ctest_args=${HM_ASAN_CTEST_ARGS--LE gl-osmesa|vulkan-swiftshader}
# The Khronos Vulkan layer is left out here (HM_TEST_VALIDATION=gl-only; GL keeps KHR_debug):
# Debian's libVkLayer_khronos_validation.so 1.3.239 leaks about 180 KB of its own state per
# process at exit (LeakSanitizer: every stack starts inside the layer), which is neither ours nor
# Mesa's, and stage 1 already runs the whole suite under the layer. The one test that needs the
# layer's reports ("a deliberate misuse below the RHI ..." on vulkan) therefore runs in stage 1
# only.
export HM_TEST_VALIDATION=gl-only
exclude='deliberate misuse below the RHI.*\[vulkan\]'

start=$(date +%s)
cmake -S . -B ${HM_ASAN_BUILD_DIR:-build-asan} -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS='-O1 -g1' -DCMAKE_C_FLAGS='-O1 -g1' -DHM_SANITIZE=ON -DHM_BUILD_VIEWER=OFF -DHM_BUILD_APPS=OFF >/dev/null
cmake --build ${HM_ASAN_BUILD_DIR:-build-asan} -j "$jobs"
built=$(date +%s)

# allocator_may_return_null: the out-of-memory tests ask the drivers for 1 TiB; lavapipe and
# llvmpipe must see malloc fail (and report VK_ERROR_OUT_OF_*_MEMORY / GL_OUT_OF_MEMORY) instead
# of ASan aborting on the request. Real errors still halt.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:allocator_may_return_null=1:strict_string_checks=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/tests/reliability/lsan.supp:print_suppressions=0"
cd ${HM_ASAN_BUILD_DIR:-build-asan}
set +e
# shellcheck disable=SC2086
ctest --output-on-failure -j "$(nproc)" --timeout 900 -E "$exclude" $ctest_args 2>&1 | tee ctest-output.log
rc=${PIPESTATUS[0]}
set -e
# LeakSanitizer's own crash: its tracer thread, stopping the world for the leak check at exit,
# can fault on a driver thread that is exiting at that moment ("Tracer caught signal 11",
# "LeakSanitizer has encountered a fatal error"; seen once in CI on a test whose assertions had
# all passed). No check ran, so such a test is run once more, alone, and the log says so. A
# test whose output holds any real sanitizer report (ASan error, UBSan runtime error, detected
# leaks) is not retried.
if [ "$rc" -ne 0 ]; then
  retry=$(/usr/bin/python3 - ctest-output.log <<'PY'
import re, sys
blocks, cur = {}, None
result = re.compile(r"^\s*\d+/\d+ Test\s+#(\d+): .*\*\*\*(Failed|Exception)")
boundary = re.compile(r"^\s*(Start\s+\d+:|\d+/\d+ Test\s+#)")
for line in open(sys.argv[1], errors="replace"):
    m = result.match(line)
    if m:
        cur = m.group(1); blocks[cur] = ""; continue
    if boundary.match(line):
        cur = None; continue
    if cur: blocks[cur] += line
real = ("ERROR: AddressSanitizer", "runtime error:", "detected memory leaks", "FAILED:", "failed")
for n, text in blocks.items():
    if "LeakSanitizer has encountered a fatal error" in text and "Tracer caught signal" in text \
            and not any(r in text for r in real):
        print(n)
PY
)
  failed=$(grep -c . Testing/Temporary/LastTestsFailed.log || true)
  if [ -n "$retry" ] && [ "$(echo "$retry" | wc -l)" -eq "$failed" ]; then
    rc=0
    for n in $retry; do
      echo "sanitize: test #$n failed only by LeakSanitizer's tracer crash; running it once more"
      ctest --output-on-failure --timeout 900 -I "$n,$n" || rc=$?
    done
  fi
fi
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s, ctest exit $rc"
exit $rc
