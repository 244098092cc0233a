//! Euler angles ↔ `C_B^L` for an FRD body and an ENU local level.
//!
//! `C_B^L = C_NED^ENU · C_B^NED(φ, θ, ψ)` with `C_NED^ENU = [[0,1,0],[1,0,0],[0,0,−1]]` and
//! the aerospace 3-2-1 `C_B^NED = R_z(ψ)ᵀ R_y(θ)ᵀ R_x(φ)ᵀ` (Titterton & Weston §3.6).

use nalgebra::Matrix3;

/// `C_B^L` (FRD body to ENU) from roll, pitch and yaw (heading from north, clockwise) \[rad\].
pub fn body_to_enu(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let c_b_ned = Matrix3::new(
        cp * cy,
        -cr * sy + sr * sp * cy,
        sr * sy + cr * sp * cy,
        cp * sy,
        cr * cy + sr * sp * sy,
        -sr * cy + cr * sp * sy,
        -sp,
        sr * cp,
        cr * cp,
    );
    let ned_to_enu = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    ned_to_enu * c_b_ned
}

/// Roll, pitch, yaw \[rad\] of an FRD-body-to-ENU DCM (yaw in (−π, π]).
pub fn euler_from_body_to_enu(c_b_l: &Matrix3<f64>) -> (f64, f64, f64) {
    // rows of C_B^NED: north = row 1 of C_B^L, east = row 0, down = −row 2
    let (n, e, d) = (c_b_l.row(1), c_b_l.row(0), -c_b_l.row(2));
    let pitch = (-d[0]).clamp(-1.0, 1.0).asin();
    let roll = d[1].atan2(d[2]);
    let yaw = e[0].atan2(n[0]);
    (roll, pitch, yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_meaning_of_the_angles() {
        let (r, p, y) = (0.1, -0.2, 2.5);
        let c = body_to_enu(r, p, y);
        assert!((c.transpose() * c - Matrix3::identity()).norm() < 1e-15);
        assert!((c.determinant() - 1.0).abs() < 1e-15);
        let (r2, p2, y2) = euler_from_body_to_enu(&c);
        assert!((r - r2).abs() < 1e-14 && (p - p2).abs() < 1e-14 && (y - y2).abs() < 1e-14);
        // heading 90°: the nose points east
        let c = body_to_enu(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        assert!((c.column(0) - nalgebra::Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
        // level: body z (down) maps to −up
        assert!((c.column(2) - nalgebra::Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
        // positive pitch raises the nose
        assert!(body_to_enu(0.0, 0.1, 0.0)[(2, 0)] > 0.0);
    }
}
