//! Bodies that deform or move as one under their own stress, gravity and the fluid: elastic
//! bodies in total Lagrangian SPH (elastic.rs), their materials (constitutive.rs), the small
//! tensors they need (tensor.rs); rigid bodies moved by the fluid's force and torque
//! (rigid.rs). Issue 16; docs/equations.md §7.

pub mod constitutive;
pub mod elastic;
pub mod rigid;
pub mod tensor;

pub use elastic::ElasticBody;
pub use rigid::RigidBody;
