#!/usr/bin/env python3
"""Print Sextant's criterion timings beside the peers' Eigen (and filterpy) figures.

Usage: bench_table.py <outdir> <criterion_dir>
  <outdir>/peak.txt     fma_peak output (PEAK lines)
  <outdir>/eigen.txt    eigen_kf output (RESULT lines)
  <outdir>/python.txt   filterpy_bench.py output (optional)
  <criterion_dir>/kalman_<form>/n<N>m<M>/new/estimates.json   our timings (median)

The flop limit follows the peers' table.py: limit_ns = kf_flops(n, m) / peak,
peak = 32 flop/cycle (2 FMA units x 8 doubles x 2 flops) x the measured clock (max of
fma_peak's trials). kf_flops is common.py's count for the dense Joseph step (8n^3 + ...),
the same numerator for every implementation. Python 3 standard library only.
"""
import json
import os
import sys

SIZES = [(9, 3), (9, 6), (15, 3), (15, 6), (21, 3), (21, 6)]
FORMS = ["joseph", "devries", "conventional"]
EIGEN = ["eigen_fixed_llt", "eigen_fixed_inv", "eigen_fixed_lazy"]


def kf_flops(n, m):
    """common.py's kf_flops (reimplemented: common.py imports numpy)."""
    return (8 * n**3 + 6 * n * n * m + 6 * n * m * m + 2 * m**3
            + 5 * n * n + 4 * m * n + m * m + m + n)


def read_results(path):
    """{(impl, n, m): (median_ns, trace, sumx)} from RESULT lines; PEAK lines separately."""
    res, peak, comments = {}, {}, []
    if not os.path.exists(path):
        return res, peak, comments
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "#":
                comments.append(line.rstrip())
            elif t[0] == "PEAK":
                peak[t[1]] = (float(t[2]), float(t[3]))
            elif t[0] == "RESULT":
                res[(t[1], int(t[2]), int(t[3]))] = float(t[4])
    return res, peak, comments


def ours(crit, form, n, m):
    p = os.path.join(crit, f"kalman_{form}", f"n{n}m{m}", "new", "estimates.json")
    try:
        with open(p) as f:
            e = json.load(f)
    except OSError:
        return None
    return e["median"]["point_estimate"]  # ns per iteration (one predict + update)


def main(out, crit):
    eigen, _, ecomm = read_results(os.path.join(out, "eigen.txt"))
    _, peak, _ = read_results(os.path.join(out, "peak.txt"))
    py, _, pcomm = read_results(os.path.join(out, "python.txt"))
    for c in ecomm + pcomm:
        print(c)
    ghz = peak["clock_ghz"][1] if "clock_ghz" in peak else 2.6
    peak_gf = 32.0 * ghz
    print(f"# clock {ghz:.2f} GHz (fma_peak, max of trials) -> flop-limit peak "
          f"32 flop/cycle x clock = {peak_gf:.1f} GFLOP/s")
    if "fma512_gflops" in peak:
        print(f"# measured 512-bit FMA throughput: median {peak['fma512_gflops'][0]:.1f}, "
              f"max {peak['fma512_gflops'][1]:.1f} GFLOP/s")
    hdr = (f"{'n':>3}{'m':>3}{'ours ns':>10}{'llt ns':>9}{'inv ns':>9}{'lazy ns':>9}"
           f"{'best eigen/ours':>17}{'filterpy':>10}{'limit ns':>10}{'ours/limit':>12}")
    print()
    print("ours = Kalman<f64, Const<N>, Joseph>, median ns per predict + update;")
    print("eigen_fixed_* = the peers' Eigen fixed-size C++ (g++ -O3 -march=native), median")
    print(hdr)
    print("-" * len(hdr))
    for n, m in SIZES:
        o = ours(crit, "joseph", n, m)
        es = [eigen.get((e, n, m)) for e in EIGEN]
        known = [e for e in es if e is not None]
        lim = kf_flops(n, m) / peak_gf
        fp = py.get(("filterpy_kf", n, m))
        cell = lambda v: f"{v:>9.0f}" if v is not None else f"{'-':>9}"
        ratio = (f"{min(known) / o:>16.2f}x" if (o and known) else f"{'-':>17}")
        print(f"{n:>3}{m:>3}{(f'{o:.0f}' if o else '-'):>10}{cell(es[0])}{cell(es[1])}{cell(es[2])}"
              f"{ratio}{(f'{fp:.0f}' if fp else '-'):>10}{lim:>10.0f}"
              f"{(f'{o / lim:.2f}x' if o else '-'):>12}")
    print()
    print("all three update forms (ours, median ns per step):")
    hdr2 = f"{'n':>3}{'m':>3}" + "".join(f"{f:>14}" for f in FORMS)
    print(hdr2)
    print("-" * len(hdr2))
    for n, m in SIZES:
        row = f"{n:>3}{m:>3}"
        for f in FORMS:
            v = ours(crit, f, n, m)
            row += f"{(f'{v:.0f}' if v else '-'):>14}"
        print(row)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
