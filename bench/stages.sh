# Sourced by bench/collect.sh (here) and bench/run_device.sh (on the GPU machine): the stages of
# run_device.sh and the binaries of .benchbin each one runs, so that collect.sh carries only
# those of the stages a call names (the device tool carries at most 64 MiB) and run_device.sh
# says which stage it cannot run instead of failing inside it.

# The stages HM_STAGES names, with its two shorthands expanded; " a b " (spaces either side).
hm_stages() {
  local s=" ${1:-bench release throughput pathtrace parity bindless webgpu sweep pcache instances} "
  [ "$s" = " issue34 " ] && s=" release materials pathtrace parity glmath "
  [ "$s" = " issue31 " ] && s=" instances bindless "
  echo "$s"
}

# The binaries a stage runs. hm_bench_release stands for the release benchmark, which
# run_device.sh replaces by hm_bench where collect.sh had no HM_RELEASE_BUILD.
hm_stage_binaries() {
  case $1 in
    bench | throughput) echo hm_bench ;;
    release | materials | glprofile | binding) echo hm_bench_release ;;
    instances) echo hm_bench_release hm_render ;;
    pathtrace | pcache) echo hm_render ;;
    parity) echo hm_conformance hm_renderer_tests hm_parity ;;
    bindless) echo hm_culling_tests hm_conformance hm_render ;;
    glmath) echo hm_renderer_tests ;;
    webgpu) echo hm_bench hm_conformance hm_renderer_tests ;;
    sweep) echo hm_sweep ;;
  esac
}
