//! Attitude: cross-product matrices, rotation vectors, quaternions, Euler angles and
//! orthonormalization, generic over the [`Scalar`].
//!
//! ## Euler angles (roll φ, pitch θ, yaw ψ) with body FRD and local level ENU
//! The angles are the aerospace 3-2-1 sequence referred to **north-east-down**:
//! `C_B^NED = R₃(ψ)ᵀ R₂(θ)ᵀ R₁(φ)ᵀ` (Titterton & Weston §3.6.3.1, Groves eq. 2.22 transposed).
//! Then `C_B^ENU = C_NED^ENU C_B^NED` with `C_NED^ENU = [[0,1,0],[1,0,0],[0,0,−1]]`.
//! So **yaw is the true heading**: the angle from the north axis (ENU y) toward the east
//! axis (ENU x), clockwise seen from above — a *negative* rotation about ENU up. Yaw 0 is
//! nose north, yaw +90° nose east. Pitch is positive nose up, roll positive right wing down.
//! In a wander frame (L y axis α west of north) the heading measured from the L y axis is
//! `ψ_L = ψ + α`.
//!
//! ## Cross-product matrix
//! `[ω×] = [[0, −ω₃, ω₂], [ω₃, 0, −ω₁], [−ω₂, ω₁, 0]]`, so `ω × v = [ω×] v`. The notes'
//! matrix (Day 3, Segment 2, "Detour into cross product matrices") is the transpose, which
//! gives `v × ω`; see the test `notes_cross_product_matrix_is_the_transpose`.

use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// The cross-product (skew-symmetric) matrix `[ω×]`, with `ω × v = [ω×] v`.
pub fn skew<S: Scalar>(w: &Vector3<S>) -> Matrix3<S> {
    let z = S::zero();
    Matrix3::new(z, -w[2], w[1], w[2], z, -w[0], -w[1], w[0], z)
}

