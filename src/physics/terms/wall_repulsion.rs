//! Monaghan 1994's repulsive boundary force, kept to distances that the flow itself does not
//! bring a fluid particle to (a safety against a wall being crossed, not the wall's pressure),
//! and to particles on their way in: for a wall particle b closer than r0 to fluid particle i,
//! with v_ib . r_ib < 0,
//!   dv_i/dt += sum_b D ((r0 / r)^12 - (r0 / r)^4) r_ib / r^2,
//! with r0 = `particles.wall_repulsion` dx and D of the order of the square of the largest
//! velocity, D = (c0 / 10)^2, c0 being about ten times it by the case rule
//! (docs/case-format.md). A fluid particle at rest is dx from a box wall's first layer; r0 is
//! past the largest gap between that layer's particles, dx / 2 in 2D and dx / sqrt 2 in 3D
//! (0.55 and 0.9 dx under a free surface). Only approaching pairs: pushing a particle on
//! its way out too made the force an elastic bounce, which tore the 2D dam break's front
//! particles off the front at the far wall (docs/validation.md §7).
//!
//! A wall whose pressure is taken from the fluid's (Adami, Hu & Adams 2012) pushes a sheet of
//! fluid at zero pressure or in tension with nothing; this does (the 3D dam break's post).

use super::{Pair, PairTerm, Particle, Rates, dot};
use crate::base::lanes::{F64x4, Real};

/// D, r0^2 and the records of the wall particles (open boundaries' buffer particles, after
/// them, take no part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallRepulsion {
    pub strength: f64,
    pub range_squared: f64,
    /// The wall particles' records are walls.0..walls.1.
    pub walls: (usize, usize),
}

impl WallRepulsion {
    /// None: no wall pushes.
    pub const NONE: Self = WallRepulsion {
        strength: 0.0,
        range_squared: 0.0,
        walls: (0, 0),
    };

    /// `range` = r0 / dx (`particles.wall_repulsion`), D = (c0 / 10)^2.
    pub fn new(range: f64, dx: f64, c0: f64, walls: std::ops::Range<usize>) -> Self {
        WallRepulsion {
            strength: (0.1 * c0).powi(2),
            range_squared: (range * dx).powi(2),
            walls: (walls.start, walls.end),
        }
    }

    pub fn is_on(&self) -> bool {
        self.range_squared > 0.0 && self.walls.1 > self.walls.0
    }
}

impl<const D: usize> PairTerm<D> for WallRepulsion {
    /// sum_b ((r0 / r)^12 - (r0 / r)^4) r_ib / r^2 over the walls closer than r0
    type Sum = [F64x4; D];

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> [F64x4; D] {
        [F64x4::splat(0.0); D]
    }

    #[inline(always)]
    fn add(&self, sum: &mut [F64x4; D], _: &Particle<D>, pair: &Pair<'_, D>) {
        // Nearly every pair is fluid-fluid or farther than r0: one test of the indices first.
        let (first, end) = self.walls;
        let wall = |l: usize| (first..end).contains(&pair.j[l]);
        if !(0..4).any(wall) {
            return;
        }
        let r2 = pair.r2.to_array();
        let near = |l: usize| wall(l) && r2[l] < self.range_squared && r2[l] > 0.0;
        if !(0..4).any(near) {
            return;
        }
        let approach = dot(&pair.vij, &pair.rij).to_array();
        let close = |l: usize| near(l) && approach[l] < 0.0;
        let factor = F64x4::from_fn(|l| {
            if close(l) {
                let q4 = (self.range_squared / r2[l]).powi(2);
                (q4 * q4 * q4 - q4) / r2[l]
            } else {
                0.0
            }
        });
        for k in 0..D {
            sum[k] = factor.mul_add(pair.rij[k], sum[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, sum: [F64x4; D], _: &Particle<D>, rates: &mut Rates<D>) {
        for k in 0..D {
            rates.acceleration[k] += self.strength * sum[k].sum();
        }
    }
}
