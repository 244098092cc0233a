//! The Schmidt–Kalman ("consider") filter: states that are modelled but not estimated.

use super::kalman::{OptimalGain, optimal_gain};
use super::validate::validate_correct_inputs;
use super::{Filter, Gate, Joseph, Kalman, UpdateReport};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// A filter in which some states are *considered*: their uncertainty and their
/// correlation with the other states are propagated and enter every gain, but the
/// measurement update never changes their estimate or their own covariance block.
///
/// Typical use: sensor biases or model parameters too poorly observable (or too numerous)
/// to estimate, whose effect on the estimated states must nevertheless be accounted for
/// (Schmidt 1966; Bierman 1977, ch. VIII; Tapley, Schutz & Born, *Statistical Orbit
/// Determination* §6.3). The update uses the optimal gain `K = P Hᵀ S⁻¹` with the rows of
/// the considered states set to zero, and the Joseph form (valid for any gain) for
/// `P(+)`. With the state split into estimated `e` and considered `c` blocks, `K_c = 0`
/// makes the `c` rows of `I − K H` identity rows, so
///
/// $$ P_{cc}(+) = P_{cc}(-), \qquad x̂_c(+) = x̂_c(-), $$
///
/// while `P_ee` and `P_ec` are reduced as by the optimal filter with the same `K_e`.
/// `P(+)` is the true error covariance of this (suboptimal) estimator when the model is
/// right, so it is larger than the optimal filter's and consistent (NEES) with the errors.
///
/// The time update is the ordinary one: the considered states are propagated by `Φ`
/// and `Q` like any other. The filter form `F` is the covariance form ([`Consider`]) or the
/// UD form ([`UdConsider`](crate::ud::UdConsider)): the same estimator.
#[derive(Debug, Clone, PartialEq)]
pub struct Considered<F> {
    filter: F,
    considered: Vec<bool>,
}

/// The covariance-form Schmidt–Kalman filter (Joseph form; see [`Considered`]).
pub type Consider<T, N> = Considered<Kalman<T, N, Joseph>>;

/// A filter form that has a Schmidt–Kalman measurement update: the optimal gain with the
/// rows of the considered states zero, so their estimate and covariance block are kept.
/// Implemented by the covariance form ([`Kalman`] with [`Joseph`]) and the UD form
/// ([`Ud`](crate::ud::Ud), Bierman's updates then Agee–Turner restorations).
pub trait ConsiderUpdate<T: Real, N: Dim>: Filter<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// The update of [`Filter::correct`] with the states marked in `considered` (one flag per
    /// state) not updated. On an error nothing changes.
    fn correct_considered<M: Dim>(
        &mut self,
        considered: &[bool],
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>;
}

impl<F> Considered<F> {
    /// The filter that `filter` builds, with the states with the indices in `considered`
    /// (0-based, below `n`) considered; [`EstimationError::InvalidParameter`] for an index
    /// out of range (checked first), or the error of `filter`.
    pub(crate) fn build(
        n: usize,
        considered: &[usize],
        filter: impl FnOnce() -> Result<F>,
    ) -> Result<Self> {
        let considered = considered_mask(n, considered)?;
        Ok(Self {
            filter: filter()?,
            considered,
        })
    }

    /// Whether state `i` is considered (not estimated).
    pub fn is_considered(&self, i: usize) -> bool {
        self.considered.get(i).copied().unwrap_or(false)
    }

    /// The underlying filter.
    pub fn inner(&self) -> &F {
        &self.filter
    }
}

impl<T: Real, N: Dim> Consider<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A filter with initial belief `N(x0, P0)` in which the states with the indices in
    /// `considered` (0-based) are considered, not estimated.
    ///
    /// Fails with [`EstimationError::InvalidParameter`] when an index is out of range, and
    /// like [`Kalman::new`] on a bad belief.
    pub fn new(x0: OVector<T, N>, p0: OMatrix<T, N, N>, considered: &[usize]) -> Result<Self> {
        Self::build(x0.nrows(), considered, || Kalman::new(x0, p0, Joseph))
    }

    /// The covariance `P` by reference (no copy).
    pub fn covariance_ref(&self) -> &OMatrix<T, N, N> {
        self.filter.covariance_ref()
    }
}

