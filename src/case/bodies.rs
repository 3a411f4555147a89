//! Contract v2 (docs/case-format.md): bodies, their walls, initial fields and
//! observers, as written (`Raw*`) and as validated. Parsed once here; the core sees only the
//! typed forms.

use std::path::Path;

use serde::Deserialize;

use crate::base::error::{Error, Result};
use crate::base::vector::cross;
use crate::expr::{Expr, NumberOrExpr};
use crate::geometry::{RawShape, Shape};

use super::{Material, SIDE_AXES, SIDE_NAMES, side_index};

/// `body.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawBodyKind {
    Fluid,
    Solid,
    Wall,
    Inflow,
    Outflow,
    Elastic,
    Rigid,
}

/// What a body is: the kinds built so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// Weakly compressible fluid (seed Eqs. 4-5).
    Fluid,
    /// Heat-conducting material (seed Eq. 3).
    Solid,
    /// Boundary particles of any shape: a no-slip or free-slip wall for the fluid, a
    /// Dirichlet, Neumann or insulated surface for heat.
    Wall,
    /// An open boundary's buffer where the velocity is prescribed (src/boundary/open.rs).
    Inflow,
    /// An open boundary's buffer where the pressure is prescribed (src/boundary/open.rs).
    Outflow,
    /// A hyperelastic solid in total Lagrangian SPH (src/structure/elastic.rs).
    Elastic,
    /// A body moved as one by gravity and the fluid (src/structure/rigid.rs): the fluid's
    /// wall, filled through, its particles moving with it.
    Rigid,
}

impl BodyKind {
    pub fn name(self) -> &'static str {
        match self {
            BodyKind::Fluid => "fluid",
            BodyKind::Solid => "solid",
            BodyKind::Wall => "wall",
            BodyKind::Inflow => "inflow",
            BodyKind::Outflow => "outflow",
            BodyKind::Elastic => "elastic",
            BodyKind::Rigid => "rigid",
        }
    }

    /// Fluid, solid and elastic bodies are material: filled inside the domain, evolved.
    pub fn is_material(self) -> bool {
        matches!(self, BodyKind::Fluid | BodyKind::Solid | BodyKind::Elastic)
    }

    /// Inflow and outflow bodies are open boundaries: buffers of boundary particles outside
    /// the domain.
    pub fn is_open(self) -> bool {
        matches!(self, BodyKind::Inflow | BodyKind::Outflow)
    }
}

/// A scalar (2D angular velocity) or a vector (3D).
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum ScalarOrVector {
    Scalar(f64),
    Vector(Vec<f64>),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub name: String,
    pub kind: RawBodyKind,
    pub material: Option<String>,
    pub shape: RawShape,
    #[serde(default)]
    pub container: bool,
    #[serde(default)]
    pub open: Vec<String>,
    #[serde(default)]
    pub slip: bool,
    pub velocity: Option<Vec<NumberOrExpr>>,
    pub angular_velocity: Option<ScalarOrVector>,
    pub center: Option<Vec<f64>>,
    #[serde(default)]
    pub moves: bool,
    pub temperature: Option<f64>,
    pub heat_flux: Option<f64>,
    /// Outflow: the prescribed pressure (Pa, default 0).
    pub pressure: Option<f64>,
    /// Outflow: whether the buffer lets the fluid's sound waves out.
    pub non_reflecting: Option<bool>,
    /// Elastic: the region whose particles are held in place.
    pub clamp: Option<RawShape>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    pub velocity: Option<Vec<NumberOrExpr>>,
    pub pressure: Option<NumberOrExpr>,
    pub temperature: Option<NumberOrExpr>,
    /// Default: true for a free-surface flow without `pressure`.
    pub hydrostatic: Option<bool>,
}

/// How a wall treats heat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Thermal {
    /// Dirichlet: the surface is held at this temperature.
    Temperature(f64),
    /// Neumann: W/m^2 into the material through the surface.
    HeatFlux(f64),
    /// No heat crosses.
    Insulated,
    /// A solid body's surface in a flow (conjugate heat transfer): no rule, its particles
    /// carry their own temperature and conduct into the fluid (src/physics/thermal.rs).
    Conducting,
}

