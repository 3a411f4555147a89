//! A case: the validated description of one run. User input is parsed and checked here, once;
//! the solver core only ever sees a `Case`.

pub mod bodies;
pub mod elastic;
pub mod overrides;
pub mod schema;
pub mod vortex;

use std::path::{Path, PathBuf};

pub use bodies::{
    Body, BodyKind, Buffer, ForceMeasure, FrontReference, Initial, Observer, ObserverKind,
    OpenFlow, Thermal, Wall,
};
pub use overrides::Override;
pub use schema::{
    DensityDiffusionModel, EquationOfState, Physics, Scheme, Solution, TimeMethod,
    ViscousLaplacian, WallVelocity,
};

use crate::base::error::{Error, Result};
use crate::kernel::{Kernel, KernelKind};
use schema::{RawBox, RawCase, RawMaterial, RawSide, SideType};

/// Side names in axis order: side `2 * axis` is the low side, `2 * axis + 1` the high side.
pub const SIDE_NAMES: [&str; 6] = ["left", "right", "bottom", "top", "front", "back"];

/// An axis-aligned box.
#[derive(Debug, Clone, PartialEq)]
pub struct Aabb {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

impl Aabb {
    pub fn extent(&self, axis: usize) -> f64 {
        self.max[axis] - self.min[axis]
    }

    pub fn contains(&self, x: &[f64]) -> bool {
        x.iter()
            .enumerate()
            .all(|(k, &xk)| xk >= self.min[k] && xk <= self.max[k])
    }
}

/// What happens at one side of the domain.
/// `particles.shifting` / `particles.transport_velocity`: what keeps a fluid's particles
/// ordered where shear would disorder them (docs/case-format.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Disorder {
    None,
    /// Particle shifting (Lind et al. 2012), coefficient A (src/physics/shifting.rs).
    Shifting(f64),
    /// The transport-velocity formulation (Adami, Hu & Adams 2013), background pressure p_b
    /// (src/physics/terms/transport_velocity.rs).
    TransportVelocity(f64),
}

/// Fluid: how the density is found (`particles.density`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Density {
    /// Integrated by the continuity equation, seed Eq. 4 (src/physics/terms/continuity.rs).
    Continuity,
    /// Summed over the neighbours, rho_i = sum_j m_j W_ij / sigma_0 (Adami, Hu & Adams 2013;
    /// src/physics/terms/density_summation.rs): it follows the particles' arrangement.
    Summation,
}

