//! The base layer: what every other layer may use and which itself uses nothing of the crate
//! but its own files: small vectors and their SIMD lanes, the error type, the seeded random
//! generator, permutations, progress lines, memory figures and the bundled cases' texts.

pub mod bundled;
pub mod error;
pub mod lanes;
pub mod memory;
pub mod permutation;
pub mod progress;
pub mod rng;
pub mod vector;