/// What a wall body does at its surface.
#[derive(Debug, Clone)]
pub struct Wall {
    /// The shell just outside the shape (a tank), rather than the shape itself (an obstacle).
    pub container: bool,
    /// Container box faces left open, in `SIDE_NAMES` order.
    pub open: [bool; 6],
    /// Free-slip instead of no-slip.
    pub slip: bool,
    /// The translational surface velocity, one expression in t per component.
    pub velocity: Vec<Expr>,
    /// rad/s about `center`; 2D: the z component only.
    pub angular_velocity: [f64; 3],
    pub center: Vec<f64>,
    /// The wall's particles move with it (src/boundary/motion.rs); otherwise only its surface
    /// velocity does.
    pub moves: bool,
    pub thermal: Thermal,
}

impl Wall {
    /// What a solid body is to the fluid it touches (docs/case-format.md, Bodies in a flow): a
    /// no-slip obstacle at rest whose particles conduct heat.
    pub fn solid(dim: usize, shape: &Shape) -> Wall {
        let (lo, hi) = shape.bounds();
        Wall {
            container: false,
            open: [false; 6],
            slip: false,
            velocity: vec![Expr::parse("0", "velocity", &TIME_VARIABLE).expect("a number"); dim],
            angular_velocity: [0.0; 3],
            center: (0..dim).map(|k| 0.5 * (lo[k] + hi[k])).collect(),
            moves: false,
            thermal: Thermal::Conducting,
        }
    }

    /// What a rigid body is to the fluid (docs/case-format.md, Bodies in a flow): a no-slip
    /// wall whose particles move with the body (src/structure/rigid.rs sets their places and
    /// velocities), taking no part in the heat.
    pub fn rigid(dim: usize, shape: &Shape) -> Wall {
        Wall {
            moves: true,
            thermal: Thermal::Insulated,
            ..Wall::solid(dim, shape)
        }
    }

    /// What an elastic body in a flow is to the fluid (fluid-structure interaction): a
    /// no-slip wall whose particles its own stepper moves (src/structure/elastic.rs; the
    /// fluid's wall motion leaves them alone), taking no part in the heat.
    pub fn elastic(dim: usize, shape: &Shape) -> Wall {
        Wall {
            thermal: Thermal::Insulated,
            ..Wall::solid(dim, shape)
        }
    }

    /// The surface velocity at x and time t: v(t) + omega x (x - c).
    pub fn velocity_at<const D: usize>(&self, x: &[f64; D], t: f64) -> [f64; D] {
        let spin = self.spin(x);
        std::array::from_fn(|k| self.velocity[k].eval(&[t]) + spin[k])
    }

    /// The surface acceleration at x and time t: dv/dt + omega x (omega x (x - c)) (Adami, Hu &
    /// Adams 2012 need it in the wall pressure). dv/dt by a central difference of the
    /// expressions (exact for the constant and linear ones).
    pub fn acceleration_at<const D: usize>(&self, x: &[f64; D], t: f64) -> [f64; D] {
        let step = 1e-6 * (1.0 + t.abs());
        let w = &self.angular_velocity;
        let spin = self.spin(x);
        let spin3 = [spin[0], spin[1], if D == 3 { spin[2] } else { 0.0 }];
        let centripetal = cross(w, &spin3);
        std::array::from_fn(|k| {
            let e = &self.velocity[k];
            let rate = if e.is_constant() {
                0.0
            } else {
                (e.eval(&[t + step]) - e.eval(&[t - step])) / (2.0 * step)
            };
            rate + centripetal[k]
        })
    }

    /// omega x (x - c).
    fn spin<const D: usize>(&self, x: &[f64; D]) -> [f64; D] {
        let r = [
            x[0] - self.center[0],
            x[1] - self.center[1],
            if D == 3 { x[2] - self.center[2] } else { 0.0 },
        ];
        let s = cross(&self.angular_velocity, &r);
        std::array::from_fn(|k| s[k])
    }

    /// Whether the wall moves at all (any velocity or spin).
    pub fn is_moving(&self) -> bool {
        self.angular_velocity.iter().any(|w| *w != 0.0)
            || self
                .velocity
                .iter()
                .any(|e| !e.is_constant() || e.eval(&[0.0]) != 0.0)
    }
}

