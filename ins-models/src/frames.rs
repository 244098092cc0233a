//! Reference frames as types: a [`Dcm<From, To>`] only multiplies a [`Vec3<From>`] and gives a
//! [`Vec3<To>`], so `C_B^L f^B` compiles and `C_B^L f^L` does not.
//!
//! Conventions (course notes Day 3, Segment 2, and the project conventions):
//!
//! | marker | frame | axes |
//! |---|---|---|
//! | [`Inertial`] | I, earth-centred inertial | aligned with [`Ecef`] at t = 0 |
//! | [`Ecef`] | E, earth-centred earth-fixed | x to (0°N, 0°E), z to the north pole |
//! | [`Enu`] | G, geographic local level | x east, y north, z up (ellipsoid normal) |
//! | [`LocalLevel`] | L, the navigation frame of the mechanization | ENU rotated about up by the wander angle α (α = 0: geographic) |
//! | [`Body`] | B | x nose, y right wing, z down (front-right-down) |
//!
//! `C_A^B` ([`Dcm<A, B>`]) transforms coordinates in frame A into coordinates in frame B:
//! `x^B = C_A^B x^A`. Its columns are the A axes written in B. Composition reads like the
//! notation: `C_B^E = C_L^E C_B^L` is `c_l_e * c_b_l`.
//!
//! The types sit at the API edges; hot loops use plain nalgebra matrices with frame-suffixed
//! names (`c_b_l`, `omega_ie_l`), as in sguaba's advice (STYLE.md).

use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Debug;
use std::marker::PhantomData;
use std::ops::{Add, Mul, Neg, Sub};

/// A reference frame marker (zero-sized).
pub trait Frame: Copy + Clone + Debug + Default + PartialEq + 'static {
    /// The frame's letter in the notes' notation (`I`, `E`, `G`, `L`, `B`).
    const LETTER: &'static str;
}

macro_rules! frame {
    ($(#[$doc:meta])* $name:ident, $letter:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct $name;
        impl Frame for $name {
            const LETTER: &'static str = $letter;
        }
    };
}

frame!(
    /// Earth-centred inertial frame I (non-rotating; coincides with ECEF at t = 0).
    Inertial,
    "I"
);
frame!(
    /// Earth-centred earth-fixed frame E (x: equator/Greenwich, z: north pole).
    Ecef,
    "E"
);
frame!(
    /// Geographic local-level frame G: east, north, up.
    Enu,
    "G"
);
frame!(
    /// The mechanization's local-level frame L: ENU rotated about up by the wander angle α
    /// (north-slaved geographic when α ≡ 0; wander or free azimuth otherwise).
    LocalLevel,
    "L"
);
/// The wander-azimuth (or free-azimuth) frame: the same marker as [`LocalLevel`], whose
/// wander angle α is carried in `C_L^E`; the alias names intent at an API edge.
pub type Wander = LocalLevel;

frame!(
    /// Body frame B: x out of the nose, y out of the right wing, z down.
    Body,
    "B"
);

/// A 3-vector resolved in frame `F`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vec3<F: Frame, S: Scalar = f64> {
    /// The coordinates in `F`.
    pub v: Vector3<S>,
    _frame: PhantomData<F>,
}

impl<F: Frame, S: Scalar> Vec3<F, S> {
    /// Wraps coordinates that are known to be in frame `F`.
    pub fn new(x: S, y: S, z: S) -> Self {
        Self::from_vector(Vector3::new(x, y, z))
    }
    /// Wraps an nalgebra vector whose coordinates are in frame `F`.
    pub fn from_vector(v: Vector3<S>) -> Self {
        Self {
            v,
            _frame: PhantomData,
        }
    }
    /// The zero vector.
    pub fn zero() -> Self {
        Self::from_vector(Vector3::zeros())
    }
    /// Cross product `self × other` (both in `F`).
    pub fn cross(&self, other: &Self) -> Self {
        Self::from_vector(self.v.cross(&other.v))
    }
    /// Dot product.
    pub fn dot(&self, other: &Self) -> S {
        self.v.dot(&other.v)
    }
}

impl<F: Frame, S: Scalar> Add for Vec3<F, S> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self::from_vector(self.v + rhs.v)
    }
}
impl<F: Frame, S: Scalar> Sub for Vec3<F, S> {
    type Output = Self;
    fn sub(self, rhs: Self) -> Self {
        Self::from_vector(self.v - rhs.v)
    }
}
impl<F: Frame, S: Scalar> Neg for Vec3<F, S> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::from_vector(-self.v)
    }
}

