//! Closed triangle meshes: read from ASCII or binary STL, checked to be closed, with the exact
//! distance to the triangles and a robust inside test.
//!
//! Signed distance = distance to the nearest triangle (found with the [`Bvh`]), negative
//! inside. The sign: when the nearest point lies in the interior of a triangle, the segment
//! from the query to it crosses no other triangle (it would be nearer), so the side of that
//! triangle's plane is the answer. Otherwise (nearest point on an edge or a vertex, where the
//! faces' normals disagree) three rays in fixed, not axis-aligned directions count their
//! crossings and the parity of the majority decides; a ray grazing an edge or a vertex can
//! miscount, and three of them agree but for a point on the surface itself.

use super::bvh::{Bvh, box_distance2};
use super::v3::{V, add, cross, dot, norm, scale, sub};
use std::collections::HashMap;
use std::path::Path;

/// One triangle: three vertices.
pub type Triangle = [V; 3];

/// A closed, consistently oriented triangle mesh (normals pointing out).
#[derive(Debug, Clone)]
pub struct TriangleMesh {
    /// Stored in the tree's order.
    triangles: Vec<Triangle>,
    /// Unit outward normals.
    normals: Vec<V>,
    /// Each triangle's bounding box, a cheap test before the exact distance.
    boxes: Vec<(V, V)>,
    bvh: Bvh,
    min: V,
    max: V,
    volume: f64,
}

/// Where on a triangle the nearest point lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Feature {
    Interior,
    EdgeOrVertex,
}

/// Ray directions for the inside vote: fixed, mutually far apart and far from the axes and the
/// diagonals, so that lattice points and axis-aligned meshes rarely send one through an edge.
const RAYS: [V; 3] = [
    [0.573_462_344, 0.691_783_452, 0.438_711_563],
    [-0.662_139_205, 0.301_652_987, 0.686_039_442],
    [0.219_437_121, -0.858_302_641, 0.463_862_117],
];

