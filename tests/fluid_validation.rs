//! Poiseuille and Couette flow against the Morris et al. 1997 series (issue: viscous flow).
//! At the bundled 40 particles across each run takes a few seconds in release mode.

use crate::common;

use common::{assert_profiles_within, run_bundled, run_bundled_in};

#[test]
fn poiseuille_at_40_across() {
    let s = run_bundled("poiseuille", &[]);
    assert_eq!(s.profiles.len(), 4);
    assert_profiles_within(&s, 0.01, 0.02);
    assert!(s.max_density_deviation.unwrap() < 0.01);
}

#[test]
fn couette_at_40_across() {
    let s = run_bundled("couette", &[]);
    assert_eq!(s.profiles.len(), 4);
    assert_profiles_within(&s, 0.01, 0.02);
    assert!(s.max_density_deviation.unwrap() < 0.01);
}

#[test]
fn poiseuille_with_other_viscosity_force_and_width() {
    // L = 2 mm, nu = 4e-6, F = 6e-4: v0 = F L^2 / (8 nu) = 7.5e-5, c0 = 10 v0; the diffusion
    // time L^2/nu = 1 s is unchanged, so the same comparison times apply.
    let s = run_bundled(
        "poiseuille",
        &[
            "domain.max=[1.0e-3, 2.0e-3]",
            "particles.dx=5e-5",
            "material.kinematic_viscosity=4e-6",
            "material.sound_speed=7.5e-4",
            "forces.body=[6e-4, 0.0]",
        ],
    );
    assert_profiles_within(&s, 0.01, 0.02);
}

#[test]
fn couette_with_other_viscosity_speed_and_width() {
    // L = 0.5 mm, nu = 2.5e-7 (diffusion time 1 s), V0 = 4e-5, c0 = 10 V0.
    let s = run_bundled(
        "couette",
        &[
            "domain.max=[0.25e-3, 0.5e-3]",
            "particles.dx=1.25e-5",
            "material.kinematic_viscosity=2.5e-7",
            "material.sound_speed=4e-4",
            "boundary.top.velocity=[4e-5, 0.0]",
        ],
    );
    assert_profiles_within(&s, 0.01, 0.02);
}

/// u averaged over each lattice row (spacing dx) of particles at the final time, from
/// profile.csv, as (row, u).
fn final_rows(dir: &std::path::Path, dx: f64) -> Vec<(i64, f64)> {
    let text = std::fs::read_to_string(dir.join("profile.csv")).unwrap();
    let rows: Vec<[f64; 4]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let t_end = rows.last().unwrap()[0];
    let mut by_row: std::collections::BTreeMap<i64, (f64, usize)> = Default::default();
    for r in rows.iter().filter(|r| r[0] == t_end) {
        let e = by_row.entry((r[1] / dx - 0.5).round() as i64).or_default();
        e.0 += r[2];
        e.1 += 1;
    }
    by_row
        .into_iter()
        .map(|(row, (u, n))| (row, u / n as f64))
        .collect()
}

#[test]
fn poiseuille_in_3d_matches_2d_and_the_series() {
    // 20 particles across (the bundled 40 take minutes in 3D): the 3D channel, periodic in x
    // and z, follows the same series as the 2D one. Plain SPH at 20 across is measured at
    // L2 1.4 % (2D) and 1.2 % (3D) at steady state, most of it the lattice bias of the
    // eta^2 guard in the viscous term (docs/equations.md §1).
    let (d2, d3) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let s2 = run_bundled_in("poiseuille", &["particles.dx=5e-5"], d2.path());
    let s3 = run_bundled_in(
        "poiseuille-3d",
        &["particles.dx=5e-5", "domain.max=[0.5e-3, 1.0e-3, 0.5e-3]"],
        d3.path(),
    );
    assert_eq!(s3.dimension, 3);
    assert_profiles_within(&s3, 0.015, 0.025);
    let (r2, r3) = (final_rows(d2.path(), 5e-5), final_rows(d3.path(), 5e-5));
    assert_eq!(r2.len(), 20);
    assert_eq!(r2.len(), r3.len());
    let v0 = 1.25e-5;
    for ((y2, u2), (y3, u3)) in r2.iter().zip(&r3) {
        assert_eq!(y2, y3);
        assert!((u2 - u3).abs() < 5e-3 * v0, "row {y2}: 2D {u2} vs 3D {u3}");
    }
    assert!(s2.error.unwrap().l2_relative < 0.015);
}

