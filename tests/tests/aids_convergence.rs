//! Each new aid on the simulated flight of the harness, with GNSS position and velocity
//! aiding beside it: its error states converge to the values the sensor simulator injected,
//! within the filter's reported 3σ, and the observable ones well below their prior.

use aiding_models::simulate::{BarometerSensor, DopplerSensor, HeadingSensor, SensorErrors};
use aiding_models::{Aid, Barometer, DopplerErrors, DopplerVelocity, ErrorStateIndex, Heading};
use ins_models::error_model::StochasticModel;
use nalgebra::{Matrix3, SVector, Vector3};
use scenario_tests::harness::{
    Plan, Run, doppler_template, flight, gnss_updates, ins_model, ins_sigma, receiver,
};

const DT: f64 = 1.0;

/// Asserts every appended state within 3σ of its true value; returns σ / prior per state.
fn check<const NI: usize, const N: usize>(
    run: &Run<'_, NI, N>,
    prior: &[f64],
    what: &str,
) -> Vec<f64> {
    let e = run.error();
    (NI..N)
        .map(|i| {
            let s = run.sigma(i);
            assert!(
                e[i].abs() < 3.0 * s,
                "{what} state {i}: error {:.3e} vs 3σ {:.3e}",
                e[i],
                3.0 * s
            );
            s / prior[i - NI]
        })
        .collect()
}

#[test]
fn doppler_bias_scale_factor_and_boresight_converge() {
    let errors = DopplerErrors {
        bias: StochasticModel::RandomConstant,
        scale_factor: StochasticModel::RandomConstant,
        boresight: StochasticModel::RandomConstant,
    };
    let lever = Vector3::new(1.0, 0.0, 0.5);
    let injected = [0.05, -0.03, 0.04, 0.01, 0.01, -0.008, 0.012];
    let prior = [0.1, 0.1, 0.1, 0.02, 0.02, 0.02, 0.02];
    let mut sensor = DopplerSensor::<1>::new(
        lever,
        Matrix3::identity(),
        Vector3::repeat(0.02),
        &errors,
        &injected,
        3,
    );
    let template = doppler_template(lever, sensor.sigma_s, errors, 15);
    let plan = Plan::<15, 22>::new(
        &ins_model(),
        &[template.appended_dynamics()],
        flight(DT),
        DT,
    );
    let template = DopplerVelocity {
        index: plan.index,
        ..template
    };
    let sd = SVector::<f64, 22>::from_fn(|i, _| if i < 15 { ins_sigma(i) } else { prior[i - 15] });
    let mut run = plan.start(&sd, 11);
    let mut gnss = receiver(20);
    loop {
        run.set_true_states(15, &sensor.true_states());
        gnss_updates(&mut run, &mut gnss);
        let c = run.computed();
        let aid = DopplerVelocity {
            ins_latitude: c.geodetic[0],
            ins_velocity_enu: c.velocity_enu,
            c_b_l: c.c_b_l,
            omega_ib_b: c.omega_ib_b,
            velocity_s: sensor.measure(run.truth()),
            ..template
        };
        run.update(&aid);
        if !run.has_next() {
            break;
        }
        run.propagate();
        sensor.advance(DT);
    }
    let ratio = check(&run, &prior, "doppler");
    // bias, the scale factor and the boresight about the lateral and vertical axes are
    // observable; the boresight about the velocity (body x) axis is seen only through the
    // lever-arm velocity in turns and climbs: its σ stays near the prior (measured 0.75)
    for i in [0, 1, 2, 3, 5, 6] {
        assert!(ratio[i] < 0.2, "doppler state {i}: σ/prior {ratio:?}");
    }
    assert!(
        ratio[4] > 0.5,
        "boresight about the velocity axis poorly observable: {ratio:?}"
    );
}

