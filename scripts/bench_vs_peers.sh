#!/usr/bin/env bash
# Sextant's Kalman step beside the peers' Eigen fixed-size C++ (and filterpy), in ONE run.
#
# Usage: scripts/bench_vs_peers.sh [outdir]
#   builds and runs the peers of this repository's `peers/`: fma_peak.c (clock, FMA peak),
#   eigen_kf.cpp (Eigen fixed-size Joseph filter, g++ -O3 -march=native; Eigen from Debian's
#   libeigen3-dev) and filterpy_bench.py (filterpy's KalmanFilter and a plain numpy Joseph
#   step, in a venv made from PyPI at $HOME/.cache/peers/venv), then our criterion bench
#   `estimation-core/benches/kalman.rs`, and prints one table (Joseph and UD beside Eigen,
#   filterpy, numpy and the flop limit, then every form). Everything it needs comes from the
#   package registries; a clone anywhere reproduces the table.
#   Our build is a plain `cargo bench` by default: the filter's dense steps are compiled per
#   SIMD target (multiversion) and the CPU's best (AVX-512 + FMA here, the ISA of the peers'
#   -march=native) is selected at run time. SEXTANT_RUSTFLAGS="-C target-cpu=native" measures
#   a native build instead (LLVM's tuning for some AVX-512 CPUs then prefers 256-bit vectors).
#   SEXTANT_BENCH_FORMS=joseph,ud limits our groups (default: all five).
# Env: PEERS (peer directory, default peers/), REPEATS (Eigen/filterpy repeats, default 5),
#      CXX_TARGET_S (s per C++ repeat, default 0.5), PY_TARGET_S (default 0.5),
#      SKIP_FILTERPY=1, VENV, BUILD.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PEERS="${PEERS:-$ROOT/peers}"
if [ ! -f "$PEERS/eigen_kf.cpp" ]; then
  echo "peer baselines not found in $PEERS (set PEERS=DIR)" >&2; exit 1
fi
VENV="${VENV:-$HOME/.cache/peers/venv}"
BUILD="${BUILD:-$HOME/.cache/peers/build}"
OUT="${1:-$HOME/.cache/peers/out/sextant-$(date +%Y%m%d-%H%M%S)}"
REPEATS="${REPEATS:-5}"
mkdir -p "$BUILD" "$OUT"

# --- Eigen (installed when missing and we are root)
if [ ! -d /usr/include/eigen3 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "+ apt-get install -y libeigen3-dev" >&2
    apt-get install -y libeigen3-dev >/dev/null 2>&1 \
      || { apt-get update >/dev/null && apt-get install -y libeigen3-dev >/dev/null; }
  else
    echo "need Eigen: apt-get update && apt-get install -y libeigen3-dev (as root)" >&2; exit 1
  fi
fi

build() {  # build <out> <src> <cmd...>: rebuild only when the source is newer
  local out="$1" src="$2"; shift 2
  if [ ! -x "$out" ] || [ "$src" -nt "$out" ]; then echo "+ $*" >&2; "$@"; fi
}
build "$BUILD/fma_peak" "$PEERS/fma_peak.c" \
  gcc -O2 -march=native "$PEERS/fma_peak.c" -o "$BUILD/fma_peak"
build "$BUILD/eigen_kf" "$PEERS/eigen_kf.cpp" \
  g++ -O3 -march=native -DNDEBUG -std=c++17 -I/usr/include/eigen3 "$PEERS/eigen_kf.cpp" -o "$BUILD/eigen_kf"

# --- our benchmark binary first (so compiling does not overlap the peers' timing)
export RUSTFLAGS="${SEXTANT_RUSTFLAGS:-}"
if [ -z "$RUSTFLAGS" ]; then
  echo "# ours: plain build (RUSTFLAGS empty), runtime CPU dispatch of the filter steps" \
       "(multiversion: AVX-512+FMA / AVX2+FMA / baseline clones)" | tee "$OUT/ours.txt"
else
  echo "# ours: RUSTFLAGS=\"$RUSTFLAGS\"" | tee "$OUT/ours.txt"
fi
(cd "$ROOT" && cargo bench -p estimation-core --bench kalman --no-run) 2>&1 | tail -1 >&2

{
  echo "# host: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cpus," \
       "loadavg at start $(cut -d' ' -f1-3 /proc/loadavg)"
  f="$(grep -m1 '^flags' /proc/cpuinfo)"
  has() { case " $f " in *" $1 "*) echo yes;; *) echo no;; esac; }
  echo "# cpu: avx512f $(has avx512f), avx2 $(has avx2), fma $(has fma)" \
       "(the dispatch picks AVX-512+FMA, else AVX2+FMA, else the build's baseline)"
} > "$OUT/env.txt"
echo "+ fma_peak, eigen_kf" >&2
"$BUILD/fma_peak" > "$OUT/peak.txt"
"$BUILD/eigen_kf" --repeats "$REPEATS" --target "${CXX_TARGET_S:-0.5}" > "$OUT/eigen.txt"

if [ "${SKIP_FILTERPY:-0}" != 1 ]; then
  if ! { [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c "import filterpy, numpy" 2>/dev/null; }; then
    echo "+ python3 -m venv $VENV && pip install numpy filterpy" >&2
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet numpy filterpy
  fi
  echo "+ filterpy, numpy" >&2
  "$VENV/bin/python" "$PEERS/filterpy_bench.py" --only filterpy_kf numpy_joseph \
    --repeats "$REPEATS" --target "${PY_TARGET_S:-0.5}" > "$OUT/python.txt"
else
  echo "# filterpy and numpy skipped (SKIP_FILTERPY=1)" | tee "$OUT/python.txt"
fi

echo "+ cargo bench -p estimation-core --bench kalman" >&2
(cd "$ROOT" && cargo bench -p estimation-core --bench kalman) > "$OUT/criterion.txt" 2>&1
echo "# loadavg at end $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/env.txt"

cat "$OUT/env.txt" "$OUT/ours.txt"
CRIT="${CARGO_TARGET_DIR:-$ROOT/target}/criterion"
python3 "$ROOT/scripts/bench_table.py" "$OUT" "$CRIT" | tee "$OUT/table.txt"
echo "# raw output in $OUT" >&2
