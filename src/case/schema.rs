//! The case file as written by a user (docs/case-format.md): serde structs with every documented
//! default. Nothing here is checked beyond types; `Case::from_raw` validates values once.

use serde::Deserialize;

use crate::kernel::KernelKind;

/// `physics`: which model the case solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Physics {
    /// Steady heat conduction, seed Eq. 3.
    Heat,
    /// Weakly compressible viscous flow, seed Eqs. 4-5.
    Fluid,
    /// Elastic bodies alone (total Lagrangian SPH, src/structure/).
    Elastic,
}

impl Physics {
    pub fn name(self) -> &'static str {
        match self {
            Physics::Heat => "heat",
            Physics::Fluid => "fluid",
            Physics::Elastic => "elastic",
        }
    }
}

/// `particles.scheme`: how field derivatives are approximated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Plain SPH sums.
    Sph,
    /// Corrective smoothed particle method (Chen, Beraun & Carney 1999).
    Cspm,
    /// Finite particle method (Liu, Xie & Liu 2005).
    Fpm,
    /// Decoupled finite particle method (Zhang & Liu 2018).
    Dfpm,
}

impl Scheme {
    /// The scheme whose discriminant (`scheme as u8`) is `index`: code compiled once per
    /// scheme takes it as a const generic parameter.
    pub const fn from_index(index: u8) -> Scheme {
        match index {
            0 => Scheme::Sph,
            1 => Scheme::Cspm,
            2 => Scheme::Fpm,
            _ => Scheme::Dfpm,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Scheme::Sph => "sph",
            Scheme::Cspm => "cspm",
            Scheme::Fpm => "fpm",
            Scheme::Dfpm => "dfpm",
        }
    }
}

/// `material.equation_of_state`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EquationOfState {
    /// p = c0^2 (rho - rho0) (Morris 1997).
    Linear,
    /// p = rho0 c0^2 / 7 ((rho / rho0)^7 - 1).
    Tait,
}

/// `particles.pressure`: what sets the fluid's pressure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PressureKind {
    /// The equation of state from the density (`material.equation_of_state`).
    #[default]
    Eos,
    /// Ramachandran & Puri 2019's evolution equation (src/physics/terms/edac.rs).
    Edac,
}

/// `particles.density_diffusion_model`: the diffusive term added to the continuity equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensityDiffusionModel {
    /// Molteni & Colagrossi 2009: 2 (rho_j - rho_i), over every pair.
    Molteni,
    /// Antuono et al. 2010 (delta-SPH): 2 (rho_j - rho_i) less the renormalised gradients'
    /// part, (<grad rho>_i + <grad rho>_j) . r_ji, over every pair.
    Antuono,
    /// Fourtakas et al. 2019: 2 ((rho_j - rho_i) - rho_ji^H), the hydrostatic difference
    /// taken out, over fluid-fluid pairs.
    Fourtakas,
}

impl DensityDiffusionModel {
    pub fn name(self) -> &'static str {
        match self {
            DensityDiffusionModel::Molteni => "molteni",
            DensityDiffusionModel::Antuono => "antuono",
            DensityDiffusionModel::Fourtakas => "fourtakas",
        }
    }
}

/// `time.method`: how a run reaches its answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeMethod {
    /// March in (pseudo-)time step by step (heat: explicit Euler; fluid: kick-drift-kick).
    Explicit,
    /// Heat only: solve the steady equations dT/dt = 0 directly (src/solver/steady.rs).
    Steady,
}

/// `time.integrator`: the fluid's step (src/solver/integrate.rs, `FluidStep`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Kick-drift-kick where viscosity damps sound faster than that step amplifies it, and
    /// the case uses nothing it leaves out; Stormer-Verlet otherwise.
    #[default]
    Auto,
    /// Stormer-Verlet, the density drifting with the positions: two pair passes a step.
    Verlet,
    /// Kick-drift-kick, the density kicked with the velocity: one pair pass a step.
    KickDriftKick,
}

