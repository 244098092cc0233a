//! A readable basis of a subspace, and directions written in state names.
//!
//! The null space returned by an SVD is an orthonormal basis chosen by the algorithm, not by
//! the physics: a two-dimensional null space spanned by `ψ_U` and `b_gz` comes out as two
//! mixtures of both. We rotate it into **reduced row echelon form**: with `N` an
//! `n × k` basis, Gauss–Jordan elimination of `Nᵀ` with complete pivoting gives `k`
//! vectors, each with a 1 at its own pivot state and 0 at every other pivot state. If a
//! single state `e_i` lies in the subspace, `i` must be a pivot (write `e_i = Σ c_j v_j`;
//! reading the pivot entries gives `c_j = (e_i)_{p_j}`, all zero unless `p_j = i`) and
//! its basis vector is `e_i` itself: single-state directions show as one name.
//! Complete pivoting (largest remaining entry) keeps the elimination stable.

use crate::StateLayout;
use nalgebra::{DMatrix, DVector};

/// Coefficients smaller than this fraction of a direction's largest coefficient are left
/// out of its name (they remain in the vectors).
pub const TERM_THRESHOLD: f64 = 1e-9;

/// A basis of the column space of `basis` (`n × k`, full column rank) in reduced row
/// echelon form, sparsest directions first, each scaled to unit length with its first
/// named coefficient positive.
pub fn readable_basis(basis: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, k) = basis.shape();
    let mut b = basis.transpose(); // k × n, rows span the subspace
    let mut used = vec![false; n];
    for r in 0..k {
        let mut best = (0.0, r, usize::MAX);
        for i in r..k {
            for (j, &u) in used.iter().enumerate() {
                let v = b[(i, j)].abs();
                if !u && v > best.0 {
                    best = (v, i, j);
                }
            }
        }
        let (_, i, j) = best;
        if j == usize::MAX {
            break; // numerically rank deficient basis: keep what we have
        }
        b.swap_rows(r, i);
        let p = b[(r, j)];
        let pivot_row = b.row(r) / p;
        b.set_row(r, &pivot_row);
        for i in (0..k).filter(|&i| i != r) {
            let f = b[(i, j)];
            if f != 0.0 {
                let row = b.row(i) - &pivot_row * f;
                b.set_row(i, &row);
            }
        }
        used[j] = true;
    }
    let mut vectors: Vec<DVector<f64>> = (0..k)
        .map(|r| {
            let mut v = b.row(r).transpose();
            let norm = v.norm();
            if norm > 0.0 {
                v /= norm;
            }
            let first = significant(&v).first().copied();
            if let Some(i) = first
                && v[i] < 0.0
            {
                v = -v;
            }
            v
        })
        .collect();
    vectors.sort_by_key(|v| {
        let s = significant(v);
        (s.len(), s.first().copied().unwrap_or(usize::MAX))
    });
    if vectors.is_empty() {
        return DMatrix::zeros(n, 0);
    }
    DMatrix::from_columns(&vectors)
}

/// Indices of the coefficients of `v` above [`TERM_THRESHOLD`] times its largest.
fn significant(v: &DVector<f64>) -> Vec<usize> {
    let big = v.amax();
    (0..v.len())
        .filter(|&i| big > 0.0 && v[i].abs() > TERM_THRESHOLD * big)
        .collect()
}

/// A direction in state space with its name, e.g. `0.71·ψ_E − 0.71·b_ay`.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedDirection {
    /// The direction in the coordinates of the analysis (scaled states), unit length.
    pub coefficients: DVector<f64>,
    /// The named terms `(state name, coefficient)` in state order, tiny ones left out.
    pub terms: Vec<(String, f64)>,
}

impl NamedDirection {
    /// Names the direction `v` with the state names of `layout` (`x{i}` past its end).
    pub fn new(v: &DVector<f64>, layout: &StateLayout) -> Self {
        let terms = significant(v)
            .into_iter()
            .map(|i| {
                let name = layout
                    .state_name(i)
                    .map_or_else(|| format!("x{}", i + 1), str::to_string);
                (name, v[i])
            })
            .collect();
        Self {
            coefficients: v.clone(),
            terms,
        }
    }

    /// Whether the direction is a single state (one term).
    pub fn is_single_state(&self) -> bool {
        self.terms.len() == 1
    }
}

fn coefficient(c: f64) -> String {
    if c >= 0.01 {
        format!("{c:.2}")
    } else {
        format!("{c:.2e}")
    }
}

impl std::fmt::Display for NamedDirection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.terms.is_empty() {
            return f.write_str("0");
        }
        if let [(name, c)] = self.terms.as_slice() {
            let sign = if *c < 0.0 { "−" } else { "" };
            return write!(f, "{sign}{name}");
        }
        for (k, (name, c)) in self.terms.iter().enumerate() {
            let sign = match (k, *c < 0.0) {
                (0, false) => "",
                (0, true) => "−",
                (_, false) => " + ",
                (_, true) => " − ",
            };
            write!(f, "{sign}{}·{name}", coefficient(c.abs()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A null space spanned by `e2` and `(e3 + e4)/√2`, given as two rotated mixtures,
    /// comes back as exactly those two.
    #[test]
    fn rotated_basis_comes_back_sparse() {
        let s = 0.5f64.sqrt();
        let a = DVector::from_vec(vec![0.0, 1.0, 0.0, 0.0]);
        let b = DVector::from_vec(vec![0.0, 0.0, s, s]);
        let (c, d) = (0.6, 0.8);
        let mixed = DMatrix::from_columns(&[&a * c + &b * d, &a * (-d) + &b * c]);
        let r = readable_basis(&mixed);
        assert!((r.column(0) - &a).norm() < 1e-15);
        assert!((r.column(1) - &b).norm() < 1e-15);
        let layout = StateLayout::numbered(4);
        assert_eq!(
            NamedDirection::new(&r.column(0).into_owned(), &layout).to_string(),
            "x2"
        );
        assert_eq!(
            NamedDirection::new(&r.column(1).into_owned(), &layout).to_string(),
            "0.71·x3 + 0.71·x4"
        );
        let neg = DVector::from_vec(vec![0.0, 0.0, s, -s]);
        assert_eq!(
            NamedDirection::new(&neg, &layout).to_string(),
            "0.71·x3 − 0.71·x4"
        );
    }
}
