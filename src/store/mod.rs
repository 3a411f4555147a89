//! The store layer: the particles and what is found of them each step. The field registry
//! (`fields`), the particle store (`particles`), the domain's periodic wrap (`domain`) and the
//! cell grid with its neighbour lists (`neighbors`).

pub mod domain;
pub mod fields;
pub mod neighbors;
pub mod particles;
