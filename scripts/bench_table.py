#!/usr/bin/env python3
"""Print Sextant's criterion timings beside the peers' Eigen, filterpy and numpy figures.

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
FORMS = ["joseph", "ud", "devries", "conventional", "joseph-congruence"]
EIGEN = ["eigen_fixed_llt", "eigen_fixed_inv", "eigen_fixed_lazy"]
# the clock of the peers' reference runs on an unloaded AMD EPYC machine
REF_CLOCK_GHZ = 3.51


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
                # (wall median, thread-CPU median); filterpy's second is process CPU
                res[(t[1], int(t[2]), int(t[3]))] = (float(t[4]), float(t[7]))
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
    ref_gf = 32.0 * REF_CLOCK_GHZ
    hdr = (f"{'n':>3}{'m':>3}{'ours cpu':>10}{'ud cpu':>9}{'llt cpu':>9}{'inv cpu':>9}"
           f"{'lazy cpu':>9}{'eigen/ours':>11}{'eigen/ud':>9}{'ud/ours':>8}{'llt wall':>9}"
           f"{'filterpy':>9}{'numpy':>9}{'limit ns':>9}{'ours/limit':>11}{'@3.51GHz':>9}")
    print()
    print("ours = Kalman<f64, Const<N>, Joseph> (O(n^2 m) Joseph update), ud = Ud<f64, Const<N>>")
    print("(Thornton + Bierman): criterion median of thread CPU time per predict + update;")
    print("eigen_fixed_* (llt/inv/lazy) = the peers' Eigen fixed-size C++ Joseph filter")
    print("(g++ -O3 -march=native), median thread CPU time (their cpu column); eigen/ours,")
    print("eigen/ud = fastest Eigen variant / ours (> 1: we are faster); ud/ours = UD / Joseph;")
    print("filterpy, numpy = filterpy's KalmanFilter and a plain numpy Joseph step, wall median;")
    print("'llt wall' = Eigen llt wall-clock median; limit = kf_flops / (32 flop/cycle x")
    print("measured clock); ours/limit is the fair, cycle-based figure: our step, Eigen's and")
    print("the limit are all timed on this run's clock, so a slower clock slows all three by")
    print("the same factor (Eigen/ours does not move). '@3.51GHz' = our ns at THIS clock over")
    print("the limit at the peers' 3.51 GHz reference clock: it mixes")
    print("two clocks and overstates the ratio by 3.51 / clock; shown for comparison only.")
    print(hdr)
    print("-" * len(hdr))
    for n, m in SIZES:
        o = ours(crit, "joseph", n, m)
        u = ours(crit, "ud", n, m)
        es = [eigen.get((e, n, m)) for e in EIGEN]
        cpus = [e[1] for e in es if e is not None]
        lim = kf_flops(n, m) / peak_gf
        lim_ref = kf_flops(n, m) / ref_gf
        fp = py.get(("filterpy_kf", n, m))
        npj = py.get(("numpy_joseph", n, m))
        cell = lambda v, w=9: f"{v:>{w}.0f}" if v is not None else f"{'-':>{w}}"
        rat = lambda a, b, w: (f"{a / b:>{w - 1}.2f}x" if (a and b) else f"{'-':>{w}}")
        best = min(cpus) if cpus else None
        print(f"{n:>3}{m:>3}{cell(o, 10)}{cell(u)}"
              + "".join(cell(e[1] if e else None) for e in es)
              + rat(best, o, 11) + rat(best, u, 9) + rat(u, o, 8)
              + cell(es[0][0] if es[0] else None) + cell(fp[0] if fp else None)
              + cell(npj[0] if npj else None)
              + f"{lim:>9.0f}"
              + (f"{o / lim:>10.2f}x{o / lim_ref:>8.2f}x" if o else ""))
    print()
    print("every form (ours, median ns per step):")
    hdr2 = f"{'n':>3}{'m':>3}" + "".join(f"{f:>18}" for f in FORMS)
    print(hdr2)
    print("-" * len(hdr2))
    for n, m in SIZES:
        row = f"{n:>3}{m:>3}"
        for f in FORMS:
            v = ours(crit, f, n, m)
            row += f"{(f'{v:.0f}' if v else '-'):>18}"
        print(row)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
