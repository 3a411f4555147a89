//! Exact solutions of the seed's validation problems (docs/equations.md §8), with their
//! parameters taken from the case's own keys.

use std::f64::consts::PI;

use super::Benchmark;
use crate::case::{BodyKind, Case, Physics, Side, Solution, Thermal, Wall};
use crate::geometry::Shape;
use crate::output::csv::{self, ProfilePoint};
use crate::output::summary::{ErrorReport, ProfileError};
use crate::output::{plot, write_atomic};
use crate::run::{Evaluation, Finish, Report, RunRecord};
use crate::store::particles::{Kind, Particles};

/// An exact solution u(x, t) bound to a case's geometry and material.
#[derive(Debug, Clone)]
pub enum ExactSolution {
    /// a x b plate, T = T0 on the bottom side and 0 on the others, steady.
    Plate {
        a: f64,
        b: f64,
        t0: f64,
        terms: usize,
    },
    /// a x b plate with uniform source Q, conductivity k, T = 0 on all sides, steady.
    HeatSource {
        a: f64,
        b: f64,
        q: f64,
        k: f64,
        terms: usize,
    },
    /// Channel of width l, body force f along x, kinematic viscosity nu, from rest.
    Poiseuille {
        l: f64,
        f: f64,
        nu: f64,
        terms: usize,
    },
    /// Channel of width l, top wall at v0, from rest.
    Couette {
        l: f64,
        v0: f64,
        nu: f64,
        terms: usize,
    },
    /// A disc (2D) or ball (3D) of radius r with source q, conductivity k, wall at t_w, steady:
    /// T = T_w + q (r^2 - |x - c|^2) / (2 D k) (D = 2: Q (R^2 - r^2) / (4 k)).
    Disc {
        center: Vec<f64>,
        r: f64,
        t_w: f64,
        q: f64,
        k: f64,
    },
    /// An annulus r1 < r < r2 at t1 and t2, steady: T = T1 + (T2 - T1) ln(r / r1) / ln(r2 / r1).
    Annulus {
        center: Vec<f64>,
        r1: f64,
        r2: f64,
        t1: f64,
        t2: f64,
    },
    /// Slabs in series along x (local), `layers` in order, between walls at t_left and
    /// t_right, steady: T is linear in each slab and the flux q = (t_left - t_right) /
    /// sum (x1 - x0) / k is the same through all.
    Slabs {
        layers: Vec<Layer>,
        t_left: f64,
        t_right: f64,
    },
    /// Two half-spaces meeting at x = `at` (local), at t1 (left) and t2 (right) at t = 0:
    /// T = T_c + (t1 - T_c) erf(-(x - at) / (2 sqrt(a1 t))) on the left, T_c + (t2 - T_c)
    /// erf((x - at) / (2 sqrt(a2 t))) on the right, with the contact temperature T_c =
    /// (e1 t1 + e2 t2) / (e1 + e2), e = sqrt(k rho c) each side's effusivity (Carslaw & Jaeger
    /// 1959, §2.15). Exact while the heat has not reached the far ends.
    Contact {
        at: f64,
        left: Layer,
        right: Layer,
        t1: f64,
        t2: f64,
    },
    /// Inner cylinder r1 at angular speed w1, outer r2 at rest, steady: u_theta = A r + B / r.
    TaylorCouette {
        center: Vec<f64>,
        r1: f64,
        r2: f64,
        w1: f64,
    },
    /// A pipe of radius r around the line through `center` along `axis`, force f along the axis,
    /// steady: u = f (R^2 - r^2) / (4 nu).
    Pipe {
        center: Vec<f64>,
        axis: Vec<f64>,
        r: f64,
        f: f64,
        nu: f64,
    },
}

/// A solid slab of an exact solution: x0 < x < x1 (local), its conductivity and diffusivity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    pub x0: f64,
    pub x1: f64,
    pub k: f64,
    pub diffusivity: f64,
}

impl Layer {
    /// The effusivity sqrt(k rho c) = k / sqrt(alpha).
    fn effusivity(&self) -> f64 {
        self.k / self.diffusivity.sqrt()
    }
}

/// Where two materials meet in an exact solution: the plane x = `at` (local), the
/// conductivities on its two sides and the exact temperature there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface {
    pub at: f64,
    pub k_left: f64,
    pub k_right: f64,
    pub temperature: f64,
}

