//! The [`Shape`] enum: primitives (box, ball, capped cylinder, polygon, mesh) and CSG
//! (union, intersection, difference), as signed distance functions, negative inside.
//!
//! Primitives give the exact Euclidean distance. CSG combines its parts' distances with min
//! (union), max (intersection) and max(a, -b) (difference). The sign, hence inside/outside, is
//! exact; the magnitude is a bound: never more than the true distance to the combined surface
//! (so a ball of that radius about the point lies wholly inside or wholly outside), equal to it
//! outside a union and inside an intersection, smaller near the corners that CSG creates.
//! Normals are the gradient of that function: the active part's normal (negated for a
//! subtracted part).

use super::mesh::TriangleMesh;
use super::polygon::Polygon;
use std::sync::Arc;

#[derive(Debug, Clone)]
pub enum Shape {
    /// Axis-aligned box, 2D or 3D.
    Box {
        min: Vec<f64>,
        max: Vec<f64>,
    },
    /// Circle in 2D, sphere in 3D.
    Ball {
        center: Vec<f64>,
        radius: f64,
    },
    /// Capped cylinder: `center` is the mid-point of its axis, `axis` a unit vector, `length`
    /// the full length between the caps.
    Cylinder {
        center: [f64; 3],
        axis: [f64; 3],
        radius: f64,
        length: f64,
    },
    Polygon(Polygon),
    Mesh(Arc<TriangleMesh>),
    Union(Vec<Shape>),
    Intersection(Vec<Shape>),
    /// The first minus the others.
    Difference(Vec<Shape>),
}

/// A face of a box: the side of `axis` at its lower (`upper == false`) or upper end. Named
/// like the domain's sides in the case format: left/right (x), bottom/top (y), front/back (z).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BoxFace {
    pub axis: usize,
    pub upper: bool,
}

