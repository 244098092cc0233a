//! One step of the strapdown mechanization, eqs. (7)–(11), from IMU increments.
//!
//! The algorithm is the classic two-sample, midpoint predictor–corrector scheme (Savage
//! 1998, *Strapdown Inertial Navigation Integration Algorithm Design*, parts 1–2; Shin 2005,
//! §2.3; as in KF-GINS `insmech.cpp`), written for the local-level frame L of any azimuth
//! mode, with position as `C_L^E` and height:
//!
//! 1. **Velocity** (eq. (8)): body increment with rotation and sculling corrections
//!    `Δv_B = Δv_k + ½ Δθ_k × Δv_k + ⅙ Δθ_k × (Δθ_k × Δv_k)
//!    + (Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k)/12` (the ⅙ term is the second-order term of
//!    Savage's exact rotation compensation, eq. 7.2.2.2.2-23);
//!    `v_k = v_{k−1} + (I − ½[ζ×]) C_B^L(k−1) Δv_B + (g − (2ω_IE^L + ω_EL^L) × v) Δt`
//!    with `ζ = (ω_IE^L + ω_EL^L) Δt`, earth rate (11), transport rate (10) and gravity
//!    evaluated at the extrapolated midpoint (predictor with `k−1` values, then corrector).
//! 2. **Position** (eq. (9)): `C_L^E(k) = C_L^E(k−1) exp([ω_EL^L Δt ×])`, transport rate at
//!    the midpoint with the mean velocity; `h_k = h_{k−1} + ½ (v_U(k−1) + v_U(k)) Δt`.
//! 3. **Attitude** (eq. (7)): `C_B^L(k) = exp(−[ζ×]) C_B^L(k−1) exp([φ_B×])`, body rotation
//!    vector with coning correction `φ_B = Δθ_k + (Δθ_{k−1} × Δθ_k)/12`.
//!
//! No allocation: every quantity is a stack `Matrix3`/`Vector3`.

use super::state::NavState;
use super::vertical::{VerticalChannel, VerticalLoopState, vertical_corrections};
use crate::attitude::{rotation_matrix, skew};
use crate::earth::normal_gravity_sin2;
use crate::error::{InsError, Result};
use crate::transport_rate::{Azimuth, earth_rate_local, wander_exact};
use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// One IMU sample: integrated angular rate and specific force over `dt`, in body axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuIncrement<S: Scalar = f64> {
    /// Sample interval `t_k − t_{k−1}` \[s\].
    pub dt: S,
    /// `Δθ = ∫ ω_IB^B dt` \[rad\].
    pub dtheta: Vector3<S>,
    /// `Δv = ∫ f^B dt` \[m/s\].
    pub dv: Vector3<S>,
}

impl<S: Scalar> ImuIncrement<S> {
    /// Increments from constant rates: `Δθ = ω dt`, `Δv = f dt`.
    pub fn from_rates(omega_ib_b: &Vector3<S>, f_b: &Vector3<S>, dt: S) -> Self {
        Self {
            dt,
            dtheta: omega_ib_b * dt,
            dv: f_b * dt,
        }
    }
}

/// Local gravity vector `g^L = [0, 0, −γ(φ, h)]` (plumb-bob gravity along the ellipsoid
/// normal; the `g'` of eq. (8)), from `C_L^E` and height.
///
/// The third row of `C_L^E` is the up axis in ECEF, `(c₃₁, c₃₂, c₃₃) = (cos φ sin α,
/// cos φ cos α, sin φ)` (eq. (11)), so `sin²φ = c₃₃² / (c₃₁² + c₃₂² + c₃₃²)`: exactly
/// `sin²(atan2(c₃₃, √(c₃₁² + c₃₂²)))` of
/// [`lat_lon_wander_matrix`](crate::frames::lat_lon_wander_matrix), without its three
/// `atan2` (the row norm keeps it exact for a slightly non-orthonormal `C_L^E` too).
pub fn gravity_local<S: Scalar>(c_l_e: &Matrix3<S>, h: S) -> Vector3<S> {
    let (d31, d32, d33) = (c_l_e[(2, 0)], c_l_e[(2, 1)], c_l_e[(2, 2)]);
    let s2 = d33 * d33 / (d31 * d31 + d32 * d32 + d33 * d33);
    Vector3::new(S::zero(), S::zero(), -normal_gravity_sin2(s2, h))
}

/// The strapdown integrator: state, azimuth mode, vertical channel and the previous sample
/// (for coning and sculling).
#[derive(Debug, Clone, PartialEq)]
pub struct Strapdown<S: Scalar = f64> {
    /// The whole navigation state.
    pub state: NavState<S>,
    /// Azimuth mode of the L frame.
    pub azimuth: Azimuth,
    /// Vertical-channel treatment.
    pub vertical: VerticalChannel,
    vertical_loop: VerticalLoopState<S>,
    previous: Option<ImuIncrement<S>>,
    steps: u64,
}

/// How many steps between re-orthonormalizations of the DCMs.
const ORTHONORMALIZE_EVERY: u64 = 256;

impl<S: Scalar> Strapdown<S> {
    /// A new integrator at `state`, undamped vertical channel.
    ///
    /// For [`Azimuth::Geographic`] the wander angle of `state` must be zero.
    pub fn new(state: NavState<S>, azimuth: Azimuth) -> Self {
        Self {
            state,
            azimuth,
            vertical: VerticalChannel::Undamped,
            vertical_loop: VerticalLoopState { u: S::zero() },
            previous: None,
            steps: 0,
        }
    }
    /// Sets the vertical-channel treatment (builder).
    pub fn with_vertical_channel(mut self, vertical: VerticalChannel) -> Self {
        self.vertical = vertical;
        self
    }
    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Forgets the previous sample (after a data gap): the next step assumes constant rates.
    pub fn reset_history(&mut self) {
        self.previous = None;
    }

