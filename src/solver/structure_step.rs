//! Bodies that deform or move as one: the elastic stepper of an elastic case, and the
//! coupling of elastic and rigid bodies with the fluid (the fluid's force on them, their
//! sub-steps in a flow).

use rayon::prelude::*;

use crate::base::error::{Error, Result};
use crate::base::vector::{Vector, from_slice};
use crate::case::Case;
use crate::kernel::SmoothingKernel;
use crate::store::particles::{Kind, Particles, Section};
use crate::structure::ElasticBody;
use crate::structure::elastic::{ElasticModel, ReferenceParticles};

use super::health::Instability;
use super::{Core, ELASTIC_SUBSTEP_CFL, FluidStepper, FluidWalls};

/// Elastic bodies alone (physics `elastic`): their particles are the material section of the
/// store, each `ElasticBody` holding its reference configuration and its particles' indices.
#[derive(Debug, Clone)]
pub struct ElasticStepper<const D: usize> {
    bodies: Vec<ElasticBody<D>>,
}

impl<const D: usize> ElasticStepper<D> {
    /// The elastic bodies of the particles in `core`, and their first rates. A body whose
    /// first rates are not finite is bad input.
    pub(super) fn new(core: &mut Core<D>) -> Result<Self> {
        let mut bodies = elastic_bodies(&core.case, &mut core.particles, &core.kernel);
        elastic_rates(&mut bodies, &mut core.particles, &core.case).map_err(unphysical)?;
        Ok(ElasticStepper { bodies })
    }

    pub fn bodies(&self) -> &[ElasticBody<D>] {
        &self.bodies
    }

    pub(super) fn memory_bytes(&self) -> usize {
        self.bodies.iter().map(|b| b.memory_bytes()).sum()
    }

    /// One velocity-Verlet step, symplectic (a free vibration keeps its energy, with no
    /// drift), clamped particles at rest (their a is 0):
    ///   v' = v + dt/2 a(x);  x'' = x + dt v';  v'' = v' + dt/2 a(x'').
    pub(super) fn advance(
        &mut self,
        core: &mut Core<D>,
        dt: f64,
    ) -> std::result::Result<(), Instability> {
        core.particles.copy_rollback_into(&mut core.previous);
        let kick = |p: &mut Particles<D>| {
            let n = p.n_material;
            let a = &p.acceleration;
            p.v[..n].par_iter_mut().zip(&a[..n]).for_each(|(v, a)| {
                for k in 0..D {
                    v[k] += 0.5 * dt * a[k];
                }
            });
        };
        kick(&mut core.particles);
        let p = &mut core.particles;
        let n = p.n_material;
        p.x[..n].par_iter_mut().zip(&p.v[..n]).for_each(|(x, v)| {
            for k in 0..D {
                x[k] += dt * v[k];
            }
        });
        elastic_rates(&mut self.bodies, &mut core.particles, &core.case)?;
        kick(&mut core.particles);
        let p = &core.particles;
        if let Some(i) =
            (0..p.n_material).find(|&i| p.x[i].iter().chain(&p.v[i]).any(|c| !c.is_finite()))
        {
            return Err(Instability {
                particle: p.id[i],
                quantity: "position/velocity",
                value: format!("x = {:?}, v = {:?}", p.x[i], p.v[i]),
                hint: "reduce time.dt or time.cfl",
            });
        }
        Ok(())
    }

    /// After a restore: the stresses and accelerations of the restored positions, what the
    /// step that follows starts from.
    pub(super) fn restored(&mut self, core: &mut Core<D>) -> std::result::Result<(), Instability> {
        elastic_rates(&mut self.bodies, &mut core.particles, &core.case)
    }
}

/// An elastic body whose first rates are not finite is bad input.
pub(super) fn unphysical(bad: Instability) -> Error {
    Error::input(format!(
        "the elastic bodies' initial state is not physical: particle {} has {} = {}",
        bad.particle, bad.quantity, bad.value
    ))
}

