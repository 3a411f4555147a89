//! Elastic bodies as a case gives them: their material (its laws are in
//! src/structure/constitutive.rs) and the options of `particles.hourglass`,
//! `particles.elastic_gradient`, `particles.elastic_quadrature` and `particles.elastic_clamp`
//! (src/structure/elastic.rs uses them).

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

/// `material.constitutive`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Constitutive {
    /// S = lambda tr(E) I + 2 mu E, E = (F^T F - I) / 2 (large rotations, small strains).
    SaintVenantKirchhoff,
    /// The compressible neo-Hookean solid (Bonet & Wood 2008, Eq. 6.28):
    /// P = mu (F - F^-T) + lambda ln(J) F^-T.
    NeoHookean,
}

impl Constitutive {
    pub fn name(self) -> &'static str {
        match self {
            Constitutive::SaintVenantKirchhoff => "saint-venant-kirchhoff",
            Constitutive::NeoHookean => "neo-hookean",
        }
    }
}

/// An elastic material, from `density`, `youngs_modulus`, `poisson_ratio` and `constitutive`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticMaterial {
    pub density: f64,
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    pub constitutive: Constitutive,
}

impl ElasticMaterial {
    /// Lame's lambda = E nu / ((1 + nu) (1 - 2 nu)).
    pub fn lambda(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// The shear modulus mu = E / (2 (1 + nu)).
    pub fn mu(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// c_s = sqrt(K / rho0), K = E / (3 (1 - 2 nu)): the sound speed of Gray, Monaghan &
    /// Swift 2001's plate.
    pub fn sound_speed(&self) -> f64 {
        let bulk = self.youngs_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio));
        (bulk / self.density).sqrt()
    }

    /// The P-wave speed sqrt((lambda + 2 mu) / rho0), the fastest wave: the stable step's.
    pub fn p_wave_speed(&self) -> f64 {
        ((self.lambda() + 2.0 * self.mu()) / self.density).sqrt()
    }
}
