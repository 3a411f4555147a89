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
    c[0] >= a[0].min(b[0]) && c[0] <= a[0].max(b[0]) && c[1] >= a[1].min(b[1]) && c[1] <= a[1].max(b[1])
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
        let diag2 = dot(sub(max, min), sub(max, min));
        if twice.abs() <= 1e-12 * diag2 {
            return Err("has zero area".into());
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
                    return Err(format!("is self-intersecting: edges {} and {} cross", i + 1, j + 1));
                }
            }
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
            if (a[1] > x[1]) != (b[1] > x[1])
                && x[0] < a[0] + (x[1] - a[1]) * e[0] / e[1]
            {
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
