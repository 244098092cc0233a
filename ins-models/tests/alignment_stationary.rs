//! Alignment on synthetic stationary data: ideal specific force `−C_L^B g^L`, ideal gyro
//! `C_L^B ω_IE^L`, plus seeded white noise and constant biases. Roll, pitch and heading
//! errors are compared with the textbook accuracy: tilt ≈ b_a/g, heading ≈ ε_E/(Ω cos φ)
//! (Titterton & Weston §10.3; Britting 1971).

use ins_models::alignment::*;
use ins_models::earth::{EARTH_RATE, earth_rate_enu, normal_gravity};
use ins_models::error_model::WhiteNoise;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// SplitMix64 + Box–Muller: a small seeded normal generator.
struct Normal(u64);
impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn sample(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
    fn vector(&mut self) -> Vector3<f64> {
        Vector3::new(self.sample(), self.sample(), self.sample())
    }
}

const DEG_H: f64 = std::f64::consts::PI / 180.0 / 3600.0;

struct Scenario {
    lat: f64,
    c_b_l: Matrix3<f64>,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    arw: f64,
    vrw: f64,
    dt: f64,
}

impl Scenario {
    fn navigation_grade(heading_deg: f64) -> Self {
        Self {
            lat: 45f64.to_radians(),
            c_b_l: body_to_enu(0.02, -0.03, heading_deg.to_radians()),
            gyro_bias: Vector3::new(0.03, -0.02, 0.05) * DEG_H,
            accel_bias: Vector3::new(3e-4, -2e-4, 5e-4),
            arw: 0.0005 * std::f64::consts::PI / 180.0 / 60.0, // 0.0005 °/√h in rad/√s
            vrw: 2e-5,
            dt: 0.02,
        }
    }

    fn samples(&self, seconds: f64, seed: u64) -> Vec<ImuSample> {
        let mut rng = Normal(seed);
        let g = normal_gravity(self.lat, 0.0);
        let c_l_b = self.c_b_l.transpose();
        let f = c_l_b * Vector3::new(0.0, 0.0, g);
        let w = c_l_b * earth_rate_enu(self.lat);
        let n = (seconds / self.dt).round() as usize;
        let s = 1.0 / self.dt.sqrt();
        (0..n)
            .map(|_| ImuSample {
                angular_rate_b: w + self.gyro_bias + rng.vector() * (self.arw * s),
                specific_force_b: f + self.accel_bias + rng.vector() * (self.vrw * s),
                dt: self.dt,
            })
            .collect()
    }

    /// Textbook attitude errors ψ (ENU) of a stationary alignment: `ψ_E = −b_N/g`,
    /// `ψ_N = b_E/g`, `ψ_U = −ε_E/(Ω cos φ) + tan φ · b_E/g` (biases in local level).
    fn textbook_psi(&self) -> Vector3<f64> {
        self.textbook_psi_with(&self.gyro_bias, &self.accel_bias)
    }

    /// The same with given (residual) body-frame biases.
    fn textbook_psi_with(
        &self,
        gyro_bias: &Vector3<f64>,
        accel_bias: &Vector3<f64>,
    ) -> Vector3<f64> {
        let g = normal_gravity(self.lat, 0.0);
        let b = self.c_b_l * accel_bias;
        let e = self.c_b_l * gyro_bias;
        Vector3::new(
            -b[1] / g,
            b[0] / g,
            -e[0] / (EARTH_RATE * self.lat.cos()) + self.lat.tan() * b[0] / g,
        )
    }
}

/// `ψ` with `Ĉ = (I − [ψ×]) C`.
fn psi_of(c_hat: &Matrix3<f64>, c: &Matrix3<f64>) -> Vector3<f64> {
    -Rotation3::from_matrix(&(c_hat * c.transpose())).scaled_axis()
}

