//! `time.method = "steady"`: steady heat conduction by a direct solve of the discretised
//! Eq. 3 with dT/dt = 0 instead of a pseudo-time march.
//!
//! For every material particle i the scheme's Laplacian (`ConductionOperator`) gives
//!
//!   k_i sum_j a_ij (T_j - T_i) + Q_i = 0
//!
//! (between materials a_ij carries k_ij / k_i, src/physics/heat.rs),
//!
//! where a neighbour j may be a boundary particle with T_j = offset_j + sum_s w_js T_s (a
//! mirrored ghost, w = +-1, or a wall's mirror point): its offset moves to the right-hand side
//! and its coefficient onto the columns s. Divided by -k this is a sparse system A T = b over
//! the material temperatures, with
//!
//!   A_ii = sum_j a_ij,  A_i,s -= a_ij w_js,  b_i = Q / k + sum_{ghosts j} a_ij offset_j.
//!
//! A is not symmetric (the corrected schemes' coefficients, the ghost elimination), so it is
//! solved by BiCGSTAB preconditioned with ILU(0) (src/linsolve), to a relative residual
//! |b - A T| / |b| <= `time.solver_tolerance`. Measured at 200 x 200 particles against a
//! Jacobi preconditioner: 71 iterations instead of 346 (plate), 79 instead of 218 (heat
//! source), and about half the CPU time (docs/performance.md). A sparse direct LU (faer) was
//! not tried: the iterative solve already takes well under a second of CPU.

use rayon::prelude::*;

use crate::base::error::{Error, Result};
use crate::linsolve::{CsrMatrix, Ilu0, NotConverged, bicgstab};
use crate::physics::heat::ConductionOperator;
use crate::setup::box_walls::GhostRules;
use crate::solver::{Core, HeatStepper, Simulation, Stepper};

/// A T = b over the material temperatures.
#[derive(Debug, Clone)]
pub struct SteadySystem {
    pub matrix: CsrMatrix,
    pub rhs: Vec<f64>,
}

impl SteadySystem {
    /// The steady equations of every material row of `operator`; particle j >= the number of
    /// rows follows rule j - rows of `ghosts`.
    pub fn assemble(operator: &ConductionOperator, ghosts: &GhostRules) -> Self {
        let n = operator.rows();
        let (rows, rhs): (Vec<Vec<(u32, f64)>>, Vec<f64>) = (0..n)
            .into_par_iter()
            .map(|i| {
                let conductor = operator.conductor(i);
                let mut row = Vec::new();
                let (mut diagonal, mut b) = (0.0, conductor.heat_source / conductor.conductivity);
                for (j, a) in operator.row(i) {
                    diagonal += a;
                    if j < n {
                        row.push((j as u32, -a));
                    } else {
                        let (offset, terms) = ghosts.rule(j - n);
                        row.extend(terms.iter().map(|&(s, w)| (s, -a * w)));
                        b += a * offset;
                    }
                }
                row.push((i as u32, diagonal));
                (row, b)
            })
            .unzip();
        SteadySystem {
            matrix: CsrMatrix::from_rows(rows),
            rhs,
        }
    }
}

/// The iteration limit of the solve: BiCGSTAB needs far fewer than n iterations on these
/// systems (about 2 sqrt(n) measured); more means it is not converging.
fn iteration_limit(unknowns: usize) -> u64 {
    (unknowns as u64).clamp(1000, 100_000)
}

/// Solves the steady state of a heat simulation in place (`HeatStepper::solve_steady`).
/// Other physics have no steady solve: `time.method = "steady"` is refused for them.
pub fn solve<const D: usize>(sim: &mut Simulation<D>) -> Result<()> {
    let Simulation { core, stepper } = sim;
    match stepper {
        Stepper::Heat(heat) => heat.solve_steady(core),
        Stepper::Fluid(_) | Stepper::Elastic(_) => Err(Error::input(
            "time.method = \"steady\" solves heat conduction only",
        )),
    }
}