impl BoxFace {
    const NAMES: [[&'static str; 2]; 3] = [["left", "right"], ["bottom", "top"], ["front", "back"]];

    /// The 2 dim faces of a box in dimension `dim`: left, right, bottom, top(, front, back).
    pub fn all(dim: usize) -> Vec<BoxFace> {
        (0..dim.min(3))
            .flat_map(|axis| [false, true].map(|upper| BoxFace { axis, upper }))
            .collect()
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[self.axis][self.upper as usize]
    }

    /// The face called `name` in dimension `dim` (front/back only in 3D).
    pub fn from_name(name: &str, dim: usize) -> Option<BoxFace> {
        BoxFace::all(dim).into_iter().find(|f| f.name() == name)
    }

    /// Unit outward normal of this face in dimension `dim`.
    pub fn normal(self, dim: usize) -> Vec<f64> {
        let mut n = vec![0.0; dim];
        n[self.axis] = if self.upper { 1.0 } else { -1.0 };
        n
    }
}

/// Sign with 0 counted as positive: the consistent choice at a medial point.
#[inline]
fn sign(v: f64) -> f64 {
    if v < 0.0 { -1.0 } else { 1.0 }
}

/// Distance from (rho, t), rho, t >= 0 measured from a centre, to a 2D box with half sizes
/// (r, h), and its gradient; used by the capped cylinder.
#[inline]
fn box2(rho: f64, t: f64, r: f64, h: f64) -> (f64, [f64; 2]) {
    let q = [rho - r, t - h];
    if q[0] > 0.0 || q[1] > 0.0 {
        let o = [q[0].max(0.0), q[1].max(0.0)];
        let len = o[0].hypot(o[1]);
        (len, [o[0] / len, o[1] / len])
    } else if q[0] >= q[1] {
        (q[0], [1.0, 0.0])
    } else {
        (q[1], [0.0, 1.0])
    }
}

/// A unit vector perpendicular to the unit `a`: the normal at a point on the axis.
fn perpendicular(a: [f64; 3]) -> [f64; 3] {
    // Cross with the coordinate axis least aligned with a.
    let k = (0..3)
        .min_by(|&i, &j| a[i].abs().total_cmp(&a[j].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let c = super::v3::cross(a, e);
    super::v3::scale(c, 1.0 / super::v3::norm(c))
}

fn to3(x: &[f64]) -> [f64; 3] {
    [x[0], x[1], x[2]]
}

fn to2(x: &[f64]) -> [f64; 2] {
    [x[0], x[1]]
}

impl Shape {
    /// Space dimension: 2 or 3 (a CSG takes its first part's).
    pub fn dim(&self) -> usize {
        match self {
            Shape::Box { min, .. } => min.len(),
            Shape::Ball { center, .. } => center.len(),
            Shape::Cylinder { .. } | Shape::Mesh(_) => 3,
            Shape::Polygon(_) => 2,
            Shape::Union(s) | Shape::Intersection(s) | Shape::Difference(s) => {
                s.first().map_or(0, Shape::dim)
            }
        }
    }

    /// Signed distance from `x` (length `dim()`), negative inside. Exact for primitives; for
    /// CSG min / max / max(a, -b), a bound (see the file's comment). An empty union is
    /// nowhere (+infinity), an empty intersection everywhere (-infinity).
    pub fn signed_distance(&self, x: &[f64]) -> f64 {
        debug_assert_eq!(x.len(), self.dim());
        match self {
            Shape::Box { min, max } => {
                // Inigo Quilez's exact box distance: q = |x - c| - h; outside |max(q, 0)|,
                // inside max_k q_k (the nearest face).
                let mut outside = 0.0;
                let mut inside = f64::NEG_INFINITY;
                for k in 0..min.len() {
                    let c = 0.5 * (min[k] + max[k]);
                    let h = 0.5 * (max[k] - min[k]);
                    let q = (x[k] - c).abs() - h;
                    outside += q.max(0.0) * q.max(0.0);
                    inside = inside.max(q);
                }
                outside.sqrt() + inside.min(0.0)
            }
            Shape::Ball { center, radius } => {
                let d2: f64 = x.iter().zip(center).map(|(a, b)| (a - b) * (a - b)).sum();
                d2.sqrt() - radius
            }
            Shape::Cylinder {
                center,
                axis,
                radius,
                length,
            } => {
                // Exact capped cylinder (Quilez): a 2D box in (distance from the axis, distance
                // along it from the mid-point).
                let (rho, t) = cylinder_coordinates(to3(x), *center, *axis);
                box2(rho, t.abs(), *radius, 0.5 * length).0
            }
            Shape::Polygon(p) => p.signed_distance(to2(x)),
            Shape::Mesh(m) => m.signed_distance(to3(x)),
            Shape::Union(s) => s
                .iter()
                .map(|s| s.signed_distance(x))
                .fold(f64::INFINITY, f64::min),
            Shape::Intersection(s) => s
                .iter()
                .map(|s| s.signed_distance(x))
                .fold(f64::NEG_INFINITY, f64::max),
            Shape::Difference(s) => match s.split_first() {
                None => f64::INFINITY,
                Some((first, rest)) => rest
                    .iter()
                    .map(|s| -s.signed_distance(x))
                    .fold(first.signed_distance(x), f64::max),
            },
        }
    }

    /// Whether `x` is inside: signed distance < 0.
    pub fn contains(&self, x: &[f64]) -> bool {
        self.signed_distance(x) < 0.0
    }

    /// Unit outward normal at or near `x`: the gradient of [`Shape::signed_distance`],
    /// computed analytically. Never NaN: where the gradient is undefined (a box's or
    /// cylinder's medial surface, a ball's centre, a point on the axis) it takes the first
    /// candidate in a fixed order (lowest axis, positive side, radial before axial; a
    /// ball's centre gives +x).
    pub fn normal(&self, x: &[f64]) -> Vec<f64> {
        debug_assert_eq!(x.len(), self.dim());
        let dim = x.len();
        match self {
            Shape::Box { min, max } => {
                let mut q = vec![0.0; dim];
                let mut s = vec![0.0; dim];
                for k in 0..dim {
                    let c = 0.5 * (min[k] + max[k]);
                    q[k] = (x[k] - c).abs() - 0.5 * (max[k] - min[k]);
                    s[k] = sign(x[k] - c);
                }
                let mut n = vec![0.0; dim];
                if q.iter().any(|&v| v > 0.0) {
                    let len = q.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
                    for k in 0..dim {
                        n[k] = q[k].max(0.0) / len * s[k];
                    }
                } else {
                    let k = (0..dim).fold(0, |best, k| if q[k] > q[best] { k } else { best });
                    n[k] = s[k];
                }
                n
            }
            Shape::Ball { center, .. } => {
                let r: Vec<f64> = x.iter().zip(center).map(|(a, b)| a - b).collect();
                let len = r.iter().map(|v| v * v).sum::<f64>().sqrt();
                if len > 0.0 {
                    r.iter().map(|v| v / len).collect()
                } else {
                    let mut n = vec![0.0; dim];
                    n[0] = 1.0;
                    n
                }
            }
            Shape::Cylinder {
                center,
                axis,
                radius,
                length,
            } => {
                let x = to3(x);
                let (rho, t) = cylinder_coordinates(x, *center, *axis);
                let (_, g) = box2(rho, t.abs(), *radius, 0.5 * length);
                let v = super::v3::sub(x, *center);
                let radial = super::v3::sub(v, super::v3::scale(*axis, t));
                let e = if rho > 0.0 {
                    super::v3::scale(radial, 1.0 / rho)
                } else {
                    perpendicular(*axis)
                };
                let n = super::v3::add(
                    super::v3::scale(e, g[0]),
                    super::v3::scale(*axis, g[1] * sign(t)),
                );
                n.to_vec()
            }
            Shape::Polygon(p) => p.normal(to2(x)).to_vec(),
            Shape::Mesh(m) => m.normal(to3(x)).to_vec(),
            Shape::Union(s) => active(s, x, f64::lt).map_or_else(|| axis0(dim), |s| s.normal(x)),
            Shape::Intersection(s) => {
                active(s, x, f64::gt).map_or_else(|| axis0(dim), |s| s.normal(x))
            }
            Shape::Difference(s) => {
                let Some((first, rest)) = s.split_first() else {
                    return axis0(dim);
                };
                let mut best = (first.signed_distance(x), first, 1.0);
                for r in rest {
                    let d = -r.signed_distance(x);
                    if d > best.0 {
                        best = (d, r, -1.0);
                    }
                }
                best.1.normal(x).iter().map(|v| v * best.2).collect()
            }
        }
    }

    /// Axis-aligned bounding box (min, max). Exact for box, ball, cylinder, polygon and mesh;
    /// a union's is the union of its parts', an intersection's the overlap of its parts' (which
    /// may be empty: min > max), a difference's the first part's.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Shape::Box { min, max } => (min.clone(), max.clone()),
            Shape::Ball { center, radius } => (
                center.iter().map(|c| c - radius).collect(),
                center.iter().map(|c| c + radius).collect(),
            ),
            Shape::Cylinder {
                center,
                axis,
                radius,
                length,
            } => {
                // Extent along k: the axis' half length projected, plus the cap discs' radius
                // projected, r sqrt(1 - a_k^2).
                let e: Vec<f64> = (0..3)
                    .map(|k| {
                        0.5 * length * axis[k].abs()
                            + radius * (1.0 - axis[k] * axis[k]).max(0.0).sqrt()
                    })
                    .collect();
                (
                    (0..3).map(|k| center[k] - e[k]).collect(),
                    (0..3).map(|k| center[k] + e[k]).collect(),
                )
            }
            Shape::Polygon(p) => {
                let (a, b) = p.bounds();
                (a.to_vec(), b.to_vec())
            }
            Shape::Mesh(m) => {
                let (a, b) = m.bounds();
                (a.to_vec(), b.to_vec())
            }
            Shape::Union(s) | Shape::Intersection(s) => {
                let union = matches!(self, Shape::Union(_));
                let mut parts = s.iter().map(Shape::bounds);
                let Some((mut lo, mut hi)) = parts.next() else {
                    return (vec![], vec![]);
                };
                for (a, b) in parts {
                    for k in 0..lo.len() {
                        if union {
                            lo[k] = lo[k].min(a[k]);
                            hi[k] = hi[k].max(b[k]);
                        } else {
                            lo[k] = lo[k].max(a[k]);
                            hi[k] = hi[k].min(b[k]);
                        }
                    }
                }
                (lo, hi)
            }
            Shape::Difference(s) => s.first().map_or((vec![], vec![]), Shape::bounds),
        }
    }

    /// Exact volume (area in 2D) where known: box, ball, cylinder, polygon (shoelace), mesh
    /// (divergence theorem); None for CSG.
    pub fn volume(&self) -> Option<f64> {
        use std::f64::consts::PI;
        match self {
            Shape::Box { min, max } => Some(min.iter().zip(max).map(|(a, b)| b - a).product()),
            Shape::Ball { center, radius } => Some(if center.len() == 2 {
                PI * radius * radius
            } else {
                4.0 / 3.0 * PI * radius.powi(3)
            }),
            Shape::Cylinder { radius, length, .. } => Some(PI * radius * radius * length),
            Shape::Polygon(p) => Some(p.area()),
            Shape::Mesh(m) => Some(m.volume()),
            Shape::Union(_) | Shape::Intersection(_) | Shape::Difference(_) => None,
        }
    }

    /// A box's faces (all 2 dim of them; a container leaves some open by name), None for any
    /// other shape.
    pub fn box_faces(&self) -> Option<Vec<BoxFace>> {
        match self {
            Shape::Box { min, .. } => Some(BoxFace::all(min.len())),
            _ => None,
        }
    }

    /// For a box, the face nearest to `x` (inside: the nearest face; outside: the face whose
    /// plane `x` is farthest beyond), ties to the lowest axis, lower side at the exact middle;
    /// None for any other shape.
    pub fn box_face_at(&self, x: &[f64]) -> Option<BoxFace> {
        let Shape::Box { min, max } = self else {
            return None;
        };
        let mut best: Option<(f64, BoxFace)> = None;
        for k in 0..min.len() {
            let c = 0.5 * (min[k] + max[k]);
            let q = (x[k] - c).abs() - 0.5 * (max[k] - min[k]);
            if best.is_none_or(|(b, _)| q > b) {
                best = Some((
                    q,
                    BoxFace {
                        axis: k,
                        upper: x[k] > c,
                    },
                ));
            }
        }
        best.map(|(_, f)| f)
    }
}

/// (distance from the axis, signed distance along it from the centre).
#[inline]
fn cylinder_coordinates(x: [f64; 3], center: [f64; 3], axis: [f64; 3]) -> (f64, f64) {
    use super::v3::{dot, norm, scale, sub};
    let v = sub(x, center);
    let t = dot(v, axis);
    (norm(sub(v, scale(axis, t))), t)
}

/// The part whose distance wins under `better` (the first on ties).
fn active<'a>(s: &'a [Shape], x: &[f64], better: fn(&f64, &f64) -> bool) -> Option<&'a Shape> {
    let mut best: Option<(f64, &Shape)> = None;
    for p in s {
        let d = p.signed_distance(x);
        if best.is_none_or(|(b, _)| better(&d, &b)) {
            best = Some((d, p));
        }
    }
    best.map(|(_, p)| p)
}

