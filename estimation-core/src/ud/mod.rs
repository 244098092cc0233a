//! The UD square-root filter (Bierman–Thornton) and the factorization it rests on.
//!
//! `P = U D Uᵀ` with `U` unit upper triangular and `D` diagonal. The filter carries `U` and
//! `D` instead of `P`: the condition number that matters for round-off is that of the
//! square root `U D^{1/2}`, the square root of `cond(P)`, so the factored filter works
//! with half the digits the covariance form loses; and `D ≥ 0` holds by construction, so
//! `P` can never become indefinite. The seed's Day 3, Segment 1 and the book chapter
//! "The UD filter" give the theory.
//!
//! | file | algorithm |
//! |---|---|
//! | [`factor`](UdFactors::factor) | Grewal & Andrews factorization `P = U D Uᵀ`, reconstruction |
//! | [`bierman_update`] | Bierman's scalar measurement update |
//! | [`thornton_update`] | Thornton's MWGS time update `Φ U D Uᵀ Φᵀ + G Q Gᵀ` |
//! | [`agee_turner_update`] | Agee–Turner rank-one update `U D Uᵀ + c a aᵀ` |
//! | [`Ud`] | the filter, implementing [`Filter`](crate::filter::Filter) |
//! | [`UdConsider`] | the Schmidt–Kalman (consider) filter in UD form: Bierman, then Agee–Turner |

mod agee_turner;
mod bierman;
mod columns;
mod consider;
mod decorrelate;
pub(crate) mod factor;
mod filter;
mod innovation;
mod mwgs;
mod thornton;
mod wide;

pub use agee_turner::agee_turner_update;
pub use bierman::{bierman_update, bierman_update_with_gain};
pub use consider::UdConsider;
pub use factor::UdFactors;
pub use filter::Ud;
pub use thornton::{ThorntonWorkspace, thornton_update};
