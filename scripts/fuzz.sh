#!/usr/bin/env bash
# Builds the libFuzzer target for the scene loader with clang (ASan + UBSan + coverage on
# hm_scene) into build-fuzz/ and runs it for HM_FUZZ_SECONDS (default 90) on the generated
# seed corpus. Exit status: 0 when no crash was found, else libFuzzer's. A crash input is
# left in build-fuzz/artifacts/; add it to tests/fuzz/regressions/ and fix the loader.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${HM_FUZZ_SECONDS:-90}
jobs=${HM_BUILD_JOBS:-$(nproc)}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHM_SANITIZE=ON -DHM_BUILD_VIEWER=OFF -DHM_BUILD_APPS=OFF -DCMAKE_C_FLAGS=-fsanitize=fuzzer-no-link \
  -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link >/dev/null
cmake --build build-fuzz -j "$jobs" --target hm_gltf_fuzzer hm_make_seeds
rm -rf build-fuzz/seeds build-fuzz/corpus
mkdir -p build-fuzz/corpus build-fuzz/artifacts
build-fuzz/tests/fuzz/hm_make_seeds build-fuzz/seeds
# Every regression input joins the seeds, so the fuzzer starts from past crashes too.
find tests/fuzz/regressions -type f ! -name README.md -exec cp {} build-fuzz/seeds/ \;
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
echo "fuzz: running hm_gltf_fuzzer for ${seconds}s"
set +e
build-fuzz/tests/fuzz/hm_gltf_fuzzer -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix=build-fuzz/artifacts/ -print_final_stats=1 \
  build-fuzz/corpus build-fuzz/seeds 2>build-fuzz/fuzz.log
rc=$?
set -e
grep -E "^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::new_units_added|INFO: (Loaded|seed corpus))" build-fuzz/fuzz.log || true
if [ $rc -ne 0 ]; then
  tail -n 60 build-fuzz/fuzz.log
  echo "fuzz: FAILED (exit $rc); crash input(s):"; ls -l build-fuzz/artifacts/
else
  echo "fuzz: no crash in ${seconds}s"
fi
exit $rc
