#!/usr/bin/env bash
# hm_render's user-facing promises (issue 14): every debug mode is in --help; content the
# renderer ignores is reported on stderr; --tonemap none with --background writes the sRGB
# encoding of the linear background colour; --no-shadows cuts the shadow pass; bad values
# of the new options are usage errors. Usage: hm_render_cli_test.sh HM_RENDER OUT_DIR
set -euo pipefail
render=$1
out=$2
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. Every debug mode the renderer has (the list users were promised in issue 14) is listed.
help=$("$render" --help)
for mode in none normals base-color metallic roughness ao shadow-cascades diffuse-only specular-only emissive uv \
            bent-normals specular-occlusion contact-shadows shadow-visibility; do
  grep -qw -- "$mode" <<<"$help" || fail "--help does not list debug mode '$mode'"
done
for opt in --no-shadows --background --ambient --anisotropy --no-multiscatter "aces|hill|none"; do
  grep -q -- "$opt" <<<"$help" || fail "--help does not mention $opt"
done

# 2. A glTF whose only lights are a point and a spot light, with an animation: the lights light
#    the image (the same file without them renders differently) and no warning says they are
#    not rendered (it was false once, issue 36); --animation poses it
#    (issue 17) and an animation the file lacks is a clear error.
tri=$(printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00' | base64 -w0)
times=$(printf '\x00\x00\x00\x00\x00\x00\x80\x3f' | base64 -w0)
moves=$(printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00' | base64 -w0)
cat > "$out/lights.gltf" <<JSON
{"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],
 "extensions":{"KHR_lights_punctual":{"lights":[{"type":"point","intensity":10},{"type":"spot","intensity":10,"spot":{}}]}},
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"},{"byteLength":8,"uri":"data:application/octet-stream;base64,$times"},
            {"byteLength":24,"uri":"data:application/octet-stream;base64,$moves"}],
 "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":1,"byteLength":8},{"buffer":2,"byteLength":24}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
              {"bufferView":1,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
              {"bufferView":2,"componentType":5126,"count":2,"type":"VEC3"}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
 "nodes":[{"mesh":0},{"translation":[0,2,2],"extensions":{"KHR_lights_punctual":{"light":0}}},
          {"translation":[0,2,-2],"extensions":{"KHR_lights_punctual":{"light":1}}},{"mesh":0,"translation":[2,0,0]}],
 "animations":[{"channels":[{"sampler":0,"target":{"node":0,"path":"translation"}}],
                "samplers":[{"input":1,"output":2,"interpolation":"STEP"}]}],
 "scenes":[{"nodes":[0,1,2,3]}],"scene":0}
JSON
"$render" --scene "$out/lights.gltf" --size 32x32 --output "$out/lights.png" >"$out/lights.stdout" 2>"$out/lights.stderr" ||
  { cat "$out/lights.stderr"; fail "hm_render failed on lights.gltf"; }
# Point and spot lights render (tests/renderer/punctual_test.cpp): no warning may say otherwise,
# and the two lights must light the image (issue 36: every warning the programs print is true).
grep -qiE "light.*not rendered|lacks their light" "$out/lights.stderr" && { cat "$out/lights.stderr"; fail "a false warning: point/spot lights are rendered"; }
grep -qiE "animation.*(ignored|not (rendered|supported))" "$out/lights.stderr" && { cat "$out/lights.stderr"; fail "a false warning: animations are evaluated"; }
sed 's/,"extensions":{"KHR_lights_punctual":{"light":[01]}}//g' "$out/lights.gltf" > "$out/nolights.gltf"
grep -q '"light":' "$out/nolights.gltf" && fail "the light-less copy still places a light"
"$render" --scene "$out/nolights.gltf" --env none --size 32x32 --output "$out/unlit.png" >/dev/null 2>"$out/unlit.stderr" ||
  { cat "$out/unlit.stderr"; fail "hm_render failed on the light-less copy of lights.gltf"; }
cmp -s "$out/lights.png" "$out/unlit.png" && fail "the point and spot lights did not change the image"
"$render" --scene "$out/lights.gltf" --animation 0 --time 1 --size 32x32 --output "$out/posed.png" >/dev/null 2>"$out/posed.stderr" ||
  { cat "$out/posed.stderr"; fail "hm_render --animation 0 --time 1 failed"; }
cmp -s "$out/lights.png" "$out/posed.png" && fail "--animation 0 --time 1 rendered the rest pose (the triangle moves up by 1)"
set +e
"$render" --scene "$out/lights.gltf" --animation 1 --size 32x32 --output "$out/noanim.png" >/dev/null 2>"$out/noanim.stderr"
rc=$?
set -e
[ "$rc" -ne 0 ] && grep -q "animation 1: the scene has 1 animation" "$out/noanim.stderr" && [ ! -e "$out/noanim.png" ] ||
  { cat "$out/noanim.stderr"; fail "--animation 1 of a one-animation file is not a clear error"; }

# 3. --tonemap none --background: the top-left pixel of the demo is sky-free background, so it
#    is the sRGB encoding of the linear colour: 0.5 -> 188, 0.25 -> 137, 0 -> 0 (+-1).
"$render" --size 64x36 --tonemap none --background 0.5,0.25,0 --output "$out/bg.png" >/dev/null
pixel=$(convert "$out/bg.png" -format '%[fx:int(255*p{0,0}.r+0.5)] %[fx:int(255*p{0,0}.g+0.5)] %[fx:int(255*p{0,0}.b+0.5)]' info:)
read -r r g b <<<"$pixel"
near() { [ $(( $1 - $2 )) -le 1 ] && [ $(( $2 - $1 )) -le 1 ]; }
near "$r" 188 && near "$g" 137 && near "$b" 0 || fail "--tonemap none --background 0.5,0.25,0 wrote $pixel, expected 188 137 0"

# 4. --no-shadows: the shadow pass is cut and says why.
"$render" --size 32x32 --no-shadows --explain-passes --output "$out/noshadow.png" | grep -E "^  shadow +cut +shadows are off" >/dev/null ||
  fail "--no-shadows did not cut the shadow pass"

# 5. --reference path (issue 15): the reference renders, reports its progress, its noise and
#    its rate, is the only pass besides tonemapping, and a raster frame says it was not run.
"$render" --size 32x18 --reference path --spp 4 --timings --explain-passes --output "$out/ref.png" >"$out/ref.stdout" 2>"$out/ref.stderr" ||
  { cat "$out/ref.stderr"; fail "--reference path failed"; }
[ -s "$out/ref.png" ] || fail "--reference path wrote no image"
grep -q "\[reference\] 4/4 samples per pixel" "$out/ref.stderr" || fail "--reference path printed no progress"
grep -qE "^reference noise: mean luminance [0-9.e+-]+, standard error" "$out/ref.stdout" || fail "--reference path printed no noise estimate"
grep -qE "^reference rate: .* samples/s, .* rays/s" "$out/ref.stdout" || fail "--reference path --timings printed no rate"
#    Issue 34: each batch's path_trace time (the first batch is 1 spp), and the rate without it.
batches=$(grep -E "^reference batches \(path_trace GPU time each\): 1 spp [0-9.]+ ms" "$out/ref.stdout") ||
  fail "--reference path --timings printed no per-batch times"
spp_sum=0
for n in $(echo "$batches" | grep -oE "[0-9]+ spp" | cut -d' ' -f1); do spp_sum=$((spp_sum + n)); done
[ "$spp_sum" -eq 4 ] || fail "the batches' samples add up to $spp_sum, not 4: $batches"
grep -qE "^reference rate after the first batch: .* rays/s \(3 samples, [0-9]+ rays in [0-9.]+ ms; the first batch, 1 spp" "$out/ref.stdout" ||
  fail "--reference path --timings printed no rate after the first batch"
grep -qE "^  path_trace +ran" "$out/ref.stdout" || fail "--explain-passes does not list path_trace as run"
[ "$(grep -cE "^  [a-z_]+ +ran" "$out/ref.stdout")" -eq 2 ] || fail "--reference path ran more than path_trace and tonemap"
"$render" --size 32x18 --explain-passes --output "$out/raster.png" | grep -E "^  path_trace +cut +the path-traced reference is not the view" >/dev/null ||
  fail "a raster frame does not say the reference was cut"
#    --time-limit stops before --spp.
"$render" --size 32x18 --reference path --spp 16384 --time-limit 2 --output "$out/limit.png" >"$out/limit.stdout" 2>&1 ||
  fail "--time-limit run failed"
spp=$(sed -nE 's/^reference: full, ([0-9]+) samples per pixel.*/\1/p' "$out/limit.stdout")
[ -n "$spp" ] && [ "$spp" -lt 16384 ] || fail "--time-limit 2 did not stop the reference early (got '$spp' samples)"

# 6. Bad values are usage errors (exit 2), with no output file.
for args in "--anisotropy 0" "--anisotropy 17" "--background 1,2" "--background -1" "--ambient x" "--tonemap filmic" \
            "--reference rays" "--spp 0" "--time-limit -1" "--reference-view glossy" "--bounces 65" "--seed -1"; do
  set +e
  # shellcheck disable=SC2086
  "$render" $args --size 16x16 --output "$out/bad.png" >/dev/null 2>&1
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "'$args' exited $rc, expected 2"
  [ ! -e "$out/bad.png" ] || fail "'$args' left $out/bad.png behind"
done
# 7. Light by default (issue 32): a file with no lights and no --env is lit by the built-in
#    neutral environment, says so in one line, and shows the background (the environment is not
#    seen); --env none keeps it unlit. Mean brightness: the lit triangle raises it.
"$render" --scene "$out/nolights.gltf" --size 32x32 --output "$out/neutral.png" >/dev/null 2>"$out/neutral.stderr" ||
  { cat "$out/neutral.stderr"; fail "hm_render failed on a light-less file"; }
[ "$(grep -c "note: the scene has no lights and --env names no environment: it is lit by the built-in neutral environment" "$out/neutral.stderr")" -eq 1 ] ||
  { cat "$out/neutral.stderr"; fail "the built-in environment is not announced in exactly one line"; }
grep -q "built-in neutral" "$out/unlit.stderr" && fail "--env none still announces the built-in environment"
lit=$(convert "$out/neutral.png" -format '%[fx:int(1000*mean)]' info:)
dark=$(convert "$out/unlit.png" -format '%[fx:int(1000*mean)]' info:)
[ "$lit" -gt $((dark + 50)) ] || fail "the built-in environment does not light the triangle (mean $lit/1000 against $dark/1000 with --env none)"
corner=$(convert "$out/neutral.png" -format '%[fx:int(255*p{0,0}.r+0.5)]' info:)
corner_none=$(convert "$out/unlit.png" -format '%[fx:int(255*p{0,0}.r+0.5)]' info:)
[ "$corner" = "$corner_none" ] || fail "the built-in environment is seen in the background ($corner against $corner_none)"

# 8. Built-in scene names match exactly, and an empty option value is a usage error (issue 32).
set +e
"$render" --scene stressful --size 16x16 --output "$out/stressful.png" >/dev/null 2>"$out/stressful.stderr"
rc=$?
"$render" --camera '' --size 16x16 --output "$out/nocam.png" >/dev/null 2>"$out/nocam.stderr"
rc2=$?
set -e
[ "$rc" -ne 0 ] && [ ! -e "$out/stressful.png" ] && grep -q "stressful: file not found, and not the name of a built-in scene (demo, " "$out/stressful.stderr" ||
  { cat "$out/stressful.stderr"; fail "--scene stressful (rc $rc) is not an error naming the file and the built-in scenes"; }
[ "$rc2" -eq 2 ] && [ ! -e "$out/nocam.png" ] && grep -q -- "--camera needs a value, and it is empty" "$out/nocam.stderr" ||
  { cat "$out/nocam.stderr"; fail "--camera '' (rc $rc2) is not a usage error"; }
"$render" --scene stress:4:20 --size 16x16 --output "$out/stress.png" >/dev/null 2>&1 || fail "--scene stress:4:20 no longer renders"

# 9. KHR_materials_variants (issue 32, docs/gltf-extensions.md): without --variant the warnings
#    list the file's variants; --variant NAME draws its mapped material; a name the file lacks,
#    or --variant on a built-in scene, is an error naming the variants.
cat > "$out/variants.gltf" <<JSON
{"asset":{"version":"2.0"},"extensionsUsed":["KHR_materials_variants"],
 "extensions":{"KHR_materials_variants":{"variants":[{"name":"Red"},{"name":"Blue"}]}},
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"}],
 "bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
 "materials":[{"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1]},"doubleSided":true},
              {"pbrMetallicRoughness":{"baseColorFactor":[0,0,1,1]},"doubleSided":true}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0},"material":0,
   "extensions":{"KHR_materials_variants":{"mappings":[{"material":1,"variants":[1]}]}}}]}],
 "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}
