//! Walls of any shape (docs/equations.md §5, docs/walls.md), from each wall particle's
//! distance d_b behind its surface and the normal n into the wall.
//!
//! - Heat: wall particle b takes the temperature of its mirror point x_m = x_b - 2 d_b n,
//!   interpolated from the material exactly for linear fields (src/physics/approx/mls.rs):
//!   Dirichlet T_b = 2 T_w - T(x_m), Neumann T_b = T(x_m) + 2 d_b q / k, insulated T_b = T(x_m).
//!   The rule is linear in the material temperatures, so it is a `GhostRules` entry: the
//!   explicit march refreshes it after every step and the steady solve eliminates it.
//! - Flow (Adami, Hu & Adams 2012): each wall particle takes, by Shepard sums over its fluid
//!   neighbours f, the smoothed velocity u~_b = sum_f v_f W_bf / sum_f W_bf and the pressure
//!   p_b = (sum_f p_f W_bf + (g - a_b) . sum_f rho_f r_bf W_bf) / sum_f W_bf, r_bf = x_b - x_f,
//!   with rho_b from the equation of state; the continuity equation sees the wall at its own
//!   velocity v_w, the viscous term at 2 v_w - u~_b (no-slip) or u~_b (free-slip).
//!   `particles.wall_velocity = "mirror"` (the default) takes instead of u~_b the fluid's
//!   velocity at the mirror point x_m = x_b - 2 d_b n, interpolated exactly for linear fields:
//!   the no-slip rule 2 v_w - v(x_m) is then the plane-mirror rule of Morris, Fox & Zhu 1997
//!   (v_b = v_w - (d_b / d_f) (v_f - v_w)) in general form, exact for a linear shear, where the
//!   Shepard average u~_b lags the wall by O(dx) (measured on Taylor-Couette: docs/walls.md).
//!   `"morris"` takes Morris, Fox & Zhu 1997's rule itself per pair, v_b = v_w - (d_b / d_f)
//!   (v_i - v_w), d_b / d_f capped at 1.5, d_f fluid particle i's distance to the wall's
//!   tangent plane at b's surface point (`physics::fluid::WallPlane`).

use rayon::prelude::*;

use crate::base::vector::Vector;
use crate::boundary::motion::WallMotion;
use crate::boundary::wall_state::adami_wall_state;
use crate::case::{Case, Thermal, WallVelocity};
use crate::kernel::SmoothingKernel;
use crate::physics::approx::mls::{self, Fit};
use crate::physics::eos::Eos;
use crate::physics::records::{FluidRecord, WallPlane, WallRecord};
use crate::setup::box_walls::GhostRules;
use crate::setup::fill::Surface;
use crate::store::neighbors::NeighborList;
use crate::store::particles::{Kind, Particles, Section};

/// Heat: the rule of every wall particle (`Particles::walls`), from the particles that
/// carry a temperature (material particles, and in a flow the solids' particles) found through
/// `lists` (built over every particle). A mirror point with too few of them for the linear fit
/// takes their Shepard average (`mls::linear_weights`). A solid's own particles in a flow
/// carry their temperature and get an empty rule.
pub fn mirror_rules<const D: usize>(
    case: &Case,
    particles: &Particles<D>,
    surfaces: &[Surface<D>],
    lists: &NeighborList<D>,
    kernel: &SmoothingKernel,
) -> GhostRules {
    let n = particles.n_material;
    let sections = particles.sections();
    let support = kernel.support_radius();
    let (x, m, rho, kind) = (
        &particles.x,
        &particles.mass,
        &particles.rho,
        &particles.kind,
    );
    // (offset, terms) per wall particle
    type Rule = (f64, Vec<(usize, f64)>);
    let rules: Vec<Rule> = surfaces
        .par_iter()
        .enumerate()
        .map(|(w, s)| {
            let wall = case.bodies[s.body as usize]
                .wall
                .as_ref()
                .expect("surfaces belong to walls");
            if wall.thermal == Thermal::Conducting {
                return (0.0, Vec::new());
            }
            let mirror = s.mirror_point(&x[sections.wall(w)]);
            let mut samples = Vec::new();
            lists.for_each_near(x, &mirror, support, |j, r, r2| {
                if j < n || kind[j] == Kind::Solid {
                    samples.push((j, r, m[j] / rho[j] * kernel.w(r2.sqrt())));
                }
            });
            let mut weights = Vec::new();
            mls::linear_weights(&samples, &mut weights);
            let (offset, sign) = match wall.thermal {
                Thermal::Temperature(t_w) => (2.0 * t_w, -1.0),
                // k of the material the heat enters: the nearest sample's body's.
                Thermal::HeatFlux(q) => {
                    let nearest = samples
                        .iter()
                        .min_by(|a, b| {
                            crate::base::vector::norm(&a.1)
                                .total_cmp(&crate::base::vector::norm(&b.1))
                        })
                        .map_or(s.body, |&(j, _, _)| particles.body[j]);
                    let k = case.bodies[nearest as usize].material.conductivity;
                    (2.0 * s.depth * q / k, 1.0)
                }
                Thermal::Insulated => (0.0, 1.0),
                Thermal::Conducting => unreachable!("returned above"),
            };
            let terms = weights.into_iter().map(|(j, c)| (j, sign * c)).collect();
            (offset, terms)
        })
        .collect();
    let mut ghosts = GhostRules::default();
    for (offset, terms) in rules {
        ghosts.push(offset, terms);
    }
    ghosts
}

