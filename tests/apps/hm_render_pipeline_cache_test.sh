#!/usr/bin/env bash
# hm_render's on-disk pipeline cache (issue 29, docs/pipeline-cache.md), on lavapipe and on
# llvmpipe GL: the cache file goes to $XDG_CACHE_HOME/himalaya, else $HOME/.cache/himalaya; a
# warm run writes the image of a cold one; --no-pipeline-cache writes nothing; an unwritable
# directory is a warning, never a failure; a damaged file is a warning and is replaced; two
# concurrent runs leave a file a third run loads; a GL driver without binary formats is off.
# Usage: hm_render_pipeline_cache_test.sh HM_RENDER OUT_DIR
set -euo pipefail
render=$1
out=$2
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
export HM_CACHE_DIR=$out/ibl  # the environment bakes' cache, kept apart from the pipeline cache

# The help is read whole before grep looks at it: under pipefail, "grep -q" closing the pipe
# early would kill hm_render with SIGPIPE and fail the pipeline though the text is there.
help=$("$render" --help)
grep -q -- "--no-pipeline-cache" <<<"$help" || fail "--help does not mention --no-pipeline-cache"

# Files of ours under a directory (Mesa keeps its own shader cache in XDG_CACHE_HOME too).
files_in() { find "$1" -path '*himalaya*' -type f 2>/dev/null | wc -l; }
for backend in "vulkan" "gl --gl-context osmesa"; do
  tag=${backend%% *}
  dir=$out/$tag
  mkdir -p "$dir/home"
  run() { # run NAME ARGS...: stdout and stderr in $dir/NAME.{out,err}
    local name=$1; shift
    # shellcheck disable=SC2086
    "$render" --backend $backend --scene demo --size 96x64 -o "$dir/$name.png" "$@" >"$dir/$name.out" 2>"$dir/$name.err" ||
      { cat "$dir/$name.err" >&2; fail "$tag: hm_render $name failed"; }
  }

  # 1. --no-pipeline-cache: nothing in XDG_CACHE_HOME nor in HOME.
  HOME=$dir/home XDG_CACHE_HOME=$dir/xdg run off --no-pipeline-cache
  [ "$(files_in "$dir/xdg")" = 0 ] && [ "$(files_in "$dir/home")" = 0 ] || fail "$tag: --no-pipeline-cache wrote $(find "$dir/xdg" "$dir/home" -path '*himalaya*' -type f)"
  grep -q "^pipeline cache: off" "$dir/off.out" || fail "$tag: --no-pipeline-cache not reported as off: $(grep 'pipeline cache' "$dir/off.out")"

  # 2. Cold, then warm, in XDG_CACHE_HOME/himalaya: the same image.
  HOME=$dir/home XDG_CACHE_HOME=$dir/xdg run cold
  grep -q "^pipeline cache: $dir/xdg/himalaya/.*(cold)" "$dir/cold.out" || fail "$tag: cold run: $(grep 'pipeline cache' "$dir/cold.out")"
  [ "$(find "$dir/xdg/himalaya" -name '*.hmpc' | wc -l)" = 1 ] || fail "$tag: expected one cache file, found: $(ls -la "$dir/xdg/himalaya")"
  [ "$(files_in "$dir/home")" = 0 ] || fail "$tag: with XDG_CACHE_HOME set, HOME got $(find "$dir/home" -path '*himalaya*' -type f)"
  HOME=$dir/home XDG_CACHE_HOME=$dir/xdg run warm
  grep -q "^pipeline cache: $dir/xdg/himalaya/.*(warm" "$dir/warm.out" || fail "$tag: warm run: $(grep 'pipeline cache' "$dir/warm.out")"
  ! grep -qi "pipeline cache" "$dir/warm.err" || fail "$tag: warm run warned: $(cat "$dir/warm.err")"
  cmp -s "$dir/cold.png" "$dir/warm.png" || fail "$tag: the warm run's image differs from the cold run's"
  cmp -s "$dir/off.png" "$dir/warm.png" || fail "$tag: the cached image differs from the uncached one"

  # 3. No XDG_CACHE_HOME: $HOME/.cache/himalaya.
  (unset XDG_CACHE_HOME; HOME=$dir/home run home)
  [ "$(find "$dir/home/.cache/himalaya" -name '*.hmpc' 2>/dev/null | wc -l)" = 1 ] || fail "$tag: no cache file in \$HOME/.cache/himalaya"

  # 4. An unwritable cache directory (under a regular file): a warning, the image still written.
  echo x >"$dir/not-a-dir"
  HOME=$dir/home XDG_CACHE_HOME=$dir/not-a-dir run unwritable
  grep -q "warning: .*pipeline cache: cannot create the directory $dir/not-a-dir/himalaya" "$dir/unwritable.err" ||
    fail "$tag: no warning for the unwritable directory: $(cat "$dir/unwritable.err")"
  cmp -s "$dir/off.png" "$dir/unwritable.png" || fail "$tag: the image differs when the cache cannot be written"

  # 5. A damaged file: a warning naming it, the right image, and the file replaced.
  file=$(find "$dir/xdg/himalaya" -name '*.hmpc')
  head -c 100 "$file" >"$dir/short" && mv "$dir/short" "$file"
  HOME=$dir/home XDG_CACHE_HOME=$dir/xdg run damaged
  grep -q "^hm_render: warning: .*pipeline cache: $file: truncated" "$dir/damaged.err" || fail "$tag: no warning naming the truncated file: $(cat "$dir/damaged.err")"
  cmp -s "$dir/off.png" "$dir/damaged.png" || fail "$tag: the image differs after a damaged cache"
  HOME=$dir/home XDG_CACHE_HOME=$dir/xdg run repaired
  grep -q "(warm" "$dir/repaired.out" || fail "$tag: the damaged file was not replaced: $(grep 'pipeline cache' "$dir/repaired.out")"

  # 6. Two runs at once into an empty cache, then a third loads what they left, without a warning.
  HOME=$dir/home XDG_CACHE_HOME=$dir/race run race1 & p1=$!
  HOME=$dir/home XDG_CACHE_HOME=$dir/race run race2 & p2=$!
  wait $p1 || fail "$tag: the first concurrent run failed"
  wait $p2 || fail "$tag: the second concurrent run failed"
  [ "$(files_in "$dir/race")" = 1 ] || fail "$tag: concurrent runs left $(find "$dir/race" -path '*himalaya*' -type f)"
  HOME=$dir/home XDG_CACHE_HOME=$dir/race run race3
  grep -q "(warm" "$dir/race3.out" || fail "$tag: after concurrent runs: $(grep 'pipeline cache' "$dir/race3.out")"
  ! grep -qi "pipeline cache" "$dir/race3.err" || fail "$tag: after concurrent runs: $(cat "$dir/race3.err")"
done

# 7. A GL driver that offers no program binary format (Mesa with its own cache disabled): the
#    cache says it is off and why, and writes nothing.
MESA_SHADER_CACHE_DISABLE=true XDG_CACHE_HOME=$out/noformats "$render" --backend gl --scene demo --size 96x64 -o "$out/noformats.png" \
  >"$out/noformats.out" 2>"$out/noformats.err" || { cat "$out/noformats.err" >&2; fail "gl without binary formats: hm_render failed"; }
grep -q "^pipeline cache: off: this GL driver offers no program binary format" "$out/noformats.out" ||
  fail "gl without binary formats: $(grep 'pipeline cache' "$out/noformats.out")"
[ "$(files_in "$out/noformats")" = 0 ] || fail "gl without binary formats: wrote $(find "$out/noformats" -path '*himalaya*' -type f)"
echo "hm_render pipeline cache: all checks passed"
