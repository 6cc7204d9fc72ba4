# Sourced by the GPU-machine scripts (bench/run_device.sh, bench/gpu_reference.sh), from the
# repository root with .gl and .benchlib carried: unpacks the loader .debs, points the Vulkan and
# EGL loaders at the NVIDIA driver where it is, puts the carried Debian libraries on the path and
# the carried Khronos validation layer on VK_LAYER_PATH.
OUT=${OUT:-$PWD/bench-out}
mkdir -p "$OUT"
for f in .gl/*.deb; do dpkg -x "$f" /; done
ldconfig
if [ -e /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
fi
export LD_LIBRARY_PATH=$PWD/.benchlib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
# bench/collect.sh gzips the binaries for the carry.
for f in .benchbin/*.gz; do
  [ -e "$f" ] || continue
  gzip -dc "$f" > "${f%.gz}" && chmod +x "${f%.gz}" && rm -f "$f"
done
# The Khronos validation layer carried by bench/collect.sh: the suite's devices need it.
if [ -f .benchlib/vklayer/libVkLayer_khronos_validation.so.gz ]; then
  HM_VK_LAYER=${HM_VK_LAYER:-/tmp/hm-vklayer}
  mkdir -p "$HM_VK_LAYER"
  gzip -dc .benchlib/vklayer/libVkLayer_khronos_validation.so.gz > "$HM_VK_LAYER/libVkLayer_khronos_validation.so"
  cp .benchlib/vklayer/VkLayer_khronos_validation.json "$HM_VK_LAYER/"
  export VK_LAYER_PATH=$HM_VK_LAYER
  echo "device_env: Khronos validation layer from .benchlib/vklayer in VK_LAYER_PATH=$VK_LAYER_PATH"
else
  echo "device_env: no .benchlib/vklayer (run bench/collect.sh): the parity stage will fail without the layer" >&2
fi
# SwiftShader's Vulkan driver carried by bench/collect.sh (the parity stage's third implementation):
# an ICD manifest of its own, named to hm_parity through HM_SWIFTSHADER_ICD.
if [ -f .benchlib/swiftshader/libvk_swiftshader.so.gz ]; then
  mkdir -p /tmp/hm-swiftshader
  gzip -dc .benchlib/swiftshader/libvk_swiftshader.so.gz > /tmp/hm-swiftshader/libvk_swiftshader.so
  printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "/tmp/hm-swiftshader/libvk_swiftshader.so", "api_version": "1.0.5"}}\n' \
    > /tmp/hm-swiftshader/vk_swiftshader_icd.json
  export HM_SWIFTSHADER_ICD=/tmp/hm-swiftshader/vk_swiftshader_icd.json
fi
# Dawn (the WebGPU backend's library) carried by bench/collect.sh.
if [ -f .benchlib/libwebgpu_wrapper.so.gz ]; then
  gzip -dc .benchlib/libwebgpu_wrapper.so.gz > /tmp/libwebgpu_wrapper.so
  export HM_WEBGPU_LIBRARY=/tmp/libwebgpu_wrapper.so
fi
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/hm-xdg-runtime}
mkdir -p "$XDG_RUNTIME_DIR"
# Debian's perf carried by bench/collect.sh (HM_PERF=1), for run_device.sh's glprofile stage: its
# libraries stay off LD_LIBRARY_PATH, so nothing else loads them.
if [ -f .benchlib/perf/perf.tar.gz ]; then
  mkdir -p /tmp/hm-perf && tar -C /tmp/hm-perf -xzf .benchlib/perf/perf.tar.gz
  export HM_PERF="env LD_LIBRARY_PATH=/tmp/hm-perf/lib:$LD_LIBRARY_PATH /tmp/hm-perf/perf"
fi