/// The material bodies of a case (solids, and fluids that conduct) as slabs along x in order,
/// each a box spanning the domain across; `Err` says what is not.
fn slabs(case: &Case) -> Result<Vec<Layer>, String> {
    let mut layers = Vec::new();
    for b in case.bodies.iter().filter(|b| b.kind.is_material()) {
        let Shape::Box { min, max } = &b.shape else {
            return Err(format!(
                "needs every material body a box; `{}` is not",
                b.name
            ));
        };
        let across = (1..case.dim)
            .all(|k| min[k] <= case.domain.min[k] + 1e-9 && max[k] >= case.domain.max[k] - 1e-9);
        if !across {
            return Err(format!(
                "needs every material body to span the domain across x; `{}` does not",
                b.name
            ));
        }
        if b.material.heat_source != 0.0 {
            return Err(format!(
                "has no heat source; set body `{}`'s heat_source to 0",
                b.name
            ));
        }
        layers.push(Layer {
            x0: min[0] - case.domain.min[0],
            x1: max[0] - case.domain.min[0],
            k: b.material.conductivity,
            diffusivity: b.material.diffusivity(),
        });
    }
    layers.sort_by(|a, b| a.x0.total_cmp(&b.x0));
    if layers
        .windows(2)
        .any(|w| (w[1].x0 - w[0].x1).abs() > 1e-9 * case.dx)
    {
        return Err("needs the material bodies to touch along x, without gaps or overlaps".into());
    }
    if layers.is_empty() {
        return Err("needs material bodies".into());
    }
    Ok(layers)
}

/// The temperature of the wall body at one end of the slabs: left of x0 (`left`) or right of x1.
fn end_wall(case: &Case, x: f64, left: bool) -> Result<f64, String> {
    let side = if left { "left" } else { "right" };
    let x = x + case.domain.min[0];
    case.bodies
        .iter()
        .filter(|b| b.kind == BodyKind::Wall)
        .filter_map(|b| b.wall.as_ref().map(|w| (b, w)))
        .find(|(b, _)| {
            let (lo, hi) = b.shape.bounds();
            if left {
                hi[0] <= x + 1e-9 * case.dx
            } else {
                lo[0] >= x - 1e-9 * case.dx
            }
        })
        .ok_or(format!("needs a wall at the {side} end of the slabs"))
        .and_then(|(_, w)| match w.thermal {
            Thermal::Temperature(t) => Ok(t),
            _ => Err(format!(
                "needs the wall at the {side} end at a `temperature`"
            )),
        })
}

/// The ball (circle or sphere) a wall body's shape is, with the wall.
fn ball(case: &Case, container: bool) -> Option<(&Wall, &Vec<f64>, f64)> {
    case.bodies.iter().find_map(|b| match (&b.shape, &b.wall) {
        (Shape::Ball { center, radius }, Some(w)) if w.container == container => {
            Some((w, center, *radius))
        }
        _ => None,
    })
}

/// The wall temperature a solution needs.
fn dirichlet(wall: &Wall) -> Result<f64, String> {
    match wall.thermal {
        Thermal::Temperature(t) => Ok(t),
        _ => Err("needs its circular walls at a `temperature`".to_string()),
    }
}

/// The inner (obstacle) and outer (container) circular walls of an annulus, with their radii,
/// and their common centre.
type ConcentricWalls<'a> = ((&'a Wall, f64), (&'a Wall, f64), &'a Vec<f64>);

fn concentric_walls(case: &Case) -> Result<ConcentricWalls<'_>, String> {
    let (inner, c1, r1) =
        ball(case, false).ok_or("needs a circular inner wall (container = false)")?;
    let (outer, c2, r2) =
        ball(case, true).ok_or("needs a circular outer wall (container = true)")?;
    same_centre(c1, c2)?;
    Ok(((inner, r1), (outer, r2), c1))
}

fn same_centre(a: &[f64], b: &[f64]) -> Result<(), String> {
    if a.iter()
        .zip(b)
        .all(|(p, q)| (p - q).abs() <= 1e-12 * (1.0 + p.abs()))
    {
        Ok(())
    } else {
        Err("needs the two circular walls to share a centre".to_string())
    }
}

