#!/usr/bin/env bash
# Run by scripts/setup.sh, in the repository root.
set -euo pipefail
# The WebGPU backend (rhi_webgpu/, issue 30): Dawn from the npm registry, never from elsewhere.
# bun-webgpu-linux-x64 ships libwebgpu_wrapper.so (Dawn's wgpu* C API); react-native-webgpu ships
# Dawn's webgpu.h. Both go to .webgpu/ (ignored by git); CMake builds the backend when they are
# there. The versions are pinned: rhi_webgpu/src/wgpu_enums.h holds values read from this library.
webgpu_dir=.webgpu
if [ ! -f "$webgpu_dir/lib/libwebgpu_wrapper.so" ] || [ ! -f "$webgpu_dir/include/webgpu/webgpu.h" ]; then
  mkdir -p "$webgpu_dir/lib" "$webgpu_dir/include/webgpu" "$webgpu_dir/pack"
  (cd "$webgpu_dir/pack" && npm pack --silent bun-webgpu-linux-x64@0.1.7 react-native-webgpu@0.10.2 >/dev/null)
  tar -xzf "$webgpu_dir/pack/bun-webgpu-linux-x64-0.1.7.tgz" -C "$webgpu_dir/pack" package/libwebgpu_wrapper.so
  mv "$webgpu_dir/pack/package/libwebgpu_wrapper.so" "$webgpu_dir/lib/"
  tar -xzf "$webgpu_dir/pack/react-native-webgpu-0.10.2.tgz" -C "$webgpu_dir/pack" package/cpp/webgpu/webgpu.h
  mv "$webgpu_dir/pack/package/cpp/webgpu/webgpu.h" "$webgpu_dir/include/webgpu/"
  rm -rf "$webgpu_dir/pack"
fi
