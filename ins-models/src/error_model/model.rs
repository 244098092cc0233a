//! The augmented error-state model: the 9 psi-angle states plus instrument-error blocks,
//! written once as `ẋ = f(δx; nav, IMU)` generic over the scalar, with `F = ∂f/∂δx` from
//! num-dual.

use super::instrument::{Augmentation, StochasticModel, instrument_error};
use super::psi::{InstrumentErrors, psi_rates};
use super::{ErrorModelError, NavPoint};
use estimation_core::jacobian::{Dual, jacobian};
use estimation_core::model::ContinuousLinear;
use estimation_core::{Scalar, StateLayout};
use nalgebra::{Const, SMatrix, SVector, Vector3};

/// Number of states of the canonical model (ΔR, δv, ψ).
pub const NINE_STATES: usize = 9;
/// Canonical states plus gyro and accelerometer biases.
pub const FIFTEEN_STATES: usize = 15;
/// Canonical states plus biases and scale factors.
pub const TWENTY_ONE_STATES: usize = 21;
/// Canonical states plus biases, scale factors and misalignments.
pub const THIRTY_THREE_STATES: usize = 33;

/// The canonical 9-state model.
pub type NineStateModel = ErrorModel<NINE_STATES>;
/// The 15-state model (biases).
pub type FifteenStateModel = ErrorModel<FIFTEEN_STATES>;
/// The 21-state model (biases, scale factors).
pub type TwentyOneStateModel = ErrorModel<TWENTY_ONE_STATES>;
/// The 33-state model (biases, scale factors, misalignments).
pub type ThirtyThreeStateModel = ErrorModel<THIRTY_THREE_STATES>;

/// White sensor noise driving the canonical states.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WhiteNoise {
    /// Accelerometer velocity random walk \[(m/s)/√s\]; psd `vrw²` on `δv̇` through `C_B^L`.
    pub accel_vrw: f64,
    /// Gyro angle random walk \[rad/√s\]; psd `arw²` on `ψ̇` through `−C_B^L`.
    pub gyro_arw: f64,
}

/// First state index of each instrument-error block present.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Offsets {
    pub(super) gyro_bias: Option<usize>,
    pub(super) accel_bias: Option<usize>,
    pub(super) gyro_scale_factor: Option<usize>,
    pub(super) accel_scale_factor: Option<usize>,
    pub(super) gyro_misalignment: Option<usize>,
    pub(super) accel_misalignment: Option<usize>,
}

/// An `N`-state error model: the canonical 9 states in the psi-angle form and the
/// instrument-error blocks of an [`Augmentation`], each with its [`StochasticModel`].
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorModel<const N: usize> {
    layout: StateLayout,
    augmentation: Augmentation,
    noise: WhiteNoise,
    pub(super) offsets: Offsets,
    pub(super) decay: SVector<f64, N>,
    block_psd: SVector<f64, N>,
}

