#!/bin/bash
# The GPU-machine half of the benchmark: run from the repository root on the device machine,
# with .gl (loader .debs), .benchlib (Debian shared libraries the binaries need) and .benchbin
# (hm_bench, hm_conformance, hm_renderer_tests, hm_render, hm_sweep built on the Debian machine,
# and hm_bench_release: the same benchmark with the RHI's per-command checks compiled out) carried
# along; .benchlib/vklayer holds the Khronos validation layer, so the parity stage runs with
# validation (HM_TEST_VALIDATION stays 1) and performance notes of the driver are reported, not failed.
# Writes into $OUT (or ./bench-out): device.txt, stages.txt (seconds per stage), and per stage:
#   bench       nvidia.csv, bench-log.txt: every hm_bench section but throughput (validation on)
#   release     nvidia-release.csv, release-log.txt: hm_bench_release, grid (RHI against raw Vulkan / GL
#               loops, per draw and instanced) and the scenes at 1920x1080: the per-draw and per-pass goals
#   materials   nvidia-materials.csv, materials-log.txt: each KHR_materials lobe's forward cost (release build; the last
#               lines: each grid's shading over the core material's, per API)
#   throughput  nvidia-throughput.csv, throughput-log.txt: fps at 1, 2 and 3 frames in flight (issue 29)
#   pathtrace   reference-{vulkan,gl}-{demo,stress}.txt: the path tracer's samples/s and rays/s, per batch and
#               after the first batch; reference-vulkan-demo-warm.txt, reference-gl-demo-warm-validation.txt
#               (KHR_debug notes), reference-gl-demo-no-precise.txt (HM_GL_STRIP_PRECISE=1) (issue 34)
#   parity      nvidia-parity.txt: hm_conformance (Vulkan against GL), hm_renderer_tests (GL against Vulkan,
#               then Vulkan against the stored references only); nvidia-parity-like.txt and parity-like/:
#               hm_parity of bench/parity_jobs.jsonl at --anisotropy 1, every pair of NVIDIA Vulkan, NVIDIA GL,
#               SwiftShader (carried) and lavapipe (images carried by collect.sh) (issue 33)
#   bindless    nvidia-bindless.txt: issue 31's GL ARB_bindless_texture path: hm_culling_tests "[bindless]" on gl-egl
#               and vulkan (the bindless frame against the per-material-group frame, byte for byte, or the skip
#               naming what the device lacks), hm_conformance's texture-array cases on gl-egl, and hm_render
#               --explain-passes's "binding:" line on GL
#   glmath      nvidia-glmath.txt: hm_renderer_tests GL against Vulkan again with NVIDIA GLSL pragmas
#               injected (HM_GL_PRAGMAS), to test whether the 1-2 pixel half-float steps between the two
#               APIs come from the GL compiler's fast math (docs/testing.md)
#   sweep       sweep-nvidia.tar.gz (sweep-nvidia-{vulkan,gl}.{csv,md,dat,gp}, sweep-nvidia-vulkan-attribution.md,
#               sweep-log.txt)
#   glprofile   glprofile.txt: perf samples of the GL grid per draw, RHI, raw-rhicalls and rhi-nodriver (the
#               RHI with GL's entry points as no-op stubs: our own code alone) (issue 34; perf is carried only
#               when collect.sh ran with HM_PERF=1, else the stage says so)
#   pcache      pipeline-cache-nvidia.md, pipeline-cache-nvidia-no-driver-cache.md (issue 29)
#   binding     nvidia-binding.csv, binding-log.txt: the demo and stress scene on Vulkan with --binding groups, then
#               bindless (issue 31: what bindless costs the forward pass)
#   instances   nvidia-instances.csv, instances-log.txt: hm_bench_release's instances section (issue 31): 10^3..10^6
#               instances of a 12-triangle box and 10^4 across 1/100/10^4 materials, one point light, at
#               1920x1080: CPU record + submit and GPU time per frame and peak memory per case; instances-load.txt:
#               hm_render on bench/gen_instances.py's 10^6-quad grid at 256x256 (load, upload, frame, peak RSS)
# HM_STAGES picks stages (default "bench release throughput pathtrace parity bindless webgpu sweep pcache instances": more than
# one 10-minute device call, split it). HM_STAGES=issue34 is the one-call set for the RHI-speed table
# (release materials pathtrace parity glmath: about 5 minutes on an H200, see bench/README.md). Extra
# arguments go to hm_bench in the bench and throughput stages; HM_RELEASE_ARGS and HM_MATERIALS_ARGS
# replace those two stages' sizes and frame counts. Each stage has a timeout (HM_<STAGE>_TIMEOUT, seconds),
# cut to what is left of HM_DEADLINE (default 540 s) so that one call always ends with its results.
# webgpu (issue 30): hm_bench's grid and scene sections and every case of hm_conformance,
# hm_renderer_tests, hm_path_trace_tests and hm_pipeline_cache_tests on Dawn-on-NVIDIA against Vulkan (--backends webgpu --adapter NVIDIA), into
# webgpu-nvidia.csv, webgpu-log.txt and webgpu-parity.txt; its own stage so it can be run alone
# (HM_STAGES=webgpu: about 5 minutes; after other stages HM_DEADLINE may cut the renderer tests).
# pcache: hm_render's first frame with a cold and a warm pipeline cache (issue 29), Vulkan, GL (EGL) and WebGPU:
# pipeline-cache-nvidia.md and pipeline-cache-nvidia-no-driver-cache.md (the driver's own disk cache off).
set -u
. bench/stages.sh
stages=$(hm_stages "${HM_STAGES:-}")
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
# The release benchmark where collect.sh was given one (HM_RELEASE_BUILD), else the checked build.
R=$B/hm_bench_release
[ -x $R ] || { echo "no $R (bench/collect.sh with HM_RELEASE_BUILD): the release and materials stages use hm_bench, validation on"; R=$B/hm_bench; }
# A stage whose binaries did not come (collect.sh carries those of the HM_STAGES it was given)
# is left out, and said so, instead of failing inside it.
for s in $stages; do
  for bin in $(hm_stage_binaries "$s"); do
    [ "$bin" = hm_bench_release ] && bin=$(basename $R)
    if [ ! -x "$B/$bin" ]; then
      echo "stage $s: not run, $B/$bin was not carried (run bench/collect.sh with HM_STAGES naming it)" | tee -a "$OUT/stages-missing.txt"
      stages=${stages/ $s / }
      break
    fi
  done
