#!/usr/bin/env bash
# hm_render under hostile use (issue 18): outputs are written together or not at all and the
# exit status reflects every write; malformed environments are errors; every number and size
# on the command line is parsed strictly; an unmatched --adapter is an error on GL too.
# Each failing run must exit 1 (2 for usage errors) with a message naming the file or option,
# within 2 s of its own work, and leave no output behind.
# Usage: hm_render_hostile_test.sh HM_RENDER OUT_DIR
set -euo pipefail
render=$1
out=$2
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect CODE PATTERN SECONDS -- ARGS: runs hm_render, checks the exit code, that stderr
# matches, and that it took under SECONDS of wall clock (2 for what fails before a device is
# created; more where the failure comes after rendering, which includes device start-up and
# shader compilation on a CPU device).
expect() {
  local code=$1 pattern=$2 bound=$3; shift 4
  local start end
  start=$(date +%s%N)
  set +e
  "$render" "$@" >"$out/run.stdout" 2>"$out/run.stderr"
  local rc=$?
  set -e
  end=$(date +%s%N)
  [ "$rc" -eq "$code" ] || { cat "$out/run.stderr"; fail "hm_render $* exited $rc, expected $code"; }
  grep -qE -- "$pattern" "$out/run.stderr" || { cat "$out/run.stderr"; fail "hm_render $*: stderr lacks /$pattern/"; }
  local ms=$(( (end - start) / 1000000 ))
  [ "$ms" -lt $((bound * 1000)) ] || fail "hm_render $* took $ms ms, over its ${bound} s bound"
  echo "ok ($ms ms): $*"
}
small=(--size 32x18 --no-ao --no-contact-shadows)

# 1. Outputs that used to lie.
expect 1 "/dev/full.*(No space|write failed)" 10 -- "${small[@]}" --output /dev/full
expect 1 "/dev/full" 10 -- "${small[@]}" --output "$out/a.png" --exr /dev/full
[ ! -e "$out/a.png" ] || fail "the PNG was left behind when the EXR failed"
touch "$out/not-a-dir"
expect 1 "not-a-dir" 10 -- "${small[@]}" --output "$out/b.png" --exr "$out/not-a-dir/b.exr"
[ ! -e "$out/b.png" ] || fail "the PNG was left behind when the EXR's directory could not be made"
left=$(ls -A "$out")
grep -q '\.tmp-' <<<"$left" && fail "a temporary file was left behind: $(ls -A "$out")"
# ... and a good run writes both, through a directory it creates.
"$render" "${small[@]}" --output "$out/new/c.png" --exr "$out/new/deeper/c.exr" >/dev/null
[ -s "$out/new/c.png" ] && [ -s "$out/new/deeper/c.exr" ] || fail "a good run did not write both outputs"
# /dev/null is a device, written in place (not renamed over).
"$render" "${small[@]}" --output /dev/null >/dev/null
[ -c /dev/null ] || fail "/dev/null is no longer a character device"

# 2. Environment maps: truncated or non-finite is an error naming the file.
python3 - "$out" <<'PY'
import math, struct, sys
out = sys.argv[1]
w, h = 32, 16
def rgbe(c):
    m = max(c)
    if m < 1e-32: return bytes(4)
    mant, e = math.frexp(m)
    s = mant * 256.0 / m
    return bytes([int(c[0] * s), int(c[1] * s), int(c[2] * s), e + 128])
header = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w)
body = b"".join(rgbe((0.5, 0.6, 0.7)) for _ in range(w * h))
open(out + "/sky.hdr", "wb").write(header + body)
open(out + "/truncated.hdr", "wb").write(header + body[: len(body) // 2])
# Run-length scanlines (2, 2, width; per channel one run of 32), complete and cut in half.
texel = rgbe((0.5, 0.6, 0.7))
rle = b"".join(bytes([2, 2, 0, w]) + b"".join(bytes([128 + w, texel[c]]) for c in range(4)) for _ in range(h))
open(out + "/rle.hdr", "wb").write(header + rle)
open(out + "/truncated-rle.hdr", "wb").write(header + rle[: len(rle) // 2 + 6])
# EXR with NaN texels: tiny uncompressed scanline file, float RGB.
def exr(values):
    attrs = b""
    def attr(name, typ, data):
        return name + b"\0" + typ + b"\0" + struct.pack("<i", len(data)) + data
    chl = b"".join(c + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    attrs += attr(b"channels", b"chlist", chl)
    attrs += attr(b"compression", b"compression", b"\0")
    attrs += attr(b"dataWindow", b"box2i", struct.pack("<iiii", 0, 0, w - 1, h - 1))
    attrs += attr(b"displayWindow", b"box2i", struct.pack("<iiii", 0, 0, w - 1, h - 1))
    attrs += attr(b"lineOrder", b"lineOrder", b"\0")
    attrs += attr(b"pixelAspectRatio", b"float", struct.pack("<f", 1.0))
    attrs += attr(b"screenWindowCenter", b"v2f", struct.pack("<ff", 0, 0))
    attrs += attr(b"screenWindowWidth", b"float", struct.pack("<f", 1.0))
    head = struct.pack("<ii", 20000630, 2) + attrs + b"\0"
    table_at = len(head)
    lines = []
    for y in range(h):
        row = b"".join(struct.pack("<%df" % w, *[values(x, y)[c] for x in range(w)]) for c in (2, 1, 0))
        lines.append(struct.pack("<ii", y, len(row)) + row)
    offsets, pos = [], table_at + 8 * h
    for l in lines:
        offsets.append(pos); pos += len(l)
    return head + b"".join(struct.pack("<Q", o) for o in offsets) + b"".join(lines)
nan = float("nan"); inf = float("inf")
open(out + "/nan.exr", "wb").write(exr(lambda x, y: (nan, 0.5, 0.5) if (x * 7 + y) % 227 == 0 else (0.5, 0.5, 0.5)))
open(out + "/inf.exr", "wb").write(exr(lambda x, y: (inf, inf, inf)))
open(out + "/good.exr", "wb").write(exr(lambda x, y: (0.5, 0.5, 0.5)))
PY
"$render" "${small[@]}" --env "$out/sky.hdr" --output "$out/sky.png" >/dev/null || fail "a complete .hdr was refused"
"$render" "${small[@]}" --env "$out/good.exr" --output "$out/good.png" >/dev/null || fail "a finite .exr was refused"
"$render" "${small[@]}" --env "$out/rle.hdr" --output "$out/rle.png" >/dev/null || fail "a complete run-length .hdr was refused"
expect 1 "truncated.hdr: truncated Radiance HDR: flat texels from scanline 0 need 2048 bytes, the file has 1024 left" 2 -- "${small[@]}" --env "$out/truncated.hdr" --output "$out/t.png"
expect 1 "truncated-rle.hdr: truncated Radiance HDR: the data ends in scanline 8 of 16" 2 -- "${small[@]}" --env "$out/truncated-rle.hdr" --output "$out/t.png"
head -c 1500 "$out/good.exr" > "$out/truncated.exr"
expect 1 "truncated.exr: cannot decode OpenEXR image" 2 -- "${small[@]}" --env "$out/truncated.exr" --output "$out/t.png"
expect 1 "nan.exr: [0-9]+ colour values of 1536 are NaN or infinite \(the first at texel 0, 0\)" 2 -- "${small[@]}" --env "$out/nan.exr" --output "$out/n.png"
expect 1 "inf.exr: 1536 colour values of 1536 are NaN or infinite" 2 -- "${small[@]}" --env "$out/inf.exr" --output "$out/i.png"
for f in t n i; do [ ! -e "$out/$f.png" ] || fail "a failed run left $f.png behind"; done

# 3. One strict parser: not fully consumed, out of range, empty, or signed is a usage error.
expect 2 "--size width: expected an integer in 1..16384, got ' 64'" 2 -- --size " 64x64"
expect 2 "--size width: expected an integer in 1..16384, got '\+64'" 2 -- --size +64x64
expect 2 "--size height: expected an integer in 1..16384, got '64px'" 2 -- --size 64x64px
expect 2 "--exposure needs a value, and it is empty" 2 -- --exposure ''
expect 2 "--exposure: expected a finite number" 2 -- --exposure 1.5x
expect 2 "--shadow-resolution: expected an integer in 64..8192, got '10'" 2 -- --shadow-resolution 10
expect 2 "--shadow-bias-slope: expected a finite number in \\[0, 64\\], got '-1'" 2 -- --shadow-bias-slope -1
expect 2 "--exposure: expected a finite number" 2 -- --exposure nan
expect 2 "--spp: expected an integer" 2 -- --spp 0x10
expect 2 "--bounces: expected an integer in 0..64, got '-1'" 2 -- --bounces -1
expect 2 "--time-limit: expected a finite number" 2 -- --time-limit 0
expect 2 "--background: expected a finite number" 2 -- --background 1,2,inf
expect 2 "--memory-budget: expected an integer" 2 -- --memory-budget 0
expect 2 "stress instances: expected an integer" 2 -- --scene "stress:1e3" --output "$out/s.png"

# 4. An adapter that matches nothing is an error on every backend, not ignored.
expect 1 "adapter 'nosuch'" 10 -- "${small[@]}" --backend gl --gl-context osmesa --adapter nosuch --output "$out/g.png"
expect 1 "no EGL device has a GL_RENDERER containing 'nosuch'" 10 -- "${small[@]}" --backend gl --gl-context egl --adapter nosuch --output "$out/g.png"
expect 1 "no device name contains 'nosuch'" 10 -- "${small[@]}" --backend vulkan --adapter nosuch --output "$out/g.png"
[ ! -e "$out/g.png" ] || fail "a failed run left g.png behind"
echo "hm_render hostile-use checks passed"
