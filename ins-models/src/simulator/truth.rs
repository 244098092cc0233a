//! Truth along a trajectory and the ideal IMU increments by inverse mechanization.
//!
//! From the profile (speed, heading, flight path and their rates) the truth follows in
//! closed form, except the geodetic position, which is integrated:
//!
//! - `v^G = s [cos γ sin ψ, cos γ cos ψ, sin γ]` (ENU), and its derivative `v̇^G`;
//! - attitude `C_B^G` from (roll, pitch, yaw) = (`atan(s ψ̇/g₀)`, γ, ψ), and `ω_GB^B` from the
//!   Euler rates;
//! - eq. (7) inverted: `ω_IB^B = C_G^B (ω_IE^G + ω_EG^G) + ω_GB^B`;
//! - eq. (8) inverted: `f^B = C_G^B (v̇^G − g^G + (2 ω_IE^G + ω_EG^G) × v^G)`;
//! - `φ̇ = v_N/(R_N + h)`, `λ̇ = v_E/((R_E + h) cos φ)`, `ḣ = v_U` (eqs. (14), (15)).
//!
//! Position and the increments `Δθ = ∫ω_IB^B dt`, `Δv = ∫f^B dt` are integrated together by
//! classical Runge–Kutta (RK4) with `substeps` steps per IMU interval: the increments are
//! what an ideal integrating IMU outputs.

use super::trajectory::{STANDARD_GRAVITY, Trajectory};
use crate::attitude::Euler;
use crate::earth::{earth_rate_enu, meridian_radius, normal_gravity, prime_vertical_radius};
use crate::error::{InsError, Result};
use crate::mechanization::{ImuIncrement, NavState};
use crate::transport_rate::geographic_exact;
use nalgebra::{SVector, Vector3};

/// The true state at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    /// Time since the start \[s\].
    pub t: f64,
    /// Geodetic latitude \[rad\].
    pub lat: f64,
    /// Longitude \[rad\].
    pub lon: f64,
    /// Ellipsoidal height \[m\].
    pub h: f64,
    /// ENU velocity \[m/s\].
    pub v_enu: Vector3<f64>,
    /// Roll, pitch, true heading.
    pub euler: Euler,
    /// True body rate `ω_IB^B` at `t` \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
    /// True specific force `f^B` at `t` \[m/s²\].
    pub f_b: Vector3<f64>,
}

impl TruthSample {
    /// The truth as a mechanization state in a frame with wander angle `alpha`.
    pub fn nav_state(&self, alpha: f64) -> NavState {
        NavState::from_geodetic(self.lat, self.lon, self.h, alpha, &self.v_enu, &self.euler)
    }
}

/// Kinematics at time `t` and position `(lat, lon, h)`: position rates, body rate,
/// specific force, velocity, attitude.
fn kinematics(
    traj: &Trajectory,
    t: f64,
    lat: f64,
    h: f64,
) -> (
    Vector3<f64>,
    Vector3<f64>,
    Vector3<f64>,
    Vector3<f64>,
    Euler,
) {
    let p = traj.profile(t);
    let [s, s_dot, _] = p.speed;
    let [psi, psi_dot, psi_ddot] = p.heading;
    let [gam, gam_dot, _] = p.flight_path;
    let (sp, cp) = (psi.sin(), psi.cos());
    let (sg, cg) = (gam.sin(), gam.cos());
    let u = Vector3::new(cg * sp, cg * cp, sg);
    let u_dot = Vector3::new(
        -sg * gam_dot * sp + cg * cp * psi_dot,
        -sg * gam_dot * cp - cg * sp * psi_dot,
        cg * gam_dot,
    );
    let v = u * s;
    let v_dot = u * s_dot + u_dot * s;
    // coordinated-turn bank and its rate
    let b = s * psi_dot / STANDARD_GRAVITY;
    let roll = b.atan();
    let roll_dot = (s_dot * psi_dot + s * psi_ddot) / STANDARD_GRAVITY / (1.0 + b * b);
    let euler = Euler::new(roll, gam, psi);
    let rates = Euler::new(roll_dot, gam_dot, psi_dot);
    let c_b_g = euler.to_dcm_enu();
    let w_gb_b = euler.body_rate(&rates);
    let w_ie = earth_rate_enu(lat);
    let rho = geographic_exact(lat, h, &v);
    let g = Vector3::new(0.0, 0.0, -normal_gravity(lat, h));
    let omega_ib_b = c_b_g.transpose() * (w_ie + rho) + w_gb_b;
    let f_b = c_b_g.transpose() * (v_dot - g + (w_ie * 2.0 + rho).cross(&v));
    let pos_dot = Vector3::new(
        v[1] / (meridian_radius(lat) + h),
        v[0] / ((prime_vertical_radius(lat) + h) * lat.cos()),
        v[2],
    );
    (pos_dot, omega_ib_b, f_b, v, euler)
}