done
: > "$OUT/stages.txt"
stage_start=$SECONDS
# One device call runs at most 10 minutes: every stage's timeout is cut to what is left of
# HM_DEADLINE seconds (default 540), so the archive below is always written.
deadline=${HM_DEADLINE:-540}
budget() {
  local left=$((deadline - SECONDS))
  [ $left -lt 1 ] && left=1
  echo $(( $1 < left ? $1 : left ))
}
# Records how long the stage that just ended took (stages.txt), for the next run's plan.
stage_done() {
  echo "stage $1: $((SECONDS - stage_start)) s" | tee -a "$OUT/stages.txt"
  stage_start=$SECONDS
}
if [[ $stages == *" bench "* ]]; then
timeout $(budget ${HM_BENCH_TIMEOUT:-330}) $B/hm_bench --label nvidia --csv "$OUT/nvidia.csv" \
  --sections scene,scaling,grid,lights,materials "$@" 2>&1 | tee "$OUT/bench-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/bench-log.txt"
stage_done bench
fi
if [[ $stages == *" release "* ]]; then
timeout $(budget ${HM_RELEASE_TIMEOUT:-150}) $R --label nvidia-release --csv "$OUT/nvidia-release.csv" --sections grid,scene \
  ${HM_RELEASE_ARGS:---sizes 1920x1080 --warmup 10 --frames 100 --grid-frames 100} 2>&1 | tee "$OUT/release-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/release-log.txt"