/// A validated body.
#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    pub kind: BodyKind,
    pub material: Material,
    pub shape: Shape,
    /// Wall bodies, and solid bodies in a flow (`Wall::solid`).
    pub wall: Option<Wall>,
    /// Inflow and outflow bodies only: what the buffer prescribes. Where the buffer lies
    /// (its side of the domain) is found once the domain is known (`Case::open`).
    pub open: Option<OpenFlow>,
    /// Outflow bodies only: the buffer lets sound waves out (a characteristic condition,
    /// src/boundary/open.rs) instead of holding its pressure exactly.
    pub non_reflecting: bool,
    /// Elastic bodies: the region whose particles are held in place.
    pub clamp: Option<Shape>,
}

impl Body {
    /// A solid body in a flow: the fluid's wall, whose particles carry a temperature and
    /// conduct (`Wall::solid`).
    pub fn is_solid_in_flow(&self) -> bool {
        self.wall
            .as_ref()
            .is_some_and(|w| w.thermal == Thermal::Conducting)
    }

    /// A wall filled through, not only to the kernel's reach behind its surface: a solid in a
    /// flow (its particles conduct) and a rigid body (its particles are its mass).
    pub fn is_filled_through(&self) -> bool {
        self.is_solid_in_flow()
            || self.kind == BodyKind::Rigid
            || (self.kind == BodyKind::Elastic && self.wall.is_some())
    }
}

/// Where an open boundary's buffer lies: a box outside one side of the domain, touching it
/// (checked by `check_buffers`).
#[derive(Debug, Clone, PartialEq)]
pub struct Buffer {
    /// The inflow or outflow body (index into `Case::bodies`).
    pub body: usize,
    /// The axis of the side the buffer lies across, and whether it is the high side.
    pub axis: usize,
    pub high: bool,
    /// The coordinate of the domain's side along `axis`: the buffer's inner face.
    pub face: f64,
    /// Lattice layers the buffer holds along `axis`, and its thickness `layers * dx`.
    pub layers: usize,
    pub thickness: f64,
    /// Whether it lets sound waves out (`Body::non_reflecting`).
    pub non_reflecting: bool,
}

impl Buffer {
    /// The inward normal's sign along `axis`: +1 for a buffer below the domain's low side.
    pub fn inward(&self) -> f64 {
        if self.high { -1.0 } else { 1.0 }
    }

    /// How far x lies inside the domain past the inner face (negative in the buffer).
    pub fn inside(&self, x: &[f64]) -> f64 {
        self.inward() * (x[self.axis] - self.face)
    }
}

/// Validates where the open boundaries' buffers lie against the domain `[lo, hi]`: a box
/// outside exactly one side, a side that is not periodic, touching it, and at least
/// `layers` lattice layers of `dx` thick.
pub fn check_buffers(
    bodies: &[Body],
    lo: &[f64],
    hi: &[f64],
    periodic: &[bool],
    dx: f64,
    layers: usize,
) -> Result<Vec<Buffer>> {
    let mut buffers = Vec::new();
    let dim = lo.len();
    for (i, b) in bodies.iter().enumerate() {
        if !b.kind.is_open() {
            continue;
        }
        let label = format!("body[{i}] (`{}`, kind = \"{}\")", b.name, b.kind.name());
        let Shape::Box { min, max } = &b.shape else {
            return Err(Error::input(format!(
                "{label}: shape: an open boundary's buffer is a box (type = \"box\") outside one side of the domain"
            )));
        };
        let tol = 1e-6 * dx;
        let mut sides = Vec::new();
        for k in 0..dim {
            if max[k] <= lo[k] + tol {
                sides.push((k, false));
            } else if min[k] >= hi[k] - tol {
                sides.push((k, true));
            }
        }
        let names = |k: usize, high: bool| SIDE_NAMES[2 * k + high as usize];
        let [(axis, high)] = sides[..] else {
            let where_ = if sides.is_empty() {
                "it overlaps the domain".to_string()
            } else {
                let s: Vec<&str> = sides.iter().map(|&(k, h)| names(k, h)).collect();
                format!("it lies beyond the {} sides at once", s.join(" and "))
            };
            return Err(Error::input(format!(
                "{label}: shape [{min:?}, {max:?}]: a buffer must lie outside exactly one side of the domain [{lo:?}, {hi:?}]; {where_}"
            )));
        };
        let side = names(axis, high);
        if periodic[axis] {
            return Err(Error::input(format!(
                "{label}: the buffer lies across boundary.{side}, which is periodic: an open boundary needs a side that is not"
            )));
        }
        let (face, far) = if high {
            (hi[axis], max[axis])
        } else {
            (lo[axis], min[axis])
        };
        let near = if high { min[axis] } else { max[axis] };
        if (near - face).abs() > tol {
            return Err(Error::input(format!(
                "{label}: shape: the buffer's inner face ({near}) must touch the domain's {side} side ({face})"
            )));
        }
        let have = ((far - face).abs() / dx + 1e-6).floor() as usize;
        if have < layers {
            return Err(Error::input(format!(
                "{label}: shape: the buffer is {} thick, {have} lattice layers of particles.dx = {dx}: the kernel support needs at least {layers} (particles.boundary_layers), {}",
                (far - face).abs(),
                layers as f64 * dx
            )));
        }
        buffers.push(Buffer {
            body: i,
            axis,
            high,
            face,
            layers: have,
            thickness: have as f64 * dx,
            non_reflecting: b.non_reflecting,
        });
    }
    Ok(buffers)
}

