//! The Schmidt–Kalman consider filter on a random walk observed through an unknown constant
//! bias: `x = [a, b]`, `a_{k+1} = a_k + w`, `b` constant, `z = a + b + v`, the bias `b`
//! considered. Monte Carlo (seeded) evidence that
//! - the consider covariance is never smaller than the optimal filter's (`P_c − P_opt ⪰ 0`),
//! - it is the true error covariance: the NEES of the full state averages `n = 2`,
//! - ignoring the bias instead (a one-state filter) is overconfident (NEES of `a` ≫ 1);
//! - the UD consider filter (`ud::UdConsider`) gives the same estimates and covariances.

use estimation_core::filter::{Consider, Filter, Gate, Joseph, Kalman};
use estimation_core::random::SplitMix64;
use estimation_core::ud::UdConsider;
use nalgebra::{Matrix1, Matrix1x2, Matrix2, SymmetricEigen, Vector1, Vector2};

const Q_A: f64 = 0.01;
const R: f64 = 0.1;
const P_A0: f64 = 1.0;
const P_B0: f64 = 0.25;
const STEPS: usize = 50;
const RUNS: usize = 200;

#[test]
fn consider_covariance_is_conservative_and_consistent() {
    let mut g = SplitMix64::new(31);
    let phi = Matrix2::identity();
    let q = Matrix2::new(Q_A, 0.0, 0.0, 0.0);
    let h = Matrix1x2::new(1.0, 1.0);
    let r = Matrix1::new(R);
    let p0 = Matrix2::new(P_A0, 0.0, 0.0, P_B0);
    let mut nees_sum = [0.0f64; STEPS];
    let mut naive_sum = [0.0f64; STEPS];
    let mut consider_a_sum = [0.0f64; STEPS];
    for _ in 0..RUNS {
        let (mut a, b) = (P_A0.sqrt() * g.normal(), P_B0.sqrt() * g.normal());
        let mut cons = Consider::new(Vector2::zeros(), p0, &[1]).unwrap();
        let mut ud_cons = UdConsider::new(Vector2::zeros(), p0, &[1]).unwrap();
        let mut opt = Kalman::new(Vector2::zeros(), p0, Joseph).unwrap();
        // the bias ignored: a one-state filter of z = a + v
        let mut naive = Kalman::new(Vector1::zeros(), Matrix1::new(P_A0), Joseph).unwrap();
        for k in 0..STEPS {
            a += Q_A.sqrt() * g.normal();
            let z = a + b + R.sqrt() * g.normal();
            cons.propagate(phi * cons.state(), &phi, &q).unwrap();
            opt.propagate(phi * opt.state(), &phi, &q).unwrap();
            let xn = *naive.state();
            naive
                .propagate(xn, &Matrix1::new(1.0), &Matrix1::new(Q_A))
                .unwrap();
            let nu = Vector1::new(z) - h * cons.state();
            cons.correct(&nu, &h, &r, Gate::None).unwrap();
            ud_cons.propagate(phi * ud_cons.state(), &phi, &q).unwrap();
            let nu = Vector1::new(z) - h * ud_cons.state();
            ud_cons.correct(&nu, &h, &r, Gate::None).unwrap();
            let nu = Vector1::new(z) - h * opt.state();
            opt.correct(&nu, &h, &r, Gate::None).unwrap();
            let nu = Vector1::new(z - naive.state()[0]);
            naive
                .correct(&nu, &Matrix1::new(1.0), &r, Gate::None)
                .unwrap();

            // conservative: P_consider − P_optimal is positive semi-definite
            let diff = cons.covariance() - opt.covariance();
            let min_eig = SymmetricEigen::new(diff).eigenvalues.min();
            assert!(min_eig > -1e-12, "step {k}: {min_eig}");
            // the bias block is never reduced
            assert_eq!(cons.covariance()[(1, 1)], P_B0);
            assert_eq!(cons.state()[1], 0.0);
            // the UD form: the same filter (the bias block restored to rounding)
            assert_eq!(ud_cons.state()[1], 0.0);
            assert!((ud_cons.covariance() - cons.covariance()).norm() < 1e-13);
            assert!((ud_cons.state() - cons.state()).norm() < 1e-12);

            let p = cons.covariance();
            let e = Vector2::new(a, b) - cons.state();
            nees_sum[k] += (e.transpose() * p.try_inverse().unwrap() * e)[0];
            let ea = a - cons.state()[0];
            consider_a_sum[k] += ea * ea / p[(0, 0)];
            let en = a - naive.state()[0];
            naive_sum[k] += en * en / naive.covariance()[(0, 0)];
        }
    }
    let runs = RUNS as f64;
    // per step: the average of RUNS χ²(2) values; 99.9 % two-sided bounds ≈ [1.53, 2.47]
    for (k, s) in nees_sum.iter().enumerate() {
        let mean = s / runs;
        assert!((1.45..2.6).contains(&mean), "step {k}: NEES {mean}");
    }
    let overall = nees_sum.iter().sum::<f64>() / (runs * STEPS as f64);
    assert!((1.8..2.2).contains(&overall), "mean NEES {overall}");
    // the estimated state alone: consistent for the consider filter (χ²(1) mean 1) …
    let cons_a = consider_a_sum.iter().sum::<f64>() / (runs * STEPS as f64);
    assert!((0.85..1.15).contains(&cons_a), "{cons_a}");
    // … and badly overconfident when the bias is ignored
    let naive = naive_sum[STEPS / 2..].iter().sum::<f64>() / (runs * (STEPS / 2) as f64);
    assert!(naive > 3.0, "{naive}");
}
