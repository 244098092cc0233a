//! GNSS fixes of the antenna (loosely coupled): the position ([`GnssPosition`]) and, where
//! the fix has one and it is enabled, the velocity ([`GnssVelocity`]) in one update, gated
//! by χ² with a re-opening rule; each fix's standard deviations set by a policy of its
//! solution quality (fixed, float, single, …).

use aiding_models::{GnssPosition, GnssVelocity, Linearized, linearize_by};
use estimation_core::filter::Gate;
use nalgebra::{SMatrix, SVector, Vector3};
use nav_engine::engine::{Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};

/// A GNSS velocity of the antenna.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixVelocity {
    /// Velocity north, east, down \[m/s\].
    pub velocity_ned: Vector3<f64>,
    /// Standard deviations north, east, down \[m/s\].
    pub sigma_ned: Vector3<f64>,
}

/// A GNSS fix of the antenna.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFix {
    /// GPS seconds of week.
    pub time: f64,
    /// Latitude, longitude \[rad\], height \[m\].
    pub geodetic: Vector3<f64>,
    /// Standard deviations north, east, down \[m\].
    pub sigma_ned: Vector3<f64>,
    /// The velocity, where the fix has one.
    pub velocity: Option<FixVelocity>,
    /// The solution quality (RTKLIB `Q`: 1 fixed, 2 float, 3 SBAS, 4 DGPS, 5 single,
    /// 6 PPP), where the source has one.
    pub quality: Option<u8>,
}

/// How the standard deviations of a fix are used: the file's σ times `scale`, at least
/// `floor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SigmaRule {
    /// Scale on the position σ.
    pub position_scale: f64,
    /// Lower bound on the position σ \[m\].
    pub position_floor: f64,
    /// Scale on the velocity σ.
    pub velocity_scale: f64,
    /// Lower bound on the velocity σ \[m/s\].
    pub velocity_floor: f64,
}

impl Default for SigmaRule {
    /// The file's σ as they are.
    fn default() -> Self {
        Self {
            position_scale: 1.0,
            position_floor: 0.0,
            velocity_scale: 1.0,
            velocity_floor: 0.0,
        }
    }
}

impl SigmaRule {
    fn position(&self, sigma: &Vector3<f64>) -> Vector3<f64> {
        sigma.map(|x| (x * self.position_scale).max(self.position_floor))
    }

    fn velocity(&self, sigma: &Vector3<f64>) -> Vector3<f64> {
        sigma.map(|x| (x * self.velocity_scale).max(self.velocity_floor))
    }
}

impl Timed for PositionFix {
    fn time(&self) -> f64 {
        self.time
    }
}

/// How the fixes are used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssPositionSettings {
    /// Antenna lever arm from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
    /// A fixed NIS threshold instead of the probability gate (for inputs whose standard
    /// deviations are known to be optimistic).
    pub gate_nis: Option<f64>,
    /// After this many consecutive rejected fixes the next one is used ungated, so a filter
    /// that has drifted cannot lock itself out — unless the run of rejections began with
    /// a GNSS jump ([`JumpTest`]): then it is a GNSS fault and the gate stays closed.
    pub gate_reopen_after: usize,
    /// How a jump of the fixes against the INS is told.
    pub jump: JumpTest,
    /// The σ rule of fixes without a quality flag, or of a quality without its own rule.
    pub sigma: SigmaRule,
    /// The σ rule of each quality `Q` (index 1–6), where one is given.
    pub quality: [Option<SigmaRule>; 7],
    /// Whether a fix's velocity updates with its position.
    pub velocity: bool,
}

impl Default for GnssPositionSettings {
    fn default() -> Self {
        Self {
            lever_arm_b: Vector3::zeros(),
            gate_probability: Some(0.9999),
            gate_nis: None,
            gate_reopen_after: 8,
            jump: JumpTest::default(),
            sigma: SigmaRule::default(),
            quality: [None; 7],
            velocity: false,
        }
    }
}

