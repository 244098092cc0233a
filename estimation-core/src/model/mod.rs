//! Models: what the system does ([`Process`]) and what the sensors see ([`Measurement`]).
//!
//! Nonlinear models are traits with methods generic over the [`Scalar`](crate::Scalar), so
//! one definition is evaluated in floating point, differentiated by num-dual and traced by
//! the code generator. Linear models are plain data ([`LinearProcess`], [`LinearMeasurement`],
//! [`ContinuousLinear`] with Van Loan discretization).

mod linear;
mod measurement;
mod process;
mod van_loan;

pub use linear::{LinearMeasurement, LinearProcess};
pub use measurement::Measurement;
pub use process::Process;
pub use van_loan::ContinuousLinear;
