//! Geometry of the bodies in a case file: shapes as signed distance functions.
//!
//! A [`Shape`] answers, for a point given as a slice of 2 or 3 coordinates, its signed distance
//! (negative inside), the outward normal there, its bounding box and, where known exactly, its
//! volume (area in 2D). A lattice point is inside a shape where its signed distance is negative.
//! [`RawShape`] is the `shape` key of a body as written in the case file; [`RawShape::build`]
//! checks it and builds the shape.
//!
//! Files: `shape.rs` (the enum, primitives and CSG), `polygon.rs` (2D outlines), `mesh.rs`
//! (closed triangle meshes from STL), `bvh.rs` (the mesh's search tree), `raw.rs` (parsing),
//! `generate.rs` (meshes made in code: tests and the bundled `cases/torus.stl`).

pub mod bvh;
pub mod generate;
pub mod mesh;
pub mod polygon;
pub mod raw;
pub mod shape;

pub use mesh::TriangleMesh;
pub use polygon::Polygon;
pub use raw::RawShape;
pub use shape::{BoxFace, Shape};

/// Small vector helpers shared by the files of this module.
pub(crate) mod v3 {
    pub type V = [f64; 3];

    #[inline]
    pub fn sub(a: V, b: V) -> V {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    #[inline]
    pub fn add(a: V, b: V) -> V {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
    #[inline]
    pub fn scale(a: V, s: f64) -> V {
        [a[0] * s, a[1] * s, a[2] * s]
    }
    #[inline]
    pub fn dot(a: V, b: V) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    #[inline]
    pub fn cross(a: V, b: V) -> V {
        crate::base::vector::cross(&a, &b)
    }
    #[inline]
    pub fn norm(a: V) -> f64 {
        dot(a, a).sqrt()
    }
}
