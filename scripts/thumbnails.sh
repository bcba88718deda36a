#!/usr/bin/env bash
# Renders the thumbnails of playground/README.md with rastertoy itself.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/rastertoy
[ -x "$bin" ] || cargo build --release
mkdir -p playground/thumbs
for f in playground/*.wgsl; do
  n=$(basename "$f" .wgsl)
  "$bin" render "$f" --size 240x180 -o "playground/thumbs/$n.png"
done
"$bin" render playground/zbuffer.wgsl --size 240x180 --visibility zbuffer --depth-bits 6 --mesh builtin:interpenetrating -o playground/thumbs/z-fighting.png
"$bin" render playground/blinn_phong.wgsl --size 240x180 --set strip=1 --set term=3 -o playground/thumbs/specular-strip.png
