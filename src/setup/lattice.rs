//! Lattice builders: material particle centres at min + (i + 1/2) dx, optional `[[region]]`
//! fills and jitter; the padded lattice of boundary layers outside the non-periodic sides.

use crate::base::rng::SplitMix64;
use crate::base::vector::Vector;
use crate::case::Case;

/// Calls `f` with every point min + (i + 1/2) dx of a lattice with `counts[k]` points along
/// axis k starting at `start[k]` (in units of dx, may be negative), in row-major order
/// (x fastest).
fn for_each_lattice_point<const D: usize>(
    case: &Case,
    start: [i64; D],
    counts: [usize; D],
    mut f: impl FnMut(Vector<D>),
) {
    let total: usize = counts.iter().product();
    for flat in 0..total {
        let mut rest = flat;
        let x = std::array::from_fn(|k| {
            let i = (rest % counts[k]) as i64;
            rest /= counts[k];
            case.domain.min[k] + ((start[k] + i) as f64 + 0.5) * case.dx
        });
        f(x);
    }
}

/// Material particle centres: the lattice filling the domain (or its regions), jittered by up
/// to `particles.jitter * dx` along each axis.
pub fn material_lattice<const D: usize>(case: &Case) -> Vec<Vector<D>> {
    let counts: [usize; D] = std::array::from_fn(|k| case.lattice_counts()[k]);
    let mut points = Vec::with_capacity(counts.iter().product());
    for_each_lattice_point(case, [0; D], counts, |x| {
        if case.regions.is_empty() || case.regions.iter().any(|r| r.contains(&x)) {
            points.push(x);
        }
    });
    if case.jitter > 0.0 {
        let mut rng = SplitMix64::new(case.seed);
        let amplitude = case.jitter * case.dx;
        for x in &mut points {
            for xk in x.iter_mut() {
                *xk += amplitude * rng.symmetric();
            }
        }
    }
    points
}

/// Boundary-layer lattice points: the lattice continued `boundary_layers` deep beyond every
/// non-periodic side (corners included), excluding the domain itself.
pub fn boundary_lattice<const D: usize>(case: &Case) -> Vec<Vector<D>> {
    let n = case.lattice_counts();
    let layers = case.boundary_layers as i64;
    let pad: [i64; D] = std::array::from_fn(|k| if case.is_periodic(k) { 0 } else { layers });
    let start: [i64; D] = std::array::from_fn(|k| -pad[k]);
    let counts: [usize; D] = std::array::from_fn(|k| n[k] + 2 * pad[k] as usize);
    let mut points = Vec::new();
    for_each_lattice_point(case, start, counts, |x| {
        let outside = (0..D).any(|k| x[k] < case.domain.min[k] || x[k] > case.domain.max[k]);
        if outside {
            points.push(x);
        }
    });
    points
}

/// Material particles on the full lattice (an upper bound when regions are given).
pub fn material_particle_estimate(case: &Case) -> usize {
    if case.regions.is_empty() {
        case.lattice_counts().iter().product()
    } else if case.dim == 2 {
        material_lattice::<2>(case).len()
    } else {
        material_lattice::<3>(case).len()
    }
}

/// Particles the case will create, boundary layers included, computed without allocating.
pub fn estimated_particles(case: &Case) -> usize {
    let counts = case.lattice_counts();
    let full: usize = counts.iter().product();
    let padded: usize = (0..case.dim)
        .map(|k| {
            let pad = if case.is_periodic(k) {
                0
            } else {
                2 * case.boundary_layers
            };
            counts[k] + pad
        })
        .product();
    let material = if case.regions.is_empty() {
        full
    } else {
        material_particle_estimate(case)
    };
    material + (padded - full)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    fn case(extra: &str) -> Case {
        let text = format!(
            "name = \"g\"\nphysics = \"fluid\"\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, 0.5]\n\
             [particles]\ndx = 0.1\nkernel = \"quintic\"\n[material]\nsound_speed = 1.0\n[time]\nend = 1.0\n{extra}"
        );
        Case::parse(&text, "g", &[]).unwrap()
    }

    #[test]
    fn lattice_centres_sit_half_a_spacing_inside() {
        let c = case("");
        let pts = material_lattice::<2>(&c);
        assert_eq!(pts.len(), 50);
        assert!((pts[0][0] - 0.05).abs() < 1e-15 && (pts[0][1] - 0.05).abs() < 1e-15);
        assert!((pts[49][0] - 0.95).abs() < 1e-12 && (pts[49][1] - 0.45).abs() < 1e-12);
    }

    #[test]
    fn regions_select_lattice_points() {
        let c = case("[[region]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.2]\n");
        assert_eq!(material_lattice::<2>(&c).len(), 8);
    }

    #[test]
    fn jitter_is_bounded_and_reproducible() {
        let c = case("");
        let c = Case { jitter: 0.3, ..c };
        let a = material_lattice::<2>(&c);
        let b = material_lattice::<2>(&c);
        assert_eq!(a, b);
        let regular = material_lattice::<2>(&Case {
            jitter: 0.0,
            ..c.clone()
        });
        let mut moved = 0;
        for (p, q) in a.iter().zip(&regular) {
            for k in 0..2 {
                assert!((p[k] - q[k]).abs() <= 0.3 * c.dx);
                moved += (p[k] != q[k]) as usize;
            }
        }
        assert_eq!(moved, 100);
        let other = material_lattice::<2>(&Case { seed: 2, ..c });
        assert_ne!(a, other);
    }

    #[test]
    fn boundary_layers_wrap_the_domain() {
        let c = case("");
        // quintic, h = dx: support 3 dx, 3 layers on every side
        assert_eq!(boundary_lattice::<2>(&c).len(), 16 * 11 - 50);
        let c =
            case("[boundary.left]\ntype = \"periodic\"\n[boundary.right]\ntype = \"periodic\"\n");
        assert_eq!(boundary_lattice::<2>(&c).len(), 2 * 3 * 10);
        assert_eq!(estimated_particles(&c), 50 + 60);
    }
}
