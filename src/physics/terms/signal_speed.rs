//! The pair speed of Monaghan & Kos 1999's time step,
//!   dt = cfl min(min_i sqrt(h / |a_i|), h / (c0 + max_ij |h v_ij . r_ij / (r^2 + eta^2)|)):
//! its max over particle i's listed neighbours (those within the support and the lists'
//! skin). It adds nothing to the rates but `Rates::pair_speed`.

use super::{Pair, PairTerm, Particle, Rates, dot};
use crate::base::lanes::{F64x4, Real};

/// h.
pub struct SignalSpeed(pub f64);

impl<const D: usize> PairTerm<D> for SignalSpeed {
    /// max_j |v_ij . r_ij| / (r^2 + eta^2), lane by lane
    type Sum = F64x4;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> F64x4 {
        F64x4::splat(0.0)
    }

    #[inline(always)]
    fn add(&self, largest: &mut F64x4, _: &Particle<D>, pair: &Pair<'_, D>) {
        let mu = dot(&pair.vij, &pair.rij) / pair.guarded;
        *largest = largest.max(mu.max(-mu));
    }

    #[inline(always)]
    fn finish(&self, largest: F64x4, _: &Particle<D>, rates: &mut Rates<D>) {
        let lanes = largest.to_array();
        rates.pair_speed = self.0 * lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]));
    }
}