impl ExactSolution {
    /// The contract-v2 solutions, from the case's bodies; `Err` says what the case lacks.
    /// Positions are local (from the domain's min corner), like `value`'s argument.
    pub fn from_bodies(case: &Case, solution: Solution) -> Result<ExactSolution, String> {
        let local = |c: &Vec<f64>| -> Vec<f64> {
            c.iter().zip(&case.domain.min).map(|(c, m)| c - m).collect()
        };
        let fluid = case.bodies.iter().any(|b| b.kind == BodyKind::Fluid);
        match solution {
            Solution::Disc => {
                if fluid {
                    return Err("is a heat solution: the case needs a solid body".into());
                }
                let (wall, center, r) =
                    ball(case, true).ok_or("needs a circular (spherical) container wall")?;
                Ok(ExactSolution::Disc {
                    center: local(center),
                    r,
                    t_w: dirichlet(wall)?,
                    q: case.material.heat_source,
                    k: case.material.conductivity,
                })
            }
            Solution::Annulus => {
                if fluid || case.dim != 2 {
                    return Err("is a 2D heat solution: the case needs a solid body".into());
                }
                let ((inner, r1), (outer, r2), c1) = concentric_walls(case)?;
                if case.material.heat_source != 0.0 {
                    return Err("has no heat source; set the material's heat_source to 0".into());
                }
                Ok(ExactSolution::Annulus {
                    center: local(c1),
                    r1,
                    r2,
                    t1: dirichlet(inner)?,
                    t2: dirichlet(outer)?,
                })
            }
            Solution::Slabs => {
                if fluid && !case.thermal_flow() {
                    return Err(
                        "is a heat solution: the case needs solid bodies, or fluids that conduct"
                            .into(),
                    );
                }
                let layers = slabs(case)?;
                let (x0, x1) = (layers[0].x0, layers[layers.len() - 1].x1);
                Ok(ExactSolution::Slabs {
                    t_left: end_wall(case, x0, true)?,
                    t_right: end_wall(case, x1, false)?,
                    layers,
                })
            }
            Solution::Contact => {
                if fluid {
                    return Err("is a heat solution: the case needs solid bodies".into());
                }
                let layers = slabs(case)?;
                let [left, right] = layers[..] else {
                    return Err("needs two solid bodies".into());
                };
                if case.initial.temperature.is_some() {
                    return Err(
                        "takes each side's start from its material's initial_temperature; remove initial.temperature".into(),
                    );
                }
                let start = |layer: &Layer| {
                    case.bodies
                        .iter()
                        .find(|b| {
                            b.kind.is_material()
                                && (b.shape.bounds().0[0] - case.domain.min[0] - layer.x0).abs()
                                    < 1e-12
                        })
                        .map(|b| b.material.initial_temperature)
                        .expect("a layer is a body's")
                };
                Ok(ExactSolution::Contact {
                    at: left.x1,
                    t1: start(&left),
                    t2: start(&right),
                    left,
                    right,
                })
            }
            Solution::TaylorCouette => {
                if !fluid || case.dim != 2 {
                    return Err("is a 2D flow: the case needs a fluid body".into());
                }
                let ((inner, r1), (outer, r2), c1) = concentric_walls(case)?;
                same_centre(&inner.center, c1)
                    .map_err(|_| "needs the inner wall to turn about its own centre")?;
                if outer.is_moving()
                    || inner
                        .velocity
                        .iter()
                        .any(|e| !e.is_constant() || e.eval(&[0.0]) != 0.0)
                {
                    return Err(
                        "needs the outer wall at rest and the inner one turning only".into(),
                    );
                }
                if case
                    .body_force
                    .iter()
                    .chain(&case.gravity)
                    .any(|f| *f != 0.0)
                {
                    return Err("has no body force or gravity".into());
                }
                Ok(ExactSolution::TaylorCouette {
                    center: local(c1),
                    r1,
                    r2,
                    w1: inner.angular_velocity[2],
                })
            }
            Solution::Pipe => {
                if !fluid || case.dim != 3 {
                    return Err("is a 3D flow: the case needs a fluid body".into());
                }
                let found = case.bodies.iter().find_map(|b| match (&b.shape, &b.wall) {
                    (
                        Shape::Cylinder {
                            center,
                            axis,
                            radius,
                            ..
                        },
                        Some(w),
                    ) if w.container => Some((center, axis, *radius, w)),
                    _ => None,
                });
                let (center, axis, r, wall) = found.ok_or("needs a cylinder container wall")?;
                if wall.is_moving() {
                    return Err("needs the pipe wall at rest".into());
                }
                let along = (0..3)
                    .find(|&k| axis[k].abs() == 1.0)
                    .ok_or("needs the pipe's axis along x, y or z")?;
                if !case.is_periodic(along) {
                    return Err("needs the domain periodic along the pipe's axis".into());
                }
                let force: Vec<f64> = (0..3)
                    .map(|k| case.body_force[k] + case.gravity[k])
                    .collect();
                if (0..3).any(|k| k != along && force[k] != 0.0) {
                    return Err("takes a body force along the pipe's axis only".into());
                }
                Ok(ExactSolution::Pipe {
                    center: local(&center.to_vec()),
                    axis: axis.to_vec(),
                    r,
                    f: force[along] * axis[along],
                    nu: case.material.kinematic_viscosity,
                })
            }
            _ => Err("is not a solution of bodies".into()),
        }
    }

