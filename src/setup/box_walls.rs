//! Boundary particles outside the domain (docs/equations.md §4).
//!
//! - Heat: mirrored ghosts. Each ghost is the mirror image of a material particle across a
//!   side (or, near corners, across several), with T_g = 2 T_w - T_i at a Dirichlet side and
//!   T_g = T_i at an insulated one, composed across sides.
//! - Fluid: wall particles on the lattice continued beyond each wall, with the fictitious
//!   velocity of Morris, Fox & Zhu 1997 per fluid neighbour and the pressure extrapolated from
//!   the fluid as in Adami, Hu & Adams 2012.

use crate::base::vector::Vector;
use crate::case::{Case, Side};
use crate::store::particles::{Kind, Particles};

/// A mirrored ghost's temperature: T_g = offset + sign * T_source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ghost {
    pub source: usize,
    pub offset: f64,
    pub sign: f64,
}

/// The temperature rules of every boundary particle (heat): boundary particle g takes
///   T_g = offset_g + sum_s w_gs T_s
/// over material particles s. A mirrored ghost has one term (w = +-1); a wall particle of any
/// shape has the interpolation weights of its mirror point (src/boundary/wall.rs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GhostRules {
    offset: Vec<f64>,
    /// Rule g is `terms[start[g]..start[g + 1]]`.
    start: Vec<usize>,
    terms: Vec<(u32, f64)>,
}

impl GhostRules {
    /// Appends the rule of the next boundary particle.
    pub fn push(&mut self, offset: f64, terms: impl IntoIterator<Item = (usize, f64)>) {
        if self.start.is_empty() {
            self.start.push(0);
        }
        self.offset.push(offset);
        self.terms
            .extend(terms.into_iter().map(|(s, w)| (s as u32, w)));
        self.start.push(self.terms.len());
    }

    pub fn len(&self) -> usize {
        self.offset.len()
    }

    pub fn is_empty(&self) -> bool {
        self.offset.is_empty()
    }

    /// Rule g: its offset and its (material particle, weight) terms.
    pub fn rule(&self, g: usize) -> (f64, &[(u32, f64)]) {
        (
            self.offset[g],
            &self.terms[self.start[g]..self.start[g + 1]],
        )
    }

    /// T_g from the material temperatures, summed in the rule's order from the offset.
    #[inline]
    pub fn temperature(&self, g: usize, material: &[f64]) -> f64 {
        let (offset, terms) = self.rule(g);
        terms
            .iter()
            .fold(offset, |t, &(s, w)| t + w * material[s as usize])
    }

    pub fn memory_bytes(&self) -> usize {
        8 * (self.offset.capacity() + self.start.capacity())
            + std::mem::size_of::<(u32, f64)>() * self.terms.capacity()
    }
}

/// Mirrored ghost positions and rules for the material positions `x` (all material).
///
/// A ghost beyond several sides (a corner) is the image through each of them in turn. Where
/// two Dirichlet sides of different temperature meet, the composed rule depends on the order
/// of the mirrors (the exact field is singular there), so the rule is averaged over every
/// order: for a corner of two Dirichlet sides that gives T_g = T_i, the point reflection.
pub fn mirrored_ghosts<const D: usize>(case: &Case, x: &[Vector<D>]) -> Vec<(Vector<D>, Ghost)> {
    let support = case.support_radius();
    // (position, source, sides mirrored across as (axis, high))
    type Image<const D: usize> = (Vector<D>, usize, Vec<(usize, bool)>);
    let mut images: Vec<Image<D>> = x
        .iter()
        .enumerate()
        .map(|(i, &xi)| (xi, i, Vec::new()))
        .collect();
    for axis in 0..D {
        if case.is_periodic(axis) {
            continue;
        }
        let existing = images.len();
        for high in [false, true] {
            let plane = if high {
                case.domain.max[axis]
            } else {
                case.domain.min[axis]
            };
            for e in 0..existing {
                let (xe, source, ref sides) = images[e];
                if (xe[axis] - plane).abs() >= support {
                    continue;
                }
                let mut xm = xe;
                xm[axis] = 2.0 * plane - xe[axis];
                let mut sides = sides.clone();
                sides.push((axis, high));
                images.push((xm, source, sides));
            }
        }
    }
    images
        .into_iter()
        .skip(x.len())
        .map(|(xg, source, sides)| (xg, composed_rule(case, source, &sides)))
        .collect()
}

/// The mirror rule T -> a + s T of one side.
fn side_rule(case: &Case, axis: usize, high: bool) -> (f64, f64) {
    match case.side(axis, high) {
        Side::Dirichlet { temperature } => (2.0 * temperature, -1.0),
        _ => (0.0, 1.0),
    }
}

/// The rule of mirrors across `sides`, averaged over every order of applying them.
fn composed_rule(case: &Case, source: usize, sides: &[(usize, bool)]) -> Ghost {
    let rules: Vec<(f64, f64)> = sides.iter().map(|&(k, h)| side_rule(case, k, h)).collect();
    let orders = permutations(rules.len());
    let mut offset = 0.0;
    for order in &orders {
        // Compose T -> a + s T in this order; the sign s is the same in every order.
        let mut a = 0.0;
        for &r in order {
            let (ar, sr) = rules[r];
            a = ar + sr * a;
        }
        offset += a;
    }
    Ghost {
        source,
        offset: offset / orders.len() as f64,
        sign: rules.iter().map(|r| r.1).product(),
    }
}