JSON
"$render" --scene "$out/variants.gltf" --size 32x32 --output "$out/variant-none.png" >/dev/null 2>"$out/variant-none.stderr" ||
  { cat "$out/variant-none.stderr"; fail "hm_render failed on variants.gltf"; }
grep -q "has material variants 'Red', 'Blue'" "$out/variant-none.stderr" || { cat "$out/variant-none.stderr"; fail "the variants are not listed"; }
"$render" --scene "$out/variants.gltf" --variant Blue --size 32x32 --output "$out/variant-blue.png" >/dev/null 2>"$out/variant-blue.stderr" ||
  { cat "$out/variant-blue.stderr"; fail "hm_render --variant Blue failed"; }
cmp -s "$out/variant-none.png" "$out/variant-blue.png" && fail "--variant Blue rendered the default (red) material"
set +e
"$render" --scene "$out/variants.gltf" --variant Green --size 32x32 --output "$out/variant-green.png" >/dev/null 2>"$out/variant-green.stderr"
rc=$?
"$render" --scene demo --variant Blue --size 16x16 --output "$out/variant-demo.png" >/dev/null 2>"$out/variant-demo.stderr"
rc2=$?
set -e
[ "$rc" -ne 0 ] && [ ! -e "$out/variant-green.png" ] && grep -q "no material variant 'Green' (its variants: 'Red', 'Blue')" "$out/variant-green.stderr" ||
  { cat "$out/variant-green.stderr"; fail "--variant Green (rc $rc) is not an error listing the variants"; }