/// F, P and dv/dt of every elastic body's particles at the current positions
/// (src/structure/elastic.rs); in a flow, with the fluid's force `fluid_force` on the
/// particles not held.
pub(super) fn elastic_rates<const D: usize>(
    bodies: &mut [ElasticBody<D>],
    p: &mut Particles<D>,
    case: &Case,
) -> std::result::Result<(), Instability> {
    let g: Vector<D> = from_slice(&case.gravity);
    for body in bodies {
        if let Err(bad) = body.update_stress(&p.x) {
            return Err(Instability {
                particle: p.id[body.index[bad.particle]],
                quantity: "det F",
                value: format!("{:e} (the material turned inside out)", bad.det_f),
                hint: "reduce time.dt or time.cfl, or refine particles.dx",
            });
        }
        let mut a = vec![[0.0; D]; body.len()];
        body.accelerations(&g, &mut a);
        // In a flow, the fluid's force f / (rho_s V0) on the particles not held.
        let density = body.model.material.density;
        for (b, (a, &i)) in a.iter().zip(&body.index).enumerate() {
            p.acceleration[i] = *a;
            if let Some(f) = p.fluid_force.get(i).filter(|_| !body.clamped[b]) {
                for k in 0..D {
                    p.acceleration[i][k] += f[k] / (density * body.volume[b]);
                }
            }
        }
    }
    Ok(())
}

/// The elastic bodies of an elastic case, each with its particles (in store order), their
/// lattice positions as the reference configuration, V0 = dx^D, and the clamp's particles
/// held (at rest from the start).
pub(super) fn elastic_bodies<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    kernel: &SmoothingKernel,
) -> Vec<ElasticBody<D>> {
    let volume = case.dx.powi(D as i32);
    case.bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.kind == crate::case::BodyKind::Elastic)
        .map(|(b, body)| {
            // In a flow its particles lie among the walls.
            let index: Vec<usize> = (0..particles.len())
                .filter(|&i| particles.body[i] as usize == b && particles.kind[i] == Kind::Elastic)
                .collect();
            let reference: Vec<Vector<D>> = index.iter().map(|&i| particles.x[i]).collect();
            let clamped: Vec<bool> = reference
                .iter()
                .map(|x| {
                    body.clamp
                        .as_ref()
                        .is_some_and(|c| c.signed_distance(x) < 0.0)
                })
                .collect();
            for (&i, &held) in index.iter().zip(&clamped) {
                if held {
                    particles.v[i] = [0.0; D];
                }
            }
            let model = ElasticModel {
                material: body
                    .material
                    .elastic
                    .expect("an elastic body's material is elastic"),
                hourglass: case.hourglass,
                gradient: case.elastic_gradient,
                quadrature: case.elastic_quadrature,
            };
            let volume = vec![volume; index.len()];
            let mirror = body
                .clamp
                .as_ref()
                .filter(|_| case.elastic_clamp == crate::case::elastic::Clamp::Reflected)
                .and_then(|c| {
                    crate::structure::elastic::clamp_mirrors(
                        &reference,
                        &clamped,
                        kernel.support_radius(),
                        |x| c.signed_distance(x),
                    )
                })
                .unwrap_or_default();
            let particles = ReferenceParticles {
                index,
                position: reference,
                volume,
                clamped,
                mirror,
            };
            ElasticBody::new(b as u16, model, particles, kernel)
        })
        .collect()
}

impl<const D: usize> FluidStepper<D> {
    /// The fluid's force on each particle b of the elastic bodies in a flow from the pass just
    /// made, into `fluid_force`: f_b = -sum_i m_i a_i^b, a_i^b the part of fluid particle i's
    /// dv/dt that b gives it through the pair terms (`FluidPairs::acceleration_from`), equal
    /// and opposite pair by pair; summed in id order.
    pub(super) fn elastic_reactions(&self, core: &mut Core<D>) {
        if self.structure.is_empty() {
            return;
        }
        let p = &core.particles;
        let n = p.n_material;
        let pairs = self.fluid_pairs(core);
        let elastic = self.elastic_indices();
        let forces: Vec<Vector<D>> = elastic
            .par_iter()
            .map(|&b| {
                let mut f = [0.0; D];
                for i in fluid_near(core, [b]) {
                    let a = pairs.acceleration_from(i, n, &|j| j == b);
                    for k in 0..D {
                        f[k] -= p.mass[i] * a[k];
                    }
                }
                f
            })
            .collect();
        for (&b, f) in elastic.iter().zip(forces) {
            core.particles.fluid_force[b] = f;
        }
    }

    /// The particle store's indices of the elastic bodies' particles, body by body.
    pub(super) fn elastic_indices(&self) -> Vec<usize> {
        self.structure
            .iter()
            .flat_map(|b| b.index.iter().copied())
            .collect()
    }

