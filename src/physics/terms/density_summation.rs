//! The density by summation, which the transport-velocity formulation takes in place of the
//! continuity equation (Adami, Hu & Adams 2013, Eq. 2; Monaghan 1992):
//!   rho_i = sum_j m_j W_ij / sigma_0, j = i included, walls and buffers at their own mass,
//! sigma_0 = dx^D sum W over the lattice (`SmoothingKernel::lattice_sum`), so that the lattice
//! the bodies are filled on is at rho0 exactly (SPHinXsys divides by its lattice's sum too).
//! The density then follows the arrangement itself: particles that bunch up are pressed
//! apart, where the continuity equation would remember a bunched start as its rest state and
//! pull the background pressure's rearrangement back (a jittered fluid at rest under the
//! transport velocity collapsed into pairs with it).

use super::{Pair, PairTerm, Particle, Rates, lanes};
use crate::base::lanes::{F64x4, Real};
use crate::kernel::{Kernel, SmoothingKernel};

pub struct DensitySummation<'a, K> {
    pub kernel: &'a SmoothingKernel,
    pub shape: K,
    /// 1 / sigma_0
    pub inverse_lattice_sum: f64,
}

impl<K: Kernel, const D: usize> PairTerm<D> for DensitySummation<'_, K> {
    /// sum_{j != i} m_j W_ij
    type Sum = F64x4;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> F64x4 {
        F64x4::splat(0.0)
    }

    #[inline(always)]
    fn add(&self, density: &mut F64x4, _: &Particle<D>, pair: &Pair<'_, D>) {
        let w = self.kernel.w_of(&self.shape, pair.r);
        *density = lanes(&pair.other, |o| o.mass).mul_add(w, *density);
    }

    #[inline(always)]
    fn finish(&self, density: F64x4, i: &Particle<D>, rates: &mut Rates<D>) {
        rates.summed_density =
            (density.sum() + i.record.mass * self.kernel.w(0.0)) * self.inverse_lattice_sum;
    }
}
