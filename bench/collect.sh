#!/bin/bash
# Copies hm_bench, hm_sweep, hm_conformance, hm_renderer_tests and hm_render from BUILD_DIR into .benchbin/ and the
# Debian shared libraries they link that the GPU machine lacks into .benchlib/ (both gitignored),
# for the device tool's `carry`. Loader and base libraries (libc, libstdc++, libvulkan, libEGL,
# libGLdispatch, libz) are left out: the GPU machine has them (loaders: .gl/*.deb).
set -eu
build=${1:-build-bench}
rm -rf .benchbin .benchlib
mkdir -p .benchbin .benchlib
for b in bench/hm_bench bench/hm_sweep tests/hm_conformance tests/hm_renderer_tests apps/hm_render; do
  [ -f "$build/$b" ] && cp "$build/$b" .benchbin/ && strip .benchbin/$(basename $b)
done
skip='^(linux-vdso|libc\.|libm\.|libdl\.|libpthread\.|librt\.|libstdc\+\+|libgcc_s|ld-linux|libvulkan|libEGL|libGL|libGLdispatch|libGLX|libOpenGL|libz\.)'
for b in .benchbin/*; do
  ldd "$b" | awk '$3 ~ /^\// {print $1, $3}' | while read name path; do
    echo "$name" | grep -Eq "$skip" || cp -L "$path" .benchlib/"$name"
  done
done
du -sh .benchbin .benchlib
ls .benchlib
