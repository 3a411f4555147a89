//! The gradient of the particle concentration that particle shifting moves particles down
//! (Lind, Xu, Stansby & Rogers 2012), with Monaghan 2000's anti-clumping factor:
//!   grad C_i = sum_j V_j (1 + 0.2 (W_ij / W(dx))^4) grad_i W_ij
//! over every neighbour, walls included (so that particles keep off them). It adds nothing to
//! the rates but `Rates::concentration_gradient`; src/physics/shifting.rs turns it into the
//! step's shift.

use super::{Pair, PairTerm, Particle, Rates};
use crate::base::lanes::{F64x4, Real};
use crate::kernel::{Kernel, SmoothingKernel};

/// The kernel, its shape and 1 / W(dx).
pub struct ConcentrationGradient<'a, K> {
    pub kernel: &'a SmoothingKernel,
    pub shape: K,
    pub inverse_w_dx: f64,
}

impl<K: Kernel, const D: usize> PairTerm<D> for ConcentrationGradient<'_, K> {
    /// sum_j V_j (1 + 0.2 (W_ij / W(dx))^4) grad_i W_ij
    type Sum = [F64x4; D];

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> [F64x4; D] {
        [F64x4::splat(0.0); D]
    }

    #[inline(always)]
    fn add(&self, sum: &mut [F64x4; D], _: &Particle<D>, pair: &Pair<'_, D>) {
        let ratio = self.kernel.w_of(&self.shape, pair.r) * F64x4::splat(self.inverse_w_dx);
        let ratio2 = ratio * ratio;
        let factor = pair.volume * (F64x4::splat(0.2) * ratio2).mul_add(ratio2, F64x4::splat(1.0));
        for k in 0..D {
            sum[k] = factor.mul_add(pair.grad_w[k], sum[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, sum: [F64x4; D], _: &Particle<D>, rates: &mut Rates<D>) {
        rates.concentration_gradient = sum.map(|s| s.sum());
    }
}