impl TriangleMesh {
    /// Reads an STL file, ASCII or binary. The message of an error says what is wrong, with
    /// the path.
    pub fn load(path: &Path) -> Result<TriangleMesh, String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        TriangleMesh::from_stl(bytes, &path.display().to_string())
    }

    /// Reads the bytes of an STL file, ASCII or binary; `name` names it in messages.
    pub fn from_stl(bytes: Vec<u8>, name: &str) -> Result<TriangleMesh, String> {
        let triangles =
            parse_stl(bytes).map_err(|e| format!("{name} is not a valid STL file: {e}"))?;
        TriangleMesh::from_triangles(triangles).map_err(|e| format!("mesh {name}: {e}"))
    }

    /// Builds a mesh from triangles. It must be closed: after merging equal vertices, every edge
    /// is shared by exactly two triangles, traversed in opposite directions (a consistent
    /// orientation). Either orientation is accepted; the triangles are flipped to point out if
    /// the enclosed volume comes out negative.
    pub fn from_triangles(mut triangles: Vec<Triangle>) -> Result<TriangleMesh, String> {
        if triangles.is_empty() {
            return Err("has no triangles".into());
        }
        if triangles.iter().flatten().flatten().any(|c| !c.is_finite()) {
            return Err("has a vertex with a non-finite coordinate".into());
        }
        check_closed(&triangles)?;
        // Divergence theorem: V = sum over triangles of a . (b x c) / 6 (the signed volumes of
        // the tetrahedra the triangles span with the origin).
        let mut volume: f64 = triangles
            .iter()
            .map(|[a, b, c]| dot(*a, cross(*b, *c)) / 6.0)
            .sum();
        if volume < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
            volume = -volume;
        }
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for p in triangles.iter().flatten() {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        let extent = (0..3).map(|k| max[k] - min[k]).fold(0.0, f64::max);
        if volume <= 1e-12 * extent.powi(3) {
            return Err("encloses no volume".into());
        }
        let boxes: Vec<(V, V)> = triangles
            .iter()
            .map(|[a, b, c]| {
                (
                    [0, 1, 2].map(|k| a[k].min(b[k]).min(c[k])),
                    [0, 1, 2].map(|k| a[k].max(b[k]).max(c[k])),
                )
            })
            .collect();
        let (bvh, order) = Bvh::build(&boxes);
        let triangles: Vec<Triangle> = order.iter().map(|&i| triangles[i]).collect();
        let boxes: Vec<(V, V)> = order.iter().map(|&i| boxes[i]).collect();
        let mut normals = Vec::with_capacity(triangles.len());
        for (i, [a, b, c]) in triangles.iter().enumerate() {
            let n = cross(sub(*b, *a), sub(*c, *a));
            let len = norm(n);
            let longest = norm(sub(*b, *a))
                .max(norm(sub(*c, *a)))
                .max(norm(sub(*c, *b)));
            if len <= 1e-12 * longest * longest {
                return Err(format!(
                    "triangle {} has zero area (vertices {a:?}, {b:?}, {c:?})",
                    order[i] + 1
                ));
            }
            normals.push(scale(n, 1.0 / len));
        }
        Ok(TriangleMesh {
            triangles,
            normals,
            boxes,
            bvh,
            min,
            max,
            volume,
        })
    }

    /// The triangles, oriented outward (in the search tree's order, not the file's).
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// Enclosed volume (divergence theorem), exact for the triangles.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Bounding box of the vertices.
    pub fn bounds(&self) -> (V, V) {
        (self.min, self.max)
    }

    /// Signed distance to the surface: exact distance to the nearest triangle, negative
    /// inside.
    pub fn signed_distance(&self, x: V) -> f64 {
        let (d2, i) = self.nearest(x);
        let d = d2.sqrt();
        if self.inside_near(x, i) { -d } else { d }
    }

    /// Unit outward normal: the gradient of the signed distance, (x - p) / |x - p| outside and
    /// (p - x) / |x - p| inside with p the nearest surface point; on the surface itself (|x -
    /// p| below 1e-12 of the mesh's size), the nearest triangle's normal.
    pub fn normal(&self, x: V) -> V {
        let (_, i) = self.nearest(x);
        let (p, _) = closest_on_triangle(x, &self.triangles[i]);
        let r = sub(x, p);
        let d = norm(r);
        let size = norm(sub(self.max, self.min));
        if d <= 1e-12 * size {
            return self.normals[i];
        }
        let s = if self.inside_near(x, i) { -1.0 } else { 1.0 };
        scale(r, s / d)
    }

    /// Whether `x` is inside, by the majority of three rays' crossing parities.
    pub fn contains_by_rays(&self, x: V) -> bool {
        let odd = RAYS
            .iter()
            .filter(|d| self.crossings(x, **d) % 2 == 1)
            .count();
        odd >= 2
    }

    /// (squared distance, triangle) of the nearest triangle.
    fn nearest(&self, x: V) -> (f64, usize) {
        self.bvh.nearest(&x, |i, best| {
            let (lo, hi) = &self.boxes[i];
            let bound = box_distance2(lo, hi, &x);
            if bound >= best {
                return bound;
            }
            let (p, _) = closest_on_triangle(x, &self.triangles[i]);
            let r = sub(x, p);
            dot(r, r)
        })
    }

    /// Inside test for a point whose nearest triangle is `i`.
    fn inside_near(&self, x: V, i: usize) -> bool {
        let (p, feature) = closest_on_triangle(x, &self.triangles[i]);
        match feature {
            Feature::Interior => dot(sub(x, p), self.normals[i]) < 0.0,
            Feature::EdgeOrVertex => self.contains_by_rays(x),
        }
    }

    /// Number of triangles the ray x + t dir, t > 0, crosses.
    fn crossings(&self, x: V, dir: V) -> usize {
        let inv = dir.map(|c| 1.0 / c);
        let mut count = 0;
        self.bvh.along_ray(&x, &inv, |i| {
            if ray_hits_triangle(x, dir, &self.triangles[i]) {
                count += 1;
            }
        });
        count
    }
}

/// Closest point on triangle abc to p, and whether it lies in the triangle's interior
/// (Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the vertices, then the
/// edges, else the face, from barycentric coordinates).
fn closest_on_triangle(p: V, [a, b, c]: &Triangle) -> (V, Feature) {
    let (a, b, c) = (*a, *b, *c);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::EdgeOrVertex);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::EdgeOrVertex);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (add(a, scale(ab, v)), Feature::EdgeOrVertex);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::EdgeOrVertex);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (add(a, scale(ac, w)), Feature::EdgeOrVertex);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (add(b, scale(sub(c, b), w)), Feature::EdgeOrVertex);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (add(a, add(scale(ab, v), scale(ac, w))), Feature::Interior)
}

