//! The setup layer: how a case becomes particles before the first step. The lattice
//! (`lattice`), the fill of bodies of any shape by their signed distances (`fill`), and the
//! box sides of contract v1 cases with their walls and heat ghosts (`box_walls`).

pub mod box_walls;
pub mod fill;
pub mod lattice;
