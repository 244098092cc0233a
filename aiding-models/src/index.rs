//! Where the INS blocks an aid reads sit in the error state.

use estimation_core::StateLayout;

/// Offsets of the INS error-state blocks in the state vector (from its [`StateLayout`]).
///
/// Position, velocity and attitude are the canonical first nine states of
/// [`ins_models::error_model::ErrorModel`]; the instrument blocks are present only in the
/// augmented models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ErrorStateIndex {
    /// `ΔR` (E, N, U) \[m\].
    pub position: usize,
    /// `δv` (E, N, U) \[m/s\].
    pub velocity: usize,
    /// `ψ` (E, N, U) \[rad\].
    pub attitude: usize,
    /// Gyro bias `ΔB_g` \[rad/s\], if estimated.
    pub gyro_bias: Option<usize>,
    /// Gyro scale factor `ΔK_g` \[–\], if estimated.
    pub gyro_scale_factor: Option<usize>,
}

impl ErrorStateIndex {
    /// The canonical nine states only.
    pub const NINE: Self = Self {
        position: 0,
        velocity: 3,
        attitude: 6,
        gyro_bias: None,
        gyro_scale_factor: None,
    };

    /// Reads the offsets from a layout with blocks named as in
    /// [`ins_models::error_model::ErrorModel`] (`position`, `velocity`, `attitude`,
    /// `gyro_bias`, `gyro_scale_factor`).
    pub fn from_layout(layout: &StateLayout) -> estimation_core::Result<Self> {
        let optional = |name: &str| layout.range(name).ok().map(|r| r.start);
        Ok(Self {
            position: layout.range("position")?.start,
            velocity: layout.range("velocity")?.start,
            attitude: layout.range("attitude")?.start,
            gyro_bias: optional("gyro_bias"),
            gyro_scale_factor: optional("gyro_scale_factor"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ins_models::error_model::{
        FIFTEEN_STATES, StochasticModel, TWENTY_ONE_STATES, TwentyOneStateModel, WhiteNoise,
    };

    #[test]
    fn offsets_follow_the_error_model_layout() {
        let m = TwentyOneStateModel::with_biases_and_scale_factors(
            WhiteNoise::default(),
            StochasticModel::RandomConstant,
            StochasticModel::RandomConstant,
            StochasticModel::RandomConstant,
        )
        .unwrap();
        let i = ErrorStateIndex::from_layout(m.layout()).unwrap();
        assert_eq!((i.position, i.velocity, i.attitude), (0, 3, 6));
        assert_eq!(i.gyro_bias, Some(9));
        assert_eq!(i.gyro_scale_factor, Some(FIFTEEN_STATES));
        assert_eq!(m.layout().dim(), TWENTY_ONE_STATES);
        let nine = StateLayout::new()
            .with("position", &["a", "b", "c"])
            .unwrap()
            .with("velocity", &["a", "b", "c"])
            .unwrap()
            .with("attitude", &["a", "b", "c"])
            .unwrap();
        assert_eq!(
            ErrorStateIndex::from_layout(&nine).unwrap(),
            ErrorStateIndex::NINE
        );
        assert!(ErrorStateIndex::from_layout(&StateLayout::new()).is_err());
    }
}
