#!/usr/bin/env bash
# Times Sextant's observability rank / null space (criterion, faer) and numpy's SVD on the
# same matrices in the same run, and prints a table with the ratios.
#
# Matrices: the peers' seeded 21-state problem (../shared/peers/common.py): the
# observability matrix O = [H; HF; ...; HF^20] (63x21 for m = 3, 126x21 for m = 6) and the
# stack over 1,000 epochs [H; H Phi(1,0); ...; H Phi(999,0)], Phi(k,0) accumulated as for a
# time-varying system (3000x21, 6000x21).
#
# Usage: scripts/obs_vs_numpy.sh            (about 5 minutes on 2 shared cores)
#        SKIP_RUST=1 scripts/obs_vs_numpy.sh   (reuse target/criterion from a previous run)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="${OBS_VENV:-$HOME/.cache/sextant-obs/venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q numpy
fi
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"
if [ "${SKIP_RUST:-0}" != 1 ]; then
    cargo bench -p estimation-core --bench observability -- --noplot 2>&1 \
        | grep -E '^(# |[a-z0-9_+]+/[0-9x]+ *$|[a-z0-9_+/x]+ +time:|\s+time:)' || true
fi
echo "# host: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cpus, loadavg $(cut -d' ' -f1-3 /proc/loadavg)"
"$venv/bin/python" - "$target/criterion" <<'PY'
import json, os, sys, time
import numpy as np

MASK = (1 << 64) - 1

class SplitMix64:  # as ../shared/peers/common.py
    def __init__(self, seed): self.s = seed & MASK
    def next_u64(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & MASK
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)
    def uniform(self): return (self.next_u64() >> 11) * (2.0 / 9007199254740992.0) - 1.0
    def mat(self, r, c): return np.array([[self.uniform() for _ in range(c)] for _ in range(r)])

def problem(n, m):
    g = SplitMix64(12345 + 1000 * n + m)
    A = g.mat(n, n); g.mat(n, n); H = g.mat(m, n)
    return 0.95 * np.eye(n) + (0.02 / np.sqrt(n)) * A, H

def obsv(F, H):
    blocks = [H]
    for _ in range(F.shape[0] - 1):
        blocks.append(blocks[-1] @ F)
    return np.vstack(blocks)

def stack(F, H, epochs=1000):
    n = F.shape[0]; T = np.eye(n); rows = []
    for _ in range(epochs):
        rows.append(H @ T); T = F @ T
    return np.vstack(rows)

def rank(O):
    s = np.linalg.svd(O, compute_uv=False)
    return int(np.sum(s > s[0] * max(O.shape) * np.finfo(O.dtype).eps))

def null_space(O):
    _, s, vt = np.linalg.svd(O, full_matrices=False)
    r = int(np.sum(s > s[0] * max(O.shape) * np.finfo(O.dtype).eps))
    return vt[r:].T

def timeit(fn, target=0.3, repeats=5):
    steps = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(steps): fn()
        if time.perf_counter() - t0 > 0.05: break
        steps *= 4
    steps = max(1, int(steps * target / (time.perf_counter() - t0)))
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps): fn()
        ts.append((time.perf_counter() - t0) / steps)
    ts.sort()
    return ts[len(ts) // 2] * 1e9

crit = sys.argv[1]
rust = {}
for dirpath, _, files in os.walk(crit):
    if dirpath.endswith(os.sep + "new") and "estimates.json" in files and "benchmark.json" in files:
        with open(os.path.join(dirpath, "benchmark.json")) as f: fid = json.load(f)["full_id"]
        with open(os.path.join(dirpath, "estimates.json")) as f: rust[fid] = json.load(f)["median"]["point_estimate"]

print(f"# numpy {np.__version__}, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '<unset>')}")
rows = []
for m in (3, 6):
    F, H = problem(21, m)
    O = obsv(F, H); S = stack(F, H)
    t = f"{O.shape[0]}x21"; ts = f"{S.shape[0]}x21"
    print(f"# numpy obsv {t}: rank {rank(O)}, sum(O) {O.sum():.12e}; stack {ts}: rank {rank(S)}")
    cases = [
        (f"obsv_build/{t}", lambda: obsv(F, H)),
        (f"obsv_svd_rank/{t}", lambda: rank(O)),
        (f"obsv_build+svd_rank/{t}", lambda: rank(obsv(F, H))),
        (f"obsv_build+null_space/{t}", lambda: null_space(obsv(F, H))),
        (f"stack1000_svd_rank/{ts}", lambda: rank(S)),
        (f"stack1000_build+svd_rank/{ts}", lambda: rank(stack(F, H))),
        (f"stack1000_build+null_space/{ts}", lambda: null_space(stack(F, H))),
    ]
    for name, fn in cases:
        rows.append((name, rust.get(name), timeit(fn)))
    for extra in (f"obsv_svd_rank_faer_direct/{t}", f"obsv_analyze_named/{t}",
                  f"stack1000_incremental_qr/{ts}"):
        rows.append((extra, rust.get(extra), None))

print(f"{'benchmark':36s} {'Rust µs':>10s} {'numpy µs':>10s} {'numpy/Rust':>11s}")
for name, r, p in rows:
    rs = f"{r/1e3:10.2f}" if r else f"{'—':>10s}"
    ps = f"{p/1e3:10.2f}" if p else f"{'—':>10s}"
    ratio = f"{p/r:10.2f}x" if (r and p) else f"{'':>11s}"
    print(f"{name:36s} {rs} {ps} {ratio}")
PY
