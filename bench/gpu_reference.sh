#!/bin/bash
# The GPU-machine run of the path-traced reference (issue 15): from the repository root on the
# device machine with .gl, .benchbin and .benchlib carried (bench/collect.sh). Writes into $OUT:
# device.txt, reference-{vulkan,gl}-{demo,stress}.txt (hm_render --reference path --timings:
# samples/s, rays/s, BVH build time) and, with HM_SWEEP=1, the sweep against the path tracer.
set -u
. bench/device_env.sh
B=.benchbin
chmod +x $B/* 2>/dev/null
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm --format=csv 2>&1
  nproc
} > "$OUT/device.txt"
cat "$OUT/device.txt"
size=${HM_SIZE:-1920x1080}
for backend in vulkan gl; do
  ctx=""; [ $backend = gl ] && ctx="--gl-context egl"
  for scene in demo stress; do
    spp=64; [ $scene = stress ] && spp=8
    timeout 120 $B/hm_render --scene $scene --backend $backend $ctx --size $size --reference path --spp $spp --timings \
      --output /tmp/ref-$backend-$scene.png > "$OUT/reference-$backend-$scene.txt" 2>&1
    echo "exit: $?" >> "$OUT/reference-$backend-$scene.txt"
    grep -E "^device|^reference|exit" "$OUT/reference-$backend-$scene.txt"
  done
done
if [ "${HM_SWEEP:-0}" = 1 ]; then
  timeout ${HM_SWEEP_TIMEOUT:-300} $B/hm_sweep --backend vulkan --size $size --frames 10 --truth-spp 1024 --truth-seconds 120 \
    --out "$OUT/sweep-nvidia-vulkan" > "$OUT/sweep-log.txt" 2>&1
  echo "sweep exit: $?" | tee -a "$OUT/sweep-log.txt"
  tail -20 "$OUT/sweep-log.txt"
fi
