//! The classic results for a stationary INS, derived in the book chapter
//! (observability.md, "The INS cases from ins-models"), checked against the `ins-models`
//! dynamics matrix and the tool.
//!
//! At rest, level, heading north (body FRD: x north, y east, z down, so
//! `C_B^L = [[0,1,0],[1,0,0],[0,0,−1]]`, `C_B^L b = (b_y, b_x, −b_z)`), with
//! `f^L = (0, 0, g)`, `ω_IE^L = (0, a, b)`, `a = Ω cos L`, `b = Ω sin L`, `k = g/R`, the
//! unobservable subspace (largest `F`-invariant subspace in `ker H`) is spanned by:
//!
//! - position aiding, 15 states (3): `ψ_E = 1, ΔB_ax = −g, ΔB_gx = −b, ΔB_gz = −a`;
//!   `ψ_N = 1, ΔB_ay = g, ΔB_gy = b`; `ψ_U = 1, ΔB_gy = −a`;
//! - velocity aiding, 15 states (6): those three, and `ΔR_E = 1, ΔB_ay = k`;
//!   `ΔR_N = 1, ΔB_ax = k`; `ΔR_U = 1, ΔB_az = 2k`;
//! - 9 states: position aiding none (gyrocompassing); velocity aiding one, the longitude
//!   error `ΔR_E = −R cos L, ψ_N = cos L, ψ_U = sin L`;
//! - 21 states: the 15-state directions plus, at rest, the scale factors whose input is
//!   zero (`ΔK_ax`, `ΔK_ay`, `ΔK_gy`) and the balances `ΔK_i = 1, ΔB_i = −u_i` with the
//!   nonzero inputs `u = ω^B = (a, 0, −b)`, `u = f^B = (0, 0, −g)`.

use super::Scale;
use super::ins::{Aid, InsCase, InsModel, TrajectoryKind};
use super::ins_analysis::analyze;
use estimation_core::observability::{Analyzer, StateScaling, Tolerance, largest_principal_angle};
use ins_models::attitude::Euler;
use ins_models::error_model::{
    FifteenStateModel, NavPoint, NineStateModel, StochasticModel, TwentyOneStateModel, WhiteNoise,
};
use nalgebra::{DMatrix, DVector};

const LAT: f64 = 30.0;

fn nav() -> NavPoint<f64> {
    NavPoint::stationary_wgs84(
        LAT.to_radians(),
        20.0,
        Euler::new(0.0, 0.0, 0.0).to_dcm_enu(),
    )
}

/// `(a, b, g, k, R)` at the stationary point.
fn constants(p: &NavPoint<f64>) -> (f64, f64, f64, f64, f64) {
    let w = p.earth_rate_l();
    let g = p.earth.gravity;
    let r = p.earth.gravity_radius;
    (w[1], w[2], g, g / r, r)
}

fn direction(n: usize, entries: &[(usize, f64)]) -> DVector<f64> {
    let mut z = DVector::zeros(n);
    for &(i, v) in entries {
        z[i] = v;
    }
    z
}

/// The analytic directions, in state units, for `n` states and the aid.
fn analytic(n: usize, aid: Aid, p: &NavPoint<f64>) -> Vec<DVector<f64>> {
    let (a, b, g, k, r) = constants(p);
    let lat = LAT.to_radians();
    let (bg, ba, kg, ka) = (9, 12, 15, 18);
    let mut out = Vec::new();
    if n == 9 {
        if aid == Aid::GnssVelocity {
            out.push(direction(
                n,
                &[(0, -r * lat.cos()), (7, lat.cos()), (8, lat.sin())],
            ));
        }
        return out;
    }
    out.push(direction(n, &[(6, 1.0), (ba, -g), (bg, -b), (bg + 2, -a)]));
    out.push(direction(n, &[(7, 1.0), (ba + 1, g), (bg + 1, b)]));
    out.push(direction(n, &[(8, 1.0), (bg + 1, -a)]));
    if aid == Aid::GnssVelocity {
        out.push(direction(n, &[(0, 1.0), (ba + 1, k)]));
        out.push(direction(n, &[(1, 1.0), (ba, k)]));
        out.push(direction(n, &[(2, 1.0), (ba + 2, 2.0 * k)]));
    }
    if n == 21 {
        let w_b = p.angular_rate_b;
        let f_b = p.specific_force_b;
        for i in 0..3 {
            for (sf, bias, u) in [(kg, bg, w_b[i]), (ka, ba, f_b[i])] {
                if u.abs() < 1e-300 {
                    out.push(direction(n, &[(sf + i, 1.0)]));
                } else {
                    out.push(direction(n, &[(sf + i, 1.0), (bias + i, -u)]));
                }
            }
        }
    }
    out
}

