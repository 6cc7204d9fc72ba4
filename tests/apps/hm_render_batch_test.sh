#!/usr/bin/env bash
# hm_render --jobs (issue 21): a job list renders in one process; each job's image is the image
# a fresh hm_render process makes from the same options (byte for byte); the manifest has one
# record a job with checksums that match the files; a bad job (missing scene, unwritable output)
# fails alone; malformed lines are errors naming the file and line; the exit status says whether
# all succeeded; scenes stay warm and a small cache evicts. Usage: hm_render_batch_test.sh HM_RENDER OUT_DIR
# Issue 29: overlapped jobs (the default) give the files and manifest of --no-overlap; SIGINT stops
# between jobs (exit 130) leaving only complete, recorded outputs.
set -euo pipefail
render=$1
out=$2
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }

# A one-triangle glTF (a second scene besides the demo).
tri=$(printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00' | base64 -w0)
cat > "$out/tri.gltf" <<JSON
{"asset":{"version":"2.0"},
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
 "nodes":[{"mesh":0}], "scenes":[{"nodes":[0]}],"scene":0}
JSON
touch "$out/not-a-dir"

cat > "$out/jobs.jsonl" <<JSON
{"id": "demo", "size": [64, 40], "output": "$out/demo.png"}
{"id": "normals", "size": "48x32", "debug_mode": "normals", "camera": 0, "output": "$out/normals.png", "exr": "$out/normals.exr"}
{"id": "missing", "scene": "$out/missing.glb", "output": "$out/missing.png"}

{"id": "tri", "scene": "$out/tri.gltf", "size": [40, 40], "exposure": 2, "no_shadows": true, "output": "$out/tri.png"}
{"size": [64, 40], "output": "$out/broken.png"
{"id": "typo", "sise": [64, 40], "output": "$out/typo.png"}
{"id": "device", "backend": "gl", "output": "$out/device.png"}
{"id": "unwritable", "size": [32, 32], "output": "$out/not-a-dir/x.png", "exr": "$out/unwritable.exr"}
{"id": "demo-again", "size": [64, 40], "exposure": 0.5, "output": "$out/demo-again.png"}
{"id": "binding", "binding": "bindless", "output": "$out/binding.png"}
JSON
set +e
# --binding is the process's (the warm renderer's), as the device is: a job that names it is refused.
"$render" --jobs "$out/jobs.jsonl" --quality low --binding groups >"$out/batch.stdout" 2>"$out/batch.stderr"
rc=$?
set -e
[ "$rc" -eq 1 ] || { cat "$out/batch.stderr"; fail "a batch with failing jobs exited $rc, expected 1"; }
manifest="$out/jobs.manifest.jsonl"
[ -s "$manifest" ] || fail "no manifest at $manifest"

# The manifest: one record a non-blank line, statuses, errors naming the file and line.
python3 - "$manifest" "$out" <<'PY' || fail "manifest check failed"
import json, sys
manifest, out = sys.argv[1], sys.argv[2]
recs = {}
for line in open(manifest):
    r = json.loads(line)
    recs[r["id"]] = r
want = {"demo": "ok", "normals": "ok", "missing": "failed", "tri": "ok", "job-6": "invalid", "typo": "invalid",
        "device": "invalid", "unwritable": "failed", "demo-again": "ok", "binding": "invalid"}
assert {k: r["status"] for k, r in recs.items()} == want, {k: r["status"] for k, r in recs.items()}
jobs = out + "/jobs.jsonl"
assert recs["job-6"]["error"].startswith(jobs + ":6: not valid JSON"), recs["job-6"]["error"]
assert recs["typo"]["error"] == jobs + ":7: unknown option '--sise'", recs["typo"]["error"]
assert recs["device"]["error"].startswith(jobs + ":8: \"backend\" is fixed for the whole process"), recs["device"]["error"]
assert recs["binding"]["error"].startswith(jobs + ":11: \"binding\" is fixed for the whole process (give --binding"), recs["binding"]["error"]
assert "missing.glb" in recs["missing"]["error"], recs["missing"]["error"]
assert "not-a-dir" in recs["unwritable"]["error"], recs["unwritable"]["error"]
assert recs["unwritable"]["outputs"] == []
# Checksums of what was written (FNV-1a 64, computed here independently).
def fnv(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h
for k in ("demo", "normals", "tri", "demo-again"):
    outs = recs[k]["outputs"]
    assert len(outs) == (2 if k == "normals" else 1), outs
    for o in outs:
        data = open(o["path"], "rb").read()
        assert o["bytes"] == len(data) and o["fnv1a64"] == fnv(data), (k, o)
assert recs["normals"]["size"] == [48, 32]
# The demo stayed resident for the jobs after the first; the first was loaded.
assert not recs["demo"]["scene_cached"] and recs["normals"]["scene_cached"] and recs["demo-again"]["scene_cached"]
assert not recs["tri"]["scene_cached"]
PY
grep -q "jobs.jsonl:6: not valid JSON" "$out/batch.stderr" || fail "malformed line not reported on stderr"
grep -qE "^\[[0-9]+/10\] demo-again: ok" "$out/batch.stderr" || { cat "$out/batch.stderr"; fail "no progress line for demo-again"; }
grep -q "batch: 4 of 10 jobs succeeded" "$out/batch.stderr" || fail "no batch summary"
# A failed job leaves nothing behind: not its outputs, not a temporary.
[ ! -e "$out/unwritable.exr" ] && [ ! -e "$out/missing.png" ] || fail "a failed job left an output"
[ -z "$(find "$out" -name '*.tmp*' -o -name '.*hm*')" ] || fail "temporaries left: $(find "$out" -name '*.tmp*' -o -name '.*hm*')"

# Each batch image is the image of a fresh process with the same options (warm caches change nothing).
"$render" --quality low --size 64x40 --output "$out/single-demo.png" >/dev/null
"$render" --quality low --size 48x32 --debug-mode normals --camera 0 --output "$out/single-normals.png" >/dev/null
"$render" --quality low --scene "$out/tri.gltf" --size 40x40 --exposure 2 --no-shadows --output "$out/single-tri.png" >/dev/null
"$render" --quality low --size 64x40 --exposure 0.5 --output "$out/single-demo-again.png" >/dev/null
for k in demo normals tri demo-again; do
  cmp -s "$out/$k.png" "$out/single-$k.png" || fail "batch image $k differs from the single-process image"
done

# An all-good batch exits 0; a 1 MiB cache holds one scene, so alternating scenes are evicted
# and loaded again, and the images stay the same.
cat > "$out/good.jsonl" <<JSON
{"id": "d1", "size": [64, 40], "output": "$out/d1.png"}
{"id": "t1", "scene": "$out/tri.gltf", "size": [40, 40], "exposure": 2, "no_shadows": true, "output": "$out/t1.png"}
{"id": "d2", "size": [64, 40], "output": "$out/d2.png"}
JSON
"$render" --jobs "$out/good.jsonl" --quality low --cache-mib 1 --manifest "$out/small-cache.jsonl" >/dev/null 2>"$out/good.stderr" ||
  { cat "$out/good.stderr"; fail "an all-good batch failed"; }
grep -c '"status":"ok"' "$out/small-cache.jsonl" | grep -qx 3 || fail "small-cache manifest does not hold 3 ok records"
! grep -q '"scene_cached":true' "$out/small-cache.jsonl" || fail "a 1 MiB cache kept the demo scene warm"
grep -q "evicted" "$out/good.stderr" && grep -qE "resident scenes 1 .* 2 evicted" "$out/good.stderr" || { cat "$out/good.stderr"; fail "evictions not reported"; }
cmp -s "$out/d2.png" "$out/single-demo.png" && cmp -s "$out/t1.png" "$out/single-tri.png" || fail "images after eviction differ"
"$render" --jobs "$out/good.jsonl" --quality low --manifest "$out/big-cache.jsonl" >/dev/null 2>&1 || fail "default-cache batch failed"
[ "$(grep -c '"scene_cached":true' "$out/big-cache.jsonl")" -eq 1 ] || fail "the default cache did not keep the demo warm for d2"

# What load_scene adds to a model (--lights, the pose of --animation / --time) is part of its cache
# key: a job that differs from the one before only there is not the warm model of that one.
cat > "$out/model.jsonl" <<JSON
{"id": "plain", "size": [64, 40], "output": "$out/plain.png"}
{"id": "lit", "size": [64, 40], "lights": 16, "output": "$out/lit.png"}
{"id": "rest", "scene": "skinned:2", "size": [48, 32], "output": "$out/rest.png"}
{"id": "posed", "scene": "skinned:2", "size": [48, 32], "animation": 0, "time": 0.5, "output": "$out/posed.png"}
JSON
"$render" --jobs "$out/model.jsonl" --quality low --manifest "$out/model.manifest.jsonl" >/dev/null 2>"$out/model.stderr" ||
  { cat "$out/model.stderr"; fail "the model-key batch failed"; }
"$render" --quality low --size 64x40 --lights 16 --output "$out/single-lit.png" >/dev/null 2>&1
"$render" --quality low --scene skinned:2 --size 48x32 --animation 0 --time 0.5 --output "$out/single-posed.png" >/dev/null 2>&1
cmp -s "$out/plain.png" "$out/single-demo.png" || fail "batch image plain differs from the single-process image"
cmp -s "$out/lit.png" "$out/single-lit.png" || fail "a job with --lights 16 after one without got the first job's model"
cmp -s "$out/posed.png" "$out/single-posed.png" || fail "a job with --time 0.5 after the rest pose got the rest pose's model"
! cmp -s "$out/rest.png" "$out/posed.png" || fail "the skinned scene's animation 0 at 0.5 s looks like its rest pose: the check above proves nothing"

# Environments: two scenes under one sky share one bake (baked once, found warm for the
# second scene); the images equal fresh processes'. Bakes are cached on disk too: a private
# cache directory, so the first batch job really bakes.
python3 - "$out/sky.hdr" <<'PY'
import math, sys
w, h = 32, 16
def rgbe(c):
    mant, e = math.frexp(max(c))
    s = mant * 256.0 / max(c)
    return bytes([int(c[0] * s), int(c[1] * s), int(c[2] * s), e + 128])
rows = b"".join(rgbe((0.2 + 0.8 * y / h, 0.5, 0.9 - 0.5 * y / h)) * w for y in range(h))
open(sys.argv[1], "wb").write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w) + rows)
PY
cat > "$out/env.jsonl" <<JSON
{"id": "e1", "size": [48, 32], "env": "$out/sky.hdr", "output": "$out/e1.png"}
{"id": "e2", "scene": "$out/tri.gltf", "size": [40, 40], "env": "$out/sky.hdr", "output": "$out/e2.png"}
JSON
export HM_CACHE_DIR="$out/ibl-cache"
"$render" --jobs "$out/env.jsonl" --quality low >/dev/null 2>"$out/env.stderr" || { cat "$out/env.stderr"; fail "the environment batch failed"; }
[ "$(grep -c "\[ibl bake\]" "$out/env.stderr")" -ge 1 ] || { cat "$out/env.stderr"; fail "the first environment job did not bake"; }
grep -qE "environment bakes 1 \([0-9.]+ MiB, 1 hits\)" "$out/env.stderr" || { cat "$out/env.stderr"; fail "the second scene did not reuse the bake"; }
"$render" --quality low --size 48x32 --env "$out/sky.hdr" --output "$out/single-e1.png" >/dev/null 2>&1
"$render" --quality low --scene "$out/tri.gltf" --size 40x40 --env "$out/sky.hdr" --output "$out/single-e2.png" >/dev/null 2>&1
cmp -s "$out/e1.png" "$out/single-e1.png" && cmp -s "$out/e2.png" "$out/single-e2.png" || fail "environment batch images differ from single runs"
unset HM_CACHE_DIR

# Overlap (issue 29): by default a job's wait, readback, encoding and write run while the next
# job renders. Alternating scenes and sizes (the renderer's targets are remade while a frame is
# in flight), an EXR job, a failing job, several frames and 1 or 3 frames in flight: the files,
# statuses, checksums and order equal --no-overlap's, and the first image equals a fresh process's.
mkdir -p "$out/ov" "$out/seq"
cat > "$out/ov.jsonl" <<JSON
{"id": "m1", "size": [64, 40], "output": "$out/ov/m1.png"}
{"id": "m2", "scene": "$out/tri.gltf", "size": [40, 40], "exposure": 2, "no_shadows": true, "output": "$out/ov/m2.png"}
{"id": "m3", "size": [48, 32], "debug_mode": "normals", "camera": 0, "exr": "$out/ov/m3.exr", "output": "$out/ov/m3.png"}
{"id": "m4", "size": [32, 32], "output": "$out/not-a-dir/m4.png"}
{"id": "m5", "size": [64, 40], "exposure": 0.5, "frames": 3, "frames_in_flight": 3, "output": "$out/ov/m5.png"}
{"id": "m6", "scene": "$out/tri.gltf", "size": [40, 40], "frames_in_flight": 1, "output": "$out/ov/m6.png"}
{"id": "m7", "size": [56, 56], "output": "$out/ov/m7.png"}
JSON
sed "s#$out/ov/#$out/seq/#g" "$out/ov.jsonl" > "$out/seq.jsonl"
set +e
"$render" --jobs "$out/ov.jsonl" --quality low >/dev/null 2>"$out/ov.stderr"; rc_ov=$?
"$render" --jobs "$out/seq.jsonl" --quality low --no-overlap >/dev/null 2>"$out/seq.stderr"; rc_seq=$?
set -e
[ "$rc_ov" -eq 1 ] && [ "$rc_seq" -eq 1 ] || { cat "$out/ov.stderr" "$out/seq.stderr"; fail "overlap batches exited $rc_ov / $rc_seq, expected 1 (m4 fails)"; }
python3 - "$out/ov.manifest.jsonl" "$out/seq.manifest.jsonl" <<'PY' || fail "overlapped batch differs from --no-overlap"
import json, sys
ov = [json.loads(l) for l in open(sys.argv[1])]
seq = [json.loads(l) for l in open(sys.argv[2])]
ids = ["m1", "m2", "m3", "m4", "m5", "m6", "m7"]
assert [r["id"] for r in ov] == ids and [r["id"] for r in seq] == ids, ([r["id"] for r in ov], [r["id"] for r in seq])
want = {i: "failed" if i == "m4" else "ok" for i in ids}
for recs in (ov, seq):
    assert {r["id"]: r["status"] for r in recs} == want, [(r["id"], r["status"], r.get("error")) for r in recs]
for a, b in zip(ov, seq):
    assert [(o["bytes"], o["fnv1a64"]) for o in a["outputs"]] == [(o["bytes"], o["fnv1a64"]) for o in b["outputs"]], (a, b)
    assert a["size"] == b["size"] and a["scene_cached"] == b["scene_cached"], (a, b)
    parts = sum(a["ms"][k] for k in ("load", "upload", "render", "readback", "write"))
    assert a["status"] != "ok" or abs(a["ms"]["total"] - parts) < 0.01, a["ms"]
    for o in a["outputs"]:
        assert open(o["path"], "rb").read() == open(o["path"].replace("/ov/", "/seq/"), "rb").read(), o["path"]
m3 = next(r for r in ov if r["id"] == "m3")
assert [o["path"].rsplit(".", 1)[1] for o in m3["outputs"]] == ["png", "exr"], m3
PY
cmp -s "$out/ov/m1.png" "$out/single-demo.png" || fail "the overlapped batch's first image differs from a fresh process's"
[ ! -e "$out/not-a-dir/m4.png" ] && [ -z "$(find "$out/ov" "$out/seq" -name '*.tmp*' -o -name '.*hm*')" ] || fail "an overlapped batch left a temporary or a failed output"

# SIGINT (Ctrl-C) mid-batch: no new job starts, the jobs begun finish; exit 130; every file in
# the output folder is a complete output named by an ok record (checksums match), no temporary.
python3 - "$render" "$out" <<'PY' || fail "interrupted batch check failed"
import json, os, signal, subprocess, sys, time
render, out = sys.argv[1], sys.argv[2]
d = os.path.join(out, "sig")
os.makedirs(d, exist_ok=True)
jobs, manifest = os.path.join(out, "sig.jsonl"), os.path.join(out, "sig.manifest.jsonl")
n = 400
with open(jobs, "w") as f:
    for k in range(n):
        f.write(json.dumps({"id": "s%d" % k, "size": [96, 96], "exposure": 1 + k / 100, "output": os.path.join(d, "s%d.png" % k)}) + "\n")
p = subprocess.Popen([render, "--jobs", jobs, "--quality", "low", "--manifest", manifest],
                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
deadline = time.time() + 120
while time.time() < deadline and p.poll() is None:
    if os.path.exists(manifest) and sum(1 for _ in open(manifest)) >= 3:
        break
    time.sleep(0.02)
p.send_signal(signal.SIGINT)
err = p.communicate(timeout=120)[1]
assert p.returncode == 130, (p.returncode, err[-2000:])
assert "stopped by signal 2" in err, err[-2000:]
recs = [json.loads(l) for l in open(manifest)]
assert 3 <= len(recs) < n, len(recs)
assert [r["id"] for r in recs] == ["s%d" % k for k in range(len(recs))]
assert all(r["status"] == "ok" for r in recs), [r for r in recs if r["status"] != "ok"]
def fnv(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h
named = {}
for r in recs:
    for o in r["outputs"]:
        named[os.path.basename(o["path"])] = o
assert sorted(os.listdir(d)) == sorted(named), (sorted(set(os.listdir(d)) ^ set(named)))
for name, o in named.items():
    data = open(os.path.join(d, name), "rb").read()
    assert len(data) == o["bytes"] and fnv(data) == o["fnv1a64"], name
PY
# The job field "variant" (KHR_materials_variants, issue 32): the warm model cache keeps one scene
# per variant, so a job with a variant after one without it (same file) draws the variant's
# material, as a fresh process does.
cat > "$out/variants.gltf" <<JSON
{"asset":{"version":"2.0"},"extensionsUsed":["KHR_materials_variants"],
 "extensions":{"KHR_materials_variants":{"variants":[{"name":"Blue"}]}},
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
 "materials":[{"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1]},"doubleSided":true},
              {"pbrMetallicRoughness":{"baseColorFactor":[0,0,1,1]},"doubleSided":true}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0},"material":0,
   "extensions":{"KHR_materials_variants":{"mappings":[{"material":1,"variants":[0]}]}}}]}],
 "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}
JSON
cat > "$out/variants.jsonl" <<JSON
{"id": "v-default", "scene": "$out/variants.gltf", "size": [32, 32], "output": "$out/v-default.png"}
{"id": "v-blue", "scene": "$out/variants.gltf", "variant": "Blue", "size": [32, 32], "output": "$out/v-blue.png"}
JSON
"$render" --jobs "$out/variants.jsonl" --quality low >/dev/null 2>"$out/variants.stderr" || { cat "$out/variants.stderr"; fail "the variants batch failed"; }
"$render" --quality low --scene "$out/variants.gltf" --variant Blue --size 32x32 --output "$out/single-v-blue.png" >/dev/null 2>&1
cmp -s "$out/v-default.png" "$out/v-blue.png" && fail "the batch job with \"variant\": \"Blue\" drew the default material (a cached scene?)"
cmp -s "$out/v-blue.png" "$out/single-v-blue.png" || fail "the batch variant image differs from a single run's"

# A job file that cannot be read is an error naming it; a usage error in the defaults is exit 2.
set +e
"$render" --jobs "$out/none.jsonl" >/dev/null 2>"$out/none.stderr"; rc=$?
"$render" --jobs "$out/good.jsonl" --size 0x0 >/dev/null 2>&1; rc2=$?
set -e
[ "$rc" -eq 1 ] && grep -q "none.jsonl: cannot read the job list" "$out/none.stderr" || fail "missing job file: rc $rc, $(cat "$out/none.stderr")"
[ "$rc2" -eq 2 ] || fail "bad default option exited $rc2, expected 2"
echo "hm_render --jobs: all checks passed"
