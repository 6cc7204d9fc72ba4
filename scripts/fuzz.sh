#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan + coverage on hm_scene) into
# build-fuzz/ and runs them for HM_FUZZ_SECONDS in all (default 90) on generated seed corpora:
# the scene loader with its structure-aware mutator, the image decoders, the number parser. Exit status: 0 when no crash was found, else libFuzzer's. A crash input is
# left in build-fuzz/artifacts/; add it to tests/fuzz/regressions/ and fix the loader.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${HM_FUZZ_SECONDS:-90}
jobs=${HM_BUILD_JOBS:-$(nproc)}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHM_SANITIZE=ON -DHM_BUILD_VIEWER=OFF -DHM_BUILD_APPS=OFF -DCMAKE_C_FLAGS=-fsanitize=fuzzer-no-link \
  -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link >/dev/null
cmake --build build-fuzz -j "$jobs" --target hm_gltf_fuzzer hm_image_fuzzer hm_cli_fuzzer hm_make_seeds
rm -rf build-fuzz/seeds build-fuzz/corpus build-fuzz/image-seeds build-fuzz/image-corpus build-fuzz/cli-corpus
mkdir -p build-fuzz/corpus build-fuzz/image-corpus build-fuzz/cli-corpus build-fuzz/artifacts
build-fuzz/tests/fuzz/hm_make_seeds build-fuzz/seeds build-fuzz/image-seeds
# Every regression input joins the seeds, so the fuzzer starts from past crashes too.
find tests/fuzz/regressions -type f ! -name README.md -exec cp {} build-fuzz/seeds/ \;
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# The time is shared: two thirds for the scene loader (structure-aware mutator + dictionary),
# the rest for the image decoders and the command-line number parser.
gltf_s=$((seconds * 2 / 3)); image_s=$((seconds * 2 / 9)); cli_s=$((seconds - gltf_s - image_s))
rc=0
run() {  # run NAME SECONDS ARGS...: one bounded libFuzzer run, its summary, its crash inputs
  local name=$1 secs=$2; shift 2
  echo "fuzz: running $name for ${secs}s"
  set +e
  build-fuzz/tests/fuzz/$name -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix=build-fuzz/artifacts/$name- -print_final_stats=1 "$@" 2>build-fuzz/$name.log
  local r=$?
  set -e
  grep -E "^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::new_units_added|INFO: (Loaded|seed corpus))" build-fuzz/$name.log || true
  if [ $r -ne 0 ]; then
    tail -n 60 build-fuzz/$name.log
    echo "fuzz: $name FAILED (exit $r)"
    rc=$r
  fi
}
run hm_gltf_fuzzer "$gltf_s" -max_len=65536 -dict=tests/fuzz/gltf.dict build-fuzz/corpus build-fuzz/seeds
run hm_image_fuzzer "$image_s" -max_len=65536 build-fuzz/image-corpus build-fuzz/image-seeds
run hm_cli_fuzzer "$cli_s" -max_len=64 build-fuzz/cli-corpus
cat build-fuzz/hm_gltf_fuzzer.log build-fuzz/hm_image_fuzzer.log build-fuzz/hm_cli_fuzzer.log > build-fuzz/fuzz.log
if [ $rc -ne 0 ]; then
  echo "fuzz: FAILED (exit $rc); crash input(s):"; ls -l build-fuzz/artifacts/
else
  echo "fuzz: no crash in ${seconds}s (hm_gltf_fuzzer ${gltf_s}s, hm_image_fuzzer ${image_s}s, hm_cli_fuzzer ${cli_s}s)"
fi
exit $rc
