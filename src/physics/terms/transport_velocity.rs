//! The transport-velocity formulation (Adami, Hu & Adams 2013): particles move with the
//! transport velocity v~ = v + dt/2 a~ of the step (src/solver/), pushed by a constant
//! background pressure p_b towards a uniform arrangement,
//!   a~_i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij            (Adami 2013, Eq. 13)
//! over every neighbour, walls included; and the momentum equation gains the divergence of
//! the stress A = rho v (x) (v~ - v) their motion relative to the flow carries,
//!   dv_i/dt += (1 / m_i) sum_j (V_i^2 + V_j^2) (A_i + A_j) / 2 . grad_i W_ij   (Eq. 9)
//! with (A . grad W)_a = rho v_a (v~ - v) . grad W, and A = 0 at walls. A_i's part is
//! A_i . sum_j (V_i^2 + V_j^2) grad_i W_ij, the background pressure's own sum.

use super::{Pair, PairTerm, Particle, Rates, dot, lanes};
use crate::base::lanes::{F64x4, Real};
use crate::base::vector::Vector;

/// p_b, and v~ - v of each fluid particle over the step in progress (the records before the
/// walls' are the fluid's).
pub struct TransportVelocity<'a, const D: usize> {
    pub background_pressure: f64,
    pub transport: &'a [Vector<D>],
}

/// Particle i's sums.
pub struct TransportSums<const D: usize> {
    /// sum_j (V_i^2 + V_j^2) grad_i W_ij
    background: [F64x4; D],
    /// sum_j (V_i^2 + V_j^2) A_j . grad_i W_ij
    stress: [F64x4; D],
}

impl<const D: usize> PairTerm<D> for TransportVelocity<'_, D> {
    type Sum = TransportSums<D>;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> TransportSums<D> {
        let z = F64x4::splat(0.0);
        TransportSums {
            background: [z; D],
            stress: [z; D],
        }
    }

    #[inline(always)]
    fn add(&self, sums: &mut TransportSums<D>, i: &Particle<D>, pair: &Pair<'_, D>) {
        let volumes2 = pair
            .volume
            .mul_add(pair.volume, F64x4::splat(i.record.volume * i.record.volume));
        for k in 0..D {
            sums.background[k] = volumes2.mul_add(pair.grad_w[k], sums.background[k]);
        }
        let transport: [F64x4; D] = std::array::from_fn(|k| {
            F64x4::from_fn(|l| self.transport.get(pair.j[l]).map_or(0.0, |t| t[k]))
        });
        // (V_i^2 + V_j^2) rho_j (v~ - v)_j . grad W, times v_j; walls (past the fluid's
        // records) have no transport
        let rho_j = lanes(&pair.other, |o| o.mass) / pair.volume;
        let factor = volumes2 * rho_j * dot(&transport, &pair.grad_w);
        for k in 0..D {
            let v_j = F64x4::from_fn(|l| pair.other[l].v[k]);
            sums.stress[k] = factor.mul_add(v_j, sums.stress[k]);
        }
    }

    #[inline(always)]
    fn finish(&self, sums: TransportSums<D>, i: &Particle<D>, rates: &mut Rates<D>) {
        let background = sums.background.map(|s| s.sum());
        let inverse_mass = 1.0 / i.record.mass;
        let transport_i = self.transport[i.index];
        // A_i . sum_j (V_i^2 + V_j^2) grad_i W_ij = rho_i v_i ((v~ - v)_i . background)
        let own = i.rho * crate::base::vector::dot(&transport_i, &background);
        for k in 0..D {
            rates.acceleration[k] +=
                0.5 * inverse_mass * (own * i.record.v[k] + sums.stress[k].sum());
            rates.transport_acceleration[k] =
                -self.background_pressure * inverse_mass * background[k];
        }
    }
}
