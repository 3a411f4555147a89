//! The heat stepper: explicit Euler on the fixed conduction operator, its ghosts and residual
//! (the direct steady solve is steady.rs).

use rayon::prelude::*;

use crate::case::Scheme;
use crate::physics::approx::{Correction, Moments};
use crate::physics::heat::{ConductionOperator, HeatProperties};
use crate::setup::box_walls::GhostRules;
use crate::store::particles::Particles;

use super::Core;
use super::health::{Instability, max_of, scaled_residual};

/// Heat conduction: the particles do not move, so the scheme's Laplacian is one fixed sparse
/// operator over the material rows, and every wall particle (a v1 box's mirrored ghost, or a
/// wall of any shape's particle) takes its temperature by its rule from the material's.
#[derive(Debug, Clone)]
pub struct HeatStepper {
    conduction: ConductionOperator,
    /// One rule per particle of the wall section, by its rank there.
    ghosts: GhostRules,
}

impl HeatStepper {
    /// The stepper of the particles in `core` with the wall section's `ghosts`: the ghosts'
    /// first temperatures and the conduction operator (whose FPM fallbacks it counts).
    pub(super) fn new<const D: usize>(core: &mut Core<D>, ghosts: GhostRules) -> Self {
        let mut heat = HeatStepper {
            conduction: ConductionOperator::default(),
            ghosts,
        };
        heat.refresh_ghosts(&mut core.particles);
        heat.conduction = conduction(core);
        heat
    }

    /// The scheme's Laplacian as fixed coefficients, over material rows.
    pub fn conduction(&self) -> &ConductionOperator {
        &self.conduction
    }

    /// The wall particles' temperature rules, by their rank in the wall section.
    pub fn ghosts(&self) -> &GhostRules {
        &self.ghosts
    }

    pub(super) fn memory_bytes(&self) -> usize {
        self.conduction.memory_bytes() + self.ghosts.memory_bytes()
    }

    /// One explicit Euler step of Eq. 3 (a pseudo-time march to the steady state); refused
    /// at the first material particle whose temperature is not finite.
    pub(super) fn advance<const D: usize>(
        &self,
        core: &mut Core<D>,
        dt: f64,
    ) -> Result<(), Instability> {
        let p = &mut core.particles;
        self.conduction
            .temperature_rate(&p.temperature, &p.rho, &mut p.temperature_rate);
        let n = p.n_material;
        // The other rollback fields do not change in a heat step: both buffers hold them.
        p.swap_rollback(&mut core.previous);
        let (old, rate) = (&core.previous.temperature, &p.temperature_rate);
        p.temperature[..n]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, t)| *t = old[i] + dt * rate[i]);
        self.refresh_ghosts(&mut core.particles);
        core.residual = heat_residual(core);
        match first_bad_temperature(&core.particles) {
            Some(i) => Err(describe_instability(&core.particles, i)),
            None => Ok(()),
        }
    }

    /// T_g = offset + sum_s w_s T_s for every wall particle g, by its rule.
    pub(super) fn refresh_ghosts<const D: usize>(&self, p: &mut Particles<D>) {
        let walls = p.walls();
        let (material, boundary) = p.temperature.split_at_mut(walls.start);
        for (g, t) in boundary[..walls.len()].iter_mut().enumerate() {
            *t = self.ghosts.temperature(g, material);
        }
    }

    /// After the material temperatures were set by hand: the ghosts by their rules, the
    /// rates dT/dt and the steady residual at that state.
    pub(super) fn settle<const D: usize>(&self, core: &mut Core<D>) {
        self.refresh_ghosts(&mut core.particles);
        let p = &mut core.particles;
        self.conduction
            .temperature_rate(&p.temperature, &p.rho, &mut p.temperature_rate);
        core.residual = heat_residual(core);
    }
}

/// Residual max|dT/dt| tau / max|T|, tau = L^2 / alpha (docs/case-format.md,
/// time.steady_tolerance; alpha the least diffusive material's, the slowest), from the last
/// computed rates and the current temperatures.
pub(super) fn heat_residual<const D: usize>(core: &Core<D>) -> f64 {
    let n = core.particles.n_material;
    let tau = core.case.smallest_extent().powi(2) / core.case.diffusivity_range().0;
    let max_rate = max_of(&core.particles.temperature_rate[..n], |r| r.abs());
    let max_t = max_of(&core.particles.temperature[..n], |t| t.abs());
    scaled_residual(max_rate * tau, max_t)
}

