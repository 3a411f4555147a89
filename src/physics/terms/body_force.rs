//! The body force per unit mass F of seed Eq. 5 (`forces.body` plus `forces.gravity`): no sum
//! over neighbours.

use super::{Pair, PairTerm, Particle, Rates};
use crate::base::vector::Vector;

pub struct BodyForce<const D: usize>(pub Vector<D>);

impl<const D: usize> PairTerm<D> for BodyForce<D> {
    type Sum = ();

    #[inline(always)]
    fn start(&self, _: &Particle<D>) {}

    #[inline(always)]
    fn add(&self, _: &mut (), _: &Particle<D>, _: &Pair<'_, D>) {}

    #[inline(always)]
    fn finish(&self, _: (), _: &Particle<D>, rates: &mut Rates<D>) {
        for k in 0..D {
            rates.acceleration[k] += self.0[k];
        }
    }
}