    /// Fluid-structure interaction: the elastic bodies from the last good state to the end of
    /// the step of `dt`, in k sub-steps of velocity Verlet at the solid's own stable step
    /// (cfl `ELASTIC_SUBSTEP_CFL`, h / c_p), holding the fluid's force of the step's start;
    /// then their particles' accelerations and velocities are the walls' the fluid sees.
    pub(super) fn advance_structure_in_flow(
        &mut self,
        core: &mut Core<D>,
        dt: f64,
    ) -> std::result::Result<(), Instability> {
        let started = std::time::Instant::now();
        let fastest = self
            .structure
            .iter()
            .map(|b| b.model.material.p_wave_speed())
            .fold(0.0, f64::max);
        let substeps = (dt / (ELASTIC_SUBSTEP_CFL * core.kernel.h / fastest))
            .ceil()
            .max(1.0);
        let ds = dt / substeps;
        let elastic = self.elastic_indices();
        {
            let (p, prev) = (&mut core.particles, &core.previous);
            for &i in &elastic {
                p.x[i] = prev.x[i];
                p.v[i] = prev.v[i];
            }
        }
        let kick = |p: &mut Particles<D>| {
            for &i in &elastic {
                for k in 0..D {
                    p.v[i][k] += 0.5 * ds * p.acceleration[i][k];
                }
            }
        };
        for _ in 0..substeps as usize {
            kick(&mut core.particles);
            let p = &mut core.particles;
            for &i in &elastic {
                for k in 0..D {
                    p.x[i][k] += ds * p.v[i][k];
                }
            }
            elastic_rates(&mut self.structure, &mut core.particles, &core.case)?;
            kick(&mut core.particles);
        }
        self.structure_substeps += substeps as u64;
        let p = &core.particles;
        if let Some(&i) = elastic
            .iter()
            .find(|&&i| p.x[i].iter().chain(&p.v[i]).any(|c| !c.is_finite()))
        {
            return Err(Instability {
                particle: p.id[i],
                quantity: "position/velocity",
                value: format!("x = {:?}, v = {:?} (an elastic body)", p.x[i], p.v[i]),
                hint: "reduce time.cfl, or refine particles.dx",
            });
        }
        if let FluidWalls::Surfaces(walls) = &mut self.walls {
            // The wall's acceleration stays out of the fluid's wall pressure (Adami, Hu &
            // Adams 2012's (g - a_w) . r_wf, a_w = 0): with it, the sub-steps' accelerations
            // (the solid's fast modes) or their mean over the step, the water on a plate
            // grew unstable, the added mass of the explicit coupling (docs/validation.md §10).
            for &i in &elastic {
                if let Section::Wall(w) = p.section(i) {
                    walls.surface_velocity[w] = p.v[i];
                }
            }
        }
        self.structure_seconds += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// The fluid's force F and torque T on each rigid body (src/structure/rigid.rs) from the
    /// pass just made: minus what the body's particles gave the fluid through the pair terms,
    /// F = -sum_i m_i a_i^B, a_i^B the part of fluid particle i's dv/dt from the body's
    /// particles (`FluidPairs::acceleration_from`), equal and opposite pair by pair. T =
    /// -sum_i (x_i - c) x m_i a_i^B takes each pair's force at the fluid particle: exact for
    /// the pressure and the repulsion, which act along x_i - x_b; the viscous pair force's arm
    /// is off by at most the support.
    pub(super) fn rigid_reactions(&mut self, core: &Core<D>) {
        let reactions = self.rigid_reactions_at(core);
        if let Some(motion) = self.wall_motion_mut() {
            for (rigid, (force, torque)) in motion.rigid.iter_mut().zip(reactions) {
                rigid.force = force;
                rigid.torque = torque;
            }
        }
    }

    /// (F, T) of each rigid body (`rigid_reactions`), none without.
    fn rigid_reactions_at(&self, core: &Core<D>) -> Vec<(Vector<D>, [f64; 3])> {
        let FluidWalls::Surfaces(walls) = &self.walls else {
            return Vec::new();
        };
        let Some(motion) = walls.motion.as_ref().filter(|m| !m.rigid.is_empty()) else {
            return Vec::new();
        };
        let p = &core.particles;
        let n = p.n_material;
        let pairs = self.fluid_pairs(core);
        motion
            .rigid
            .iter()
            .map(|rigid| {
                let body = rigid.body;
                let near = fluid_near(
                    core,
                    (0..walls.surface.len())
                        .filter(|&w| walls.surface[w].body == body)
                        .map(|w| p.wall(w)),
                );
                let of = |j: usize| j >= n && p.body[j] == body;
                let from: Vec<Vector<D>> = near
                    .par_iter()
                    .map(|&i| pairs.acceleration_from(i, n, &of))
                    .collect();
                let (mut force, mut torque) = ([0.0; D], [0.0; 3]);
                for (&i, a) in near.iter().zip(&from) {
                    let f: [f64; 3] =
                        std::array::from_fn(|k| if k < D { -p.mass[i] * a[k] } else { 0.0 });
                    let arm: [f64; 3] = std::array::from_fn(|k| {
                        if k < D {
                            p.x[i][k] - rigid.center[k]
                        } else {
                            0.0
                        }
                    });
                    let t = crate::base::vector::cross(&arm, &f);
                    for k in 0..D {
                        force[k] += f[k];
                    }
                    for k in 0..3 {
                        torque[k] += t[k];
                    }
                }
                (force, torque)
            })
            .collect()
    }
}

/// The fluid particles within the support of any of the particles `of`, once each, in id
/// order: sums over them then give the same bits whatever order the particles are stored in
/// (a restart stores them in id order).
fn fluid_near<const D: usize>(core: &Core<D>, of: impl IntoIterator<Item = usize>) -> Vec<usize> {
    let p = &core.particles;
    let n = p.n_material;
    let mut near = Vec::new();
    for w in of {
        core.neighbors.for_each_neighbor(&p.x, w, |i, _, _| {
            if i < n {
                near.push(i);
            }
        });
    }
    near.sort_unstable_by_key(|&i| p.id[i]);
    near.dedup();
    near
}

#[cfg(test)]
mod tests {
    use super::super::Simulation;
    use super::super::testing::case;