/// Runs the flight with GNSS and one single-state aid built by `aid` (its measurement from
/// `measure`); returns the run's appended-state σ / prior after the 3σ check.
fn single_state_aid<A, S>(
    dynamics: aiding_models::AppendedDynamics,
    prior: f64,
    seed: u64,
    gnss: bool,
    mut sensor: S,
    mut aid: impl FnMut(
        &scenario_tests::harness::Computed,
        &mut S,
        &ins_models::simulator::TruthSample,
        ErrorStateIndex,
    ) -> A,
) -> (f64, f64, f64)
where
    A: estimation_core::model::Measurement<16, 1> + Aid<1>,
    S: SensorErrors,
{
    let plan = Plan::<15, 16>::new(&ins_model(), &[dynamics], flight(DT), DT);
    let sd = SVector::<f64, 16>::from_fn(|i, _| if i < 15 { ins_sigma(i) } else { prior });
    let mut run = plan.start(&sd, seed);
    let mut rx = receiver(seed + 100);
    loop {
        run.set_true_states(15, &sensor.true_states());
        if gnss {
            gnss_updates(&mut run, &mut rx);
        }
        let c = run.computed();
        let t = *run.truth();
        let a = aid(&c, &mut sensor, &t, plan.index);
        run.update(&a);
        if !run.has_next() {
            break;
        }
        run.propagate();
        sensor.advance(DT);
    }
    let ratio = check(&run, &[prior], "single-state aid");
    let e = run.error();
    assert!(
        e[2].abs() < 3.0 * run.sigma(2),
        "height error {} vs 3σ {}",
        e[2],
        3.0 * run.sigma(2)
    );
    (ratio[0], run.sigma(2), run.sigma(5))
}

fn baro_sensor(bias: StochasticModel) -> BarometerSensor {
    BarometerSensor::new(Vector3::new(-1.0, 0.0, 0.2), 0.3, bias, 4.0, 7)
}

fn baro_aid(
    bias: StochasticModel,
) -> impl FnMut(
    &scenario_tests::harness::Computed,
    &mut BarometerSensor,
    &ins_models::simulator::TruthSample,
    ErrorStateIndex,
) -> Barometer {
    move |c, s, t, index| Barometer {
        ins_height: c.geodetic[2],
        c_b_l: c.c_b_l,
        lever_arm_b: s.lever_arm_b,
        height: s.measure(t),
        sigma: s.sigma,
        index,
        state: 15,
        bias,
    }
}

const BARO_BIAS: StochasticModel = StochasticModel::GaussMarkov {
    sigma: 5.0,
    correlation_time: 600.0,
};

/// The barometer (bias prior 5 m, injected 4 m) on the flight, with or without GNSS:
/// (bias σ / prior, height σ, vertical-velocity σ) at the end.
fn barometer_run(seed: u64, gnss: bool) -> (f64, f64, f64) {
    single_state_aid(
        aiding_models::AppendedDynamics::diagonal(&[BARO_BIAS]),
        5.0,
        seed,
        gnss,
        baro_sensor(BARO_BIAS),
        baro_aid(BARO_BIAS),
    )
}

#[test]
fn barometer_bias_converges_with_gnss() {
    let (ratio, _, _) = barometer_run(31, true);
    assert!(ratio < 0.2, "baro bias σ/prior {ratio}");
}

/// Without GNSS the barometer alone holds the vertical channel: height and vertical
/// velocity σ stay bounded by the bias prior, where the free INS's grow with time.
#[test]
fn barometer_alone_damps_the_vertical_channel() {
    let bias = BARO_BIAS;
    let (_, sigma_h, sigma_vu) = barometer_run(32, false);
    // free inertial over the same flight, from the same P0 (covariance only)
    let plan = Plan::<15, 16>::new(
        &ins_model(),
        &[aiding_models::AppendedDynamics::diagonal(&[bias])],
        flight(DT),
        DT,
    );
    let sd = SVector::<f64, 16>::from_fn(|i, _| if i < 15 { ins_sigma(i) } else { 5.0 });
    let mut free = plan.start(&sd, 1);
    while free.has_next() {
        free.propagate();
    }
    assert!(sigma_h < 5.5, "baro-aided height σ {sigma_h}");
    assert!(sigma_vu < 0.08, "baro-aided vertical velocity σ {sigma_vu}");
    assert!(
        free.sigma(2) > 4.0 * sigma_h,
        "free height σ {} vs {sigma_h}",
        free.sigma(2)
    );
    assert!(
        free.sigma(5) > 4.0 * sigma_vu,
        "free vertical velocity σ {} vs {sigma_vu}",
        free.sigma(5)
    );
}

