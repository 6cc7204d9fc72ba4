#!/bin/bash
# The GPU-machine half of the benchmark: run from the repository root on the device machine,
# with .gl (loader .debs), .benchlib (Debian shared libraries the binaries need) and .benchbin
# (hm_bench, hm_conformance, hm_renderer_tests built on the Debian machine) carried along;
# .benchlib/vklayer holds the Khronos validation layer, so the parity stage runs with validation
# (HM_TEST_VALIDATION stays 1) and performance notes of the driver are reported, not failed.
# Writes into $OUT (or ./bench-out): device.txt, nvidia.csv, bench-log.txt, nvidia-throughput.csv,
# throughput-log.txt, nvidia-parity.txt, sweep-nvidia.tar.gz (sweep-nvidia-{vulkan,gl}.{csv,md,dat,gp},
# sweep-log.txt), pipeline-cache-nvidia.md.
# Stages: HM_STAGES="bench throughput parity sweep pcache" (default all five; one device call is at
# most 10 minutes, so split them over two calls where needed). Extra arguments go to hm_bench (both
# its stages). The bench stage runs every section but throughput; the throughput stage (issue 29:
# frames per second of the demo and the stress scene at 1, 2 and 3 frames in flight, with CPU
# record and GPU time per frame) runs on its own, so a cut-short bench stage does not lose it.
# webgpu (issue 30): hm_bench's grid and scene sections and the conformance/renderer parity on
# Dawn-on-NVIDIA (--backends webgpu --adapter NVIDIA), into webgpu-nvidia.csv, webgpu-log.txt and
# webgpu-parity.txt; part of the bench and parity stages' work, its own stage so it can be run alone.
# pcache: hm_render's first frame with a cold and a warm pipeline cache (issue 29), Vulkan and GL (EGL):
# pipeline-cache-nvidia.md and pipeline-cache-nvidia-no-driver-cache.md (the driver's own disk cache off).
set -u
stages=" ${HM_STAGES:-bench throughput parity webgpu sweep pcache} "
. bench/device_env.sh
# The tests find shader sources through the absolute source path they were built with.
[ -e /work/main ] || { mkdir -p /work && ln -s "$PWD" /work/main; }
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm --format=csv 2>&1
  uname -r
  nproc
} > "$OUT/device.txt"
cat "$OUT/device.txt"
B=.benchbin
chmod +x $B/* 2>/dev/null
ldd $B/hm_bench | grep "not found"
if [[ $stages == *" bench "* ]]; then
timeout ${HM_BENCH_TIMEOUT:-330} $B/hm_bench --label nvidia --csv "$OUT/nvidia.csv" \
  --sections scene,scaling,grid,lights,materials "$@" 2>&1 | tee "$OUT/bench-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/bench-log.txt"
fi
if [[ $stages == *" throughput "* ]]; then
timeout ${HM_THROUGHPUT_TIMEOUT:-150} $B/hm_bench --label nvidia --csv "$OUT/nvidia-throughput.csv" \
  --sections throughput --sizes ${HM_THROUGHPUT_SIZE:-1920x1080} --throughput-frames ${HM_THROUGHPUT_FRAMES:-200} "$@" 2>&1 |
  tee "$OUT/throughput-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/throughput-log.txt"
fi
if [[ $stages == *" parity "* ]]; then
mkdir -p /tmp/hm-test-output
{
  echo "VK_LAYER_PATH=${VK_LAYER_PATH:-(unset)} HM_TEST_VALIDATION=${HM_TEST_VALIDATION:-1}"
  echo "== HM_TEST_BACKEND=vulkan HM_TEST_PARITY_BACKEND=gl-egl hm_conformance"
  HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=vulkan HM_TEST_PARITY_BACKEND=gl-egl timeout ${HM_PARITY_TIMEOUT:-100} $B/hm_conformance 2>&1
  echo "exit: $?"
  echo "== HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=vulkan hm_renderer_tests"
  HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=vulkan timeout ${HM_PARITY_TIMEOUT:-100} $B/hm_renderer_tests 2>&1
  echo "exit: $?"
} > "$OUT/nvidia-parity.txt"
grep -E "parity|passed|failed|exit:|\[note\]|VK_LAYER_PATH" "$OUT/nvidia-parity.txt" | tail -40
fi
if [[ $stages == *" webgpu "* ]]; then
timeout ${HM_WEBGPU_TIMEOUT:-200} $B/hm_bench --label nvidia-webgpu --csv "$OUT/webgpu-nvidia.csv" --backends webgpu --adapter NVIDIA \
  --sections scene,grid "$@" 2>&1 | tee "$OUT/webgpu-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/webgpu-log.txt"
{
  for bin in hm_conformance hm_renderer_tests; do
    echo "== HM_TEST_BACKEND=webgpu HM_TEST_WEBGPU_ADAPTER=NVIDIA HM_TEST_PARITY_BACKEND=vulkan $bin"
    HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=webgpu HM_TEST_WEBGPU_ADAPTER=NVIDIA HM_TEST_PARITY_BACKEND=vulkan \
      timeout ${HM_PARITY_TIMEOUT:-100} $B/$bin 2>&1
    echo "exit: $?"
  done
} > "$OUT/webgpu-parity.txt"
grep -E "parity|passed|failed|exit:|\[note\]" "$OUT/webgpu-parity.txt" | tail -40
fi
if [[ $stages == *" sweep "* ]]; then
  size=${HM_SWEEP_SIZE:-1920x1080}
  frames=${HM_SWEEP_FRAMES:-30}
  mkdir -p /tmp/sweep
  {
    echo "== hm_sweep vulkan $size"
    timeout ${HM_SWEEP_TIMEOUT:-240} $B/hm_sweep --backend vulkan --size $size --frames $frames --out /tmp/sweep/sweep-nvidia-vulkan
    echo "exit: $?"
    echo "== hm_sweep gl (egl) $size"
    timeout ${HM_SWEEP_TIMEOUT:-240} $B/hm_sweep --backend gl --gl-context egl --size $size --frames $frames --out /tmp/sweep/sweep-nvidia-gl
    echo "exit: $?"
  } 2>&1 | tee /tmp/sweep/sweep-log.txt
  # The device tool returns at most 8 files: the sweep's outputs travel as one archive.
  tar -C /tmp/sweep -czf "$OUT/sweep-nvidia.tar.gz" .
fi
if [[ $stages == *" pcache "* ]]; then
  # Twice: with the NVIDIA driver's own shader disk cache as it comes, and with it off
  # (__GL_SHADER_DISK_CACHE=0, Vulkan and GL alike), which leaves our cache alone to measure.
  export HM_PCACHE_DEVICES="--backend vulkan;--backend gl --gl-context egl"
  timeout ${HM_PCACHE_TIMEOUT:-200} bash bench/pipeline_cache_bench.sh $B/hm_render "$OUT/pipeline-cache-nvidia.md" ${HM_PCACHE_RUNS:-3} 2>&1 | tail -8
  __GL_SHADER_DISK_CACHE=0 timeout ${HM_PCACHE_TIMEOUT:-200} \
    bash bench/pipeline_cache_bench.sh $B/hm_render "$OUT/pipeline-cache-nvidia-no-driver-cache.md" ${HM_PCACHE_RUNS:-3} 2>&1 | tail -8
fi
