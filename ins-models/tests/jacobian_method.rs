//! The three `F` methods agree, the generated code is used where it covers the model
//! (the 9/15/21-state layouts in the geographic, wander- and free-azimuth frames) and the
//! written-out `F` elsewhere.

use ins_models::error_model::*;
use ins_models::transport_rate::Azimuth;
use nalgebra::{Rotation3, SMatrix, Vector3};

fn nav(k: usize) -> NavPoint<f64> {
    let x = 1.0 + 0.37 * k as f64;
    NavPoint::wgs84(
        (0.3 * x).sin(),
        100.0 * x,
        Vector3::new(20.0, -5.0, 1.0) * x.cos(),
        *Rotation3::from_euler_angles(0.1 * x, -0.2, 2.0 * x).matrix(),
        Vector3::new(0.5, -0.2, -9.8) * x.cos(),
        Vector3::new(0.01, 0.02, -0.03) * x.sin(),
    )
}

fn agree<const N: usize>(m: &ErrorModel<N>, p: &NavPoint<f64>) {
    let by = |j| m.dynamics_matrix_by(j, p);
    let g: SMatrix<f64, N, N> = by(JacobianMethod::Generated);
    for j in [JacobianMethod::WrittenOut, JacobianMethod::NumDual] {
        let d = (by(j) - g).amax();
        assert!(d <= 1e-12 * g.amax(), "{}: {d:e}", j.name());
    }
}

#[test]
fn generated_covers_the_geographic_layouts_and_agrees() {
    let noise = WhiteNoise {
        accel_vrw: 1e-3,
        gyro_arw: 1e-5,
    };
    let gm = StochasticModel::GaussMarkov {
        sigma: 1e-4,
        correlation_time: 50.0,
    };
    let rc = StochasticModel::RandomConstant;
    let m9 = NineStateModel::canonical(noise).unwrap();
    let m15 = FifteenStateModel::with_biases(noise, gm, rc).unwrap();
    let m21 = TwentyOneStateModel::with_biases_and_scale_factors(noise, gm, rc, gm).unwrap();
    let m33 = ThirtyThreeStateModel::with_all_instrument_errors(noise, gm, rc, gm, rc).unwrap();
    for k in 0..50 {
        let p = nav(k);
        assert!(m9.generated_covers(&p) && m15.generated_covers(&p) && m21.generated_covers(&p));
        assert!(m9.dynamics_matrix_generated(&p).is_some());
        assert!(!m33.generated_covers(&p));
        assert!(m33.dynamics_matrix_generated(&p).is_none());
        agree(&m9, &p);
        agree(&m15, &p);
        agree(&m21, &p);
        agree(&m33, &p);
        // wander and free azimuth: generated for any wander angle, and equal to the others
        for azimuth in [Azimuth::WanderAzimuth, Azimuth::FreeAzimuth] {
            let mut q = p;
            q.azimuth = azimuth;
            q.wander_angle = 0.3 - 0.05 * k as f64;
            assert!(m9.generated_covers(&q) && m15.generated_covers(&q));
            assert!(m21.generated_covers(&q) && !m33.generated_covers(&q));
            assert_eq!(
                m21.dynamics_matrix_by(JacobianMethod::Generated, &q),
                m21.dynamics_matrix_generated(&q).unwrap()
            );
            agree(&m9, &q);
            agree(&m15, &q);
            agree(&m21, &q);
        }
        // a geographic point with a wander angle is not a frame the generator traced
        let mut q = p;
        q.wander_angle = 0.3;
        assert!(!m21.generated_covers(&q));
        assert_eq!(
            m21.dynamics_matrix_by(JacobianMethod::Generated, &q),
            m21.dynamics_matrix_written_out(&q)
        );
    }
    assert_eq!(JacobianMethod::default(), JacobianMethod::Generated);
}