/// The mask of the considered states among `n`, or [`EstimationError::InvalidParameter`]
/// for an index `≥ n`.
fn considered_mask(n: usize, considered: &[usize]) -> Result<Vec<bool>> {
    if considered.iter().any(|&i| i >= n) {
        return Err(EstimationError::InvalidParameter {
            what: "considered state index",
            reason: "must be below the state dimension",
        });
    }
    let mut mask = vec![false; n];
    for &i in considered {
        mask[i] = true;
    }
    Ok(mask)
}

impl<T: Real, N: Dim, F: ConsiderUpdate<T, N>> Filter<T, N> for Considered<F>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn state(&self) -> &OVector<T, N> {
        self.filter.state()
    }

    fn covariance(&self) -> OMatrix<T, N, N> {
        self.filter.covariance()
    }

    fn set_state(&mut self, x: OVector<T, N>) -> Result<()> {
        self.filter.set_state(x)
    }

    fn propagate(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        q: &OMatrix<T, N, N>,
    ) -> Result<()> {
        self.filter.propagate(x_pred, phi, q)
    }

    fn correct<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        self.filter
            .correct_considered(&self.considered, innovation, h, r, gate)
    }
}

impl<T: Real, N: Dim> ConsiderUpdate<T, N> for Kalman<T, N, Joseph>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn correct_considered<M: Dim>(
        &mut self,
        considered: &[bool],
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        let n = considered.len();
        let threshold = validate_correct_inputs(innovation, h, r, n, gate)?;
        // the NIS and gate use S = H P Hᵀ + R with the full P (the considered states'
        // uncertainty is part of the innovation's)
        let OptimalGain { mut k, pht, s, nis } =
            optimal_gain(self.covariance_ref(), innovation, h, r)?;
        let report = UpdateReport::decide(innovation, s, nis, threshold);
        if report.accepted {
            // Schmidt's gain: the rows of the considered states are zero
            for (i, _) in considered.iter().enumerate().filter(|(_, c)| **c) {
                k.row_mut(i).fill(T::zero());
            }
            self.commit_gain(innovation, h, r, &k, &pht, &report.innovation_covariance)?;
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix1x2, Matrix2, Vector1, Vector2};

    /// `x = [a, b]`, `z = a + b + v`, `P0 = diag(p1, p2)`, `b` considered. By hand: `S = p1 +
    /// p2 + r`, `K = [p1/S, 0]ᵀ`, and the Joseph form gives `P_aa = p1 (p2 + r)/S`,
    /// `P_ab = −p1 p2/S` (both as for the optimal filter) and `P_bb = p2` (unchanged; the
    /// optimal filter has `p2 − p2²/S`).
    #[test]
    fn two_state_closed_form() {
        let (p1, p2, r) = (4.0f64, 2.0, 1.0);
        let s = p1 + p2 + r;
        let mut f = Consider::new(
            Vector2::new(1.0, -1.0),
            Matrix2::new(p1, 0.0, 0.0, p2),
            &[1],
        )
        .unwrap();
        let h = Matrix1x2::new(1.0, 1.0);
        let nu = 0.7;
        let report = f
            .correct(&Vector1::new(nu), &h, &Matrix1::new(r), Gate::None)
            .unwrap();
        let p = f.covariance();
        assert!((p[(0, 0)] - p1 * (p2 + r) / s).abs() < 1e-15);
        assert!((p[(0, 1)] + p1 * p2 / s).abs() < 1e-15);
        assert_eq!(p[(1, 0)], p[(0, 1)]);
        assert_eq!(p[(1, 1)], p2);
        assert!((f.state()[0] - (1.0 + p1 / s * nu)).abs() < 1e-15);
        assert_eq!(f.state()[1], -1.0);
        assert!((report.nis - nu * nu / s).abs() < 1e-15);
        assert!(f.is_considered(1) && !f.is_considered(0));
    }

    #[test]
    fn bad_index_and_bad_inputs_are_errors_that_change_nothing() {
        assert!(Consider::new(Vector2::new(0.0, 0.0), Matrix2::identity(), &[2]).is_err());
        let mut f = Consider::new(Vector2::new(0.0, 0.0), Matrix2::identity(), &[0]).unwrap();
        let before = f.clone();
        let h = Matrix1x2::new(1.0, 1.0);
        let bad_r = Matrix1::new(-5.0);
        assert!(
            f.correct(&Vector1::new(0.1), &h, &bad_r, Gate::None)
                .is_err()
        );
        assert!(
            f.correct(&Vector1::new(f64::NAN), &h, &Matrix1::new(1.0), Gate::None)
                .is_err()
        );
        assert_eq!(f, before);
    }
}