impl<const N: usize> ErrorModel<N> {
    /// Builds the model; fails if the augmentation does not have `N` states or a parameter
    /// is invalid.
    pub fn new(augmentation: Augmentation, noise: WhiteNoise) -> Result<Self, ErrorModelError> {
        let found = augmentation.state_count();
        if found != N {
            return Err(ErrorModelError::StateCount { expected: N, found });
        }
        for (what, value) in [
            ("accelerometer VRW", noise.accel_vrw),
            ("gyro ARW", noise.gyro_arw),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ErrorModelError::InvalidParameter { what, value });
            }
        }
        let mut layout = StateLayout::new()
            .with("position", &["ΔR_E", "ΔR_N", "ΔR_U"])?
            .with("velocity", &["δv_E", "δv_N", "δv_U"])?
            .with("attitude", &["ψ_E", "ψ_N", "ψ_U"])?;
        let mut offsets = Offsets::default();
        let mut decay = SVector::<f64, N>::zeros();
        let mut block_psd = SVector::<f64, N>::zeros();
        for b in augmentation.blocks() {
            b.model.validate(b.name)?;
            let range = layout.push(b.name, b.components)?;
            for i in range.clone() {
                decay[i] = b.model.decay_rate();
                block_psd[i] = b.model.noise_density();
            }
            let slot = match b.name {
                "gyro_bias" => &mut offsets.gyro_bias,
                "accel_bias" => &mut offsets.accel_bias,
                "gyro_scale_factor" => &mut offsets.gyro_scale_factor,
                "accel_scale_factor" => &mut offsets.accel_scale_factor,
                "gyro_misalignment" => &mut offsets.gyro_misalignment,
                _ => &mut offsets.accel_misalignment,
            };
            *slot = Some(range.start);
        }
        Ok(Self {
            layout,
            augmentation,
            noise,
            offsets,
            decay,
            block_psd,
        })
    }

    /// The named state blocks.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// The augmentation.
    pub fn augmentation(&self) -> &Augmentation {
        &self.augmentation
    }

    /// The white sensor noise.
    pub fn noise(&self) -> &WhiteNoise {
        &self.noise
    }

    /// `ẋ = f(δx; nav, IMU)`: eqs. (25)–(27) with `δa`, `δω` from the notes' instrument
    /// error equations evaluated at the sensed `a_sf^B`, `ω_IB^B`, and the block dynamics
    /// (`0` or `−x/τ`).
    pub fn rates<S: Scalar>(&self, x: &SVector<S, N>, nav: &NavPoint<S>) -> SVector<S, N> {
        let v3 = |o: Option<usize>| o.map(|i| Vector3::new(x[i], x[i + 1], x[i + 2]));
        let m6 =
            |o: Option<usize>| o.map(|i| [x[i], x[i + 1], x[i + 2], x[i + 3], x[i + 4], x[i + 5]]);
        let o = &self.offsets;
        let gyro_b = instrument_error(
            &nav.angular_rate_b,
            v3(o.gyro_bias).as_ref(),
            v3(o.gyro_scale_factor).as_ref(),
            m6(o.gyro_misalignment).as_ref(),
        );
        let accel_b = instrument_error(
            &nav.specific_force_b,
            v3(o.accel_bias).as_ref(),
            v3(o.accel_scale_factor).as_ref(),
            m6(o.accel_misalignment).as_ref(),
        );
        let errors = InstrumentErrors {
            accel_b,
            gyro_b,
            gravity_l: Vector3::zeros(),
        };
        let dx9 = SVector::<S, 9>::from_fn(|i, _| x[i]);
        let r9 = psi_rates(&dx9, nav, &errors);
        SVector::<S, N>::from_fn(|i, _| {
            if i < 9 {
                r9[i]
            } else {
                S::from_f64(self.decay[i]) * x[i]
            }
        })
    }

    /// The dynamics matrix `F = ∂f/∂δx` at `nav`, exact, by forward-mode automatic
    /// differentiation of [`rates`](Self::rates).
    pub fn dynamics_matrix(&self, nav: &NavPoint<f64>) -> SMatrix<f64, N, N> {
        let nav_d = nav.lift::<Dual<f64, N>>();
        let (_, f) = jacobian(|x| self.rates(&x, &nav_d), &SVector::<f64, N>::zeros());
        f
    }

    /// The continuous process-noise density `G Q_c Gᵀ`: `vrw² C Cᵀ` on `δv`, `arw² C Cᵀ` on
    /// `ψ`, and each block's driving-noise psd on its states.
    pub fn noise_density(&self, nav: &NavPoint<f64>) -> SMatrix<f64, N, N> {
        let c = nav.c_b_l;
        let cct = c * c.transpose();
        let mut q = SMatrix::<f64, N, N>::from_diagonal(&self.block_psd);
        let va = self.noise.accel_vrw * self.noise.accel_vrw;
        let ga = self.noise.gyro_arw * self.noise.gyro_arw;
        for i in 0..3 {
            for j in 0..3 {
                q[(3 + i, 3 + j)] = va * cct[(i, j)];
                q[(6 + i, 6 + j)] = ga * cct[(i, j)];
            }
        }
        q
    }

    /// The continuous linear system `δẋ = F δx + w` at `nav`, ready for Van Loan
    /// discretization (`G = I`, `Q_c` = [`noise_density`](Self::noise_density)).
    pub fn continuous(&self, nav: &NavPoint<f64>) -> ContinuousLinear<f64, Const<N>, Const<N>> {
        ContinuousLinear {
            f: self.dynamics_matrix(nav),
            g: SMatrix::<f64, N, N>::identity(),
            qc: self.noise_density(nav),
        }
    }
}

impl ErrorModel<NINE_STATES> {
    /// The canonical 9-state psi-angle model.
    pub fn canonical(noise: WhiteNoise) -> Result<Self, ErrorModelError> {
        Self::new(Augmentation::default(), noise)
    }
}

impl ErrorModel<FIFTEEN_STATES> {
    /// 9 states plus gyro and accelerometer biases.
    pub fn with_biases(
        noise: WhiteNoise,
        gyro_bias: StochasticModel,
        accel_bias: StochasticModel,
    ) -> Result<Self, ErrorModelError> {
        let aug = Augmentation {
            gyro_bias: Some(gyro_bias),
            accel_bias: Some(accel_bias),
            ..Augmentation::default()
        };
        Self::new(aug, noise)
    }
}

impl ErrorModel<TWENTY_ONE_STATES> {
    /// 9 states plus biases and scale factors.
    pub fn with_biases_and_scale_factors(
        noise: WhiteNoise,
        gyro_bias: StochasticModel,
        accel_bias: StochasticModel,
        scale_factor: StochasticModel,
    ) -> Result<Self, ErrorModelError> {
        let aug = Augmentation {
            gyro_bias: Some(gyro_bias),
            accel_bias: Some(accel_bias),
            gyro_scale_factor: Some(scale_factor),
            accel_scale_factor: Some(scale_factor),
            ..Augmentation::default()
        };
        Self::new(aug, noise)
    }
}

impl ErrorModel<THIRTY_THREE_STATES> {
    /// 9 states plus biases, scale factors and misalignments.
    pub fn with_all_instrument_errors(
        noise: WhiteNoise,
        gyro_bias: StochasticModel,
        accel_bias: StochasticModel,
        scale_factor: StochasticModel,
        misalignment: StochasticModel,
    ) -> Result<Self, ErrorModelError> {
        let aug = Augmentation {
            gyro_bias: Some(gyro_bias),
            accel_bias: Some(accel_bias),
            gyro_scale_factor: Some(scale_factor),
            accel_scale_factor: Some(scale_factor),
            gyro_misalignment: Some(misalignment),
            accel_misalignment: Some(misalignment),
        };
        Self::new(aug, noise)
    }
}