/// Whether the ray o + t d, t > 0, meets triangle abc (Moller & Trumbore 1997: solve for the
/// ray parameter and two barycentric coordinates with Cramer's rule).
fn ray_hits_triangle(o: V, d: V, [a, b, c]: &Triangle) -> bool {
    let e1 = sub(*b, *a);
    let e2 = sub(*c, *a);
    let p = cross(d, e2);
    let det = dot(e1, p);
    if det == 0.0 {
        return false;
    }
    let inv = 1.0 / det;
    let s = sub(o, *a);
    let u = dot(s, p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    dot(e2, q) * inv > 0.0
}

/// Every edge shared by exactly two triangles, traversed in opposite directions by them.
/// Vertices are merged when their coordinates are equal (the STL convention).
fn check_closed(triangles: &[Triangle]) -> Result<(), String> {
    // +0.0 turns -0.0 into 0.0, so that the two zeros merge.
    let key = |p: &V| p.map(|c| (c + 0.0).to_bits());
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let mut points: Vec<V> = Vec::new();
    let mut id = |p: &V| {
        *ids.entry(key(p)).or_insert_with(|| {
            points.push(*p);
            points.len() as u32 - 1
        })
    };
    // Undirected edge (low, high) -> (uses, uses low -> high minus uses high -> low).
    let mut edges: HashMap<(u32, u32), (u32, i32)> = HashMap::with_capacity(triangles.len() * 2);
    for (t, tri) in triangles.iter().enumerate() {
        let v = [id(&tri[0]), id(&tri[1]), id(&tri[2])];
        if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
            return Err(format!("triangle {} has a repeated vertex", t + 1));
        }
        for k in 0..3 {
            let (p, q) = (v[k], v[(k + 1) % 3]);
            let e = edges.entry((p.min(q), p.max(q))).or_insert((0, 0));
            e.0 += 1;
            e.1 += if p < q { 1 } else { -1 };
        }
    }
    let mut bad: Vec<_> = edges.iter().filter(|(_, (n, _))| *n != 2).collect();
    if !bad.is_empty() {
        bad.sort_by_key(|(e, _)| **e);
        let ((p, q), (n, _)) = bad[0];
        return Err(format!(
            "is not closed: {} edge(s) not shared by exactly two triangles, e.g. the edge from \
             {:?} to {:?} belongs to {n}",
            bad.len(),
            points[*p as usize],
            points[*q as usize]
        ));
    }
    let mut flipped: Vec<_> = edges.iter().filter(|(_, (_, s))| *s != 0).collect();
    if !flipped.is_empty() {
        flipped.sort_by_key(|(e, _)| **e);
        let ((p, q), _) = flipped[0];
        return Err(format!(
            "is not consistently oriented: the two triangles at the edge from {:?} to {:?} run \
             it in the same direction",
            points[*p as usize], points[*q as usize]
        ));
    }
    Ok(())
}