[ "$rc2" -ne 0 ] && grep -q "has no material variants" "$out/variant-demo.stderr" ||
  { cat "$out/variant-demo.stderr"; fail "--variant on the demo scene (rc $rc2) is not an error"; }
# --list-variants prints the file's variants (index and name) and renders nothing; a scene
# without variants says so.
"$render" --scene "$out/variants.gltf" --list-variants --output "$out/listed.png" >"$out/list.stdout" 2>"$out/list.stderr" ||
  { cat "$out/list.stderr"; fail "hm_render --list-variants failed"; }
[ "$(cat "$out/list.stdout")" = "$(printf '0 Red\n1 Blue')" ] || { cat "$out/list.stdout"; fail "--list-variants did not print 0 Red, 1 Blue"; }
[ ! -e "$out/listed.png" ] || fail "--list-variants rendered an image"
"$render" --scene demo --list-variants >"$out/list-demo.stdout" 2>&1 || { cat "$out/list-demo.stdout"; fail "--list-variants on demo failed"; }
grep -q "demo: no material variants" "$out/list-demo.stdout" || { cat "$out/list-demo.stdout"; fail "--list-variants on demo printed no note"; }
# 10. KHR_node_visibility through KHR_animation_pointer (issue 32): the second triangle, hidden in
#     the file, is shown from 1 s (STEP). Posed at 0.5 s the image is the file's without the
#     animation, at 1.5 s the file's with the node visible (the bounds, and so the framing, follow).
flags=$(printf '\x00\x01' | base64 -w0)
visibility_gltf() {  # $1: the node's visible, $2: the animations member (or nothing)
  cat <<JSON
{"asset":{"version":"2.0"},"extensionsUsed":["KHR_node_visibility","KHR_animation_pointer"],
 "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,$tri"},{"byteLength":8,"uri":"data:application/octet-stream;base64,$times"},
            {"byteLength":2,"uri":"data:application/octet-stream;base64,$flags"}],
 "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":1,"byteLength":8},{"buffer":2,"byteLength":2}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
              {"bufferView":1,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
              {"bufferView":2,"componentType":5121,"count":2,"type":"SCALAR"}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
 "nodes":[{"mesh":0},{"mesh":0,"translation":[2,0,0],"extensions":{"KHR_node_visibility":{"visible":$1}}}],$2
 "scenes":[{"nodes":[0,1]}],"scene":0}