/// Fluid: what sets the pressure (`particles.pressure`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pressure {
    /// The equation of state, from the density.
    EquationOfState,
    /// EDAC's evolution equation (Ramachandran & Puri 2019), nu_e = alpha h c0 / 8
    /// (src/physics/terms/edac.rs).
    Edac { alpha: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub enum Side {
    /// Heat: the temperature is held at `temperature` (mirrored ghosts, T_g = 2 T_w - T_i).
    Dirichlet { temperature: f64 },
    /// Heat: no flux (mirrored ghosts, T_g = T_i).
    Insulated,
    /// Fluid: a no-slip wall moving tangentially at `velocity`.
    Wall { velocity: Vec<f64> },
    /// Both opposite sides: the domain repeats along this axis.
    Periodic,
    /// Contract v2: no boundary particles at the side (walls come from wall bodies).
    Open,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub density: f64,
    pub kinematic_viscosity: f64,
    /// Numerical sound speed c0 (fluid only; 0 for heat).
    pub sound_speed: f64,
    pub equation_of_state: EquationOfState,
    pub conductivity: f64,
    pub specific_heat: f64,
    pub heat_source: f64,
    pub initial_temperature: f64,
    /// A fluid whose material gives `conductivity` carries a temperature (issue 15).
    pub conducts: bool,
    /// beta of the Boussinesq buoyancy, 1/K (0: none).
    pub thermal_expansion: f64,
    /// T_ref of the buoyancy.
    pub reference_temperature: f64,
    /// An elastic body's material (`youngs_modulus` given).
    pub elastic: Option<crate::structure::ElasticMaterial>,
}

impl Material {
    /// Thermal diffusivity alpha = k / (rho c).
    pub fn diffusivity(&self) -> f64 {
        self.conductivity / (self.density * self.specific_heat)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct TimeControl {
    pub end: f64,
    pub cfl: f64,
    /// `time.dt > 0`: a fixed step instead of the automatic one.
    pub fixed_dt: Option<f64>,
    /// `time.steady_tolerance > 0`: stop once the scaled residual falls below it.
    pub steady_tolerance: Option<f64>,
    /// `time.method`: march in time, or (heat) solve the steady equations directly.
    pub method: TimeMethod,
    /// Fluid: the step of Monaghan & Kos 1999, from the state at every step.
    pub adaptive: bool,
    /// `time.solver_tolerance`: the relative residual the steady solve stops at.
    pub solver_tolerance: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutputControl {
    pub dir: PathBuf,
    pub interval: f64,
    pub vtk: bool,
    /// `output.plots`: draw the PNG pictures at the end of a run.
    pub plots: bool,
    /// `output.checkpoint_interval > 0`: write checkpoint.bin every this much simulated time.
    pub checkpoint_interval: Option<f64>,
}

/// The largest case a run builds unless told otherwise: the default of `--max-particles`.
pub const DEFAULT_MAX_PARTICLES: usize = 20_000_000;

/// Where a case came from: its text, the name it was read under (a file path or a bundled
/// case name) and the `--set` overrides applied on top, in order. A checkpoint stores it, so
/// that a resumed run re-validates exactly the case it belongs to.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CaseSource {
    pub origin: String,
    pub text: String,
    pub overrides: Vec<Override>,
}

/// A validated case. Every field has passed the rules of CASE_FORMAT.md.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub physics: Physics,
    pub dim: usize,
    pub domain: Aabb,
    pub regions: Vec<Aabb>,
    pub dx: f64,
    pub h: f64,
    pub kernel: KernelKind,
    pub scheme: Scheme,
    pub jitter: f64,
    /// Fluid of bodies: steps of packing before t = 0 (`Simulation::relax`).
    pub relax_steps: usize,
    pub seed: u64,
    /// Fluid: material particles stored in cell order at every neighbour-list rebuild.
    pub reorder: bool,
    pub boundary_layers: usize,
    /// Walls of any shape: what their no-slip viscous velocity mirrors.
    pub wall_velocity: WallVelocity,
    /// Fluid: the corrected schemes' form of the viscous Laplacian.
    pub viscous_laplacian: ViscousLaplacian,
    /// Fluid: a free-surface flow, by the rule of docs/case-format.md: a fluid under gravity
    /// (`forces.gravity` not zero) that is not Boussinesq. It sets the defaults of the
    /// free-surface keys.
    pub free_surface: bool,
    /// Fluid: a fluid material gives `thermal_expansion`: it feels -beta (T - T_ref) g in
    /// place of g, and its pressure is the deviation from hydrostatic (src/physics/thermal.rs).
    pub boussinesq: bool,
    /// Fluid: delta of the density diffusion (0: none), and which one.
    pub density_diffusion: f64,
    pub density_diffusion_model: DensityDiffusionModel,
    /// Fluid: alpha of Monaghan 1992's artificial viscosity (0: none).
    pub artificial_viscosity: f64,
    /// Fluid: r0 / dx of the repulsive wall force (0: none).
    pub wall_repulsion: f64,
    /// Fluid: the fraction of the fluid particles that may leave the domain.
    pub max_lost: f64,
    /// Elastic: alpha of the hourglass control (src/structure/elastic.rs).
    pub hourglass: f64,
    /// Elastic: the fields the corrected gradient differentiates exactly.
    pub elastic_gradient: elastic::GradientOrder,
    /// Elastic: how a particle's strain energy is integrated over its cell.
    pub elastic_quadrature: elastic::Quadrature,
    /// Elastic: how a `clamp` holds its body.
    pub elastic_clamp: elastic::Clamp,
    /// Fluid: what keeps the particles ordered in shear.
    pub disorder: Disorder,
    /// Fluid without the transport velocity: the background pressure p_b that the pressure
    /// gradient adds to every particle's pressure (`particles.background_pressure`, 0 by
    /// default). The particles' pressures, the outputs and the observers stay gauge pressures.
    pub background_pressure: f64,
    /// Fluid: how the density is found.
    pub density: Density,
    /// Fluid: what sets the pressure.
    pub pressure: Pressure,
    /// One per side, in `SIDE_NAMES` order (4 in 2D, 6 in 3D).
    pub sides: Vec<Side>,
    pub material: Material,
    pub body_force: Vec<f64>,
    /// `forces.gravity` (zero when not given): acts beside `body_force`.
    pub gravity: Vec<f64>,
    /// Contract v2: the bodies, in the order given (empty for a v1 case).
    pub bodies: Vec<Body>,
    /// Where the open boundaries' buffers lie (inflow and outflow bodies, in body order).
    pub buffers: Vec<Buffer>,
    pub initial: Initial,
    pub observers: Vec<Observer>,
    pub time: TimeControl,
    pub output: OutputControl,
    /// `[analytic]` as given: the benchmark the run is compared with and its keys, checked
    /// against the case when src/validation/ attaches the benchmark, before any work.
    pub analytic: Option<schema::RawAnalytic>,
    /// The text and overrides it was parsed from (empty when built by `from_raw` directly).
    pub source: CaseSource,
}

impl Case {
    /// Reads, overrides and validates a case file.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Case> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::input(format!("cannot read case file {}: {e}", path.display())))?;
        Case::parse(&text, &path.display().to_string(), overrides)
    }

    /// Parses case text; `origin` names it in messages (a file path or a bundled case name).
    pub fn parse(text: &str, origin: &str, overrides: &[Override]) -> Result<Case> {
        let raw: RawCase = if overrides.is_empty() {
            // Straight from the text, so that errors carry the file's line and column.
            toml::from_str(text)
                .map_err(|e| Error::input(format!("{origin}: {}", explain(&e.to_string()))))?
        } else {
            let mut table: toml::Table = toml::from_str(text)
                .map_err(|e| Error::input(format!("{origin}: {}", explain(&e.to_string()))))?;
            for o in overrides {
                o.apply(&mut table)?;
            }
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                let path = e.path().to_string();
                Error::input(format!(
                    "{origin} (with --set): key `{path}`: {}",
                    explain(&e.inner().to_string())
                ))
            })?
        };
        // STL files of a case are found beside it; a bundled case's are compiled in.
        let base_dir = if crate::base::bundled::Bundled::find(origin).is_some() {
            Path::new(crate::base::bundled::ASSET_DIR)
        } else {
            Path::new(origin).parent().unwrap_or(Path::new(""))
        };
        let case = Case::from_raw_in(raw, base_dir).map_err(|e| match e {
            Error::Input(m) => Error::input(format!("{origin}: {m}")),
            other => other,
        })?;
        let source = CaseSource {
            origin: origin.to_string(),
            text: text.to_string(),
            overrides: overrides.to_vec(),
        };
        Ok(Case { source, ..case })
    }

    /// Applies every value rule of CASE_FORMAT.md and builds the typed case; STL paths are
    /// taken relative to the working directory.
    pub fn from_raw(raw: RawCase) -> Result<Case> {
        Case::from_raw_in(raw, Path::new(""))
    }

    /// `from_raw`, with STL paths relative to `base_dir` (the case file's folder).
    pub fn from_raw_in(raw: RawCase, base_dir: &Path) -> Result<Case> {
        let name = raw.name.trim().to_string();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        {
            return Err(Error::input(format!(
                "name = {:?}: expected a non-empty name of letters, digits, '-', '_' or '.' (it names the output folder)",
                raw.name
            )));
        }
        // Contract v2: a case with [[body]] tables.
        let with_bodies = !raw.body.is_empty();
        let dim = match (&raw.domain, raw.body.first()) {
            (Some(d), _) => d.min.len(),
            (None, Some(b)) => bodies::shape_dim(&b.shape).unwrap_or(0),
            (None, None) => {
                return Err(Error::input(
                    "[domain] is required (or describe the geometry with [[body]] tables)",
                ));
            }
        };
        if dim != 2 && dim != 3 {
            return Err(Error::input(format!(
                "domain.min has {dim} components: expected 2 (2D) or 3 (3D)"
            )));
        }
        let physics = case_physics(&raw)?;

        let gravity = match &raw.forces.gravity {
            Some(g) => check_vector(g, dim, "forces.gravity")?,
            None => vec![0.0; dim],
        };
        // Boussinesq: the buoyancy takes gravity's place, the pressure is the deviation from
        // hydrostatic, and the flow is an enclosed one (no free-surface defaults).
        let boussinesq = physics == Physics::Fluid
            && raw.body.iter().any(|b| {
                b.kind == bodies::RawBodyKind::Fluid
                    && b.material
                        .as_ref()
                        .map_or(Some(&raw.material), |n| raw.materials.get(n))
                        .is_some_and(|m| m.thermal_expansion.is_some())
            });
        let free_surface =
            physics == Physics::Fluid && !boussinesq && gravity.iter().any(|&g| g != 0.0);

        let p = &raw.particles;
        positive("particles.dx", p.dx)?;
        // Quintic under a free surface: its lattice pressure gradient is 0.08 % short of
        // exact, the cubic spline's (h = 1.2 dx) 0.92 %, which a tank at rest keeps as a
        // pressure 1 % above hydrostatic (docs/validation.md).
        let kernel = p.kernel.unwrap_or(if free_surface {
            KernelKind::Quintic
        } else {
            KernelKind::Cubic
        });
        let h_ratio = p.h_ratio.unwrap_or_else(|| schema::default_h_ratio(kernel));
        positive("particles.h_ratio", h_ratio)?;
        if !(0.0..0.5).contains(&p.jitter) {
            return Err(Error::input(format!(
                "particles.jitter = {}: expected 0 <= jitter < 0.5 (a fraction of dx)",
                p.jitter
            )));
        }
        let h = h_ratio * p.dx;
        let support = kernel.support_factor() * h;

        let bodies = if with_bodies {
            if !raw.region.is_empty() {
                return Err(Error::input(
                    "[[region]] and [[body]] cannot be combined: give the material's shape as a body",
                ));
            }
            let resolve = |name: Option<&str>, kind: BodyKind, label: &str| -> Result<Material> {
                let body_physics = match kind {
                    BodyKind::Fluid | BodyKind::Inflow | BodyKind::Outflow => Physics::Fluid,
                    // A rigid body's material needs only its density.
                    BodyKind::Solid | BodyKind::Wall | BodyKind::Rigid => Physics::Heat,
                    BodyKind::Elastic => Physics::Elastic,
                };
                match name {
                    None => {
                        check_material(&raw.material, body_physics, &format!("{label}: material"))
                    }
                    Some(n) => match raw.materials.get(n) {
                        Some(m) => check_material(m, body_physics, &format!("materials.{n}")),
                        None => {
                            let known: Vec<&str> =
                                raw.materials.keys().map(|k| k.as_str()).collect();
                            Err(Error::input(format!(
                                "{label}: material = \"{n}\" is not a [materials.<name>] table of this case (materials: {})",
                                if known.is_empty() {
                                    "none".to_string()
                                } else {
                                    known.join(", ")
                                }
                            )))
                        }
                    },
                }
            };
            bodies::check_bodies(&raw.body, dim, &resolve, base_dir)?
        } else {
            Vec::new()
        };
        if physics == Physics::Heat
            && let Some(b) = bodies
                .iter()
                .find(|b| b.wall.as_ref().is_some_and(|w| w.moves))
        {
            return Err(Error::input(format!(
                "body `{}`: moves = true moves wall particles through a flow; a heat case has none (its particles stay in place)",
                b.name
            )));
        }
        // The material that sets the equation of state: the first fluid body's in a flow, the
        // first solid's in a heat case (v1: `[material]`). Heat conducts between materials
        // (src/physics/heat.rs, src/physics/thermal.rs); the fluids of a flow share one.
        let leads = |b: &Body| match physics {
            Physics::Fluid => b.kind == BodyKind::Fluid,
            Physics::Heat | Physics::Elastic => b.kind.is_material(),
        };
        let material = match bodies.iter().find(|b| leads(b)) {
            Some(first) => {
                if physics == Physics::Fluid
                    && let Some(other) = bodies
                        .iter()
                        .find(|b| leads(b) && b.material != first.material)
                {
                    return Err(Error::input(format!(
                        "body `{}` and body `{}` are fluids of different materials: the fluids of one flow share a material (solids may differ)",
                        first.name, other.name
                    )));
                }
                first.material.clone()
            }
            None if with_bodies => {
                return Err(Error::input(
                    "the case has no fluid or solid body: nothing to simulate",
                ));
            }
            None => check_material(&raw.material, physics, "material")?,
        };

        let solid_in_flow = bodies
            .iter()
            .find(|b| physics == Physics::Fluid && b.kind == BodyKind::Solid);
        if let Some(solid) = solid_in_flow
            && !material.conducts
        {
            return Err(Error::input(format!(
                "body `{}`: a solid body in a flow conducts heat into the fluid, whose material gives no conductivity; give it one, or make the body kind = \"wall\"",
                solid.name
            )));
        }
        // A solid is the fluid's wall too: a no-slip obstacle at rest; a rigid body a no-slip
        // wall that moves with it (CASE_FORMAT.md).
        let mut bodies = bodies;
        for b in bodies.iter_mut() {
            if physics == Physics::Fluid && b.kind == BodyKind::Solid {
                b.wall = Some(bodies::Wall::solid(dim, &b.shape));
            }
            if b.kind == BodyKind::Rigid {
                b.wall = Some(bodies::Wall::rigid(dim, &b.shape));
            }
            if physics == Physics::Fluid && b.kind == BodyKind::Elastic {
                b.wall = Some(bodies::Wall::elastic(dim, &b.shape));
            }
        }
        let open = bodies.iter().any(|b| b.kind.is_open());
        if physics == Physics::Fluid && !material.conducts && raw.initial.temperature.is_some() {
            return Err(Error::input(
                "initial.temperature: the fluid carries no temperature; give its material a conductivity",
            ));
        }
        if physics == Physics::Fluid && material.conducts {
            let why = if !with_bodies {
                Some("needs [[body]] tables (its walls' temperatures are the wall bodies')")
            } else if open {
                Some("has no inflow temperature yet: open boundaries are not built for it")
            } else {
                None
            };
            if let Some(why) = why {
                return Err(Error::input(format!(
                    "a fluid whose material gives conductivity carries a temperature and {why}"
                )));
            }
        }
        let domain = match (&raw.domain, with_bodies) {
            (Some(d), _) => check_box(d, dim, "domain")?,
            // The buffers lie outside the domain, and walls run along them: the fluid's box.
            (None, true) if open => bodies_bounds(
                &bodies
                    .iter()
                    .filter(|b| b.kind.is_material())
                    .cloned()
                    .collect::<Vec<_>>(),
                dim,
            ),
            (None, true) => bodies_bounds(&bodies, dim),
            (None, false) => unreachable!("checked above"),
        };
        let sides = check_sides(&raw, dim, physics, with_bodies)?;
        for axis in 0..dim {
            if with_bodies && sides[2 * axis] != Side::Periodic {
                continue;
            }
            let cells = domain.extent(axis) / p.dx;
            if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) || cells.round() < 1.0 {
                return Err(Error::input(format!(
                    "particles.dx = {}: the domain's extent along axis {axis} ({}) must be a whole multiple of dx{}",
                    p.dx,
                    domain.extent(axis),
                    if with_bodies {
                        " (a periodic axis)"
                    } else {
                        ""
                    }
                )));
            }
        }
        let needed_layers = (support / p.dx - 1e-9).ceil() as usize;
        let boundary_layers = p.boundary_layers.unwrap_or(needed_layers);
        if boundary_layers < needed_layers {
            return Err(Error::input(format!(
                "particles.boundary_layers = {boundary_layers}: the kernel support ({support:.4e} = {:.2} dx) needs at least {needed_layers}",
                support / p.dx
            )));
        }
        for axis in 0..dim {
            if sides[2 * axis] == Side::Periodic && domain.extent(axis) < 3.0 * support {
                return Err(Error::input(format!(
                    "boundary.{}: a periodic axis must be at least 3 support radii long ({:.4e}); it is {:.4e}",
                    SIDE_NAMES[2 * axis],
                    3.0 * support,
                    domain.extent(axis)
                )));
            }
        }

        if open && physics != Physics::Fluid {
            return Err(Error::input(
                "inflow and outflow bodies are open boundaries of a flow: they need physics = \"fluid\"",
            ));
        }
        let periodic: Vec<bool> = (0..dim).map(|k| sides[2 * k] == Side::Periodic).collect();
        let buffers = bodies::check_buffers(
            &bodies,
            &domain.min,
            &domain.max,
            &periodic,
            p.dx,
            boundary_layers,
        )?;

        if p.relax_steps > 0
            && (physics != Physics::Fluid || !with_bodies || free_surface || !buffers.is_empty())
        {
            return Err(Error::input(format!(
                "particles.relax_steps = {}: packing is for an enclosed flow of bodies (a fluid without gravity or open boundaries)",
                p.relax_steps
            )));
        }
        let body_force = match &raw.forces.body {
            Some(b) => check_vector(b, dim, "forces.body")?,
            None => vec![0.0; dim],
        };
        let by_rule = |given: Option<f64>, key: &str, free: f64| -> Result<f64> {
            let value = given.unwrap_or(if free_surface { free } else { 0.0 });
            non_negative(key, value)?;
            Ok(value)
        };
        let density_diffusion = by_rule(p.density_diffusion, "particles.density_diffusion", 0.1)?;
        let density_diffusion_model = p.density_diffusion_model.unwrap_or(if free_surface {
            DensityDiffusionModel::Fourtakas
        } else {
            DensityDiffusionModel::Molteni
        });
        if density_diffusion_model == DensityDiffusionModel::Fourtakas && !free_surface {
            return Err(Error::input(
                "particles.density_diffusion_model = \"fourtakas\" takes out the hydrostatic part of gravity: it needs forces.gravity (use \"molteni\" or \"antuono\" without)",
            ));
        }
        let artificial_viscosity = by_rule(
            p.artificial_viscosity,
            "particles.artificial_viscosity",
            0.02,
        )?;
        let max_lost = by_rule(p.max_lost, "particles.max_lost", 0.01)?;
        // Past the largest gap between a box wall's first-layer particles (dx / 2 in 2D,
        // dx / sqrt 2 in 3D), so that no fluid particle slips between them: in 3D far enough
        // past it (0.9 dx: a force 15 times D / r at the gap's centre, where 0.75 dx gives
        // 0.76) that the 3D dam break's sheets do not squeeze through; in 2D no further than
        // 0.55 dx: at 0.75 dx the dam break's front particles, pushed off the floor, were torn
        // off the front and went unstable in tension (docs/validation.md §7).
        let repulsion_range = if dim == 3 { 0.9 } else { 0.55 };
        let wall_repulsion = by_rule(
            p.wall_repulsion,
            "particles.wall_repulsion",
            repulsion_range,
        )?;
        if wall_repulsion >= 1.0 {
            return Err(Error::input(format!(
                "particles.wall_repulsion = {wall_repulsion}: r0 / dx must be below 1, or the wall would push the fluid at rest, one dx from its first layer"
            )));
        }
        if p.viscous_laplacian == ViscousLaplacian::SecondOrder
            && !matches!(p.scheme, Scheme::Fpm | Scheme::Dfpm)
        {
            return Err(Error::input(format!(
                "particles.viscous_laplacian = \"second-order\" is fpm's and dfpm's own form: it needs particles.scheme = \"fpm\" or \"dfpm\" (not \"{}\")",
                p.scheme.name()
            )));
        }
        if physics == Physics::Fluid
            && material.kinematic_viscosity == 0.0
            && artificial_viscosity == 0.0
        {
            return Err(Error::input(
                "material.kinematic_viscosity = 0 (inviscid) needs particles.artificial_viscosity > 0: nothing else would damp the flow",
            ));
        }
        let hourglass = p.hourglass.unwrap_or(elastic::DEFAULT_HOURGLASS);
        non_negative("particles.hourglass", hourglass)?;
        if max_lost >= 1.0 {
            return Err(Error::input(format!(
                "particles.max_lost = {max_lost}: expected a fraction of the fluid particles, 0 <= max_lost < 1"
            )));
        }
        let enclosed = with_bodies && physics == Physics::Fluid && !free_surface;
        let (disorder, background_pressure) = check_disorder(p, &material, free_surface, enclosed)?;
        let pressure = check_pressure(p, physics, free_surface, !buffers.is_empty())?;
        let density = check_density(p, disorder, free_surface)?;
        if background_pressure != 0.0 && matches!(pressure, Pressure::Edac { .. }) {
            return Err(Error::input(
                "particles.background_pressure without the transport velocity is added to the pressure of the equation of state: particles.pressure = \"edac\" does not take it",
            ));
        }
        let initial = bodies::check_initial(&raw.initial, dim, &gravity, free_surface)?;
        if let Some(moved) = bodies.iter().find(|b| {
            b.kind == BodyKind::Rigid || (b.kind == BodyKind::Elastic && physics == Physics::Fluid)
        }) {
            // The fluid's force on it is what the pair terms exchange with its particles
            // (src/simulation.rs `rigid_reactions`): the symmetric pressure gradient and the
            // pair viscosity, whose corrections and extra passes it does not take. Shifting
            // moves positions only, so that exchange stays the fluid's whole force; the
            // transport velocity's extra stress would not be in it.
            let unbuilt = if p.scheme != Scheme::Sph {
                Some(format!("particles.scheme = \"{}\"", p.scheme.name()))
            } else if matches!(pressure, Pressure::Edac { .. }) {
                Some("particles.pressure = \"edac\"".to_string())
            } else if matches!(disorder, Disorder::TransportVelocity(_)) {
                Some(
                    "the transport velocity (particles.transport_velocity; particles.shifting is)"
                        .to_string(),
                )
            } else {
                None
            };
            if let Some(what) = unbuilt {
                return Err(Error::input(format!(
                    "body `{}`: {} body in a flow takes the fluid's force of the plain SPH pair terms; {what} is not built for it",
                    moved.name,
                    if moved.kind == BodyKind::Rigid {
                        "a rigid"
                    } else {
                        "an elastic"
                    }
                )));
            }
        }
        if !with_bodies
            && (initial.velocity.is_some()
                || initial.pressure.is_some()
                || initial.temperature.is_some()
                || initial.hydrostatic)
        {
            return Err(Error::input(
                "[initial] needs the geometry as [[body]] tables (contract v2)",
            ));
        }
        if physics == Physics::Elastic
            && (initial.pressure.is_some() || initial.temperature.is_some())
        {
            return Err(Error::input(
                "[initial]: an elastic case takes initial.velocity only (its stress follows from the deformation, and it carries no temperature)",
            ));
        }
        let mut observers =
            bodies::check_observers(&raw.observer, dim, &bodies, &domain.min, &domain.max)?;
        for o in &observers {
            let fluid_only = matches!(
                o.kind,
                ObserverKind::Front { .. } | ObserverKind::Height { .. }
            );
            let elastic_only = matches!(o.kind, ObserverKind::Displacement { rigid: false, .. });
            if physics == Physics::Elastic
                && !elastic_only
                && !matches!(o.kind, ObserverKind::Energy)
            {
                return Err(Error::input(format!(
                    "observer `{}`: an elastic case has displacement and energy observers only so far",
                    o.name
                )));
            }
            if fluid_only && physics != Physics::Fluid {
                return Err(Error::input(format!(
                    "observer `{}`: front and height observers measure a fluid; this is a heat case",
                    o.name
                )));
            }
            if matches!(o.kind, ObserverKind::Nusselt { .. })
                && !(physics == Physics::Fluid && material.conducts)
            {
                return Err(Error::input(format!(
                    "observer `{}`: kind = \"nusselt\" measures the heat a wall gives a fluid that carries a temperature: give the fluid's material a conductivity",
                    o.name
                )));
            }
            if matches!(o.kind, ObserverKind::Height { .. }) && !free_surface {
                return Err(Error::input(format!(
                    "observer `{}`: kind = \"height\" measures the free surface along -gravity: it needs forces.gravity",
                    o.name
                )));
            }
        }
        for o in &mut observers {
            if physics == Physics::Elastic && o.kind == ObserverKind::Energy {
                o.kind = ObserverKind::ElasticEnergy;
            }
            if matches!(
                o.kind,
                ObserverKind::Point { .. } | ObserverKind::Line { .. }
            ) && o.quantities.is_empty()
            {
                o.quantities = match physics {
                    Physics::Heat => vec!["T".to_string()],
                    Physics::Elastic => Vec::new(),
                    Physics::Fluid => ["p", "rho", "vx", "vy", "vz", "speed", "T"]
                        .iter()
                        .filter(|q| dim == 3 || **q != "vz")
                        .filter(|q| material.conducts || **q != "T")
                        .map(|q| q.to_string())
                        .collect(),
                };
            }
        }

        let t = &raw.time;
        positive("time.end", t.end)?;
        positive("time.cfl", t.cfl)?;
        non_negative("time.dt", t.dt)?;
        non_negative("time.steady_tolerance", t.steady_tolerance)?;
        if t.method == TimeMethod::Steady && physics != Physics::Heat {
            return Err(Error::input(format!(
                "time.method = \"steady\": the steady solve is for physics = \"heat\" only; physics = \"{}\" needs time.method = \"explicit\"",
                physics.name()
            )));
        }
        if !(t.solver_tolerance > 0.0 && t.solver_tolerance < 1.0) {
            return Err(Error::input(format!(
                "time.solver_tolerance = {}: expected 0 < tolerance < 1 (a relative residual)",
                t.solver_tolerance
            )));
        }
        let adaptive = t.adaptive.unwrap_or(free_surface);
        if adaptive && physics != Physics::Fluid {
            return Err(Error::input(
                "time.adaptive = true: the adaptive step of Monaghan & Kos is for fluids; a heat case steps at its fixed stable limit",
            ));
        }
        if adaptive && t.dt > 0.0 {
            return Err(Error::input(format!(
                "time.dt = {} and time.adaptive = true: a fixed step or an adaptive one, not both",
                t.dt
            )));
        }
        let time = TimeControl {
            end: t.end,
            adaptive,
            cfl: t.cfl,
            fixed_dt: (t.dt > 0.0).then_some(t.dt),
            steady_tolerance: (t.steady_tolerance > 0.0).then_some(t.steady_tolerance),
            method: t.method,
            solver_tolerance: t.solver_tolerance,
        };

        non_negative("output.interval", raw.output.interval)?;
        non_negative("output.checkpoint_interval", raw.output.checkpoint_interval)?;
        let output = OutputControl {
            dir: PathBuf::from(
                raw.output
                    .dir
                    .clone()
                    .unwrap_or_else(|| format!("out/{name}")),
            ),
            interval: raw.output.interval,
            vtk: raw.output.vtk,
            plots: raw.output.plots,
            checkpoint_interval: (raw.output.checkpoint_interval > 0.0)
                .then_some(raw.output.checkpoint_interval),
        };

        let mut regions = Vec::new();
        for (i, r) in raw.region.iter().enumerate() {
            let label = format!("region[{i}]");
            let b = check_box(r, dim, &label)?;
            for k in 0..dim {
                if b.min[k] < domain.min[k] - 1e-12 || b.max[k] > domain.max[k] + 1e-12 {
                    return Err(Error::input(format!(
                        "{label}: the region [{:?}, {:?}] must lie inside the domain [{:?}, {:?}]",
                        b.min, b.max, domain.min, domain.max
                    )));
                }
            }
            regions.push(b);
        }

        let case = Case {
            name,
            physics,
            dim,
            domain,
            regions,
            dx: p.dx,
            h,
            kernel,
            scheme: p.scheme,
            jitter: p.jitter,
            relax_steps: p.relax_steps,
            seed: p.seed,
            reorder: p.reorder,
            boundary_layers,
            wall_velocity: p.wall_velocity,
            viscous_laplacian: p.viscous_laplacian,
            free_surface,
            boussinesq,
            density_diffusion,
            density_diffusion_model,
            artificial_viscosity,
            wall_repulsion,
            max_lost,
            hourglass,
            elastic_gradient: match p.elastic_gradient {
                schema::RawGradientOrder::Linear => elastic::GradientOrder::Linear,
                schema::RawGradientOrder::Quadratic => elastic::GradientOrder::Quadratic,
            },
            elastic_quadrature: match p.elastic_quadrature {
                schema::RawQuadrature::Nodal => elastic::Quadrature::Nodal,
                schema::RawQuadrature::Cell => elastic::Quadrature::Cell,
            },
            elastic_clamp: match p.elastic_clamp {
                schema::RawClamp::Held => elastic::Clamp::Held,
                schema::RawClamp::Reflected => elastic::Clamp::Reflected,
            },
            disorder,
            background_pressure,
            density,
            pressure,
            sides,
            material,
            body_force,
            gravity,
            bodies,
            buffers,
            initial,
            observers,
            time,
            output,
            analytic: raw.analytic.clone(),
            source: CaseSource::default(),
        };
        if !case.regions_hold_a_centre() {
            return Err(Error::input(
                "the regions hold no particle centre: nothing to simulate",
            ));
        }
        Ok(case)
    }

    /// Refuses, before anything is allocated, a case whose lattice (boundary layers included)
    /// could hold more than `max` particles. The count is computed in f64, so no dx is too
    /// small for it.
    pub fn check_particle_limit(&self, max: usize) -> Result<()> {
        let count: f64 = (0..self.dim)
            .map(|k| {
                let layers = if self.is_periodic(k) {
                    0.0
                } else {
                    2.0 * self.boundary_layers as f64
                };
                (self.domain.extent(k) / self.dx).round() + layers
            })
            .product();
        if count <= max as f64 {
            Ok(())
        } else {
            // Whole numbers while they are exact in f64, scientific beyond.
            let count = if count < 1e15 {
                format!("{count:.0}")
            } else {
                format!("{count:.4e}")
            };
            Err(Error::input(format!(
                "particles.dx = {:e}: the case would create up to {count} particles (lattice plus boundary layers), more than the limit of {max}; coarsen particles.dx, shrink the domain or raise the limit with --max-particles {count}",
                self.dx
            )))
        }
    }

    /// Whether the material lattice has a particle centre in some `[[region]]` (always, without
    /// regions). Decided per axis in O(1), so that no lattice is built, however fine dx is.
    fn regions_hold_a_centre(&self) -> bool {
        let counts = self.lattice_counts();
        self.regions.is_empty()
            || self.regions.iter().any(|r| {
                (0..self.dim).all(|k| {
                    // The same centres as setup::lattice::material_lattice, min + (i + 1/2) dx.
                    let centre = |i: f64| self.domain.min[k] + (i + 0.5) * self.dx;
                    // The first centre at or above r.min, give or take one for rounding.
                    let first = ((r.min[k] - self.domain.min[k]) / self.dx - 0.5).ceil() - 1.0;
                    (0..3).map(|d| first.max(0.0) + d as f64).any(|i| {
                        i < counts[k] as f64 && centre(i) >= r.min[k] && centre(i) <= r.max[k]
                    })
                })
            })
    }

    /// kappa h, the kernel's support radius.
    pub fn support_radius(&self) -> f64 {
        self.kernel.support_factor() * self.h
    }

    pub fn side(&self, axis: usize, high: bool) -> &Side {
        &self.sides[2 * axis + high as usize]
    }

    pub fn is_periodic(&self, axis: usize) -> bool {
        self.sides[2 * axis] == Side::Periodic
    }

    /// Lattice cells along each axis, (max - min) / dx.
    pub fn lattice_counts(&self) -> Vec<usize> {
        (0..self.dim)
            .map(|k| (self.domain.extent(k) / self.dx).round() as usize)
            .collect()
    }

    /// A position relative to the domain's lower corner, the frame of the exact solutions.
    pub fn local<const D: usize>(&self, x: &[f64; D]) -> [f64; D] {
        std::array::from_fn(|k| x[k] - self.domain.min[k])
    }

    /// A flow whose fluid carries a temperature: its material gives `conductivity`.
    pub fn thermal_flow(&self) -> bool {
        self.physics == Physics::Fluid && self.material.conducts
    }

    /// Warnings about a case that runs but is likely not what was meant.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.boussinesq && self.gravity.iter().all(|&g| g == 0.0) {
            warnings.push(
                "warning: the fluid's material gives thermal_expansion but forces.gravity is zero: no buoyancy".to_string(),
            );
        }
        if self.initial.pressure.is_some()
            && self.density == Density::Summation
            && self.pressure == Pressure::EquationOfState
        {
            warnings.push(
                "warning: initial.pressure has no effect: the density is summed from the particles' arrangement (particles.density = \"summation\", the transport velocity's default) and the equation of state's pressure follows it from the first step".to_string(),
            );
        }
        warnings
    }

    /// The smallest and the largest thermal diffusivity k / (rho c) of the material bodies
    /// (v1: `[material]`'s): the time scales of a heat case.
    pub fn diffusivity_range(&self) -> (f64, f64) {
        let materials = self
            .bodies
            .iter()
            .filter(|b| b.kind.is_material())
            .map(|b| b.material.diffusivity());
        let one = self.material.diffusivity();
        materials.fold((one, one), |(lo, hi), a| (lo.min(a), hi.max(a)))
    }

    /// The smallest extent of the domain: the length scale L of the steady residual.
    pub fn smallest_extent(&self) -> f64 {
        (0..self.dim)
            .map(|k| self.domain.extent(k))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Rewrites serde's "unknown field" message to suggest the nearest valid key.
fn explain(msg: &str) -> String {
    let Some(start) = msg.find("unknown field `") else {
        return msg.to_string();
    };
    let rest = &msg[start + "unknown field `".len()..];
    let Some(end) = rest.find('`') else {
        return msg.to_string();
    };
    let unknown = &rest[..end];
    let expected: Vec<&str> = rest
        .split('`')
        .skip(2)
        .step_by(2)
        .filter(|s| !s.is_empty())
        .collect();
    match expected
        .iter()
        .map(|k| (edit_distance(unknown, k), *k))
        .min()
    {
        Some((d, best)) if d <= 2.max(unknown.len() / 3) => {
            format!("{msg}\n  did you mean `{best}`?")
        }
        _ => msg.to_string(),
    }
}

/// Levenshtein distance, for key suggestions.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + (ca != cb) as usize)
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// `physics`, or (contract v2) what the bodies' kinds say; the two must agree.
fn case_physics(raw: &RawCase) -> Result<Physics> {
    use bodies::RawBodyKind as K;
    let kinds: Vec<K> = raw.body.iter().map(|b| b.kind).collect();
    // Open boundaries (inflow, outflow) are boundaries of a flow.
    let flow = [K::Fluid, K::Inflow, K::Outflow]
        .iter()
        .any(|k| kinds.contains(k));
    let elastic = kinds.contains(&K::Elastic);
    if kinds.contains(&K::Rigid) && !flow {
        return Err(Error::input(
            "a rigid body moves in a flow, under gravity and the fluid's force: the case has no fluid body",
        ));
    }
    if elastic && !flow && kinds.contains(&K::Wall) {
        return Err(Error::input(
            "an elastic body with wall bodies and no fluid: contact between them is not built yet; hold an elastic body with its `clamp`",
        ));
    }
    if elastic && kinds.contains(&K::Solid) {
        return Err(Error::input(
            "an elastic body with solid (heat) bodies in one case: heat in elastic bodies is not built yet",
        ));
    }
    // Solids in a flow are its walls and conduct into it (conjugate heat transfer).
    let from_bodies = if flow {
        Some(Physics::Fluid)
    } else if elastic {
        Some(Physics::Elastic)
    } else if kinds.contains(&K::Solid) {
        Some(Physics::Heat)
    } else {
        None
    };
    match (raw.physics, from_bodies) {
        (Some(p), Some(b)) if p != b => Err(Error::input(format!(
            "physics = \"{}\" does not agree with the bodies, whose kinds need physics = \"{}\"",
            p.name(),
            b.name()
        ))),
        (Some(p), _) => Ok(p),
        (None, Some(b)) => Ok(b),
        (None, None) if raw.body.is_empty() => Err(Error::input(
            "physics is required: \"heat\" or \"fluid\" (or describe the case with [[body]] tables)",
        )),
        (None, None) => Err(Error::input(
            "the case has no fluid or solid body: nothing to simulate",
        )),
    }
}

/// The material rules for a body of `physics`; `key` names the table in messages.
fn check_material(m: &RawMaterial, physics: Physics, key: &str) -> Result<Material> {
    positive(&format!("{key}.density"), m.density)?;
    let sound_speed = match physics {
        Physics::Fluid => {
            let c0 = m.sound_speed.ok_or_else(|| {
                Error::input(format!(
                    "{key}.sound_speed is required for a fluid (about 10x the largest expected speed)"
                ))
            })?;
            positive(&format!("{key}.sound_speed"), c0)?;
            // 0: inviscid, the artificial viscosity alone (checked with the particles' keys)
            non_negative(&format!("{key}.kinematic_viscosity"), m.kinematic_viscosity)?;
            c0
        }
        Physics::Heat | Physics::Elastic => 0.0,
    };
    let elastic = if physics == Physics::Elastic {
        let e = m.youngs_modulus.ok_or_else(|| {
            Error::input(format!(
                "{key}.youngs_modulus is required for an elastic body (Pa)"
            ))
        })?;
        positive(&format!("{key}.youngs_modulus"), e)?;
        let nu = m.poisson_ratio.ok_or_else(|| {
            Error::input(format!(
                "{key}.poisson_ratio is required for an elastic body (-1 < nu < 0.5)"
            ))
        })?;
        if !(nu > -1.0 && nu < 0.5) {
            return Err(Error::input(format!(
                "{key}.poisson_ratio = {nu}: expected -1 < nu < 0.5 (0.5 is incompressible, which a weakly compressible solid cannot be)"
            )));
        }
        Some(crate::structure::ElasticMaterial {
            density: m.density,
            youngs_modulus: e,
            poisson_ratio: nu,
            constitutive: match m.constitutive {
                schema::RawConstitutive::NeoHookean => crate::structure::Constitutive::NeoHookean,
                schema::RawConstitutive::SaintVenantKirchhoff => {
                    crate::structure::Constitutive::SaintVenantKirchhoff
                }
            },
        })
    } else {
        None
    };
    // A heat body always conducts; a fluid when its material gives the conductivity.
    let conducts = physics == Physics::Heat || m.conductivity.is_some();
    let conductivity = m.conductivity.unwrap_or(1.0);
    if conducts {
        positive(&format!("{key}.conductivity"), conductivity)?;
        positive(&format!("{key}.specific_heat"), m.specific_heat)?;
        finite(&format!("{key}.heat_source"), m.heat_source)?;
        finite(&format!("{key}.initial_temperature"), m.initial_temperature)?;
    }
    for (name, value) in [
        ("thermal_expansion", m.thermal_expansion),
        ("reference_temperature", m.reference_temperature),
    ] {
        // Solids and walls (which take `[material]` by default) have no buoyancy.
        let Some(value) = value.filter(|_| physics == Physics::Fluid) else {
            continue;
        };
        if !conducts {
            return Err(Error::input(format!(
                "{key}.{name}: is a key of a fluid that carries a temperature; give its material a conductivity"
            )));
        }
        finite(&format!("{key}.{name}"), value)?;
    }
    Ok(Material {
        density: m.density,
        kinematic_viscosity: m.kinematic_viscosity,
        sound_speed,
        equation_of_state: m.equation_of_state,
        conductivity,
        specific_heat: m.specific_heat,
        heat_source: m.heat_source,
        initial_temperature: m.initial_temperature,
        conducts,
        thermal_expansion: m.thermal_expansion.unwrap_or(0.0),
        reference_temperature: m.reference_temperature.unwrap_or(m.initial_temperature),
        elastic,
    })
}

/// The bounding box of every body's shape: the domain of a case without `[domain]`.
fn bodies_bounds(bodies: &[Body], dim: usize) -> Aabb {
    let mut b = Aabb {
        min: vec![f64::INFINITY; dim],
        max: vec![f64::NEG_INFINITY; dim],
    };
    for body in bodies {
        let (lo, hi) = body.shape.bounds();
        for k in 0..dim {
            b.min[k] = b.min[k].min(lo[k]);
            b.max[k] = b.max[k].max(hi[k]);
        }
    }
    b
}

fn finite(key: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::input(format!(
            "{key} = {v}: expected a finite number"
        )))
    }
}

