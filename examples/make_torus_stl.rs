//! Writes the bundled mesh `cases/torus.stl` (binary STL), a closed, tilted torus for 3D cases
//! and the geometry tests: `cargo run --release --features examples --example make_torus_stl [path]`.

use sph::geometry::generate;

fn main() -> std::io::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "cases/torus.stl".into());
    let tris = generate::bundled_torus();
    generate::write_binary_stl(path.as_ref(), &tris)?;
    println!("{path}: {} triangles", tris.len());
    Ok(())
}
