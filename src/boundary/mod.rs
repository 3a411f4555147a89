//! The boundary layer: what walls and open boundaries do during a run. Walls of any shape
//! for heat and flow and their states (`wall`), walls that move (`motion`), inflow and
//! outflow buffers whose particles are created and removed (`open`).

pub mod motion;
pub mod open;
pub mod wall;
pub mod wall_state;
