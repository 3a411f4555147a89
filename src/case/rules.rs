//! The value rules of a case (docs/case-format.md): the raw TOML tables, read by serde into
//! src/case/schema.rs and src/case/bodies.rs, are checked here once into a typed `Case`, in
//! the order of the file's sections; the first broken rule is the error, naming its key.

use std::path::{Path, PathBuf};

use super::bodies::{self, Body, BodyKind};
use super::elastic;
use super::fluid::{check_density, check_disorder, check_pressure};
use super::observers::{self, ObserverKind};
use super::schema::{
    self, DensityDiffusionModel, Integrator, Physics, RawBox, RawCase, RawMaterial, Scheme,
    TimeMethod, ViscousLaplacian,
};
use super::sides::check_sides;
use super::values::{check_vector, finite, non_negative, positive};
use super::{
    Aabb, Case, CaseSource, Disorder, Material, OutputControl, Pressure, SIDE_NAMES, Side,
    TimeControl,
};
use crate::base::error::{Error, Result};
use crate::kernel::{Kernel, KernelKind};

/// Every rule, in order (module doc).
pub(super) fn case_from_raw(raw: RawCase, base_dir: &Path) -> Result<Case> {
    let name = check_name(&raw.name)?;
    // Contract v2: a case with [[body]] tables.
    let with_bodies = !raw.body.is_empty();
    let dim = case_dim(&raw)?;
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
    let (kernel, h) = check_kernel(p, free_surface)?;
    let support = kernel.support_factor() * h;
    let bodies = case_bodies(&raw, dim, physics, base_dir)?;
    let material = leading_material(&raw, &bodies, physics, with_bodies)?;
    let bodies = give_walls(bodies, physics, dim, &material)?;
    let open = bodies.iter().any(|b| b.kind.is_open());
    check_carried_temperature(&raw, physics, &material, with_bodies, open)?;
    let domain = case_domain(&raw, &bodies, dim, with_bodies, open)?;
    let sides = check_sides(&raw, dim, physics, with_bodies)?;
    let boundary_layers = check_lattice(p, &domain, &sides, support, with_bodies)?;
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
    let numerics = check_numerics(p, dim, physics, &material, free_surface)?;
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
    check_moving_bodies(&bodies, p, physics, pressure, disorder)?;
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
    if physics == Physics::Elastic && (initial.pressure.is_some() || initial.temperature.is_some())
    {
        return Err(Error::input(
            "[initial]: an elastic case takes initial.velocity only (its stress follows from the deformation, and it carries no temperature)",
        ));
    }
    let observers = case_observers(
        &raw,
        dim,
        physics,
        &bodies,
        &domain,
        &material,
        free_surface,
    )?;
    let time = check_time(&raw.time, physics, free_surface)?;
    let output = check_output(&raw.output, &name)?;
    let regions = check_regions(&raw, dim, &domain)?;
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
        density_diffusion: numerics.density_diffusion,
        density_diffusion_model: numerics.density_diffusion_model,
        artificial_viscosity: numerics.artificial_viscosity,
        wall_repulsion: numerics.wall_repulsion,
        max_lost: numerics.max_lost,
        hourglass: numerics.hourglass,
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

/// `name`: it names the output folder.
fn check_name(given: &str) -> Result<String> {
    let name = given.trim().to_string();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
    {
        return Err(Error::input(format!(
            "name = {:?}: expected a non-empty name of letters, digits, '-', '_' or '.' (it names the output folder)",
            given
        )));
    }
    Ok(name)
}

/// 2 or 3: from `[domain]`, or (contract v2) the first body's shape.
fn case_dim(raw: &RawCase) -> Result<usize> {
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
    Ok(dim)
}

/// The kernel and h: the quintic under a free surface (comment below), the cubic otherwise.
fn check_kernel(p: &schema::RawParticles, free_surface: bool) -> Result<(KernelKind, f64)> {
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
    Ok((kernel, h))
}

/// Contract v2: the bodies with their materials (`material = "<name>"` or `[material]`).
fn case_bodies(raw: &RawCase, dim: usize, physics: Physics, base_dir: &Path) -> Result<Vec<Body>> {
    let with_bodies = !raw.body.is_empty();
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
                None => check_material(&raw.material, body_physics, &format!("{label}: material")),
                Some(n) => match raw.materials.get(n) {
                    Some(m) => check_material(m, body_physics, &format!("materials.{n}")),
                    None => {
                        let known: Vec<&str> = raw.materials.keys().map(|k| k.as_str()).collect();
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
    Ok(bodies)
}

/// The material that sets the equation of state (comment below).
fn leading_material(
    raw: &RawCase,
    bodies: &[Body],
    physics: Physics,
    with_bodies: bool,
) -> Result<Material> {
    // The material that sets the equation of state: the first fluid body's in a flow, the
    // first solid's in a heat case (v1: `[material]`). Heat conducts between materials
    // (src/physics/heat.rs, src/physics/thermal.rs); the fluids of a flow share one.
    let leads = |b: &Body| match physics {
        Physics::Fluid => b.kind == BodyKind::Fluid,
        Physics::Heat | Physics::Elastic => b.kind.is_material(),
    };
    Ok(match bodies.iter().find(|b| leads(b)) {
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
    })
}

/// The walls that bodies in a flow are to the fluid: a solid, a rigid body, an elastic one.
fn give_walls(
    bodies: Vec<Body>,
    physics: Physics,
    dim: usize,
    material: &Material,
) -> Result<Vec<Body>> {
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
    // wall that moves with it (docs/case-format.md, Bodies in a flow).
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
    Ok(bodies)
}

/// A fluid that carries a temperature: what it needs.
fn check_carried_temperature(
    raw: &RawCase,
    physics: Physics,
    material: &Material,
    with_bodies: bool,
    open: bool,
) -> Result<()> {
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
    Ok(())
}

/// The domain: `[domain]`, or the bodies' bounds (the fluid's alone with open boundaries).
fn case_domain(
    raw: &RawCase,
    bodies: &[Body],
    dim: usize,
    with_bodies: bool,
    open: bool,
) -> Result<Aabb> {
    Ok(match (&raw.domain, with_bodies) {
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
        (None, true) => bodies_bounds(bodies, dim),
        (None, false) => unreachable!("checked above"),
    })
}

/// The lattice fits the domain's periodic axes and the kernel: the boundary layers.
fn check_lattice(
    p: &schema::RawParticles,
    domain: &Aabb,
    sides: &[Side],
    support: f64,
    with_bodies: bool,
) -> Result<usize> {
    let dim = domain.min.len();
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
    Ok(boundary_layers)
}

/// The numerical keys of a fluid whose defaults follow the free surface, and the elastic
/// hourglass control.
fn check_numerics(
    p: &schema::RawParticles,
    dim: usize,
    physics: Physics,
    material: &Material,
    free_surface: bool,
) -> Result<Numerics> {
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
    Ok(Numerics {
        density_diffusion,
        density_diffusion_model,
        artificial_viscosity,
        max_lost,
        wall_repulsion,
        hourglass,
    })
}

/// `check_numerics`'s values.
struct Numerics {
    density_diffusion: f64,
    density_diffusion_model: DensityDiffusionModel,
    artificial_viscosity: f64,
    max_lost: f64,
    wall_repulsion: f64,
    hourglass: f64,
}

/// A rigid or elastic body in a flow takes the plain SPH pair terms' force (comment below).
fn check_moving_bodies(
    bodies: &[Body],
    p: &schema::RawParticles,
    physics: Physics,
    pressure: Pressure,
    disorder: Disorder,
) -> Result<()> {
    if let Some(moved) = bodies.iter().find(|b| {
        b.kind == BodyKind::Rigid || (b.kind == BodyKind::Elastic && physics == Physics::Fluid)
    }) {
        // The fluid's force on it is what the pair terms exchange with its particles
        // (src/solver/ `rigid_reactions`): the symmetric pressure gradient and the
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
    Ok(())
}

/// The observers, checked against the physics, with their default quantities.
fn case_observers(
    raw: &RawCase,
    dim: usize,
    physics: Physics,
    bodies: &[Body],
    domain: &Aabb,
    material: &Material,
    free_surface: bool,
) -> Result<Vec<observers::Observer>> {
    let mut observers =
        observers::check_observers(&raw.observer, dim, bodies, &domain.min, &domain.max)?;
    for o in &observers {
        let fluid_only = matches!(
            o.kind,
            ObserverKind::Front { .. } | ObserverKind::Height { .. }
        );
        let elastic_only = matches!(o.kind, ObserverKind::Displacement { rigid: false, .. });
        if physics == Physics::Elastic && !elastic_only && !matches!(o.kind, ObserverKind::Energy) {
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
    Ok(observers)
}

/// `[time]`.
fn check_time(t: &schema::RawTime, physics: Physics, free_surface: bool) -> Result<TimeControl> {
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
    if t.integrator != Integrator::Auto && physics != Physics::Fluid {
        return Err(Error::input(format!(
            "time.integrator: the fluid's step; physics = \"{}\" has its own",
            physics.name()
        )));
    }
    Ok(TimeControl {
        end: t.end,
        integrator: t.integrator,
        adaptive,
        cfl: t.cfl,
        fixed_dt: (t.dt > 0.0).then_some(t.dt),
        steady_tolerance: (t.steady_tolerance > 0.0).then_some(t.steady_tolerance),
        method: t.method,
        solver_tolerance: t.solver_tolerance,
    })
}

/// `[output]`.
fn check_output(o: &schema::RawOutput, name: &str) -> Result<OutputControl> {
    non_negative("output.interval", o.interval)?;
    non_negative("output.checkpoint_interval", o.checkpoint_interval)?;
    Ok(OutputControl {
        dir: PathBuf::from(o.dir.clone().unwrap_or_else(|| format!("out/{name}"))),
        interval: o.interval,
        vtk: o.vtk,
        plots: o.plots,
        checkpoint_interval: (o.checkpoint_interval > 0.0).then_some(o.checkpoint_interval),
    })
}

/// `[[region]]`: boxes inside the domain.
fn check_regions(raw: &RawCase, dim: usize, domain: &Aabb) -> Result<Vec<Aabb>> {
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
    Ok(regions)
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
        Some(super::elastic::ElasticMaterial {
            density: m.density,
            youngs_modulus: e,
            poisson_ratio: nu,
            constitutive: match m.constitutive {
                schema::RawConstitutive::NeoHookean => super::elastic::Constitutive::NeoHookean,
                schema::RawConstitutive::SaintVenantKirchhoff => {
                    super::elastic::Constitutive::SaintVenantKirchhoff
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
