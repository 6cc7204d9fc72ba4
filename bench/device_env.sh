# Sourced by the GPU-machine scripts (bench/run_device.sh, bench/gpu_reference.sh), from the
# repository root with .gl and .benchlib carried: unpacks the loader .debs, points the Vulkan and
# EGL loaders at the NVIDIA driver where it is, and puts the carried Debian libraries on the path.
OUT=${OUT:-$PWD/bench-out}
mkdir -p "$OUT"
for f in .gl/*.deb; do dpkg -x "$f" /; done
ldconfig
if [ -e /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
fi
export LD_LIBRARY_PATH=$PWD/.benchlib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