/// Gravity g along -y in the Poiseuille channel (walls at y = 0 and y = L, periodic x),
/// started from the hydrostatic density: every term of Eq. 5 is non-zero (the pressure
/// gradient balances g, the wall pressures carry the hydrostatic term of Adami et al. Eq. 27)
/// and must cancel, so the fluid stays at rest. Returns (largest |v| over the run, g t_end,
/// largest |rho/rho_hydrostatic - 1|).
fn hydrostatic_channel() -> (f64, f64, f64) {
    use sph::solver::integrate::chosen_dt;
    // c0 ten times the bundled one, so that the 0.1 s run spans 2.5 acoustic times of the
    // wall layers (3 dx / c0) at the viscous step; g L / c0^2 = 1e-3 keeps the fluid
    // nearly incompressible.
    let (c0, length, g) = (1.25e-3, 1.0e-3, 1.5625e-6);
    let bundled = sph::base::bundled::Bundled::find("poiseuille").unwrap();
    let sets = [
        "particles.dx=5e-5".to_string(),
        format!("material.sound_speed={c0}"),
        format!("forces.body=[0.0, -{g}]"),
        "time.end=0.1".to_string(),
        "analytic.solution=none".to_string(),
        "analytic.times=[]".to_string(),
    ];
    let sets: Vec<sph::Override> = sets
        .iter()
        .map(|s| sph::Override::parse(s).unwrap())
        .collect();
    let case = sph::Case::parse(bundled.text, "poiseuille", &sets).unwrap();
    let rho0 = case.material.density;
    let mut sim = sph::Simulation::<2>::new(&case).unwrap();
    // The linear equation of state p = c0^2 (rho - rho0) with dp/dy = -rho g: rho grows
    // exponentially with depth below the top wall, where p = 0.
    let hydrostatic = |y: f64| rho0 * (g * (length - y) / (c0 * c0)).exp();
    let mut state = sim.state();
    let x = state.field("x").unwrap().to_vec();
    let rho: Vec<f64> = x.chunks(2).map(|x| hydrostatic(x[1])).collect();
    let p = rho.iter().map(|rho| c0 * c0 * (rho - rho0)).collect();
    *state.field_mut("rho").unwrap() = rho;
    *state.field_mut("p").unwrap() = p;
    // The equilibrium's rates, which the first kick uses.
    for rate in ["acceleration", "density_rate"] {
        state.field_mut(rate).unwrap().fill(0.0);
    }
    sim.restore(state).unwrap();
    let (dt, _) = chosen_dt(&case);
    let steps = (case.time.end / dt).round() as usize;
    let n = sim.particles.n_material;
    let (mut speed, mut deviation) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        sim.advance(dt).unwrap();
        let p = &sim.particles;
        for i in 0..n {
            speed = speed.max(p.v[i][0].hypot(p.v[i][1]));
            deviation = deviation.max((p.rho[i] / hydrostatic(p.x[i][1]) - 1.0).abs());
        }
    }
    (speed, g * steps as f64 * dt, deviation)
}

#[test]
fn a_hydrostatic_channel_stays_at_rest() {
    let (speed, free_fall, deviation) = hydrostatic_channel();
    // Measured: largest |v| 6.5e-4 g t_end (the lattice's residual of the discrete balance,
    // at 10 x 20 particles). A pressure term of the wrong sign doubles the pull (|v| near
    // 2 g t); wall pressures without their hydrostatic term, or with it of the wrong sign,
    // leave the wall layer unbalanced by rho g per particle depth.
    assert!(
        speed < 2e-3 * free_fall,
        "largest |v| {speed:e} = {:e} g t_end",
        speed / free_fall
    );
    // Measured 3.4e-8, against the hydrostatic variation g L / c0^2 = 1e-3 across the channel.
    assert!(
        deviation < 1e-6,
        "largest |rho / rho_hydrostatic - 1| {deviation:e}"
    );
}