/// `boundary.<side>.type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SideType {
    Dirichlet,
    Insulated,
    Wall,
    Periodic,
}

/// `analytic.solution`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Solution {
    Plate,
    HeatSource,
    Poiseuille,
    Couette,
    /// Contract v2: heat in a disc (2D) or ball (3D) with a source, wall at T_w.
    Disc,
    /// Contract v2: heat in an annulus between two walls at T1 (inner) and T2 (outer).
    Annulus,
    /// Contract v2: solid slabs in series along x between two walls at temperatures, steady.
    Slabs,
    /// Contract v2: two solid half-spaces at different temperatures put in contact at t = 0.
    Contact,
    /// Contract v2: flow between a rotating inner cylinder and a resting outer one.
    TaylorCouette,
    /// Contract v2: Hagen-Poiseuille flow in a pipe, periodic along its axis.
    Pipe,
    /// Contract v2: the first material body's filled volume against its shape's exact volume
    /// (a mesh's by the divergence theorem): the geometry, not a field.
    Volume,
    /// Contract v2: the lid-driven cavity against Ghia, Ghia & Shin 1982's tables (src/validation/ghia.rs).
    Ghia,
    /// Contract v2: flow past a cylinder in a channel against Schaefer & Turek 1996
    /// (src/validation/cylinder.rs).
    SchaeferTurek,
    /// Contract v2: the Taylor-Green vortex against its exact decay (src/validation/taylor_green.rs).
    TaylorGreen,
    /// Contract v2: the differentially heated cavity against de Vahl Davis 1983
    /// (src/validation/de_vahl_davis.rs).
    DeVahlDavis,
    /// Contract v2: Gray, Monaghan & Swift 2001's cantilever plate against thin-plate theory
    /// (src/validation/oscillating_plate.rs).
    OscillatingPlate,
    /// Contract v2: Turek & Hron 2006's CSM3 beam under gravity (src/validation/turek_hron.rs).
    TurekHronCsm3,
    /// Contract v2: a floating box against Archimedes' draft (src/validation/archimedes.rs).
    Archimedes,
    /// Contract v2: water on a plate clamped at both ends against thin-plate theory
    /// (src/validation/clamped_plate.rs).
    ClampedPlate,
    None,
}

impl Solution {
    /// The contract-v2 solutions built from the case's bodies (`ExactSolution::from_bodies`).
    pub fn of_bodies(self) -> bool {
        matches!(
            self,
            Solution::Disc
                | Solution::Annulus
                | Solution::Slabs
                | Solution::Contact
                | Solution::TaylorCouette
                | Solution::Pipe
        )
    }

