//! Instrument-error augmentations: which blocks, their stochastic models, and the notes'
//! gyro and accelerometer error equations (Day 3, Segment 2, "Simple inertial error
//! models").
//!
//! $$ \epsilon\omega_x = \Delta B_{gx} + \Delta K_{gx}\omega_x + \theta_{gxy}\omega_y + \theta_{gxz}\omega_z $$
//! (and cyclically for y, z; the same for accelerometers with `a` for `ω`). `θ_ij` is the
//! misalignment of axis `i` toward axis `j`. The six misalignment states of a triad are
//! ordered `θ_xy, θ_xz, θ_yz, θ_yx, θ_zx, θ_zy`, as the notes write them.

use super::ErrorModelError;
use estimation_core::Scalar;
use nalgebra::Vector3;

/// Stochastic model of one instrument-error state (per component).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StochasticModel {
    /// Random constant (turn-on bias stability, residual scale factor): `ẋ = 0`.
    RandomConstant,
    /// Random walk (bias drift): `ẋ = w`, `E[w w] = psd δ(t)`; `psd` in units²/s.
    RandomWalk {
        /// Power spectral density of the driving white noise.
        psd: f64,
    },
    /// First-order Gauss–Markov: `ẋ = −x/τ + w`, psd `2σ²/τ` (steady-state std `σ`).
    GaussMarkov {
        /// Steady-state standard deviation `σ`.
        sigma: f64,
        /// Correlation time `τ` \[s\].
        correlation_time: f64,
    },
}

impl StochasticModel {
    /// `∂ẋ/∂x`: 0, 0 or `−1/τ`.
    pub fn decay_rate(&self) -> f64 {
        match *self {
            Self::GaussMarkov {
                correlation_time, ..
            } => -1.0 / correlation_time,
            _ => 0.0,
        }
    }

    /// Power spectral density of the driving noise: 0, `psd` or `2σ²/τ`.
    pub fn noise_density(&self) -> f64 {
        match *self {
            Self::RandomConstant => 0.0,
            Self::RandomWalk { psd } => psd,
            Self::GaussMarkov {
                sigma,
                correlation_time,
            } => 2.0 * sigma * sigma / correlation_time,
        }
    }

    /// Checks the parameters (finite, `psd ≥ 0`, `σ ≥ 0`, `τ > 0`).
    pub fn validate(&self, block: &'static str) -> Result<(), ErrorModelError> {
        let bad = |reason| Err(ErrorModelError::InvalidStochasticModel { block, reason });
        match *self {
            Self::RandomConstant => Ok(()),
            Self::RandomWalk { psd } if !(psd.is_finite() && psd >= 0.0) => {
                bad("random-walk psd must be finite and non-negative")
            }
            Self::GaussMarkov {
                sigma,
                correlation_time,
            } if !(sigma.is_finite() && sigma >= 0.0) => {
                let _ = correlation_time;
                bad("Gauss-Markov sigma must be finite and non-negative")
            }
            Self::GaussMarkov {
                correlation_time, ..
            } if !(correlation_time.is_finite() && correlation_time > 0.0) => {
                bad("Gauss-Markov correlation time must be finite and positive")
            }
            _ => Ok(()),
        }
    }
}

/// Which instrument-error blocks augment the 9 canonical states, each with its model.
/// Blocks are laid out in this field order after position, velocity and attitude.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Augmentation {
    /// Gyro bias `ΔB_g` (3 states) \[rad/s\].
    pub gyro_bias: Option<StochasticModel>,
    /// Accelerometer bias `ΔB_a` (3 states) \[m/s²\].
    pub accel_bias: Option<StochasticModel>,
    /// Gyro scale-factor errors `ΔK_g` (3 states) \[–\].
    pub gyro_scale_factor: Option<StochasticModel>,
    /// Accelerometer scale-factor errors `ΔK_a` (3 states) \[–\].
    pub accel_scale_factor: Option<StochasticModel>,
    /// Gyro misalignments `θ_g` (6 states) \[rad\].
    pub gyro_misalignment: Option<StochasticModel>,
    /// Accelerometer misalignments `θ_a` (6 states) \[rad\].
    pub accel_misalignment: Option<StochasticModel>,
}

/// A block of the augmentation: name, component names, and its model.
pub(crate) struct BlockSpec {
    pub name: &'static str,
    pub components: &'static [&'static str],
    pub model: StochasticModel,
}

impl Augmentation {
    /// Bias blocks only (15 states), both with the same model.
    pub fn biases(model: StochasticModel) -> Self {
        Self {
            gyro_bias: Some(model),
            accel_bias: Some(model),
            ..Self::default()
        }
    }

    /// The blocks present, in layout order.
    pub(crate) fn blocks(&self) -> Vec<BlockSpec> {
        let all: [(
            &'static str,
            &'static [&'static str],
            Option<StochasticModel>,
        ); 6] = [
            ("gyro_bias", &["ΔB_gx", "ΔB_gy", "ΔB_gz"], self.gyro_bias),
            ("accel_bias", &["ΔB_ax", "ΔB_ay", "ΔB_az"], self.accel_bias),
            (
                "gyro_scale_factor",
                &["ΔK_gx", "ΔK_gy", "ΔK_gz"],
                self.gyro_scale_factor,
            ),
            (
                "accel_scale_factor",
                &["ΔK_ax", "ΔK_ay", "ΔK_az"],
                self.accel_scale_factor,
            ),
            (
                "gyro_misalignment",
                &["θ_gxy", "θ_gxz", "θ_gyz", "θ_gyx", "θ_gzx", "θ_gzy"],
                self.gyro_misalignment,
            ),
            (
                "accel_misalignment",
                &["θ_axy", "θ_axz", "θ_ayz", "θ_ayx", "θ_azx", "θ_azy"],
                self.accel_misalignment,
            ),
        ];
        all.into_iter()
            .filter_map(|(name, components, m)| {
                m.map(|model| BlockSpec {
                    name,
                    components,
                    model,
                })
            })
            .collect()
    }

    /// Number of states: 9 plus the blocks present.
    pub fn state_count(&self) -> usize {
        9 + self
            .blocks()
            .iter()
            .map(|b| b.components.len())
            .sum::<usize>()
    }
}

/// The notes' instrument error `ε = ΔB + ΔK ∘ u + Θ u` for input `u` (angular rate or
/// specific force); missing terms are `None`. `misalignment` is ordered
/// `θ_xy, θ_xz, θ_yz, θ_yx, θ_zx, θ_zy`.
pub fn instrument_error<S: Scalar>(
    input: &Vector3<S>,
    bias: Option<&Vector3<S>>,
    scale_factor: Option<&Vector3<S>>,
    misalignment: Option<&[S; 6]>,
) -> Vector3<S> {
    let mut e = bias.copied().unwrap_or_else(Vector3::zeros);
    if let Some(k) = scale_factor {
        e += k.component_mul(input);
    }
    if let Some(t) = misalignment {
        let (x, y, z) = (input[0], input[1], input[2]);
        e += Vector3::new(
            t[0] * y + t[1] * z,
            t[2] * z + t[3] * x,
            t[4] * x + t[5] * y,
        );
    }
    e
}
