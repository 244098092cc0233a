//! The nominal navigation state at which the error dynamics are linearized.
//!
//! The psi-angle model (eqs. (25)–(27)) has coefficients that depend on the trajectory
//! (Segment 4, "Not constant coefficient"): latitude, height, velocity, attitude, the
//! specific force and angular rate sensed by the IMU, and the earth model.

use crate::earth;
use crate::mechanization::NavState;
use crate::transport_rate::Azimuth;
use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// The earth quantities the error model needs at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthShape<S> {
    /// Meridian radius of curvature `R_M` \[m\].
    pub meridian_radius: S,
    /// Prime-vertical (transverse) radius of curvature `R_N` \[m\].
    pub transverse_radius: S,
    /// Magnitude of gravity `g` at the point \[m/s²\].
    pub gravity: S,
    /// The radius `R` in the gravity-gradient terms `−(g/R) ΔR_H` and `(2g/R) ΔR_U` of
    /// eq. (26) \[m\]: `|r|` for a spherical earth, `√(R_M R_N) + h` for WGS-84.
    pub gravity_radius: S,
    /// Earth rotation rate `Ω` \[rad/s\].
    pub earth_rate: S,
}

/// Nominal navigation state and IMU output: the "nav state, IMU" of `ẋ = f(δx; nav, IMU)`.
///
/// Local level L is geographic ENU (x east, y north, z up) rotated about up by the wander
/// angle `α` (`α = 0` and [`Azimuth::Geographic`]: ENU itself); the body is x nose, y right
/// wing, z down; `c_b_l` is `C_B^L`, mapping body vectors to local level. The psi-angle
/// equations (25)–(27) are vector equations: they hold in any local-level frame with
/// `ω_IE`, `ω_EL` (that frame's own transport rate, eq. (10)) and `a_sf` resolved in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavPoint<S: Scalar> {
    /// Latitude `φ` \[rad\] (geodetic for WGS-84, geocentric for the sphere).
    pub latitude: S,
    /// Height above the reference surface `h` \[m\].
    pub height: S,
    /// Velocity relative to the earth in local level, `v^L = (v_E, v_N, v_U)` \[m/s\].
    pub velocity_l: Vector3<S>,
    /// Attitude `C_B^L`.
    pub c_b_l: Matrix3<S>,
    /// Specific force sensed by the accelerometers, `a_sf^B` \[m/s²\].
    pub specific_force_b: Vector3<S>,
    /// Angular rate sensed by the gyros, `ω_IB^B` \[rad/s\].
    pub angular_rate_b: Vector3<S>,
    /// Earth radii, gravity and rotation rate at the point.
    pub earth: EarthShape<S>,
    /// Wander angle `α` of L (ENU turned by `α` about up; `C_L^G` of
    /// [`c_wander_to_enu`](crate::frames::c_wander_to_enu)) \[rad\].
    pub wander_angle: S,
    /// How L turns about the vertical (sets `ρ_z` of [`transport_rate_l`](Self::transport_rate_l)).
    pub azimuth: Azimuth,
}

impl NavPoint<f64> {
    /// A nav point on the WGS-84 ellipsoid (radii and normal gravity from [`crate::earth`]).
    pub fn wgs84(
        latitude: f64,
        height: f64,
        velocity_l: Vector3<f64>,
        c_b_l: Matrix3<f64>,
        specific_force_b: Vector3<f64>,
        angular_rate_b: Vector3<f64>,
    ) -> Self {
        let rm = earth::meridian_radius(latitude);
        let rn = earth::prime_vertical_radius(latitude);
        Self {
            latitude,
            height,
            velocity_l,
            c_b_l,
            specific_force_b,
            angular_rate_b,
            earth: EarthShape {
                meridian_radius: rm,
                transverse_radius: rn,
                gravity: earth::normal_gravity(latitude, height),
                gravity_radius: (rm * rn).sqrt() + height,
                earth_rate: earth::EARTH_RATE,
            },
            wander_angle: 0.0,
            azimuth: Azimuth::Geographic,
        }
    }

    /// A nav point on a spherical earth of radius `radius` with point-mass gravity
    /// `g = gm / (radius + h)²` pointing to the centre: the textbook setting in which the
    /// psi-angle model is exact to first order (Benson 1975).
    #[allow(clippy::too_many_arguments)]
    pub fn sphere(
        radius: f64,
        gm: f64,
        earth_rate: f64,
        latitude: f64,
        height: f64,
        velocity_l: Vector3<f64>,
        c_b_l: Matrix3<f64>,
        specific_force_b: Vector3<f64>,
        angular_rate_b: Vector3<f64>,
    ) -> Self {
        let r = radius + height;
        Self {
            latitude,
            height,
            velocity_l,
            c_b_l,
            specific_force_b,
            angular_rate_b,
            earth: EarthShape {
                meridian_radius: radius,
                transverse_radius: radius,
                gravity: gm / (r * r),
                gravity_radius: r,
                earth_rate,
            },
            wander_angle: 0.0,
            azimuth: Azimuth::Geographic,
        }
    }