pub(crate) fn positive(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::input(format!("{key} = {v}: expected a number > 0")))
    }
}

fn non_negative(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::input(format!("{key} = {v}: expected a number >= 0")))
    }
}

fn check_vector(v: &[f64], dim: usize, key: &str) -> Result<Vec<f64>> {
    if v.len() != dim {
        return Err(Error::input(format!(
            "{key} has {} components: expected {dim}, the dimension of the domain",
            v.len()
        )));
    }
    for (k, x) in v.iter().enumerate() {
        finite(&format!("{key}[{k}]"), *x)?;
    }
    Ok(v.to_vec())
}

fn check_box(b: &RawBox, dim: usize, key: &str) -> Result<Aabb> {
    let min = check_vector(&b.min, dim, &format!("{key}.min"))?;
    let max = check_vector(&b.max, dim, &format!("{key}.max"))?;
    for k in 0..dim {
        if min[k] >= max[k] {
            return Err(Error::input(format!(
                "{key}: min[{k}] = {} must be less than max[{k}] = {}",
                min[k], max[k]
            )));
        }
    }
    Ok(Aabb { min, max })
}

fn check_sides(
    raw: &RawCase,
    dim: usize,
    physics: Physics,
    with_bodies: bool,
) -> Result<Vec<Side>> {
    let b = &raw.boundary;
    let given: [&Option<RawSide>; 6] = [&b.left, &b.right, &b.bottom, &b.top, &b.front, &b.back];
    let mut sides = Vec::with_capacity(2 * dim);
    for (s, side) in given.iter().enumerate() {
        let name = SIDE_NAMES[s];
        if s >= 2 * dim {
            if side.is_some() {
                return Err(Error::input(format!(
                    "boundary.{name}: a 2D case has only the sides left, right, bottom and top"
                )));
            }
            continue;
        }
        let side = match side {
            None if with_bodies => Side::Open,
            Some(rs) if with_bodies && rs.kind != SideType::Periodic => {
                return Err(Error::input(format!(
                    "boundary.{name}.type: with [[body]] tables a side may only be \"periodic\"; walls and Dirichlet surfaces come from wall bodies"
                )));
            }
            None => match physics {
                Physics::Heat | Physics::Elastic => Side::Insulated,
                Physics::Fluid => Side::Wall {
                    velocity: vec![0.0; dim],
                },
            },
            Some(rs) => check_side(rs, name, s / 2, dim, physics)?,
        };
        sides.push(side);
    }
    for axis in 0..dim {
        let (lo, hi) = (&sides[2 * axis], &sides[2 * axis + 1]);
        if (*lo == Side::Periodic) != (*hi == Side::Periodic) {
            return Err(Error::input(format!(
                "boundary.{} and boundary.{}: \"periodic\" must be set on both opposite sides",
                SIDE_NAMES[2 * axis],
                SIDE_NAMES[2 * axis + 1]
            )));
        }
    }
    Ok(sides)
}