    pub fn name(self) -> &'static str {
        match self {
            Solution::Plate => "plate",
            Solution::HeatSource => "heat-source",
            Solution::Poiseuille => "poiseuille",
            Solution::Couette => "couette",
            Solution::Disc => "disc",
            Solution::Annulus => "annulus",
            Solution::Slabs => "slabs",
            Solution::Contact => "contact",
            Solution::TaylorCouette => "taylor-couette",
            Solution::Pipe => "pipe",
            Solution::Volume => "volume",
            Solution::Ghia => "ghia",
            Solution::SchaeferTurek => "schaefer-turek",
            Solution::TaylorGreen => "taylor-green",
            Solution::DeVahlDavis => "de-vahl-davis",
            Solution::OscillatingPlate => "oscillating-plate",
            Solution::TurekHronCsm3 => "turek-hron-csm3",
            Solution::Archimedes => "archimedes",
            Solution::ClampedPlate => "clamped-plate",
            Solution::None => "none",
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCase {
    pub name: String,
    /// Required without `[[body]]`; with bodies it may be left out (their kinds say which
    /// models run) and must agree with them where given.
    pub physics: Option<Physics>,
    /// Required without `[[body]]`; with bodies, the simulation box (default: their bounds).
    pub domain: Option<RawBox>,
    pub particles: RawParticles,
    #[serde(default)]
    pub boundary: RawBoundary,
    #[serde(default)]
    pub material: RawMaterial,
    #[serde(default)]
    pub forces: RawForces,
    pub time: RawTime,
    #[serde(default)]
    pub output: RawOutput,
    #[serde(default)]
    pub region: Vec<RawBox>,
    pub analytic: Option<RawAnalytic>,
    /// Contract v2: the bodies of the case (src/case/bodies.rs).
    #[serde(default)]
    pub body: Vec<super::bodies::RawBody>,
    /// Contract v2: named materials, `[materials.<name>]`, every key of `[material]`.
    #[serde(default)]
    pub materials: std::collections::BTreeMap<String, RawMaterial>,
    /// Contract v2: initial fields as expressions in x, y, z.
    #[serde(default)]
    pub initial: super::bodies::RawInitial,
    /// Contract v2: time series sampled during the run.
    #[serde(default)]
    pub observer: Vec<super::observers::RawObserver>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBox {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParticles {
    pub dx: f64,
    /// Default depends on the kernel: see `default_h_ratio`.
    pub h_ratio: Option<f64>,
    /// Default: quintic for a free-surface flow, cubic otherwise (`Case::free_surface`).
    pub kernel: Option<KernelKind>,
    #[serde(default = "default_scheme")]
    pub scheme: Scheme,
    #[serde(default)]
    pub jitter: f64,
    /// Fluid of bodies: steps of packing before t = 0 (`FluidStepper::relax`).
    #[serde(default)]
    pub relax_steps: usize,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Fluid: store the particles in cell order at every list rebuild.
    #[serde(default = "default_reorder")]
    pub reorder: bool,
    /// Layers of boundary particles outside each non-periodic side; default: as many as the
    /// support radius needs, ceil(kappa h / dx).
    pub boundary_layers: Option<usize>,
    /// Particle shifting coefficient A (Lind et al. 2012, Skillen et al. 2013; 0: none);
    /// default: by the rule for enclosed flows (`Case::disorder`).
    pub shifting: Option<f64>,
    /// The transport-velocity formulation (Adami, Hu & Adams 2013); default: by the rule for
    /// enclosed flows.
    pub transport_velocity: Option<bool>,
    /// Its background pressure p_b, Pa; default rho0 c0^2. Without it, the pressure
    /// gradient's (default 0).
    pub background_pressure: Option<f64>,
    /// How the density is found: summed (default with the transport velocity) or by the
    /// continuity equation (default otherwise).
    pub density: Option<RawDensity>,
    /// The density diffusion coefficient delta (0: none); default: 0.1 for a free-surface
    /// flow, 0 otherwise (`Case::free_surface`).
    pub density_diffusion: Option<f64>,
    /// Which density diffusion: default Fourtakas for a free-surface flow, Molteni otherwise.
    pub density_diffusion_model: Option<DensityDiffusionModel>,
    /// What sets the pressure: the equation of state (default) or EDAC.
    #[serde(default)]
    pub pressure: PressureKind,
    /// EDAC's damping alpha, nu_e = alpha h c0 / 8; default 0.5.
    pub edac_alpha: Option<f64>,
    /// Monaghan 1992's artificial viscosity alpha; default: 0.02 for a free-surface flow, 0
    /// otherwise.
    pub artificial_viscosity: Option<f64>,
    /// r0 / dx of Monaghan 1994's repulsive wall force (src/physics/terms/wall_repulsion.rs);
    /// default: 0.55 (2D) or 0.9 (3D) for a free-surface flow, 0 (none) otherwise.
    pub wall_repulsion: Option<f64>,
    /// The fraction of the fluid particles that may leave the domain (removed and counted);
    /// default: 0.01 for a free-surface flow, 0 otherwise.
    pub max_lost: Option<f64>,
    /// Walls of any shape: what their no-slip viscous velocity is built from.
    #[serde(default = "default_wall_velocity")]
    pub wall_velocity: WallVelocity,
    /// Fluid: which form of the scheme's viscous Laplacian.
    #[serde(default)]
    pub viscous_laplacian: ViscousLaplacian,
    /// alpha of elastic bodies' hourglass control (Ganzenmueller 2015); default
    /// `DEFAULT_HOURGLASS`.
    pub hourglass: Option<f64>,
    /// Elastic bodies: "quadratic" (default) or "linear", the fields their corrected gradient
    /// differentiates exactly (src/structure/elastic.rs).
    #[serde(default)]
    pub elastic_gradient: RawGradientOrder,
    /// Elastic bodies: "cell" (default) or "nodal", how a particle's strain energy is
    /// integrated over its cell (src/structure/elastic.rs).
    #[serde(default)]
    pub elastic_quadrature: RawQuadrature,
    /// Elastic bodies: "reflected" (default) or "held", how a `clamp` holds the body
    /// (src/structure/elastic.rs).
    #[serde(default)]
    pub elastic_clamp: RawClamp,
}

/// `particles.density`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawDensity {
    Continuity,
    Summation,
}

/// `particles.elastic_clamp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawClamp {
    Held,
    #[default]
    Reflected,
}

/// `particles.elastic_quadrature`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawQuadrature {
    Nodal,
    #[default]
    Cell,
}

/// `particles.elastic_gradient`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawGradientOrder {
    Linear,
    #[default]
    Quadratic,
}

