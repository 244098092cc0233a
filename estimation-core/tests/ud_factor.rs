//! The UD factorization: the seed's exercise, zero and negative pivots, and property tests
//! that `U` is unit upper triangular, `D ≥ 0` and `U D Uᵀ = P`.

use crate::ud_common;

use estimation_core::EstimationError;
use estimation_core::ud::UdFactors;
use nalgebra::{DMatrix, Matrix2, Vector2};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use ud_common::Rng;

#[test]
fn seed_exercise_m_equals_v_vt() {
    // Day 3 Seg. 1, exercises 1–2: v = [1, −2]ᵀ, M = v vᵀ; worked by hand in the book:
    // U = [[1, −1/2], [0, 1]], D = diag(0, 4)
    let v = Vector2::new(1.0f64, -2.0);
    let m = v * v.transpose();
    assert_eq!(m, Matrix2::new(1.0, -2.0, -2.0, 4.0));
    let f = UdFactors::factor(&m, "M").unwrap();
    assert_eq!(f.u, Matrix2::new(1.0, -0.5, 0.0, 1.0));
    assert_eq!(f.d, Vector2::new(0.0, 4.0));
    assert_eq!(f.reconstruct(), m);
    // the same in f32 (all numbers dyadic: exact too)
    let f32f = UdFactors::factor(&m.map(|x| x as f32), "M").unwrap();
    assert_eq!(f32f.d, Vector2::new(0.0f32, 4.0));
    // M is only semi-definite (erratum: the notes say "positive definite"): M [2, 1]ᵀ = 0
    assert_eq!(m * Vector2::new(2.0, 1.0), Vector2::zeros());
}

#[test]
fn zero_pivot_with_columns_to_its_left() {
    // the seed's listing computes U(1,2) = 0/0 here; we keep U unit upper triangular
    let p = Matrix2::new(1.0f64, 0.0, 0.0, 0.0);
    let f = UdFactors::factor(&p, "P").unwrap();
    assert_eq!(f.u, Matrix2::identity());
    assert_eq!(f.d, Vector2::new(1.0, 0.0));
    assert_eq!(f.reconstruct(), p);
}

#[test]
fn negative_pivot_reports_index_and_value() {
    // eigenvalues 3 and −1: the last pivot is 2, the first 1 − 4/2 = −1
    let p = Matrix2::new(1.0f64, 2.0, 2.0, 2.0);
    assert_eq!(
        UdFactors::factor(&p, "P"),
        Err(EstimationError::NotPositiveDefinite {
            what: "P",
            index: 0,
            pivot: -1.0
        })
    );
    let nan = Matrix2::new(1.0f64, 0.0, 0.0, f64::NAN);
    assert!(matches!(
        UdFactors::factor(&nan, "P"),
        Err(EstimationError::NotFinite { .. })
    ));
}

fn check(p: &DMatrix<f64>, f: &UdFactors<f64, nalgebra::Dyn>) -> Result<(), TestCaseError> {
    let n = p.nrows();
    for j in 0..n {
        prop_assert!(f.d[j] >= 0.0);
        prop_assert_eq!(f.u[(j, j)], 1.0);
        for i in j + 1..n {
            prop_assert_eq!(f.u[(i, j)], 0.0);
        }
    }
    let err = (f.reconstruct() - p).norm() / p.norm();
    prop_assert!(
        err < 1e2 * n as f64 * f64::EPSILON,
        "‖UDUᵀ − P‖/‖P‖ = {err:e}"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(20_261_213),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn factors_of_spd_matrices(n in 1usize..=9, seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        let a = DMatrix::from_fn(n, n, |_, _| rng.normal());
        let p = &a * a.transpose() + DMatrix::identity(n, n) * 1e-3;
        let f = UdFactors::factor(&p, "P").unwrap();
        check(&p, &f)?;
    }

    #[test]
    fn factors_of_rank_deficient_psd_matrices(n in 2usize..=9, rank in 1usize..=8, seed in any::<u64>()) {
        // P = A Aᵀ with A n × rank and entries small integers: P exact in f64 and
        // exactly singular when rank < n, so the zero pivots are met exactly or to round-off
        let rank = rank.min(n - 1);
        let mut rng = Rng::new(seed);
        let a = DMatrix::from_fn(n, rank, |_, _| (rng.unit_open() * 7.0).floor() - 3.0);
        let p = &a * a.transpose();
        prop_assume!(p.norm() > 0.0);
        match UdFactors::factor(&p, "P") {
            Ok(f) => {
                check(&p, &f)?;
                let small = f.d.iter().filter(|&&d| d < 1e-9 * p.norm()).count();
                prop_assert!(small >= n - rank, "{small} tiny pivots, rank {rank}");
            }
            // known limitation (book, "The UD filter"): with several zero pivots, round-off in
            // earlier columns can push a zero pivot below −n ε P_jj; it is reported, and only
            // at the round-off level of P
            Err(EstimationError::NotPositiveDefinite { pivot, .. }) => {
                prop_assert!(pivot.abs() < 1e-10 * p.norm(), "pivot {pivot:e}, ‖P‖ {}", p.norm());
            }
            Err(e) => prop_assert!(false, "unexpected {e:?}"),
        }
    }
}
