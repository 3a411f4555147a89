//! What a case will cost, known before anything runs: the run time estimate `check` prints.
//! (The particle limit is `Case::check_particle_limit`.)

use crate::case::{Case, Physics};

/// The throughput assumed for the estimate, in particle-steps per second: round figures of
/// what the bundled cases reach on a current desktop (2D heat, 2D fluid, 3D).
pub fn assumed_throughput(case: &Case) -> f64 {
    match (case.dim, case.physics) {
        (2, Physics::Heat) => 5e6,
        (2, Physics::Fluid) => 2e6,
        _ => 5e5,
    }
}

/// Estimated wall seconds for `steps` steps.
pub fn estimated_seconds(case: &Case, steps: f64) -> f64 {
    crate::setup::lattice::estimated_particles(case) as f64 * steps / assumed_throughput(case)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CASE: &str = "name = \"t\"\nphysics = \"heat\"\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n[particles]\ndx = 0.1\n[time]\nend = 1.0\n";

    #[test]
    fn the_estimate_divides_particle_steps_by_the_throughput() {
        let case = Case::parse(CASE, "t.toml", &[]).unwrap();
        assert_eq!(estimated_seconds(&case, 5e6 / 256.0), 1.0);
    }
}
