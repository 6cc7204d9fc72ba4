#!/usr/bin/env bash
# hm_parity (issue 21): two agreeing devices (lavapipe and llvmpipe, bit-identical) pass with a
# summary that says so; a deliberately impossible rule (no pixel may differ at all) on lavapipe
# against SwiftShader fails, exit 1, and the summary names the pair; a job list checks a corpus;
# a missing scene is an error naming the file; a stored device's images are read, not rendered. Usage: hm_parity_test.sh HM_PARITY OUT_DIR [swiftshader]
set -euo pipefail
parity=$1
out=$2
swiftshader=${3:-}
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. Agreeing devices: exit 0, each device's image, a heat map, both summaries.
"$parity" --devices vulkan,gl --size 64x40 --quality low --out "$out/agree" >"$out/agree.stdout" 2>"$out/agree.stderr" ||
  { cat "$out/agree.stderr"; fail "vulkan vs gl on the demo failed"; }
for f in vulkan/demo.png gl/demo.png diff/demo/vulkan-vs-gl.png summary.md summary.json; do
  [ -s "$out/agree/$f" ] || fail "no $f"
done
python3 - "$out/agree/summary.json" <<'PY' || fail "agreeing summary wrong"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["pass"] is True and s["failures"] == []
(job,) = s["jobs"]
(pair,) = job["pairs"]
assert (pair["a"], pair["b"]) == ("vulkan", "gl") and pair["pixels"] == 64 * 40, pair
# lavapipe and llvmpipe agree bit for bit (docs/testing.md).
assert pair["differing_pixels"] == 0 and pair["past_tolerance"] == 0 and pair["pass"] is True, pair
assert [d["device"].split(" | ")[0] for d in s["devices"]] == ["vulkan", "gl"], s["devices"]
PY
grep -q "All pairs keep the rule" "$out/agree/summary.md" || fail "summary.md does not say the pairs agree"

# 1b. A stored device (issue 33: lavapipe's images carried to a machine without lavapipe): the
# images of step 1's vulkan folder, read, not rendered, against llvmpipe: bit-identical; a stored
# folder without the job's image fails that job naming the file; a malformed word is a usage error.
"$parity" --devices gl,stored:lavapipe="$out/agree/vulkan" --size 64x40 --quality low --out "$out/stored" >/dev/null 2>"$out/stored.stderr" ||
  { cat "$out/stored.stderr"; fail "gl against the stored vulkan images failed"; }
[ ! -e "$out/stored/lavapipe" ] || fail "the stored device rendered into the output folder"
python3 - "$out/stored/summary.json" "$out/agree/vulkan" <<'PY' || fail "stored summary wrong"
import json, sys
s = json.load(open(sys.argv[1]))
(pair,) = s["jobs"][0]["pairs"]
assert s["pass"] and (pair["a"], pair["b"]) == ("gl", "lavapipe") and pair["differing_pixels"] == 0, pair
assert s["devices"][1]["device"].startswith("stored images of " + sys.argv[2]) and "llvmpipe" in s["devices"][1]["device"], s["devices"]
PY
set +e
"$parity" --devices gl,stored:empty="$out/stored" --size 64x40 --quality low --out "$out/stored-missing" >"$out/stored-missing.stdout" 2>&1; rc=$?
"$parity" --devices gl,stored:="$out" --out "$out/bad-stored" >/dev/null 2>"$out/bad-stored.stderr"; rc2=$?
set -e
[ "$rc" -eq 1 ] && grep -q "demo: empty: .*stored/demo.png not found" "$out/stored-missing.stdout" ||
  { cat "$out/stored-missing.stdout"; fail "a stored folder without the image: rc $rc"; }
[ "$rc2" -eq 2 ] && grep -q "write stored:NAME=DIR" "$out/bad-stored.stderr" || fail "stored: without a name: rc $rc2, $(cat "$out/bad-stored.stderr")"