fn check_side(rs: &RawSide, name: &str, axis: usize, dim: usize, physics: Physics) -> Result<Side> {
    let key = format!("boundary.{name}");
    let allowed: &[SideType] = match physics {
        Physics::Heat => &[SideType::Dirichlet, SideType::Insulated, SideType::Periodic],
        Physics::Fluid => &[SideType::Wall, SideType::Periodic],
        Physics::Elastic => &[SideType::Periodic],
    };
    if !allowed.contains(&rs.kind) {
        return Err(Error::input(format!(
            "{key}.type = {:?}: physics = \"{}\" takes {}",
            format!("{:?}", rs.kind).to_lowercase(),
            physics.name(),
            match physics {
                Physics::Heat => "\"dirichlet\", \"insulated\" or \"periodic\"",
                Physics::Fluid => "\"wall\" or \"periodic\"",
                Physics::Elastic => "\"periodic\"",
            }
        )));
    }
    if rs.temperature.is_some() && rs.kind != SideType::Dirichlet {
        return Err(Error::input(format!(
            "{key}.temperature is only read for type = \"dirichlet\""
        )));
    }
    if rs.velocity.is_some() && rs.kind != SideType::Wall {
        return Err(Error::input(format!(
            "{key}.velocity is only read for type = \"wall\""
        )));
    }
    Ok(match rs.kind {
        SideType::Dirichlet => {
            let t = rs.temperature.unwrap_or(0.0);
            finite(&format!("{key}.temperature"), t)?;
            Side::Dirichlet { temperature: t }
        }
        SideType::Insulated => Side::Insulated,
        SideType::Periodic => Side::Periodic,
        SideType::Wall => {
            let v = match &rs.velocity {
                Some(v) => check_vector(v, dim, &format!("{key}.velocity"))?,
                None => vec![0.0; dim],
            };
            if v[axis] != 0.0 {
                return Err(Error::input(format!(
                    "{key}.velocity[{axis}] = {}: a wall moves only tangentially; the component normal to it must be 0",
                    v[axis]
                )));
            }
            Side::Wall { velocity: v }
        }
    })
}

