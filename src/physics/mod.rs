//! The governing equations, each as a rate computed from the current particle state.

pub mod approx;
pub mod eos;
pub mod fluid;
pub mod free_surface;
pub mod heat;
pub mod records;
pub mod shifting;
pub mod terms;
pub mod thermal;

/// eta^2 = 0.01 h^2: the guard against r -> 0 in the second-derivative terms
/// (docs/equations.md §1).
pub fn eta2(h: f64) -> f64 {
    0.01 * h * h
}
