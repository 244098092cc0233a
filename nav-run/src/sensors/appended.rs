//! The [`Appended`] block of an aid model's own states: names and dynamics from the
//! model ([`Aid::appended_states`], [`Aid::appended_dynamics`]), zero initial estimates.

use aiding_models::Aid;
use nav_engine::engine::Appended;

/// The block of `aid`'s appended states with these initial standard deviations.
pub(crate) fn block_of<const M: usize, T: Aid<M>>(aid: &T, sigma: Vec<f64>) -> Appended {
    let names: Vec<String> = T::appended_states()
        .iter()
        .flat_map(|(_, components)| components.iter().map(|c| (*c).to_string()))
        .collect();
    Appended {
        initial: vec![0.0; names.len()],
        names,
        dynamics: aid.appended_dynamics(),
        sigma,
    }
}

/// The gate of a χ² probability (`None`: no gate).
pub(crate) fn gate(p: Option<f64>) -> estimation_core::filter::Gate<f64> {
    p.map_or(
        estimation_core::filter::Gate::None,
        estimation_core::filter::Gate::Probability,
    )
}