/// `particles.shifting`, `particles.transport_velocity` and `particles.background_pressure`:
/// at most one remedy; by default the transport velocity for an `enclosed` flow (a fluid of
/// bodies without gravity: docs/case-format.md has the rule), none otherwise. Returns the
/// remedy and the pressure gradient's background pressure: p_b goes to the transport velocity
/// when it is on, else to the pressure gradient (0 unless given).
fn check_disorder(
    p: &schema::RawParticles,
    material: &Material,
    free_surface: bool,
    enclosed: bool,
) -> Result<(Disorder, f64)> {
    if let Some(a) = p.shifting {
        non_negative("particles.shifting", a)?;
    }
    if let Some(pb) = p.background_pressure {
        positive("particles.background_pressure", pb)?;
    }
    let shifting = p.shifting.filter(|&a| a > 0.0);
    let transport = p
        .transport_velocity
        .unwrap_or(enclosed && shifting.is_none());
    if transport && shifting.is_some() {
        return Err(Error::input(
            "particles.shifting and particles.transport_velocity both keep the particles ordered: give one",
        ));
    }
    if transport && free_surface {
        return Err(Error::input(
            "particles.transport_velocity = true pulls a free surface inwards (its background pressure acts where the fluid ends): it is for enclosed flows, without forces.gravity",
        ));
    }
    if p.background_pressure.is_some() && free_surface {
        return Err(Error::input(
            "particles.background_pressure pulls a free surface inwards (it acts where the fluid ends): it is for flows without forces.gravity",
        ));
    }
    Ok(if transport {
        let rho0_c0_2 = material.density * material.sound_speed * material.sound_speed;
        let pb = p.background_pressure.unwrap_or(rho0_c0_2);
        (Disorder::TransportVelocity(pb), 0.0)
    } else {
        let disorder = shifting.map_or(Disorder::None, Disorder::Shifting);
        (disorder, p.background_pressure.unwrap_or(0.0))
    })
}

