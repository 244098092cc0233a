//! Transport rate `ω_EL^L` (the turning rate of the local-level frame relative to the
//! earth caused by motion over the curved surface), earth rate in local level, and the
//! latitude, longitude and wander-angle rates.
//!
//! Two versions of each: the notes' **first-order** forms, eqs. (12), (13), (16), (17), where
//! `e` is the *flattening* (≈ 1/298) and `R_e` the equatorial radius, and the **exact**
//! forms with the WGS-84 radii of curvature `R_N` (meridian) and `R_E` (prime vertical).
//!
//! ENU signs (geographic frame G, `v = [v_E, v_N, v_U]`):
//! `ω_EG^G = [−φ̇, λ̇ cos φ, λ̇ sin φ]` with `φ̇ = v_N/(R_N + h)`, `λ̇ = v_E/((R_E + h) cos φ)`,
//! hence `ρ_E = −v_N/(R_N+h)`, `ρ_N = v_E/(R_E+h)`, `ρ_U = v_E tan φ/(R_E+h)`.
//!
//! The notes write (16), (17) and the azimuth rate with `d_2j`, the second row of `C_L^E`,
//! because their earth frame has its **y** axis along the polar axis. In this crate's ECEF
//! (z polar) the same entries are the **third** row: `d_2j → c_3j`, with
//! `c_3· = [sin α cos φ, cos α cos φ, sin φ]`.

use crate::earth::{
    EARTH_RATE, ECCENTRICITY_SQUARED, FLATTENING, SEMI_MAJOR_AXIS, meridian_radius,
    prime_vertical_radius,
};
use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// How the local-level frame turns about the vertical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Azimuth {
    /// North-slaved (geographic): the L frame is ENU, `α ≡ 0`,
    /// `ρ_z = v_E tan φ / (R_E + h)` (singular at the poles).
    #[default]
    Geographic,
    /// Wander azimuth: `ρ_z = 0`, the frame does not turn about the vertical relative to
    /// the earth; the wander angle obeys `α̇ = −λ̇ sin φ`.
    WanderAzimuth,
    /// Free azimuth: `ρ_z = −Ω_e sin φ` (the notes' `−Ω_e d₂₃`), so `ω_IL` has no vertical
    /// component; `α̇ = −(λ̇ + Ω_e) sin φ`.
    FreeAzimuth,
}

/// Earth rate in local level, eq. (11): `ω_IE^L = [C_L^E]ᵀ ω_IE^E`, `ω_IE^E = [0, 0, Ω_e]`:
/// `Ω_e` times the third row of `C_L^E`.
pub fn earth_rate_local<S: Scalar>(c_l_e: &Matrix3<S>) -> Vector3<S> {
    let w = S::from_f64(EARTH_RATE);
    Vector3::new(c_l_e[(2, 0)] * w, c_l_e[(2, 1)] * w, c_l_e[(2, 2)] * w)
}

/// Exact geographic transport rate `[ρ_E, ρ_N, ρ_U]` for ENU velocity `v_enu`.
pub fn geographic_exact<S: Scalar>(lat: S, h: S, v_enu: &Vector3<S>) -> Vector3<S> {
    let rn = meridian_radius(lat) + h;
    let re = prime_vertical_radius(lat) + h;
    Vector3::new(-v_enu[1] / rn, v_enu[0] / re, v_enu[0] * lat.tan() / re)
}

/// The notes' first-order geographic transport rate, eqs. (12), (13), with `e` the
/// flattening:
/// `ρ_N = (v_E/R_e)[1 − h/R_e − e sin²φ]` (12),
/// `ρ_E = −(v_N/R_e)[1 − h/R_e − e(1 − 3 cos²φ)]` (13; the notes print `v_e`, see errata),
/// and `ρ_U = ρ_N tan φ`. Returned as `[ρ_E, ρ_N, ρ_U]`.
pub fn geographic_first_order<S: Scalar>(lat: S, h: S, v_enu: &Vector3<S>) -> Vector3<S> {
    let a = S::from_f64(SEMI_MAJOR_AXIS);
    let e = S::from_f64(FLATTENING);
    let one = S::one();
    let s2 = lat.sin().squared();
    let c2 = lat.cos().squared();
    let rho_n = v_enu[0] / a * (one - h / a - e * s2);
    let rho_e = -(v_enu[1] / a) * (one - h / a - e * (one - S::from_f64(3.0) * c2));
    Vector3::new(rho_e, rho_n, rho_n * lat.tan())
}

/// Latitude rate, eq. (14): `φ̇ = −ρ_E`.
pub fn latitude_rate<S: Scalar>(rho_e: S) -> S {
    -rho_e
}

