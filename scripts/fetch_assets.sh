#!/usr/bin/env bash
# Fetches the CC0 test assets of the npm package @pmndrs/assets into assets/ (not committed):
# glTF models (assets/models/*.glb, Draco-compressed) and HDRIs (assets/hdri/*.exr, 512x256).
# The package stores each file as a base64 data URI inside a .js module; this decodes them.
set -euo pipefail
cd "$(dirname "$0")/.."
dest=assets
[ -f "$dest/.complete" ] && exit 0
command -v npm >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq npm; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && npm pack --silent @pmndrs/assets >/dev/null && tar xzf pmndrs-assets-*.tgz)
mkdir -p "$dest/models" "$dest/hdri"
decode() {  # $1: .js module, $2: output file
  sed -e "s/^export default '[^,]*,//" -e "s/'.*$//" "$1" | tr -d '\n' | base64 -d > "$2"
}
for f in "$tmp"/package/models/*.glb.js; do decode "$f" "$dest/models/$(basename "${f%.js}")"; done
for f in "$tmp"/package/hdri/*.exr.js; do decode "$f" "$dest/hdri/$(basename "${f%.js}")"; done
touch "$dest/.complete"
echo "assets: $(ls "$dest/models" | wc -l) models, $(ls "$dest/hdri" | wc -l) HDRIs in $dest/"