/// `particles.density`: summed with the transport velocity (Adami, Hu & Adams 2013 sum it;
/// continuity is refused with it), by the continuity equation otherwise. A sum counts the
/// neighbours there are, so it is refused under a free surface, where the support is cut.
/// Density diffusion acts on the continuity equation: it is refused with a sum asked for.
fn check_density(
    p: &schema::RawParticles,
    disorder: Disorder,
    free_surface: bool,
) -> Result<Density> {
    let transport = matches!(disorder, Disorder::TransportVelocity(_));
    let density = match p.density {
        None if transport => Density::Summation,
        None | Some(schema::RawDensity::Continuity) => Density::Continuity,
        Some(schema::RawDensity::Summation) => Density::Summation,
    };
    if transport && density == Density::Continuity {
        return Err(Error::input(
            "particles.density = \"continuity\": the transport velocity sums the density (Adami, Hu & Adams 2013); give \"summation\" or leave it out",
        ));
    }
    if p.density == Some(schema::RawDensity::Summation) {
        if free_surface {
            return Err(Error::input(
                "particles.density = \"summation\" counts the neighbours, which a free surface cuts off: it is for flows without forces.gravity",
            ));
        }
        if p.density_diffusion.is_some_and(|d| d > 0.0) {
            return Err(Error::input(
                "particles.density_diffusion acts on the continuity equation: particles.density = \"summation\" has none",
            ));
        }
    }
    Ok(density)
}

