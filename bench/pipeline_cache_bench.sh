#!/bin/bash
# Issue 29: the first frame of a one-shot hm_render with a cold pipeline cache (empty directory)
# against a warm one (the file the cold run left), per scene and device. Each run is a fresh
# process; the figure is hm_render's own "N frame(s) X ms" (the frame loop: pipeline creation
# plus the first frame's draws), and the process's wall time beside it.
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
export HM_CACHE_DIR=$work/ibl  # environment bakes cached apart (they would otherwise differ between the first run and the rest)

median() { sort -n | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
# one_run DIR DEVICE SCENE: prints "frame_ms wall_ms cache_line"
one_run() {
  local dir=$1 dev=$2 scene=$3 t0 t1 log
  t0=$(date +%s%N)
  # shellcheck disable=SC2086
  log=$(XDG_CACHE_HOME=$dir "$render" $dev --scene "$scene" --size "$size" -o "$work/out.png" 2>&1) || { echo "FAILED: $log" >&2; echo "nan nan"; return; }
  t1=$(date +%s%N)
  local frame
  frame=$(sed -n 's/.*1 frame(s) \([0-9.]*\) ms.*/\1/p' <<<"$log")
  echo "$frame $(( (t1 - t0) / 1000000 ))"
  grep "^pipeline cache:" <<<"$log" >"$work/cache-line"
}

{
  echo "| device | scene | cold first frame (ms) | warm first frame (ms) | warm / cold | cold process (ms) | warm process (ms) | cache file |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
} >"$out"
IFS=';' read -r -a device_list <<<"$devices"
for dev in "${device_list[@]}"; do
  env_icd=""
  [[ $dev == *SwiftShader* ]] && env_icd=$swiftshader_icd
  for scene in $scenes; do
    cold_f=(); cold_w=(); warm_f=(); warm_w=()
    for ((i = 0; i < runs; ++i)); do
      dir=$work/cache-$i
      rm -rf "$dir"
      read -r f w < <(VK_ICD_FILENAMES=${env_icd:-${VK_ICD_FILENAMES:-}} one_run "$dir" "$dev" "$scene")
      cold_f+=("$f"); cold_w+=("$w")
      read -r f w < <(VK_ICD_FILENAMES=${env_icd:-${VK_ICD_FILENAMES:-}} one_run "$dir" "$dev" "$scene")
      warm_f+=("$f"); warm_w+=("$w")
      line=$(cat "$work/cache-line" 2>/dev/null)
    done
    cf=$(printf '%s\n' "${cold_f[@]}" | median); wf=$(printf '%s\n' "${warm_f[@]}" | median)
    cw=$(printf '%s\n' "${cold_w[@]}" | median); ww=$(printf '%s\n' "${warm_w[@]}" | median)
    ratio=$(awk -v c="$cf" -v w="$wf" 'BEGIN {printf (c > 0 ? "%.2f" : "nan"), w / c}')
    bytes=$(sed -n 's/.*warm, \([0-9]*\) bytes.*/\1 bytes/p' <<<"$line")
    echo "| $dev | $scene | $cf | $wf | $ratio | $cw | $ww | ${bytes:-${line#pipeline cache: }} |" | tee -a "$out"
  done
done
