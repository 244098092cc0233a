//! The generated `H` of the aids ([`generated`](crate::generated)) as the default
//! linearization, num-dual as the fallback and the alternative.
//!
//! A generated function covers an aid when the error state has the canonical layout the
//! generator traced (`ΔR, δv, ψ` at 0, 3, 6; for GNSS velocity also the gyro bias at 9 and,
//! with 21 states, the gyro scale factor at 15). The position, NHC and ZUPT `H` are
//! structurally zero beyond the first nine columns, so they serve every `N ≥ 9`; any other
//! layout falls back to num-dual. [`JacobianMethod::WrittenOut`] has no aid counterpart (no
//! hand-written `H` exists) and uses num-dual.
//!
//! The aids with appended states (Doppler, barometer, heading, pseudorange and rate) are
//! covered in every layout whose blocks fit: the `appended` submodule places the generated
//! columns at the aid's offsets.

use crate::aid::{Aid, Linearized, linearize};
use crate::generated::{
    gnss_position_h15, gnss_velocity_h15, gnss_velocity_h21, nhc_h15, zupt_h15,
};
use crate::gnss_position::GnssPosition;
use crate::gnss_velocity::GnssVelocity;
use crate::index::ErrorStateIndex;
use crate::nhc::NonHolonomic;
use crate::zupt::ZeroVelocity;
use estimation_core::model::Measurement;
use ins_models::error_model::JacobianMethod;
use nalgebra::{SMatrix, SVector};

pub(crate) mod appended;

/// Whether the INS blocks sit where the generator traced them.
fn canonical(index: &ErrorStateIndex) -> bool {
    index.position == 0 && index.velocity == 3 && index.attitude == 6
}

/// The first nine columns of a 15-column `H` (whose other columns are structurally zero)
/// placed into `M × N`, for `N ≥ 9`.
fn nine_columns<const M: usize, const N: usize>(
    index: &ErrorStateIndex,
    h15: impl FnOnce() -> SMatrix<f64, M, 15>,
) -> Option<SMatrix<f64, M, N>> {
    if N < 9 || !canonical(index) {
        return None;
    }
    let h15 = h15();
    let mut h = SMatrix::<f64, M, N>::zeros();
    h.fixed_columns_mut::<9>(0)
        .copy_from(&h15.fixed_columns::<9>(0));
    Some(h)
}

/// The generated `H` of [`GnssPosition`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn gnss_position<const N: usize>(aid: &GnssPosition) -> Option<SMatrix<f64, 3, N>> {
    nine_columns(&aid.index, || {
        gnss_position_h15(&aid.c_b_l, &aid.lever_arm_b)
    })
}

/// The generated `H` of [`NonHolonomic`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn nhc<const N: usize>(aid: &NonHolonomic) -> Option<SMatrix<f64, 2, N>> {
    nine_columns(&aid.index, || nhc_h15(&aid.ins_velocity_enu, &aid.c_b_l))
}

/// The generated `H` of [`ZeroVelocity`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn zupt<const N: usize>(aid: &ZeroVelocity) -> Option<SMatrix<f64, 3, N>> {
    nine_columns(&aid.index, zupt_h15)
}

/// Copies an `M × K` result into `M × N` storage (`K == N` is checked by the caller).
fn same_size<const M: usize, const K: usize, const N: usize>(
    h: &SMatrix<f64, M, K>,
) -> SMatrix<f64, M, N> {
    let mut out = SMatrix::<f64, M, N>::zeros();
    out.as_mut_slice().copy_from_slice(h.as_slice());
    out
}

/// The generated `H` of [`GnssVelocity`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn gnss_velocity<const N: usize>(aid: &GnssVelocity) -> Option<SMatrix<f64, 3, N>> {
    let i = &aid.index;
    if !canonical(i) || i.gyro_bias != Some(9) {
        return None;
    }
    let args = (
        aid.ins_latitude,
        &aid.c_b_l,
        &aid.omega_ib_b,
        &aid.lever_arm_b,
    );
    match (N, i.gyro_scale_factor) {
        (15, None) => Some(same_size(&gnss_velocity_h15(
            args.0, args.1, args.2, args.3,
        ))),
        (21, Some(15)) => Some(same_size(&gnss_velocity_h21(
            args.0, args.1, args.2, args.3,
        ))),
        _ => None,
    }
}