/// A GNSS fault is a jump: between two fixes the GNSS position moves differently from the
/// INS position over the same interval. An INS that has drifted moves smoothly against the
/// fixes (its error grows with its velocity error times the interval); a fix that is
/// suddenly 50 m off does not. A jump is a difference of the two displacements larger than
/// `sigmas` times the two fixes' combined σ plus `speed` times the interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpTest {
    /// Multiple of the fixes' combined σ.
    pub sigmas: f64,
    /// The INS velocity error allowed for \[m/s\].
    pub speed: f64,
}

impl Default for JumpTest {
    /// Six σ, and 1 m/s (a consumer INS between fixes is good to decimetres per second;
    /// after an outage the allowance grows with its length).
    fn default() -> Self {
        Self {
            sigmas: 6.0,
            speed: 1.0,
        }
    }
}

/// The previous fix, its σ and the INS position at its time.
#[derive(Debug, Clone, Copy)]
struct Previous {
    time: f64,
    fix: Vector3<f64>,
    sigma: Vector3<f64>,
    ins: Vector3<f64>,
}

/// The GNSS position sensor.
#[derive(Debug)]
pub struct GnssPositionSensor<'s> {
    readings: Readings<'s, PositionFix>,
    settings: GnssPositionSettings,
    rejected_in_a_row: usize,
    previous: Option<Previous>,
    /// A run of rejections that began with a jump: the fixes are faulty.
    fault: bool,
}

impl<'s> GnssPositionSensor<'s> {
    /// A sensor of these fixes.
    pub fn new(readings: Readings<'s, PositionFix>, settings: GnssPositionSettings) -> Self {
        Self {
            readings,
            settings,
            rejected_in_a_row: 0,
            previous: None,
            fault: false,
        }
    }

    /// Whether the fix at `time` (geodetic, σ north/east/down) jumps against the INS
    /// position `ins` (geodetic) since the previous fix.
    fn jumps(
        &self,
        time: f64,
        fix: &Vector3<f64>,
        sigma: &Vector3<f64>,
        ins: &Vector3<f64>,
    ) -> bool {
        let Some(p) = self.previous else {
            return false;
        };
        let ned = |a: &Vector3<f64>, b: &Vector3<f64>| {
            let m = ins_models::earth::meridian_radius(b[0]) + b[2];
            let n = (ins_models::earth::prime_vertical_radius(b[0]) + b[2]) * b[0].cos();
            Vector3::new((a[0] - b[0]) * m, (a[1] - b[1]) * n, -(a[2] - b[2]))
        };
        let difference = ned(fix, &p.fix) - ned(ins, &p.ins);
        let j = &self.settings.jump;
        let allowed = j.sigmas * (sigma.norm_squared() + p.sigma.norm_squared()).sqrt()
            + j.speed * (time - p.time).abs();
        difference.norm() > allowed
    }

    /// The σ rule of a fix.
    fn rule(&self, fix: &PositionFix) -> SigmaRule {
        let s = &self.settings;
        fix.quality
            .and_then(|q| s.quality.get(usize::from(q)).copied().flatten())
            .unwrap_or(s.sigma)
    }

    /// The gate of the next update: open after `gate_reopen_after` rejections in a row,
    /// unless they are a GNSS fault.
    fn gate(&self) -> Gate<f64> {
        let s = &self.settings;
        if self.rejected_in_a_row >= s.gate_reopen_after && !self.fault {
            return Gate::None;
        }
        match (s.gate_nis, s.gate_probability) {
            (Some(t), _) => Gate::Threshold(t),
            (None, Some(p)) => Gate::Probability(p),
            (None, None) => Gate::None,
        }
    }
}