/// Every order of 0..n (n <= 3 sides meet at a corner).
fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for shorter in permutations(n - 1) {
        for at in 0..=shorter.len() {
            let mut p = shorter.clone();
            p.insert(at, n - 1);
            out.push(p);
        }
    }
    out
}

/// A fluid wall particle: which wall plane it lies behind, how deep, and how the wall moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallParticle<const D: usize> {
    pub axis: usize,
    pub plane: f64,
    /// d_b: distance from the wall plane (> 0, outside the domain).
    pub depth: f64,
    pub velocity: Vector<D>,
}

impl<const D: usize> WallParticle<D> {
    /// Morris et al. 1997: the velocity this wall particle takes for fluid particle i at
    /// position `xi` with velocity `vi`, v_b = v_w - (d_b / d_f) (v_f - v_w), with d_b / d_f
    /// capped at 1.5 so that particles touching the wall do not see huge speeds.
    #[inline(always)]
    pub fn fictitious_velocity(&self, xi: &Vector<D>, vi: &Vector<D>) -> Vector<D> {
        const MAX_RATIO: f64 = 1.5;
        let d_f = (xi[self.axis] - self.plane).abs();
        let ratio = if d_f * MAX_RATIO > self.depth {
            self.depth / d_f
        } else {
            MAX_RATIO
        };
        std::array::from_fn(|k| self.velocity[k] - ratio * (vi[k] - self.velocity[k]))
    }
}

/// Pushes a fluid case's wall particles (the boundary lattice behind its walls) onto
/// `particles`, each with `mass`, density `rho0` and its wall's velocity, and returns them
/// classified (`wall_particles`), in the same order.
pub fn push_walls<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    mass: f64,
    rho0: f64,
) -> Vec<WallParticle<D>> {
    let points = crate::setup::lattice::boundary_lattice::<D>(case);
    let walls = wall_particles(case, &points);
    for (x, w) in points.iter().zip(&walls) {
        particles.push(Kind::Boundary, *x, mass, rho0, 0.0);
        let last = particles.len() - 1;
        particles.v[last] = w.velocity;
    }
    walls
}

/// Classifies boundary lattice points behind the walls.
pub fn wall_particles<const D: usize>(case: &Case, points: &[Vector<D>]) -> Vec<WallParticle<D>> {
    points
        .iter()
        .map(|x| {
            // The wall the point lies deepest behind (corner points: the first such axis).
            let mut best: Option<WallParticle<D>> = None;
            for axis in 0..D {
                for high in [false, true] {
                    let plane = if high {
                        case.domain.max[axis]
                    } else {
                        case.domain.min[axis]
                    };
                    let depth = if high {
                        x[axis] - plane
                    } else {
                        plane - x[axis]
                    };
                    if depth <= 0.0 || best.is_some_and(|b| b.depth >= depth) {
                        continue;
                    }
                    let Side::Wall { velocity } = case.side(axis, high) else {
                        continue;
                    };
                    best = Some(WallParticle {
                        axis,
                        plane,
                        depth,
                        velocity: std::array::from_fn(|k| velocity[k]),
                    });
                }
            }
            best.expect("boundary lattice points lie behind a wall")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::lattice::material_lattice;

    fn heat_case(extra: &str) -> Case {
        let text = format!(
            "name = \"b\"\nphysics = \"heat\"\n[domain]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n\
             [particles]\ndx = 0.1\n[time]\nend = 1.0\n{extra}"
        );
        Case::parse(&text, "b", &[]).unwrap()
    }

    #[test]
    fn ghosts_mirror_with_composed_rules() {
        let c = heat_case(
            "[boundary.bottom]\ntype = \"dirichlet\"\ntemperature = 1.0\n\
             [boundary.left]\ntype = \"dirichlet\"\ntemperature = 0.0\n",
        );
        let x = material_lattice::<2>(&c);
        let ghosts = mirrored_ghosts(&c, &x);
        // support 0.24 = 2.4 dx: 2 rows mirrored per side, 2 x 2 per corner
        assert_eq!(ghosts.len(), 4 * 20 + 4 * 4);
        let t_source = 0.3;
        for (xg, g) in &ghosts {
            let xs = x[g.source];
            // left: T -> -T; bottom: T -> 2 - T; right and top are insulated (T unchanged).
            // The bottom-left corner averages 2 - (-T) and -(2 - T): T.
            let (left, below) = (xg[0] < 0.0, xg[1] < 0.0);
            let expected = match (left, below) {
                (true, true) => t_source,
                (true, false) => -t_source,
                (false, true) => 2.0 - t_source,
                (false, false) => t_source,
            };
            if left {
                assert!((xg[0] + xs[0]).abs() < 1e-12);
            }
            if below {
                assert!((xg[1] + xs[1]).abs() < 1e-12);
            }
            let t_ghost = g.offset + g.sign * t_source;
            assert!((t_ghost - expected).abs() < 1e-15, "ghost at {xg:?}");
        }
    }

    #[test]
    fn fictitious_velocity_is_capped() {
        let w = WallParticle::<2> {
            axis: 1,
            plane: 0.0,
            depth: 0.5,
            velocity: [0.0; 2],
        };
        // d_f = 0.5 = d_b: mirror image velocity
        assert_eq!(w.fictitious_velocity(&[0.3, 0.5], &[2.0, 0.0]), [-2.0, 0.0]);
        // d_f = 0.1: ratio 5 capped at 1.5
        assert_eq!(w.fictitious_velocity(&[0.3, 0.1], &[2.0, 0.0]), [-3.0, 0.0]);
    }
}