type Aug = SVector<f64, 9>;

/// Generates truth and ideal IMU increments at a fixed rate, one sample at a time
/// (streaming: memory does not grow with the length of the run).
#[derive(Debug, Clone)]
pub struct ImuSimulator {
    traj: Trajectory,
    dt: f64,
    substeps: usize,
    k: u64,
    pos: Vector3<f64>,
}

impl ImuSimulator {
    /// A simulator at IMU interval `dt` with `substeps` RK4 steps per interval (≥ 1).
    pub fn new(traj: Trajectory, dt: f64, substeps: usize) -> Result<Self> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(InsError::BadTimeStep { dt, step: 0 });
        }
        if substeps == 0 {
            return Err(InsError::InvalidParameter {
                what: "substeps".into(),
                reason: "must be at least 1".into(),
            });
        }
        let i = traj.initial;
        let pos = Vector3::new(i.lat_deg.to_radians(), i.lon_deg.to_radians(), i.height_m);
        Ok(Self {
            traj,
            dt,
            substeps,
            k: 0,
            pos,
        })
    }
    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }
    /// IMU interval \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Number of samples to cover the trajectory.
    pub fn len(&self) -> u64 {
        (self.traj.duration() / self.dt).round() as u64
    }
    /// Whether the trajectory is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The truth at the current time.
    pub fn truth(&self) -> TruthSample {
        let t = self.k as f64 * self.dt;
        let (_, omega_ib_b, f_b, v_enu, euler) =
            kinematics(&self.traj, t, self.pos[0], self.pos[2]);
        TruthSample {
            t,
            lat: self.pos[0],
            lon: self.pos[1],
            h: self.pos[2],
            v_enu,
            euler,
            omega_ib_b,
            f_b,
        }
    }

    fn deriv(&self, t: f64, z: &Aug) -> Aug {
        let (pd, w, f, _, _) = kinematics(&self.traj, t, z[0], z[2]);
        Aug::from_column_slice(&[pd[0], pd[1], pd[2], w[0], w[1], w[2], f[0], f[1], f[2]])
    }

    /// Advances one IMU interval: returns the ideal increment over it and the truth at its
    /// end.
    pub fn advance(&mut self) -> (ImuIncrement, TruthSample) {
        let t0 = self.k as f64 * self.dt;
        let h = self.dt / self.substeps as f64;
        let mut z = Aug::zeros();
        z[0] = self.pos[0];
        z[1] = self.pos[1];
        z[2] = self.pos[2];
        for j in 0..self.substeps {
            let t = t0 + j as f64 * h;
            let k1 = self.deriv(t, &z);
            let k2 = self.deriv(t + 0.5 * h, &(z + k1 * (0.5 * h)));
            let k3 = self.deriv(t + 0.5 * h, &(z + k2 * (0.5 * h)));
            let k4 = self.deriv(t + h, &(z + k3 * h));
            z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        self.pos = Vector3::new(z[0], z[1], z[2]);
        self.k += 1;
        let imu = ImuIncrement {
            dt: self.dt,
            dtheta: Vector3::new(z[3], z[4], z[5]),
            dv: Vector3::new(z[6], z[7], z[8]),
        };
        (imu, self.truth())
    }
}