    /// The value the solution is compared with at a particle: u_theta (Taylor-Couette), the
    /// axial velocity (pipe), T (heat), the x-velocity (the other flows).
    pub fn compared(&self, x: &[f64], v: &[f64], temperature: f64) -> f64 {
        match self {
            ExactSolution::Plate { .. }
            | ExactSolution::HeatSource { .. }
            | ExactSolution::Disc { .. }
            | ExactSolution::Annulus { .. }
            | ExactSolution::Slabs { .. }
            | ExactSolution::Contact { .. } => temperature,
            ExactSolution::Poiseuille { .. } | ExactSolution::Couette { .. } => v[0],
            ExactSolution::TaylorCouette { center, .. } => {
                let (dx, dy) = (x[0] - center[0], x[1] - center[1]);
                (-dy * v[0] + dx * v[1]) / (dx * dx + dy * dy).sqrt()
            }
            ExactSolution::Pipe { axis, .. } => (0..3).map(|k| v[k] * axis[k]).sum(),
        }
    }

    /// What errors are measured from: the lowest exact temperature of the curved-wall heat
    /// problems (errors relative to T - T_min, so an offset cannot shrink them), else 0.
    pub fn baseline(&self) -> f64 {
        match *self {
            ExactSolution::Disc {
                ref center,
                r,
                t_w,
                q,
                k,
            } => t_w.min(t_w + q * r * r / (2.0 * center.len() as f64 * k)),
            ExactSolution::Annulus { t1, t2, .. }
            | ExactSolution::Slabs {
                t_left: t1,
                t_right: t2,
                ..
            }
            | ExactSolution::Contact { t1, t2, .. } => t1.min(t2),
            _ => 0.0,
        }
    }

    /// Where materials meet, with the exact temperature there at time t (`slabs`, `contact`).
    pub fn interfaces(&self, t: f64) -> Vec<Interface> {
        match self {
            ExactSolution::Slabs { layers, .. } => layers
                .windows(2)
                .map(|w| Interface {
                    at: w[0].x1,
                    k_left: w[0].k,
                    k_right: w[1].k,
                    temperature: self.value(&[w[0].x1], t),
                })
                .collect(),
            ExactSolution::Contact {
                at, left, right, ..
            } => vec![Interface {
                at: *at,
                k_left: left.k,
                k_right: right.k,
                temperature: self.value(&[*at], t),
            }],
            _ => Vec::new(),
        }
    }

    /// The solution a case names in `[analytic]`, if any (the case has been checked to match it).
    pub fn for_case(case: &Case) -> Option<ExactSolution> {
        let a = case.analytic.as_ref()?;
        if a.solution.of_bodies() {
            return ExactSolution::from_bodies(case, a.solution).ok();
        }
        let terms = a.terms;
        let width = case.domain.extent(0);
        let height = case.domain.extent(1);
        Some(match a.solution {
            Solution::None
            | Solution::Ghia
            | Solution::SchaeferTurek
            | Solution::TaylorGreen
            | Solution::DeVahlDavis
            | Solution::OscillatingPlate
            | Solution::TurekHronCsm3
            | Solution::Archimedes
            | Solution::ClampedPlate => {
                return None;
            }
            Solution::Plate => {
                let Side::Dirichlet { temperature } = case.sides[2] else {
                    unreachable!("checked by Case: plate has a Dirichlet bottom side")
                };
                ExactSolution::Plate {
                    a: width,
                    b: height,
                    t0: temperature,
                    terms,
                }
            }
            Solution::HeatSource => ExactSolution::HeatSource {
                a: width,
                b: height,
                q: case.material.heat_source,
                k: case.material.conductivity,
                terms,
            },
            Solution::Poiseuille => ExactSolution::Poiseuille {
                l: height,
                f: case.body_force[0],
                nu: case.material.kinematic_viscosity,
                terms,
            },
            Solution::Disc
            | Solution::Annulus
            | Solution::Slabs
            | Solution::Contact
            | Solution::TaylorCouette
            | Solution::Pipe => {
                unreachable!("solutions of bodies are built above")
            }
            // A check of the geometry, not of a field (run.rs).
            Solution::Volume => return None,
            Solution::Couette => {
                let Side::Wall { velocity } = &case.sides[3] else {
                    unreachable!("checked by Case: couette has a top wall")
                };
                ExactSolution::Couette {
                    l: height,
                    v0: velocity[0],
                    nu: case.material.kinematic_viscosity,
                    terms,
                }
            }
        })
    }

