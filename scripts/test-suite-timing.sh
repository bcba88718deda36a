#!/usr/bin/env bash
# The 40-case figure of `rastertoy test`: 10 playground shaders x 4 cameras at 256x256,
# run as one `rastertoy test` process (one device, each shader's pipelines built once)
# against the same 40 cases as 40 separate `rastertoy render` processes.
#
#   scripts/test-suite-timing.sh [path/to/rastertoy] [rounds]
#
# Each round runs both, alternating, so that a loaded machine slows both alike; the
# goldens come from the first `rastertoy test --bless=all`, and every later `test` run
# must pass against them (the 40 renders equal the goldens, or the script fails).
# It prints each round's seconds and the ratio; figures, not a pass/fail.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/target/release/rastertoy}
rounds=${2:-3}
[ -x "$bin" ] || { echo "no rastertoy at $bin: cargo build --release first" >&2; exit 2; }
bin=$(realpath "$bin")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shaders=(default blinn_phong specular normals barycentric texture perspective magnification shading_frequency depth)
cameras=("0,0.5,3.2" "2.5,1.5,1.5" "-2,2,-2" "0.5,3,0.8")
mkdir -p "$work/suite" "$work/render"
{
  echo "discover = false"
  for s in "${shaders[@]}"; do
    cp "$here/playground/$s.wgsl" "$work/suite/$s.wgsl"
    for i in "${!cameras[@]}"; do
      printf '[[case]]\nname = "%s/cam%d"\nshader = "%s.wgsl"\nargs = "--size 256x256 --eye %s --target 0,0,0"\n' \
        "$s" "$i" "$s" "${cameras[$i]}"
    done
  done
} > "$work/suite/rastertoy-test.toml"

now() { date +%s.%N; }

one_process() {
  local t0 t1
  t0=$(now)
  "$bin" test "$work/suite" "$@" > /dev/null 2> "$work/test.log" || { cat "$work/test.log" >&2; exit 1; }
  t1=$(now)
  awk "BEGIN { print $t1 - $t0 }"
}

separate() {
  local t0 t1 s i
  t0=$(now)
  for s in "${shaders[@]}"; do
    for i in "${!cameras[@]}"; do
      (cd "$work/suite" && "$bin" render "$s.wgsl" --size 256x256 --eye "${cameras[$i]}" --target 0,0,0 \
        -o "$work/render/$s-$i.png" 2> "$work/render.log") || { cat "$work/render.log" >&2; exit 1; }
    done
  done
  t1=$(now)
  awk "BEGIN { print $t1 - $t0 }"
}

echo "blessing the 40 goldens: $(one_process --bless=all) s"
# the separate renders must equal the goldens too (one path, one picture): a copy of
# the suite with the render processes' images as its goldens must pass
separate > /dev/null
cp -r "$work/suite" "$work/check"
for s in "${shaders[@]}"; do
  for i in "${!cameras[@]}"; do
    cp "$work/render/$s-$i.png" "$work/check/golden/$s/cam$i.png"
  done
done
"$bin" test "$work/check" > /dev/null 2>&1 || { echo "40 render processes and one test process drew different pictures" >&2; exit 1; }
printf 'round  one test process (s)  40 render processes (s)  ratio\n'
for r in $(seq 1 "$rounds"); do
  a=$(one_process)
  b=$(separate)
  printf '%5d  %21.2f  %23.2f  %5.3f\n' "$r" "$a" "$b" "$(awk "BEGIN { print $a / $b }")"
done
grep -o 'shader pipelines built [0-9]*, reused [0-9]*' "$work/test.log" || true
"$bin" info 2>/dev/null | head -2
