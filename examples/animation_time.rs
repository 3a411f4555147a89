//! The time to draw animation.gif of 60 snapshots of 19 575 particles (docs/performance.md):
//! poiseuille-pysph on the unit square at dx = 1/135, its snapshots written with the parabolic
//! profile growing frame by frame to a temporary folder, then `draw_animation` three times.
//! Run: `cargo run --release --features examples --example animation_time`.

use std::time::Instant;

use sph::case::{Case, Override};
use sph::output::{animation, vtk, write_atomic};

const FRAMES: usize = 60;

fn main() -> sph::Result<()> {
    let text = sph::base::bundled::Bundled::find("poiseuille-pysph")
        .expect("bundled case")
        .text;
    let overrides: Vec<Override> = [
        "particles.dx=0.007407407407407408",
        "domain.max=[1.0, 1.0]",
        "output.interval=0.1",
    ]
    .iter()
    .map(|s| Override::parse(s))
    .collect::<sph::Result<_>>()?;
    let case = Case::parse(text, "poiseuille-pysph", &overrides)?;
    let mut sim = sph::Simulation::<2>::new(&case)?;
    let dir = std::env::temp_dir().join("sph_animation_time");
    sph::output::create_dir(&dir)?;
    let mut snapshots = Vec::new();
    for k in 0..FRAMES {
        let p = &mut sim.particles;
        for i in 0..p.n_material {
            let y = p.x[i][1];
            p.v[i] = [1e-4 * y * (1.0 - y) * k as f64 / FRAMES as f64, 0.0];
        }
        let file = format!("frame_{k:06}.vtu");
        write_atomic(&dir.join(&file), &vtk::particles_vtu(&sim.particles))?;
        snapshots.push((0.1 * k as f64, file));
    }
    let mut times = Vec::new();
    for _ in 0..3 {
        let start = Instant::now();
        animation::draw_animation(&dir, &case, &snapshots)?;
        times.push(start.elapsed().as_secs_f64());
        println!(
            "{} particles, {FRAMES} frames: {:.2} s",
            sim.particles.len(),
            times.last().expect("timed")
        );
    }
    times.sort_by(f64::total_cmp);
    println!("median {:.2} s", times[1]);
    std::fs::remove_dir_all(&dir).map_err(|e| sph::Error::io(&dir, e))
}
