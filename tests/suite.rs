//! The integration tests, one module a file, built as one test binary: each binary would
//! compile and link the whole solver again (its generics are instantiated per binary), which
//! made the build most of a CI run. tests/allocations.rs and tests/memory.rs stay binaries of
//! their own: each installs a global allocator that counts for the whole process.

mod common;

mod animation;
mod bodies;
mod cavity;
mod cli;
mod conjugate_heat;
mod conservation;
mod cylinder;
mod disorder;
mod docs;
mod elastic;
mod fluid_validation;
mod free_surface;
mod fsi;
mod heat_materials;
mod heat_validation;
mod hostile_input;
mod layers;
mod moving_walls;
mod observers;
mod open_boundaries;
mod reliability;
mod reorder;
mod restart;
mod rigid;
mod schemes;
mod steady;
mod taylor_green;
mod thermal_flow;
mod ux;
mod vtk_output;
