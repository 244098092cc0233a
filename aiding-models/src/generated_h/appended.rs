//! The generated `H` of the aids that append error states of their own. The generator
//! traced each on a compact layout (`ΔR, δv, ψ` at 0, 3, 6; for the aids that see the body
//! turn also the gyro bias and scale factor at 9 and 12; then the aid's own blocks); the
//! columns are placed here at the aid's `index` and state offsets, so the generated code
//! serves every layout. A traced block the aid's layout lacks (no gyro scale factor, say)
//! is dropped: at `δx = 0` each column is the partial derivative by its own state alone.
//! A layout whose blocks do not fit `N` falls back to num-dual.

use crate::generated::{
    barometer_h, doppler1_h, doppler3_h, heading_bias_h, heading_h, pseudorange_h,
    pseudorange_rate_h,
};
use crate::index::ErrorStateIndex;
use crate::{Barometer, DopplerVelocity, Heading, Pseudorange, PseudorangeRate};
use nalgebra::SMatrix;

/// A block of traced columns: first traced column, width, and its offset in the aid's
/// layout (`None`: the aid's layout has no such block).
type Placement = (usize, usize, Option<usize>);

/// The traced columns of `h` placed into `M × N` (`None` if a block does not fit).
fn place<const M: usize, const K: usize, const N: usize>(
    h: &SMatrix<f64, M, K>,
    blocks: &[Placement],
) -> Option<SMatrix<f64, M, N>> {
    let mut out = SMatrix::<f64, M, N>::zeros();
    for &(from, width, to) in blocks {
        let Some(to) = to.filter(|_| width > 0) else {
            continue;
        };
        if to + width > N || from + width > K {
            return None;
        }
        for j in 0..width {
            for i in 0..M {
                out[(i, to + j)] += h[(i, from + j)];
            }
        }
    }
    Some(out)
}

/// Where the traced INS blocks (with `gyro`, also the gyro bias and scale factor) and the
/// aid's own block `(offset, width)` go.
fn placements(index: &ErrorStateIndex, gyro: bool, own: (usize, usize)) -> [Placement; 6] {
    let i = index;
    let (bias, scale, first_own) = match gyro {
        true => (i.gyro_bias, i.gyro_scale_factor, 15),
        false => (None, None, 9),
    };
    [
        (0, 3, Some(i.position)),
        (3, 3, Some(i.velocity)),
        (6, 3, Some(i.attitude)),
        (9, 3, bias),
        (12, 3, scale),
        (first_own, own.1, Some(own.0)),
    ]
}

/// The generated `H` of [`DopplerVelocity`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn doppler<const N: usize, const K: usize>(
    aid: &DopplerVelocity<K>,
) -> Option<SMatrix<f64, 3, N>> {
    let p = placements(&aid.index, true, (aid.states, 6 + K));
    let (lat, v, c, w, l, s) = (
        aid.ins_latitude,
        &aid.ins_velocity_enu,
        &aid.c_b_l,
        &aid.omega_ib_b,
        &aid.lever_arm_b,
        &aid.c_b_s,
    );
    match K {
        1 => place(&doppler1_h(lat, v, c, w, l, s), &p),
        3 => place(&doppler3_h(lat, v, c, w, l, s), &p),
        _ => None,
    }
}

/// The generated `H` of [`Barometer`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn barometer<const N: usize>(aid: &Barometer) -> Option<SMatrix<f64, 1, N>> {
    let p = placements(&aid.index, false, (aid.state, 1));
    place(&barometer_h(&aid.c_b_l, &aid.lever_arm_b), &p)
}

/// The generated `H` of [`Heading`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn heading<const N: usize, const BIAS: bool>(
    aid: &Heading<BIAS>,
) -> Option<SMatrix<f64, 1, N>> {
    let own = (aid.state, usize::from(BIAS));
    let p = placements(&aid.index, false, own);
    match BIAS {
        true => place(&heading_bias_h(&aid.c_b_l), &p),
        false => place(&heading_h(&aid.c_b_l), &p),
    }
}

/// The generated `H` of [`Pseudorange`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn pseudorange<const N: usize>(aid: &Pseudorange) -> Option<SMatrix<f64, 1, N>> {
    let r = &aid.receiver;
    let p = placements(&r.index, false, (r.clock_index, 2));
    let h = pseudorange_h(
        &r.ins_geodetic,
        &r.c_b_l,
        &r.lever_arm_b,
        &aid.satellite.position,
    );
    place(&h, &p)
}

/// The generated `H` of [`PseudorangeRate`] in an `N`-state layout (`None` where no generated
/// function covers it).
pub(crate) fn pseudorange_rate<const N: usize>(
    aid: &PseudorangeRate,
) -> Option<SMatrix<f64, 1, N>> {
    let r = &aid.receiver;
    let p = placements(&r.index, true, (r.clock_index, 2));
    let h = pseudorange_rate_h(
        &r.ins_geodetic,
        &r.ins_velocity_enu,
        &r.c_b_l,
        &r.omega_ib_b,
        &r.lever_arm_b,
        &aid.satellite.position,
        &aid.satellite.velocity,
    );
    place(&h, &p)
}
