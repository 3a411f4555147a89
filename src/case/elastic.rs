//! The options of elastic bodies (`particles.hourglass`, `particles.elastic_gradient`,
//! `particles.elastic_quadrature`, `particles.elastic_clamp`; src/structure/elastic.rs uses them).

/// alpha of the hourglass control unless `particles.hourglass` says otherwise.
pub const DEFAULT_HOURGLASS: f64 = 0.0;

/// How a particle's strain energy is integrated over its cell (`particles.elastic_quadrature`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrature {
    /// V0_i Psi(F_i): the strain at the particle held over its cell.
    Nodal,
    /// With the cell's strain gradient too (src/structure/elastic.rs, its module doc), exact for a strain linear across the
    /// cell, as in a bending plate.
    Cell,
}

/// How a `clamp` holds an elastic body (`particles.elastic_clamp`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clamp {
    /// Its particles at u = 0, elastic like the rest.
    Held,
    /// Rigid, the free particles' fits seeing the odd continuation of their field across its
    /// face (`ReferenceParticles::mirror`), where its face mirrors the lattice; held otherwise.
    Reflected,
}

/// Which fields the corrected gradient g_ij differentiates exactly (`particles.elastic_gradient`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradientOrder {
    /// Linear ones: g_ij = B_i^T grad0_i W_ij (Zhang, Hu & Adams 2017).
    Linear,
    /// Quadratic ones too (src/structure/elastic.rs, its module doc): the gradient of the weighted least-squares quadratic
    /// fit of the neighbours.
    Quadratic,
}
