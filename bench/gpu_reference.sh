#!/bin/bash
# The GPU-machine run of the path-traced reference (issue 15): from the repository root on the
# device machine with .gl, .benchbin and .benchlib carried (bench/collect.sh). Writes into $OUT:
# device.txt, reference-{vulkan,gl}-{demo,stress}.txt (run_device.sh's pathtrace stage:
# hm_render --reference path --timings: samples/s, rays/s, BVH build time) and, with HM_SWEEP=1,
# the sweep against the path tracer.
set -u
HM_STAGES=pathtrace HM_PT_SIZE=${HM_SIZE:-1920x1080} bash bench/run_device.sh
. bench/device_env.sh
B=.benchbin
size=${HM_SIZE:-1920x1080}
if [ "${HM_SWEEP:-0}" = 1 ]; then
  timeout ${HM_SWEEP_TIMEOUT:-300} $B/hm_sweep --backend vulkan --size $size --frames 10 --truth-spp 1024 --truth-seconds 120 \
    --out "$OUT/sweep-nvidia-vulkan" > "$OUT/sweep-log.txt" 2>&1
  echo "sweep exit: $?" | tee -a "$OUT/sweep-log.txt"
  tail -20 "$OUT/sweep-log.txt"
fi
