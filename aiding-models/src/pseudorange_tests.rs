//! Evidence for the pseudorange and rate models: num-dual H against central differences and
//! the first-order closed form, and the predicted measurement of a perturbed state against
//! the simulator's exact light-time geometry.

use super::*;
use crate::aid::linearize;
use crate::constellation::{Constellation, ConstellationDesign, Visibility, earth_rotation};
use crate::pseudorange_simulator::{RATE_STEP, exact_range};
use crate::testing::{Case, cases};
use estimation_core::jacobian::{central_difference, measurement_jacobian};
use ins_models::earth::{c_enu_to_ecef, earth_rate_enu, ecef_to_geodetic};

const N: usize = 17;

fn receiver(c: &Case) -> Receiver {
    Receiver {
        ins_geodetic: c.geodetic,
        ins_velocity_enu: c.v_enu,
        c_b_l: c.c_b_l,
        omega_ib_b: c.omega_ib_b,
        lever_arm_b: c.lever_arm_b,
        clock: Vector2::new(1234.5, -0.8),
        clock_model: ReceiverClock::TCXO,
        index: ErrorStateIndex {
            gyro_bias: Some(9),
            ..ErrorStateIndex::NINE
        },
        clock_index: 15,
    }
}

/// The 15-state error of the case plus clock errors (3 m, 0.1 m/s).
fn error(c: &Case) -> SVector<f64, N> {
    let e = c.error_15();
    SVector::from_fn(|i, _| match i {
        15 => 3.0,
        16 => 0.1,
        _ => e[i],
    })
}

/// The satellites above 5° at the case's position at t = 1000 s.
fn satellites(c: &Case) -> Vec<Transmission> {
    let constellation = Constellation::walker(&ConstellationDesign::GPS);
    let g = c.geodetic;
    let r = geodetic_to_ecef(g[0], g[1], g[2]);
    let vis = Visibility {
        mask: 5f64.to_radians(),
        windows: vec![],
    };
    vis.tracked(&constellation, 1000.0, &r)
}

#[test]
fn jacobians_match_central_differences_and_the_first_order_closed_form() {
    let mut checked = 0;
    for c in cases() {
        let rx = receiver(&c);
        let x = error(&c);
        let c_l_e = c_enu_to_ecef(c.geodetic[0], c.geodetic[1]);
        for sat in satellites(&c) {
            let range = Pseudorange {
                receiver: rx,
                satellite: sat,
                pseudorange: 2.2e7,
                sigma: 3.0,
            };
            let rate = PseudorangeRate {
                receiver: rx,
                satellite: sat,
                rate: 100.0,
                sigma: 0.05,
            };
            // at a nonzero error state, num-dual against central differences
            let h_range = measurement_jacobian(&range, &x).1;
            // step 1e-3: a 2.6e7 m coordinate carries 3e-9 m of round-off per operation, a
            // few operations over a 2e-3 difference give ≈ 1e-5 in the quotient
            let fd_range = central_difference(|x| range.predict(x), &x, 1e-3);
            let worst = (h_range - fd_range).abs().max();
            assert!(worst < 2e-5, "pseudorange H vs differences: {worst}");
            let h_rate = measurement_jacobian(&rate, &x).1;
            let fd_rate = central_difference(|x| rate.predict(x), &x, 1e-4);
            let worst = (h_rate - fd_rate).abs().max();
            assert!(worst < 1e-7, "rate H vs differences: {worst}");
            // at δx = 0: ∂ρ/∂ΔR = ∂ρ̇/∂δv = uᵀ C_L^E (up to the Sagnac term, ω r_s/c ≈ 6e-6),
            // ∂ρ/∂δb = ∂ρ̇/∂δd = 1, ∂ρ/∂δd = ∂ρ̇/∂δb = 0
            let lin_range: crate::Linearized<N, 1> = linearize(&range);
            let lin_rate: crate::Linearized<N, 1> = linearize(&rate);
            let r_a = rx.antenna_position(&SVector::<f64, N>::zeros());
            let u = (sat.position - r_a).normalize();
            let u_l = (c_l_e.transpose() * u).transpose();
            let pos = lin_range.h.fixed_view::<1, 3>(0, 0);
            assert!((pos - u_l).abs().max() < 1e-5, "{pos} vs {u_l}");
            // ∂ρ/∂ψ = uᵀ C_L^E [(Ĉ_B^L l)×] (exp([ψ×]) a ≈ a − [a×] ψ, ∂ρ/∂r_a = −uᵀ)
            let att = lin_range.h.fixed_view::<1, 3>(0, 6);
            let expected = (c_l_e.transpose() * u).transpose()
                * ins_models::attitude::skew(&(c.c_b_l * c.lever_arm_b));
            // (the Sagnac term adds ≈ ω_ie |r_s| |l| / c ≈ 1.3e-5 for a 2 m lever arm)
            assert!((att - expected).abs().max() < 3e-5, "{att} vs {expected}");
            let vel = lin_rate.h.fixed_view::<1, 3>(0, 3);
            assert!((vel - u_l).abs().max() < 1e-5, "{vel} vs {u_l}");
            assert_eq!((lin_range.h[15], lin_range.h[16]), (1.0, 0.0));
            assert_eq!((lin_rate.h[15], lin_rate.h[16]), (0.0, 1.0));
            assert_eq!(lin_range.r[(0, 0)], 9.0);
            checked += 1;
        }
    }
    assert!(checked > 60, "{checked}");
    assert_eq!(Pseudorange::appended_states(), &[CLOCK_BLOCK]);
}