# 2. A corpus through --jobs: two scenes, both agree; a job whose scene is missing fails alone.
tri=$(printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00' | base64 -w0)
cat > "$out/tri.gltf" <<JSON
{"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}
JSON
printf '{"id": "demo-normals", "debug_mode": "normals"}\n{"id": "tri", "scene": "%s"}\n' "$out/tri.gltf" > "$out/corpus.jsonl"
"$parity" --devices vulkan,gl --jobs "$out/corpus.jsonl" --size 48x32 --quality low --out "$out/corpus" >/dev/null 2>"$out/corpus.stderr" ||
  { cat "$out/corpus.stderr"; fail "the corpus failed"; }
python3 -c "
import json, sys
s = json.load(open('$out/corpus/summary.json'))
assert [j['id'] for j in s['jobs']] == ['demo-normals', 'tri'] and s['pass'], s
assert all(p['differing_pixels'] == 0 for j in s['jobs'] for p in j['pairs'])
" || fail "corpus summary wrong"
printf '{"id": "gone", "scene": "%s"}\n{"id": "tri", "scene": "%s"}\n' "$out/gone.glb" "$out/tri.gltf" > "$out/gone.jsonl"
set +e
"$parity" --devices vulkan,gl --jobs "$out/gone.jsonl" --size 32x32 --quality low --out "$out/gone" >"$out/gone.stdout" 2>&1; rc=$?
"$parity" "$out/missing.glb" --devices vulkan,gl --out "$out/missing" >"$out/missing.stdout" 2>"$out/missing.stderr"; rc2=$?
"$parity" --devices vulkan,metal --out "$out/bad" >/dev/null 2>"$out/bad.stderr"; rc3=$?
set -e
[ "$rc" -eq 1 ] || fail "a corpus with a missing scene exited $rc, expected 1"
grep -q "gone: vulkan: .*gone.glb: file not found" "$out/gone.stdout" || { cat "$out/gone.stdout"; fail "the missing scene's job is not named"; }
python3 -c "
import json
s = json.load(open('$out/gone/summary.json'))
assert not s['pass'] and s['jobs'][1]['pairs'][0]['pass'], s
" || fail "the good job of a corpus with a missing scene was not compared"
[ "$rc2" -eq 1 ] && grep -q "missing.glb: file not found" "$out/missing.stderr" || fail "missing scene: rc $rc2, $(cat "$out/missing.stderr")"
[ "$rc3" -eq 2 ] && grep -q "unknown device 'metal'" "$out/bad.stderr" || fail "unknown device: rc $rc3, $(cat "$out/bad.stderr")"

# 3. An impossible rule (no pixel may differ at all) between two independent implementations.
if [ -n "$swiftshader" ]; then
  set +e
  "$parity" --devices vulkan,vulkan-swiftshader --size 64x40 --quality low --tolerance 0 --max-percent 0 --out "$out/strict" \
    >"$out/strict.stdout" 2>"$out/strict.stderr"; rc=$?
  set -e
  [ "$rc" -eq 1 ] || { cat "$out/strict.stderr"; fail "an impossible tolerance exited $rc, expected 1"; }
  grep -q "demo: vulkan vs vulkan-swiftshader breaks the rule" "$out/strict/summary.md" || fail "summary.md does not name the failing pair"
  grep -q "demo: vulkan vs vulkan-swiftshader breaks the rule" "$out/strict.stdout" || fail "stdout does not name the failing pair"
  python3 -c "
import json
s = json.load(open('$out/strict/summary.json'))
p = s['jobs'][0]['pairs'][0]
assert not s['pass'] and not p['pass'] and p['past_tolerance'] == p['differing_pixels'] > 0, p
assert 'SwiftShader' in s['devices'][1]['device'], s['devices']
" || fail "strict summary wrong"
  [ -s "$out/strict/diff/demo/vulkan-vs-vulkan-swiftshader.png" ] || fail "no heat map for the failing pair"
fi
echo "hm_parity: all checks passed"
