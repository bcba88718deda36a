#!/usr/bin/env bash
# Where a bench scene's time goes on lavapipe: samples the running bench with perf,
# disassembles the hot JIT code from the live process with gdb, and prints each shader
# function's share of the samples and what kind of code it is (scripts/jit_profile.py).
# The bench interleaves the compute and hardware frames, so both paths show: the compute
# resolve is the shading function with the lane-by-lane store loop at its end, the
# hardware fragment shader the other one, the raster the function with `lock cmpxchg`.
#
# Usage: scripts/jit-profile.sh [SCENE] [SECONDS]   (SCENE as `bench --scene`; overdraw)
# Needs perf, gdb and python3, and the rights to trace the process (root, or
# kernel.perf_event_paranoid <= 1 and ptrace allowed). Figures only, never a test.
# JIT_PROFILE_KEEP=DIR keeps the samples (ips) and the disassembly (disasm) there.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-overdraw}
seconds=${2:-5}
for tool in perf gdb python3; do
  command -v "$tool" >/dev/null || { echo "jit-profile: needs $tool (apt-get install -y linux-perf gdb python3)" >&2; exit 2; }
done
bin=target/release/rastertoy
[ -x "$bin" ] || cargo build --release
work=$(mktemp -d)
trap 'kill ${bench:-} 2>/dev/null || true; rm -rf "$work"' EXIT
# enough frames to outlast the warm-up, the sampling and the disassembly
"$bin" bench --scene "$scene" --no-sweep --no-reload --frames 2000 >"$work/bench.log" 2>&1 & bench=$!
sleep 10
kill -0 "$bench" 2>/dev/null || { echo "jit-profile: the bench ended early:" >&2; cat "$work/bench.log" >&2; exit 1; }
perf record -o "$work/perf.data" -F 2999 -p "$bench" -- sleep "$seconds" >/dev/null 2>&1
perf script -i "$work/perf.data" -F ip 2>/dev/null >"$work/ips"
python3 scripts/jit_profile.py clusters "$work/ips" "$work/regions"
args=()
while read -r lo hi _; do
  args+=(-ex "x/$(((0x$hi - 0x$lo) / 3))i 0x$lo")
done <"$work/regions"
timeout 300 gdb -p "$bench" -batch "${args[@]}" 2>/dev/null | grep '^ *0x' >"$work/disasm" || true
kill "$bench" 2>/dev/null || true
grep -m1 '^adapter' "$work/bench.log" || true
python3 scripts/jit_profile.py report "$work/ips" "$work/disasm"
if [ -n "${JIT_PROFILE_KEEP:-}" ]; then
  cp "$work/ips" "$work/disasm" "$JIT_PROFILE_KEEP"/
fi