/// `body.non_reflecting` when an outflow does not give it.
pub const NON_REFLECTING_DEFAULT: bool = false;

/// What an open boundary's buffer prescribes.
#[derive(Debug, Clone)]
pub enum OpenFlow {
    /// Inflow: the velocity, one expression in x, y, z, t per component.
    Velocity(Vec<Expr>),
    /// Outflow: the pressure.
    Pressure(f64),
}

/// Initial fields; `None` keeps the defaults (rest, rho0, the material's temperature).
#[derive(Debug, Clone, Default)]
pub struct Initial {
    pub velocity: Option<Vec<Expr>>,
    pub pressure: Option<Expr>,
    pub temperature: Option<Expr>,
    /// Fluid under gravity: each fluid body starts at p = rho0 |g| (s - z), z the height along
    /// -g and s its highest particle's + dx/2 (contract v2).
    pub hydrostatic: bool,
}

/// The variables of initial-field expressions.
pub const SPACE_VARIABLES: [&str; 4] = ["x", "y", "z", "t"];
/// The variable of wall velocity expressions.
pub const TIME_VARIABLE: [&str; 1] = ["t"];

/// The dimension a shape is written in (a case without `[domain]` takes it from its first
/// body), None where it cannot tell.
pub fn shape_dim(raw: &RawShape) -> Option<usize> {
    match raw {
        RawShape::Box { min, .. } => Some(min.len()),
        RawShape::Circle { .. } | RawShape::Polygon { .. } => Some(2),
        RawShape::Sphere { .. } | RawShape::Cylinder { .. } | RawShape::Mesh { .. } => Some(3),
        RawShape::Union { of } | RawShape::Intersection { of } | RawShape::Difference { of } => {
            of.first().and_then(shape_dim)
        }
    }
}

/// Resolves a body's `material` name for its kind; the label names the body in messages.
pub type MaterialOf<'a> = dyn Fn(Option<&str>, BodyKind, &str) -> Result<Material> + 'a;

