#!/usr/bin/env python3
"""Groups the samples of a `perf record` by the innermost listed function each sampled
instruction was inlined from (`addr2line -i`), in % of all samples.

The UD sweep is one symbol with its kernels inlined into it, so `perf report` gives it one
line; this splits it by the source functions (`fused_pass`, `project_rows_above`, ...).
Needs a binary with line tables, e.g.

    RUSTFLAGS="-C target-cpu=native" CARGO_PROFILE_RELEASE_DEBUG=line-tables-only \\
      cargo build --release -p estimation-core --example ud_split
    UD_SPLIT_PROFILE=ud UD_SPLIT_SIZE=15x3 perf record -o perf.data \\
      target/release/examples/ud_split

Usage: perf_by_inlined_function.py perf.data BINARY name1,name2,...
A sample whose inline chain names none of the given functions is listed under its symbol.
"""

import collections
import re
import subprocess
import sys


def main() -> None:
    data, binary, names = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
    script = subprocess.run(["perf", "script", "-i", data, "-F", "ip,sym"],
                            capture_output=True, text=True, check=True).stdout
    counts: collections.Counter[str] = collections.Counter()
    symbol: dict[str, str] = {}
    for line in script.splitlines():
        parts = line.split(None, 1)
        if parts:
            counts[parts[0]] += 1
            symbol[parts[0]] = parts[1] if len(parts) > 1 else "?"
    # the executable's mapping (a PIE): runtime address -> file offset -> virtual address
    mmaps = subprocess.run(["perf", "script", "-i", data, "--show-mmap-events"],
                           capture_output=True, text=True, check=True).stdout
    base = None
    for line in mmaps.splitlines():
        if "PERF_RECORD_MMAP" in line and line.rstrip().endswith(binary) and "r-xp" in line:
            m = re.search(r"\[(0x[0-9a-f]+)\((0x[0-9a-f]+)\) @ (0x[0-9a-f]+|0)", line)
            if m:
                base = (int(m.group(1), 16), int(m.group(3), 16))
                break
    headers = subprocess.run(["readelf", "-lW", binary], capture_output=True, text=True,
                             check=True).stdout
    text = next(ln.split() for ln in headers.splitlines() if "LOAD" in ln and "R E" in ln)
    delta = int(text[2], 16) - int(text[1], 16)
    ips = list(counts)
    addrs = []
    for ip in ips:
        a = int(ip, 16)
        addrs.append(hex(a - base[0] + base[1] + delta) if base and a >= base[0] else hex(a))
    out = subprocess.run(["addr2line", "-a", "-i", "-f", "-C", "-e", binary] + addrs,
                         capture_output=True, text=True, check=True).stdout
    frames: list[list[str]] = []
    for line in out.splitlines():
        if line.startswith("0x"):
            frames.append([])
        elif line and not line.startswith(("/", "??:")) and frames:
            frames[-1].append(line)
    groups: collections.Counter[str] = collections.Counter()
    for ip, funcs in zip(ips, frames):
        label = "other: " + symbol[ip].split("::")[-1][:40]
        for f in funcs:  # innermost first
            hit = [k for k in names if re.search(r"\b" + re.escape(k) + r"\b", f)]
            if hit:
                label = hit[0]
                break
        groups[label] += counts[ip]
    total = sum(counts.values())
    for label, v in groups.most_common():
        print(f"{100 * v / total:6.2f} {label}")


if __name__ == "__main__":
    main()
