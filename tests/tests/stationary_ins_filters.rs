//! Cross-crate scenario: the 15-state psi-angle error model of `ins-models` (stationary INS,
//! position fixes at 1 Hz) run through every filter of `estimation-core`.
//!
//! Evidence: on this well-conditioned, realistic problem all filters (Joseph, conventional,
//! De Vries, sequential, UD) agree to round-off, and the Joseph filter is consistent with a
//! seeded simulation of the same linear model (time-averaged NEES near the state dimension).

use estimation_core::filter::{Conventional, DeVries, Filter, Gate, Joseph, Kalman, Sequential};
use estimation_core::random::SplitMix64;
use estimation_core::ud::Ud;
use ins_models::error_model::{
    FifteenStateModel, NavPoint, StochasticModel, WhiteNoise, discretize_van_loan,
};
use nalgebra::{Matrix3, SMatrix, SVector, SymmetricEigen};

const N: usize = 15;
type Mat = SMatrix<f64, N, N>;
type Vec15 = SVector<f64, N>;

/// A sample of N(0, C) for a PSD C (possibly singular: random-constant states).
fn sample(c: &Mat, rng: &mut SplitMix64) -> Vec15 {
    let eig = SymmetricEigen::new(*c);
    let mut w = Vec15::zeros();
    for i in 0..N {
        w += eig.eigenvectors.column(i) * (eig.eigenvalues[i].max(0.0).sqrt() * rng.normal());
    }
    w
}

struct Problem {
    phi: Mat,
    qd: Mat,
    h: SMatrix<f64, 3, N>,
    r: Matrix3<f64>,
    p0: Mat,
}

fn problem() -> Problem {
    let noise = WhiteNoise {
        accel_vrw: 1e-3,
        gyro_arw: 1e-5,
    };
    let gyro = StochasticModel::GaussMarkov {
        sigma: 5e-6,
        correlation_time: 3600.0,
    };
    let accel = StochasticModel::GaussMarkov {
        sigma: 5e-3,
        correlation_time: 3600.0,
    };
    let model = FifteenStateModel::with_biases(noise, gyro, accel).expect("valid model");
    let nav = NavPoint::stationary_wgs84(40f64.to_radians(), 1600.0, Matrix3::identity());
    let (phi, qd) = discretize_van_loan(
        &model.dynamics_matrix(&nav),
        &model.noise_density(&nav),
        1.0,
    )
    .expect("discretization");
    let mut h = SMatrix::<f64, 3, N>::zeros();
    h.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    let r = Matrix3::from_diagonal_element(0.5f64.powi(2));
    let sd = [
        1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 1e-3, 1e-3, 5e-3, 5e-6, 5e-6, 5e-6, 5e-3, 5e-3, 5e-3,
    ];
    let p0 = Mat::from_diagonal(&Vec15::from_iterator(sd.iter().map(|s| s * s)));
    Problem { phi, qd, h, r, p0 }
}

fn run<F: Filter<f64, nalgebra::Const<N>>>(
    mut f: F,
    p: &Problem,
    zs: &[SVector<f64, 3>],
) -> (Vec15, Mat) {
    for z in zs {
        let x_pred = p.phi * f.state();
        f.propagate(x_pred, &p.phi, &p.qd).expect("propagate");
        let nu = z - p.h * f.state();
        let report = f.correct(&nu, &p.h, &p.r, Gate::None).expect("update");
        assert!(report.accepted);
    }
    (*f.state(), f.covariance())
}

#[test]
fn every_filter_agrees_on_the_fifteen_state_ins_model() {
    let p = problem();
    let mut rng = SplitMix64::new(2026);
    let mut truth = sample(&p.p0, &mut rng);
    let mut zs = Vec::new();
    let mut truths = Vec::new();
    for _ in 0..600 {
        truth = p.phi * truth + sample(&p.qd, &mut rng);
        let v = SVector::<f64, 3>::from_fn(|_, _| 0.5 * rng.normal());
        zs.push(p.h * truth + v);
        truths.push(truth);
    }
    let x0 = Vec15::zeros();
    let (xj, pj) = run(Kalman::new(x0, p.p0, Joseph).unwrap(), &p, &zs);
    let others = [
        (
            "conventional",
            run(Kalman::new(x0, p.p0, Conventional).unwrap(), &p, &zs),
        ),
        (
            "devries",
            run(Kalman::new(x0, p.p0, DeVries).unwrap(), &p, &zs),
        ),
        (
            "sequential",
            run(Sequential::new(x0, p.p0, Joseph).unwrap(), &p, &zs),
        ),
        ("ud", run(Ud::new(x0, p.p0).unwrap(), &p, &zs)),
    ];
    for (name, (x, pp)) in &others {
        // relative to each state's own standard deviation (the states span 9 decades)
        for i in 0..N {
            let sd = pj[(i, i)].sqrt();
            assert!(
                (x[i] - xj[i]).abs() <= 1e-9 * sd,
                "{name}: x[{i}] {} vs {}",
                x[i],
                xj[i]
            );
            for j in 0..N {
                let scale = (pj[(i, i)] * pj[(j, j)]).sqrt();
                assert!(
                    (pp[(i, j)] - pj[(i, j)]).abs() <= 1e-9 * scale,
                    "{name}: P[{i},{j}]"
                );
            }
        }
    }

    // consistency of the Joseph filter against the seeded truth: time-averaged NEES
    let mut f = Kalman::new(x0, p.p0, Joseph).unwrap();
    let mut nees = 0.0;
    for (z, t) in zs.iter().zip(&truths) {
        let x_pred = p.phi * f.state();
        f.propagate(x_pred, &p.phi, &p.qd).unwrap();
        f.correct(&(z - p.h * f.state()), &p.h, &p.r, Gate::None)
            .unwrap();
        let e = f.state() - t;
        let chol = f.covariance().cholesky().expect("P positive definite");
        nees += e.dot(&chol.solve(&e));
    }
    let avg = nees / zs.len() as f64;
    assert!(
        avg > 0.5 * N as f64 && avg < 2.0 * N as f64,
        "average NEES {avg}"
    );
}
