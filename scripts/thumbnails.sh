#!/usr/bin/env bash
# Renders the thumbnails of playground/README.md with rastertoy itself.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/rastertoy
[ -x "$bin" ] || cargo build --release
mkdir -p playground/thumbs
for f in playground/*.wgsl playground/*.frag; do
  n=$(basename "$f"); n=${n%.*}
  # the lessons in panels get a wider picture, each panel about 240×180
  panels=$(grep -m1 '^// @panels' "$f" | tr -cd '|' | wc -c || true)
  count=$((panels + 1))
  if grep -q '^// rastertoy:.*--visibility both' "$f"; then count=$((count * 2)); fi
  # a shader with buffer passes shows its state after 64 frames (frames 0-62 run first)
  frames=0-0
  if grep -q '^fn buffer_' "$f"; then frames=63-63; fi
  "$bin" render "$f" --size "$((240 * count))x180" --frames "$frames" -o "playground/thumbs/$n.png"
done
# the folders of Shadertoy passes: their state after 64 frames too
for d in playground/*/; do
  [ -f "$d/image.frag" ] || continue
  n=$(basename "$d")
  "$bin" render "$d" --size 240x180 --frames 63-63 -o "playground/thumbs/$n.png"
done
