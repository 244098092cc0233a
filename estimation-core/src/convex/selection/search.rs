//! Rounding, the local swap search and exhaustive enumeration.

use super::{Criterion, SelectionProblem};
use crate::convex::ConvexError;
use nalgebra::DVector;

/// The indices of the `k` largest weights, sorted (ties go to the lower index).
pub fn round(weights: &DVector<f64>, k: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..weights.len()).collect();
    order.sort_by(|&a, &b| weights[b].total_cmp(&weights[a]).then(a.cmp(&b)));
    let mut chosen: Vec<usize> = order.into_iter().take(k).collect();
    chosen.sort_unstable();
    chosen
}

/// Local search (Joshi & Boyd 2009, §IV): swap one chosen for one unchosen candidate while
/// that improves the score; returns the selection, its score and the number of swaps.
pub fn local_swaps(
    problem: &SelectionProblem,
    criterion: Criterion,
    mut chosen: Vec<usize>,
) -> (Vec<usize>, f64, usize) {
    let mut score = problem.score(criterion, &chosen);
    let mut swaps = 0;
    // each swap strictly improves the score, so the search ends; the cap guards round-off
    while swaps < 10 * problem.candidates() * problem.count() {
        let mut best: Option<(usize, usize, f64)> = None;
        for slot in 0..chosen.len() {
            for j in (0..problem.candidates()).filter(|j| !chosen.contains(j)) {
                let mut trial = chosen.clone();
                trial[slot] = j;
                let s = problem.score(criterion, &trial);
                let threshold = best.map_or(score, |b| b.2);
                if s > threshold + 1e-12 * (1.0 + threshold.abs()) {
                    best = Some((slot, j, s));
                }
            }
        }
        match best {
            Some((slot, j, s)) => {
                chosen[slot] = j;
                score = s;
                swaps += 1;
            }
            None => break,
        }
    }
    chosen.sort_unstable();
    (chosen, score, swaps)
}

/// Number of `k`-subsets of `m`, as a float (no overflow).
fn binomial(m: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (m - i) as f64 / (i + 1) as f64)
}

/// The best selection by enumerating every `k`-subset (at most `limit` of them).
pub fn exhaustive(
    problem: &SelectionProblem,
    criterion: Criterion,
    limit: f64,
) -> Result<(Vec<usize>, f64), ConvexError> {
    let (m, k) = (problem.candidates(), problem.count());
    let subsets = binomial(m, k);
    if subsets > limit {
        return Err(ConvexError::TooManySubsets { subsets, limit });
    }
    let mut subset: Vec<usize> = (0..k).collect();
    let mut best = (subset.clone(), problem.score(criterion, &subset));
    loop {
        // next combination in lexicographic order
        let Some(i) = (0..k).rev().find(|&i| subset[i] < m - k + i) else {
            return Ok(best);
        };
        subset[i] += 1;
        for j in i + 1..k {
            subset[j] = subset[j - 1] + 1;
        }
        let s = problem.score(criterion, &subset);
        if s > best.1 {
            best = (subset.clone(), s);
        }
    }
}
