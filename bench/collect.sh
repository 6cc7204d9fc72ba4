#!/bin/bash
# Copies hm_bench, hm_sweep, hm_conformance, hm_renderer_tests, hm_culling_tests, hm_render and hm_parity from BUILD_DIR (and
# hm_bench of HM_RELEASE_BUILD as hm_bench_release) into .benchbin/ (gzipped) and the
# Debian shared libraries they link that the GPU machine lacks into .benchlib/ (both gitignored),
# for the device tool's `carry`. Loader and base libraries (libc, libstdc++, libvulkan, libEGL,
# libGLdispatch, libz) are left out: the GPU machine has them (loaders: .gl/*.deb).
# Also Debian's Khronos validation layer (vulkan-validationlayers), gzipped, with its manifest's
# library_path made relative, into .benchlib/vklayer/: bench/device_env.sh unpacks it and points
# VK_LAYER_PATH there, so the parity stage runs with validation as the suite does here. The
# device tool carries at most 64 MiB in all: the total is checked at the end.
set -eu
build=${1:-build-bench}
# HM_STAGES (as run_device.sh reads it): only the binaries those stages run are carried
# (bench/stages.sh); unset, every stage's.
. bench/stages.sh
stages=$(hm_stages "${HM_STAGES:-}")
wanted=" "
for s in $stages; do wanted+="$(hm_stage_binaries "$s") "; done
# Without a release tree the release stages run the checked hm_bench.
[ -z "${HM_RELEASE_BUILD:-}" ] && [[ $wanted == *" hm_bench_release "* ]] && wanted+="hm_bench "
echo "collect.sh: stages$stages-> binaries$wanted"
rm -rf .benchbin .benchlib
mkdir -p .benchbin .benchlib
for b in bench/hm_bench bench/hm_sweep tests/hm_conformance tests/hm_renderer_tests tests/hm_culling_tests apps/hm_render apps/hm_parity; do
  [[ $wanted == *" $(basename $b) "* ]] || continue
  [ -f "$build/$b" ] && cp "$build/$b" .benchbin/ && strip .benchbin/$(basename $b)
done
# HM_RELEASE_BUILD: a second tree configured -DHM_RHI_VALIDATION=OFF -DHM_BUILD_TESTS=OFF; its
# hm_bench travels as hm_bench_release (run_device.sh's release and materials stages).
if [ -n "${HM_RELEASE_BUILD:-}" ] && [[ $wanted == *" hm_bench_release "* ]]; then
  [ -f "$HM_RELEASE_BUILD/bench/hm_bench" ] || { echo "collect.sh: no $HM_RELEASE_BUILD/bench/hm_bench" >&2; exit 1; }
  # Debug info goes, the symbol table stays: the glprofile stage's perf names our functions.
  cp "$HM_RELEASE_BUILD/bench/hm_bench" .benchbin/hm_bench_release && strip --strip-debug .benchbin/hm_bench_release
