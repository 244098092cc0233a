//! The vertical channel and its damping by an external height aid.
//!
//! Undamped, the height error obeys `δḧ = (2g/R) δh` (the `2gδh/R_e u_R` term of the notes'
//! velocity error equation): it diverges as `cosh(t/τ)` with `τ = √(R/2g) ≈ 570 s`.
//! A third-order loop (Widnall & Sinha 1980; Titterton & Weston §15.5) with height aid
//! `h_a` and `δh = h − h_a`:
//!
//! `ḣ = v_U − k₁ δh`, `v̇_U = … − k₂ δh − u`, `u̇ = k₃ δh`,
//!
//! gives the error characteristic polynomial `s³ + k₁ s² + (k₂ − 2g/R) s + k₃`.

use estimation_core::Scalar;

/// Vertical-channel treatment.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum VerticalChannel {
    /// Free (unstable) vertical channel: the aid is ignored.
    #[default]
    Undamped,
    /// Third-order damping loop with gains `k1` \[1/s\], `k2` \[1/s²\], `k3` \[1/s³\].
    ThirdOrder {
        /// Height gain \[1/s\].
        k1: f64,
        /// Vertical-velocity gain \[1/s²\].
        k2: f64,
        /// Gain of the vertical-acceleration bias integrator \[1/s³\].
        k3: f64,
    },
}

impl VerticalChannel {
    /// Gains that place all three error poles at `−1/τ`:
    /// `k₁ = 3/τ`, `k₂ = 3/τ² + 2g/R`, `k₃ = 1/τ³` (the `2g/R` cancels the channel's
    /// positive feedback), with `g = 9.81` and `R = 6.371e6`.
    pub fn third_order_with_time_constant(tau: f64) -> Self {
        let two_g_over_r = 2.0 * 9.81 / 6.371e6;
        Self::ThirdOrder {
            k1: 3.0 / tau,
            k2: 3.0 / (tau * tau) + two_g_over_r,
            k3: 1.0 / (tau * tau * tau),
        }
    }
}

/// The loop's memory: the integrated vertical-acceleration correction `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalLoopState<S: Scalar = f64> {
    /// `u` \[m/s²\].
    pub u: S,
}

/// Corrections `(Δh, Δv_U)` to apply over a step of `dt` for the height error
/// `dh = h − h_aid`, advancing the loop state; zero when undamped.
pub fn vertical_corrections<S: Scalar>(
    channel: &VerticalChannel,
    loop_state: &mut VerticalLoopState<S>,
    dh: S,
    dt: S,
) -> (S, S) {
    match *channel {
        VerticalChannel::Undamped => (S::zero(), S::zero()),
        VerticalChannel::ThirdOrder { k1, k2, k3 } => {
            loop_state.u += S::from_f64(k3) * dh * dt;
            (
                -S::from_f64(k1) * dh * dt,
                -(S::from_f64(k2) * dh + loop_state.u) * dt,
            )
        }
    }
}