/// The true antenna ECEF position and velocity of a computed state perturbed by `δx`.
fn true_antenna(c: &Case, x: &SVector<f64, N>) -> (Vector3<f64>, Vector3<f64>) {
    let g = c.geodetic;
    let c_l_e = c_enu_to_ecef(g[0], g[1]);
    let dr = Vector3::new(x[0], x[1], x[2]);
    let psi = Vector3::new(x[6], x[7], x[8]);
    let r_true = geodetic_to_ecef(g[0], g[1], g[2]) - c_l_e * dr;
    let (lat, lon, _) = ecef_to_geodetic(&r_true);
    // the true attitude and velocity in the true local frame
    let c_true_l_e = c_enu_to_ecef(lat, lon);
    let c_b_e = c_l_e * true_attitude(&c.c_b_l, &psi);
    let v_e = c_l_e * (c.v_enu - Vector3::new(x[3], x[4], x[5]));
    let omega_true = c.omega_ib_b - Vector3::new(x[9], x[10], x[11]);
    let w_ie_b = c_b_e.transpose() * c_true_l_e * earth_rate_enu(lat);
    let v_a = v_e + c_b_e * (omega_true - w_ie_b).cross(&c.lever_arm_b);
    (r_true + c_b_e * c.lever_arm_b, v_a)
}

/// A computed state off the truth by δx: the model's h(δx), with the clock b̂ + δb, must equal
/// the exact light-time pseudorange of the true antenna with the true clock, to the order of
/// the neglected terms (second order in ΔR, ψ; the first-order Sagnac formula).
#[test]
fn predicted_measurements_of_a_perturbed_state_equal_the_exact_geometry() {
    let constellation = Constellation::walker(&ConstellationDesign::GPS);
    for c in cases() {
        let rx = receiver(&c);
        let x = error(&c);
        let (r_a, v_a) = true_antenna(&c, &x);
        let (bias, drift) = (rx.clock[0] + x[15], rx.clock[1] + x[16]);
        for sat in satellites(&c) {
            let k = sat.satellite;
            let tx = constellation.transmission(k, 1000.0, &r_a).unwrap();
            let exact = (earth_rotation(tx.travel_time) * tx.position - r_a).norm() + bias;
            let range = Pseudorange {
                receiver: rx,
                satellite: tx,
                pseudorange: 0.0,
                sigma: 1.0,
            };
            let predicted = range.predict(&x)[0];
            assert!((predicted - exact).abs() < 2e-3, "{}", predicted - exact);
            let ahead = exact_range(
                &constellation,
                k,
                1000.0 + RATE_STEP,
                &(r_a + v_a * RATE_STEP),
            );
            let behind = exact_range(
                &constellation,
                k,
                1000.0 - RATE_STEP,
                &(r_a - v_a * RATE_STEP),
            );
            let exact_rate = (ahead.unwrap() - behind.unwrap()) / (2.0 * RATE_STEP) + drift;
            let rate = PseudorangeRate {
                receiver: rx,
                satellite: tx,
                rate: 0.0,
                sigma: 1.0,
            };
            // neglected: the rate of the travel time, |u·v_s| τ̇ ≈ 800 · 3e-6 m/s, and the
            // second-order terms of the lever-arm velocity in ψ
            let predicted = rate.predict(&x)[0];
            assert!(
                (predicted - exact_rate).abs() < 5e-3,
                "{}",
                predicted - exact_rate
            );
        }
    }
}
