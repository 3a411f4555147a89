//! The time to write one snapshot (.vtu) of a 1e6-particle 2D fluid (docs/performance.md):
//! the bench case fluid-2d-1e6 (poiseuille-pysph on the unit square, 1000 x 1000 fluid and
//! its wall layers), its velocity, density and pressure set to values with every digit in use,
//! encoded by `vtk::particles_vtu` and written to the temporary folder, three times.
//! Run: `cargo run --release --features examples --example vtu_write_time`.

use std::time::Instant;

use sph::case::{Case, Override};
use sph::output::{vtk, write_atomic};

fn main() -> sph::Result<()> {
    let text = sph::base::bundled::Bundled::find("poiseuille-pysph")
        .expect("bundled case")
        .text;
    let overrides: Vec<Override> = ["particles.dx=1e-3", "domain.max=[1.0, 1.0]"]
        .iter()
        .map(|s| Override::parse(s))
        .collect::<sph::Result<_>>()?;
    let case = Case::parse(text, "poiseuille-pysph", &overrides)?;
    let mut sim = sph::Simulation::<2>::new(&case)?;
    let p = &mut sim.particles;
    // A flow's values, not zeros: a text encoder's time depends on the digits.
    for i in 0..p.len() {
        let s = (i as f64 * 0.618_033_988_749_895).sin();
        p.v[i] = [1.25e-5 * s, 3.0e-7 * s * s];
        p.rho[i] = 1000.0 * (1.0 + 1e-3 * s);
        p.p[i] = 0.1 * s;
    }
    let path = std::env::temp_dir().join("sph_vtu_write_time.vtu");
    let mut times = Vec::new();
    for _ in 0..3 {
        let start = Instant::now();
        let bytes = vtk::particles_vtu(&sim.particles);
        let encoded = start.elapsed().as_secs_f64();
        write_atomic(&path, bytes.as_ref())?;
        let total = start.elapsed().as_secs_f64();
        println!(
            "{} particles: encode {encoded:.3} s, encode + write {total:.3} s, {} bytes",
            sim.particles.len(),
            bytes.len()
        );
        times.push(total);
    }
    times.sort_by(f64::total_cmp);
    println!("median encode + write {:.3} s", times[1]);
    std::fs::remove_file(&path).map_err(|e| sph::Error::io(&path, e))?;
    Ok(())
}
