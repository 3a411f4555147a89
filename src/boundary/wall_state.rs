//! Wall states of the fluid: the pressure and smoothed velocity a wall particle takes from
//! the fluid next to it (Adami, Hu & Adams 2012), and that state at the box sides' walls.

use rayon::prelude::*;

use crate::base::vector::{Vector, dot};
use crate::kernel::SmoothingKernel;
use crate::physics::eos::Eos;
use crate::store::neighbors::NeighborList;
use crate::store::particles::Particles;

/// Adami, Hu & Adams 2012, Eq. 27, at wall particle b from its fluid neighbours f < n (Shepard
/// sums): the pressure p_b = (sum_f p_f W_bf + g_rel . sum_f rho_f r_bf W_bf) / sum_f W_bf,
/// g_rel = g - a_b, and the smoothed velocity u~_b = sum_f v_f W_bf / sum_f W_bf. None where no
/// fluid particle is within the support.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn adami_wall_state<const D: usize>(
    b: usize,
    n: usize,
    x: &[Vector<D>],
    v_fluid: &[Vector<D>],
    (p_fluid, rho_fluid): (&[f64], &[f64]),
    neighbors: &NeighborList<D>,
    kernel: &SmoothingKernel,
    g_rel: &Vector<D>,
) -> Option<(f64, Vector<D>)> {
    let (mut sum_w, mut sum_p, mut sum_hydro) = (0.0, 0.0, 0.0);
    let mut sum_v = [0.0; D];
    neighbors.for_each_neighbor(x, b, |f, r_bf, r2| {
        if f >= n {
            return;
        }
        let w_bf = kernel.w(r2.sqrt());
        sum_w += w_bf;
        sum_p += p_fluid[f] * w_bf;
        sum_hydro += rho_fluid[f] * dot(g_rel, &r_bf) * w_bf;
        for k in 0..D {
            sum_v[k] += v_fluid[f][k] * w_bf;
        }
    });
    (sum_w > 0.0).then(|| ((sum_p + sum_hydro) / sum_w, sum_v.map(|s| s / sum_w)))
}

/// `adami_wall_state`'s pressure at every wall particle of the box sides, and the wall density
/// the equation of state gives for it. These walls do not accelerate (a_w = 0); g is the body
/// force. A wall particle with no fluid neighbour takes p = 0.
pub fn extrapolate_wall_pressure<const D: usize>(
    particles: &mut Particles<D>,
    neighbors: &NeighborList<D>,
    kernel: &SmoothingKernel,
    eos: &Eos,
    body_force: &Vector<D>,
) {
    let n = particles.n_material;
    let sections = particles.sections();
    let (x, v) = (&particles.x, &particles.v[..n]);
    let (p_fluid, p_wall) = particles.p.split_at_mut(n);
    let (rho_fluid, rho_wall) = particles.rho.split_at_mut(n);
    let fluid = (&*p_fluid, &*rho_fluid);
    p_wall
        .par_iter_mut()
        .zip(rho_wall.par_iter_mut())
        .enumerate()
        .for_each(|(w, (p_w, rho_w))| {
            let state = adami_wall_state(
                sections.wall(w),
                n,
                x,
                v,
                fluid,
                neighbors,
                kernel,
                body_force,
            );
            *p_w = state.map_or(0.0, |(p, _)| p);
            *rho_w = eos.density(*p_w);
        });
}
