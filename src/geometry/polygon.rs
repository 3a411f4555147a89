//! Simple polygons (2D closed outlines): validation, exact signed distance, normal, area.
//!
//! The distance is the minimum over the edges of the point-segment distance; the sign comes
//! from the crossing-number test (even-odd rule, equal to the winding rule for a simple
//! polygon). O(edges) per query, no acceleration: case-file outlines have few points.

type P = [f64; 2];

/// A simple polygon, stored counter-clockwise, without the closing repeat of the first point.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    points: Vec<P>,
    area: f64,
    min: P,
    max: P,
}

#[inline]
fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
/// z component of (b - a) x (c - a): > 0 when a, b, c turn counter-clockwise.
#[inline]
fn orient(a: P, b: P, c: P) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether c, collinear with segment ab, lies within it.
fn on_segment(a: P, b: P, c: P) -> bool {
    c[0] >= a[0].min(b[0])
        && c[0] <= a[0].max(b[0])
        && c[1] >= a[1].min(b[1])
        && c[1] <= a[1].max(b[1])
}

/// Whether closed segments ab and cd share a point (orientation tests; the collinear cases
/// by bounding-box overlap, as in Cormen et al., Introduction to Algorithms, 33.1).
fn segments_meet(a: P, b: P, c: P, d: P) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    (o1 == 0.0 && on_segment(a, b, c))
        || (o2 == 0.0 && on_segment(a, b, d))
        || (o3 == 0.0 && on_segment(c, d, a))
        || (o4 == 0.0 && on_segment(c, d, b))
}

impl Polygon {
    /// Checks and builds a polygon from its outline in either orientation; a last point equal
    /// to the first is dropped. Errors (as a phrase to follow the key's name): fewer than 3
    /// points, a non-finite coordinate, a repeated consecutive point, zero area, or edges that
    /// cross or touch (O(n^2) segment tests).
    pub fn new(points: &[P]) -> Result<Polygon, String> {
        let mut pts: Vec<P> = points.to_vec();
        if pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        let n = pts.len();
        if n < 3 {
            return Err(format!("needs at least 3 points, got {n}"));
        }
        if pts.iter().flatten().any(|c| !c.is_finite()) {
            return Err("has a non-finite coordinate".into());
        }
        for i in 0..n {
            if pts[i] == pts[(i + 1) % n] {
                return Err(format!("repeats point {} ({:?})", i + 1, pts[i]));
            }
        }
        // Shoelace formula.
        let twice: f64 = (0..n)
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in &pts {
            for k in 0..2 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            // The next edge shares b: it must not fold back along this one.
            let c = pts[(i + 2) % n];
            if orient(a, b, c) == 0.0 && dot(sub(a, b), sub(c, b)) > 0.0 {
                return Err(format!(
                    "is self-intersecting: edges {} and {} overlap",
                    i + 1,
                    (i + 1) % n + 1
                ));
            }
            // Edges that share no vertex must not meet.
            for j in i + 2..n {
                if i == 0 && j == n - 1 {
                    continue;
                }
                if segments_meet(a, b, pts[j], pts[(j + 1) % n]) {
                    return Err(format!(
                        "is self-intersecting: edges {} and {} cross",
                        i + 1,
                        j + 1
                    ));
                }
            }
        }
        let diag2 = dot(sub(max, min), sub(max, min));
        if twice.abs() <= 1e-12 * diag2 {
            return Err("has zero area".into());
        }
        if twice < 0.0 {
            pts.reverse();
        }
        Ok(Polygon {
            points: pts,
            area: 0.5 * twice.abs(),
            min,
            max,
        })
    }

    /// The outline, counter-clockwise.
    pub fn points(&self) -> &[P] {
        &self.points
    }

    /// Enclosed area (shoelace formula).
    pub fn area(&self) -> f64 {
        self.area
    }

    pub fn bounds(&self) -> (P, P) {
        (self.min, self.max)
    }

    /// (squared distance, nearest edge, nearest point, inside).
    fn query(&self, x: P) -> (f64, usize, P, bool) {
        let n = self.points.len();
        let mut best = (f64::INFINITY, 0, x);
        let mut inside = false;
        for i in 0..n {
            let (a, b) = (self.points[i], self.points[(i + 1) % n]);
            // Point-segment distance: project onto the edge, clamp to its ends.
            let e = sub(b, a);
            let t = (dot(sub(x, a), e) / dot(e, e)).clamp(0.0, 1.0);
            let p = [a[0] + t * e[0], a[1] + t * e[1]];
            let d2 = dot(sub(x, p), sub(x, p));
            if d2 < best.0 {
                best = (d2, i, p);
            }
            // Crossing number: does the edge straddle the horizontal line through x, to its right?
            if (a[1] > x[1]) != (b[1] > x[1]) && x[0] < a[0] + (x[1] - a[1]) * e[0] / e[1] {
                inside = !inside;
            }
        }
        (best.0, best.1, best.2, inside)
    }

    pub fn contains(&self, x: P) -> bool {
        self.query(x).3
    }