#[test]
fn heading_bias_converges_with_gnss() {
    let bias = StochasticModel::RandomConstant;
    let (ratio, _, _) = single_state_aid(
        aiding_models::AppendedDynamics::diagonal(&[bias]),
        0.05,
        41,
        true,
        HeadingSensor::new(0.005, bias, 0.02, 9),
        move |c, s: &mut HeadingSensor, t, index| Heading::<true> {
            c_b_l: c.c_b_l,
            heading: s.measure(t),
            sigma: s.sigma,
            index,
            state: 15,
            bias,
        },
    );
    assert!(ratio < 0.2, "heading bias σ/prior {ratio}");
}

/// `nav run` with Doppler, barometer and heading from their files (the configuration path
/// of the command): every appended state ends within 3σ of the injected value, the
/// observable ones well below their prior, the GNSS-aided position within a few metres, and
/// each sensor's updates are counted in the run summary.
///
/// The IMU carries the errors the 21-state filter models (the tactical preset without its
/// 0.5 mrad misalignments, [`scenario_tests::sensor_run::Setup`]). With the misalignments
/// injected, which no state models, the Doppler states end 3–8σ off (20 seeds:
/// `cargo run --profile test -p scenario-tests --example doppler_closed_loop`, book chapter
/// `add-a-sensor.md`), the overconfidence this test showed before.
#[test]
fn nav_run_with_doppler_barometer_and_heading_converges_in_closed_loop() {
    use scenario_tests::sensor_run::{Injected, final_position_error, simulate};
    let dir = std::env::temp_dir().join(format!("sextant-sensors-{}", std::process::id()));
    let injected = Injected::default();
    let w = simulate(&dir, 150.0, 11, &injected, "");
    let config = nav_run::run::config::RunConfig::from_file(&w.config).unwrap();
    let result = nav_run::run::run_config(&config).unwrap();
    let s = &result.summary;
    assert_eq!(s.aid("doppler").accepted + s.aid("doppler").rejected, 750);
    assert_eq!(
        s.aid("barometer").accepted + s.aid("barometer").rejected,
        750
    );
    assert_eq!(s.aid("heading").accepted + s.aid("heading").rejected, 750);
    assert!(
        s.aid("doppler").rejected + s.aid("barometer").rejected + s.aid("heading").rejected < 10,
        "{s:?}"
    );
    let truth = injected.appended();
    let prior = [0.1, 0.1, 0.1, 0.02, 0.02, 0.02, 0.02, 5.0, 0.05];
    let names: Vec<&str> = result.appended.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "b_dx", "b_dy", "b_dz", "k_d", "μ_x", "μ_y", "μ_z", "b_h", "b_ψ"
        ]
    );
    for ((a, t), p) in result.appended.iter().zip(truth).zip(prior) {
        println!(
            "{:>5}: estimate {:+.5} truth {:+.5} σ {:.5} (σ/prior {:.3})",
            a.name,
            a.estimate,
            t,
            a.sigma,
            a.sigma / p
        );
        assert!(
            (a.estimate - t).abs() < 3.0 * a.sigma,
            "{}: {} vs {t} ± {}",
            a.name,
            a.estimate,
            a.sigma
        );
    }
    // bias, scale factor, barometer and heading biases are well observed
    for k in [0, 1, 2, 3, 7, 8] {
        let a = &result.appended[k];
        assert!(a.sigma < 0.5 * prior[k], "{}: σ {}", a.name, a.sigma);
    }
    let (horizontal, vertical) = final_position_error(&w.navresult, &w.last);
    println!("final position error: horizontal {horizontal:.3} m, vertical {vertical:.3} m");
    assert!(horizontal < 3.0 && vertical < 3.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A magnetometer added by its `[[aid]]` table beside the other sensors: its three
/// hard-iron bias states end within 3σ of the injected bias, well below their 5 µT prior,
/// and its updates are consistent (mean NIS of the 3-dimensional updates within 4σ of 3).
#[test]
fn nav_run_with_a_magnetometer_estimates_its_hard_iron_bias() {
    use scenario_tests::sensor_run::{Injected, MAGNETIC_FIELD_ENU, simulate};
    let dir = std::env::temp_dir().join(format!("sextant-magnetometer-{}", std::process::id()));
    let injected = Injected::default();
    let f = MAGNETIC_FIELD_ENU;
    let table = format!(
        "\n[[aid]]\nkind = \"magnetometer\"\nfile = \"magnetometer.txt\"\n\
         field_enu = [{}, {}, {}]\nsigma = [0.2, 0.2, 0.2]\nbias = {{ sigma = 5.0 }}\n",
        f[0], f[1], f[2]
    );
    let w = simulate(&dir, 150.0, 11, &injected, &table);
    let config = nav_run::run::config::RunConfig::from_file(&w.config).unwrap();
    let result = nav_run::run::run_config(&config).unwrap();
    let m = result.summary.aid("magnetometer");
    assert_eq!(m.accepted + m.rejected, 750);
    let bias: Vec<_> = result
        .appended
        .iter()
        .filter(|a| a.name.starts_with("b_m"))
        .collect();
    assert_eq!(bias.len(), 3);
    for (a, t) in bias.iter().zip(injected.magnetometer) {
        println!(
            "{}: {:+.4} ± {:.4} µT, injected {t:+.4}",
            a.name, a.estimate, a.sigma
        );
        assert!(
            (a.estimate - t).abs() < 3.0 * a.sigma,
            "{}: {} vs {t}",
            a.name,
            a.estimate
        );
        assert!(a.sigma < 0.1 * 5.0, "{}: σ {}", a.name, a.sigma);
    }
    let nis: Vec<f64> = std::fs::read_to_string(&w.innovations)
        .unwrap()
        .lines()
        .filter(|l| l.contains(",magnetometer,"))
        .filter_map(|l| l.split(',').nth(3).and_then(|v| v.parse().ok()))
        .collect();
    let mean = nis.iter().sum::<f64>() / nis.len() as f64;
    println!("magnetometer NIS: mean {mean:.3} over {}", nis.len());
    assert!(
        (mean - 3.0).abs() < 4.0 * (6.0 / nis.len() as f64).sqrt(),
        "{mean}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The closed loop is exact: with a perfect IMU, noise-free readings and injected Doppler,
/// barometer and heading errors, the engine's corrected-reading model (`z' = (z − b̂) ⊘
/// (1 + k̂)`, mounting `exp(−[μ̂×]) C_B^S`), its feedback and its `H` reproduce the readings:
/// every Doppler innovation of the second half is below 5 % of the 0.02 m/s σ (measured
/// 5.9e-4 m/s), GNSS and barometer below 2 cm, heading below 1e-4 rad. A sign slip in the
/// correction fails it (measured: `z + b̂` for `z − b̂` leaves 0.17 m/s, the mounting turned
/// by `+μ̂` for `−μ̂` 1.9 m/s).
#[test]
fn nav_run_with_noise_free_sensors_leaves_no_doppler_residual() {
    use scenario_tests::sensor_run::{Injected, Setup, innovation_summary, simulate_with};
    let dir = std::env::temp_dir().join(format!("sextant-noise-free-{}", std::process::id()));
    let setup = Setup {
        imu: ins_models::imu_errors::ImuErrorModel::default(),
        states: 15,
        sensor_noise: 0.0,
    };
    let w = simulate_with(&dir, 150.0, 11, &Injected::default(), &setup, "");
    let config = nav_run::run::config::RunConfig::from_file(&w.config).unwrap();
    nav_run::run::run_config(&config).unwrap();
    let summary = innovation_summary(&w.innovations);
    let _ = std::fs::remove_dir_all(&dir);
    let bound = |aid: &str| match aid {
        "doppler" => 0.05 * 0.02,
        "gnss_position" => 0.02,
        "barometer" => 0.02,
        "heading" => 1e-4,
        other => panic!("unexpected aid {other}"),
    };
    assert_eq!(summary.len(), 4, "{summary:?}");
    for a in &summary {
        println!("{a:?}");
        assert!(a.late_max < bound(&a.aid), "{a:?}");
    }
}
