//! Bodies filled with particles (contract v2): every point of the `particles.dx` lattice,
//! centres at o + (i + 1/2) dx for any integer i, is given to at most one body. The origin o
//! is the material bodies' lowest corner on the axes that are not periodic (`lattice_origin`),
//! domain.min on the periodic ones: the material's low faces then lie half a spacing from its
//! first particles, and from a wall's first layer behind them, whatever the other bodies'
//! extents (a lid reaching 0.1 past a cavity at dx = 0.04 put lattice points on the cavity's
//! faces, in neither the fluid nor the wall: a gap of 2 dx at every side).
//!
//! - A point in a wall's solid part (inside an obstacle; outside a container, but not beyond
//!   its open faces) belongs to the first such wall listed, and becomes a wall particle when
//!   it lies within `boundary_layers * dx` of the surface; deeper points are dropped.
//! - Otherwise a point inside an open boundary's buffer (outside the domain) belongs to it.
//! - Otherwise a point inside a material body (signed distance < 0), and inside the domain,
//!   belongs to it; inside two material bodies is an error naming both.
//!
//! A shape that spans a periodic axis is extruded along it: its distance is taken at the
//! middle of the period, so the faces it has on the periodic sides are not surfaces.
//!
//! A box obstacle that no other body's bounds come within `boundary_layers + 1` spacings of
//! (a post in a tank that the water reaches only later) is filled on a lattice of its own,
//! centred in the box (`own_lattice`): its first layer then lies dx/2 behind every face when
//! the box's sides are multiples of dx, and between dx/2 and dx otherwise. On the shared
//! lattice a face may fall on lattice points, putting the first layer on the surface itself:
//! the 3D dam break's post, its sides at y = 0.275 and 0.395 with dx = 0.01, let fluid
//! through there and nowhere else (docs/validation.md §7). The box keeps its place in the
//! order of the walls: lattice points in its solid part go to it, or to a wall listed before.

use rayon::prelude::*;

use crate::base::error::{Error, Result};
use crate::base::vector::Vector;
use crate::case::{Body, Case};
use crate::geometry::Shape;

/// A wall particle's place relative to its wall's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface<const D: usize> {
    /// The wall body (index into `Case::bodies`).
    pub body: u16,
    /// d_b: distance behind the surface (>= 0).
    pub depth: f64,
    /// Unit normal pointing from the material into the wall.
    pub normal: Vector<D>,
    /// div n at the particle, n the field of normals into the wall (2D: -1/r behind a convex
    /// circular obstacle, +1/r outside a circular container, r the particle's radius): how
    /// surface elements shrink or grow with the depth (src/observe/measure.rs).
    pub curvature: f64,
}

impl<const D: usize> Surface<D> {
    /// The point of the surface nearest the wall particle at `x`: x - d_b n.
    pub fn surface_point(&self, x: &Vector<D>) -> Vector<D> {
        std::array::from_fn(|k| x[k] - self.depth * self.normal[k])
    }

    /// The wall particle's mirror image in the material across the surface: x - 2 d_b n.
    pub fn mirror_point(&self, x: &Vector<D>) -> Vector<D> {
        std::array::from_fn(|k| x[k] - 2.0 * self.depth * self.normal[k])
    }
}

/// The particles of a case's bodies, in lattice order: material points with their body, wall
/// points with their surface.
#[derive(Debug, Clone, Default)]
pub struct Filled<const D: usize> {
    pub material: Vec<(Vector<D>, u16)>,
    pub walls: Vec<(Vector<D>, Surface<D>)>,
    /// Open boundaries' buffer particles with their inflow or outflow body.
    pub buffers: Vec<(Vector<D>, u16)>,
}

/// What one lattice point becomes.
enum Point<const D: usize> {
    Nothing,
    Material(u16),
    Wall(Surface<D>),
    Buffer(u16),
}

/// A shape's signed distance as the case sees it (extruded along the periodic axes it spans).
pub struct CaseShape<'a, const D: usize> {
    shape: &'a Shape,
    /// Per axis: the coordinate the distance is taken at, for an axis the shape is extruded along.
    extruded: [Option<f64>; D],
}

impl<'a, const D: usize> CaseShape<'a, D> {
    pub fn new(shape: &'a Shape, case: &Case) -> Self {
        let (lo, hi) = shape.bounds();
        let d = &case.domain;
        let extruded = std::array::from_fn(|k| {
            let spans = lo[k] <= d.min[k] + 1e-9 * case.dx && hi[k] >= d.max[k] - 1e-9 * case.dx;
            (case.is_periodic(k) && spans).then(|| 0.5 * (d.min[k] + d.max[k]))
        });
        CaseShape { shape, extruded }
    }

