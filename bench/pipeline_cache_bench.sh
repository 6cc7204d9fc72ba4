#!/bin/bash
# Issue 29: the first frame of a one-shot hm_render with a cold pipeline cache against a warm
# one, per scene and device. Each run is a fresh process with XDG_CACHE_HOME in a directory of
# its own, and six runs share it in this order: cold, prime, driver, warm, warm, driver.
#   cold     the directory is empty: our cache and the driver's own disk cache (Mesa's
#            mesa_shader_cache and NVIDIA's GLCache follow XDG_CACHE_HOME too) are both cold;
#   driver   --no-pipeline-cache: the driver's cache is warm (from the cold run), ours is off;
#   warm     our cache is warm as well (the file the cold run left).
#   prime    --no-pipeline-cache, not counted: Mesa's cache keeps warming over the first two
#            or three runs (measured on lavapipe, whose VkPipelineCache data is a 32-byte header:
#            our cache cannot change its runs, and without this run the later ones looked faster).
# driver and warm alternate (ABBA), so that a driver cache still warming up favours neither. The figure is hm_render's own "1 frame(s) X ms" (pipeline creation plus
# the first frame's draws): the median over RUNS directories (cold) and twice as many samples
# (driver, warm); the process's wall time beside it.
# Usage: bench/pipeline_cache_bench.sh HM_RENDER OUT.md [RUNS (default 3)]
# HM_PCACHE_DEVICES: ';'-separated hm_render device arguments (default: lavapipe, llvmpipe GL
# through OSMesa and EGL, SwiftShader; the GPU machine passes its own). HM_PCACHE_SCENES: scenes
# (default "demo demo-lights"). HM_PCACHE_SIZE (default 256x256).
set -u
render=$1
out=$2
runs=${3:-3}
size=${HM_PCACHE_SIZE:-256x256}
scenes=${HM_PCACHE_SCENES:-demo demo-lights}
swiftshader_icd=${HM_SWIFTSHADER_ICD:-/usr/lib/chromium/vk_swiftshader_icd.json}
devices=${HM_PCACHE_DEVICES:-"--backend vulkan --adapter llvmpipe;--backend gl --gl-context osmesa;--backend gl --gl-context egl;--backend vulkan --adapter SwiftShader"}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export HM_CACHE_DIR=$work/ibl # environment bakes: kept apart, and warm for every run (baked once below)

median() { sort -n | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
# one_run XDG_DIR "DEVICE ARGS" SCENE [EXTRA]: prints "frame_ms wall_ms cache" (cache: the bytes
# of the file it loaded, "cold", or "off")
one_run() {
  local dir=$1 dev=$2 scene=$3 extra=${4:-} t0 t1 log frame
  t0=$(date +%s%N)
  # shellcheck disable=SC2086
  log=$(XDG_CACHE_HOME=$dir "$render" $dev --scene "$scene" --size "$size" -o "$work/out.png" $extra 2>&1) ||
    { echo "FAILED: $dev $scene $extra: $log" >&2; echo "nan nan failed"; return; }
  t1=$(date +%s%N)
  frame=$(sed -n 's/.*1 frame(s) \([0-9.]*\) ms.*/\1/p' <<<"$log")
  cache=$(sed -n -e 's/^pipeline cache: .*(warm, \([0-9]*\) bytes)$/\1B/p' -e 's/^pipeline cache: .*(cold)$/cold/p' \
    -e 's/^pipeline cache: off.*/off/p' <<<"$log")
  echo "$frame $(((t1 - t0) / 1000000)) ${cache:-?}"
}
# SwiftShader needs its ICD named; the other devices keep the caller's loader settings.
with_icd() { if [ -n "$icd" ]; then VK_ICD_FILENAMES=$icd "$@"; else "$@"; fi; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {if (b > 0) printf "%.2f", a / b; else printf "nan"}'; }

{
  echo "Size $size, $runs fresh cache directories (runs: cold, prime, driver, warm, warm, driver); median first frame in ms (hm_render's frame loop), process wall time in ms in brackets."
  echo
  echo "| device | scene | cold (all caches empty) | driver cache only (--no-pipeline-cache) | warm (ours + driver's) | warm / cold | warm / driver only | our file (warm run) |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
} >"$out"
IFS=';' read -r -a device_list <<<"$devices"
for dev in "${device_list[@]}"; do
  icd=${VK_ICD_FILENAMES:-}
  [[ $dev == *SwiftShader* ]] && icd=$swiftshader_icd
  for scene in $scenes; do
    with_icd one_run "$work/ibl-warmup" "$dev" "$scene" >/dev/null # bakes the environment into HM_CACHE_DIR
    c_f=(); c_w=(); d_f=(); d_w=(); w_f=(); w_w=()
    for ((i = 0; i < runs; ++i)); do
      dir=$work/cache-$i
      rm -rf "$dir"
      read -r f w < <(with_icd one_run "$dir" "$dev" "$scene"); c_f+=("$f"); c_w+=("$w")
      with_icd one_run "$dir" "$dev" "$scene" --no-pipeline-cache >/dev/null
      read -r f w < <(with_icd one_run "$dir" "$dev" "$scene" --no-pipeline-cache); d_f+=("$f"); d_w+=("$w")
      read -r f w file < <(with_icd one_run "$dir" "$dev" "$scene"); w_f+=("$f"); w_w+=("$w")
      read -r f w file < <(with_icd one_run "$dir" "$dev" "$scene"); w_f+=("$f"); w_w+=("$w")
      read -r f w < <(with_icd one_run "$dir" "$dev" "$scene" --no-pipeline-cache); d_f+=("$f"); d_w+=("$w")
    done
    cf=$(printf '%s\n' "${c_f[@]}" | median); df=$(printf '%s\n' "${d_f[@]}" | median); wf=$(printf '%s\n' "${w_f[@]}" | median)
    cw=$(printf '%s\n' "${c_w[@]}" | median); dw=$(printf '%s\n' "${d_w[@]}" | median); ww=$(printf '%s\n' "${w_w[@]}" | median)
    echo "| $dev | $scene | $cf ($cw) | $df ($dw) | $wf ($ww) | $(ratio "$wf" "$cf") | $(ratio "$wf" "$df") | $file |" | tee -a "$out"
  done
done