/// Validates the raw bodies: names, kinds, materials, shapes, wall keys. `materials` resolves
/// `body.material`; `default_material` is `[material]`; `base_dir` is where STL paths start.
pub fn check_bodies(
    raw: &[RawBody],
    dim: usize,
    materials: &MaterialOf,
    base_dir: &Path,
) -> Result<Vec<Body>> {
    let mut bodies: Vec<Body> = Vec::with_capacity(raw.len());
    for (i, b) in raw.iter().enumerate() {
        let name = b.name.trim().to_string();
        if name.is_empty() || name.contains(',') || name.contains('"') {
            return Err(Error::input(format!(
                "body[{i}].name = {:?}: expected a non-empty name without commas or quotes (it is the `body` column of final.csv)",
                b.name
            )));
        }
        if let Some(other) = bodies.iter().find(|o| o.name == name) {
            return Err(Error::input(format!(
                "body[{i}].name = \"{}\": two bodies have this name; names must be unique",
                other.name
            )));
        }
        let label = format!("body `{name}`");
        let kind = match b.kind {
            RawBodyKind::Fluid => BodyKind::Fluid,
            RawBodyKind::Solid => BodyKind::Solid,
            RawBodyKind::Wall => BodyKind::Wall,
            RawBodyKind::Inflow => BodyKind::Inflow,
            RawBodyKind::Outflow => BodyKind::Outflow,
            RawBodyKind::Elastic => BodyKind::Elastic,
            RawBodyKind::Rigid => BodyKind::Rigid,
        };
        let shape = b.shape.build(dim, base_dir, &label)?;
        let material = materials(b.material.as_deref(), kind, &label)?;
        let open = match kind {
            BodyKind::Inflow => {
                if b.pressure.is_some() {
                    return Err(Error::input(format!(
                        "{label}: `pressure` is an outflow key; an inflow prescribes `velocity`"
                    )));
                }
                let Some(v) = &b.velocity else {
                    return Err(Error::input(format!(
                        "{label}: kind = \"inflow\" needs `velocity`, {dim} expressions in x, y, z, t"
                    )));
                };
                if v.len() != dim {
                    return Err(Error::input(format!(
                        "{label}: velocity has {} components: expected {dim}",
                        v.len()
                    )));
                }
                let velocity = v
                    .iter()
                    .enumerate()
                    .map(|(k, e)| e.compile(&format!("{label}: velocity[{k}]"), &SPACE_VARIABLES))
                    .collect::<Result<Vec<_>>>()?;
                Some(OpenFlow::Velocity(velocity))
            }
            BodyKind::Outflow => {
                if b.velocity.is_some() {
                    return Err(Error::input(format!(
                        "{label}: `velocity` is an inflow key; an outflow prescribes `pressure` (its velocity comes from the fluid)"
                    )));
                }
                let p = b.pressure.unwrap_or(0.0);
                super::values::finite(&format!("{label}: pressure"), p)?;
                Some(OpenFlow::Pressure(p))
            }
            _ => {
                if b.pressure.is_some() {
                    return Err(Error::input(format!(
                        "{label}: `pressure` is an outflow key; kind = \"{}\" does not take it",
                        kind.name()
                    )));
                }
                None
            }
        };
        let wall = if kind == BodyKind::Wall {
            Some(check_wall(b, dim, &shape, &label)?)
        } else {
            let wall_only = [
                ("container", b.container),
                ("open", !b.open.is_empty()),
                ("slip", b.slip),
                ("velocity", b.velocity.is_some() && !kind.is_open()),
                ("angular_velocity", b.angular_velocity.is_some()),
                ("center", b.center.is_some()),
                ("moves", b.moves),
                ("temperature", b.temperature.is_some()),
                ("heat_flux", b.heat_flux.is_some()),
            ];
            if let Some((key, _)) = wall_only.iter().find(|(_, given)| *given) {
                return Err(Error::input(format!(
                    "{label}: `{key}` is a wall key; kind = \"{}\" does not take it",
                    kind.name()
                )));
            }
            None
        };
        let clamp = match (&b.clamp, kind) {
            (None, _) => None,
            (Some(c), BodyKind::Elastic) => {
                Some(c.build(dim, base_dir, &format!("{label}: clamp"))?)
            }
            (Some(_), _) => {
                return Err(Error::input(format!(
                    "{label}: `clamp` holds particles of an elastic body; kind = \"{}\" does not take it",
                    kind.name()
                )));
            }
        };
        let non_reflecting = match (b.non_reflecting, kind) {
            (Some(given), BodyKind::Outflow) => given,
            (None, BodyKind::Outflow) => NON_REFLECTING_DEFAULT,
            (Some(_), _) => {
                return Err(Error::input(format!(
                    "{label}: `non_reflecting` is an outflow key; kind = \"{}\" does not take it",
                    kind.name()
                )));
            }
            (None, _) => false,
        };
        bodies.push(Body {
            name,
            kind,
            material,
            shape,
            wall,
            open,
            non_reflecting,
            clamp,
        });
    }
    Ok(bodies)
}