stage_done release
fi
# glprofile (issue 34): perf (carried by bench/collect.sh with HM_PERF=1) samples the GL grid per
# draw, once through the RHI and once as the raw loop with the backend's own calls, so the
# difference between the two (RHI record and replay, against the same GL calls) is named by
# function: glprofile.txt, per DSO and per symbol; and once through the RHI with the driver stubbed
# out (rhi-nodriver), which profiles our record and replay alone.
if [[ $stages == *" glprofile "* ]]; then
  if [ -z "${HM_PERF:-}" ]; then
    echo "glprofile: no perf carried (HM_PERF=1 bash bench/collect.sh ...): stage not run" | tee "$OUT/glprofile.txt"
  else
    for impl in rhi raw-rhicalls rhi-nodriver; do
      {
        echo "== perf record -F 2999 -g: hm_bench_release --backends gl --sections grid --grid-impls $impl --grid-modes per-draw"
        timeout $(budget 60) $HM_PERF record -F 2999 -g -o /tmp/glprofile-$impl.data -- $R --backends gl --sections grid \
          --grid-impls $impl --grid-modes per-draw --sizes 1920x1080 --warmup 20 --grid-frames 1000 2>&1
        echo "perf record exit: $?"
        echo "-- by DSO"
        $HM_PERF report -i /tmp/glprofile-$impl.data --stdio --no-children --sort dso -g none 2>/dev/null | grep -v '^#' | grep -v '^$' | head -25
        echo "-- by symbol (self)"
        $HM_PERF report -i /tmp/glprofile-$impl.data --stdio --no-children --sort dso,sym -g none 2>/dev/null | grep -v '^#' | grep -v '^$' | head -60
        echo "-- by symbol (with children), hm_bench_release"
        $HM_PERF report -i /tmp/glprofile-$impl.data --stdio --children --dsos hm_bench_release --sort sym -g none 2>/dev/null | grep -v '^#' | grep -v '^$' | head -40
      } >> "$OUT/glprofile.txt" 2>&1
    done
    grep -E "^==|^grid|record|submit|per draw|exit" "$OUT/glprofile.txt"
  fi
  stage_done glprofile
fi
if [[ $stages == *" materials "* ]]; then
timeout $(budget ${HM_MATERIALS_TIMEOUT:-120}) $R --label nvidia-release --csv "$OUT/nvidia-materials.csv" --sections materials \
  ${HM_MATERIALS_ARGS:---sizes 1920x1080 --warmup 10 --scaling-frames 60} 2>&1 | tee "$OUT/materials-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/materials-log.txt"
stage_done materials
fi
if [[ $stages == *" instances "* ]]; then
timeout $(budget ${HM_INSTANCES_TIMEOUT:-180}) $R --label nvidia-release --csv "$OUT/nvidia-instances.csv" --sections instances \
  ${HM_INSTANCES_ARGS:---sizes 1920x1080 --instance-frames 5:30} 2>&1 | tee "$OUT/instances-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/instances-log.txt"
# The issue's whole-run case from a file (load, upload, frame, peak memory): the 10^6-quad grid.
T=""; [ -x /usr/bin/time ] && T="/usr/bin/time -v"  # peak RSS where the machine has GNU time
python3 bench/gen_instances.py /tmp/grid1m.gltf --count 1000000 --light point >/dev/null &&
  timeout $(budget 60) $T $B/hm_render --scene /tmp/grid1m.gltf --size 256x256 --env none --timings --explain-passes \
    -o /tmp/grid1m.png >"$OUT/instances-load.txt" 2>&1
echo "hm_render exit: $?" | tee -a "$OUT/instances-load.txt"
stage_done instances
fi
# binding (issue 31): the demo and the stress scene on Vulkan through each material binding path
# (per-material groups, then bindless), one process each, so that the forward pass's GPU time
# says what bindless costs or saves on this device: binding-log.txt, nvidia-binding.csv.
if [[ $stages == *" binding "* ]]; then
  for path in groups bindless; do
    echo "== hm_bench_release --backends vulkan --sections scene --binding $path"
    timeout $(budget ${HM_BINDING_TIMEOUT:-60}) $R --label nvidia-binding-$path --csv "/tmp/binding-$path.csv" --backends vulkan \
      --sections scene --binding $path --sizes 1920x1080 --warmup 10 --frames 100 2>&1
    echo "hm_bench exit: $?"
  done 2>&1 | tee "$OUT/binding-log.txt"
  cat /tmp/binding-groups.csv > "$OUT/nvidia-binding.csv" 2>/dev/null
  tail -n +2 /tmp/binding-bindless.csv >> "$OUT/nvidia-binding.csv" 2>/dev/null
  stage_done binding
fi
if [[ $stages == *" throughput "* ]]; then
timeout $(budget ${HM_THROUGHPUT_TIMEOUT:-150}) $B/hm_bench --label nvidia --csv "$OUT/nvidia-throughput.csv" \
  --sections throughput --sizes ${HM_THROUGHPUT_SIZE:-1920x1080} --throughput-frames ${HM_THROUGHPUT_FRAMES:-200} "$@" 2>&1 |
  tee "$OUT/throughput-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/throughput-log.txt"
