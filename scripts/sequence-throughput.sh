#!/usr/bin/env bash
# Sequence throughput of `rastertoy render`: a 120-frame 640x360 sequence of
# playground/default.wgsl as PNG files, as raw frames to /dev/null (rendering and
# reading back only), as a GIF, and as 120 separate `render` processes, one frame each.
#
#   scripts/sequence-throughput.sh [path/to/rastertoy]
#
# Prints each run's wall time and render's own summary line (frames/s overall and after
# the first frame, whose time includes the driver's compile, and the median time a frame
# takes in the loop). The raw run renders and reads back only: its rate is what the
# render time of one frame allows. Figures, not pass/fail.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=$(realpath "${1:-$here/target/release/rastertoy}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$here"
common=(playground/default.wgsl --size 640x360 --fps 30)
now() { date +%s.%N; }
run() {
  local label=$1; shift
  local t0 t1
  t0=$(now)
  "$bin" render "${common[@]}" "$@" 2> "$work/log" > /dev/null || { cat "$work/log" >&2; exit 1; }
  t1=$(now)
  printf '%-28s %6.2f s   %s\n' "$label" "$(awk "BEGIN { print $t1 - $t0 }")" "$(grep -o 'in [0-9.]* s: .*' "$work/log")"
}
# alternating, so that a loaded machine slows both alike
for round in 1 2 3; do
  run "raw to /dev/null ($round)" --frames 120 -o -
  rm -rf "$work/png"
  run "PNG frames ($round)" --frames 120 -o "$work/png/frame_####.png"
done
run "GIF" --frames 120 -o "$work/a.gif"
run "APNG" --frames 120 -o "$work/a.apng"
command -v ffmpeg > /dev/null && run "mp4 (ffmpeg)" --frames 120 -o "$work/a.mp4"
t0=$(now)
mkdir -p "$work/sep"
for f in $(seq 0 119); do
  "$bin" render "${common[@]}" --frames "$f-$f" -o "$work/sep/frame_$(printf %04d "$f").png" 2> /dev/null
done
t1=$(now)
printf '%-28s %6.2f s\n' "120 render processes" "$(awk "BEGIN { print $t1 - $t0 }")"
# the separate processes drew the same pixels (their PNGs are compressed differently)
if python3 -c 'import PIL' 2> /dev/null; then
  python3 - "$work" <<'PY'
import sys
from PIL import Image
w = sys.argv[1]
for f in (0, 37, 119):
    a = Image.open(f"{w}/png/frame_{f:04d}.png").convert("RGBA").tobytes()
    b = Image.open(f"{w}/sep/frame_{f:04d}.png").convert("RGBA").tobytes()
    if a != b:
        sys.exit(f"frame {f} differs between the sequence and its own process")
print("frames 0, 37 and 119: the same pixels in the sequence and in separate processes")
PY
fi
"$bin" info 2>/dev/null | head -1
