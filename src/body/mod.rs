//! Bodies at run time (contract v2): how a case's bodies become particles (`fill`) and how
//! walls of any shape act on the material next to them (`wall`). The typed bodies themselves
//! come from the case (src/case/bodies.rs).

pub mod fill;
pub mod motion;
pub mod open;
pub mod wall;