fn coarse(s: &Scenario, samples: &[ImuSample], duration: f64) -> CoarseAlignment {
    let f: Vec<_> = samples.iter().map(|x| x.specific_force_b).collect();
    let w: Vec<_> = samples.iter().map(|x| x.angular_rate_b).collect();
    let lev = coarse_level(
        &mean_vector(&f, "accelerometer").unwrap(),
        normal_gravity(s.lat, 0.0),
    )
    .unwrap();
    let unc = GyroUncertainty {
        bias_sigma: 0.05 * DEG_H,
        angle_random_walk: s.arw,
    };
    gyrocompass(
        &lev,
        &mean_vector(&w, "gyro").unwrap(),
        s.lat,
        duration,
        &unc,
        0.1,
    )
    .unwrap()
}

#[test]
fn coarse_leveling_and_gyrocompassing_reach_the_textbook_accuracy() {
    for (heading, seed) in [(30.0, 1u64), (-135.0, 2), (100.0, 3)] {
        let s = Scenario::navigation_grade(heading);
        let samples = s.samples(120.0, seed);
        let ca = coarse(&s, &samples, 120.0);
        let psi = psi_of(&ca.c_b_l, &s.c_b_l);
        let book = s.textbook_psi();
        let (r, p, y) = euler_from_body_to_enu(&s.c_b_l);
        println!(
            "heading {heading}°: ψ = {:?}, textbook {:?}; roll/pitch/heading errors {:.2e} {:.2e} {:.2e} rad; predicted heading σ {:.2e}",
            psi.as_slice(),
            book.as_slice(),
            ca.roll - r,
            ca.pitch - p,
            ca.heading - y,
            ca.heading_sigma
        );
        // noise over 120 s: VRW/√T/g ≈ 2e-7 rad tilt, ARW/√T/(Ω cos φ) ≈ 1.6e-4 rad heading
        assert!((psi.xy() - book.xy()).norm() < 0.05 * book.xy().norm() + 1e-6);
        assert!((psi[2] - book[2]).abs() < 0.15 * book[2].abs() + 3.0 * 1.6e-4);
        // heading error = ψ_U (rotation about up)
        assert!(((ca.heading - y) - psi[2]).abs() < 1e-6);
    }
}

#[test]
fn fine_alignment_filter_converges_to_the_textbook_accuracy() {
    let s = Scenario::navigation_grade(30.0);
    let duration = 600.0;
    let samples = s.samples(60.0 + duration, 7);
    let (first, rest) = samples.split_at(3000);
    let ca = coarse(&s, first, 60.0);
    let config = FineAlignmentConfig {
        latitude: s.lat,
        height: 0.0,
        noise: WhiteNoise {
            accel_vrw: s.vrw,
            gyro_arw: s.arw,
        },
        gyro_bias_sigma: 0.05 * DEG_H,
        accel_bias_sigma: 1e-3,
        tilt_sigma: 1e-3,
        heading_sigma: ca.heading_sigma.max(2e-3),
        velocity_sigma: 1e-3,
        position_sigma: 1e-3,
        update_interval: 1.0,
    };
    let mut fa = FineAlignment::new(ca.c_b_l, config).unwrap();
    for x in rest {
        fa.process(x).unwrap();
    }
    let psi = psi_of(&fa.attitude(), &s.c_b_l);
    let book = s.textbook_psi();
    let sigma = fa.attitude_sigma();
    println!(
        "fine alignment after {duration} s ({} updates): ψ = {:?}, textbook {:?}, filter σ {:?}",
        fa.updates(),
        psi.as_slice(),
        book.as_slice(),
        sigma.as_slice()
    );
    // the same formula with the residual (unestimated) biases b − b̂
    let residual = s.textbook_psi_with(
        &(s.gyro_bias - fa.gyro_bias()),
        &(s.accel_bias - fa.accel_bias()),
    );
    println!("residual-bias textbook ψ = {:?}", residual.as_slice());
    assert_eq!(fa.updates(), 600);
    // tilt: ψ_E = −b̃_N/g, ψ_N = b̃_E/g with the residual accelerometer bias, and no worse
    // than the unaided b/g
    assert!((psi.xy() - residual.xy()).norm() < 0.15 * book.xy().norm());
    assert!(psi.xy().norm() < 1.05 * book.xy().norm());
    // heading: ψ_U = −ε_E/(Ω cos φ) + tan φ b_E/g
    assert!(
        (psi[2] - book[2]).abs() < 0.1 * book[2].abs(),
        "{psi} vs {book}"
    );
    // the filter's own σ for heading is of the textbook size, not smaller than the error
    assert!(sigma[2] > 0.3 * (psi[2] - book[2]).abs());
}