fn axis0(dim: usize) -> Vec<f64> {
    let mut n = vec![0.0; dim.max(1)];
    n[0] = 1.0;
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    fn assert_vec(a: &[f64], b: &[f64]) {
        assert!(
            a.iter().zip(b).all(|(x, y)| close(*x, *y)),
            "{a:?} != {b:?}"
        );
    }

    fn unit_box2() -> Shape {
        Shape::Box {
            min: vec![0.0, 0.0],
            max: vec![2.0, 1.0],
        }
    }

    #[test]
    fn box_distance_is_exact_inside_outside_and_at_corners() {
        let b = unit_box2();
        for (x, d) in [
            ([1.0, 0.5], -0.5),
            ([1.0, 0.9], -0.1),
            ([0.2, 0.5], -0.2),
            ([3.0, 0.5], 1.0),
            ([1.0, -2.0], 2.0),
            ([3.0, 2.0], 2f64.sqrt()),
            ([-3.0, -4.0], 5.0),
            ([2.0, 1.0], 0.0),
        ] {
            assert!(close(b.signed_distance(&x), d), "{x:?}");
        }
        let b3 = Shape::Box {
            min: vec![0.0; 3],
            max: vec![1.0, 2.0, 3.0],
        };
        assert!(close(b3.signed_distance(&[2.0, 3.0, 5.0]), 6f64.sqrt()));
        assert!(close(b3.signed_distance(&[0.5, 1.0, 1.5]), -0.5));
        assert_eq!(b3.volume(), Some(6.0));
        assert_eq!(b3.bounds(), (vec![0.0; 3], vec![1.0, 2.0, 3.0]));
    }

    #[test]
    fn box_normals_point_out_with_fixed_choices_at_medial_points() {
        let b = unit_box2();
        assert_vec(&b.normal(&[3.0, 2.0]), &[0.5f64.sqrt(), 0.5f64.sqrt()]);
        assert_vec(&b.normal(&[1.0, 0.9]), &[0.0, 1.0]);
        assert_vec(&b.normal(&[1.0, -0.5]), &[0.0, -1.0]);
        assert_vec(&b.normal(&[0.1, 0.5]), &[-1.0, 0.0]);
        // The centre of a square: every face is nearest; the first axis, positive side.
        let sq = Shape::Box {
            min: vec![0.0, 0.0],
            max: vec![2.0, 2.0],
        };
        assert_vec(&sq.normal(&[1.0, 1.0]), &[1.0, 0.0]);
    }

    #[test]
    fn box_faces_are_named_like_the_domain_sides() {
        let b = Shape::Box {
            min: vec![0.0; 3],
            max: vec![1.0; 3],
        };
        let names: Vec<_> = b.box_faces().unwrap().iter().map(|f| f.name()).collect();
        assert_eq!(names, ["left", "right", "bottom", "top", "front", "back"]);
        assert_eq!(
            BoxFace::from_name("top", 2),
            Some(BoxFace {
                axis: 1,
                upper: true
            })
        );
        assert_eq!(BoxFace::from_name("back", 2), None);
        assert_eq!(b.box_face_at(&[0.5, 0.95, 0.5]).unwrap().name(), "top");
        assert_eq!(b.box_face_at(&[-1.0, 0.5, 0.4]).unwrap().name(), "left");
        assert_eq!(
            BoxFace::from_name("front", 3).unwrap().normal(3),
            vec![0.0, 0.0, -1.0]
        );
        let ball = Shape::Ball {
            center: vec![0.0; 2],
            radius: 1.0,
        };
        assert!(ball.box_faces().is_none() && ball.box_face_at(&[0.0, 0.0]).is_none());
    }

    #[test]
    fn ball_distance_normal_and_volume() {
        let c = Shape::Ball {
            center: vec![1.0, 1.0],
            radius: 2.0,
        };
        assert!(close(c.signed_distance(&[1.0, 1.0]), -2.0));
        assert!(close(c.signed_distance(&[4.0, 5.0]), 3.0));
        assert_vec(&c.normal(&[4.0, 5.0]), &[0.6, 0.8]);
        assert_vec(&c.normal(&[1.0, 1.0]), &[1.0, 0.0]);
        assert!(close(c.volume().unwrap(), 4.0 * std::f64::consts::PI));
        let s = Shape::Ball {
            center: vec![0.0; 3],
            radius: 1.0,
        };
        assert!(close(s.signed_distance(&[0.0, 0.0, -3.0]), 2.0));
        assert!(close(s.volume().unwrap(), 4.0 / 3.0 * std::f64::consts::PI));
        assert_eq!(s.bounds(), (vec![-1.0; 3], vec![1.0; 3]));
    }

    fn z_cylinder() -> Shape {
        Shape::Cylinder {
            center: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            radius: 1.0,
            length: 2.0,
        }
    }

    #[test]
    fn capped_cylinder_distance_is_exact() {
        let c = z_cylinder();
        for (x, d) in [
            ([0.0, 0.0, 0.0], -1.0),
            ([0.5, 0.0, 0.0], -0.5),
            ([0.0, 0.6, 0.9], -0.1),
            ([2.0, 0.0, 0.0], 1.0),
            ([0.0, 0.0, -3.0], 2.0),
            ([0.0, 2.0, 3.0], 5f64.sqrt()),
            ([0.6, 0.8, 1.0], 0.0),
        ] {
            assert!(close(c.signed_distance(&x), d), "{x:?}");
        }
        assert_vec(
            &c.normal(&[0.0, 2.0, 3.0]),
            &[0.0, 1.0 / 5f64.sqrt(), 2.0 / 5f64.sqrt()],
        );
        assert_vec(&c.normal(&[0.0, 0.0, -3.0]), &[0.0, 0.0, -1.0]);
        assert_vec(&c.normal(&[0.0, 0.0, 0.5]), &[0.0, 0.0, 1.0]);
        assert!(close(c.volume().unwrap(), 2.0 * std::f64::consts::PI));
        // Tilted: along the axis and across it.
        let a = [0.5f64.sqrt(), 0.5f64.sqrt(), 0.0];
        let t = Shape::Cylinder {
            center: [1.0, 2.0, 3.0],
            axis: a,
            radius: 1.0,
            length: 2.0,
        };
        let along = [1.0 + 3.0 * a[0], 2.0 + 3.0 * a[1], 3.0];
        assert!(close(t.signed_distance(&along), 2.0));
        assert_vec(&t.normal(&along), &a);
        assert!(close(t.signed_distance(&[1.0, 2.0, 5.0]), 1.0));
        let (lo, hi) = Shape::Cylinder {
            center: [0.0; 3],
            axis: [1.0, 0.0, 0.0],
            radius: 1.0,
            length: 4.0,
        }
        .bounds();
        assert_vec(&lo, &[-2.0, -1.0, -1.0]);
        assert_vec(&hi, &[2.0, 1.0, 1.0]);
    }

    #[test]
    fn csg_combines_with_min_max_and_subtraction() {
        let a = Shape::Ball {
            center: vec![0.0, 0.0],
            radius: 1.0,
        };
        let b = Shape::Ball {
            center: vec![1.5, 0.0],
            radius: 1.0,
        };
        let u = Shape::Union(vec![a.clone(), b.clone()]);
        let i = Shape::Intersection(vec![a.clone(), b.clone()]);
        let d = Shape::Difference(vec![a.clone(), b.clone()]);
        assert!(close(u.signed_distance(&[-2.0, 0.0]), 1.0));
        assert!(close(u.signed_distance(&[3.0, 0.0]), 0.5));
        assert!(close(i.signed_distance(&[0.75, 0.0]), -0.25));
        assert!(close(i.signed_distance(&[-0.5, 0.0]), 1.0));
        assert!(close(d.signed_distance(&[-0.5, 0.0]), -0.5));
        assert!(close(d.signed_distance(&[1.0, 0.0]), 0.5));
        // Normals: the active part's; in the subtracted part, away from the solid (into the hole).
        assert_vec(&u.normal(&[3.0, 0.0]), &[1.0, 0.0]);
        assert_vec(&i.normal(&[-0.5, 0.0]), &[-1.0, 0.0]);
        assert_vec(&d.normal(&[0.9, 0.0]), &[1.0, 0.0]);
        assert_eq!(u.volume(), None);
        assert_eq!(u.bounds(), (vec![-1.0, -1.0], vec![2.5, 1.0]));
        assert_eq!(i.bounds(), (vec![0.5, -1.0], vec![1.0, 1.0]));
        assert_eq!(d.bounds(), a.bounds());
        assert_eq!(d.dim(), 2);
    }

    #[test]
    fn normals_are_unit_and_never_nan_even_at_medial_points() {
        let shapes = [
            unit_box2(),
            Shape::Ball {
                center: vec![0.0, 0.0],
                radius: 1.0,
            },
            Shape::Difference(vec![
                unit_box2(),
                Shape::Ball {
                    center: vec![1.0, 0.5],
                    radius: 0.25,
                },
            ]),
        ];
        for s in &shapes {
            for i in -8..=24 {
                for j in -8..=16 {
                    let n = s.normal(&[i as f64 / 8.0, j as f64 / 8.0]);
                    let len = n.iter().map(|v| v * v).sum::<f64>().sqrt();
                    assert!((len - 1.0).abs() < 1e-12, "{n:?}");
                }
            }
        }
        let c = z_cylinder();
        for p in [
            [0.0; 3],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 5.0],
            [1.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ] {
            let n = c.normal(&p);
            assert!(
                (n.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-12,
                "{p:?} {n:?}"
            );
        }
    }
}