JSON
}
visibility_gltf false '
 "animations":[{"channels":[{"sampler":0,"target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/nodes/1/extensions/KHR_node_visibility/visible"}}}}],
                "samplers":[{"input":1,"output":2,"interpolation":"STEP"}]}],' > "$out/vis-anim.gltf"
visibility_gltf false '' > "$out/vis-hidden.gltf"
visibility_gltf true '' > "$out/vis-shown.gltf"
render_vis() {  # $1: the file (vis-$1.gltf), $2: the image (vis-$2.png), then more options
  local file=$1 png=$2
  shift 2
  "$render" --scene "$out/vis-$file.gltf" "$@" --size 24x24 --output "$out/vis-$png.png" >/dev/null 2>"$out/vis-$png.stderr" ||
    { cat "$out/vis-$png.stderr"; fail "hm_render failed on vis-$file.gltf $*"; }
}
render_vis anim anim --animation 0 --time 0.5
render_vis anim anim-shown --animation 0 --time 1.5
render_vis hidden hidden
render_vis shown shown
cmp -s "$out/vis-anim.png" "$out/vis-hidden.png" || fail "the node hidden at 0.5 s does not render as the file with it hidden"
cmp -s "$out/vis-anim-shown.png" "$out/vis-shown.png" || fail "the node shown at 1.5 s does not render as the file with it visible"
cmp -s "$out/vis-hidden.png" "$out/vis-shown.png" && fail "showing the node did not change the image"
warnings=$(cat "$out/vis-anim.stderr")
grep -qi "visib" <<<"$warnings" && { cat "$out/vis-anim.stderr"; fail "a warning about the animated visibility"; }
echo "hm_render CLI: all checks passed"
