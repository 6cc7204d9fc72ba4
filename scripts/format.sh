#!/usr/bin/env bash
# Formats every tracked C++ file with .clang-format (clang-format 14, Debian's `clang-format`).
# `scripts/format.sh --check` changes nothing and fails, listing the files, if any would change
# (the ctest case "format: every C++ file follows .clang-format" runs it).
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.h' 2>/dev/null || find apps bench renderer rhi rhi_* tests -name '*.cpp' -o -name '*.h')
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
  done
  if [ ${#bad[@]} -gt 0 ]; then
    printf 'not formatted (run scripts/format.sh): %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "${#files[@]} files follow .clang-format"
else
  clang-format -i "${files[@]}"
fi
