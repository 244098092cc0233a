#!/usr/bin/env python3
"""Textbook flop counts of one predict + update on the peers' problem, Joseph against UD.

A multiply-add counts 2 flops, a multiplication or a division 1. Joseph: the peers'
`kf_flops` (../shared/peers/common.py). UD: `x = Φ x`, `Φ U` on the triangle of `U`,
Thornton's MWGS sweep on `W = [G U_q, Φ U]` with the zeros of the upper triangular
`G U_q` skipped (the factored full `Q`), `m` Bierman scalar updates after the
decorrelation of `R`, and the report's `S = H U D Uᵀ Hᵀ + R`.

Usage: python3 scripts/ud_flops.py   (prints n, m, Joseph flops, UD flops, UD / Joseph)
"""


def joseph(n: int, m: int) -> int:
    """The peers' kf_flops: dense predict + Joseph-form update."""
    return (8 * n**3 + 6 * n * n * m + 6 * n * m * m + 2 * m**3
            + 5 * n * n + 4 * m * n + m * m + m + n)


def ud(n: int, m: int) -> int:
    """One UD predict + update (Thornton + m Bierman scalars + S)."""
    f = 2 * n * n                       # x = Φ x
    f += 2 * n * n * (n + 1) // 2       # Φ U, the triangle of U
    for j in range(n):                  # MWGS pivot j: row j non-zero in 2n − j columns
        c = 2 * n - j
        f += c                          # D̃_k w_jk
        f += 2 * (j + 1) * c            # σ_j and a_i, i < j
        f += 2 * j * c                  # w_i −= Ū_ij w_j, i < j
        f += j                          # Ū_ij = a_i / σ_j
    f += 2 * m * n + m                  # innovation z − H x
    f += m * m                          # its decorrelation (triangular solve)
    for _ in range(m):                  # one Bierman scalar update
        f += n * (n - 1)                # f = Uᵀ h
        f += 3 * n                      # v = d f, the α recursion
        f += 3 * n                      # d̄, λ (two divisions, one multiplication)
        f += 2 * n * (n - 1)            # Ū and b: two multiply-adds per entry above the diagonal
        f += 1 + 2 * n                  # K ν
    f += 2 * m * n * (n + 1) // 2       # S: F = H U
    f += m * (m + 1) // 2 * 3 * n + m * m  # F D Fᵀ + R
    return f


if __name__ == "__main__":
    print(" n  m  Joseph      UD  UD/Joseph")
    for n in (9, 15, 21):
        for m in (3, 6):
            print(f"{n:2} {m:2} {joseph(n, m):7} {ud(n, m):7}  {ud(n, m) / joseph(n, m):.2f}")
