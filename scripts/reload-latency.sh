#!/usr/bin/env bash
# Hot-reload latency in the real window: from the file write (its mtime) to the first
# presented frame that uses the new shader, over N saves. Needs an X display (starts
# Xvfb when DISPLAY is unset). Usage: scripts/reload-latency.sh [N] [WxH]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-50}
size=${2:-640x480}
bin=target/release/rastertoy
[ -x "$bin" ] || cargo build --release
work=$(mktemp -d)
trap 'kill ${app:-} ${xvfb:-} 2>/dev/null || true; rm -rf "$work"' EXIT
if [ -z "${DISPLAY:-}" ]; then
  Xvfb :77 -screen 0 1280x1024x24 -nolisten tcp >/dev/null 2>&1 & xvfb=$!
  export DISPLAY=:77
  sleep 1
fi
cp playground/default.wgsl "$work/live.wgsl"
RUST_LOG=rastertoy=debug "$bin" run "$work/live.wgsl" --size "$size" --hide-overlay 2>"$work/log" & app=$!
sleep 3
for i in $(seq 1 "$n"); do
  # a different ambient term each save, so every save changes the content
  sed "s|var color = m.ka.rgb \* globals.ambient.rgb;|var color = m.ka.rgb * globals.ambient.rgb + vec3<f32>(0.$((i % 10)), 0.0, 0.0) * 0.$i;|" \
    playground/default.wgsl > "$work/live.wgsl"
  sleep 0.6
done
sleep 1
cp "$work/log" /tmp/reload.log 2>/dev/null || true
grep -o 'presented: [0-9.]* ms after the file write' "$work/log" | awk '{print $2}' | python3 -c '
import sys
v = sorted(float(x) for x in sys.stdin)
if not v:
    sys.exit("no reloads were logged")
med = v[len(v)//2] if len(v) % 2 else (v[len(v)//2-1] + v[len(v)//2]) / 2
p95 = v[min(len(v)-1, -(-95*len(v)//100) - 1)]
print(f"{len(v)} reloads: median {med:.1f} ms, p95 {p95:.1f} ms, min {v[0]:.1f} ms, max {v[-1]:.1f} ms (file write to presented frame)")
'