fn check_wall(b: &RawBody, dim: usize, shape: &Shape, label: &str) -> Result<Wall> {
    let mut open = [false; 6];
    for face in &b.open {
        let Some(s) = side_index(face, dim) else {
            return Err(Error::input(format!(
                "{label}: open = [.. \"{face}\" ..]: expected faces among {} (or {})",
                SIDE_NAMES[..2 * dim].join(", "),
                SIDE_AXES[..2 * dim].join(", ")
            )));
        };
        open[s] = true;
    }
    if open.iter().any(|o| *o) && !(b.container && matches!(shape, Shape::Box { .. })) {
        return Err(Error::input(format!(
            "{label}: `open` faces are for a container box only (container = true, shape type \"box\")"
        )));
    }
    let velocity = match &b.velocity {
        None => vec![Expr::parse("0", "velocity", &TIME_VARIABLE)?; dim],
        Some(v) => {
            if v.len() != dim {
                return Err(Error::input(format!(
                    "{label}: velocity has {} components: expected {dim}",
                    v.len()
                )));
            }
            v.iter()
                .enumerate()
                .map(|(k, e)| e.compile(&format!("{label}: velocity[{k}]"), &TIME_VARIABLE))
                .collect::<Result<Vec<_>>>()?
        }
    };
    let angular_velocity = match (&b.angular_velocity, dim) {
        (None, _) => [0.0; 3],
        (Some(ScalarOrVector::Scalar(w)), 2) => [0.0, 0.0, *w],
        (Some(ScalarOrVector::Vector(w)), 3) if w.len() == 3 => [w[0], w[1], w[2]],
        (Some(_), 2) => {
            return Err(Error::input(format!(
                "{label}: angular_velocity in 2D is one number (rad/s, counter-clockwise positive)"
            )));
        }
        (Some(_), _) => {
            return Err(Error::input(format!(
                "{label}: angular_velocity in 3D is a vector of 3 components (rad/s)"
            )));
        }
    };
    if angular_velocity.iter().any(|w| !w.is_finite()) {
        return Err(Error::input(format!(
            "{label}: angular_velocity must be finite"
        )));
    }
    let center = match &b.center {
        Some(c) => super::values::check_vector(c, dim, &format!("{label}: center"))?,
        None => {
            let (lo, hi) = shape.bounds();
            (0..dim).map(|k| 0.5 * (lo[k] + hi[k])).collect()
        }
    };
    let thermal = match (b.temperature, b.heat_flux) {
        (Some(_), Some(_)) => {
            return Err(Error::input(format!(
                "{label}: give `temperature` (Dirichlet) or `heat_flux` (Neumann), not both"
            )));
        }
        (Some(t), None) => {
            super::values::finite(&format!("{label}: temperature"), t)?;
            Thermal::Temperature(t)
        }
        (None, Some(q)) => {
            super::values::finite(&format!("{label}: heat_flux"), q)?;
            Thermal::HeatFlux(q)
        }
        (None, None) => Thermal::Insulated,
    };
    Ok(Wall {
        container: b.container,
        open,
        slip: b.slip,
        velocity,
        angular_velocity,
        center,
        moves: b.moves,
        thermal,
    })
}

/// Validates `[initial]`; `gravity` is `forces.gravity` (zero when not given) and
/// `free_surface` whether the case is a free-surface flow (`Case::free_surface`), where the
/// hydrostatic start is the default.
pub fn check_initial(
    raw: &RawInitial,
    dim: usize,
    gravity: &[f64],
    free_surface: bool,
) -> Result<Initial> {
    let hydrostatic = raw
        .hydrostatic
        .unwrap_or(free_surface && raw.pressure.is_none());
    if hydrostatic && raw.pressure.is_some() {
        return Err(Error::input(
            "initial.hydrostatic = true and initial.pressure both set the pressure: give one",
        ));
    }
    if hydrostatic && gravity.iter().all(|&g| g == 0.0) {
        return Err(Error::input(
            "initial.hydrostatic = true needs forces.gravity: the hydrostatic pressure is rho0 |g| (s - z)",
        ));
    }
    let variables = &SPACE_VARIABLES[..];
    let velocity = match &raw.velocity {
        None => None,
        Some(v) if v.len() != dim => {
            return Err(Error::input(format!(
                "initial.velocity has {} components: expected {dim}",
                v.len()
            )));
        }
        Some(v) => Some(
            v.iter()
                .enumerate()
                .map(|(k, e)| e.compile(&format!("initial.velocity[{k}]"), variables))
                .collect::<Result<Vec<_>>>()?,
        ),
    };
    let compile = |e: &Option<NumberOrExpr>, key: &str| -> Result<Option<Expr>> {
        e.as_ref().map(|e| e.compile(key, variables)).transpose()
    };
    Ok(Initial {
        velocity,
        pressure: compile(&raw.pressure, "initial.pressure")?,
        temperature: compile(&raw.temperature, "initial.temperature")?,
        hydrostatic,
    })
}