/// The direction cosine matrix `C_From^To`: it turns `From` coordinates into `To`
/// coordinates. Its columns are the `From` axes resolved in `To`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dcm<From: Frame, To: Frame, S: Scalar = f64> {
    m: Matrix3<S>,
    _frames: PhantomData<(From, To)>,
}

impl<From: Frame, To: Frame, S: Scalar> Dcm<From, To, S> {
    /// Wraps a matrix that the caller knows to be orthonormal (no check; use
    /// [`orthonormalized`](crate::attitude::orthonormalize) on drifting matrices).
    pub fn from_matrix_unchecked(m: Matrix3<S>) -> Self {
        Self {
            m,
            _frames: PhantomData,
        }
    }
    /// The identity (the two frames coincide).
    pub fn identity() -> Self {
        Self::from_matrix_unchecked(Matrix3::identity())
    }
    /// The plain matrix.
    pub fn matrix(&self) -> &Matrix3<S> {
        &self.m
    }
    /// Consumes into the plain matrix.
    pub fn into_matrix(self) -> Matrix3<S> {
        self.m
    }
    /// The inverse `C_To^From = (C_From^To)ᵀ` (orthogonality).
    pub fn transpose(&self) -> Dcm<To, From, S> {
        Dcm::from_matrix_unchecked(self.m.transpose())
    }
}

impl<From: Frame, To: Frame> Dcm<From, To, f64> {
    /// The DCM from two orthonormal bases given in a common ambient frame: `from[i]` are the
    /// `From` axes, `to[j]` the `To` axes. Element (j, i) is `⟨to_j, from_i⟩`, so that
    /// `x^To = C x^From`. (The notes' table puts `⟨u_i, v_j⟩` at (i, j): that matrix is the
    /// transpose, `C_V^U`; see the book's errata.)
    pub fn from_bases(from: &[Vector3<f64>; 3], to: &[Vector3<f64>; 3]) -> Self {
        Self::from_matrix_unchecked(Matrix3::from_fn(|j, i| to[j].dot(&from[i])))
    }
    /// Largest deviation from orthonormality, `max |CᵀC − I|`.
    pub fn orthonormality_error(&self) -> f64 {
        (self.m.transpose() * self.m - Matrix3::identity())
            .abs()
            .max()
    }
}

impl<From: Frame, To: Frame, S: Scalar> Mul<Vec3<From, S>> for Dcm<From, To, S> {
    type Output = Vec3<To, S>;
    fn mul(self, rhs: Vec3<From, S>) -> Vec3<To, S> {
        Vec3::from_vector(self.m * rhs.v)
    }
}

impl<A: Frame, From: Frame, To: Frame, S: Scalar> Mul<Dcm<A, From, S>> for Dcm<From, To, S> {
    type Output = Dcm<A, To, S>;
    /// `C_From^To C_A^From = C_A^To`.
    fn mul(self, rhs: Dcm<A, From, S>) -> Dcm<A, To, S> {
        Dcm::from_matrix_unchecked(self.m * rhs.m)
    }
}

/// `C_L^G`: mechanization frame to geographic ENU, a rotation about up by the wander angle
/// `alpha` (the L axes are the ENU axes turned counter-clockwise, seen from above, by α; the
/// L y axis points α west of true north).
pub fn c_wander_to_enu<S: Scalar>(alpha: S) -> Dcm<LocalLevel, Enu, S> {
    let (s, c) = (alpha.sin(), alpha.cos());
    let z = S::zero();
    Dcm::from_matrix_unchecked(Matrix3::new(c, -s, z, s, c, z, z, z, S::one()))
}

/// `C_G^E` (ENU to ECEF) as a typed DCM (see [`crate::earth::c_enu_to_ecef`]).
pub fn c_enu_to_ecef<S: Scalar>(lat: S, lon: S) -> Dcm<Enu, Ecef, S> {
    Dcm::from_matrix_unchecked(crate::earth::c_enu_to_ecef(lat, lon))
}

/// `C_L^E = C_G^E(φ, λ) C_L^G(α)`: the position DCM of the mechanization (eq. (9)).
pub fn c_local_to_ecef<S: Scalar>(lat: S, lon: S, alpha: S) -> Dcm<LocalLevel, Ecef, S> {
    c_enu_to_ecef(lat, lon) * c_wander_to_enu(alpha)
}

/// Latitude, longitude and wander angle from `C_L^E` (row 3 of `C_L^E` is
/// `[sin α cos φ, cos α cos φ, sin φ]`, column 3 is the up vector
/// `[cos φ cos λ, cos φ sin λ, sin φ]`). Longitude and wander angle are undefined at the
/// poles; there the function returns whatever `atan2(0, 0)` gives (0).
pub fn lat_lon_wander<S: Scalar>(c_l_e: &Dcm<LocalLevel, Ecef, S>) -> (S, S, S) {
    let d = c_l_e.matrix();
    lat_lon_wander_matrix(d)
}