stage_done throughput
fi
if [[ $stages == *" pathtrace "* ]]; then
  # The path tracer's rates (issue 15, issue 34: GL was 2.5x slower than Vulkan): 64 spp of the demo
  # and 8 of the stress scene at HM_PT_SIZE; each line "reference rate: ... rays/s".
  for backend in vulkan gl; do
    ctx=""; [ $backend = gl ] && ctx="--gl-context egl"
    for scene in demo stress; do
      spp=64; [ $scene = stress ] && spp=8
      timeout $(budget ${HM_PATHTRACE_TIMEOUT:-60}) $B/hm_render --scene $scene --backend $backend $ctx --size ${HM_PT_SIZE:-1920x1080} \
        --reference path --spp $spp --timings --output /tmp/ref-$backend-$scene.png > "$OUT/reference-$backend-$scene.txt" 2>&1
      echo "exit: $?" >> "$OUT/reference-$backend-$scene.txt"
      grep -E "^device|^pipeline cache|^reference (rate|batches)|exit" "$OUT/reference-$backend-$scene.txt"
    done
  done
  # Issue 34: is GL's gap the shader's pace or a first-dispatch cost inside the timer (a driver
  # compiling the program at its first dispatch)? Each run above prints every batch's path_trace
  # time and the rate after the first batch. Again warm (the program binary cached by the runs
  # above): Vulkan; GL with --validation (KHR_debug performance notes, e.g. NVIDIA's "being
  # recompiled based on GL state"); GL with the GLSL's `precise` removed (HM_GL_STRIP_PRECISE,
  # the triangle test's NoContraction: does NVIDIA's GLSL compiler pay more for it than its
  # SPIR-V one?).
  for run in vulkan:demo-warm gl:demo-warm-validation gl:demo-no-precise; do
    backend=${run%%:*}; name=${run#*:}
    ctx=""; extra=""; [ $backend = gl ] && ctx="--gl-context egl"
    [ $name = demo-warm-validation ] && extra="--validation"
    env=""; [ $name = demo-no-precise ] && env="HM_GL_STRIP_PRECISE=1"
    env $env timeout $(budget ${HM_PATHTRACE_TIMEOUT:-60}) $B/hm_render --scene demo --backend $backend $ctx $extra \
      --size ${HM_PT_SIZE:-1920x1080} --reference path --spp 64 --timings --output /tmp/ref-$backend-$name.png \
      > "$OUT/reference-$backend-$name.txt" 2>&1
    echo "exit: $?" >> "$OUT/reference-$backend-$name.txt"
    grep -m 20 -E "^device|^pipeline cache|^reference (rate|batches)|KHR_debug|exit" "$OUT/reference-$backend-$name.txt"
  done
  stage_done pathtrace
fi
if [[ $stages == *" parity "* ]]; then
mkdir -p /tmp/hm-test-output
{
  echo "VK_LAYER_PATH=${VK_LAYER_PATH:-(unset)} HM_TEST_VALIDATION=${HM_TEST_VALIDATION:-1}"
  echo "== HM_TEST_BACKEND=vulkan HM_TEST_PARITY_BACKEND=gl-egl hm_conformance"
  HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=vulkan HM_TEST_PARITY_BACKEND=gl-egl timeout $(budget ${HM_PARITY_TIMEOUT:-100}) $B/hm_conformance 2>&1
  echo "exit: $?"
  echo "== HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=vulkan hm_renderer_tests"
  HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=vulkan timeout $(budget ${HM_PARITY_TIMEOUT:-100}) $B/hm_renderer_tests 2>&1
  echo "exit: $?"
  # Issue 33, item 5: NVIDIA's renderer images on Vulkan against lavapipe's stored references
  # (the "[reference]" lines; the run above gave them for GL): scripts/parity_groups.py references.
  echo "== HM_TEST_BACKEND=vulkan HM_TEST_PARITY_BACKEND=none hm_renderer_tests (stored references only)"
  HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=vulkan HM_TEST_PARITY_BACKEND=none timeout $(budget ${HM_PARITY_TIMEOUT:-100}) $B/hm_renderer_tests 2>&1
  echo "exit: $?"
} > "$OUT/nvidia-parity.txt"
grep -E "parity|passed|failed|exit:|\[note\]|VK_LAYER_PATH" "$OUT/nvidia-parity.txt" | tail -40
# Issue 33, item 5: like for like (--anisotropy 1) on the jobs of bench/parity_jobs.jsonl, every
# pair of NVIDIA Vulkan, NVIDIA GL (EGL), SwiftShader (its driver carried, on this CPU) and
# lavapipe (its images made by bench/collect.sh): % of pixels past 5/255 and the largest
# difference per pair, images and heat maps in parity-like/.
like="vulkan,gl-egl"
[ -n "${HM_SWIFTSHADER_ICD:-}" ] && like="$like,vulkan-swiftshader"
[ -d $B/parity-lavapipe ] && like="$like,stored:lavapipe=$B/parity-lavapipe"
echo "== like-for-like parity: hm_parity --devices $like --jobs bench/parity_jobs.jsonl --anisotropy 1" | tee "$OUT/nvidia-parity-like.txt"
timeout $(budget ${HM_PARITY_LIKE_TIMEOUT:-120}) $B/hm_parity --devices "$like" --jobs bench/parity_jobs.jsonl --anisotropy 1 \
  --out "$OUT/parity-like" >> "$OUT/nvidia-parity-like.txt" 2>&1
echo "exit: $? (1: some pair past 0.1 %, expected)" >> "$OUT/nvidia-parity-like.txt"
grep -E "^\[parity\] .* past|exit:" "$OUT/nvidia-parity-like.txt"
stage_done parity
fi
if [[ $stages == *" bindless "* ]]; then
  # Issue 31: GL bindless (ARB_bindless_texture) against GL groups, and Vulkan's likewise, with
  # validation (KHR_debug / the Khronos layer) on as in the suite; about 10-20 s.
  mkdir -p /tmp/hm-test-output
  {
    for backend in gl-egl vulkan; do
      echo "== HM_TEST_BACKEND=$backend hm_culling_tests [bindless]"
      HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=$backend timeout $(budget ${HM_BINDLESS_TIMEOUT:-60}) $B/hm_culling_tests "[bindless]" 2>&1
      echo "exit: $?"
    done
    echo "== HM_TEST_BACKEND=gl-egl hm_conformance *texture array*"
    HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=none timeout $(budget ${HM_BINDLESS_TIMEOUT:-60}) \
      $B/hm_conformance "*texture array*" 2>&1
    echo "exit: $?"
    echo "== hm_render --backend gl --gl-context egl --explain-passes (binding line)"
    timeout $(budget 60) $B/hm_render --scene demo --backend gl --gl-context egl --size 256x256 --explain-passes -o /tmp/bindless-gl.png 2>&1 |
      grep -E "^device|^binding"
    echo "exit: ${PIPESTATUS[0]}"
  } > "$OUT/nvidia-bindless.txt"
  grep -E "^==|binding|SKIPPED|passed|failed|exit:" "$OUT/nvidia-bindless.txt" | tail -30
  stage_done bindless
fi
if [[ $stages == *" glmath "* ]]; then
  # Each variant: pragmas separated by ';' (the GL backend puts "#pragma <each>" after #version).
  IFS='|' read -ra variants <<< "${HM_GLMATH_PRAGMAS:-optionNV(fastmath off)|optionNV(fastmath off);optionNV(fastprecision on)}"
  for v in "${variants[@]}"; do
    echo "== HM_GL_PRAGMAS='$v' HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=vulkan hm_renderer_tests"
    HM_GL_PRAGMAS="$v" HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=gl-egl HM_TEST_PARITY_BACKEND=vulkan \
      timeout $(budget ${HM_GLMATH_TIMEOUT:-100}) $B/hm_renderer_tests 2>&1
    echo "exit: $?"
  done > "$OUT/nvidia-glmath.txt"
  grep -E "^==|\[parity\].*: [1-9][0-9]* differing|test cases|exit:" "$OUT/nvidia-glmath.txt" | tail -40
  stage_done glmath
fi
if [[ $stages == *" webgpu "* ]]; then
timeout $(budget ${HM_WEBGPU_TIMEOUT:-200}) $B/hm_bench --label nvidia-webgpu --csv "$OUT/webgpu-nvidia.csv" --backends webgpu --adapter NVIDIA \
  --sections scene,grid "$@" 2>&1 | tee "$OUT/webgpu-log.txt"
echo "hm_bench exit: ${PIPESTATUS[0]}" | tee -a "$OUT/webgpu-log.txt"
# Every case of these binaries (CI registers only a subset on webgpu: tests/CMakeLists.txt); the
# renderer set needs about 2-4 minutes here, so each its own timeout (exit 124 = cut short, say
# so). The path tracer and the pipeline cache run on WebGPU since 2026-12-24 (issue 30).
{
  for bin in hm_conformance hm_renderer_tests hm_path_trace_tests hm_pipeline_cache_tests; do
    echo "== HM_TEST_BACKEND=webgpu HM_TEST_WEBGPU_ADAPTER=NVIDIA HM_TEST_PARITY_BACKEND=vulkan $bin"
    t0=$SECONDS
    HM_TEST_OUTPUT=/tmp/hm-test-output HM_TEST_BACKEND=webgpu HM_TEST_WEBGPU_ADAPTER=NVIDIA HM_TEST_PARITY_BACKEND=vulkan \
      timeout $(budget ${HM_WEBGPU_TESTS_TIMEOUT:-300}) $B/$bin 2>&1
    rc=$?
    echo "exit: $rc ($((SECONDS - t0)) s)"
    [ $rc -eq 124 ] && echo "[note] $bin on webgpu cut short by its timeout (HM_WEBGPU_TESTS_TIMEOUT or HM_DEADLINE): not every case ran"
  done
} > "$OUT/webgpu-parity.txt"
grep -E "parity|passed|failed|exit:|\[note\]" "$OUT/webgpu-parity.txt" | tail -40
stage_done webgpu
fi
if [[ $stages == *" sweep "* ]]; then
  size=${HM_SWEEP_SIZE:-1920x1080}
  frames=${HM_SWEEP_FRAMES:-30}
  mkdir -p /tmp/sweep
  {
    echo "== hm_sweep vulkan $size"
    timeout $(budget ${HM_SWEEP_TIMEOUT:-240}) $B/hm_sweep --backend vulkan --size $size --frames $frames --out /tmp/sweep/sweep-nvidia-vulkan
    echo "exit: $?"
    # Issue 35: the whole image's error by light path and raster term (sweep-nvidia-vulkan-attribution.md).
    echo "== hm_sweep vulkan $size --attribute"
    timeout $(budget ${HM_SWEEP_TIMEOUT:-240}) $B/hm_sweep --backend vulkan --size $size --frames 1 --attribute --truth-spp 512 \
      --component-spp 256 --component-presets low,reference --out /tmp/sweep/sweep-nvidia-vulkan
    echo "exit: $?"
    echo "== hm_sweep gl (egl) $size"
    timeout $(budget ${HM_SWEEP_TIMEOUT:-240}) $B/hm_sweep --backend gl --gl-context egl --size $size --frames $frames --out /tmp/sweep/sweep-nvidia-gl
    echo "exit: $?"
  } 2>&1 | tee /tmp/sweep/sweep-log.txt
  # The device tool returns at most 8 files: the sweep's outputs travel as one archive.
  tar -C /tmp/sweep -czf "$OUT/sweep-nvidia.tar.gz" .
  stage_done sweep
fi
if [[ $stages == *" pcache "* ]]; then
  # Twice: with the NVIDIA driver's own shader disk cache as it comes, and with it off
  # (__GL_SHADER_DISK_CACHE=0, Vulkan and GL alike), which leaves our cache alone to measure.
  # WebGPU's cache is Dawn's blob cache (issue 30): on SwiftShader it saved nothing measurable
  # (first frame 12.8 s cold, 13.4 s warm: SwiftShader JITs again), so NVIDIA gives its figure.
  export HM_PCACHE_DEVICES="--backend vulkan;--backend gl --gl-context egl;--backend webgpu --adapter NVIDIA"
  timeout $(budget ${HM_PCACHE_TIMEOUT:-200}) bash bench/pipeline_cache_bench.sh $B/hm_render "$OUT/pipeline-cache-nvidia.md" ${HM_PCACHE_RUNS:-3} 2>&1 | tail -8
  __GL_SHADER_DISK_CACHE=0 timeout $(budget ${HM_PCACHE_TIMEOUT:-200}) \
    bash bench/pipeline_cache_bench.sh $B/hm_render "$OUT/pipeline-cache-nvidia-no-driver-cache.md" ${HM_PCACHE_RUNS:-3} 2>&1 | tail -8
  stage_done pcache
fi
# The device tool brings back at most 8 files: past that, everything but device.txt and
# stages.txt travels as one archive (tar -xzf nvidia-results.tar.gz).
files=$(find "$OUT" -maxdepth 1 -type f | wc -l)
if [ "$files" -gt 8 ]; then
  (cd "$OUT" && find . -maxdepth 1 -type f ! -name device.txt ! -name stages.txt ! -name nvidia-results.tar.gz -printf '%P\n' |
    tar -czf nvidia-results.tar.gz -T - --remove-files)
  echo "$files files in $OUT: packed into nvidia-results.tar.gz"
fi
