//! Closed triangle meshes made in code (a box, an icosphere, a torus), a rigid rotation, and
//! STL writers: for tests, and for the bundled `cases/torus.stl` (`examples/make_torus_stl.rs`).
//! All meshes are oriented outward.

use super::mesh::Triangle;
use super::v3::{V, add, cross, norm, scale, sub};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

/// The 12 triangles of the box [min, max].
pub fn cuboid(min: V, max: V) -> Vec<Triangle> {
    let corner = |i: usize| [0, 1, 2].map(|k| if i >> k & 1 == 1 { max[k] } else { min[k] });
    // Each face as four corners in counter-clockwise order seen from outside.
    const FACES: [[usize; 4]; 6] = [
        [0, 4, 6, 2], // x = min
        [1, 3, 7, 5], // x = max
        [0, 1, 5, 4], // y = min
        [2, 6, 7, 3], // y = max
        [0, 2, 3, 1], // z = min
        [4, 5, 7, 6], // z = max
    ];
    FACES
        .iter()
        .flat_map(|f| {
            [
                [corner(f[0]), corner(f[1]), corner(f[2])],
                [corner(f[0]), corner(f[2]), corner(f[3])],
            ]
        })
        .collect()
}

/// An icosahedron subdivided `levels` times, vertices projected onto the sphere (20 4^levels
/// triangles).
pub fn icosphere(center: V, radius: f64, levels: u32) -> Vec<Triangle> {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let unit = |p: V| scale(p, 1.0 / norm(p));
    let mut tris: Vec<Triangle> = {
        let v: Vec<V> = [
            [-1.0, g, 0.0],
            [1.0, g, 0.0],
            [-1.0, -g, 0.0],
            [1.0, -g, 0.0],
            [0.0, -1.0, g],
            [0.0, 1.0, g],
            [0.0, -1.0, -g],
            [0.0, 1.0, -g],
            [g, 0.0, -1.0],
            [g, 0.0, 1.0],
            [-g, 0.0, -1.0],
            [-g, 0.0, 1.0],
        ]
        .into_iter()
        .map(unit)
        .collect();
        const F: [[usize; 3]; 20] = [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        F.iter().map(|f| [v[f[0]], v[f[1]], v[f[2]]]).collect()
    };
    for _ in 0..levels {
        // Midpoints are computed from the same two endpoints in either order, so the two
        // triangles at an edge get bitwise equal vertices.
        let mut cache: HashMap<[u64; 6], V> = HashMap::new();
        let mut mid = |a: V, b: V| {
            let (p, q) = if a < b { (a, b) } else { (b, a) };
            let key = [p[0], p[1], p[2], q[0], q[1], q[2]].map(f64::to_bits);
            *cache
                .entry(key)
                .or_insert_with(|| unit(scale(add(p, q), 0.5)))
        };
        tris = tris
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    tris.iter()
        .map(|t| t.map(|p| add(center, scale(p, radius))))
        .collect()
}

/// A torus about the z axis through the origin: tube radius `r` around a circle of radius
/// `big_r`, `nu` segments around z and `nv` around the tube (2 nu nv triangles).
pub fn torus(big_r: f64, r: f64, nu: usize, nv: usize) -> Vec<Triangle> {
    let tau = std::f64::consts::TAU;
    let point = |i: usize, j: usize| {
        let (u, v) = (
            tau * (i % nu) as f64 / nu as f64,
            tau * (j % nv) as f64 / nv as f64,
        );
        let rho = big_r + r * v.cos();
        [rho * u.cos(), rho * u.sin(), r * v.sin()]
    };
    let mut tris = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            // (i, j) -> (i+1, j) -> (i+1, j+1) runs counter-clockwise seen from outside.
            let (a, b, c, d) = (
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            );
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    tris
}

/// Rotates every vertex by `angle` (radians) about the unit `axis` through `origin`
/// (Rodrigues' rotation formula).
pub fn rotate(tris: &[Triangle], origin: V, axis: V, angle: f64) -> Vec<Triangle> {
    let k = scale(axis, 1.0 / norm(axis));
    let (s, c) = angle.sin_cos();
    let rot = |p: V| {
        let v = sub(p, origin);
        let kv = super::v3::dot(k, v);
        add(
            origin,
            add(
                add(scale(v, c), scale(cross(k, v), s)),
                scale(k, kv * (1.0 - c)),
            ),
        )
    };
    tris.iter().map(|t| t.map(rot)).collect()
}

fn stl_triangle(t: &Triangle) -> stl_io::Triangle {
    let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
    let n = scale(n, 1.0 / norm(n).max(f64::MIN_POSITIVE));
    stl_io::Triangle {
        normal: stl_io::Normal::new(n.map(|c| c as f32)),
        vertices: t.map(|p| stl_io::Vertex::new(p.map(|c| c as f32))),
    }
}

/// Writes binary STL (coordinates rounded to f32, as the format stores them).
pub fn write_binary_stl(path: &Path, tris: &[Triangle]) -> std::io::Result<()> {
    let stl: Vec<stl_io::Triangle> = tris.iter().map(stl_triangle).collect();
    let mut file = std::fs::File::create(path)?;
    stl_io::write_stl(&mut file, stl.iter())
}

/// Writes ASCII STL (stl_io writes binary only), f32 values printed in full.
pub fn write_ascii_stl(path: &Path, tris: &[Triangle]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "solid sph")?;
    for t in tris {
        let s = stl_triangle(t);
        let n = s.normal.0;
        writeln!(out, "  facet normal {:e} {:e} {:e}", n[0], n[1], n[2])?;
        writeln!(out, "    outer loop")?;
        for v in s.vertices {
            writeln!(out, "      vertex {:e} {:e} {:e}", v.0[0], v.0[1], v.0[2])?;
        }
        writeln!(out, "    endloop")?;
        writeln!(out, "  endfacet")?;
    }
    writeln!(out, "endsolid sph")?;
    out.flush()
}

/// The mesh bundled as `cases/torus.stl`: a torus (R = 1, r = 0.5, 40 x 24 segments, 1920
/// triangles) tilted by 0.6 rad about (1, 0.4, 0.2), so that no face is axis aligned.
pub fn bundled_torus() -> Vec<Triangle> {
    rotate(&torus(1.0, 0.5, 40, 24), [0.0; 3], [1.0, 0.4, 0.2], 0.6)
}
