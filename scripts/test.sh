#!/usr/bin/env bash
# Install, build and run the whole test suite (every test on vulkan/lavapipe, gl/OSMesa and
# gl/EGL), then the sanitizer and fuzz stages. Exit code: non-zero if any stage failed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd build
# Stage 1: the suite. Stages 2 and 3 (issue 9, docs/reliability.md) run even when it fails;
# the exit status is non-zero if any stage failed, and the summary is repeated at the end.
set +e
# Every Catch case logs what it ran (tests/support/main.cpp); after the run, the log must match
# what ctest registered and reported, per device (scripts/check_test_ran.py, issue 36).
rm -f test-ran.log
HM_TEST_RAN_LOG="$PWD/test-ran.log" ctest --output-on-failure -j "$(nproc)" --timeout 600 2>&1 | tee ctest.log
ctest_rc=${PIPESTATUS[0]}
python3 ../scripts/check_test_ran.py . ctest.log test-ran.log 2>&1 | tee check-ran.log
ran_rc=${PIPESTATUS[0]}
cd ..
# Stages 2 and 3 always run in CI; HM_EXTRA_STAGES=0 skips them for a quick local run (the
# summary then says so).
sanitize_rc=0 fuzz_rc=0
echo "(skipped: HM_EXTRA_STAGES=0)" > build/sanitize.log
echo "fuzz: (skipped: HM_EXTRA_STAGES=0)" > build/fuzz.log
if [ "${HM_EXTRA_STAGES:-1}" != 0 ]; then
  # Stage 2: ASan + UBSan build and suite (scripts/sanitize.sh; vulkan + gl-egl + device-free tests).
  bash scripts/sanitize.sh 2>&1 | tee build/sanitize.log
  sanitize_rc=${PIPESTATUS[0]}
  # Stage 3: bounded libFuzzer run on the scene loader (scripts/fuzz.sh, HM_FUZZ_SECONDS, default 90).
  bash scripts/fuzz.sh 2>&1 | tee build/fuzz.log
  fuzz_rc=${PIPESTATUS[0]}
fi
set -e
echo
echo "==== summary ===="
echo "ctest:    $(grep -E 'tests passed|tests failed' build/ctest.log | tail -n 1) (exit $ctest_rc)"
echo "skipped:  $(grep -cE '\*\*\*Skipped' build/ctest.log) with a reason (build/check-ran.log lists each)"
echo "ran:      $(tail -n 1 build/check-ran.log) (exit $ran_rc)"
if [ -s build/tiers-off.txt ]; then
  echo "turned off on purpose (not run, not counted):"
  sed 's/^/  /' build/tiers-off.txt
else
  echo "turned off: nothing (the whole matrix ran)"
fi
echo "sanitize: $(grep -E 'tests passed|tests failed|skipped' build/sanitize.log | tail -n 1) (exit $sanitize_rc)"
echo "fuzz:     $(grep -E '^fuzz: ' build/fuzz.log | tail -n 1) (exit $fuzz_rc)"
[ "$ctest_rc" -eq 0 ] && [ "$ran_rc" -eq 0 ] && [ "$sanitize_rc" -eq 0 ] && [ "$fuzz_rc" -eq 0 ]
