#!/usr/bin/env python3
"""Copies the Shadertoy shaders of a folder tree into OUT, one folder a shader, wired for
rastertoy: the channels that another tool's config names (a `config.json` of
{"BufferA": {"iChannel0": "BufferA"}, "Image": {...}}, as stevejtrettel/shadertoys
writes, or a Grimoire `grim.toml`, as elenzil/shadertoys does) become `// rastertoy:
--channelN ...` lines at the top of each pass file. The pass files keep their names
(image.glsl, bufferA.glsl, buffer-a.glsl, common.glsl: rastertoy reads those names).

    scripts/wire-folders.py TREE OUT

The shaders are other people's: keep OUT outside this repository. Then measure with
scripts/shadertoy-corpus.sh OUT.
"""
import json
import os
import re
import shutil
import sys

PASS = re.compile(r"^(image|buffer[-_ ]?[a-d]|common)\.(glsl|frag|fs)$", re.I)


def key(name):
    """`bufferA`, `buffer-a`, `BufferA` -> `buffera`."""
    return re.sub(r"[-_ ]", "", name).lower()


def buffer_word(name):
    k = key(name)
    return "buffer_" + k[-1] if re.fullmatch(r"buffer[a-d]", k) else None


def channel(value, textures):
    """A config's channel value as rastertoy's wiring, and the texture it names."""
    opts = ""
    if isinstance(value, dict):
        if value.get("keyboard"):
            return "keyboard"
        f = value.get("filter")
        if f in ("nearest", "mipmap"):
            opts += "," + f
        if value.get("wrap") == "repeat":
            opts += ",repeat"
        value = value.get("resource") or value.get("texture") or value.get("buffer") or ""
    b = buffer_word(str(value))
    if b:
        return b + opts
    if isinstance(value, str) and re.search(r"\.(png|jpe?g)$", value, re.I):
        if value not in textures and len(textures) < 4:
            textures.append(value)
        if value in textures:
            return f"tex{textures.index(value)}{opts}"
    return "black"


def wiring_json(folder):
    cfg = json.load(open(os.path.join(folder, "config.json"), encoding="utf-8"))
    out = {}
    for pass_name, chans in cfg.items():
        if isinstance(chans, dict) and any(k.startswith("iChannel") for k in chans):
            out[key(pass_name)] = {int(k[-1]): v for k, v in chans.items() if re.fullmatch(r"iChannel[0-3]", k)}
    return out


def wiring_toml(folder):
    """The [[pass]] tables of a grim.toml: fragment file and iChannelN inline tables."""
    out = {}
    current = None
    for line in open(os.path.join(folder, "grim.toml"), encoding="utf-8"):
        line = line.split("#")[0].strip()
        if line == "[[pass]]":
            current = {}
            continue
        if current is None:
            continue
        m = re.match(r'fragment\s*=\s*"\.?/?([^"]+)"', line)
        if m:
            out[key(os.path.splitext(m.group(1))[0])] = current
        m = re.match(r"iChannel([0-3])\s*=\s*\{(.*)\}", line)
        if m:
            current[int(m.group(1))] = dict(re.findall(r'(\w+)\s*=\s*"([^"]*)"', m.group(2)))
    return out


def main(tree, out):
    n = 0
    for folder, _, files in sorted(os.walk(tree)):
        passes = [f for f in files if PASS.match(f)]
        if not any(key(os.path.splitext(f)[0]) == "image" for f in passes):
            continue
        try:
            if "config.json" in files:
                wiring = wiring_json(folder)
            elif "grim.toml" in files:
                wiring = wiring_toml(folder)
            else:
                wiring = {}
        except (ValueError, OSError) as e:
            print(f"{folder}: config not read ({e})", file=sys.stderr)
            wiring = {}
        dest = os.path.join(out, os.path.relpath(folder, tree).replace(os.sep, "__"))
        os.makedirs(dest, exist_ok=True)
        textures = []
        lines = {}
        for f in passes:
            chans = wiring.get(key(os.path.splitext(f)[0]), {})
            lines[f] = [f"--channel{k} {channel(v, textures)}" for k, v in sorted(chans.items())]
        image = next(f for f in passes if key(os.path.splitext(f)[0]) == "image")
        for k, t in enumerate(textures):
            path = os.path.abspath(os.path.join(folder, t))
            if os.path.isfile(path):
                lines[image].append(f"--tex{k} {path}")
        for f in passes:
            code = open(os.path.join(folder, f), encoding="utf-8").read()
            head = f"// rastertoy: {' '.join(lines[f])}\n" if lines[f] else ""
            with open(os.path.join(dest, f), "w", encoding="utf-8") as o:
                o.write(head + code)
        # what the passes include, beside them
        for f in files:
            if f not in passes and re.search(r"\.(glsl|frag|inc)$", f):
                shutil.copy(os.path.join(folder, f), dest)
        n += 1
    print(f"{n} shaders written to {out}", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
