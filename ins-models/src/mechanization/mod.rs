//! Strapdown mechanization, the notes' eqs. (7)–(11): attitude `C_B^L`, velocity `v^L`,
//! position `C_L^E` and height, integrated from IMU increments `(Δθ, Δv)` or rates
//! `(ω, f)`, in the geographic, wander-azimuth or free-azimuth local-level frame.
//!
//! ```
//! use ins_models::attitude::Euler;
//! use ins_models::mechanization::{ImuIncrement, NavState, Strapdown};
//! use ins_models::transport_rate::Azimuth;
//! use nalgebra::Vector3;
//! let x0 = NavState::from_geodetic(0.7, 0.1, 100.0, 0.0, &Vector3::zeros(), &Euler::new(0.0, 0.0, 0.0));
//! let mut ins = Strapdown::new(x0, Azimuth::WanderAzimuth);
//! let imu = ImuIncrement { dt: 0.005, dtheta: Vector3::zeros(), dv: Vector3::new(0.0, 0.0, -9.8 * 0.005) };
//! ins.step(&imu, None).unwrap();
//! assert_eq!(ins.steps(), 1);
//! ```

mod state;
mod step;
mod vertical;

#[cfg(test)]
mod tests;

pub use state::NavState;
pub use step::{ImuIncrement, Strapdown, gravity_local};
pub use vertical::{VerticalChannel, VerticalLoopState, vertical_corrections};
