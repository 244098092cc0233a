//! A stationary, level strapdown INS with position aiding: the classic observability
//! results, derived in the book chapter (observability.md, "The INS cases") and checked here
//! by name.
//!
//! Error model: the psi-angle equations of the notes (eqs. (25)–(27)) for a vehicle at rest
//! (`v = 0`, `Ω_EL = 0`), local level ENU, body axes rotated by the heading `yaw` about up:
//!
//! - `ΔṘ = δv`                                                     (25)
//! - `δv̇ = C_B^L b_a + f^L × ψ − (g/R)(ΔR_E, ΔR_N, 0) + (2g/R) ΔR_U u_U − 2 ω_IE × δv` (26)
//! - `ψ̇ = −ω_IE × ψ − C_B^L b_g`                                   (27)
//!
//! with `f^L = (0, 0, g)`, `ω_IE^L = (0, Ω cos L, Ω sin L)`, and the biases random constants.

use estimation_core::StateLayout;
use estimation_core::observability::{
    Analyzer, Epoch, Segment, StateScaling, Tolerance, filter_observability,
    largest_principal_angle, stripped_observability_matrix, stripping_condition,
    total_observability_matrix,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const G: f64 = 9.80665;
const R_EARTH: f64 = 6_371_000.0;
const OMEGA: f64 = 7.292_115e-5;
const LAT: f64 = std::f64::consts::FRAC_PI_4; // 45°

fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    // [w×] v = w × v
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

fn layout(biases: bool) -> StateLayout {
    let mut l = StateLayout::new()
        .with("position", &["δr_E", "δr_N", "δr_U"])
        .unwrap()
        .with("velocity", &["δv_E", "δv_N", "δv_U"])
        .unwrap()
        .with("attitude", &["ψ_E", "ψ_N", "ψ_U"])
        .unwrap();
    if biases {
        l = l
            .with("accel_bias", &["b_ax", "b_ay", "b_az"])
            .unwrap()
            .with("gyro_bias", &["b_gx", "b_gy", "b_gz"])
            .unwrap();
    }
    l
}

/// The continuous F of the stationary psi-angle model (9 or 15 states).
fn f_matrix(biases: bool, earth_rate: bool, yaw: f64) -> DMatrix<f64> {
    let n = if biases { 15 } else { 9 };
    let mut f = DMatrix::<f64>::zeros(n, n);
    let w = if earth_rate {
        Vector3::new(0.0, OMEGA * LAT.cos(), OMEGA * LAT.sin())
    } else {
        Vector3::zeros()
    };
    let fl = Vector3::new(0.0, 0.0, G);
    let (s, c) = yaw.sin_cos();
    let cbl = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    let put = |f: &mut DMatrix<f64>, r: usize, col: usize, m: &Matrix3<f64>| {
        f.view_mut((r, col), (3, 3)).copy_from(m);
    };
    put(&mut f, 0, 3, &Matrix3::identity()); // (25)
    let mut schuler = Matrix3::zeros();
    schuler[(0, 0)] = -G / R_EARTH;
    schuler[(1, 1)] = -G / R_EARTH;
    schuler[(2, 2)] = 2.0 * G / R_EARTH;
    put(&mut f, 3, 0, &schuler); // (26): −(g/R) ΔR_H + (2g/R) δh u_R
    put(&mut f, 3, 3, &(-2.0 * skew(&w))); // (26): −2 ω_IE × δv
    put(&mut f, 3, 6, &skew(&fl)); // (26): a_sf × ψ
    put(&mut f, 6, 6, &(-skew(&w))); // (27): −Ω_IE ψ
    if biases {
        put(&mut f, 3, 9, &cbl); // (26): C_B^L δa
        put(&mut f, 6, 12, &(-cbl)); // (27): −C_B^L δω
    }
    f
}

fn position_h(n: usize) -> DMatrix<f64> {
    let mut h = DMatrix::zeros(3, n);
    for i in 0..3 {
        h[(i, i)] = 1.0;
    }
    h
}

/// Prior σ: 10 m, 0.1 m/s, 1 mrad, g·1 mrad (≈ 1 mg) and 1e-7 rad/s.
fn prior(biases: bool) -> DMatrix<f64> {
    let mut s = vec![10.0, 10.0, 10.0, 0.1, 0.1, 0.1, 1e-3, 1e-3, 1e-3];
    if biases {
        s.extend([G * 1e-3; 3]);
        s.extend([1e-7; 3]);
    }
    DMatrix::from_diagonal(&DVector::from_iterator(s.len(), s.iter().map(|x| x * x)))
}

const DT: f64 = 10.0;

fn analyzer(biases: bool) -> Analyzer {
    Analyzer::new(layout(biases))
        .with_scaling(StateScaling::from_prior_covariance(&prior(biases)).unwrap())
        .unwrap()
}

fn names(r: &estimation_core::observability::ObservabilityReport) -> Vec<String> {
    r.unobservable.iter().map(|d| d.to_string()).collect()
}

/// 9 states, position aiding, no earth rate: only the azimuth ψ_U is unobservable (no
/// horizontal rate reference to gyrocompass against).
#[test]
fn nine_states_without_earth_rate_lose_azimuth() {
    let phi = (f_matrix(false, false, 0.0) * DT).exp();
    let r = analyzer(false).analyze_pair(&phi, &position_h(9)).unwrap();
    assert_eq!(r.rank(), 8, "{r}");
    assert_eq!(names(&r), vec!["ψ_U"]);
}

/// 9 states, position aiding, with earth rate: fully observable (gyrocompassing: an
/// azimuth error tilts the platform through −ω_IE × ψ).
#[test]
fn nine_states_with_earth_rate_are_observable() {
    let phi = (f_matrix(false, true, 0.0) * DT).exp();
    let r = analyzer(false).analyze_pair(&phi, &position_h(9)).unwrap();
    assert!(r.is_observable(), "{r}");
}

/// 15 states, no earth rate: 4 unobservable directions, single-state ones by one name:
/// ψ_U, b_gz, and the two tilt/accelerometer-bias balances g·ψ_N = b_ax, g·ψ_E = −b_ay,
/// which in units of the prior σ (σ_ba = g·σ_ψ) are 0.71/0.71 mixtures.
#[test]
fn fifteen_states_without_earth_rate_by_name() {
    let phi = (f_matrix(true, false, 0.0) * DT).exp();
    let r = analyzer(true).analyze_pair(&phi, &position_h(15)).unwrap();
    assert_eq!(r.rank(), 11, "{r}");
    assert_eq!(
        names(&r),
        vec![
            "ψ_U",
            "b_gz",
            "0.71·ψ_E − 0.71·b_ay",
            "0.71·ψ_N + 0.71·b_ax"
        ],
        "{r}"
    );
}

/// The analytic unobservable subspace with earth rate (a = Ω cos L, b = Ω sin L):
/// constant states with δr = δv = 0, b_a = (g ψ_N, −g ψ_E, 0),
/// b_g = (−a ψ_U + b ψ_N, −b ψ_E, a ψ_E), one direction per free ψ component.
fn analytic_null_with_earth_rate() -> DMatrix<f64> {
    let (a, b) = (OMEGA * LAT.cos(), OMEGA * LAT.sin());
    let mut z = DMatrix::zeros(15, 3);
    // ψ_E = 1
    z[(6, 0)] = 1.0;
    z[(10, 0)] = -G;
    z[(13, 0)] = -b;
    z[(14, 0)] = a;
    // ψ_N = 1
    z[(7, 1)] = 1.0;
    z[(9, 1)] = G;
    z[(12, 1)] = b;
    // ψ_U = 1
    z[(8, 2)] = 1.0;
    z[(12, 2)] = -a;
    z
}

/// 15 states with earth rate: 3 unobservable directions, the analytic ones; the east
/// gyro bias becomes inseparable from the azimuth (the gyrocompassing balance) and the
/// vertical gyro bias, no longer unobservable on its own, from the east tilt.
#[test]
fn fifteen_states_with_earth_rate_match_the_analytic_subspace() {
    let f = f_matrix(true, true, 0.0);
    let z = analytic_null_with_earth_rate();
    assert!(
        (&f * &z).norm() < 1e-18,
        "analytic directions are not constant states"
    );
    let phi = (f * DT).exp();
    let r = analyzer(true).analyze_pair(&phi, &position_h(15)).unwrap();
    assert_eq!(r.rank(), 12, "{r}");
    let angle = largest_principal_angle(&r.null_space(), &z).unwrap();
    assert!(angle < 1e-8, "angle {angle:e}\n{r}");
    let state = |name: &str| r.states.iter().find(|s| s.name == name).unwrap();
    for name in ["δr_E", "δv_U", "b_az"] {
        assert!(state(name).is_observable(), "{name}");
    }
    // b_gz no longer stands alone: it is tied to ψ_E (b_gz = a·ψ_E), as b_gx to ψ_U
    for name in ["b_gz", "b_gx", "ψ_U"] {
        let f = state(name).unobservable_fraction;
        assert!(f > 0.01 && f < 0.999, "{name}: {f}");
    }
    for d in &r.unobservable {
        let states: Vec<&str> = d.terms.iter().map(|(n, _)| n.as_str()).collect();
        assert!(
            states
                .iter()
                .all(|s| ["ψ_E", "ψ_N", "ψ_U", "b_ax", "b_ay", "b_gx", "b_gy", "b_gz"].contains(s)),
            "{d}"
        );
    }
}

/// One 90° heading change makes everything observable; the stripped matrix (premise of
/// the Goshen-Meskin & Bar-Itzhack theorem holds: the unobservable states are constants)
/// and the total matrix agree.
#[test]
fn a_turn_makes_the_stationary_ins_observable() {
    let seg = |yaw: f64| Segment {
        phi: (f_matrix(true, true, yaw) * DT).exp(),
        h: position_h(15),
        steps: 6,
    };
    let segments = [seg(0.0), seg(std::f64::consts::FRAC_PI_2)];
    for check in stripping_condition(&segments, Tolerance::Default).unwrap() {
        assert_eq!(check.null_dimension, 3);
        assert!(check.holds(1e-9), "{check:?}");
    }
    let a = analyzer(true);
    let som = a
        .analyze_matrix(&stripped_observability_matrix(&segments).unwrap())
        .unwrap();
    let tom = a
        .analyze_matrix(&total_observability_matrix(&segments).unwrap())
        .unwrap();
    assert_eq!(som.rank(), 15, "{som}");
    assert_eq!(tom.rank(), 15, "{tom}");
}

fn turning_epochs() -> Vec<Epoch> {
    let p0 = position_h(15);
    let r = DMatrix::from_diagonal_element(3, 3, 1.0);
    (0..60)
        .map(|k| {
            let yaw = if k < 30 {
                0.0
            } else {
                std::f64::consts::FRAC_PI_2
            };
            Epoch::new((f_matrix(true, true, yaw) * DT).exp(), p0.clone())
                .with_measurement_noise(r.clone())
        })
        .collect()
}

/// Along the trajectory: rank 12 before the turn (epoch 30), 15 after it; the azimuth
/// and the horizontal accelerometer biases become observable only after the turn.
#[test]
fn rank_along_a_trajectory_with_a_turn() {
    let epochs = turning_epochs();
    let t = analyzer(true).along_trajectory(&epochs, 1).unwrap();
    assert_eq!(t.history.len(), 60);
    assert_eq!(t.history[29].rank, 12);
    assert_eq!(t.history[29].unobservable.len(), 3);
    assert_eq!(t.history[59].rank, 15);
    let changes = t.rank_changes();
    assert!(changes.windows(2).all(|w| w[0].1 < w[1].1), "{changes:?}");
    let after_turn = changes.iter().find(|(_, r)| *r == 15).unwrap().0;
    assert!(after_turn >= 30, "{changes:?}");
    for name in ["ψ_U", "b_ax", "b_ay", "ψ_E", "ψ_N", "b_gx"] {
        let (_, from) = t.observable_from.iter().find(|(n, _)| n == name).unwrap();
        assert!(from.is_some_and(|k| k >= 30), "{name}: {from:?}");
    }
    let (_, from) = t.observable_from.iter().find(|(n, _)| n == "δr_E").unwrap();
    assert_eq!(*from, Some(0));
}

/// The two degree-of-observability measures agree on which states the measurements do not
/// touch: without earth rate ψ_U and b_gz keep their whole prior variance in the filter
/// (ratio 1) and lie entirely in the unobservable subspace (fraction 1).
#[test]
fn filter_and_singular_value_measures_agree() {
    let phi = (f_matrix(true, false, 0.0) * DT).exp();
    let epochs: Vec<Epoch> = (0..30)
        .map(|_| {
            Epoch::new(phi.clone(), position_h(15))
                .with_measurement_noise(DMatrix::from_diagonal_element(3, 3, 1.0))
        })
        .collect();
    let p0 = prior(true);
    let fo = filter_observability(&epochs, &p0, &layout(true)).unwrap();
    let svd = analyzer(true).analyze_pair(&phi, &position_h(15)).unwrap();
    for ((name, ratio), s) in fo.states.iter().zip(&svd.states) {
        assert_eq!(name, &s.name);
        let untouched = *ratio > 1.0 - 1e-9;
        let unobservable = (s.unobservable_fraction - 1.0).abs() < 1e-9;
        assert_eq!(
            untouched, unobservable,
            "{name}: ratio {ratio}, fraction {}",
            s.unobservable_fraction
        );
        if s.name.starts_with("δr") {
            assert!(*ratio < 0.05, "{name}: {ratio}");
        }
    }
    // the direction the filter reduced least is made of the unobserved states
    let top = &fo.directions.last().unwrap().1;
    assert!(
        top.terms.iter().all(|(n, _)| n == "ψ_U" || n == "b_gz"),
        "{top}"
    );
}