/// Longitude rate, eq. (15): `λ̇ = ρ_N sec φ`.
pub fn longitude_rate<S: Scalar>(rho_n: S, lat: S) -> S {
    rho_n / lat.cos()
}

/// The vertical transport rate `ρ_z` of the mechanization frame, given its azimuth mode.
/// For [`Azimuth::Geographic`] this is `v_E tan φ/(R_E + h)` (with `v_E = v_x` since α = 0).
pub fn vertical_transport_rate<S: Scalar>(
    azimuth: Azimuth,
    c_l_e: &Matrix3<S>,
    h: S,
    v_l: &Vector3<S>,
) -> S {
    match azimuth {
        Azimuth::Geographic => {
            let sin_lat = c_l_e[(2, 2)];
            let cos_lat = (c_l_e[(2, 0)].squared() + c_l_e[(2, 1)].squared()).sqrt();
            let lat = sin_lat.atan2(cos_lat);
            v_l[0] * sin_lat / (cos_lat * (prime_vertical_radius(lat) + h))
        }
        Azimuth::WanderAzimuth => S::zero(),
        Azimuth::FreeAzimuth => -S::from_f64(EARTH_RATE) * c_l_e[(2, 2)],
    }
}

/// Exact horizontal transport rate in a wander frame from `C_L^E`, height and `v^L`,
/// non-singular at the poles:
/// `ρ_x = −v_y (k_E + κ c₃₂²) − v_x κ c₃₁ c₃₂`, `ρ_y = v_x (k_E + κ c₃₁²) + v_y κ c₃₁ c₃₂`,
/// with `k_E = 1/(R_E + h)` and `κ = a e²/(W³ (R_E + h)(R_N + h))`, `W² = 1 − e² sin²φ`
/// (derived in the book from `R_E − R_N = a e² cos²φ / W³`). Returns `[ρ_x, ρ_y, ρ_z]`
/// with `ρ_z` from [`vertical_transport_rate`].
pub fn wander_exact<S: Scalar>(
    azimuth: Azimuth,
    c_l_e: &Matrix3<S>,
    h: S,
    v_l: &Vector3<S>,
) -> Vector3<S> {
    let (d31, d32, d33) = (c_l_e[(2, 0)], c_l_e[(2, 1)], c_l_e[(2, 2)]);
    let w2 = S::one() - S::from_f64(ECCENTRICITY_SQUARED) * d33 * d33;
    let w = w2.sqrt();
    let a = S::from_f64(SEMI_MAJOR_AXIS);
    let re = a / w + h;
    let rn = a * S::from_f64(1.0 - ECCENTRICITY_SQUARED) / (w2 * w) + h;
    let k_e = S::one() / re;
    let kappa = a * S::from_f64(ECCENTRICITY_SQUARED) / (w2 * w * re * rn);
    let (vx, vy) = (v_l[0], v_l[1]);
    Vector3::new(
        -vy * (k_e + kappa * d32 * d32) - vx * kappa * d31 * d32,
        vx * (k_e + kappa * d31 * d31) + vy * kappa * d31 * d32,
        vertical_transport_rate(azimuth, c_l_e, h, v_l),
    )
}

/// The notes' first-order wander/free-azimuth transport rate, eqs. (16), (17), with
/// `d₂ⱼ → c₃ⱼ` (see the module doc) and `e` the flattening:
/// `ρ_x = −(v_y/R_e)[1 − h/R_e − e(1 − 3c₃₂² − c₃₁²)] − (v_x/R_e)(2 c₃₁ c₃₂) e` (16),
/// `ρ_y = (v_x/R_e)[1 − h/R_e − e(1 − 3c₃₁² − c₃₂²)] + (v_y/R_e)(2 c₃₁ c₃₂) e` (17);
/// `ρ_z` per the azimuth rate (free: `−Ω_e c₃₃`, wander: 0).
pub fn wander_first_order<S: Scalar>(
    azimuth: Azimuth,
    c_l_e: &Matrix3<S>,
    h: S,
    v_l: &Vector3<S>,
) -> Vector3<S> {
    let (d21, d22) = (c_l_e[(2, 0)], c_l_e[(2, 1)]);
    let a = S::from_f64(SEMI_MAJOR_AXIS);
    let e = S::from_f64(FLATTENING);
    let one = S::one();
    let three = S::from_f64(3.0);
    let two = S::from_f64(2.0);
    let (vx, vy) = (v_l[0], v_l[1]);
    let rho_x = -(vy / a) * (one - h / a - e * (one - three * d22 * d22 - d21 * d21))
        - (vx / a) * (two * d21 * d22) * e;
    let rho_y = (vx / a) * (one - h / a - e * (one - three * d21 * d21 - d22 * d22))
        + (vy / a) * (two * d21 * d22) * e;
    Vector3::new(
        rho_x,
        rho_y,
        vertical_transport_rate(azimuth, c_l_e, h, v_l),
    )
}

