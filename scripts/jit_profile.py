#!/usr/bin/env python3
"""Attributes perf samples of a lavapipe run to its JIT-compiled shader functions.

lavapipe (llvmpipe) compiles each shader to machine code at run time, so perf sees
only bare addresses. Given the samples (`perf script -F ip`) and a disassembly of the
hot code taken from the live process (gdb `x/Ni`), this splits the code into functions
at their prologues and prints, for each function, its share of all samples and what
kind of code it is (square roots and divisions: shading; `lock cmpxchg`: 64-bit
atomics; `vpinsrd`/`vpextrd`: lane-by-lane loads and stores), then its hottest blocks.

Usage (scripts/jit-profile.sh runs it):
  jit_profile.py clusters IPS OUT       pick the hot code regions to disassemble
  jit_profile.py report IPS DISASM [K]  the per-function report (K functions, 8)
"""

import collections
import re
import sys

USER_SPACE_END = 0x7FFFFFFFFFFF


def read_ips(path):
    ips = collections.Counter()
    for line in open(path):
        try:
            ips[int(line.strip(), 16)] += 1
        except ValueError:
            pass
    return ips


def clusters(ips_path, out_path):
    """Regions (start, end) of user-space pages that hold at least 0.4% of samples."""
    ips = read_ips(ips_path)
    total = sum(ips.values())
    pages = collections.Counter()
    for ip, n in ips.items():
        if ip <= USER_SPACE_END:
            pages[ip >> 12] += n
    hot = sorted(p for p, n in pages.items() if n > 0.004 * total)
    regions = []
    for p in hot:
        if regions and p - regions[-1][1] <= 16:
            regions[-1][1] = p
        else:
            regions.append([p, p])
    ranked = sorted(regions, key=lambda r: -sum(pages[p] for p in range(r[0], r[1] + 1)))
    with open(out_path, "w") as f:
        for lo, hi in ranked[:4]:
            share = 100 * sum(pages[p] for p in range(lo, hi + 1)) / total
            f.write("%x %x %.1f\n" % ((lo - 1) << 12, (hi + 2) << 12, share))


def parse_disassembly(path):
    ins = []
    for line in open(path):
        m = re.match(r"\s*0x([0-9a-f]+)(?: <[^>]*>)?:\s*(.*)", line)
        if m:
            ins.append((int(m.group(1), 16), m.group(2)))
    ins.sort()
    return ins


def functions(ins):
    """Start addresses: `push %rbp` followed within three instructions by `mov %rsp,%rbp`."""
    starts = []
    for i in range(len(ins) - 3):
        if ins[i][1].startswith("push   %rbp") and any(
            t.startswith("mov    %rsp,%rbp") for _, t in ins[i + 1 : i + 4]
        ):
            starts.append(ins[i][0])
    if ins:
        starts.append(ins[-1][0] + 16)
    return list(zip(starts, starts[1:]))


def report(ips_path, disasm_path, count=8):
    ips = read_ips(ips_path)
    total = sum(ips.values())
    ins = parse_disassembly(disasm_path)
    if not ins or not total:
        print("no samples or no disassembly: nothing to report")
        return
    rows = []
    for start, end in functions(ins):
        samples = sum(n for ip, n in ips.items() if start <= ip < end)
        text = [t for a, t in ins if start <= a < end]
        rows.append((samples, start, end, text))
    rows.sort(key=lambda r: -r[0])
    covered = sum(r[0] for r in rows)
    print("samples: %d; in the functions found: %.1f%%" % (total, 100 * covered / total))
    print("%-14s %7s %7s  %s" % ("function", "bytes", "samples", "kind of code (instructions)"))
    for samples, start, end, text in rows[:count]:
        ops = collections.Counter(t.split()[0] for t in text if t)
        kinds = "sqrt %d, div %d, lock cmpxchg %d, vpinsrd/vpextrd %d, ret %d" % (
            ops["vsqrtps"],
            ops["vdivps"],
            sum(1 for t in text if "cmpxchg" in t),
            ops["vpinsrd"] + ops["vpextrd"],
            ops["ret"],
        )
        print("%x %7d %6.1f%%  %s" % (start, end - start, 100 * samples / total, kinds))
        blocks = collections.Counter()
        for ip, n in ips.items():
            if start <= ip < end:
                blocks[ip // 256] += n
        for block, n in blocks.most_common(4):
            mix = collections.Counter(t.split()[0] for a, t in ins if block * 256 <= a < (block + 1) * 256 and t)
            print(
                "    block %x: %.1f%%  %s"
                % (block * 256, 100 * n / total, " ".join("%s:%d" % kv for kv in mix.most_common(5)))
            )


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "clusters":
        clusters(sys.argv[2], sys.argv[3])
    elif len(sys.argv) >= 4 and sys.argv[1] == "report":
        report(sys.argv[2], sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 8)
    else:
        sys.exit(__doc__)
