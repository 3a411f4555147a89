//! Conservation to round-off: mass (fluid), momentum (fully periodic fluid, pairwise forces
//! are antisymmetric) and energy (insulated heat, pairwise fluxes are antisymmetric).

use sph::Simulation as Sim;
use sph::base::rng::SplitMix64;
use sph::case::{Case, Override};
use sph::solver::integrate::chosen_dt;

/// A 1 mm square of fluid, 10 x 10 jittered particles, periodic on all four sides, no force.
const PERIODIC_FLUID: &str = r#"name = "periodic-box"
physics = "fluid"
[domain]
min = [0.0, 0.0]
max = [1.0e-3, 1.0e-3]
[particles]
dx = 1.0e-4
kernel = "quintic"
h_ratio = 1.0
jitter = 0.1
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "periodic"
[boundary.top]
type = "periodic"
[material]
kinematic_viscosity = 1e-6
sound_speed = 1e-3
[time]
end = 1.0
"#;

/// A unit square of conductor, 12 x 12 jittered particles, every side insulated (the default).
const INSULATED_HEAT: &str = r#"name = "insulated-box"
physics = "heat"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
[particles]
dx = 0.0833333333333333333
jitter = 0.2
[material]
density = 1.0
[time]
end = 1.0
"#;

fn case(text: &str, sets: &[&str]) -> Case {
    let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Case::parse(text, "conservation", &o).unwrap()
}

fn march(sim: &mut Sim<2>, steps: usize) {
    let (dt, _) = chosen_dt(&sim.case);
    for _ in 0..steps {
        sim.advance(dt).unwrap();
    }
}

fn total_momentum(sim: &Sim<2>) -> ([f64; 2], f64) {
    let p = &sim.particles;
    let (mut total, mut scale) = ([0.0; 2], 0.0);
    for (m, v) in p.mass.iter().zip(&p.v).take(p.n_material) {
        for (t, vk) in total.iter_mut().zip(v) {
            *t += m * vk;
            scale += m * vk.abs();
        }
    }
    (total, scale)
}

/// What "mass never changes" guards in a weakly compressible solver: each particle carries
/// its mass rho0 dx^2 for ever (continuity changes rho, never m), no particle is lost or
/// copied when the solver stores them in a new order, and the densities stay consistent with
/// the particle count: sum_i m_i / rho_i is the box's area to second order in the
/// compression.
#[test]
fn fluid_mass_stays_with_its_particles_and_fills_the_box() {
    // Cell order at every list rebuild (the reordering a lost or doubled particle would come
    // from); the first build, at t = 0, already stores the jittered lattice in cell order.
    let c = case(PERIODIC_FLUID, &["particles.reorder=true"]);
    let mut sim = Sim::<2>::new(&c).unwrap();
    let n = sim.particles.n_material;
    let area = 1.0e-3 * 1.0e-3;
    let rho0 = c.material.density;
    let m0 = rho0 * c.dx * c.dx;
    assert_eq!(n, 100);
    // A compressing velocity field of about c0 / 10, so that the densities move.
    let mut rng = SplitMix64::new(11);
    for v in &mut sim.particles.v[..n] {
        *v = [1e-4 * rng.symmetric(), 1e-4 * rng.symmetric()];
    }
    let mut largest_compression = 0.0f64;
    let mut largest_volume_error = 0.0f64;
    for step in 0..=200 {
        if step > 0 {
            march(&mut sim, 1);
        }
        let p = &sim.particles;
        let mut ids: Vec<usize> = p.id[..n].to_vec();
        ids.sort_unstable();
        assert!(
            ids.iter().copied().eq(0..n),
            "step {step}: the fluid ids are no longer 0..{n} once each"
        );
        for (i, &m) in p.mass[..n].iter().enumerate() {
            assert_eq!(m, m0, "step {step}: particle {} has mass {m}", p.id[i]);
        }
        // n equal masses: the sum is n m0 to a few roundings, and n m0 = rho0 * area.
        let total: f64 = p.mass[..n].iter().sum();
        assert!(
            (total - rho0 * area).abs() <= 1e-14 * rho0 * area,
            "step {step}: total mass {total} vs rho0 * area {}",
            rho0 * area
        );
        let volume: f64 = (0..n).map(|i| p.mass[i] / p.rho[i]).sum();
        largest_volume_error = largest_volume_error.max((volume / area - 1.0).abs());
        for &rho in &p.rho[..n] {
            largest_compression = largest_compression.max((rho / rho0 - 1.0).abs());
        }
    }
    // The densities did move (measured about 1e-2)...
    assert!(
        largest_compression > 1e-3,
        "largest |rho/rho0 - 1| {largest_compression:e}"
    );
    // ...yet their volumes still tile the box: d/dt sum m_i/rho_i is the discrete integral
    // of div v over a periodic box, zero to first order, so the error is second order in the
    // compression: measured 1.9e-5 = 1.0 x (4.4e-3)^2. A particle lost or doubled moves it by
    // 1/n = 1e-2, a mass or density error of first order by about the compression.
    assert!(
        largest_volume_error < 4.0 * largest_compression.powi(2),
        "sum m/rho is off the area by {largest_volume_error:e} (largest compression {largest_compression:e})"
    );
}

#[test]
fn a_periodic_box_keeps_its_momentum() {
    let mut sim = Sim::<2>::new(&case(PERIODIC_FLUID, &[])).unwrap();
    // A random velocity field of about 1e-4 m/s (c0 / 10), with a net drift.
    let mut rng = SplitMix64::new(7);
    for v in &mut sim.particles.v {
        *v = [1e-4 * (0.3 + rng.symmetric()), 1e-4 * rng.symmetric()];
    }
    let (before, scale) = total_momentum(&sim);
    march(&mut sim, 200);
    let (after, _) = total_momentum(&sim);
    for k in 0..2 {
        let drift = (after[k] - before[k]).abs() / scale;
        // Measured about 1e-16: round-off of antisymmetric pair sums.
        assert!(
            drift < 1e-13,
            "momentum[{k}] drifted by {drift:e} of sum m|v|"
        );
    }
}

#[test]
fn an_insulated_conductor_keeps_its_energy() {
    let mut sim = Sim::<2>::new(&case(INSULATED_HEAT, &[])).unwrap();
    let n = sim.particles.n_material;
    for i in 0..n {
        let x = sim.particles.x[i];
        sim.particles.temperature[i] = x[0] + 2.0 * x[1] * x[1];
    }
    sim.refresh_ghosts();
    let c = sim.case.material.specific_heat;
    let energy = |s: &Sim<2>| {
        let p = &s.particles;
        (0..n)
            .map(|i| p.mass[i] * c * p.temperature[i])
            .sum::<f64>()
    };
    let before = energy(&sim);
    let spread = |s: &Sim<2>| {
        let t = &s.particles.temperature[..n];
        t.iter().cloned().fold(f64::MIN, f64::max) - t.iter().cloned().fold(f64::MAX, f64::min)
    };
    let initial_spread = spread(&sim);
    march(&mut sim, 200);
    // Something happened: conduction evened out the field...
    assert!(spread(&sim) < 0.8 * initial_spread);
    // ...without creating or losing heat. An insulated side's ghost of j has T_j and sits where
    // j's mirror image is, so particle i's exchange with ghost(j) equals j's with ghost(i) with
    // the opposite sign: the mirrored ghosts keep the operator symmetric. Measured about 1e-16.
    let drift = (energy(&sim) - before).abs() / before.abs();
    assert!(drift < 1e-13, "energy drifted by {drift:e}");
}