/// Linearizes `aid` about `δx = 0` with `H` by `method`: [`JacobianMethod::Generated`] takes
/// the generated `H` where it covers the layout, every other case num-dual ([`linearize`]).
/// The innovation is `z − h(0)` either way, evaluated in `f64`.
pub fn linearize_by<A, const N: usize, const M: usize>(
    aid: &A,
    method: JacobianMethod,
) -> Linearized<N, M>
where
    A: Measurement<N, M> + Aid<M>,
{
    let generated = match method {
        JacobianMethod::Generated => aid.generated_h(),
        JacobianMethod::WrittenOut | JacobianMethod::NumDual => None,
    };
    match generated {
        Some(h) => Linearized {
            innovation: aid.residual(&aid.measured(), &aid.predict(&SVector::<f64, N>::zeros())),
            h,
            r: aid.noise_covariance(),
        },
        None => linearize(aid),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector2, Vector3};

    /// A user's aid with no generated code: the height of the antenna, `h + ΔR_U` (the up
    /// component of the position error, ENU), with a 2 m σ.
    struct Height {
        height: f64,
        measured: f64,
    }

    impl<const N: usize> Measurement<N, 1> for Height {
        fn predict<S: estimation_core::Scalar>(&self, x: &SVector<S, N>) -> SVector<S, 1> {
            SVector::<S, 1>::new(S::from_f64(self.height) + x[2])
        }
        fn noise_covariance(&self) -> SMatrix<f64, 1, 1> {
            SMatrix::<f64, 1, 1>::new(4.0)
        }
    }

    impl Aid<1> for Height {
        const NAME: &'static str = "height";
        fn measured(&self) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(self.measured)
        }
    }

    #[test]
    fn an_aid_without_generated_code_linearizes_by_num_dual_at_once() {
        let aid = Height {
            height: 1600.0,
            measured: 1601.5,
        };
        let generated = linearize_by::<Height, 15, 1>(&aid, JacobianMethod::Generated);
        let num_dual: Linearized<15, 1> = linearize(&aid);
        assert_eq!(generated, num_dual);
        let mut h = SMatrix::<f64, 1, 15>::zeros();
        h[(0, 2)] = 1.0;
        assert_eq!(generated.h, h);
        assert_eq!(generated.innovation[0], 1.5);
        assert_eq!(generated.r[(0, 0)], 4.0);
    }

    fn attitude() -> Matrix3<f64> {
        ins_models::attitude::rotation_matrix(&Vector3::new(0.1, -0.2, 2.3))
    }

    fn index15() -> ErrorStateIndex {
        ErrorStateIndex {
            gyro_bias: Some(9),
            ..ErrorStateIndex::NINE
        }
    }

    fn index21() -> ErrorStateIndex {
        ErrorStateIndex {
            gyro_scale_factor: Some(15),
            ..index15()
        }
    }

    /// Generated and num-dual linearizations agree (`H` to 1e-12 relative, same `ν`, `R`).
    fn agree<A, const N: usize, const M: usize>(aid: &A)
    where
        A: Measurement<N, M> + Aid<M>,
    {
        assert!(
            aid.generated_h::<N>().is_some(),
            "generated H covers this layout"
        );
        let g = linearize_by::<A, N, M>(aid, JacobianMethod::Generated);
        let d = linearize_by::<A, N, M>(aid, JacobianMethod::NumDual);
        let scale = d.h.amax().max(1.0);
        assert!((g.h - d.h).amax() <= 1e-12 * scale, "{}\n{}", g.h, d.h);
        assert!((g.innovation - d.innovation).amax() <= 1e-12 * d.innovation.amax().max(1.0));
        assert_eq!(g.r, d.r);
    }

    #[test]
    fn generated_h_equals_num_dual_for_the_engine_aids() {
        let position = |index| GnssPosition {
            ins_geodetic: Vector3::new(0.52, 1.99, 25.0),
            c_b_l: attitude(),
            lever_arm_b: Vector3::new(0.1, -0.3, -1.2),
            fix_geodetic: Vector3::new(0.52 + 1e-7, 1.99 - 2e-7, 26.0),
            sigma_enu: Vector3::new(0.5, 0.6, 1.0),
            index,
        };
        let nhc = |index| NonHolonomic {
            ins_velocity_enu: Vector3::new(3.0, 11.0, -0.2),
            c_b_l: attitude(),
            sigma: Vector2::new(0.1, 0.1),
            index,
        };
        let zupt = |index| ZeroVelocity {
            ins_velocity_enu: Vector3::new(0.01, -0.02, 0.003),
            sigma: 0.01,
            index,
        };
        let velocity = |index| GnssVelocity {
            ins_latitude: 0.52,
            ins_velocity_enu: Vector3::new(3.0, 11.0, -0.2),
            c_b_l: attitude(),
            omega_ib_b: Vector3::new(0.01, -0.02, 0.3),
            lever_arm_b: Vector3::new(0.1, -0.3, -1.2),
            velocity_enu: Vector3::new(3.1, 10.9, -0.1),
            sigma_enu: Vector3::new(0.05, 0.05, 0.1),
            index,
        };
        agree::<_, 9, 3>(&position(ErrorStateIndex::NINE));
        agree::<_, 15, 3>(&position(index15()));
        agree::<_, 21, 3>(&position(index21()));
        agree::<_, 9, 2>(&nhc(ErrorStateIndex::NINE));
        agree::<_, 21, 2>(&nhc(index21()));
        agree::<_, 15, 3>(&zupt(index15()));
        agree::<_, 21, 3>(&zupt(index21()));
        agree::<_, 15, 3>(&velocity(index15()));
        agree::<_, 21, 3>(&velocity(index21()));
    }

    #[test]
    fn other_layouts_fall_back_to_num_dual() {
        let moved = ErrorStateIndex {
            position: 3,
            velocity: 0,
            ..ErrorStateIndex::NINE
        };
        let zupt = ZeroVelocity {
            ins_velocity_enu: Vector3::new(0.01, -0.02, 0.003),
            sigma: 0.01,
            index: moved,
        };
        assert!(Aid::<3>::generated_h::<9>(&zupt).is_none());
        let g = linearize_by::<_, 9, 3>(&zupt, JacobianMethod::Generated);
        assert_eq!(g, linearize::<_, 9, 3>(&zupt));
        assert_eq!(g.h[(0, 0)], -1.0);
    }
}