    fn at(&self, x: &Vector<D>) -> Vector<D> {
        std::array::from_fn(|k| self.extruded[k].unwrap_or(x[k]))
    }

    pub fn distance(&self, x: &Vector<D>) -> f64 {
        self.shape.signed_distance(&self.at(x))
    }

    /// The unit outward normal of the shape near x.
    pub fn normal(&self, x: &Vector<D>) -> Vector<D> {
        let n = self.shape.normal(&self.at(x));
        let mut n: Vector<D> = std::array::from_fn(|k| {
            if self.extruded[k].is_some() {
                0.0
            } else {
                n[k]
            }
        });
        let length = crate::base::vector::norm(&n);
        if length > 0.0 {
            n.iter_mut().for_each(|c| *c /= length);
        }
        n
    }
}

/// Fills the bodies of a v2 case. Errors name the body: overlapping material bodies, a
/// material body with no lattice point inside the domain, a fluid poking through a container.
pub fn fill<const D: usize>(case: &Case) -> Result<Filled<D>> {
    let bodies = &case.bodies;
    let shapes: Vec<CaseShape<D>> = bodies
        .iter()
        .map(|b| CaseShape::new(&b.shape, case))
        .collect();
    let reach = case.boundary_layers as f64 * case.dx;
    let origin = lattice_origin::<D>(case);
    let (start, counts) = lattice_span::<D>(case, &origin, reach);
    let total: usize = counts.iter().product();
    let own: Vec<bool> = (0..bodies.len())
        .map(|b| own_lattice(case, &shapes, b, reach))
        .collect();
    let points: Vec<(Vector<D>, Point<D>)> = (0..total)
        .into_par_iter()
        .map(|flat| {
            let mut rest = flat;
            let x: Vector<D> = std::array::from_fn(|k| {
                let i = (rest % counts[k]) as i64;
                rest /= counts[k];
                origin[k] + ((start[k] + i) as f64 + 0.5) * case.dx
            });
            classify(case, bodies, &shapes, &own, &x, reach).map(|p| (x, p))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut filled = Filled::default();
    for (x, p) in points {
        match p {
            Point::Nothing => {}
            Point::Material(b) => filled.material.push((x, b)),
            Point::Wall(s) => filled.walls.push((x, s)),
            Point::Buffer(b) => filled.buffers.push((x, b)),
        }
    }
    for b in (0..bodies.len()).filter(|&b| own[b]) {
        filled
            .walls
            .extend(fill_own_lattice(case, bodies, &shapes, b, reach));
    }
    check_solid_thickness(case, &filled.walls)?;
    for (b, body) in bodies.iter().enumerate() {
        let holds = if body.is_filled_through() {
            filled.walls.iter().any(|(_, s)| s.body as usize == b)
        } else {
            filled.material.iter().any(|(_, m)| *m as usize == b)
        };
        if (body.kind.is_material() || body.is_filled_through()) && !holds {
            return Err(Error::input(format!(
                "body `{}`: its shape holds no lattice point inside the domain (particles.dx = {}); enlarge it, move it into the domain or refine dx",
                body.name, case.dx
            )));
        }
        // (an elastic body in a flow lies among the walls)
        if let Some(clamp) = &body.clamp
            && !filled
                .material
                .iter()
                .any(|(x, m)| *m as usize == b && clamp.signed_distance(x) < 0.0)
            && !filled
                .walls
                .iter()
                .any(|(x, s)| s.body as usize == b && clamp.signed_distance(x) < 0.0)
        {
            return Err(Error::input(format!(
                "body `{}`: clamp holds no particle of the body (particles.dx = {}); make it overlap the body's shape",
                body.name, case.dx
            )));
        }
    }
    Ok(filled)
}

/// The lattice's origin (module doc): the lowest corner of the material bodies' bounds on
/// the axes that are not periodic, domain.min on the periodic ones and without material.
fn lattice_origin<const D: usize>(case: &Case) -> Vector<D> {
    std::array::from_fn(|k| {
        let material = case
            .bodies
            .iter()
            .filter(|b| b.kind.is_material())
            .map(|b| b.shape.bounds().0[k])
            .reduce(f64::min);
        match material {
            Some(lo) if !case.is_periodic(k) => lo,
            _ => case.domain.min[k],
        }
    })
}

/// Warnings (`Case::warnings`): a box wall's face (not an open one) on a row of the shared
/// lattice puts that row on the surface, in the wall at depth 0 or in the material on its
/// face, where a face between two rows has its wall's first layer dx/2 behind it and the
/// material's dx/2 before it. The wall then stands dx/2 nearer the material there than
/// elsewhere (0.41 m at dx = 1/150 m is 61.5 spacings: a channel's top wall so placed).
/// Faces that no material body's bounds come within the kernel's reach of are left alone.
pub fn face_warnings(case: &Case) -> Vec<String> {
    fn warnings<const D: usize>(case: &Case) -> Vec<String> {
        let origin = lattice_origin::<D>(case);
        let shapes: Vec<CaseShape<D>> = case
            .bodies
            .iter()
            .map(|b| CaseShape::new(&b.shape, case))
            .collect();
        let reach = case.boundary_layers as f64 * case.dx;
        let mut out = Vec::new();
        for (b, body) in case.bodies.iter().enumerate() {
            let (Some(wall), Shape::Box { min, max }) = (&body.wall, &body.shape) else {
                continue;
            };
            if own_lattice(case, &shapes, b, reach) {
                continue;
            }
            // Whether a material body's bounds, widened by `reach`, meet the face on axis k at
            // `face` (a face no material reaches, a lid's outer side, does not matter).
            let material_near = |k: usize, face: f64| {
                let (mut face_lo, mut face_hi) = (min.clone(), max.clone());
                (face_lo[k], face_hi[k]) = (face, face);
                case.bodies
                    .iter()
                    .filter(|m| m.kind.is_material())
                    .any(|m| boxes_meet(m.shape.bounds(), (&face_lo, &face_hi), reach))
            };
            for k in (0..D).filter(|&k| shapes[b].extruded[k].is_none()) {
                for (side, face) in [(2 * k, min[k]), (2 * k + 1, max[k])] {
                    let rows = (face - origin[k]) / case.dx - 0.5;
                    if (wall.container && wall.open[side])
                        || (rows - rows.round()).abs() > 1e-6
                        || !material_near(k, face)
                    {
                        continue;
                    }
                    out.push(format!(
                        "warning: body `{}`: its {} face ({} = {face}) lies on a row of lattice points (particles.dx = {}, rows at {} + (i + 1/2) dx): that row is on the surface, dx/2 nearer the material than behind a face between rows; make the extent from the lattice's origin a whole number of spacings",
                        body.name,
                        crate::case::SIDE_NAMES[side],
                        ["x", "y", "z"][k],
                        case.dx,
                        origin[k],
                    ));
                }
            }
        }
        out
    }
    match case.dim {
        2 => warnings::<2>(case),
        _ => warnings::<3>(case),
    }
}

/// The lattice indices from `origin` to visit: the domain and every body's bounds, widened by
/// `reach` on the non-periodic axes; exactly one period on a periodic axis.
fn lattice_span<const D: usize>(
    case: &Case,
    origin: &Vector<D>,
    reach: f64,
) -> ([i64; D], [usize; D]) {
    let mut lo: Vector<D> = std::array::from_fn(|k| case.domain.min[k]);
    let mut hi: Vector<D> = std::array::from_fn(|k| case.domain.max[k]);
    for b in &case.bodies {
        let (blo, bhi) = b.shape.bounds();
        for k in 0..D {
            lo[k] = lo[k].min(blo[k]);
            hi[k] = hi[k].max(bhi[k]);
        }
    }
    let dx = case.dx;
    let mut start = [0i64; D];
    let mut counts = [0usize; D];
    for k in 0..D {
        if case.is_periodic(k) {
            start[k] = 0;
            counts[k] = (case.domain.extent(k) / dx).round() as usize;
        } else {
            let first = ((lo[k] - reach - origin[k]) / dx).floor() as i64 - 1;
            let last = ((hi[k] + reach - origin[k]) / dx).ceil() as i64 + 1;
            start[k] = first;
            counts[k] = (last - first) as usize;
        }
    }
    (start, counts)
}

/// Where lattice point x belongs (module doc).
fn classify<const D: usize>(
    case: &Case,
    bodies: &[Body],
    shapes: &[CaseShape<D>],
    own: &[bool],
    x: &Vector<D>,
    reach: f64,
) -> Result<Point<D>> {
    for (b, body) in bodies.iter().enumerate() {
        let Some(depth) = solid_depth(body, &shapes[b], x) else {
            continue;
        };
        if own[b] {
            // Filled by `fill_own_lattice`.
            return Ok(Point::Nothing);
        }
        if body.is_filled_through() {
            // Filled through, inside the domain: its particles conduct heat, or are a rigid
            // body's mass. Inside it and a fluid: an overlap.
            if !in_domain(case, x) {
                return Ok(Point::Nothing);
            }
            if let Some(f) = (0..bodies.len())
                .find(|&f| f != b && bodies[f].kind.is_material() && shapes[f].distance(x) < 0.0)
            {
                return Err(Error::input(format!(
                    "body `{}` and body `{}` overlap at {x:?}: a point may belong to one material body only",
                    body.name, bodies[f].name
                )));
            }
            return Ok(Point::Wall(surface(case, body, &shapes[b], b, x, depth)));
        }
        if depth <= reach {
            return Ok(Point::Wall(surface(case, body, &shapes[b], b, x, depth)));
        }
        if body.wall.as_ref().is_some_and(|w| w.container)
            && let Some(m) = material_at(case, bodies, shapes, x)?
        {
            return Err(Error::input(format!(
                "body `{}` pokes through container `{}` at {x:?}: a material body must lie inside its container",
                bodies[m as usize].name, body.name
            )));
        }
        return Ok(Point::Nothing);
    }
    // Open boundaries' buffers lie outside the domain (`Case::buffers`), so never overlap
    // the material.
    for buffer in &case.buffers {
        if shapes[buffer.body].distance(x) < 0.0 {
            return Ok(Point::Buffer(buffer.body as u16));
        }
    }
    Ok(match material_at(case, bodies, shapes, x)? {
        Some(b) => Point::Material(b),
        None => Point::Nothing,
    })
}

/// How deep x lies in a wall body's solid part (inside an obstacle; outside a container but
/// not beyond its open faces), or None if it is not in it.
fn solid_depth<const D: usize>(body: &Body, shape: &CaseShape<D>, x: &Vector<D>) -> Option<f64> {
    let wall = body.wall.as_ref()?;
    let s = shape.distance(x);
    let in_solid = if wall.container {
        s > 0.0 && !beyond_open_face(&body.shape, &wall.open, x)
    } else {
        s < 0.0
    };
    in_solid.then_some(s.abs())
}

/// A wall particle's place relative to the surface of wall body `b`, `depth` behind it.
fn surface<const D: usize>(
    case: &Case,
    body: &Body,
    shape: &CaseShape<D>,
    b: usize,
    x: &Vector<D>,
    depth: f64,
) -> Surface<D> {
    let outward = shape.normal(x);
    // Into the wall: outward of a container's shape, inward of an obstacle.
    let sign = if body.wall.as_ref().is_some_and(|w| w.container) {
        1.0
    } else {
        -1.0
    };
    // div n by central differences of the exact normals.
    let step = 1e-3 * case.dx;
    let curvature = (0..D)
        .map(|k| {
            let mut ahead = *x;
            let mut behind = *x;
            ahead[k] += step;
            behind[k] -= step;
            (shape.normal(&ahead)[k] - shape.normal(&behind)[k]) / (2.0 * step)
        })
        .sum::<f64>()
        * sign;
    Surface {
        body: b as u16,
        depth,
        normal: outward.map(|n| sign * n),
        curvature,
    }
}

/// Whether wall body `b` is filled on a lattice of its own (module doc): a box obstacle,
/// extruded along no periodic axis, whose bounds widened by `reach + dx` meet no other
/// body's bounds but its containers' (whose solid part lies outside their shape).
fn own_lattice<const D: usize>(case: &Case, shapes: &[CaseShape<D>], b: usize, reach: f64) -> bool {
    let body = &case.bodies[b];
    let (Some(wall), Shape::Box { min, max }) = (&body.wall, &body.shape) else {
        return false;
    };
    if wall.container || body.is_filled_through() || shapes[b].extruded.iter().any(Option::is_some)
    {
        return false;
    }
    let margin = reach + case.dx;
    case.bodies.iter().enumerate().all(|(other, o)| {
        other == b
            || o.wall.as_ref().is_some_and(|w| w.container)
            || !boxes_meet(o.shape.bounds(), (min, max), margin)
    })
}

/// Whether box `a` (its lowest and highest corners), widened by `margin` on every side, meets
/// box `b`.
fn boxes_meet(
    (a_lo, a_hi): (Vec<f64>, Vec<f64>),
    (b_lo, b_hi): (&[f64], &[f64]),
    margin: f64,
) -> bool {
    (0..a_lo.len()).all(|k| a_lo[k] <= b_hi[k] + margin && b_lo[k] <= a_hi[k] + margin)
}

/// The wall particles of box obstacle `b` on its own lattice, centred in the box: per axis
/// m = floor(L / dx) points from min + (L - (m - 1) dx) / 2, those within `reach` of the
/// surface, less those in the solid part of a wall listed before it.
fn fill_own_lattice<const D: usize>(
    case: &Case,
    bodies: &[Body],
    shapes: &[CaseShape<D>],
    b: usize,
    reach: f64,
) -> Vec<(Vector<D>, Surface<D>)> {
    let Shape::Box { min, max } = &bodies[b].shape else {
        unreachable!("own_lattice takes boxes only")
    };
    let dx = case.dx;
    let counts: [usize; D] =
        std::array::from_fn(|k| (((max[k] - min[k]) / dx + 1e-9).floor() as usize).max(1));
    let first: Vector<D> =
        std::array::from_fn(|k| min[k] + 0.5 * (max[k] - min[k] - (counts[k] - 1) as f64 * dx));
    let total: usize = counts.iter().product();
    (0..total)
        .filter_map(|flat| {
            let mut rest = flat;
            let x: Vector<D> = std::array::from_fn(|k| {
                let i = rest % counts[k];
                rest /= counts[k];
                first[k] + i as f64 * dx
            });
            let depth = solid_depth(&bodies[b], &shapes[b], &x)?;
            let claimed = (0..b).any(|a| solid_depth(&bodies[a], &shapes[a], &x).is_some());
            (depth <= reach && !claimed)
                .then(|| (x, surface(case, &bodies[b], &shapes[b], b, &x, depth)))
        })
        .collect()
}

/// The material body holding x inside the domain, if any; an error if two do.
fn material_at<const D: usize>(
    case: &Case,
    bodies: &[Body],
    shapes: &[CaseShape<D>],
    x: &Vector<D>,
) -> Result<Option<u16>> {
    if !in_domain(case, x) {
        return Ok(None);
    }
    let mut found: Option<u16> = None;
    for (b, body) in bodies.iter().enumerate() {
        if !body.kind.is_material() || shapes[b].distance(x) >= 0.0 {
            continue;
        }
        if let Some(first) = found {
            return Err(Error::input(format!(
                "body `{}` and body `{}` overlap at {x:?}: a point may belong to one material body only",
                bodies[first as usize].name, body.name
            )));
        }
        found = Some(b as u16);
    }
    Ok(found)
}

fn in_domain<const D: usize>(case: &Case, x: &Vector<D>) -> bool {
    (0..D).all(|k| x[k] >= case.domain.min[k] && x[k] <= case.domain.max[k])
}

/// A solid in a flow is the fluid's wall too (docs/case-format.md, Bodies in a flow): thinner
/// than the kernel support, the fluid on its two sides would see each other through it, and
/// one side would lack the wall particles its kernel needs. Its thickness is 2 (d_max + dx/2),
/// d_max its deepest particle's depth.
fn check_solid_thickness<const D: usize>(
    case: &Case,
    walls: &[(Vector<D>, Surface<D>)],
) -> Result<()> {
    let support = case.support_radius();
    for (b, body) in case.bodies.iter().enumerate() {
        if !body.is_filled_through() {
            continue;
        }
        let deepest = walls
            .iter()
            .filter(|(_, s)| s.body as usize == b)
            .map(|(_, s)| s.depth)
            .fold(0.0, f64::max);
        let thickness = 2.0 * (deepest + 0.5 * case.dx);
        if thickness < support * (1.0 - 1e-9) {
            return Err(Error::input(format!(
                "body `{}`: a {} body in a flow is the fluid's wall too and must be at least the kernel support ({support:.4}) thick; it is {thickness:.4} (thin bodies are not built yet): thicken it or refine particles.dx",
                body.name,
                body.kind.name()
            )));
        }
    }
    Ok(())
}

/// Whether x lies beyond one of a container box's open faces (then it is not wall).
fn beyond_open_face<const D: usize>(shape: &Shape, open: &[bool; 6], x: &Vector<D>) -> bool {
    let Shape::Box { min, max } = shape else {
        return false;
    };
    (0..D).any(|k| (open[2 * k] && x[k] < min[k]) || (open[2 * k + 1] && x[k] > max[k]))
}

/// (all particles, material particles) of a v2 case, by filling it: what `sph check` reports,
/// and where it finds the errors of `fill`. A solid in a flow is material, though its
/// particles are the fluid's wall particles.
pub fn count(case: &Case) -> Result<(usize, usize)> {
    fn counts<const D: usize>(case: &Case) -> Result<(usize, usize)> {
        let f = fill::<D>(case)?;
        let solid = f
            .walls
            .iter()
            .filter(|(_, s)| case.bodies[s.body as usize].is_solid_in_flow())
            .count();
        let all = f.material.len() + f.walls.len() + f.buffers.len();
        Ok((all, f.material.len() + solid))
    }
    match case.dim {
        2 => counts::<2>(case),
        _ => counts::<3>(case),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tank with water at one end and a post, its sides `post_y` apart, away from the water.
    fn tank_with_post(post_y: [f64; 2], water_max_x: f64) -> Case {
        let text = format!(
            r#"
name = "t"
[domain]
min = [0.0, 0.0]
max = [2.0, 1.0]
[particles]
dx = 0.1
[material]
density = 1000.0
kinematic_viscosity = 1e-6
sound_speed = 10.0
[[body]]
name = "water"
kind = "fluid"
shape = {{ type = "box", min = [0.0, 0.0], max = [{water_max_x}, 0.5] }}
[[body]]
name = "tank"
kind = "wall"
container = true
shape = {{ type = "box", min = [0.0, 0.0], max = [2.0, 1.0] }}
[[body]]
name = "post"
kind = "wall"
shape = {{ type = "box", min = [1.2, {}], max = [1.6, {}] }}
[time]
end = 0.1
"#,
            post_y[0], post_y[1]
        );
        Case::parse(&text, "t.toml", &[]).unwrap()
    }

    fn post_depths(case: &Case) -> Vec<f64> {
        let filled = fill::<2>(case).unwrap();
        let mut depths: Vec<f64> = filled
            .walls
            .iter()
            .filter(|(_, s)| s.body == 2)
            .map(|(_, s)| s.depth)
            .collect();
        depths.sort_by(f64::total_cmp);
        depths
    }

    #[test]
    fn a_box_obstacle_away_from_the_material_has_its_first_layer_half_a_spacing_in() {
        // The post's faces at y = 0.25 and 0.65 fall on the shared lattice's points (centres
        // at (i + 1/2) 0.1): its own lattice puts the first layer 0.05 behind every face.
        let case = tank_with_post([0.25, 0.65], 0.4);
        let depths = post_depths(&case);
        assert!((depths[0] - 0.05).abs() < 1e-12, "{depths:?}");
        // A 4 x 4 box of 0.1 spacing, three layers deep: all 16 points, none on the surface.
        assert_eq!(depths.len(), 16);
        // Sides not multiples of dx (0.37 across y): the first layer (dx + 0.07) / 2 behind
        // the y faces, dx/2 behind the x faces.
        let depths = post_depths(&tank_with_post([0.25, 0.62], 0.4));
        assert!((depths[0] - 0.05).abs() < 1e-12, "{depths:?}");
        assert!(
            depths.iter().any(|d| (d - 0.085).abs() < 1e-12),
            "{depths:?}"
        );
    }

    #[test]
    fn a_box_face_on_a_lattice_row_is_warned_of() {
        // On the shared lattice (rows at (i + 1/2) 0.1) the post's faces at y = 0.25 and 0.65
        // lie on rows; its x faces and the tank's lie between them.
        let warnings = face_warnings(&tank_with_post([0.25, 0.65], 1.1));
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0].contains("body `post`: its bottom face (y = 0.25)"));
        assert!(warnings[1].contains("its top face (y = 0.65)"));
        // Between rows, or on a lattice of its own: none.
        assert!(face_warnings(&tank_with_post([0.2, 0.6], 1.1)).is_empty());
        assert!(face_warnings(&tank_with_post([0.25, 0.65], 0.4)).is_empty());
    }

    #[test]
    fn a_box_obstacle_near_the_material_stays_on_the_shared_lattice() {
        // Water reaching x = 1.1, within reach + dx of the post at x = 1.2: the post takes
        // the shared lattice, so the water and the post's layers interleave at dx.
        let case = tank_with_post([0.25, 0.65], 1.1);
        let filled = fill::<2>(&case).unwrap();
        let shared = |x: f64| ((x / 0.1 - 0.5).round() + 0.5) * 0.1;
        for (x, s) in filled.walls.iter().filter(|(_, s)| s.body == 2) {
            assert!((x[1] - shared(x[1])).abs() < 1e-9, "{x:?} {s:?}");
        }
    }
}