    /// u at local coordinates `x` (measured from the domain's min corner) and time t: T for
    /// heat, the x-velocity for flows.
    pub fn value(&self, x: &[f64], t: f64) -> f64 {
        match *self {
            ExactSolution::Slabs {
                ref layers,
                t_left,
                t_right,
            } => {
                // Series resistances: q = (T_L - T_R) / sum L / k; T falls by q L / k per slab.
                let resistance: f64 = layers.iter().map(|l| (l.x1 - l.x0) / l.k).sum();
                let q = (t_left - t_right) / resistance;
                let mut temperature = t_left;
                for l in layers {
                    if x[0] <= l.x1 {
                        return temperature - q * (x[0] - l.x0).max(0.0) / l.k;
                    }
                    temperature -= q * (l.x1 - l.x0) / l.k;
                }
                t_right
            }
            ExactSolution::Contact {
                at,
                left,
                right,
                t1,
                t2,
            } => {
                let (e1, e2) = (left.effusivity(), right.effusivity());
                let contact = (e1 * t1 + e2 * t2) / (e1 + e2);
                let s = x[0] - at;
                if t <= 0.0 {
                    return if s < 0.0 { t1 } else { t2 };
                }
                if s < 0.0 {
                    contact + (t1 - contact) * libm::erf(-s / (2.0 * (left.diffusivity * t).sqrt()))
                } else {
                    contact + (t2 - contact) * libm::erf(s / (2.0 * (right.diffusivity * t).sqrt()))
                }
            }
            ExactSolution::Plate { a, b, t0, terms } => {
                // sum_{n odd} 4 T0/(n pi) sin(n pi x/a) sinh(n pi (b - y)/a) / sinh(n pi b/a),
                // with the sinh ratio written as decaying exponentials so it never overflows.
                let (px, y) = (x[0], x[1]);
                (0..terms)
                    .map(|i| {
                        let n = (2 * i + 1) as f64;
                        let s = n * PI / a;
                        let ratio = (-s * y).exp() * (1.0 - (-2.0 * s * (b - y)).exp())
                            / (1.0 - (-2.0 * s * b).exp());
                        4.0 * t0 / (n * PI) * (s * px).sin() * ratio
                    })
                    .sum()
            }
            ExactSolution::HeatSource { a, b, q, k, terms } => {
                // 16 Q/(k pi^4) sum_{m,n odd} sin(m pi x/a) sin(n pi y/b) / (m n (m^2/a^2 + n^2/b^2))
                let mut sum = 0.0;
                for i in 0..terms {
                    let m = (2 * i + 1) as f64;
                    let sx = (m * PI * x[0] / a).sin();
                    for j in 0..terms {
                        let n = (2 * j + 1) as f64;
                        let sy = (n * PI * x[1] / b).sin();
                        sum += sx * sy / (m * n * (m * m / (a * a) + n * n / (b * b)));
                    }
                }
                16.0 * q / (k * PI.powi(4)) * sum
            }
            ExactSolution::Poiseuille { l, f, nu, terms } => {
                let y = x[1];
                let steady = f / (2.0 * nu) * y * (l - y);
                let transient: f64 = (0..terms)
                    .map(|i| {
                        let n = (2 * i + 1) as f64;
                        4.0 * f * l * l / (nu * PI.powi(3) * n.powi(3))
                            * (n * PI * y / l).sin()
                            * (-n * n * PI * PI * nu * t / (l * l)).exp()
                    })
                    .sum();
                steady - transient
            }
            ExactSolution::Couette { l, v0, nu, terms } => {
                let y = x[1];
                let transient: f64 = (1..=terms)
                    .map(|i| {
                        let n = i as f64;
                        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                        2.0 * v0 * sign / (n * PI)
                            * (n * PI * y / l).sin()
                            * (-n * n * PI * PI * nu * t / (l * l)).exp()
                    })
                    .sum();
                v0 * y / l + transient
            }
            ExactSolution::Disc {
                ref center,
                r,
                t_w,
                q,
                k,
            } => {
                let d = center.len() as f64;
                let r2: f64 = x.iter().zip(center).map(|(x, c)| (x - c).powi(2)).sum();
                t_w + q * (r * r - r2) / (2.0 * d * k)
            }
            ExactSolution::Annulus {
                ref center,
                r1,
                r2,
                t1,
                t2,
            } => {
                let r = ((x[0] - center[0]).powi(2) + (x[1] - center[1]).powi(2)).sqrt();
                t1 + (t2 - t1) * (r / r1).ln() / (r2 / r1).ln()
            }
            ExactSolution::TaylorCouette {
                ref center,
                r1,
                r2,
                w1,
            } => {
                let r = ((x[0] - center[0]).powi(2) + (x[1] - center[1]).powi(2)).sqrt();
                let (a, b) = taylor_couette_coefficients(r1, r2, w1);
                a * r + b / r
            }
            ExactSolution::Pipe {
                ref center,
                ref axis,
                r,
                f,
                nu,
            } => {
                let d: Vec<f64> = (0..3).map(|k| x[k] - center[k]).collect();
                let along: f64 = (0..3).map(|k| d[k] * axis[k]).sum();
                let r2: f64 = (0..3).map(|k| (d[k] - along * axis[k]).powi(2)).sum();
                f * (r * r - r2) / (4.0 * nu)
            }
        }
    }
}

