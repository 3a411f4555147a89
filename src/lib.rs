//! sph: Smoothed Particle Hydrodynamics for steady heat conduction and weakly compressible
//! viscous flow, in 2D and 3D.
//!
//! Data flows one way: a case file is parsed and validated into a [`Case`]; a
//! [`Simulation`] builds particles and boundary from it; [`run`] marches it in time and writes
//! the outputs (final.csv, summary.json, VTK).
//!
//! ```no_run
//! let case = sph::Case::load("cases/heat-plate.toml".as_ref(), &[]).unwrap();
//! let summary = sph::run(&case, &sph::RunOptions::default()).unwrap();
//! println!("L2 error {:?}", summary.error.map(|e| e.l2_relative));
//! ```

// Index loops over 0..D read like the component formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod app;
pub mod base;
pub mod boundary;
pub mod case;
pub mod expr;
pub mod geometry;
pub mod kernel;
pub mod linsolve;
pub mod observe;
pub mod output;
pub mod physics;
pub mod run;
pub mod setup;
pub mod solver;
pub mod store;
pub mod structure;
pub mod validation;

pub use base::error::{Error, Result};
pub use case::{Case, Override};
pub use run::RunOptions;
pub use solver::Simulation;
pub use validation::{resume, run};