/// The wall particles' temperatures from the carriers', by the rules of heat walls
/// (`mirror_rules`: the linear MLS fit of the carriers at each wall
/// particle's mirror point, then 2 T_w - T_mirror at a wall at T_w, T_mirror + 2 d_b q / k
/// under a heat flux q, T_mirror at an insulated wall); a solid's particles keep theirs. The
/// particles move: the rules are found anew each step.
pub fn set_wall_temperatures<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    surfaces: &[Surface<D>],
    lists: &NeighborList<D>,
    kernel: &SmoothingKernel,
) {
    let rules = mirror_rules(case, particles, surfaces, lists, kernel);
    let walls = particles.walls();
    let t = &particles.temperature;
    let temperatures: Vec<Option<f64>> = surfaces
        .par_iter()
        .enumerate()
        .map(|(w, s)| {
            (!case.bodies[s.body as usize].is_solid_in_flow()).then(|| rules.temperature(w, t))
        })
        .collect();
    for (t, new) in particles.temperature[walls].iter_mut().zip(temperatures) {
        if let Some(new) = new {
            *t = new;
        }
    }
}

/// Flow: what the fluid needs of the wall particles of any shape.
#[derive(Debug, Clone, Default)]
pub struct SurfaceWalls<const D: usize> {
    pub surface: Vec<Surface<D>>,
    /// Free-slip per wall particle.
    pub slip: Vec<bool>,
    /// a_b, the surface's own acceleration at each wall particle.
    pub acceleration: Vec<Vector<D>>,
    /// v_s, the wall's velocity at each wall particle's surface point x_b - d_b n (the velocity
    /// the no-slip condition holds the fluid to; a turning wall's particles move slower than
    /// its surface).
    pub surface_velocity: Vec<Vector<D>>,
    /// The fluid velocity each wall particle mirrors (`extrapolate`): the Shepard average u~_b,
    /// or at a no-slip wall with `WallVelocity::Mirror` the velocity at its mirror point
    /// (`WallVelocity::Morris` needs it only at free-slip walls).
    pub fluid_velocity: Vec<Vector<D>>,
    /// Whether some wall's velocity depends on t or its particles move (then `set_motion`
    /// runs every step).
    pub time_dependent: bool,
    /// Walls whose particles move (`moves = true`).
    pub motion: Option<WallMotion<D>>,
    /// What the no-slip viscous velocity is built from.
    pub model: WallVelocity,
}

impl<const D: usize> SurfaceWalls<D> {
    /// The walls of `surface` (one per wall particle, the last `surface.len()` of `x`).
    pub fn new(case: &Case, surface: Vec<Surface<D>>, x: &[Vector<D>]) -> Self {
        let slip = surface
            .iter()
            .map(|s| {
                case.bodies[s.body as usize]
                    .wall
                    .as_ref()
                    .is_some_and(|w| w.slip)
            })
            .collect();
        let time_dependent = case
            .bodies
            .iter()
            .filter_map(|b| b.wall.as_ref())
            .any(|w| w.velocity.iter().any(|e| !e.is_constant()));
        let count = surface.len();
        let motion = WallMotion::new(case, &surface, &x[x.len() - count..]);
        SurfaceWalls {
            time_dependent: time_dependent || motion.is_some(),
            motion,
            surface,
            slip,
            acceleration: vec![[0.0; D]; count],
            surface_velocity: vec![[0.0; D]; count],
            fluid_velocity: vec![[0.0; D]; count],
            model: case.wall_velocity,
        }
    }

