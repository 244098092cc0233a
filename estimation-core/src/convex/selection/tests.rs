use super::*;
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};

/// A random problem: `m` scalar candidates in `n` states with noise standard deviations in
/// [0.5, 2], prior covariance `4 I`.
pub(crate) fn random_problem(seed: u64, n: usize, m: usize, k: usize) -> SelectionProblem {
    let mut rng = StdRng::seed_from_u64(seed);
    let candidates: Vec<Candidate> = (0..m)
        .map(|_| {
            let h = DMatrix::from_fn(1, n, |_, _| StandardNormal.sample(&mut rng));
            let sigma: f64 = 0.5 + 1.5 * rng.random::<f64>();
            Candidate {
                h,
                r: DMatrix::from_element(1, 1, sigma * sigma),
            }
        })
        .collect();
    SelectionProblem::new(&(DMatrix::identity(n, n) * 4.0), &candidates, k).unwrap()
}

#[test]
fn derivatives_match_central_differences() {
    let problem = random_problem(7, 3, 6, 2);
    let z = DVector::from_vec(vec![0.3, 0.5, 0.1, 0.4, 0.2, 0.5]);
    for criterion in [Criterion::DOptimal, Criterion::AOptimal] {
        let (phi, g, h) = barrier::derivatives(&problem, criterion, &z).unwrap();
        let score =
            SelectionProblem::score_information(criterion, &problem.weighted_information(&z));
        assert!((phi + score).abs() < 1e-12);
        let step = 1e-5;
        for i in 0..6 {
            let mut up = z.clone();
            up[i] += step;
            let mut down = z.clone();
            down[i] -= step;
            let (fu, gu, _) = barrier::derivatives(&problem, criterion, &up).unwrap();
            let (fd, gd, _) = barrier::derivatives(&problem, criterion, &down).unwrap();
            assert!(((fu - fd) / (2.0 * step) - g[i]).abs() < 1e-7 * (1.0 + g[i].abs()));
            let column = (gu - gd) / (2.0 * step);
            assert!(
                (column - h.column(i)).norm() < 1e-6 * (1.0 + h.norm()),
                "{criterion:?} {i}"
            );
        }
    }
}

#[test]
fn information_of_a_block_is_h_transpose_r_inverse_h() {
    let h = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 2.0, 0.5, -1.0, 0.0]);
    let r = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
    let problem = SelectionProblem::new(
        &DMatrix::identity(3, 3),
        &[Candidate {
            h: h.clone(),
            r: r.clone(),
        }],
        1,
    )
    .unwrap();
    let expected = h.transpose() * r.try_inverse().unwrap() * h;
    assert!((problem.information(0) - expected).norm() < 1e-14);
}

#[test]
fn invalid_problems_are_errors() {
    let good = Candidate {
        h: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        r: DMatrix::from_element(1, 1, 1.0),
    };
    let p0 = DMatrix::identity(2, 2);
    assert!(SelectionProblem::new(&p0, std::slice::from_ref(&good), 0).is_err());
    assert!(SelectionProblem::new(&p0, std::slice::from_ref(&good), 2).is_err());
    let negative = Candidate {
        r: DMatrix::from_element(1, 1, -1.0),
        ..good.clone()
    };
    assert!(matches!(
        SelectionProblem::new(&p0, &[negative], 1),
        Err(ConvexError::Input(
            crate::EstimationError::NotPositiveDefinite { .. }
        ))
    ));
    let nan = Candidate {
        h: DMatrix::from_row_slice(1, 2, &[f64::NAN, 0.0]),
        ..good.clone()
    };
    assert!(matches!(
        SelectionProblem::new(&p0, &[nan], 1),
        Err(ConvexError::Input(crate::EstimationError::NotFinite { .. }))
    ));
    let wide = Candidate {
        h: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
        ..good
    };
    assert!(SelectionProblem::new(&p0, &[wide], 1).is_err());
}

#[test]
fn choosing_all_candidates_has_no_gap() {
    let problem = random_problem(3, 3, 4, 4);
    let selection = select(&problem, Criterion::DOptimal, RelaxationMethod::Barrier).unwrap();
    assert_eq!(selection.chosen, vec![0, 1, 2, 3]);
    assert_eq!(selection.gap(), 0.0);
}

/// The evidence of the issue at test size: on 100 seeded problems (m = 10, n = 3, k = 2..5)
/// the bound is never below the exhaustive optimum, the selection never above it, and the
/// selection is the optimum in most problems.
#[test]
fn relaxation_bounds_and_selections_against_exhaustive_search() {
    for criterion in [
        Criterion::DOptimal,
        Criterion::AOptimal,
        Criterion::EOptimal,
    ] {
        let (mut optimal, mut worst_gap, mut worst_bound) = (0, 0.0f64, 0.0f64);
        let problems = if criterion == Criterion::EOptimal {
            30
        } else {
            100
        };
        for seed in 0..problems {
            let k = 2 + (seed as usize % 4);
            let problem = random_problem(1000 + seed, 3, 10, k);
            let (_, best) = exhaustive(&problem, criterion, 1e6).unwrap();
            let selection = select(&problem, criterion, RelaxationMethod::Barrier).unwrap();
            let tol = 1e-9 * (1.0 + best.abs());
            assert!(
                selection.relaxation.bound >= best - tol,
                "{criterion:?} seed {seed}"
            );
            assert!(selection.score <= best + tol);
            assert!(selection.score >= selection.rounded_score);
            assert!(selection.relaxation.score <= selection.relaxation.bound + tol);
            if selection.score >= best - tol {
                optimal += 1;
            }
            worst_gap = worst_gap.max(best - selection.score);
            worst_bound = worst_bound.max(selection.relaxation.bound - best);
        }
        eprintln!(
            "{criterion:?}: optimal in {optimal}/{problems}, worst selection gap {worst_gap:.3e}, worst bound gap {worst_bound:.3e}"
        );
        assert!(
            optimal * 10 >= problems * 9,
            "{criterion:?}: {optimal}/{problems}"
        );
    }
}