impl HeatStepper {
    /// The material temperatures, the ghosts, the rates and the scaled residual at the steady
    /// solution, and `steps` = the solver's iterations. Exits with `Error::Solver` if the
    /// tolerance is not reached.
    pub(super) fn solve_steady<const D: usize>(&self, core: &mut Core<D>) -> Result<()> {
        let system = SteadySystem::assemble(self.conduction(), self.ghosts());
        let preconditioner = Ilu0::factor(&system.matrix).map_err(|z| {
            Error::Solver(format!(
                "time.method = \"steady\": the incomplete LU factorisation has a zero pivot at particle {}; use time.method = \"explicit\"",
                core.particles.id[z.row]
            ))
        })?;
        let n = core.particles.n_material;
        let mut t = core.particles.temperature[..n].to_vec();
        let tolerance = core.case.time.solver_tolerance;
        let solved = bicgstab(
            &system.matrix,
            &preconditioner,
            &system.rhs,
            &mut t,
            tolerance,
            iteration_limit(n),
        )
        .map_err(|NotConverged { iterations, relative_residual }| {
            Error::Solver(format!(
                "time.method = \"steady\": the linear solver stopped after {iterations} iterations at a relative residual {relative_residual:.3e}, above time.solver_tolerance = {tolerance:e}; raise time.solver_tolerance or use time.method = \"explicit\""
            ))
        })?;
        core.particles.temperature[..n].copy_from_slice(&t);
        self.settle(core);
        core.steps = solved.iterations;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::case;
    use super::*;
    use crate::linsolve::csr::norm;

    /// The plate of seed problem 1 at 10 x 10 particles, solved directly: the material
    /// temperatures satisfy A T = b to the solver's tolerance, the plate's mirror symmetry
    /// about x = 1/2 holds, and the explicit operator's rates at the solution are the steady
    /// residual the run tests against.
    #[test]
    fn the_steady_plate_solves_its_system_to_the_tolerance() {
        let plate = case(
            "heat-plate",
            &["particles.dx=0.1", "time.method=\"steady\""],
        );
        let mut sim = Simulation::<2>::new(&plate).unwrap();
        solve(&mut sim).unwrap();
        let heat = sim.heat().expect("a heat stepper");
        let system = SteadySystem::assemble(heat.conduction(), heat.ghosts());
        let n = sim.particles.n_material;
        let t = &sim.particles.temperature[..n];
        let mut r = vec![0.0; n];
        system.matrix.residual(&system.rhs, t, &mut r);
        let relative = norm(&r) / norm(&system.rhs);
        assert!(
            relative <= plate.time.solver_tolerance,
            "|b - A T| / |b| = {relative:e}"
        );
        assert!(sim.steps > 0, "the solver's iterations");
        let p = &sim.particles;
        for i in 0..n {
            let mirror = (0..n)
                .find(|&j| {
                    (p.x[j][0] - (1.0 - p.x[i][0])).abs() < 1e-12
                        && (p.x[j][1] - p.x[i][1]).abs() < 1e-12
                })
                .expect("the lattice is symmetric");
            assert!((t[i] - t[mirror]).abs() < 1e-6, "{} vs {}", t[i], t[mirror]);
        }
        // Hot at the bottom, cold at the top, within the walls' range.
        assert!(t.iter().all(|&t| (0.0..=1.0).contains(&t)));
        let (bottom, top) = (0..n).fold((0.0f64, 1.0f64), |(b, tp), i| {
            if p.x[i][1] < 0.1 {
                (b.max(t[i]), tp)
            } else if p.x[i][1] > 0.9 {
                (b, tp.min(t[i]))
            } else {
                (b, tp)
            }
        });
        assert!(bottom > 0.5 && top < 0.1, "bottom {bottom}, top {top}");
        assert!(sim.residual < 1e-6, "residual {}", sim.residual);
    }

    /// A flow has no steady solve: refused as input, nothing changed.
    #[test]
    fn a_flow_is_refused_a_steady_solve() {
        let channel = case("poiseuille", &[]);
        let mut sim = Simulation::<2>::new(&channel).unwrap();
        let before = sim.state();
        let e = solve(&mut sim).unwrap_err();
        assert!(e.to_string().contains("heat conduction only"), "{e}");
        assert_eq!(e.exit_code(), 2);
        assert_eq!(sim.state(), before);
    }
}