impl Sensor for GnssPositionSensor<'_> {
    fn name(&self) -> &'static str {
        "gnss_position"
    }

    fn outcome_names(&self) -> Vec<&'static str> {
        if self.settings.velocity {
            vec![GNSS_POSITION, GNSS_POSITION_VELOCITY]
        } else {
            vec![GNSS_POSITION]
        }
    }

    fn is_gnss(&self) -> bool {
        true
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }
}

/// The outcome of a position update.
const GNSS_POSITION: &str = "gnss_position";
/// The outcome of a position and velocity update.
const GNSS_POSITION_VELOCITY: &str = "gnss_position_velocity";

/// Two linearized measurements as one: `[ν₁; ν₂]`, `[H₁; H₂]`, `diag(R₁, R₂)`.
fn stacked<const A: usize>(a: &Linearized<A, 3>, b: &Linearized<A, 3>) -> Linearized<A, 6> {
    let mut h = SMatrix::<f64, 6, A>::zeros();
    h.fixed_rows_mut::<3>(0).copy_from(&a.h);
    h.fixed_rows_mut::<3>(3).copy_from(&b.h);
    let mut r = SMatrix::<f64, 6, 6>::zeros();
    r.fixed_view_mut::<3, 3>(0, 0).copy_from(&a.r);
    r.fixed_view_mut::<3, 3>(3, 3).copy_from(&b.r);
    let mut innovation = SVector::<f64, 6>::zeros();
    innovation.fixed_rows_mut::<3>(0).copy_from(&a.innovation);
    innovation.fixed_rows_mut::<3>(3).copy_from(&b.innovation);
    Linearized { innovation, h, r }
}