fi
skip='^(linux-vdso|libc\.|libm\.|libdl\.|libpthread\.|librt\.|libstdc\+\+|libgcc_s|ld-linux|libvulkan|libEGL|libGL|libGLdispatch|libGLX|libOpenGL|libz\.)'
for b in .benchbin/*; do
  ldd "$b" | awk '$3 ~ /^\// {print $1, $3}' | while read name path; do
    echo "$name" | grep -Eq "$skip" || cp -L "$path" .benchlib/"$name"
  done
done
# The binaries travel gzipped (about 10 MiB -> 4 MiB each; device_env.sh unpacks them), so the
# whole carry stays well inside the limit with the layer added.
gzip -9 -f .benchbin/*
layer_dir=${HM_VK_LAYER_DIR:-/usr/lib/x86_64-linux-gnu}
manifest=${HM_VK_LAYER_MANIFEST:-/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json}
if [ -f "$layer_dir/libVkLayer_khronos_validation.so" ] && [ -f "$manifest" ]; then
  mkdir -p .benchlib/vklayer
  gzip -9 -c "$layer_dir/libVkLayer_khronos_validation.so" > .benchlib/vklayer/libVkLayer_khronos_validation.so.gz
  # Relative to the manifest's folder (the loader resolves "./..." there), not a loader search.
  sed 's|"library_path": *"[^"]*"|"library_path": "./libVkLayer_khronos_validation.so"|' "$manifest" \
    > .benchlib/vklayer/VkLayer_khronos_validation.json
  grep -q '"library_path": "./libVkLayer_khronos_validation.so"' .benchlib/vklayer/VkLayer_khronos_validation.json \
    || { echo "collect.sh: could not rewrite library_path in $manifest" >&2; exit 1; }
else
  echo "collect.sh: no Khronos validation layer here (apt-get install vulkan-validationlayers); the parity stage needs it" >&2
  exit 1
fi
# The parity stage's other two implementations (issue 33, item 5): SwiftShader's Vulkan driver
# (Debian's chromium-common, 5 MiB, links only libc/libm/libgcc; device_env.sh unpacks it and
# sets HM_SWIFTSHADER_ICD) runs there; lavapipe cannot travel (it links LLVM), so its images of
# bench/parity_jobs.jsonl are rendered here and carried (hm_parity's stored:lavapipe=DIR).
if [ -f /usr/lib/chromium/libvk_swiftshader.so ]; then
  mkdir -p .benchlib/swiftshader
  gzip -9 -c /usr/lib/chromium/libvk_swiftshader.so > .benchlib/swiftshader/libvk_swiftshader.so.gz
else
  echo "collect.sh: no SwiftShader here (apt-get install chromium): the parity stage compares NVIDIA with lavapipe only" >&2
fi
rm -rf /tmp/hm-collect-parity
"$build/apps/hm_parity" --devices vulkan,gl --jobs bench/parity_jobs.jsonl --anisotropy 1 --out /tmp/hm-collect-parity > /dev/null ||
  { echo "collect.sh: lavapipe's parity images (hm_parity on bench/parity_jobs.jsonl) failed" >&2; exit 1; }
mkdir -p .benchbin/parity-lavapipe
cp /tmp/hm-collect-parity/vulkan/*.png /tmp/hm-collect-parity/vulkan/log.txt .benchbin/parity-lavapipe/
# HM_PERF=1: Debian's perf and the libraries it links that the GPU machine lacks, for
# run_device.sh's glprofile stage (one archive; bench/device_env.sh unpacks it to /tmp/hm-perf).
if [ "${HM_PERF:-0}" = 1 ]; then
  perf_bin=$(command -v perf) || { echo "collect.sh: HM_PERF=1 but no perf here (apt-get install linux-perf)" >&2; exit 1; }
  rm -rf /tmp/hm-perf-pack && mkdir -p /tmp/hm-perf-pack/lib
  cp -L "$perf_bin" /tmp/hm-perf-pack/perf
  ldd "$perf_bin" | awk '$3 ~ /^\// {print $1, $3}' | while read name path; do
    echo "$name" | grep -Eq "$skip" || cp -L "$path" /tmp/hm-perf-pack/lib/"$name"
  done
  mkdir -p .benchlib/perf
  tar -C /tmp/hm-perf-pack -czf .benchlib/perf/perf.tar.gz .
fi
# Dawn for the webgpu stage (issue 30), gzipped (19.7 MB -> about 7): bench/device_env.sh unpacks it.
# Only for the stages that use it (webgpu; pcache measures WebGPU too).
if [[ $stages == *" webgpu "* || $stages == *" pcache "* ]]; then
  [ -f .webgpu/lib/libwebgpu_wrapper.so ] && gzip -9 -c .webgpu/lib/libwebgpu_wrapper.so > .benchlib/libwebgpu_wrapper.so.gz
fi
du -sh .benchbin .benchlib .benchlib/vklayer
ls .benchlib .benchlib/vklayer
# What the device call carries: .benchbin, .benchlib and .gl (the loader .debs) together.
total_kib=$(du -sck .benchbin .benchlib $( [ -d .gl ] && echo .gl ) | tail -1 | cut -f1)
echo "carried in all (.benchbin .benchlib .gl): $((total_kib / 1024)) MiB of at most 64"
if [ "$total_kib" -gt $((62 * 1024)) ]; then
  echo "collect.sh: over 62 MiB: the device tool carries at most 64 MiB with the working tree" >&2
  exit 1
fi