/// Taylor-Couette's u_theta = A r + B / r: A = -w1 r1^2 / (r2^2 - r1^2),
/// B = w1 r1^2 r2^2 / (r2^2 - r1^2). The torque per unit length of the fluid on the inner
/// cylinder is -4 pi mu B.
pub fn taylor_couette_coefficients(r1: f64, r2: f64, w1: f64) -> (f64, f64) {
    let span = r2 * r2 - r1 * r1;
    (-w1 * r1 * r1 / span, w1 * r1 * r1 * r2 * r2 / span)
}

/// Relative error norms (docs/case-format.md, Error norms):
/// l2 = sqrt(sum (u - u_exact)^2 / sum u_exact^2), max = max |u - u_exact| / max |u_exact|.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorNorms {
    pub l2_relative: f64,
    pub max_relative: f64,
}

impl ErrorNorms {
    pub fn from_pairs(pairs: impl IntoIterator<Item = (f64, f64)>) -> ErrorNorms {
        let (mut num, mut den, mut max_err, mut max_exact) = (0.0, 0.0, 0.0f64, 0.0f64);
        for (u, exact) in pairs {
            let e = u - exact;
            num += e * e;
            den += exact * exact;
            max_err = max_err.max(e.abs());
            max_exact = max_exact.max(exact.abs());
        }
        ErrorNorms {
            l2_relative: (num / den).sqrt(),
            max_relative: max_err / max_exact,
        }
    }
}

/// An exact solution bound to a case (`analytic.solution` of the seed's problems and of the
/// contract-v2 bodies): the profiles at `analytic.times` and the errors at the end.
#[derive(Debug, Clone)]
pub struct Exact {
    pub solution: ExactSolution,
    /// `analytic.times`: where the profiles are taken.
    pub times: Vec<f64>,
}

impl Benchmark for Exact {}

impl<const D: usize> Evaluation<D> for Exact {
    fn times(&self) -> Vec<f64> {
        self.times.clone()
    }

    fn sample(&self, case: &Case, particles: &Particles<D>, t: f64, record: &mut RunRecord) {
        let error = profile(
            particles,
            case,
            &self.solution,
            t,
            &mut record.profile_points,
        );
        record.profiles.push(error);
    }

    fn finish(
        &self,
        end: &Finish<'_, D>,
        record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        let (case, particles, exact) = (end.case, end.particles, &self.solution);
        let fluid = case.physics == Physics::Fluid;
        if fluid && !record.profiles.iter().any(|p| p.time == end.time) {
            profile(particles, case, exact, end.time, &mut record.profile_points);
        }
        let error = final_errors(particles, case, exact, end.time);
        if fluid {
            write_atomic(
                &end.dir.join("profile.csv"),
                csv::profile_csv(&record.profile_points).as_bytes(),
            )?;
        }
        if case.output.plots {
            if fluid && !record.profile_points.is_empty() {
                plot::profile_png(&end.dir.join("profile.png"), case, &record.profile_points)?;
            } else if case.physics == Physics::Heat && D == 2 {
                error_png(end, exact)?;
            }
        }
        Ok(Report {
            error: Some(error),
            ..Report::default()
        })
    }
}

