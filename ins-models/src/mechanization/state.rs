//! The whole navigation state of the strapdown mechanization: `C_B^L`, `v^L`, `C_L^E`, `h`.

use crate::attitude::{Euler, orthonormalize};
use crate::earth::geodetic_to_ecef;
use crate::frames::{
    Body, Dcm, Ecef, Enu, LocalLevel, Vec3, c_local_to_ecef, c_wander_to_enu, lat_lon_wander_matrix,
};
use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// The mechanization's whole state (the notes' eqs. (7)–(9) integrate exactly these).
///
/// Position is carried as the DCM `C_L^E` plus ellipsoidal height, not as latitude and
/// longitude, so the state is regular over the poles in the wander-azimuth modes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState<S: Scalar = f64> {
    /// `C_B^L`: body to local level (attitude), eq. (7).
    pub c_b_l: Matrix3<S>,
    /// `v^L`: velocity relative to the earth, in local-level axes \[m/s\], eq. (8).
    pub v_l: Vector3<S>,
    /// `C_L^E`: local level to ECEF (horizontal position and wander angle), eq. (9).
    pub c_l_e: Matrix3<S>,
    /// Ellipsoidal height `h` \[m\].
    pub h: S,
}

impl<S: Scalar> NavState<S> {
    /// A state from geodetic position, wander angle `alpha` (0 for geographic), ENU velocity
    /// and Euler angles (true heading), all converted into the L frame.
    pub fn from_geodetic(
        lat: S,
        lon: S,
        h: S,
        alpha: S,
        v_enu: &Vector3<S>,
        euler: &Euler<S>,
    ) -> Self {
        let c_l_g = *c_wander_to_enu(alpha).matrix();
        Self {
            c_b_l: c_l_g.transpose() * euler.to_dcm_enu(),
            v_l: c_l_g.transpose() * v_enu,
            c_l_e: *c_local_to_ecef(lat, lon, alpha).matrix(),
            h,
        }
    }
    /// Latitude, longitude and wander angle \[rad\] from `C_L^E`.
    pub fn lat_lon_wander(&self) -> (S, S, S) {
        lat_lon_wander_matrix(&self.c_l_e)
    }
    /// `C_L^G` (wander rotation) of this state.
    pub fn c_l_g(&self) -> Matrix3<S> {
        let (_, _, alpha) = self.lat_lon_wander();
        *c_wander_to_enu(alpha).matrix()
    }
    /// Velocity in ENU.
    pub fn v_enu(&self) -> Vector3<S> {
        self.c_l_g() * self.v_l
    }
    /// Euler angles (roll, pitch, true heading) of `C_B^G = C_L^G C_B^L`.
    pub fn euler(&self) -> Euler<S> {
        Euler::from_dcm_enu(&(self.c_l_g() * self.c_b_l))
    }
    /// ECEF position \[m\].
    pub fn position_ecef(&self) -> Vector3<S> {
        let (lat, lon, _) = self.lat_lon_wander();
        geodetic_to_ecef(lat, lon, self.h)
    }
    /// Typed attitude `C_B^L`.
    pub fn attitude(&self) -> Dcm<Body, LocalLevel, S> {
        Dcm::from_matrix_unchecked(self.c_b_l)
    }
    /// Typed position DCM `C_L^E`.
    pub fn position_dcm(&self) -> Dcm<LocalLevel, Ecef, S> {
        Dcm::from_matrix_unchecked(self.c_l_e)
    }
    /// Typed velocity `v^L`.
    pub fn velocity(&self) -> Vec3<LocalLevel, S> {
        Vec3::from_vector(self.v_l)
    }
    /// Typed ENU velocity.
    pub fn velocity_enu(&self) -> Vec3<Enu, S> {
        Vec3::from_vector(self.v_enu())
    }
    /// Re-orthonormalizes both DCMs (one iteration of
    /// [`orthonormalize`](crate::attitude::orthonormalize)).
    pub fn orthonormalize(&mut self) {
        self.c_b_l = orthonormalize(&self.c_b_l, 1);
        self.c_l_e = orthonormalize(&self.c_l_e, 1);
    }
}

impl NavState<f64> {
    /// Position difference `self − other` in metres, resolved in ENU at `other`
    /// (a navigation engineer's position error).
    pub fn position_error_enu(&self, truth: &NavState<f64>) -> Vector3<f64> {
        let (lat, lon, _) = truth.lat_lon_wander();
        crate::earth::c_enu_to_ecef(lat, lon).transpose()
            * (self.position_ecef() - truth.position_ecef())
    }
    /// Attitude error angles `[δroll, δpitch, δheading]`-like small-angle vector in ENU:
    /// the rotation vector of `C_B^G(self) (C_B^G(truth))ᵀ` \[rad\].
    pub fn attitude_error_enu(&self, truth: &NavState<f64>) -> Vector3<f64> {
        let a = self.c_l_g() * self.c_b_l;
        let b = truth.c_l_g() * truth.c_b_l;
        crate::attitude::rotation_vector(&(a * b.transpose()))
    }
}