    /// Sets every wall particle's velocity (in `particles.v`) and acceleration at time t, and
    /// moves the particles of the walls that move (their positions and normals).
    pub fn set_motion(&mut self, case: &Case, particles: &mut Particles<D>, t: f64) {
        let walls = particles.walls();
        let (x, v) = (&mut particles.x[walls.clone()], &mut particles.v[walls]);
        if let Some(motion) = &mut self.motion {
            motion.advance_to(case, t);
        }
        for (w, s) in self.surface.iter_mut().enumerate() {
            let body = &case.bodies[s.body as usize];
            if body.kind == crate::case::BodyKind::Elastic {
                // Its own stepper moves it (`FluidStepper::advance_structure_in_flow`).
                continue;
            }
            let wall = body.wall.as_ref().expect("surfaces belong to walls");
            // A moving wall turns about its moved centre: its velocity field is the resting
            // one's at x - X(t).
            let (mut at, mut shift) = (x[w], [0.0; D]);
            if let Some(motion) = self.motion.as_ref().filter(|m| m.moves(s.body)) {
                (at, s.normal) = motion.place(case, w, s.body);
                shift = motion.translation(s.body);
                // Stored within the period on the periodic axes, as the fluid is.
                x[w] = std::array::from_fn(|k| {
                    let (lo, hi) = (case.domain.min[k], case.domain.max[k]);
                    if case.is_periodic(k) {
                        lo + (at[k] - lo).rem_euclid(hi - lo)
                    } else {
                        at[k]
                    }
                });
            }
            if let Some(body) = self.motion.as_ref().and_then(|m| m.rigid(s.body)) {
                v[w] = body.velocity_at(&at);
                self.acceleration[w] = body.acceleration_at(&at);
                self.surface_velocity[w] = body.velocity_at(&s.surface_point(&at));
                continue;
            }
            let unmoved = |y: &Vector<D>| -> Vector<D> { std::array::from_fn(|k| y[k] - shift[k]) };
            v[w] = wall.velocity_at(&unmoved(&at), t);
            self.acceleration[w] = wall.acceleration_at(&unmoved(&at), t);
            self.surface_velocity[w] = wall.velocity_at(&unmoved(&s.surface_point(&at)), t);
        }
    }

    /// Adami, Hu & Adams 2012 (module doc): pressure, density and smoothed velocity of every
    /// wall particle from its fluid neighbours, `g` the fluid's body force per unit mass. A wall
    /// particle with no fluid neighbour takes p = 0 and u~ = its own velocity.
    pub fn extrapolate(
        &mut self,
        particles: &mut Particles<D>,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
        eos: &Eos,
        g: &Vector<D>,
    ) {
        let n = particles.n_material;
        let sections = particles.sections();
        let x = &particles.x;
        let (v_fluid, v_wall) = particles.v.split_at(n);
        let (p_fluid, p_wall) = particles.p.split_at_mut(n);
        let (rho_fluid, rho_wall) = particles.rho.split_at_mut(n);
        let fluid = (&*p_fluid, &*rho_fluid);
        let acceleration = &self.acceleration;
        let (surface, slip, model) = (&self.surface, &self.slip, self.model);
        let (mass, id) = (&particles.mass, &particles.id);
        // Open boundaries' buffer particles follow the walls: theirs are set elsewhere.
        let count = self.surface.len();
        p_wall[..count]
            .par_iter_mut()
            .zip(rho_wall[..count].par_iter_mut())
            .zip(self.fluid_velocity.par_iter_mut())
            .enumerate()
            .for_each(|(w, ((p_w, rho_w), u_w))| {
                let b = sections.wall(w);
                let g_rel: Vector<D> = std::array::from_fn(|k| g[k] - acceleration[w][k]);
                let state = adami_wall_state(b, n, x, v_fluid, fluid, neighbors, kernel, &g_rel);
                if let Some((p, u)) = state {
                    *p_w = p;
                    *u_w = u;
                    if model == WallVelocity::Mirror && !slip[w] {
                        let mirror = surface[w].mirror_point(&x[b]);
                        let around = FluidAt {
                            x,
                            id,
                            mass,
                            rho: fluid.1,
                            v: v_fluid,
                        };
                        if let Some(u) = around.velocity_at(&mirror, neighbors, kernel) {
                            *u_w = u;
                        }
                    }
                } else {
                    *p_w = 0.0;
                    *u_w = v_wall[w];
                }
                *rho_w = eos.density(*p_w);
            });
    }