/// `particles.viscous_laplacian`: the corrected schemes' form of the fluid's viscous term
/// (src/approx, docs/schemes.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViscousLaplacian {
    /// (L_i v + 2 grad v_i . q_i) / n_i, summed in the momentum pair loop: every scheme.
    #[default]
    Scalar,
    /// fpm's and dfpm's own second-order Laplacian, exact for quadratic fields (fpm), in a
    /// pass of its own after the pair loop.
    SecondOrder,
}

/// `particles.wall_velocity`: what the viscous term's velocity of a no-slip wall particle of
/// any shape is built from (src/boundary/wall.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallVelocity {
    /// The velocity interpolated at the wall particle's mirror point (exact for linear fields).
    #[default]
    Mirror,
    /// Adami, Hu & Adams 2012: the Shepard average of the fluid around the wall particle.
    Adami,
    /// Morris, Fox & Zhu 1997 per pair: v_b = v_w - (d_b / d_f) (v_i - v_w), d_f fluid
    /// particle i's distance to the wall's tangent plane at b's surface point.
    Morris,
}

fn default_wall_velocity() -> WallVelocity {
    WallVelocity::default()
}

fn default_scheme() -> Scheme {
    Scheme::Sph
}
fn default_seed() -> u64 {
    1
}
fn default_reorder() -> bool {
    true
}