/// Exact wander-angle rate `α̇ = ρ_z − ρ_U`, where `ρ_U = v_E tan φ/(R_E + h)` is the
/// geographic vertical transport rate and `v_E = cos α v_x − sin α v_y`
/// (from `ω_EL = ω_EG + α̇ u_up`). Singular at the poles, like the longitude.
pub fn wander_angle_rate_exact<S: Scalar>(
    azimuth: Azimuth,
    c_l_e: &Matrix3<S>,
    h: S,
    v_l: &Vector3<S>,
) -> S {
    let (lat, _, alpha) = crate::frames::lat_lon_wander_matrix(c_l_e);
    let v_e = alpha.cos() * v_l[0] - alpha.sin() * v_l[1];
    let rho_u = v_e * lat.tan() / (prime_vertical_radius(lat) + h);
    vertical_transport_rate(azimuth, c_l_e, h, v_l) - rho_u
}

/// First-order wander-angle rate: as [`wander_angle_rate_exact`] with
/// `1/(R_E + h) ≈ (1/R_e)(1 − h/R_e − e sin²φ)` (the bracket of eq. (12)).
pub fn wander_angle_rate_first_order<S: Scalar>(
    azimuth: Azimuth,
    c_l_e: &Matrix3<S>,
    h: S,
    v_l: &Vector3<S>,
) -> S {
    let (lat, _, alpha) = crate::frames::lat_lon_wander_matrix(c_l_e);
    let v_e = alpha.cos() * v_l[0] - alpha.sin() * v_l[1];
    let a = S::from_f64(SEMI_MAJOR_AXIS);
    let bracket = S::one() - h / a - S::from_f64(FLATTENING) * lat.sin().squared();
    vertical_transport_rate(azimuth, c_l_e, h, v_l) - v_e * lat.tan() / a * bracket
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::c_local_to_ecef;

    #[test]
    fn segment2_exercise2_equator_5_m_s_north() {
        // Ω_e is given in the exercise but does not enter ρ_n or ρ_e.
        let v = Vector3::new(0.0, 5.0, 0.0);
        let first = geographic_first_order(0.0, 0.0, &v);
        let exact = geographic_exact(0.0, 0.0, &v);
        // ρ_n = 0 (no east velocity)
        assert_eq!(first[1], 0.0);
        assert_eq!(exact[1], 0.0);
        // ρ_e = −(5/6378137)(1 + 2e) = −7.891847e-7 rad/s (first order)
        let hand = -(5.0 / 6_378_137.0) * (1.0 + 2.0 * FLATTENING);
        assert!((first[0] - hand).abs() < 1e-20);
        assert!((first[0] + 7.891_847e-7).abs() < 1e-12, "{}", first[0]);
        // exact: −5/(a(1 − e²)) = −7.892113e-7 rad/s
        assert!((exact[0] + 5.0 / (SEMI_MAJOR_AXIS * (1.0 - ECCENTRICITY_SQUARED))).abs() < 1e-20);
        assert!((exact[0] + 7.892_113e-7).abs() < 1e-12, "{}", exact[0]);
        // the spherical value −v/R_e = −7.839e-7 is 0.67 % off
        // first order vs exact: 3f² = 3.4e-5 relative
        assert!(((first[0] - exact[0]) / exact[0]).abs() < 3.5e-5);
        // latitude rate (14) is then +7.89e-7 rad/s = 0.163 arcsec/s northward
        assert!(latitude_rate(exact[0]) > 0.0);
    }

    #[test]
    fn signs_of_14_15_against_finite_differences_of_geodetic_position() {
        // Move for 1 s with ENU velocity v and compare φ̇, λ̇ from ECEF.
        let (lat, lon, h) = (0.8, 0.3, 500.0);
        let v = Vector3::new(120.0, -80.0, 3.0);
        let r0 = crate::earth::geodetic_to_ecef(lat, lon, h);
        let dt = 1e-3;
        let r1 = r0 + crate::earth::c_enu_to_ecef(lat, lon) * v * dt;
        let (lat1, lon1, _) = crate::earth::ecef_to_geodetic(&r1);
        let rho = geographic_exact(lat, h, &v);
        let lat_dot = (lat1 - lat) / dt;
        let lon_dot = (lon1 - lon) / dt;
        assert!((latitude_rate(rho[0]) - lat_dot).abs() < 1e-11);
        assert!((longitude_rate(rho[1], lat) - lon_dot).abs() < 1e-11);
        // ρ_U = λ̇ sin φ
        assert!((rho[2] - lon_dot * lat.sin()).abs() < 1e-11);
    }

    #[test]
    fn wander_exact_is_the_rotated_geographic_rate() {
        let (lat, lon, h) = (1.2, -0.4, 9000.0);
        let v_enu = Vector3::new(150.0, 210.0, -2.0);
        for &alpha in &[0.0, 0.7, -2.5, 3.0] {
            let c_l_e = *c_local_to_ecef(lat, lon, alpha).matrix();
            let c_l_g = *crate::frames::c_wander_to_enu(alpha).matrix();
            let v_l = c_l_g.transpose() * v_enu;
            let rho_g = geographic_exact(lat, h, &v_enu);
            let rho_l = wander_exact(Azimuth::WanderAzimuth, &c_l_e, h, &v_l);
            let horiz = c_l_g.transpose() * Vector3::new(rho_g[0], rho_g[1], 0.0);
            assert!((rho_l.xy() - horiz.xy()).norm() < 1e-18, "{alpha}");
            // wander azimuth: α̇ = −λ̇ sin φ = −ρ_U
            let a_dot = wander_angle_rate_exact(Azimuth::WanderAzimuth, &c_l_e, h, &v_l);
            assert!((a_dot + rho_g[2]).abs() < 1e-18);
            // free azimuth: ω_IL has no vertical component
            let rho_free = wander_exact(Azimuth::FreeAzimuth, &c_l_e, h, &v_l);
            assert!((rho_free[2] + earth_rate_local(&c_l_e)[2]).abs() < 1e-20);
            // first-order forms (16), (17) agree with the exact ones to O(e², h/R e)
            let first = wander_first_order(Azimuth::WanderAzimuth, &c_l_e, h, &v_l);
            let rel = (first - rho_l).xy().norm() / rho_l.xy().norm();
            assert!(rel < 5e-5, "{alpha}: {rel}");
        }
        // geographic mode reduces to geographic_exact
        let c_l_e = *c_local_to_ecef(lat, lon, 0.0).matrix();
        let g = wander_exact(Azimuth::Geographic, &c_l_e, h, &v_enu);
        assert!((g - geographic_exact(lat, h, &v_enu)).norm() < 1e-18);
    }

    #[test]
    fn exact_wander_rate_is_finite_at_the_pole() {
        let c_l_e = *c_local_to_ecef(std::f64::consts::FRAC_PI_2, 0.0, 0.3).matrix();
        let v = Vector3::new(100.0, 200.0, 0.0);
        let rho = wander_exact(Azimuth::WanderAzimuth, &c_l_e, 0.0, &v);
        let r_pole = SEMI_MAJOR_AXIS / (1.0 - ECCENTRICITY_SQUARED).sqrt();
        assert!((rho - Vector3::new(-200.0 / r_pole, 100.0 / r_pole, 0.0)).norm() < 1e-16);
    }

    /// The table of the book (first-order versus exact), printed with `--nocapture`.
    #[test]
    fn first_order_versus_exact_table() {
        let v = Vector3::new(200.0, 200.0, 0.0);
        println!("| lat [deg] | h [m] | ρ_E rel. diff | ρ_N rel. diff | α̇ rel. diff |");
        println!("|---|---|---|---|---|");
        let mut worst: f64 = 0.0;
        for &lat_deg in &[0.0f64, 30.0, 45.0, 60.0, 80.0, 89.0] {
            for &h in &[0.0, 10_000.0, 100_000.0] {
                let lat = lat_deg.to_radians();
                let f = geographic_first_order(lat, h, &v);
                let x = geographic_exact(lat, h, &v);
                let c_l_e = *c_local_to_ecef(lat, 0.0, 0.5).matrix();
                let v_l = crate::frames::c_wander_to_enu(0.5).matrix().transpose() * v;
                let af = wander_angle_rate_first_order(Azimuth::WanderAzimuth, &c_l_e, h, &v_l);
                let ax = wander_angle_rate_exact(Azimuth::WanderAzimuth, &c_l_e, h, &v_l);
                let de = (f[0] - x[0]) / x[0];
                let dn = (f[1] - x[1]) / x[1];
                let da = if ax.abs() > 0.0 {
                    (af - ax) / ax
                } else {
                    af - ax
                };
                println!("| {lat_deg} | {h} | {de:.2e} | {dn:.2e} | {da:.2e} |");
                // second-order terms: f², (h/R)², f h/R (3f² at the equator for ρ_E)
                let bound = 4.0 * FLATTENING * FLATTENING
                    + 2.0 * (h / SEMI_MAJOR_AXIS).powi(2)
                    + 4.0 * FLATTENING * h / SEMI_MAJOR_AXIS;
                assert!(
                    de.abs() < bound && dn.abs() < bound && da.abs() < bound,
                    "{lat_deg} {h}"
                );
                worst = worst.max(de.abs()).max(dn.abs());
            }
        }
        assert!(worst > 1e-6, "the table must show a real difference");
    }
}