#[test]
fn gyrocompassing_refuses_with_consumer_mems() {
    let mut s = Scenario::navigation_grade(30.0);
    s.gyro_bias = Vector3::new(30.0, -20.0, 10.0) * DEG_H;
    s.arw = 0.3f64.to_radians() / 60.0;
    let samples = s.samples(60.0, 9);
    let f: Vec<_> = samples.iter().map(|x| x.specific_force_b).collect();
    let w: Vec<_> = samples.iter().map(|x| x.angular_rate_b).collect();
    let lev = coarse_level(
        &mean_vector(&f, "accelerometer").unwrap(),
        normal_gravity(s.lat, 0.0),
    )
    .unwrap();
    let consumer = GyroUncertainty {
        bias_sigma: 30.0 * DEG_H,
        angle_random_walk: s.arw,
    };
    let r = gyrocompass(
        &lev,
        &mean_vector(&w, "gyro").unwrap(),
        s.lat,
        60.0,
        &consumer,
        0.1,
    );
    println!("{r:?}");
    assert!(matches!(r, Err(AlignmentError::HeadingUnobservable { .. })));
    // leveling still works and reaches b/g
    let (roll, pitch, _) = euler_from_body_to_enu(&s.c_b_l);
    assert!((lev.roll - roll).abs() < 1e-3 && (lev.pitch - pitch).abs() < 1e-3);
    // near the pole even navigation gyros cannot gyrocompass
    let nav = GyroUncertainty {
        bias_sigma: 0.01 * DEG_H,
        angle_random_walk: 1e-7,
    };
    let polar = gyrocompass(
        &lev,
        &mean_vector(&w, "gyro").unwrap(),
        89.99f64.to_radians(),
        600.0,
        &nav,
        0.01,
    );
    assert!(matches!(
        polar,
        Err(AlignmentError::HeadingUnobservable { .. })
    ));
}

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        mean_vector(&[], "accelerometer"),
        Err(AlignmentError::NoSamples { .. })
    ));
    assert!(matches!(
        mean_vector(
            &[Vector3::zeros(), Vector3::new(f64::NAN, 0.0, 0.0)],
            "gyro"
        ),
        Err(AlignmentError::NotFinite { index: 1, .. })
    ));
    assert!(matches!(
        coarse_level(&Vector3::new(0.0, 0.0, -12.5), 9.8),
        Err(AlignmentError::NotStationary { .. })
    ));
    let s = Scenario::navigation_grade(0.0);
    let samples = s.samples(1.0, 4);
    let config = FineAlignmentConfig {
        latitude: s.lat,
        height: 0.0,
        noise: WhiteNoise::default(),
        gyro_bias_sigma: 1e-7,
        accel_bias_sigma: 1e-3,
        tilt_sigma: 1e-3,
        heading_sigma: 1e-2,
        velocity_sigma: 1e-3,
        position_sigma: 1e-3,
        update_interval: 1.0,
    };
    let mut fa = FineAlignment::new(s.c_b_l, config).unwrap();
    fa.process(&samples[0]).unwrap();
    let before = fa.attitude();
    let mut bad = samples[1];
    bad.dt = -0.01;
    assert!(fa.process(&bad).is_err());
    bad.dt = 0.01;
    bad.angular_rate_b[1] = f64::INFINITY;
    assert!(matches!(
        fa.process(&bad),
        Err(AlignmentError::NotFinite { .. })
    ));
    assert_eq!(fa.attitude(), before);
    let mut cfg = config;
    cfg.update_interval = 0.0;
    assert!(FineAlignment::new(s.c_b_l, cfg).is_err());
}