fn f_matrix(n: usize, p: &NavPoint<f64>) -> DMatrix<f64> {
    let rc = StochasticModel::RandomConstant;
    let w = WhiteNoise::default();
    match n {
        9 => DMatrix::from_column_slice(
            9,
            9,
            NineStateModel::canonical(w)
                .unwrap()
                .dynamics_matrix(p)
                .as_slice(),
        ),
        15 => DMatrix::from_column_slice(
            15,
            15,
            FifteenStateModel::with_biases(w, rc, rc)
                .unwrap()
                .dynamics_matrix(p)
                .as_slice(),
        ),
        _ => DMatrix::from_column_slice(
            21,
            21,
            TwentyOneStateModel::with_biases_and_scale_factors(w, rc, rc, rc)
                .unwrap()
                .dynamics_matrix(p)
                .as_slice(),
        ),
    }
}

const CASES: [(InsModel, usize, Aid, usize); 6] = [
    (InsModel::Ins9, 9, Aid::GnssPosition, 0),
    (InsModel::Ins9, 9, Aid::GnssVelocity, 1),
    (InsModel::Ins15, 15, Aid::GnssPosition, 3),
    (InsModel::Ins15, 15, Aid::GnssVelocity, 6),
    (InsModel::Ins21, 21, Aid::GnssPosition, 9),
    (InsModel::Ins21, 21, Aid::GnssVelocity, 12),
];

/// The derived directions satisfy `F z = 0` and `H z = 0` for the `ins-models` F: they are
/// unobservable (constant and unmeasured), whatever the tool says.
#[test]
fn derived_directions_are_invariant_and_unmeasured() {
    let p = nav();
    for (_, n, aid, count) in CASES {
        let f = f_matrix(n, &p);
        let (h, _) = aid.matrices(n);
        let z = analytic(n, aid, &p);
        assert_eq!(z.len(), count, "{n} states, {aid:?}");
        for v in &z {
            // relative to the size of the terms that cancel
            let scale = (f.abs() * v.abs()).amax().max(1e-30);
            assert!(
                (&f * v).amax() <= 1e-12 * scale,
                "{n} {aid:?}: F z = {}",
                &f * v
            );
            assert_eq!((&h * v).amax(), 0.0);
        }
    }
}

/// The tool finds exactly the derived subspace, for the time-invariant pair at rest and for
/// the simulated static trajectory (time-varying, 300 epochs).
#[test]
fn tool_recovers_the_derived_subspace() {
    let p = nav();
    for (model, n, aid, count) in CASES {
        let sigma = super::ins::prior_std(n);
        let scaling = StateScaling::from_units(&sigma).unwrap();
        let z = analytic(n, aid, &p);
        let expected = DMatrix::from_fn(n, count, |i, j| z[j][i] / sigma[i]);
        // time-invariant pair Φ = e^{FΔt}
        let f = f_matrix(n, &p);
        let phi = (&f * 1.0).exp();
        let (h, _) = aid.matrices(n);
        let layout = InsCase::new(model, aid, TrajectoryKind::Static, 10.0)
            .unwrap()
            .layout;
        let analyzer = Analyzer::new(layout)
            .with_scaling(scaling)
            .unwrap()
            .with_tolerance(Tolerance::Default)
            .unwrap();
        let pair = analyzer.analyze_pair(&phi, &h).unwrap();
        assert_eq!(pair.rank(), n - count, "{model:?} {aid:?} pair");
        let angle = largest_principal_angle(&pair.null_space_scaled(), &expected).unwrap();
        assert!(angle < 1e-8, "{model:?} {aid:?} pair: angle {angle:e}");
        // the simulated static trajectory, 150 epochs of 2 s (with 10 s epochs the
        // velocity-aided 15-state stack shows one spurious rank above the threshold)
        let case = InsCase::new(model, aid, TrajectoryKind::Static, 2.0).unwrap();
        let a = analyze(&case, Scale::Prior, Tolerance::Default).unwrap();
        let r = a.report();
        assert_eq!(r.rank(), n - count, "{model:?} {aid:?} trajectory");
        let angle = largest_principal_angle(&r.null_space_scaled(), &expected).unwrap();
        // perturbation bound of a null space (Wedin): rounding ε‖𝒪‖ over the gap to the
        // weakest observable singular value; the longitude direction of the 9-state
        // velocity-aided case sits next to a weak (gravity-gradient) direction
        let s = r.singular_values();
        let bound = (1e3 * f64::EPSILON * s[0] / s[r.rank() - 1]).max(1e-8);
        assert!(
            angle < bound && angle < 1e-6,
            "{model:?} {aid:?} trajectory: angle {angle:e}, bound {bound:e}"
        );
        // and every static leg's own premise of the stripping theorem holds
        assert!(a.legs.iter().all(|l| l.premise_residual < 1e-12));
    }
}