    /// Advances by one IMU increment. `height_aid` (ellipsoidal height \[m\]) feeds the
    /// vertical damping loop when one is configured; it is ignored otherwise.
    ///
    /// Errors (state untouched): non-positive or non-finite `dt`, non-finite increments.
    pub fn step(&mut self, imu: &ImuIncrement<S>, height_aid: Option<S>) -> Result<()> {
        let dt = imu.dt.value();
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(InsError::BadTimeStep {
                dt,
                step: self.steps,
            });
        }
        for k in 0..3 {
            check("Δθ", imu.dtheta[k].value())?;
            check("Δv", imu.dv[k].value())?;
        }
        if let Some(h) = height_aid {
            check("height aid", h.value())?;
        }
        let prev = self.previous.unwrap_or(*imu);
        self.state = self.propagate(&prev, imu, height_aid);
        self.previous = Some(*imu);
        self.steps += 1;
        if self.steps.is_multiple_of(ORTHONORMALIZE_EVERY) {
            self.state.orthonormalize();
        }
        Ok(())
    }

    /// Rate-input form: advances by `dt` with constant body rate `ω_IB^B` and specific force
    /// `f^B` (no coning or sculling: they vanish for constant rates).
    pub fn step_rates(
        &mut self,
        omega_ib_b: &Vector3<S>,
        f_b: &Vector3<S>,
        dt: S,
        height_aid: Option<S>,
    ) -> Result<()> {
        let imu = ImuIncrement::from_rates(omega_ib_b, f_b, dt);
        self.previous = None;
        self.step(&imu, height_aid)?;
        self.previous = None;
        Ok(())
    }

    fn propagate(
        &mut self,
        prev: &ImuIncrement<S>,
        cur: &ImuIncrement<S>,
        height_aid: Option<S>,
    ) -> NavState<S> {
        let x = &self.state;
        let az = self.azimuth;
        let dt = cur.dt;
        let half = S::from_f64(0.5);
        let twelfth = S::from_f64(1.0 / 12.0);
        let two = S::from_f64(2.0);
        let eye = Matrix3::<S>::identity();

        // ---- velocity, eq. (8): rotation and sculling corrections
        let rot = cur.dtheta.cross(&cur.dv);
        let dv_b = cur.dv
            + rot * half
            + cur.dtheta.cross(&rot) * S::from_f64(1.0 / 6.0)
            + (prev.dtheta.cross(&cur.dv) + prev.dv.cross(&cur.dtheta)) * twelfth;
        let f_l = x.c_b_l * dv_b;
        // predictor: rates at k−1 (eqs. (10), (11))
        let w_ie = earth_rate_local(&x.c_l_e);
        let w_el = wander_exact(az, &x.c_l_e, x.h, &x.v_l);
        let g = gravity_local(&x.c_l_e, x.h);
        let dv_f = (eye - skew(&((w_ie + w_el) * dt)) * half) * f_l;
        let dv_g = (g - (w_ie * two + w_el).cross(&x.v_l)) * dt;
        let v_mid = x.v_l + (dv_f + dv_g) * half;
        // midpoint position
        let h_mid = x.h + v_mid[2] * dt * half;
        let w_el_pred = wander_exact(az, &x.c_l_e, h_mid, &v_mid);
        let c_l_e_mid = x.c_l_e * rotation_matrix(&(w_el_pred * (dt * half)));
        // corrector: rates at the midpoint
        let w_ie_m = earth_rate_local(&c_l_e_mid);
        let w_el_m = wander_exact(az, &c_l_e_mid, h_mid, &v_mid);
        let g_m = gravity_local(&c_l_e_mid, h_mid);
        let dv_f = (eye - skew(&((w_ie_m + w_el_m) * dt)) * half) * f_l;
        let dv_g = (g_m - (w_ie_m * two + w_el_m).cross(&v_mid)) * dt;
        let mut v_new = x.v_l + dv_f + dv_g;

        // ---- position, eq. (9), and height
        let v_avg = (x.v_l + v_new) * half;
        let mut h_new = x.h + v_avg[2] * dt;
        let w_el_pos = wander_exact(az, &c_l_e_mid, h_mid, &v_avg);
        let c_l_e_new = x.c_l_e * rotation_matrix(&(w_el_pos * dt));

        // vertical damping hook
        if let Some(h_aid) = height_aid {
            let (dh, dvu) =
                vertical_corrections(&self.vertical, &mut self.vertical_loop, x.h - h_aid, dt);
            h_new += dh;
            v_new[2] += dvu;
        }

        // ---- attitude, eq. (7): coning-corrected body rotation, L-frame rotation
        let phi_b = cur.dtheta + prev.dtheta.cross(&cur.dtheta) * twelfth;
        let zeta = (w_ie_m + w_el_pos) * dt;
        let c_b_l_new = rotation_matrix(&(-zeta)) * x.c_b_l * rotation_matrix(&phi_b);

        NavState {
            c_b_l: c_b_l_new,
            v_l: v_new,
            c_l_e: c_l_e_new,
            h: h_new,
        }
    }
}

fn check(what: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InsError::NotFinite { what, value })
    }
}