/// h / dx when the case does not set it: the customary value for each kernel.
pub fn default_h_ratio(kernel: KernelKind) -> f64 {
    match kernel {
        KernelKind::Cubic => 1.2,
        KernelKind::Quintic => 1.0,
        KernelKind::WendlandC2 => 1.5,
    }
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBoundary {
    pub left: Option<RawSide>,
    pub right: Option<RawSide>,
    pub bottom: Option<RawSide>,
    pub top: Option<RawSide>,
    pub front: Option<RawSide>,
    pub back: Option<RawSide>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSide {
    #[serde(rename = "type")]
    pub kind: SideType,
    pub temperature: Option<f64>,
    pub velocity: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawMaterial {
    pub density: f64,
    pub kinematic_viscosity: f64,
    pub sound_speed: Option<f64>,
    pub equation_of_state: EquationOfState,
    /// Heat: default 1. Given on a fluid's material, the fluid carries a temperature.
    pub conductivity: Option<f64>,
    pub specific_heat: f64,
    pub heat_source: f64,
    pub initial_temperature: f64,
    /// beta, 1/K: Boussinesq buoyancy of a fluid that carries a temperature.
    pub thermal_expansion: Option<f64>,
    /// T_ref of the buoyancy (default: `initial_temperature`).
    pub reference_temperature: Option<f64>,
    /// E, Pa: an elastic body's.
    pub youngs_modulus: Option<f64>,
    /// nu, in (-1, 1/2): an elastic body's.
    pub poisson_ratio: Option<f64>,
    pub constitutive: RawConstitutive,
}

/// `material.constitutive`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawConstitutive {
    #[default]
    NeoHookean,
    SaintVenantKirchhoff,
}

impl Default for RawMaterial {
    fn default() -> Self {
        RawMaterial {
            density: 1000.0,
            kinematic_viscosity: 1e-6,
            sound_speed: None,
            equation_of_state: EquationOfState::Linear,
            conductivity: None,
            specific_heat: 1.0,
            heat_source: 0.0,
            initial_temperature: 0.0,
            thermal_expansion: None,
            reference_temperature: None,
            youngs_modulus: None,
            poisson_ratio: None,
            constitutive: RawConstitutive::default(),
        }
    }
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawForces {
    pub body: Option<Vec<f64>>,
    /// m/s^2; acts on every fluid particle beside `body` and enters the wall pressure.
    pub gravity: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTime {
    pub end: f64,
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    #[serde(default)]
    pub dt: f64,
    #[serde(default)]
    pub steady_tolerance: f64,
    /// Fluid: the step of Monaghan & Kos 1999 from the state, every step; default: true for
    /// a free-surface flow, false otherwise.
    pub adaptive: Option<bool>,
    #[serde(default = "default_method")]
    pub method: TimeMethod,
    /// Fluid: the step (`Integrator`), default `auto`.
    #[serde(default)]
    pub integrator: Integrator,
    /// `time.method = "steady"`: the relative residual |b - A T| / |b| the solver stops at.
    #[serde(default = "default_solver_tolerance")]
    pub solver_tolerance: f64,
}

fn default_cfl() -> f64 {
    0.25
}
fn default_method() -> TimeMethod {
    TimeMethod::Explicit
}
fn default_solver_tolerance() -> f64 {
    1e-12
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawOutput {
    pub dir: Option<String>,
    pub interval: f64,
    pub vtk: bool,
    /// PNG pictures at the end of a run (profile.png, field.png, error.png).
    pub plots: bool,
    /// Write checkpoint.bin every this much simulated time; 0 = never (SIGINT still writes one).
    pub checkpoint_interval: f64,
}

impl Default for RawOutput {
    fn default() -> Self {
        RawOutput {
            dir: None,
            interval: 0.0,
            vtk: true,
            plots: true,
            checkpoint_interval: 0.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAnalytic {
    pub solution: Solution,
    #[serde(default = "default_terms")]
    pub terms: usize,
    /// Extra times (flows) at which u(y) is compared with the series and written to profile.csv.
    #[serde(default)]
    pub times: Vec<f64>,
    /// `sph validate` fails the case when l2_relative exceeds this.
    pub l2_tolerance: Option<f64>,
    /// `sph validate` fails the case when max_relative (away from corners, for `plate`) exceeds this.
    pub max_tolerance: Option<f64>,
    /// `slabs`, `contact`: `sph validate` fails the case when the interface temperature's
    /// error (`interface_relative`) exceeds this.
    pub interface_tolerance: Option<f64>,
    /// `plate`: radius around the two bottom corners, as a fraction of the width a, left out of
    /// the `*_away_from_corners` errors.
    #[serde(default = "default_corner_radius")]
    pub corner_radius: f64,
    /// `ghia`, `schaefer-turek`: the time from which the centreline profiles or the force
    /// coefficients are averaged (default half of time.end).
    pub average_from: Option<f64>,
    /// `ghia`, `schaefer-turek`, `taylor-green`: seconds between the samples of the observers
    /// it adds (default L / (100 U), D / (100 U), L / (100 U)).
    pub interval: Option<f64>,
}

fn default_terms() -> usize {
    200
}
fn default_corner_radius() -> f64 {
    0.1
}