/// Triangles of an STL file. Binary when the size matches the triangle count in the header
/// (84 + 50 n bytes: some binary files start with "solid" too), else ASCII.
fn parse_stl(mut bytes: Vec<u8>) -> Result<Vec<Triangle>, String> {
    let binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        84 + 50 * n == bytes.len() as u64
    };
    if binary {
        // stl_io decides by the header: blank it so a "solid..." header reads as binary.
        bytes[..80].fill(0);
    } else {
        if !bytes.starts_with(b"solid") {
            return Err(
                "neither ASCII (no leading \"solid\") nor binary (its size is not \
                 84 + 50 x the triangle count in its header)"
                    .into(),
            );
        }
        // stl_io wants "solid <name>"; allow an unnamed solid.
        if bytes.get(5).is_some_and(|b| *b == b'\n' || *b == b'\r') {
            bytes.insert(5, b' ');
        }
    }
    let mut cursor = std::io::Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| e.to_string())?;
    let mut triangles = Vec::new();
    for t in reader {
        let t = t.map_err(|e| e.to_string())?;
        triangles.push(t.vertices.map(|v| v.0.map(f64::from)));
    }
    Ok(triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Shape;
    use crate::geometry::generate::{
        bundled_torus, cuboid, icosphere, rotate, write_ascii_stl, write_binary_stl,
    };
    use rayon::prelude::*;

    /// Lattice points at min + (i + 1/2) dx over the bounds (padded by one spacing) with
    /// negative signed distance, times dx^3.
    fn lattice_volume(m: &TriangleMesh, dx: f64) -> f64 {
        let (lo, hi) = m.bounds();
        let lo = lo.map(|c| c - dx);
        let n = [0, 1, 2].map(|k| ((hi[k] + dx - lo[k]) / dx).ceil() as usize);
        let inside: usize = (0..n[2])
            .into_par_iter()
            .map(|k| {
                let mut count = 0;
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let x = [i, j, k].map(|c| c as f64 + 0.5);
                        let x = [0, 1, 2].map(|a| lo[a] + x[a] * dx);
                        count += (m.signed_distance(x) < 0.0) as usize;
                    }
                }
                count
            })
            .sum();
        inside as f64 * dx.powi(3)
    }

    fn points(n: usize, lo: f64, hi: f64) -> impl Iterator<Item = V> {
        // A deterministic scatter (additive recurrence with the plastic number's inverses).
        let a = [0.754_877_666_2, 0.569_840_290_9, 0.430_159_709_1];
        (0..n).map(move |i| a.map(|ak| lo + (hi - lo) * ((0.5 + ak * i as f64) % 1.0)))
    }

    #[test]
    fn a_cube_mesh_has_the_box_distance_volume_and_normals() {
        let m = TriangleMesh::from_triangles(cuboid([0.0, 0.0, 0.0], [1.0, 2.0, 3.0])).unwrap();
        let b = Shape::Box {
            min: vec![0.0; 3],
            max: vec![1.0, 2.0, 3.0],
        };
        assert_eq!(m.volume(), 6.0);
        assert_eq!(m.bounds(), ([0.0; 3], [1.0, 2.0, 3.0]));
        for x in
            points(5000, -1.5, 4.5).chain([[2.0, 3.0, 4.0], [-1.0, -1.0, 1.5], [0.5, 1.0, 1.5]])
        {
            let (dm, db) = (m.signed_distance(x), b.signed_distance(&x));
            assert!((dm - db).abs() < 1e-12, "{x:?}: {dm} vs {db}");
            if db.abs() > 1e-3 {
                let (nm, nb) = (m.normal(x), b.normal(&x));
                assert!(
                    (0..3).all(|k| (nm[k] - nb[k]).abs() < 1e-9) || db < 0.0,
                    "{x:?}"
                );
            }
        }
        // On a face: the face's normal.
        assert_eq!(m.normal([0.5, 1.0, 3.0]), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_rotated_cube_mesh_matches_the_rotated_box() {
        let (axis, angle, origin) = ([0.3, -0.5, 0.8], 0.7, [0.5, 0.5, 0.5]);
        let m =
            TriangleMesh::from_triangles(rotate(&cuboid([0.0; 3], [1.0; 3]), origin, axis, angle))
                .unwrap();
        let b = Shape::Box {
            min: vec![0.0; 3],
            max: vec![1.0; 3],
        };
        assert!((m.volume() - 1.0).abs() < 1e-12);
        for x in points(3000, -1.0, 2.0) {
            // The point in the box's own frame: rotated back.
            let back = rotate(&[[x, x, x]], origin, axis, -angle)[0][0];
            let (dm, db) = (m.signed_distance(x), b.signed_distance(&back));
            assert!((dm - db).abs() < 1e-12, "{x:?}: {dm} vs {db}");
        }
    }

    #[test]
    fn stl_files_binary_and_ascii_load_to_the_same_mesh() {
        let dir = tempfile::tempdir().unwrap();
        let cube = cuboid([-1.0, 0.0, 0.5], [1.5, 2.0, 4.0]);
        let sphere = icosphere([0.3, -0.2, 0.1], 10.0, 3);
        for (name, tris, exact) in [
            ("cube", &cube, Some(2.5 * 2.0 * 3.5)),
            ("sphere", &sphere, None),
        ] {
            let bin = dir.path().join(format!("{name}.stl"));
            let ascii = dir.path().join(format!("{name}-ascii.stl"));
            write_binary_stl(&bin, tris).unwrap();
            write_ascii_stl(&ascii, tris).unwrap();
            let a = TriangleMesh::load(&bin).unwrap();
            let b = TriangleMesh::load(&ascii).unwrap();
            assert_eq!(a.triangles().len(), tris.len());
            assert_eq!(a.volume(), b.volume());
            if let Some(v) = exact {
                assert!((a.volume() - v).abs() < 1e-12 * v, "{} vs {v}", a.volume());
            }
            for x in points(200, -12.0, 12.0) {
                assert_eq!(a.signed_distance(x), b.signed_distance(x));
            }
        }
    }

    #[test]
    fn a_lattice_fills_an_icosphere_to_its_volume() {
        // Radius 10 dx; the lattice count matches the mesh's own volume within 2%.
        let dx = 0.1;
        let m = TriangleMesh::from_triangles(icosphere([0.013, -0.021, 0.007], 1.0, 4)).unwrap();
        let exact = 4.0 / 3.0 * std::f64::consts::PI;
        assert!(m.volume() < exact && m.volume() > 0.99 * exact);
        let filled = lattice_volume(&m, dx);
        assert!(
            (filled / m.volume() - 1.0).abs() < 0.02,
            "{filled} vs {}",
            m.volume()
        );
        // Sign by the shortcut and by the rays agree away from the surface.
        for x in points(2000, -1.3, 1.3) {
            let d = m.signed_distance(x);
            if d.abs() > 1e-6 {
                assert_eq!(d < 0.0, m.contains_by_rays(x), "{x:?}");
            }
        }
    }

    #[test]
    fn the_bundled_torus_is_closed_and_fills_to_its_volume() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/torus.stl");
        let m = TriangleMesh::load(&path).unwrap();
        // The file is what the generator makes (up to the f32 rounding of STL).
        let made = TriangleMesh::from_triangles(bundled_torus()).unwrap();
        assert_eq!(m.triangles().len(), 1920);
        assert!((m.volume() / made.volume() - 1.0).abs() < 1e-6);
        // 20 points across the tube radius 0.5.
        let filled = lattice_volume(&m, 0.5 / 20.0);
        assert!(
            (filled / m.volume() - 1.0).abs() < 0.02,
            "{filled} vs {}",
            m.volume()
        );
        assert!(std::fs::metadata(&path).unwrap().len() < 200_000);
    }

    #[test]
    fn bad_meshes_are_rejected_with_a_reason() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nowhere.stl");
        let e = TriangleMesh::load(&missing).unwrap_err();
        assert!(
            e.contains("cannot read") && e.contains("nowhere.stl"),
            "{e}"
        );

        let garbage = dir.path().join("garbage.stl");
        std::fs::write(&garbage, b"this is not an STL file").unwrap();
        let e = TriangleMesh::load(&garbage).unwrap_err();
        assert!(e.contains("garbage.stl is not a valid STL file"), "{e}");
        let bad_ascii = dir.path().join("bad-ascii.stl");
        std::fs::write(
            &bad_ascii,
            b"solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0\n",
        )
        .unwrap();
        let e = TriangleMesh::load(&bad_ascii).unwrap_err();
        assert!(e.contains("is not a valid STL file"), "{e}");

        let empty = dir.path().join("empty.stl");
        write_binary_stl(&empty, &[]).unwrap();
        assert!(
            TriangleMesh::load(&empty)
                .unwrap_err()
                .contains("has no triangles")
        );

        // An open box: the top face's two triangles missing.
        let mut open = cuboid([0.0; 3], [1.0; 3]);
        open.truncate(10);
        let path = dir.path().join("open.stl");
        write_binary_stl(&path, &open).unwrap();
        let e = TriangleMesh::load(&path).unwrap_err();
        assert!(
            e.contains("open.stl") && e.contains("is not closed: 4 edge(s)"),
            "{e}"
        );

        let mut flipped = cuboid([0.0; 3], [1.0; 3]);
        flipped[3].swap(1, 2);
        let e = TriangleMesh::from_triangles(flipped).unwrap_err();
        assert!(e.contains("not consistently oriented"), "{e}");

        // Inside out is fine: the orientation is fixed.
        let mut inverted = cuboid([0.0; 3], [1.0; 3]);
        inverted.iter_mut().for_each(|t| t.swap(0, 1));
        let m = TriangleMesh::from_triangles(inverted).unwrap();
        assert!((m.volume() - 1.0).abs() < 1e-12);
        assert!(m.signed_distance([0.5; 3]) < 0.0 && m.normal([0.5, 0.5, 1.5]) == [0.0, 0.0, 1.0]);
    }
}
