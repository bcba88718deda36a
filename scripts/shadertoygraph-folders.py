#!/usr/bin/env python3
"""Turns the shaders of a checkout of github.com/wurishi/shadertoygraph (1,062 public
Shadertoy shaders, each a TypeScript config beside its GLSL passes) into folders that
rastertoy opens as they are: image.frag, buffer_a.frag ... buffer_d.frag, common.frag,
each pass's channels wired in a `// rastertoy:` line, the textures given as --tex0 ...
--tex3 from that checkout's textures/ folder. What rastertoy has no input for (sound,
cubemaps, volumes) is wired `black`, and a video or webcam `scene`, as `rastertoy import`
wires them.

    scripts/shadertoygraph-folders.py CHECKOUT OUT

The shaders are other people's: keep OUT outside this repository. Then measure with
scripts/shadertoy-corpus.sh OUT.
"""
import json
import os
import re
import sys


def config(ts):
    """The TypeScript config's list of passes, as Python values."""
    imports = dict(re.findall(r"import\s+(\w+)\s+from\s+'\./glsl/([^'?]+)", ts))
    body = ts[ts.index("export default") + len("export default"):]
    body = re.sub(r"\]\s*as\s+Config\[\]\s*;?\s*$", "]", body.strip())
    body = re.sub(r"//[^\n]*", "", body)
    body = re.sub(r"'([^'\\]*)'", lambda m: json.dumps(m.group(1)), body)
    # a shorthand property (`fragment,`) and an identifier value (`fragment: A`)
    body = re.sub(r"([{,]\s*)(\w+)(\s*[,}])", r'\1\2: \2\3', body)
    body = re.sub(r"([{,]\s*)(\w+)\s*:", r'\1"\2":', body)
    body = re.sub(r':\s*([A-Za-z_]\w*)(\s*[,}\]])',
                  lambda m: ':' + (m.group(1) if m.group(1) in ('true', 'false', 'null')
                                   else json.dumps('@' + m.group(1))) + m.group(2), body)
    body = re.sub(r",(\s*[}\]])", r"\1", body)
    return json.loads(body), imports


def buffer_of(name):
    """Buffer A ... D (0..3) of a pass's name: `Buffer B`, `BuffB`, `b`, `B`."""
    n = name.strip().lower()
    if n and n[-1] in "abcd" and (n.startswith("buf") or len(n) == 1):
        return "abcd".index(n[-1])
    return None


def buffer_slots(passes):
    """The buffer (0..3) of each buffer pass, by id(pass): by its name, then the free
    ones in order."""
    free = [0, 1, 2, 3]
    named = {}
    for p in passes:
        if p.get("type") == "buffer":
            b = buffer_of(p.get("name", ""))
            if b is not None and b in free:
                named[id(p)] = b
                free.remove(b)
    for p in passes:
        if p.get("type") == "buffer" and id(p) not in named and free:
            named[id(p)] = free.pop(0)
    return named


def main(checkout, out):
    src = os.path.join(checkout, "src", "shadersources")
    textures = os.path.join(checkout, "textures")
    made = skipped = 0
    for ts_name in sorted(os.listdir(src)):
        if not ts_name.endswith(".ts"):
            continue
        ts = open(os.path.join(src, ts_name), encoding="utf-8").read()
        try:
            passes, imports = config(ts)
        except (ValueError, KeyError) as e:
            print(f"{ts_name}: config not read ({e})", file=sys.stderr)
            skipped += 1
            continue
        folder = os.path.join(out, ts_name[:-3])
        os.makedirs(folder, exist_ok=True)
        slots = []
        files = {}
        kinds = [(p, p.get("type")) for p in passes]
        named = buffer_slots(passes)
        for p, kind in kinds:
            frag = p.get("fragment", "")
            glsl_file = imports.get(frag[1:]) if frag.startswith("@") else None
            if kind == "image" and "image.frag" not in files:
                name = "image.frag"
            elif kind == "common":
                name = "common.frag"
            elif kind == "buffer" and id(p) in named:
                name = "buffer_" + "abcd"[named[id(p)]] + ".frag"
            else:
                continue
            if glsl_file is None:
                continue
            code = open(os.path.join(src, "glsl", glsl_file), encoding="utf-8").read()
            words = []
            notes = []
            for k, ch in enumerate((p.get("channels") or [])[:4]):
                t = ch.get("type")
                opts = ""
                if ch.get("filter") in ("nearest", "mipmap"):
                    opts += "," + ch["filter"]
                if ch.get("wrap") == "repeat":
                    opts += ",repeat"
                if t == "buffer" and isinstance(ch.get("id"), int) and 0 <= ch["id"] < 4:
                    words.append(f"--channel{k} buffer_{'abcd'[ch['id']]}{opts}")
                elif t == "keyboard":
                    words.append(f"--channel{k} keyboard")
                elif t == "texture" and ch.get("src"):
                    if ch["src"] not in slots and len(slots) < 4:
                        slots.append(ch["src"])
                    if ch["src"] in slots:
                        flip = ",noflip" if ch.get("noFlip") else ""
                        words.append(f"--channel{k} tex{slots.index(ch['src'])}{opts}{flip}")
                    else:
                        words.append(f"--channel{k} black")
                elif t in ("video", "webcam"):
                    # as `rastertoy import` wires them: the scene stands for the camera
                    words.append(f"--channel{k} scene")
                    notes.append(f"// (corpus: iChannel{k} was a {t}, read as the scene)\n")
                elif t not in (None, "Empty"):
                    # music, cubemap, volume: nothing rastertoy has
                    words.append(f"--channel{k} black")
            files[name] = (words, "".join(notes) + code)
        if "image.frag" not in files:
            skipped += 1
            continue
        tex = []
        for k, s in enumerate(slots):
            found = [f for f in os.listdir(textures) if os.path.splitext(f)[0] == s]
            if found:
                tex.append(f"--tex{k} {os.path.abspath(os.path.join(textures, found[0]))}")
        for name, (words, code) in files.items():
            line = words + (tex if name == "image.frag" else [])
            head = f"// rastertoy: {' '.join(line)}\n" if line else ""
            with open(os.path.join(folder, name), "w", encoding="utf-8") as f:
                f.write(head + code)
        made += 1
    print(f"{made} shaders written to {out}, {skipped} skipped", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
