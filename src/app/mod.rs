//! The app layer: what the commands do beyond a run, over the library below (src/main.rs is
//! the thin command line over it). `sph bench`'s throughput cases (`bench`), `sph check`'s run
//! time estimate (`budget`), and `sph new`'s starter cases (`starter`).

pub mod bench;
pub mod budget;
pub mod starter;