/// The first material particle whose temperature is not finite.
fn first_bad_temperature<const D: usize>(p: &Particles<D>) -> Option<usize> {
    let n = p.n_material;
    let t = &p.temperature;
    // In blocks, so that the parallel search (deterministic: the first in index order)
    // costs little per particle.
    const BLOCK: usize = 4096;
    (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .find_map_first(|b| (b * BLOCK..n.min((b + 1) * BLOCK)).find(|&i| !t[i].is_finite()))
}

/// What is wrong with particle i, which `first_bad_temperature` refused.
fn describe_instability<const D: usize>(p: &Particles<D>, i: usize) -> Instability {
    Instability {
        particle: p.id[i],
        quantity: "temperature",
        value: format!("{}", p.temperature[i]),
        hint: "reduce time.dt or time.cfl (the explicit step limit is 0.1 rho c h^2 / k)",
    }
}

/// The scheme's correction of every material particle, from its kernel moments, folded into
/// the fixed conduction operator; the FPM fallbacks counted in `core.scheme_fallbacks`.
fn conduction<const D: usize>(core: &mut Core<D>) -> ConductionOperator {
    let scheme = core.case.scheme;
    let n = core.particles.n_material;
    let p = &core.particles;
    let corrections = if scheme == Scheme::Sph {
        vec![Correction::plain(); n]
    } else {
        (0..n)
            .into_par_iter()
            .map(|i| {
                let (m, hm) = Moments::of(
                    i,
                    &p.x,
                    |j| p.mass[j] / p.rho[j],
                    &core.neighbors,
                    &core.kernel,
                );
                Correction::with_hessian(scheme, &m, &hm)
            })
            .collect()
    };
    core.scheme_fallbacks = corrections.iter().filter(|c| c.fell_back).count() as u64;
    let properties = if core.case.bodies.is_empty() {
        HeatProperties::uniform(&core.case.material)
    } else {
        let materials: Vec<_> = core
            .case
            .bodies
            .iter()
            .map(|b| b.material.clone())
            .collect();
        HeatProperties::per_body(&materials, &p.body[..n])
    };
    ConductionOperator::new(p, &core.neighbors, &core.kernel, &corrections, properties)
}

#[cfg(test)]
mod tests {
    use super::super::Simulation;
    use super::super::testing::case;

    /// A plate at its walls' temperature everywhere is steady: the step leaves it to the bit
    /// and its residual is 0.
    #[test]
    fn a_uniform_plate_at_its_walls_temperature_stays_so() {
        let sets = [
            "particles.dx=0.1",
            "material.initial_temperature=0.5",
            "boundary.bottom.temperature=0.5",
            "boundary.top.temperature=0.5",
            "boundary.left.temperature=0.5",
            "boundary.right.temperature=0.5",
        ];
        let plate = case("heat-plate", &sets);
        let (dt, _) = crate::solver::integrate::chosen_dt(&plate);
        let mut sim = Simulation::<2>::new(&plate).unwrap();
        sim.advance(dt).unwrap();
        assert!(sim.particles.temperature.iter().all(|&t| t == 0.5));
        assert_eq!(sim.residual, 0.0);
        assert!(sim.is_steady());
    }

    /// A plate insulated on every side keeps its heat sum m c T to round-off through the
    /// explicit steps (the ghosts mirror each side's material, so every pair's flux comes
    /// back through its mirror pair), and conduction keeps every temperature within the
    /// initial range.
    #[test]
    fn an_insulated_plate_keeps_its_heat_and_its_range() {
        // A v1 heat case's sides are insulated unless told otherwise.
        let text = "name = \"insulated\"\nphysics = \"heat\"\n\
            [domain]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n\
            [particles]\ndx = 0.1\n[material]\ndensity = 1.0\n[time]\nend = 1.0\n";
        let plate = crate::case::Case::parse(text, "insulated", &[]).unwrap();
        let (dt, _) = crate::solver::integrate::chosen_dt(&plate);
        let mut sim = Simulation::<2>::new(&plate).unwrap();
        let n = sim.particles.n_material;
        let hot: Vec<f64> = (0..n)
            .map(|i| {
                let x = sim.particles.x[i];
                (x[0] - 0.3).powi(2) + x[1]
            })
            .collect();
        sim.set_temperature(&hot);
        let (lo, hi) = hot
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
                (a.min(t), b.max(t))
            });
        let heat = |sim: &Simulation<2>| -> f64 {
            let p = &sim.particles;
            (0..n).map(|i| p.mass[i] * p.temperature[i]).sum()
        };
        let start = heat(&sim);
        for _ in 0..10 {
            sim.advance(dt).unwrap();
        }
        let t = &sim.particles.temperature[..n];
        assert!(
            (heat(&sim) / start - 1.0).abs() < 1e-13,
            "{} against {start}",
            heat(&sim)
        );
        assert!(t.iter().all(|&t| t >= lo && t <= hi));
        assert!(t != &hot[..], "the plate conducts");
        assert_eq!(sim.steps, 10);
    }
}