/// error.png: |T - T_exact| over a 2D heat case's material particles.
fn error_png<const D: usize>(
    end: &Finish<'_, D>,
    exact: &ExactSolution,
) -> crate::base::error::Result<()> {
    let (case, particles) = (end.case, end.particles);
    let n = particles.n_material;
    let error: Vec<f64> = (0..n)
        .map(|i| {
            (particles.temperature[i] - exact.value(&case.local(&particles.x[i]), end.time)).abs()
        })
        .collect();
    let title = format!("{}: error against the exact solution", case.name);
    plot::heat_png(
        &end.dir.join("error.png"),
        case,
        &plot::centres_2d(particles),
        &error,
        &title,
        "|T - T_exact| (K), log scale",
        true,
    )
}

/// `volume`: the first material body's filled volume against its shape's.
#[derive(Debug, Clone, Copy)]
pub struct Volume;

impl Benchmark for Volume {}

impl<const D: usize> Evaluation<D> for Volume {
    fn finish(
        &self,
        end: &Finish<'_, D>,
        _record: &mut RunRecord,
    ) -> crate::base::error::Result<Report> {
        Ok(Report {
            error: Some(volume_error(end.particles, end.case)),
            ..Report::default()
        })
    }
}

/// The compared field of material particle i (`ExactSolution::compared`), and the exact
/// value, both from the solution's baseline.
fn compared_pair<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    i: usize,
    t: f64,
) -> (f64, f64) {
    let xl = case.local(&p.x[i]);
    let base = exact.baseline();
    (
        exact.compared(&xl, &p.v[i], p.temperature[i]) - base,
        exact.value(&xl, t) - base,
    )
}

/// Appends the (y, u, u_exact) points of every fluid particle at time t; returns the norms.
fn profile<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    t: f64,
    out: &mut Vec<ProfilePoint>,
) -> ProfileError {
    let mut pairs = Vec::with_capacity(p.n_material);
    for &i in &p.index_of_id()[..p.n_material] {
        let (u, ue) = compared_pair(p, case, exact, i, t);
        out.push(ProfilePoint {
            time: t,
            y: p.x[i][1],
            u_sph: u,
            u_exact: ue,
        });
        pairs.push((u, ue));
    }
    let e = ErrorNorms::from_pairs(pairs);
    ProfileError {
        time: t,
        l2_relative: e.l2_relative,
        max_relative: e.max_relative,
    }
}

/// `volume`: |V_filled / V - 1| of the first material body, V_filled = its particles x dx^D,
/// as both norms.
fn volume_error<const D: usize>(p: &Particles<D>, case: &Case) -> ErrorReport {
    let (b, body) = case
        .bodies
        .iter()
        .enumerate()
        .find(|(_, b)| b.kind.is_material())
        .expect("checked by Case: volume needs a material body");
    let exact = body
        .shape
        .volume()
        .expect("checked by Case: a shape with a volume");
    let count = p.body[..p.n_material]
        .iter()
        .filter(|&&k| k as usize == b)
        .count();
    let relative = (count as f64 * case.dx.powi(D as i32) / exact - 1.0).abs();
    ErrorReport::norms("volume", relative, relative)
}

/// The norms of the compared field against the solution at time t over the material
/// particles; for `plate` also away from the bottom corners, for `slabs` and `contact` at the
/// interfaces.
fn final_errors<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    t: f64,
) -> ErrorReport {
    let analytic = case
        .analytic
        .as_ref()
        .expect("an exact solution comes from [analytic]");
    let values: Vec<([f64; D], f64, f64)> = material_in_id_order(p)
        .map(|i| {
            let (u, ue) = compared_pair(p, case, exact, i, t);
            (case.local(&p.x[i]), u, ue)
        })
        .collect();
    let all = ErrorNorms::from_pairs(values.iter().map(|v| (v.1, v.2)));
    let away = (analytic.solution == Solution::Plate).then(|| {
        let a = case.domain.extent(0);
        let radius = analytic.corner_radius * a;
        ErrorNorms::from_pairs(
            values
                .iter()
                .filter(|(x, _, _)| {
                    let to_left = (x[0] * x[0] + x[1] * x[1]).sqrt();
                    let to_right = ((a - x[0]).powi(2) + x[1] * x[1]).sqrt();
                    to_left.min(to_right) > radius
                })
                .map(|v| (v.1, v.2)),
        )
    });
    let interface = interface_error(p, case, exact, t);
    ErrorReport {
        solution: analytic.solution.name().to_string(),
        l2_relative: all.l2_relative,
        max_relative: all.max_relative,
        l2_relative_away_from_corners: away.map(|e| e.l2_relative),
        max_relative_away_from_corners: away.map(|e| e.max_relative),
        interface_relative: interface,
    }
}