    /// A stationary INS on WGS-84: `v = 0`, ideal IMU output `a_sf^B = −C_L^B g^L =
    /// C_L^B (0, 0, g)` and `ω_IB^B = C_L^B ω_IE^L`.
    pub fn stationary_wgs84(latitude: f64, height: f64, c_b_l: Matrix3<f64>) -> Self {
        let mut p = Self::wgs84(
            latitude,
            height,
            Vector3::zeros(),
            c_b_l,
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let c_l_b = c_b_l.transpose();
        p.specific_force_b = c_l_b * Vector3::new(0.0, 0.0, p.earth.gravity);
        p.angular_rate_b = c_l_b * p.earth_rate_l();
        p
    }

    /// The same point in another scalar type (constants lifted by `S::from_f64`), e.g. dual
    /// numbers for the Jacobian.
    pub fn lift<S: Scalar>(&self) -> NavPoint<S> {
        let v = |x: &Vector3<f64>| x.map(S::from_f64);
        NavPoint {
            latitude: S::from_f64(self.latitude),
            height: S::from_f64(self.height),
            velocity_l: v(&self.velocity_l),
            c_b_l: self.c_b_l.map(S::from_f64),
            specific_force_b: v(&self.specific_force_b),
            angular_rate_b: v(&self.angular_rate_b),
            earth: EarthShape {
                meridian_radius: S::from_f64(self.earth.meridian_radius),
                transverse_radius: S::from_f64(self.earth.transverse_radius),
                gravity: S::from_f64(self.earth.gravity),
                gravity_radius: S::from_f64(self.earth.gravity_radius),
                earth_rate: S::from_f64(self.earth.earth_rate),
            },
            wander_angle: S::from_f64(self.wander_angle),
            azimuth: self.azimuth,
        }
    }

    /// The nav point of a mechanization state (WGS-84) in its own frame L (geographic,
    /// wander or free azimuth, per `azimuth`), with the IMU output `f^B`, `ω_IB^B`.
    /// Latitude and `α` come from `C_L^E`; at a pole `α` is undefined but enters only
    /// multiplied by `cos φ = 0`.
    pub fn from_nav_state(
        state: &NavState<f64>,
        azimuth: Azimuth,
        specific_force_b: Vector3<f64>,
        angular_rate_b: Vector3<f64>,
    ) -> Self {
        let (lat, _, alpha) = state.lat_lon_wander();
        let mut p = Self::wgs84(
            lat,
            state.h,
            state.v_l,
            state.c_b_l,
            specific_force_b,
            angular_rate_b,
        );
        p.wander_angle = alpha;
        p.azimuth = azimuth;
        p
    }
}

impl<S: Scalar> NavPoint<S> {
    /// Earth rate in local level, eq. (11): `ω_IE^L = Ω (sin α cos φ, cos α cos φ, sin φ)`
    /// (the third row of `C_L^E` times `Ω`; ENU `Ω (0, cos φ, sin φ)` for `α = 0`).
    pub fn earth_rate_l(&self) -> Vector3<S> {
        let w = self.earth.earth_rate;
        let (c_lat, s_lat) = (self.latitude.cos(), self.latitude.sin());
        let (s_a, c_a) = (self.wander_angle.sin(), self.wander_angle.cos());
        Vector3::new(w * s_a * c_lat, w * c_a * c_lat, w * s_lat)
    }

    /// Transport rate `ω_EL^L`, the exact form of eq. (10) on the ellipsoid (the notes'
    /// (12)–(13), (16)–(17) are its first-order expansion in `h/R` and `e`). Horizontal part:
    /// the geographic `(−v_N/(R_M+h), v_E/(R_N+h))` with `v^G = C_L^G v^L`, turned into L by
    /// `C_G^L`; vertical part per [`Azimuth`]: `v_E tan φ/(R_N+h)` (geographic, `α = 0`),
    /// `0` (wander), `−Ω sin φ` (free).
    pub fn transport_rate_l(&self) -> Vector3<S> {
        let rm = self.earth.meridian_radius + self.height;
        let rn = self.earth.transverse_radius + self.height;
        let (s_a, c_a) = (self.wander_angle.sin(), self.wander_angle.cos());
        let (vx, vy) = (self.velocity_l[0], self.velocity_l[1]);
        let ve = c_a * vx - s_a * vy;
        let vn = s_a * vx + c_a * vy;
        let (rho_e, rho_n) = (-vn / rm, ve / rn);
        let rho_z = match self.azimuth {
            Azimuth::Geographic => ve * self.latitude.tan() / rn,
            Azimuth::WanderAzimuth => S::zero(),
            Azimuth::FreeAzimuth => -self.earth.earth_rate * self.latitude.sin(),
        };
        Vector3::new(c_a * rho_e + s_a * rho_n, c_a * rho_n - s_a * rho_e, rho_z)
    }

    /// Specific force in local level, `a_sf^L = C_B^L a_sf^B`.
    pub fn specific_force_l(&self) -> Vector3<S> {
        self.c_b_l * self.specific_force_b
    }

    /// The position angle error `e^L` (computer frame relative to true frame) of a
    /// position error `ΔR^L` in the geographic frame (`α = 0`, geographic azimuth only): `e = (−ΔR_N/(R_M+h), ΔR_E/(R_N+h),
    /// ΔR_E tan φ/(R_N+h))`, i.e. `(u_R × ΔR)/R + δρ_R u_R` of the notes' eq. (23).
    pub fn position_angle(&self, dr: &Vector3<S>) -> Vector3<S> {
        let rm = self.earth.meridian_radius + self.height;
        let rn = self.earth.transverse_radius + self.height;
        Vector3::new(-dr[1] / rm, dr[0] / rn, dr[0] * self.latitude.tan() / rn)
    }
}