/// [`lat_lon_wander`] on a plain matrix `C_L^E`.
pub fn lat_lon_wander_matrix<S: Scalar>(d: &Matrix3<S>) -> (S, S, S) {
    let horizontal = (d[(2, 0)] * d[(2, 0)] + d[(2, 1)] * d[(2, 1)]).sqrt();
    let lat = d[(2, 2)].atan2(horizontal);
    let lon = d[(1, 2)].atan2(d[(0, 2)]);
    let alpha = d[(2, 0)].atan2(d[(2, 1)]);
    (lat, lon, alpha)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn segment2_exercise1_dcm_of_two_bases() {
        // U = standard basis, V = {(−1,0,0), (0,1,0), (0,0,−1)}.
        let u = [Vector3::x(), Vector3::y(), Vector3::z()];
        let v = [-Vector3::x(), Vector3::y(), -Vector3::z()];
        let c: Dcm<Enu, LocalLevel> = Dcm::from_bases(&u, &v);
        let expected = Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert_eq!(*c.matrix(), expected);
        // a proper rotation (180° about y), so V is right-handed too
        assert_eq!(c.matrix().determinant(), 1.0);
        // a vector given in U coordinates has the expected V coordinates
        let x_u: Vec3<Enu> = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!((c * x_u).v, Vector3::new(-1.0, 2.0, -3.0));
    }

    #[test]
    fn notes_table_is_the_transpose_for_non_symmetric_bases() {
        // V = U rotated by 30° about z. Build the notes' table ⟨u_i, v_j⟩ at (i, j) and show
        // that it maps V coordinates to U coordinates (it is C_V^U), while from_bases gives C_U^V.
        let a = 30f64.to_radians();
        let u = [Vector3::x(), Vector3::y(), Vector3::z()];
        let v = [
            Vector3::new(a.cos(), a.sin(), 0.0),
            Vector3::new(-a.sin(), a.cos(), 0.0),
            Vector3::z(),
        ];
        let notes = Matrix3::from_fn(|i, j| u[i].dot(&v[j]));
        let c: Dcm<Enu, LocalLevel> = Dcm::from_bases(&u, &v);
        let x_ambient = Vector3::new(0.3, -1.2, 0.7); // U = ambient here
        let x_v = Vector3::new(
            x_ambient.dot(&v[0]),
            x_ambient.dot(&v[1]),
            x_ambient.dot(&v[2]),
        );
        assert!((c.matrix() * x_ambient - x_v).norm() < 1e-15);
        assert!((notes * x_v - x_ambient).norm() < 1e-15);
        assert!((notes - c.matrix().transpose()).norm() < 1e-15);
        assert!((notes - c.matrix()).norm() > 0.5);
    }

    #[test]
    fn composition_and_transpose_follow_the_notation() {
        let (lat, lon, alpha) = (0.6, -1.1, 0.4);
        let c_l_e = c_local_to_ecef(lat, lon, alpha);
        assert!(c_l_e.orthonormality_error() < 1e-15);
        let (la, lo, al) = lat_lon_wander(&c_l_e);
        assert!((la - lat).abs() < 1e-15 && (lo - lon).abs() < 1e-15);
        assert!((al - alpha).abs() < 1e-15);
        // up of L is the ENU up: third column of C_L^E equals that of C_G^E
        let g = c_enu_to_ecef(lat, lon);
        assert!((c_l_e.matrix().column(2) - g.matrix().column(2)).norm() < 1e-15);
        // C_E^L C_L^E = I
        let id = c_l_e.transpose() * c_l_e;
        assert!((id.matrix() - Matrix3::identity()).norm() < 1e-15);
        // the L y axis is α west of north: its east component is −sin α
        let y_l: Vec3<LocalLevel> = Vec3::new(0.0, 1.0, 0.0);
        let y_g = c_wander_to_enu(alpha) * y_l;
        assert!((y_g.v - Vector3::new(-alpha.sin(), alpha.cos(), 0.0)).norm() < 1e-15);
        // row 3 of C_L^E
        let d = c_l_e.matrix();
        assert!((d[(2, 0)] - alpha.sin() * lat.cos()).abs() < 1e-15);
        assert!((d[(2, 1)] - alpha.cos() * lat.cos()).abs() < 1e-15);
        assert!((d[(2, 2)] - lat.sin()).abs() < 1e-15);
        let _ = PI;
    }
}