impl<const A: usize> Fuse<A> for GnssPositionSensor<'_> {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(fix) = self.readings.take()? else {
            return Ok(());
        };
        let rule = self.rule(&fix);
        let nav = fusion.navigation();
        let (lat, lon, _) = nav.lat_lon_wander();
        let ned_to_enu = |v: Vector3<f64>| Vector3::new(v[1], v[0], -v[2]);
        let sigma = rule.position(&fix.sigma_ned);
        let ins = Vector3::new(lat, lon, nav.h);
        let jumped = self.jumps(fix.time, &fix.geodetic, &sigma, &ins);
        self.previous = Some(Previous {
            time: fix.time,
            fix: fix.geodetic,
            sigma,
            ins,
        });
        if jumped && self.fault {
            // the fixes jumped back: the fault is over, the gate decides again
            self.fault = false;
            self.rejected_in_a_row = 0;
        }
        let s = &self.settings;
        let position = GnssPosition {
            ins_geodetic: Vector3::new(lat, lon, nav.h),
            c_b_l: nav.c_b_l,
            lever_arm_b: s.lever_arm_b,
            fix_geodetic: fix.geodetic,
            sigma_enu: Vector3::new(sigma[1], sigma[0], sigma[2]),
            index: fusion.index(),
        };
        let outcome = match fix.velocity.filter(|_| s.velocity) {
            None => fusion.fuse::<_, 3>(&position, self.gate())?,
            Some(v) => {
                let sigma = rule.velocity(&v.sigma_ned);
                let velocity = GnssVelocity {
                    ins_latitude: lat,
                    ins_velocity_enu: nav.v_l,
                    c_b_l: nav.c_b_l,
                    omega_ib_b: fusion.angular_rate(),
                    lever_arm_b: s.lever_arm_b,
                    velocity_enu: ned_to_enu(v.velocity_ned),
                    sigma_enu: Vector3::new(sigma[1], sigma[0], sigma[2]),
                    index: fusion.index(),
                };
                let method = fusion.jacobian();
                let joint = stacked(
                    &linearize_by::<_, A, 3>(&position, method),
                    &linearize_by::<_, A, 3>(&velocity, method),
                );
                fusion.fuse_linearized(GNSS_POSITION_VELOCITY, &joint, self.gate())?
            }
        };
        if outcome.accepted {
            self.rejected_in_a_row = 0;
            self.fault = false;
        } else {
            if jumped && self.rejected_in_a_row == 0 {
                self.fault = true;
            }
            self.rejected_in_a_row += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aiding_models::ErrorStateIndex;
    use ins_models::error_model::JacobianMethod;
    use nalgebra::Matrix3;

    fn fix(quality: Option<u8>) -> PositionFix {
        PositionFix {
            time: 1.0,
            geodetic: Vector3::new(0.7, 0.2, 100.0),
            sigma_ned: Vector3::new(0.01, 0.02, 0.03),
            velocity: Some(FixVelocity {
                velocity_ned: Vector3::new(10.0, -2.0, 0.5),
                sigma_ned: Vector3::repeat(0.01),
            }),
            quality,
        }
    }

    /// A quality with its own rule takes it; one without, and a fix without a flag, take the
    /// default; the floors and scales apply per axis.
    #[test]
    fn each_quality_takes_its_own_sigma_rule() {
        let float = SigmaRule {
            position_scale: 2.0,
            position_floor: 0.3,
            velocity_scale: 1.0,
            velocity_floor: 0.05,
        };
        let mut settings = GnssPositionSettings {
            sigma: SigmaRule {
                position_floor: 0.015,
                ..SigmaRule::default()
            },
            ..GnssPositionSettings::default()
        };
        settings.quality[2] = Some(float);
        let sensor = GnssPositionSensor::new(Readings::new(std::iter::empty()), settings);
        assert_eq!(sensor.rule(&fix(Some(2))), float);
        assert_eq!(sensor.rule(&fix(Some(1))), settings.sigma);
        assert_eq!(sensor.rule(&fix(None)), settings.sigma);
        let f = fix(Some(2));
        assert_eq!(float.position(&f.sigma_ned), Vector3::new(0.3, 0.3, 0.3));
        assert_eq!(
            settings.sigma.position(&f.sigma_ned),
            Vector3::new(0.015, 0.02, 0.03)
        );
        assert_eq!(
            float.velocity(&Vector3::repeat(0.01)),
            Vector3::repeat(0.05)
        );
    }

    /// The joint update's rows are the position's and the velocity's, `R` block-diagonal.
    #[test]
    fn the_joint_measurement_stacks_position_and_velocity() {
        let index = ErrorStateIndex::NINE;
        let c_b_l = Matrix3::identity();
        let p = GnssPosition {
            ins_geodetic: Vector3::new(0.7, 0.2, 100.0),
            c_b_l,
            lever_arm_b: Vector3::new(1.0, 0.2, -0.5),
            fix_geodetic: Vector3::new(0.7 + 1e-7, 0.2, 100.5),
            sigma_enu: Vector3::new(0.02, 0.01, 0.03),
            index,
        };
        let v = GnssVelocity {
            ins_latitude: 0.7,
            ins_velocity_enu: Vector3::new(1.0, 2.0, 0.0),
            c_b_l,
            omega_ib_b: Vector3::new(0.0, 0.0, 0.1),
            lever_arm_b: Vector3::new(1.0, 0.2, -0.5),
            velocity_enu: Vector3::new(1.1, 2.0, 0.1),
            sigma_enu: Vector3::repeat(0.05),
            index,
        };
        let a = linearize_by::<_, 15, 3>(&p, JacobianMethod::Generated);
        let b = linearize_by::<_, 15, 3>(&v, JacobianMethod::Generated);
        let j = stacked(&a, &b);
        assert_eq!(j.h.fixed_rows::<3>(0), a.h);
        assert_eq!(j.h.fixed_rows::<3>(3), b.h);
        assert_eq!(j.r.fixed_view::<3, 3>(0, 0), a.r);
        assert_eq!(j.r.fixed_view::<3, 3>(3, 3), b.r);
        assert_eq!(j.r.fixed_view::<3, 3>(0, 3).abs().max(), 0.0);
        assert_eq!(j.innovation.fixed_rows::<3>(3), b.innovation);
    }
}
