//! The WGS-84 earth: constants, radii of curvature, normal gravity, earth rate and
//! ECEF ↔ geodetic conversion.
//!
//! Functions that enter the error dynamics are generic over the [`Scalar`], so their
//! derivatives come from num-dual and the code generator.
//!
//! Local-level axes are **ENU** (east, north, up), as in the course notes (Day 3, Segment 2).

use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// WGS-84 semi-major axis `a` \[m\] (the notes' `R_e`, "mean equatorial radius").
pub const SEMI_MAJOR_AXIS: f64 = 6_378_137.0;
/// WGS-84 flattening `f = 1/298.257223563`. (The notes' "ellipticity e ≈ 1/298" is this
/// flattening, not the eccentricity.)
pub const FLATTENING: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared `e² = f (2 − f)`.
pub const ECCENTRICITY_SQUARED: f64 = FLATTENING * (2.0 - FLATTENING);
/// WGS-84 semi-minor axis `b = a (1 − f)` \[m\].
pub const SEMI_MINOR_AXIS: f64 = SEMI_MAJOR_AXIS * (1.0 - FLATTENING);
/// WGS-84 earth rotation rate `Ω_e` \[rad/s\]. (The notes' exercise uses 7.2921151467e-5,
/// the IERS/GRS-80 value; the difference is 1.5e-14 rad/s.)
pub const EARTH_RATE: f64 = 7.292_115e-5;
/// WGS-84 geocentric gravitational constant `GM` \[m³/s²\].
pub const GM: f64 = 3.986_004_418e14;
/// Normal gravity at the equator `γ_e` \[m/s²\].
pub const GRAVITY_EQUATOR: f64 = 9.780_325_335_9;
/// Somigliana's constant `k = (b γ_p − a γ_e) / (a γ_e)`.
pub const SOMIGLIANA_K: f64 = 0.001_931_852_652_41;
/// `m = Ω² a² b / GM`.
pub const GRAVITY_M: f64 = 0.003_449_786_506_84;

/// Meridian radius of curvature `R_N = a (1 − e²) / (1 − e² sin²φ)^{3/2}` \[m\].
pub fn meridian_radius<S: Scalar>(lat: S) -> S {
    let s = lat.sin();
    let w = S::one() - S::from_f64(ECCENTRICITY_SQUARED) * s * s;
    S::from_f64(SEMI_MAJOR_AXIS * (1.0 - ECCENTRICITY_SQUARED)) / (w * w.sqrt())
}

/// Prime-vertical (transverse) radius of curvature `R_E = a / (1 − e² sin²φ)^{1/2}` \[m\].
pub fn prime_vertical_radius<S: Scalar>(lat: S) -> S {
    let s = lat.sin();
    let w = S::one() - S::from_f64(ECCENTRICITY_SQUARED) * s * s;
    S::from_f64(SEMI_MAJOR_AXIS) / w.sqrt()
}

/// Normal gravity magnitude at geodetic latitude `lat` and height `h` \[m/s²\]:
/// Somigliana's formula on the ellipsoid, with the second-order height correction
/// `γ(h) = γ₀ [1 − 2(1 + f + m − 2 f sin²φ) h / a + 3 h² / a²]` (NIMA TR8350.2, eq. 4-3).
pub fn normal_gravity<S: Scalar>(lat: S, h: S) -> S {
    normal_gravity_sin2(lat.sin().squared(), h)
}

/// [`normal_gravity`] from `sin²φ` instead of the latitude: the form for callers that hold
/// `sin φ` already (e.g. the element `c₃₃` of `C_L^E`, so that no `atan2` is needed).
pub fn normal_gravity_sin2<S: Scalar>(s2: S, h: S) -> S {
    let e2 = S::from_f64(ECCENTRICITY_SQUARED);
    let g0 = S::from_f64(GRAVITY_EQUATOR) * (S::one() + S::from_f64(SOMIGLIANA_K) * s2)
        / (S::one() - e2 * s2).sqrt();
    let a = S::from_f64(SEMI_MAJOR_AXIS);
    let c1 = S::from_f64(2.0)
        * (S::from_f64(1.0 + FLATTENING + GRAVITY_M) - S::from_f64(2.0 * FLATTENING) * s2)
        / a;
    let c2 = S::from_f64(3.0) / (a * a);
    g0 * (S::one() - c1 * h + c2 * h * h)
}

/// Earth rate in ENU local-level axes: `ω_IE^L = Ω_e [0, cos φ, sin φ]ᵀ` (eq. (11) for the
/// geographic frame).
pub fn earth_rate_enu<S: Scalar>(lat: S) -> Vector3<S> {
    let w = S::from_f64(EARTH_RATE);
    Vector3::new(S::zero(), w * lat.cos(), w * lat.sin())
}