    /// The shift s_b the viscous term adds to v_i - v_b for wall particle w, v_b its own
    /// velocity: the viscous velocity is 2 v_s - u~ (no-slip, v_s the surface's velocity), so
    /// v_i - (2 v_s - u~) = (v_i - v_b) + (v_b - 2 v_s + u~); or u~ (free-slip):
    /// (v_i - v_b) + (v_b - u~). With `WallVelocity::Morris` a no-slip wall particle's
    /// fictitious velocity is v_s - (d_b / d_f) (v_i - v_s) (Morris, Fox & Zhu 1997): the pair
    /// loop scales v_i - v_s = (v_i - v_b) + (v_b - v_s) by 1 + d_b / d_f (`wall_plane`).
    #[inline]
    pub fn viscous_shift(&self, w: usize, particle_velocity: &Vector<D>) -> Vector<D> {
        let (u, v_s) = (&self.fluid_velocity[w], &self.surface_velocity[w]);
        if self.slip[w] {
            std::array::from_fn(|k| particle_velocity[k] - u[k])
        } else if self.model == WallVelocity::Morris {
            std::array::from_fn(|k| particle_velocity[k] - v_s[k])
        } else {
            std::array::from_fn(|k| particle_velocity[k] - 2.0 * v_s[k] + u[k])
        }
    }

    /// The plane of Morris's ratio d_b / d_f for wall particle w at `x`: with
    /// `WallVelocity::Morris` at a no-slip wall, its wall's tangent plane at its surface point;
    /// none otherwise (d_b / d_f = 0).
    #[inline]
    pub fn wall_plane(&self, w: usize, x: &Vector<D>) -> WallPlane<D> {
        if self.model == WallVelocity::Morris && !self.slip[w] {
            WallPlane::surface(x, &self.surface[w])
        } else {
            WallPlane::NONE
        }
    }
}

/// The fluid's state the interpolation at a point reads: positions and ids of every particle,
/// masses, and the densities and velocities of (at least) the fluid particles, which are the
/// first `v.len()`.
pub struct FluidAt<'a, const D: usize> {
    pub x: &'a [Vector<D>],
    pub id: &'a [usize],
    pub mass: &'a [f64],
    pub rho: &'a [f64],
    pub v: &'a [Vector<D>],
}

impl<const D: usize> FluidAt<'_, D> {
    /// The fluid's velocity at `point`, interpolated from the fluid particles within the
    /// support exactly for linear fields (`mls::linear_weights`, Shepard where they do not span
    /// it), summed in id order; None where no fluid particle is near. The velocity a no-slip
    /// wall particle mirrors (`WallVelocity::Mirror`), and what the observers extend across
    /// the walls (src/observe/measure.rs).
    pub fn velocity_at(
        &self,
        point: &Vector<D>,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
    ) -> Option<Vector<D>> {
        let mut weights = Vec::new();
        if !self.weights_at(point, neighbors, kernel, &mut weights) {
            return None;
        }
        Some(std::array::from_fn(|k| {
            weights.iter().map(|&(f, c)| c * self.v[f][k]).sum()
        }))
    }

    /// The weights (fluid particle f, c_f) of that interpolation at `point`, into `weights`:
    /// any field's value there is sum_f c_f value_f. False where no fluid particle is near.
    pub fn weights_at(
        &self,
        point: &Vector<D>,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
        weights: &mut Vec<(usize, f64)>,
    ) -> bool {
        let n = self.v.len();
        let mut samples = Vec::new();
        neighbors.for_each_near_by_id(
            self.x,
            self.id,
            point,
            kernel.support_radius(),
            |f, r, r2| {
                if f < n {
                    samples.push((f, r, self.mass[f] / self.rho[f] * kernel.w(r2.sqrt())));
                }
            },
        );
        mls::linear_weights(&samples, weights) != Fit::Empty
    }
}
/// Packs the records of the wall particles of any shape (`records[n_material..]`, with
/// their extrapolated pressure, raised by `background`, and density) and their wall records
/// (`wall_records`: their viscous shift and Morris's plane).
pub fn pack_surface_walls<const D: usize>(
    particles: &Particles<D>,
    walls: &SurfaceWalls<D>,
    background: f64,
    records: &mut [FluidRecord<D>],
    wall_records: &mut Vec<WallRecord<D>>,
) {
    let p = particles;
    let sections = p.sections();
    let boundary = sections.boundary();
    wall_records.resize(boundary.len(), WallRecord::FLUID);
    records[boundary.clone()]
        .par_iter_mut()
        .zip(wall_records.par_iter_mut())
        .zip(boundary)
        .for_each(|((r, wall), j)| {
            *r = FluidRecord::fluid(p.x[j], p.v[j], p.mass[j], p.rho[j], p.p[j] + background);
            // Open boundaries' buffer particles come after the walls: the viscous term
            // takes their own velocity (src/boundary/open.rs).
            *wall = match sections.section(j) {
                Section::Wall(w) => WallRecord {
                    plane: walls.wall_plane(w, &p.x[j]),
                    viscous_shift: walls.viscous_shift(w, &p.v[j]),
                },
                Section::Material | Section::Buffer => WallRecord::FLUID,
            };
        });
}