/// The vector of a skew-symmetric matrix (inverse of [`skew`]; uses the antisymmetric part).
pub fn unskew<S: Scalar>(m: &Matrix3<S>) -> Vector3<S> {
    let half = S::from_f64(0.5);
    Vector3::new(
        half * (m[(2, 1)] - m[(1, 2)]),
        half * (m[(0, 2)] - m[(2, 0)]),
        half * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// The rotation matrix of a rotation vector `φ` (Rodrigues):
/// `exp([φ×]) = I + (sin φ/φ)[φ×] + ((1 − cos φ)/φ²)[φ×]²` (Savage 1998, eq. 7.1.1.1-4).
/// Used as `C_{B(k)}^{B(k−1)} = exp([φ_B×])`. Series near zero keep duals finite.
pub fn rotation_matrix<S: Scalar>(phi: &Vector3<S>) -> Matrix3<S> {
    let t2 = phi.dot(phi);
    let (a, b) = if t2.value() < 1e-6 {
        let t4 = t2 * t2;
        (
            S::one() - t2 / S::from_f64(6.0) + t4 / S::from_f64(120.0),
            S::from_f64(0.5) - t2 / S::from_f64(24.0) + t4 / S::from_f64(720.0),
        )
    } else {
        let t = t2.sqrt();
        (t.sin() / t, (S::one() - t.cos()) / t2)
    };
    let k = skew(phi);
    Matrix3::identity() + k * a + k * k * b
}

/// The rotation vector of a rotation matrix (inverse of [`rotation_matrix`] for angles
/// below π), in f64.
pub fn rotation_vector(c: &Matrix3<f64>) -> Vector3<f64> {
    let cos_t = ((c.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
    let t = cos_t.acos();
    let v = unskew(c);
    if t < 1e-8 { v } else { v * (t / t.sin()) }
}

/// A unit quaternion `q = [w, x, y, z]` (Hamilton product, scalar first) representing the
/// same rotation as `C_A^B`: `x^B = q ⊗ x^A ⊗ q*`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quaternion<S: Scalar = f64> {
    /// Scalar part.
    pub w: S,
    /// Vector part.
    pub xyz: Vector3<S>,
}

impl<S: Scalar> Quaternion<S> {
    /// The quaternion of a rotation vector: `[cos(φ/2), sin(φ/2) φ/|φ|]`.
    pub fn from_rotation_vector(phi: &Vector3<S>) -> Self {
        let t2 = phi.dot(phi);
        let half = S::from_f64(0.5);
        let (c, s_over_t) = if t2.value() < 1e-6 {
            (
                S::one() - t2 / S::from_f64(8.0),
                half - t2 / S::from_f64(48.0),
            )
        } else {
            let t = t2.sqrt();
            ((t * half).cos(), (t * half).sin() / t)
        };
        Self {
            w: c,
            xyz: phi * s_over_t,
        }
    }
    /// Hamilton product `self ⊗ rhs`.
    pub fn compose(&self, rhs: &Self) -> Self {
        Self {
            w: self.w * rhs.w - self.xyz.dot(&rhs.xyz),
            xyz: rhs.xyz * self.w + self.xyz * rhs.w + self.xyz.cross(&rhs.xyz),
        }
    }
    /// The conjugate (inverse rotation for a unit quaternion).
    pub fn conjugate(&self) -> Self {
        Self {
            w: self.w,
            xyz: -self.xyz,
        }
    }
    /// Scales to unit norm.
    pub fn normalized(&self) -> Self {
        let n = (self.w * self.w + self.xyz.dot(&self.xyz)).sqrt();
        Self {
            w: self.w / n,
            xyz: self.xyz / n,
        }
    }
    /// The DCM of this quaternion (Titterton & Weston eq. 3.63).
    pub fn to_dcm(&self) -> Matrix3<S> {
        let (a, b, c, d) = (self.w, self.xyz[0], self.xyz[1], self.xyz[2]);
        let two = S::from_f64(2.0);
        Matrix3::new(
            a * a + b * b - c * c - d * d,
            two * (b * c - a * d),
            two * (b * d + a * c),
            two * (b * c + a * d),
            a * a - b * b + c * c - d * d,
            two * (c * d - a * b),
            two * (b * d - a * c),
            two * (c * d + a * b),
            a * a - b * b - c * c + d * d,
        )
    }
}

impl Quaternion<f64> {
    /// The quaternion of a DCM (Shepperd's method: the largest of the four squared
    /// components is taken first, so the result is well conditioned for every rotation).
    /// The sign is chosen with `w ≥ 0`.
    pub fn from_dcm(c: &Matrix3<f64>) -> Self {
        let tr = c.trace();
        let cand = [tr, c[(0, 0)], c[(1, 1)], c[(2, 2)]];
        let mut i = 0;
        for k in 1..4 {
            if cand[k] > cand[i] {
                i = k;
            }
        }
        let (w, x, y, z);
        match i {
            0 => {
                let s = (1.0 + tr).sqrt() * 2.0;
                w = s / 4.0;
                x = (c[(2, 1)] - c[(1, 2)]) / s;
                y = (c[(0, 2)] - c[(2, 0)]) / s;
                z = (c[(1, 0)] - c[(0, 1)]) / s;
            }
            1 => {
                let s = (1.0 + 2.0 * c[(0, 0)] - tr).sqrt() * 2.0;
                w = (c[(2, 1)] - c[(1, 2)]) / s;
                x = s / 4.0;
                y = (c[(0, 1)] + c[(1, 0)]) / s;
                z = (c[(0, 2)] + c[(2, 0)]) / s;
            }
            2 => {
                let s = (1.0 + 2.0 * c[(1, 1)] - tr).sqrt() * 2.0;
                w = (c[(0, 2)] - c[(2, 0)]) / s;
                x = (c[(0, 1)] + c[(1, 0)]) / s;
                y = s / 4.0;
                z = (c[(1, 2)] + c[(2, 1)]) / s;
            }
            _ => {
                let s = (1.0 + 2.0 * c[(2, 2)] - tr).sqrt() * 2.0;
                w = (c[(1, 0)] - c[(0, 1)]) / s;
                x = (c[(0, 2)] + c[(2, 0)]) / s;
                y = (c[(1, 2)] + c[(2, 1)]) / s;
                z = s / 4.0;
            }
        }
        let sign = if w < 0.0 { -1.0 } else { 1.0 };
        Self {
            w: w * sign,
            xyz: Vector3::new(x, y, z) * sign,
        }
        .normalized()
    }
}

/// Roll, pitch, yaw \[rad\] (see the module doc) in one struct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Euler<S: Scalar = f64> {
    /// Roll φ: rotation about the body x (nose) axis, right wing down positive.
    pub roll: S,
    /// Pitch θ: nose up positive.
    pub pitch: S,
    /// Yaw ψ: true heading, clockwise from north (nose east = +π/2).
    pub yaw: S,
}

/// `C_NED^ENU` (and its own inverse): swaps the horizontal axes and flips the vertical.
pub fn c_ned_to_enu<S: Scalar>() -> Matrix3<S> {
    let (o, z) = (S::one(), S::zero());
    Matrix3::new(z, o, z, o, z, z, z, z, -o)
}

impl<S: Scalar> Euler<S> {
    /// Angles in radians.
    pub fn new(roll: S, pitch: S, yaw: S) -> Self {
        Self { roll, pitch, yaw }
    }
    /// `C_B^NED = R₃(ψ)ᵀ R₂(θ)ᵀ R₁(φ)ᵀ` (Titterton & Weston eq. 3.47 transposed).
    pub fn to_dcm_ned(&self) -> Matrix3<S> {
        let (sr, cr) = (self.roll.sin(), self.roll.cos());
        let (sp, cp) = (self.pitch.sin(), self.pitch.cos());
        let (sy, cy) = (self.yaw.sin(), self.yaw.cos());
        Matrix3::new(
            cp * cy,
            -cr * sy + sr * sp * cy,
            sr * sy + cr * sp * cy,
            cp * sy,
            cr * cy + sr * sp * sy,
            -sr * cy + cr * sp * sy,
            -sp,
            sr * cp,
            cr * cp,
        )
    }
    /// `C_B^G` (body FRD to geographic ENU) `= C_NED^ENU C_B^NED`.
    pub fn to_dcm_enu(&self) -> Matrix3<S> {
        c_ned_to_enu::<S>() * self.to_dcm_ned()
    }
    /// The angles of `C_B^NED`: `φ = atan2(c₃₂, c₃₃)`, `θ = −asin(c₃₁)`,
    /// `ψ = atan2(c₂₁, c₁₁)` (1-based indices). Yaw in (−π, π].
    pub fn from_dcm_ned(c: &Matrix3<S>) -> Self {
        let s = c[(2, 0)];
        // clamp against round-off outside [−1, 1]
        let s = if s.value() > 1.0 {
            S::one()
        } else if s.value() < -1.0 {
            -S::one()
        } else {
            s
        };
        Self {
            roll: c[(2, 1)].atan2(c[(2, 2)]),
            pitch: -s.asin(),
            yaw: c[(1, 0)].atan2(c[(0, 0)]),
        }
    }
    /// The angles of `C_B^G` (body to ENU).
    pub fn from_dcm_enu(c_b_g: &Matrix3<S>) -> Self {
        Self::from_dcm_ned(&(c_ned_to_enu::<S>() * c_b_g))
    }
    /// Body rate relative to the local-level frame from Euler-angle rates:
    /// `ω_LB^B = [φ̇ − ψ̇ sin θ, θ̇ cos φ + ψ̇ cos θ sin φ, ψ̇ cos θ cos φ − θ̇ sin φ]`
    /// (Titterton & Weston eq. 3.52 inverted).
    pub fn body_rate(&self, rates: &Euler<S>) -> Vector3<S> {
        let (sr, cr) = (self.roll.sin(), self.roll.cos());
        let (sp, cp) = (self.pitch.sin(), self.pitch.cos());
        Vector3::new(
            rates.roll - rates.yaw * sp,
            rates.pitch * cr + rates.yaw * cp * sr,
            rates.yaw * cp * cr - rates.pitch * sr,
        )
    }
}

/// `C_B^G` (FRD body to ENU) from roll, pitch and yaw (heading from north, clockwise)
/// \[rad\]: [`Euler::to_dcm_enu`] as a plain function (the alignment API's spelling).
pub fn body_to_enu(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    Euler::new(roll, pitch, yaw).to_dcm_enu()
}

/// Roll, pitch, yaw \[rad\] (yaw in (−π, π]) of an FRD-body-to-ENU DCM:
/// [`Euler::from_dcm_enu`] as a tuple.
pub fn euler_from_body_to_enu(c_b_g: &Matrix3<f64>) -> (f64, f64, f64) {
    let e = Euler::from_dcm_enu(c_b_g);
    (e.roll, e.pitch, e.yaw)
}

/// Orthonormalizes a DCM: repeats `C ← C − ½ (C Cᵀ − I) C` (Titterton & Weston §11.2.4,
/// the first-order form of `C (CᵀC)^{−1/2}`) `iterations` times. One iteration removes a
/// deviation `ε` to `O(ε²)`.
pub fn orthonormalize<S: Scalar>(c: &Matrix3<S>, iterations: usize) -> Matrix3<S> {
    let mut c = *c;
    let half = S::from_f64(0.5);
    for _ in 0..iterations {
        let e = c * c.transpose() - Matrix3::identity();
        c -= e * c * half;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn notes_cross_product_matrix_is_the_transpose() {
        let w = Vector3::new(0.3, -1.7, 2.2);
        let v = Vector3::new(-0.8, 0.5, 1.9);
        // the notes' Ω
        let notes = Matrix3::new(
            0.0, w[2], -w[1], //
            -w[2], 0.0, w[0], //
            w[1], -w[0], 0.0,
        );
        assert!((skew(&w) * v - w.cross(&v)).norm() < 1e-15);
        // the notes' matrix gives v × ω = −ω × v, not ω × v
        assert!((notes * v - v.cross(&w)).norm() < 1e-15);
        assert!((notes * v - w.cross(&v)).norm() > 1.0);
        assert_eq!(notes, skew(&w).transpose());
    }

    #[test]
    fn euler_yaw_is_heading_clockwise_from_north() {
        // yaw +90°: nose (body x) points east
        let c = Euler::new(0.0, 0.0, 90f64.to_radians()).to_dcm_enu();
        assert!((c * Vector3::x() - Vector3::x()).norm() < 1e-15);
        // yaw 0: nose north, right wing east, body z down
        let c = Euler::new(0.0, 0.0, 0.0).to_dcm_enu();
        assert!((c * Vector3::x() - Vector3::y()).norm() < 1e-15);
        assert!((c * Vector3::y() - Vector3::x()).norm() < 1e-15);
        assert!((c * Vector3::z() + Vector3::z()).norm() < 1e-15);
        // pitch +10°: nose up (positive ENU up component)
        let c = Euler::new(0.0, 10f64.to_radians(), 0.0).to_dcm_enu();
        assert!(((c * Vector3::x())[2] - 10f64.to_radians().sin()).abs() < 1e-15);
        // roll +10°: right wing down
        let c = Euler::new(10f64.to_radians(), 0.0, 0.0).to_dcm_enu();
        assert!(((c * Vector3::y())[2] + 10f64.to_radians().sin()).abs() < 1e-15);
    }

    #[test]
    fn body_rate_matches_numerical_derivative() {
        let e = Euler::new(0.3, -0.2, 1.1);
        let r = Euler::new(0.05, -0.02, 0.1);
        let h = 1e-6;
        let c0 = e.to_dcm_enu();
        let c1 = Euler::new(
            e.roll + r.roll * h,
            e.pitch + r.pitch * h,
            e.yaw + r.yaw * h,
        )
        .to_dcm_enu();
        // Ċ_B^L = C_B^L [ω_LB^B ×]
        let w = unskew(&(c0.transpose() * (c1 - c0) / h));
        assert!(
            (w - e.body_rate(&r)).norm() < 1e-6,
            "{w} {}",
            e.body_rate(&r)
        );
    }

    fn angle() -> impl Strategy<Value = f64> {
        -3.1f64..3.1
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(4), ..ProptestConfig::default() })]

        #[test]
        fn euler_dcm_quaternion_round_trips(r in angle(), p in -1.5f64..1.5, y in angle()) {
            let e = Euler::new(r, p, y);
            let c = e.to_dcm_enu();
            prop_assert!((c.transpose() * c - Matrix3::identity()).norm() < 1e-14);
            prop_assert!((c.determinant() - 1.0).abs() < 1e-14);
            let back = Euler::from_dcm_enu(&c);
            prop_assert!((back.roll - r).abs() < 1e-9 && (back.pitch - p).abs() < 1e-12 && (back.yaw - y).abs() < 1e-9);
            let q = Quaternion::from_dcm(&c);
            prop_assert!((q.to_dcm() - c).norm() < 1e-14);
        }

        #[test]
        fn rotation_vector_quaternion_and_dcm_agree(x in -2.0f64..2.0, y in -2.0f64..2.0, z in -2.0f64..2.0) {
            let phi = Vector3::new(x, y, z);
            let c = rotation_matrix(&phi);
            prop_assert!((Quaternion::from_rotation_vector(&phi).to_dcm() - c).norm() < 1e-14);
            if phi.norm() < 3.1 {
                prop_assert!((rotation_vector(&c) - phi).norm() < 1e-9);
            }
            // composition: q(a)⊗q(b) is the DCM product
            let b = Vector3::new(z, x, -y) * 0.3;
            let qa = Quaternion::from_rotation_vector(&phi);
            let qb = Quaternion::from_rotation_vector(&b);
            prop_assert!((qa.compose(&qb).to_dcm() - c * rotation_matrix(&b)).norm() < 1e-13);
            prop_assert!((qa.compose(&qa.conjugate()).to_dcm() - Matrix3::identity()).norm() < 1e-14);
        }

        #[test]
        fn orthonormalize_restores_orthonormality(r in angle(), p in -1.5f64..1.5, y in angle(), eps in -1e-3f64..1e-3) {
            let c = Euler::new(r, p, y).to_dcm_enu();
            let bad = c + Matrix3::new(eps, 0.3 * eps, 0.0, -eps, 0.5 * eps, eps, 0.2 * eps, 0.0, -eps);
            let fixed = orthonormalize(&bad, 3);
            prop_assert!((fixed * fixed.transpose() - Matrix3::identity()).norm() < 1e-14);
            prop_assert!((fixed - c).norm() < 10.0 * eps.abs() + 1e-15);
        }
    }

    #[test]
    fn small_angle_series_is_continuous() {
        let phi = Vector3::<f64>::new(1e-4, -2e-4, 3e-4); // below the series threshold
        let c = rotation_matrix(&phi);
        let t = phi.norm();
        let k = skew(&phi);
        let exact = Matrix3::identity() + k * (t.sin() / t) + k * k * ((1.0 - t.cos()) / (t * t));
        // the closed form itself loses ~1e-9 relative in 1 − cos t here (cancellation);
        // its error on the matrix is below 1e-15
        assert!((c - exact).norm() < 1e-15);
        // and the two branches meet at the threshold |φ|² = 1e-6
        let below = Vector3::<f64>::new(1e-3 * (1.0 - 1e-9), 0.0, 0.0);
        let above = Vector3::<f64>::new(1e-3 * (1.0 + 1e-9), 0.0, 0.0);
        assert!((rotation_matrix(&below) - rotation_matrix(&above)).norm() < 1e-11);
    }

    #[test]
    fn alignment_spelling_round_trips() {
        let (r, p, y) = (0.1, -0.2, 2.5);
        let c = body_to_enu(r, p, y);
        assert_eq!(c, Euler::new(r, p, y).to_dcm_enu());
        let (r2, p2, y2) = euler_from_body_to_enu(&c);
        assert!((r - r2).abs() < 1e-14 && (p - p2).abs() < 1e-14 && (y - y2).abs() < 1e-14);
    }
}
