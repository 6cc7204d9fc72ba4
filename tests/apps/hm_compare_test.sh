#!/usr/bin/env bash
# hm_compare (issue 33), its failure paths only (the comparison itself is a benchmark:
# bench/fidelity/run.sh): usage errors; a missing or malformed file ends with an error naming it
# before any browser starts; and the Sample Viewer driver, in a real headless Chromium, reports a
# file it cannot load by name, gives up on a file that hangs it within its limit, and leaves no
# browser process behind. Usage: hm_compare_test.sh HM_COMPARE DRIVER_DIR OUT_DIR
set -euo pipefail
compare=$1
driver=$2/sample_viewer.mjs
out=$3
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. Usage: no scene; an option hm_compare refuses.
set +e
"$compare" >"$out/u1.out" 2>"$out/u1.err"; rc=$?
[ $rc -eq 2 ] || fail "no scene: exit $rc, expected 2"
grep -q "name at least one glTF file" "$out/u1.err" || fail "no scene: $(cat "$out/u1.err")"
"$compare" x.gltf --debug-mode normals >"$out/u2.out" 2>"$out/u2.err"; rc=$?
[ $rc -eq 2 ] || fail "--debug-mode: exit $rc, expected 2"

# 2. A missing file and a malformed one: exit 1, each named, in the report too; no browser.
printf 'this is not json' > "$out/broken.gltf"
"$compare" "$out/missing.gltf" "$out/broken.gltf" --size 32x32 --out "$out/files" >"$out/f.out" 2>"$out/f.err"; rc=$?
set -e
[ $rc -eq 1 ] || fail "missing/broken: exit $rc, expected 1"
grep -q "missing.gltf: file not found" "$out/f.err" || fail "missing file not named: $(cat "$out/f.err")"
grep -q "broken.gltf" "$out/f.err" || fail "broken file not named: $(cat "$out/f.err")"
grep -q "missing.gltf" "$out/files/summary.md" || fail "summary.md does not name the missing file"
[ ! -s "$out/files/work/viewer.err" ] || fail "a browser was started for files Himalaya refused"

# 3. The driver in Chromium: a malformed file is named; a file that never finishes loading (a
# FIFO nobody writes) hits the 3 s load limit; the run ends with the browser gone.
if ! command -v node >/dev/null || [ ! -x "${HM_CHROMIUM:-/usr/bin/chromium}" ] || [ ! -d "$(dirname "$driver")/node_modules/puppeteer-core" ]; then
  echo "SKIP: the Sample Viewer driver needs node, chromium and apps/compare/node_modules (scripts/setup.sh)"
  exit 77
fi
mkfifo "$out/hang.gltf"
exec 9<>"$out/hang.gltf"  # a writer that never writes: the load waits forever
cam='{"camera_to_world":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,3,1],"yfov":0.8,"znear":0.1,"zfar":0}'
cat > "$out/jobs.json" <<JSON
{"width": 32, "height": 32, "chromium": "${HM_CHROMIUM:-/usr/bin/chromium}", "timeout_s": 120, "load_timeout_s": 3, "environment_timeout_s": 60,
 "jobs": [
  {"id": "broken", "model": "$out/broken.gltf", "environment": null, "ibl": false, "tonemap": "none", "environment_rotation": 90,
   "camera": $cam, "renders": [{"output": "$out/broken.png", "clear": [0, 0, 0]}]},
  {"id": "hang", "model": "$out/hang.gltf", "environment": null, "ibl": false, "tonemap": "none", "environment_rotation": 90,
   "camera": $cam, "renders": [{"output": "$out/hang.png", "clear": [0, 0, 0]}]}]}
JSON
start=$(date +%s)
set +e
node "$driver" "$out/jobs.json" >"$out/driver.out" 2>"$out/driver.err"; rc=$?
set -e
exec 9>&-
took=$(( $(date +%s) - start ))
[ $rc -eq 3 ] || { cat "$out/driver.err"; fail "driver: exit $rc, expected 3 (a job hung)"; }
python3 - "$out/driver.out" "$out" <<'PY' || { cat "$out/driver.err"; fail "driver records wrong"; }
import json, sys
recs = {r["id"]: r for r in map(json.loads, open(sys.argv[1]))}
assert recs["broken"]["status"] == "error" and sys.argv[2] + "/broken.gltf" in recs["broken"]["error"], recs["broken"]
assert recs["hang"]["status"] == "error" and "no answer within 3 s" in recs["hang"]["error"], recs["hang"]
assert recs["hang"]["error"].startswith(sys.argv[2] + "/hang.gltf"), recs["hang"]
PY
[ $took -lt 100 ] || fail "driver took $took s for a 3 s load limit"
pid=$(sed -n 's/.*browser pid \([0-9]*\).*/\1/p' "$out/driver.err" | head -1)
[ -n "$pid" ] || fail "driver did not report its browser"
if kill -0 "$pid" 2>/dev/null; then fail "the browser (pid $pid) is still running after the driver ended"; fi
[ ! -e "$out/hang.png" ] && [ ! -e "$out/broken.png" ] || fail "an image was written for a failed job"
echo "hm_compare failure paths: ok (driver ${took} s)"