    /// Turek & Hron's beam, coarse (4 particles through its thickness), from rest under
    /// gravity: its free end falls with gravity from the first step (v = g t while no stress
    /// has reached it), its clamped particles do not move, and velocity Verlet's rollback
    /// copy holds the state before the last step.
    #[test]
    fn a_clamped_beam_sags_at_its_free_end_and_holds_at_its_clamp() {
        let beam = case("beam-gravity", &["particles.dx=0.005"]);
        let (dt, _) = crate::solver::integrate::chosen_dt(&beam);
        let mut sim = Simulation::<2>::new(&beam).unwrap();
        assert!(sim.fluid().is_none() && sim.heat().is_none());
        let bodies = sim.elastic_bodies();
        assert_eq!(bodies.len(), 1);
        let body = &bodies[0];
        assert_eq!(body.len(), sim.particles.n_material);
        let reference = sim.particles.x.clone();
        let steps = 20;
        for _ in 0..steps {
            sim.advance(dt).unwrap();
        }
        let body = &sim.elastic_bodies()[0];
        let p = &sim.particles;
        let g = beam.gravity[1];
        let t = steps as f64 * dt;
        let tip = (0..p.n_material)
            .max_by(|&a, &b| reference[a][0].total_cmp(&reference[b][0]))
            .unwrap();
        let fall = p.x[tip][1] - reference[tip][1];
        // x - X = g t^2 / 2 for a particle the stress has not reached.
        assert!(
            fall < 0.0 && (fall / (0.5 * g * t * t) - 1.0).abs() < 1e-6,
            "the tip fell {fall:e}, gravity alone {:e}",
            0.5 * g * t * t
        );
        assert!((p.v[tip][1] / (g * t) - 1.0).abs() < 1e-6);
        let held: Vec<usize> = (0..body.len())
            .filter(|&b| body.clamped[b])
            .map(|b| body.index[b])
            .collect();
        assert!(!held.is_empty());
        for &i in &held {
            assert_eq!(p.x[i], reference[i], "a clamped particle moved");
            assert_eq!(p.v[i], [0.0; 2]);
        }
        // Beside the clamp the beam is held back: it falls less than the tip.
        let root = (0..p.n_material)
            .filter(|&i| !held.contains(&i))
            .min_by(|&a, &b| reference[a][0].total_cmp(&reference[b][0]))
            .unwrap();
        assert!(p.x[root][1] - reference[root][1] > fall);
    }

    /// A step that turns a neo-Hookean material inside out is refused, naming det F, and
    /// leaves the beam where the step started.
    #[test]
    fn an_elastic_step_that_inverts_the_material_is_refused() {
        let sets = [
            "particles.dx=0.005",
            "materials.beam.constitutive=\"neo-hookean\"",
        ];
        let beam = case("beam-gravity", &sets);
        let mut sim = Simulation::<2>::new(&beam).unwrap();
        let n = sim.particles.n_material;
        let before = sim.state();
        // Every particle thrown across x = 0.2 within the step: the beam mirrored, F_xx = -1.
        for i in 0..n {
            let x = sim.particles.x[i];
            sim.particles.v[i] = [2e3 * (0.2 - x[0]), 0.0];
        }
        let bad = sim.advance(1e-3).unwrap_err();
        assert_eq!(bad.quantity, "det F");
        assert_eq!((sim.steps, sim.time), (0, 0.0));
        let after = sim.state();
        assert_eq!(after.field("x"), before.field("x"));
    }
}