/// The DCM `C_G^E` from the geographic ENU frame to ECEF: its columns are the east, north
/// and up unit vectors in ECEF coordinates.
pub fn c_enu_to_ecef<S: Scalar>(lat: S, lon: S) -> Matrix3<S> {
    let (sp, cp) = (lat.sin(), lat.cos());
    let (sl, cl) = (lon.sin(), lon.cos());
    Matrix3::new(
        -sl,
        -sp * cl,
        cp * cl,
        cl,
        -sp * sl,
        cp * sl,
        S::zero(),
        cp,
        sp,
    )
}

/// Geodetic latitude, longitude \[rad\] and ellipsoidal height \[m\] to ECEF \[m\].
pub fn geodetic_to_ecef<S: Scalar>(lat: S, lon: S, h: S) -> Vector3<S> {
    let rn = prime_vertical_radius(lat);
    let (sp, cp) = (lat.sin(), lat.cos());
    let e2 = S::from_f64(ECCENTRICITY_SQUARED);
    Vector3::new(
        (rn + h) * cp * lon.cos(),
        (rn + h) * cp * lon.sin(),
        (rn * (S::one() - e2) + h) * sp,
    )
}

/// ECEF \[m\] to geodetic `(lat, lon, h)` \[rad, rad, m\], by Newton iteration on the
/// latitude; accurate to well below a micrometre anywhere outside the earth's centre.
pub fn ecef_to_geodetic(r: &Vector3<f64>) -> (f64, f64, f64) {
    let (x, y, z) = (r[0], r[1], r[2]);
    let lon = y.atan2(x);
    let p = (x * x + y * y).sqrt();
    let e2 = ECCENTRICITY_SQUARED;
    // start from the spherical latitude corrected for flattening
    let mut lat = z.atan2(p * (1.0 - e2));
    let mut h = 0.0;
    for _ in 0..10 {
        let rn = prime_vertical_radius(lat);
        let s = lat.sin();
        h = if lat.cos().abs() > 1e-10 {
            p / lat.cos() - rn
        } else {
            z.abs() - rn * (1.0 - e2)
        };
        let next = z.atan2(p * (1.0 - e2 * rn / (rn + h)));
        if (next - lat).abs() < 1e-15 {
            lat = next;
            let _ = s;
            break;
        }
        lat = next;
    }
    (lat, lon, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radii_and_gravity_reference_values() {
        // equator and pole (closed forms)
        assert!(
            (meridian_radius(0.0) - SEMI_MAJOR_AXIS * (1.0 - ECCENTRICITY_SQUARED)).abs() < 1e-6
        );
        assert!((prime_vertical_radius(0.0) - SEMI_MAJOR_AXIS).abs() < 1e-9);
        let pole = std::f64::consts::FRAC_PI_2;
        let rpole = SEMI_MAJOR_AXIS / (1.0 - ECCENTRICITY_SQUARED).sqrt();
        assert!((meridian_radius(pole) - rpole).abs() < 1e-6);
        assert!((prime_vertical_radius(pole) - rpole).abs() < 1e-6);
        // WGS-84 normal gravity: equator 9.7803253359, pole 9.8321849378
        assert!((normal_gravity(0.0, 0.0) - 9.780_325_335_9).abs() < 1e-9);
        assert!((normal_gravity(pole, 0.0) - 9.832_184_937_8).abs() < 1e-8);
        // free-air gradient ≈ −3.086e-6 s⁻² at mid latitude
        let lat = 45f64.to_radians();
        let grad = (normal_gravity(lat, 100.0) - normal_gravity(lat, 0.0)) / 100.0;
        assert!((grad + 3.086e-6).abs() < 5e-9, "{grad}");
    }

    #[test]
    fn ecef_round_trip() {
        for &(lat, lon, h) in &[
            (40.0966f64, -105.1474f64, 1601.5f64),
            (-89.9, 10.0, 100.0),
            (0.0, 179.0, -50.0),
            (60.0, 0.0, 10_000.0),
        ] {
            let r = geodetic_to_ecef(lat.to_radians(), lon.to_radians(), h);
            let (la, lo, hh) = ecef_to_geodetic(&r);
            assert!((la.to_degrees() - lat).abs() < 1e-11, "{lat}");
            assert!((lo.to_degrees() - lon).abs() < 1e-11);
            assert!((hh - h).abs() < 1e-6);
        }
    }

    #[test]
    fn enu_dcm_is_orthonormal_and_up_is_ellipsoid_normal() {
        let (lat, lon) = (0.7f64, -1.8f64);
        let c = c_enu_to_ecef(lat, lon);
        assert!((c.transpose() * c - Matrix3::identity()).norm() < 1e-15);
        assert!((c.determinant() - 1.0).abs() < 1e-15);
        // up = gradient direction of height
        let r0 = geodetic_to_ecef(lat, lon, 0.0);
        let r1 = geodetic_to_ecef(lat, lon, 1.0);
        assert!(((r1 - r0) - c.column(2)).norm() < 1e-9);
    }
}