/// `particles.pressure` and `particles.edac_alpha`. EDAC is built for enclosed and periodic
/// flows: a free surface needs p = 0 where the fluid ends, and the open boundaries set the
/// pressure of their buffers from the equation of state; both are refused, by name.
fn check_pressure(
    p: &schema::RawParticles,
    physics: Physics,
    free_surface: bool,
    open: bool,
) -> Result<Pressure> {
    match p.pressure {
        schema::PressureKind::Eos => {
            if p.edac_alpha.is_some() {
                return Err(Error::input(
                    "particles.edac_alpha is EDAC's damping: it needs particles.pressure = \"edac\"",
                ));
            }
            Ok(Pressure::EquationOfState)
        }
        schema::PressureKind::Edac => {
            let alpha = p.edac_alpha.unwrap_or(0.5);
            positive("particles.edac_alpha", alpha)?;
            let refused = if physics != Physics::Fluid {
                Some("a heat case has no fluid pressure")
            } else if free_surface {
                Some("a free surface (forces.gravity) is not built for it yet")
            } else if open {
                Some("open boundaries are not built for it yet")
            } else {
                None
            };
            match refused {
                Some(why) => Err(Error::input(format!(
                    "particles.pressure = \"edac\": {why}"
                ))),
                None => Ok(Pressure::Edac { alpha }),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scheme_is_found_again_by_its_index() {
        for scheme in [Scheme::Sph, Scheme::Cspm, Scheme::Fpm, Scheme::Dfpm] {
            assert_eq!(Scheme::from_index(scheme as u8), scheme);
        }
    }

    const MINIMAL: &str = r#"
name = "t"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 0.5]
[particles]
dx = 0.1
[time]
end = 1.0
"#;

    #[test]
    fn defaults_fill_a_minimal_case() {
        let c = Case::parse(MINIMAL, "t.toml", &[]).unwrap();
        assert_eq!(c.dim, 2);
        assert_eq!(c.kernel, KernelKind::Cubic);
        assert!((c.h - 0.12).abs() < 1e-15);
        assert_eq!(c.boundary_layers, 3);
        assert!(c.sides.iter().all(|s| *s == Side::Insulated));
        assert_eq!(c.lattice_counts(), vec![10, 5]);
        assert_eq!(c.output.dir, PathBuf::from("out/t"));
        assert_eq!(crate::setup::lattice::estimated_particles(&c), 16 * 11);
    }

    #[test]
    fn overrides_apply_on_top_of_the_file() {
        let o = [Override::parse("particles.dx=0.05").unwrap()];
        let c = Case::parse(MINIMAL, "t.toml", &o).unwrap();
        assert_eq!(c.dx, 0.05);
    }

    #[test]
    fn unknown_keys_suggest_the_nearest() {
        let text = MINIMAL.replace("dx = 0.1", "dxx = 0.1\ndx = 0.1");
        let e = Case::parse(&text, "t.toml", &[]).unwrap_err().to_string();
        assert!(e.contains("unknown field `dxx`"), "{e}");
        assert!(e.contains("did you mean `dx`?"), "{e}");
        assert!(e.contains("line 8"), "{e}");
    }

    #[test]
    fn value_rules_name_the_key() {
        for (set, key) in [
            ("particles.dx=-1.0", "particles.dx"),
            ("particles.dx=0.3", "whole multiple of dx"),
            ("domain.max=[1.0]", "domain.max"),
            ("time.end=0.0", "time.end"),
            ("boundary.left.type=periodic", "both opposite sides"),
            ("boundary.left.type=wall", "boundary.left.type"),
            ("boundary.front.type=insulated", "boundary.front"),
            ("particles.jitter=0.7", "particles.jitter"),
            ("particles.kernel=gauss", "particles.kernel"),
            ("name=\"a/b\"", "name"),
        ] {
            let o = [Override::parse(set).unwrap()];
            let e = Case::parse(MINIMAL, "t.toml", &o).unwrap_err();
            assert!(matches!(e, Error::Input(_)));
            assert!(e.to_string().contains(key), "--set {set}: {e}");
        }
    }

    /// The disorder remedy by rule (docs/case-format.md): an enclosed flow of bodies takes the
    /// transport velocity unless it asks for shifting; a v1 case and a free surface take none;
    /// without it a background pressure goes to the pressure gradient; two remedies, a
    /// background pressure or the transport velocity under a free surface and a background
    /// pressure with EDAC are errors naming the key.
    #[test]
    fn the_disorder_remedy_follows_the_rule_and_refuses_what_cannot_be() {
        let bundled = |name: &str| crate::base::bundled::Bundled::find(name).unwrap().text;
        let parse = |name: &str, set: &[&str]| {
            let o: Vec<Override> = set.iter().map(|s| Override::parse(s).unwrap()).collect();
            Case::parse(bundled(name), name, &o)
        };
        let disorder = |name: &str, set: &[&str]| parse(name, set).unwrap().disorder;
        assert_eq!(
            disorder("cavity-100", &[]),
            Disorder::TransportVelocity(100.0)
        );
        assert_eq!(
            disorder("cavity-100", &["particles.background_pressure=25.0"]),
            Disorder::TransportVelocity(25.0)
        );
        assert_eq!(
            disorder("cavity-100", &["particles.shifting=2.0"]),
            Disorder::Shifting(2.0)
        );
        assert_eq!(
            disorder("cavity-100", &["particles.transport_velocity=false"]),
            Disorder::None
        );
        // without the transport velocity p_b goes to the pressure gradient
        let shifted = parse(
            "cavity-100",
            &[
                "particles.shifting=2.0",
                "particles.background_pressure=5.0",
            ],
        )
        .unwrap();
        assert_eq!(
            (shifted.disorder, shifted.background_pressure),
            (Disorder::Shifting(2.0), 5.0)
        );
        assert_eq!(parse("cavity-100", &[]).unwrap().background_pressure, 0.0);
        // the density: summed with the transport velocity, by continuity otherwise unless asked
        let density = |name: &str, set: &[&str]| parse(name, set).unwrap().density;
        assert_eq!(density("cavity-100", &[]), Density::Summation);
        assert_eq!(
            density("cavity-100", &["particles.shifting=2.0"]),
            Density::Continuity
        );
        assert_eq!(
            density(
                "cavity-100",
                &["particles.shifting=2.0", "particles.density=\"summation\""]
            ),
            Density::Summation
        );
        assert_eq!(density("still-tank", &[]), Density::Continuity);
        assert_eq!(disorder("taylor-couette", &[]), Disorder::Shifting(2.0));
        assert_eq!(disorder("poiseuille", &[]), Disorder::None);
        assert_eq!(disorder("still-tank", &[]), Disorder::None);
        for (name, set, key) in [
            (
                "cavity-100",
                &[
                    "particles.shifting=2.0",
                    "particles.transport_velocity=true",
                ][..],
                "give one",
            ),
            (
                "still-tank",
                &["particles.background_pressure=5.0"],
                "particles.background_pressure",
            ),
            (
                "cavity-100",
                &[
                    "particles.transport_velocity=false",
                    "particles.pressure=\"edac\"",
                    "particles.background_pressure=5.0",
                ],
                "particles.background_pressure",
            ),
            (
                "cavity-100",
                &["particles.background_pressure=-1.0"],
                "particles.background_pressure",
            ),
            (
                "still-tank",
                &["particles.transport_velocity=true"],
                "particles.transport_velocity",
            ),
            (
                "still-tank",
                &["particles.density=\"summation\""],
                "particles.density",
            ),
            (
                "cavity-100",
                &["particles.density=\"continuity\""],
                "particles.density",
            ),
            (
                "cavity-100",
                &[
                    "particles.shifting=2.0",
                    "particles.density=\"summation\"",
                    "particles.density_diffusion=0.1",
                ],
                "particles.density_diffusion",
            ),
        ] {
            let e = parse(name, set).unwrap_err();
            assert!(matches!(e, Error::Input(_)));
            assert!(e.to_string().contains(key), "{name} {set:?}: {e}");
        }
    }

    #[test]
    fn region_emptiness_matches_the_lattice_without_building_it() {
        // Edges on a centre (0.05, 0.15...), between centres, outside the lattice's reach.
        let edges = [0.0, 0.05, 0.1, 0.149, 0.15, 0.151, 0.45, 0.5];
        for &lo in &edges {
            for &hi in edges.iter().filter(|&&hi| hi > lo) {
                let o = [Override::parse(&format!(
                    "region=[{{min = [{lo}, 0.0], max = [{hi}, 0.5]}}]"
                ))
                .unwrap()];
                let c = Case::parse(MINIMAL, "t.toml", &o);
                let built = match &c {
                    Ok(c) => crate::setup::lattice::material_lattice::<2>(c).len(),
                    Err(_) => 0,
                };
                assert_eq!(c.is_ok(), built > 0, "region x in [{lo}, {hi}]");
            }
        }
    }

    #[test]
    fn the_particle_limit_counts_boundary_layers() {
        let c = Case::parse(MINIMAL, "t.toml", &[]).unwrap();
        let padded = crate::setup::lattice::estimated_particles(&c);
        c.check_particle_limit(padded).unwrap();
        let e = c.check_particle_limit(padded - 1).unwrap_err().to_string();
        assert!(
            e.contains("up to 176 particles") && e.contains("limit of 175"),
            "{e}"
        );
    }

    #[test]
    fn edit_distance_counts_edits() {
        assert_eq!(edit_distance("dxx", "dx"), 1);
        assert_eq!(edit_distance("kernal", "kernel"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
    }
}
