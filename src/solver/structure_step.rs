//! Bodies that deform or move as one: the elastic step, and the coupling of elastic and
//! rigid bodies with the fluid (the fluid's force on them, their sub-steps in a flow).

use rayon::prelude::*;

use crate::base::vector::{Vector, from_slice};
use crate::store::particles::Particles;

use super::health::Instability;
use super::{BoundaryModel, ELASTIC_SUBSTEP_CFL, Simulation};

impl<const D: usize> Simulation<D> {
    /// The fluid's force on each particle b of the elastic bodies in a flow from the pass just
    /// made, into `fluid_force`: f_b = -sum_i m_i a_i^b, a_i^b the part of fluid particle i's
    /// dv/dt that b gives it through the pair terms (`FluidPairs::acceleration_from`), equal
    /// and opposite pair by pair; summed in id order.
    pub(super) fn elastic_reactions(&mut self) {
        if self.structure.is_empty() {
            return;
        }
        let p = &self.particles;
        let n = p.n_material;
        let pairs = self.fluid_pairs();
        let elastic = self.elastic_indices();
        let forces: Vec<Vector<D>> = elastic
            .par_iter()
            .map(|&b| {
                let mut f = [0.0; D];
                for i in self.fluid_near([b]) {
                    let a = pairs.acceleration_from(i, n, &|j| j == b);
                    for k in 0..D {
                        f[k] -= p.mass[i] * a[k];
                    }
                }
                f
            })
            .collect();
        for (&b, f) in elastic.iter().zip(forces) {
            self.particles.fluid_force[b] = f;
        }
    }

    /// The particle store's indices of the elastic bodies' particles, body by body.
    pub(super) fn elastic_indices(&self) -> Vec<usize> {
        self.structure
            .iter()
            .flat_map(|b| b.index.iter().copied())
            .collect()
    }

    /// The fluid particles within the support of any of the particles `of`, once each, in id
    /// order: sums over them then give the same bits whatever order the particles are stored
    /// in (a restart stores them in id order).
    pub(super) fn fluid_near(&self, of: impl IntoIterator<Item = usize>) -> Vec<usize> {
        let p = &self.particles;
        let n = p.n_material;
        let mut near = Vec::new();
        for w in of {
            self.neighbors.for_each_neighbor(&p.x, w, |i, _, _| {
                if i < n {
                    near.push(i);
                }
            });
        }
        near.sort_unstable_by_key(|&i| p.id[i]);
        near.dedup();
        near
    }

    /// Fluid-structure interaction: the elastic bodies from the last good state to the end of
    /// the step of `dt`, in k sub-steps of velocity Verlet at the solid's own stable step
    /// (cfl `ELASTIC_SUBSTEP_CFL`, h / c_p), holding the fluid's force of the step's start;
    /// then their particles' accelerations and velocities are the walls' the fluid sees.
    pub(super) fn advance_structure_in_flow(
        &mut self,
        dt: f64,
    ) -> std::result::Result<(), Instability> {
        let started = std::time::Instant::now();
        let fastest = self
            .structure
            .iter()
            .map(|b| b.model.material.p_wave_speed())
            .fold(0.0, f64::max);
        let substeps = (dt / (ELASTIC_SUBSTEP_CFL * self.kernel.h / fastest))
            .ceil()
            .max(1.0);
        let ds = dt / substeps;
        let elastic = self.elastic_indices();
        {
            let (p, prev) = (&mut self.particles, &self.previous);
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
            kick(&mut self.particles);
            let p = &mut self.particles;
            for &i in &elastic {
                for k in 0..D {
                    p.x[i][k] += ds * p.v[i][k];
                }
            }
            self.compute_elastic_rates()?;
            kick(&mut self.particles);
        }
        self.structure_substeps += substeps as u64;
        let p = &self.particles;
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
        if let BoundaryModel::Surfaces(walls) = &mut self.boundary {
            let n = p.n_material;
            // The wall's acceleration stays out of the fluid's wall pressure (Adami, Hu &
            // Adams 2012's (g - a_w) . r_wf, a_w = 0): with it, the sub-steps' accelerations
            // (the solid's fast modes) or their mean over the step, the water on a plate
            // grew unstable, the added mass of the explicit coupling (docs/validation.md §10).
            for &i in &elastic {
                walls.surface_velocity[i - n] = p.v[i];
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
    pub(super) fn rigid_reactions(&mut self) {
        let BoundaryModel::Surfaces(walls) = &self.boundary else {
            return;
        };
        let Some(motion) = walls.motion.as_ref().filter(|m| !m.rigid.is_empty()) else {
            return;
        };
        let p = &self.particles;
        let n = p.n_material;
        let pairs = self.fluid_pairs();
        let reactions: Vec<(Vector<D>, [f64; 3])> = motion
            .rigid
            .iter()
            .map(|rigid| {
                let body = rigid.body;
                let near = self.fluid_near(
                    (0..walls.surface.len())
                        .filter(|&w| walls.surface[w].body == body)
                        .map(|w| n + w),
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
            .collect();
        let BoundaryModel::Surfaces(walls) = &mut self.boundary else {
            unreachable!("matched above");
        };
        let motion = walls.motion.as_mut().expect("matched above");
        for (rigid, (force, torque)) in motion.rigid.iter_mut().zip(reactions) {
            rigid.force = force;
            rigid.torque = torque;
        }
    }

    /// max_i |dv_i/dt| over the fluid.
    /// Elastic: F, P and dv/dt of every elastic body's particles at the current positions
    /// (src/structure/elastic.rs).
    pub(super) fn compute_elastic_rates(&mut self) -> std::result::Result<(), Instability> {
        let g: Vector<D> = from_slice(&self.case.gravity);
        let p = &mut self.particles;
        for body in &mut self.structure {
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

    /// Elastic: one velocity-Verlet step, symplectic (a free vibration keeps its energy, with
    /// no drift), clamped particles at rest (their a is 0):
    ///   v' = v + dt/2 a(x);  x'' = x + dt v';  v'' = v' + dt/2 a(x'').
    pub(super) fn advance_elastic(&mut self, dt: f64) -> std::result::Result<(), Instability> {
        self.particles.copy_rollback_into(&mut self.previous);
        let kick = |p: &mut Particles<D>| {
            let n = p.n_material;
            let a = &p.acceleration;
            p.v[..n].par_iter_mut().zip(&a[..n]).for_each(|(v, a)| {
                for k in 0..D {
                    v[k] += 0.5 * dt * a[k];
                }
            });
        };
        kick(&mut self.particles);
        let p = &mut self.particles;
        let n = p.n_material;
        p.x[..n].par_iter_mut().zip(&p.v[..n]).for_each(|(x, v)| {
            for k in 0..D {
                x[k] += dt * v[k];
            }
        });
        self.compute_elastic_rates()?;
        kick(&mut self.particles);
        let p = &self.particles;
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
}