#[test]
fn exhaustive_search_refuses_huge_enumerations() {
    let problem = random_problem(1, 2, 40, 20);
    assert!(matches!(
        exhaustive(&problem, Criterion::DOptimal, 1e6),
        Err(ConvexError::TooManySubsets { .. })
    ));
}

#[test]
fn rounding_takes_the_largest_weights() {
    let w = DVector::from_vec(vec![0.2, 0.9, 0.5, 0.9, 0.1]);
    assert_eq!(round(&w, 3), vec![1, 2, 3]);
}

#[cfg(feature = "sdp")]
#[test]
fn conic_relaxations_agree_with_the_newton_and_cutting_plane_solutions() {
    for seed in 0..10 {
        let problem = random_problem(500 + seed, 3, 8, 3);
        for criterion in [
            Criterion::DOptimal,
            Criterion::AOptimal,
            Criterion::EOptimal,
        ] {
            let newton = relax(&problem, criterion, RelaxationMethod::Barrier).unwrap();
            let conic = relax(&problem, criterion, RelaxationMethod::Conic).unwrap();
            let scale = 1.0 + newton.score.abs();
            assert!(
                (newton.score - conic.score).abs() < 1e-5 * scale,
                "{criterion:?} {seed}: {} vs {}",
                newton.score,
                conic.score
            );
            // each bound is valid for the other's relaxed optimum
            assert!(conic.bound >= newton.score - 1e-9 * scale);
            assert!(newton.bound >= conic.score - 1e-9 * scale);
        }
    }
}

/// The full study of the book (m = 16, n = 5, k = 4..8, 100 problems per criterion):
/// `cargo test -p estimation-core --lib full_selection_study -- --ignored --nocapture`.
/// The default-run test above is the same check at m = 10.
#[test]
#[ignore]
fn full_selection_study() {
    for criterion in [
        Criterion::DOptimal,
        Criterion::AOptimal,
        Criterion::EOptimal,
    ] {
        let (mut optimal, mut rounded_optimal) = (0, 0);
        let (mut gaps, mut bound_gaps, mut certified) = (Vec::new(), Vec::new(), Vec::new());
        for seed in 0..100u64 {
            let k = 4 + (seed as usize % 5);
            let problem = random_problem(5000 + seed, 5, 16, k);
            let (_, best) = exhaustive(&problem, criterion, 1e6).unwrap();
            let selection = select(&problem, criterion, RelaxationMethod::Barrier).unwrap();
            let tol = 1e-9 * (1.0 + best.abs());
            assert!(selection.relaxation.bound >= best - tol);
            assert!(selection.score <= best + tol);
            optimal += usize::from(selection.score >= best - tol);
            rounded_optimal += usize::from(selection.rounded_score >= best - tol);
            gaps.push(best - selection.score);
            bound_gaps.push(selection.relaxation.bound - best);
            certified.push(selection.gap());
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        println!(
            "| {criterion:?} | {optimal}/100 | {rounded_optimal}/100 | {:.2e} | {:.2e} | {:.3e} | {:.3e} | {:.3e} |",
            mean(&gaps),
            max(&gaps),
            mean(&bound_gaps),
            max(&bound_gaps),
            mean(&certified)
        );
    }
}

/// Many nearly equal rank-deficient candidates (the shape of ZUPTs at every epoch at rest):
/// three directions of a 6-state model, each offered ten times with perturbations of 1e-7
/// and σ = 0.01, so that the information `I + Σ z_i A_i` stays singular-but-for-the-prior in
/// three directions and the Newton system of the barrier is nearly singular. The method
/// must end (the test would hang otherwise) with a certificate valid for the exhaustive
/// optimum, and close it to the tolerance.
#[test]
fn nearly_identical_rank_deficient_candidates_end_with_a_valid_bound() {
    let mut rng = StdRng::seed_from_u64(9);
    let candidates: Vec<Candidate> = (0..30)
        .map(|i| {
            let mut h = DMatrix::zeros(1, 6);
            h[(0, i % 3)] = 1.0;
            for j in 0..6 {
                let e: f64 = StandardNormal.sample(&mut rng);
                h[(0, j)] += 1e-7 * e;
            }
            Candidate {
                h,
                r: DMatrix::from_element(1, 1, 1e-4),
            }
        })
        .collect();
    for criterion in [Criterion::DOptimal, Criterion::AOptimal] {
        let problem = SelectionProblem::new(&DMatrix::identity(6, 6), &candidates, 4).unwrap();
        let selection = select(&problem, criterion, RelaxationMethod::Barrier).unwrap();
        let (_, best) = exhaustive(&problem, criterion, 1e5).unwrap();
        let tol = 1e-9 * (1.0 + best.abs());
        let r = &selection.relaxation;
        assert!(r.bound >= best - tol, "{criterion:?}: {} < {best}", r.bound);
        assert!(selection.score <= best + tol && selection.score >= best - tol);
        assert!(r.weights.iter().all(|&w| w > 0.0 && w < 1.0));
        assert!((r.weights.sum() - 4.0).abs() < 1e-9);
        assert!(
            r.bound - r.score <= 1e-6 * (1.0 + r.score.abs()),
            "{criterion:?}: gap {}",
            r.bound - r.score
        );
    }
}
