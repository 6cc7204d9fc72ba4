#!/usr/bin/env bash
# Regenerates the stored reference images (tests/reference/*.png, issue 19) from lavapipe (the
# "vulkan" registrations, HM_UPDATE_REFERENCES=1), then runs the same tests on every other
# backend against them. References are regression baselines, not truths: a reviewer looks at
# every changed image (git diff, or the PNGs themselves) before it is committed; docs/testing.md
# has the rule and the tolerances (tests/reference/tolerances.txt, edited by hand).
#
#   scripts/update_references.sh           every reference; PNGs that no test writes any more go
#   scripts/update_references.sh REGEX     only the ctest tests whose name matches REGEX
#
# HM_BUILD_DIR: the configured build (default build/), built first.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${HM_BUILD_DIR:-build}
regex=${1:-}
jobs=${HM_BUILD_JOBS:-$(nproc)}
cmake --build "$build" -j "$jobs"

written="$build/test-output/references-written.txt"
rm -f "$written"
# Everything: start from no PNG, so a reference that no test writes any more does not stay.
[ -n "$regex" ] || rm -f tests/reference/*.png
echo "== writing references on lavapipe (vulkan)"
HM_UPDATE_REFERENCES=1 ctest --test-dir "$build" -L '^vulkan$' ${regex:+-R "$regex"} -j "$jobs" --output-on-failure

# Each test case runs in its own process: two cases writing one name is caught here.
dups=$(sort -u "$written" | cut -f1 | sort | uniq -d)
if [ -n "$dups" ]; then
  echo "update_references: these names are written by more than one test case (give each image its own name):" >&2
  for n in $dups; do grep -P "^$n\t" "$written" | sort -u >&2; done
  exit 1
fi

echo "== checking them on the other backends"
ctest --test-dir "$build" -LE '^vulkan$' ${regex:+-R "$regex"} -j "$jobs" --output-on-failure

echo "== $(cut -f1 "$written" | sort -u | wc -l) references written; changed files (look at each before committing):"
git status --short -- tests/reference
echo "total size of tests/reference/*.png: $(cat tests/reference/*.png | wc -c) bytes"
