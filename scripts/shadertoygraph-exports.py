#!/usr/bin/env python3
"""Writes each shader of a checkout of github.com/wurishi/shadertoygraph as a Shadertoy
API export ({"Shader": {"info", "renderpass": [...]}}, with Shadertoy's buffer ids and
media addresses), to measure `rastertoy import` on real shaders:

    scripts/shadertoygraph-exports.py CHECKOUT OUT

OUT/<id>.json for every shader. The shaders are other people's: keep OUT outside this
repository.
"""
import json
import os
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
folders = __import__("shadertoygraph-folders")

BUFFER_IDS = ["4dXGR8", "XsXGR8", "4sXGR8", "XdfGR8"]


def main(checkout, out):
    src = os.path.join(checkout, "src", "shadersources")
    os.makedirs(out, exist_ok=True)
    n = 0
    for ts_name in sorted(os.listdir(src)):
        if not ts_name.endswith(".ts"):
            continue
        try:
            passes, imports = folders.config(open(os.path.join(src, ts_name), encoding="utf-8").read())
        except (ValueError, KeyError):
            continue
        named = folders.buffer_slots(passes)
        renderpass = []
        for p in passes:
            frag = p.get("fragment", "")
            glsl = imports.get(frag[1:]) if frag.startswith("@") else None
            code = open(os.path.join(src, "glsl", glsl), encoding="utf-8").read() if glsl else ""
            inputs = []
            for k, ch in enumerate((p.get("channels") or [])[:4]):
                t = ch.get("type")
                if t in (None, "Empty"):
                    continue
                sampler = {
                    "filter": ch.get("filter", "linear"),
                    "wrap": ch.get("wrap", "clamp"),
                    "vflip": "false" if ch.get("noFlip") else "true",
                }
                if t == "buffer" and isinstance(ch.get("id"), int):
                    inputs.append({"id": BUFFER_IDS[ch["id"] % 4], "channel": k, "ctype": "buffer",
                                   "src": f"/media/previz/buffer0{ch['id'] % 4}.png", "sampler": sampler})
                elif t == "texture":
                    inputs.append({"id": zlib.crc32(ch.get("src").encode()) % 1000, "channel": k, "ctype": "texture",
                                   "src": f"/media/a/{ch.get('src')}.png", "sampler": sampler})
                else:
                    inputs.append({"id": 900 + k, "channel": k, "ctype": t, "src": f"/presets/{t}.png"})
            outputs = [{"id": BUFFER_IDS[named[id(p)]], "channel": 0}] if id(p) in named else []
            renderpass.append({"type": p.get("type"), "name": p.get("name", ""), "code": code,
                               "inputs": inputs, "outputs": outputs})
        export = {"Shader": {"ver": "0.1", "info": {"id": ts_name[:-3], "name": ts_name[:-3],
                                                    "username": "shadertoygraph"},
                             "renderpass": renderpass}}
        with open(os.path.join(out, ts_name[:-3] + ".json"), "w", encoding="utf-8") as f:
            json.dump(export, f)
        n += 1
    print(f"{n} exports written to {out}", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
