#!/usr/bin/env bash
# Measures how many Shadertoy shaders of a folder run. A shader is a folder of passes
# (image.frag or image.glsl, with buffer_a.frag ... and common.frag beside it, wired in
# their `// rastertoy:` lines), or a single file with a `mainImage` elsewhere. Each is
# rendered at 160x120 as frame 9 at 30 frames a second from iTime 1.5 (a shader with
# buffers runs frames 0-9), and its picture counted as blank when it has one colour.
# Prints a line a shader (draws / blank / fails and the first error) and the totals,
# apart for the shaders that read a channel (iChannel0-3 in any pass).
#   scripts/shadertoy-corpus.sh DIR [OUT.tsv]
# The shaders are other people's: keep them outside the repository.
# scripts/shadertoygraph-folders.py makes such folders from a public collection.
set -uo pipefail
dir=${1:?usage: scripts/shadertoy-corpus.sh DIR [OUT.tsv]}
out=${2:-/dev/stdout}
bin=${RASTERTOY_BIN:-"$(cd "$(dirname "$0")/.." && pwd)/target/release/rastertoy"}
[ -x "$bin" ] || { echo "build first: cargo build --release" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# the number of colours of a PNG that rastertoy wrote (RGBA or RGB, 8 bits)
colours() {
  python3 - "$1" <<'PY'
import sys, zlib, struct
d = open(sys.argv[1], 'rb').read(); i = 8; idat = b''
while i < len(d):
    n = struct.unpack('>I', d[i:i + 4])[0]; t = d[i + 4:i + 8]; c = d[i + 8:i + 8 + n]
    if t == b'IHDR': w, h, _, ct = struct.unpack('>IIBB', c[:10])
    if t == b'IDAT': idat += c
    i += 12 + n
bpp = 4 if ct == 6 else 3; raw = zlib.decompress(idat); stride = w * bpp
prev = bytearray(stride); k = 0; seen = set()
for _ in range(h):
    f = raw[k]; k += 1; row = bytearray(raw[k:k + stride]); k += stride
    for x in range(stride):
        a = row[x - bpp] if x >= bpp else 0; b = prev[x]; c = prev[x - bpp] if x >= bpp else 0
        if f == 1: row[x] = (row[x] + a) & 255
        elif f == 2: row[x] = (row[x] + b) & 255
        elif f == 3: row[x] = (row[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            row[x] = (row[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    seen.update(bytes(row[x * bpp:x * bpp + 3]) for x in range(w)); prev = row
print(len(seen))
PY
}
{
  # the folders of passes, then the single files outside them
  find "$dir" -type f \( -iname 'image.frag' -o -iname 'image.glsl' \) -print0 | sort -z | while IFS= read -r -d '' f; do
    printf '%s\0' "$(dirname "$f")"
  done > "$work/units"
  grep -rlZ --include='*.glsl' --include='*.frag' --include='*.fs' mainImage "$dir" | sort -z | while IFS= read -r -d '' f; do
    d=$(dirname "$f")
    ls "$d" | grep -qiE '^image\.(frag|glsl)$' || printf '%s\0' "$f"
  done >> "$work/units"
  while IFS= read -r -d '' u; do
    # what it reads: no channel, channels rastertoy has, or media it has not (a
    # channel wired `black`: music, video, webcam, a cubemap)
    if grep -rqsE -- '--channel[0-3] black' "$u"; then chan=media
    elif grep -rqsE -- '\(corpus: iChannel[0-3] was a (video|webcam)' "$u"; then chan=camera
    elif grep -rqsE 'iChannel[0-3]' "$u"; then chan=channels
    else chan=none; fi
    # a shader with buffers runs 2 s of frames (state builds up); a blank picture is
    # tried again later in time (a shader may be dark for a moment)
    if [ -d "$u" ] && ls "$u" | grep -qiE '^buffer'; then frames=59-59; else frames=9-9; fi
    what=fails
    for time in 1.5 4.2; do
      err=$(timeout 120 "$bin" render "$u" --size 160x120 --time $time --frames $frames -o "$work/x.png" 2>&1 >/dev/null)
      rc=$?
      [ $rc -ne 0 ] && break
      [ "$(colours "$work/x.png")" -gt 1 ] && { what=draws; break; }
      what=blank
    done
    if [ $rc -eq 0 ]; then
      printf '%s\t%s\t%s\n' "$u" "$chan" "$what"
    elif [ $rc -eq 124 ]; then
      printf '%s\t%s\tfails\t%s\n' "$u" "$chan" "error: took longer than 120 s"
    else
      printf '%s\t%s\tfails\t%s\n' "$u" "$chan" "$(echo "$err" | grep -m1 -E '^error|panicked')"
    fi
    rm -f "$work/x.png"
done < "$work/units"
} | tee "$work/all.tsv" > "$out"
echo >&2
for c in none channels camera media; do
  awk -F'\t' -v c="$c" '$2 == c { n++; s[$3]++ } END { printf "channels %s: %d shaders, %d draw, %d blank, %d fail\n", c, n, s["draws"], s["blank"], s["fails"] }' "$work/all.tsv" >&2
done
echo "failures by first error:" >&2
awk -F'\t' '$3 == "fails" { print $4 }' "$work/all.tsv" | sed -E "s/\`[^\`]*\`/\`X\`/g; s/'[^']*'/X/g; s/[0-9]+/N/g" | sort | uniq -c | sort -rn >&2