/// The material particles (fluid and solid: in a flow the solids' lie among the walls), in id
/// order.
fn material_in_id_order<const D: usize>(p: &Particles<D>) -> impl Iterator<Item = usize> + '_ {
    p.index_of_id()
        .into_iter()
        .filter(|&i| p.kind[i] != Kind::Boundary)
}

/// `slabs`, `contact`: the temperature where two materials meet, from the material particles
/// within dx of the plane on each side (the first layer, dx/2 from it on the lattice): their
/// means T_l and T_r balanced as the series flux through the two half-layers balances them,
/// (k_l T_l + k_r T_r) / (k_l + k_r); the largest error over the interfaces, relative to the
/// temperature range (T - T_min at its largest). None without interfaces.
fn interface_error<const D: usize>(
    p: &Particles<D>,
    case: &Case,
    exact: &ExactSolution,
    t: f64,
) -> Option<f64> {
    let interfaces = exact.interfaces(t);
    if interfaces.is_empty() {
        return None;
    }
    let base = exact.baseline();
    let range = material_in_id_order(p)
        .map(|i| (exact.value(&case.local(&p.x[i]), t) - base).abs())
        .fold(0.0, f64::max);
    let error = |at: &crate::validation::exact::Interface| {
        let (mut left, mut right) = ((0.0, 0usize), (0.0, 0usize));
        for i in material_in_id_order(p) {
            let s = case.local(&p.x[i])[0] - at.at;
            if s.abs() < case.dx {
                let side = if s < 0.0 { &mut left } else { &mut right };
                side.0 += p.temperature[i];
                side.1 += 1;
            }
        }
        let (t_l, t_r) = (left.0 / left.1 as f64, right.0 / right.1 as f64);
        let measured = (at.k_left * t_l + at.k_right * t_r) / (at.k_left + at.k_right);
        (measured - at.temperature).abs() / range
    };
    Some(interfaces.iter().map(error).fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plate_meets_its_boundary_values() {
        let s = ExactSolution::Plate {
            a: 1.0,
            b: 1.0,
            t0: 1.0,
            terms: 2000,
        };
        assert!((s.value(&[0.5, 1e-4], 0.0) - 1.0).abs() < 1e-3);
        assert!(s.value(&[0.5, 1.0], 0.0).abs() < 1e-12);
        assert!(s.value(&[0.0, 0.5], 0.0).abs() < 1e-12);
        // By superposition of the four rotated problems, T(centre) = T0 / 4.
        assert!((s.value(&[0.5, 0.5], 0.0) - 0.25).abs() < 1e-10);
    }

    #[test]
    fn heat_source_centre_value() {
        // docs/equations.md §8: square, T(centre) = 0.07367 Q a^2 / k
        let s = ExactSolution::HeatSource {
            a: 2.0,
            b: 2.0,
            q: 3.0,
            k: 0.5,
            terms: 200,
        };
        let t = s.value(&[1.0, 1.0], 0.0);
        assert!((t / (3.0 * 4.0 / 0.5) - 0.07367).abs() < 1e-5, "{t}");
    }

    #[test]
    fn flows_match_morris_centre_line_values() {
        // docs/equations.md §8: Morris 1997 settings, centre-line u/v0 at the comparison times.
        let (l, nu) = (1e-3, 1e-6);
        let p = ExactSolution::Poiseuille {
            l,
            f: 1e-4,
            nu,
            terms: 200,
        };
        let c = ExactSolution::Couette {
            l,
            v0: 1.25e-5,
            nu,
            terms: 200,
        };
        let v0 = 1.25e-5;
        let times = [0.0225, 0.045, 0.1125, 0.225];
        let poiseuille = [0.17862, 0.33877, 0.65999, 0.88798];
        let couette = [0.01842, 0.09558, 0.29028, 0.43090];
        for (k, &t) in times.iter().enumerate() {
            let up = p.value(&[0.0, l / 2.0], t) / v0;
            let uc = c.value(&[0.0, l / 2.0], t) / v0;
            assert!(
                (up - poiseuille[k]).abs() < 1e-5,
                "Poiseuille t = {t}: {up}"
            );
            assert!((uc - couette[k]).abs() < 1e-5, "Couette t = {t}: {uc}");
        }
        assert!((p.value(&[0.0, l / 2.0], 1e3) - v0).abs() < 1e-12);
    }

    #[test]
    fn error_norms() {
        let e = ErrorNorms::from_pairs([(1.1, 1.0), (2.0, 2.0)]);
        assert!((e.l2_relative - (0.01f64 / 5.0).sqrt()).abs() < 1e-12);
        assert!((e.max_relative - 0.05).abs() < 1e-12);
    }
}
