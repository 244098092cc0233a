//! Closed forms derived in the book's chapters "Theory and reality" and "Nine states are not
//! enough", checked against the project's code (Van Loan discretization, the Kalman filter).

use estimation_core::filter::{Filter, Gate, Joseph, Kalman};
use estimation_core::model::ContinuousLinear;
use nalgebra::{Matrix1, Matrix2, Vector1};

// ANCHOR: clock
/// Receiver clock: bias `b` [m] and drift `d` [m/s], `ḃ = d + w_b`, `ḋ = w_d` (psd q_b, q_d).
/// Closed form: `Φ = [[1, Δt], [0, 1]]`,
/// `Q_d = [[q_b Δt + q_d Δt³/3, q_d Δt²/2], [q_d Δt²/2, q_d Δt]]`; Van Loan agrees.
#[test]
fn clock_model_discretization_closed_form() {
    let (qb, qd) = (0.1f64, 0.02f64);
    let model = ContinuousLinear {
        f: Matrix2::new(0.0, 1.0, 0.0, 0.0),
        g: Matrix2::identity(),
        qc: Matrix2::new(qb, 0.0, 0.0, qd),
    };
    for dt in [0.01f64, 1.0, 30.0] {
        let (phi, q) = model.discretize(dt).unwrap();
        let phi_closed = Matrix2::new(1.0, dt, 0.0, 1.0);
        let q_closed = Matrix2::new(
            qb * dt + qd * dt.powi(3) / 3.0,
            qd * dt * dt / 2.0,
            qd * dt * dt / 2.0,
            qd * dt,
        );
        assert!((phi - phi_closed).amax() < 1e-12 * dt.max(1.0));
        assert!(
            (q - q_closed).amax() < 1e-10 * q_closed.amax(),
            "{q} {q_closed}"
        );
    }
}
// ANCHOR_END: clock

// ANCHOR: gauss_markov
/// First-order Gauss–Markov bias `ḃ = −b/τ + w`, psd `2σ²/τ`: `Φ = e^{−Δt/τ}`,
/// `Q_d = σ²(1 − e^{−2Δt/τ})`, so the variance stays σ² in steady state.
#[test]
fn gauss_markov_discretization_closed_form() {
    let (sigma, tau) = (1e-3f64, 300.0f64);
    let model = ContinuousLinear {
        f: Matrix1::new(-1.0 / tau),
        g: Matrix1::identity(),
        qc: Matrix1::new(2.0 * sigma * sigma / tau),
    };
    for dt in [0.01f64, 1.0, 600.0] {
        let (phi, q) = model.discretize(dt).unwrap();
        let decay = (-dt / tau).exp();
        assert!((phi[(0, 0)] - decay).abs() < 1e-14);
        let q_closed = sigma * sigma * (1.0 - decay * decay);
        assert!(
            (q[(0, 0)] - q_closed).abs() < 1e-10 * q_closed,
            "{} {q_closed}",
            q[(0, 0)]
        );
        // steady state: σ² = Φ σ² Φ + Q_d
        assert!((decay * sigma * sigma * decay + q[(0, 0)] - sigma * sigma).abs() < 1e-18);
    }
}
// ANCHOR_END: gauss_markov

// ANCHOR: complementary
/// The complementary filter: an INS error that is a random walk (psd q) observed through
/// GNSS with white noise (psd r). The steady-state continuous Riccati equation
/// `0 = q − P²/r` gives `P = √(qr)` and the gain `K = √(q/r)`, the crossover frequency of
/// the low-pass `K/(s+K)` on GNSS and the high-pass `s/(s+K)` on the INS. The discrete
/// Kalman filter at a small step tends to both.
#[test]
fn complementary_filter_steady_state() {
    let (q, r, dt) = (0.04f64, 4.0f64, 0.01);
    let mut kf = Kalman::new(Vector1::new(0.0), Matrix1::new(100.0), Joseph).unwrap();
    let mut gain = 0.0;
    for _ in 0..20_000 {
        let p_prior = kf.covariance()[(0, 0)] + q * dt;
        kf.propagate(Vector1::new(0.0), &Matrix1::new(1.0), &Matrix1::new(q * dt))
            .unwrap();
        // white measurement noise of psd r sampled every dt has variance r/dt
        kf.correct(
            &Vector1::new(0.0),
            &Matrix1::new(1.0),
            &Matrix1::new(r / dt),
            Gate::None,
        )
        .unwrap();
        gain = p_prior / (p_prior + r / dt);
    }
    let p = kf.covariance()[(0, 0)];
    let (p_ss, k_ss) = ((q * r).sqrt(), (q / r).sqrt());
    println!(
        "P = {p:.5} (√(qr) = {p_ss:.5}), K/Δt = {:.5} 1/s (√(q/r) = {k_ss:.5})",
        gain / dt
    );
    assert!((p - p_ss).abs() < 0.01 * p_ss);
    assert!((gain / dt - k_ss).abs() < 0.01 * k_ss);
    // a lower-noise sensor never gives a larger posterior variance (information adds)
    let posterior = |r: f64| 1.0 / (1.0 / 1.0 + 1.0 / r);
    assert!(posterior(0.5) < posterior(1.0) && posterior(1.0) < posterior(2.0));
}
// ANCHOR_END: complementary