    /// Exact signed distance, negative inside.
    pub fn signed_distance(&self, x: P) -> f64 {
        let (d2, _, _, inside) = self.query(x);
        if inside { -d2.sqrt() } else { d2.sqrt() }
    }

    /// Unit outward normal: the gradient of the signed distance, +-(x - p) / |x - p| with p
    /// the nearest boundary point; on the boundary (|x - p| below 1e-12 of the size), the
    /// nearest edge's outward normal.
    pub fn normal(&self, x: P) -> P {
        let (d2, i, p, inside) = self.query(x);
        let d = d2.sqrt();
        let size = dot(sub(self.max, self.min), sub(self.max, self.min)).sqrt();
        if d <= 1e-12 * size {
            let n = self.points.len();
            let e = sub(self.points[(i + 1) % n], self.points[i]);
            let len = dot(e, e).sqrt();
            // Counter-clockwise outline: the outside is to the right of each edge.
            return [e[1] / len, -e[0] / len];
        }
        let s = if inside { -1.0 } else { 1.0 } / d;
        [(x[0] - p[0]) * s, (x[1] - p[1]) * s]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Shape;

    #[test]
    fn a_square_polygon_is_the_box_in_either_orientation() {
        let ccw = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        let mut cw = ccw;
        cw.reverse();
        let b = Shape::Box {
            min: vec![0.0, 0.0],
            max: vec![2.0, 1.0],
        };
        for pts in [&ccw[..], &cw[..]] {
            let p = Shape::Polygon(Polygon::new(pts).unwrap());
            assert_eq!(p.volume(), Some(2.0));
            assert_eq!(p.bounds(), b.bounds());
            for i in -7..=23 {
                for j in -7..=15 {
                    // Off the medial lines, where the two pick different (valid) normals.
                    let x = [i as f64 / 8.0 + 0.01, j as f64 / 8.0 + 0.003];
                    let (dp, db) = (p.signed_distance(&x), b.signed_distance(&x));
                    assert!((dp - db).abs() < 1e-12, "{x:?}: {dp} vs {db}");
                    let (np, nb) = (p.normal(&x), b.normal(&x));
                    assert!(
                        (np[0] - nb[0]).abs() + (np[1] - nb[1]).abs() < 1e-9,
                        "{x:?}"
                    );
                }
            }
        }
        // A point on an edge takes the edge's outward normal.
        let p = Polygon::new(&cw).unwrap();
        assert_eq!(p.normal([1.0, 1.0]), [0.0, 1.0]);
        assert_eq!(p.signed_distance([1.0, 1.0]), 0.0);
    }

    #[test]
    fn a_polygon_of_a_circle_is_close_to_the_circle() {
        let n = 256;
        let r = 1.5;
        let pts: Vec<P> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [0.5 + r * a.cos(), -0.25 + r * a.sin()]
            })
            .collect();
        let p = Polygon::new(&pts).unwrap();
        let c = Shape::Ball {
            center: vec![0.5, -0.25],
            radius: r,
        };
        // The inscribed polygon lies within r (1 - cos(pi / n)) of the circle.
        let gap = r * (1.0 - (std::f64::consts::PI / n as f64).cos()) + 1e-12;
        for i in -20..=20 {
            for j in -20..=20 {
                let x = [0.5 + i as f64 * 0.1, -0.25 + j as f64 * 0.1 + 0.013];
                let (dp, dc) = (p.signed_distance(x), c.signed_distance(&x));
                assert!(dp >= dc - 1e-12 && dp <= dc + gap, "{x:?}: {dp} vs {dc}");
            }
        }
        assert!((p.area() - std::f64::consts::PI * r * r).abs() < 2e-4 * p.area());
    }

    #[test]
    fn bad_outlines_are_rejected_with_a_reason() {
        let err = |pts: &[P]| Polygon::new(pts).unwrap_err();
        assert!(err(&[[0.0, 0.0], [1.0, 0.0]]).contains("at least 3 points, got 2"));
        assert!(err(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]).contains("at least 3 points, got 2"));
        assert!(err(&[[0.0, 0.0], [1.0, 0.0], [0.5, 1e-14]]).contains("zero area"));
        assert!(err(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).contains("self-intersecting"));
        assert!(err(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).contains("repeats point 2"));
        assert!(err(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]]).contains("non-finite"));
        // Bow-tie: edges 1 and 3 cross.
        let bow = err(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(
            bow.contains("self-intersecting: edges 1 and 3 cross"),
            "{bow}"
        );
        // A spike folding back along itself.
        let spike = err(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        assert!(spike.contains("self-intersecting"), "{spike}");
        // A vertex touching another edge.
        let touch = err(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.0], [0.0, 2.0]]);
        assert!(touch.contains("self-intersecting"), "{touch}");
        // An explicitly closed outline is fine; its area by the shoelace formula.
        let tri = Polygon::new(&[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [0.0, 0.0]]).unwrap();
        assert_eq!((tri.points().len(), tri.area()), (3, 6.0));
    }
}
