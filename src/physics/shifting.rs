//! Particle shifting against the disorder that shear brings (Lind, Xu, Stansby & Rogers 2012,
//! with the diffusion coefficient of Skillen, Lind, Stansby & Rogers 2013): after each step
//! every fluid particle moves by
//!
//!   dr_i = -A h |v_i| dt grad C_i,  grad C_i = sum_j V_j (1 + 0.2 (W_ij / W(dx))^4) grad_i W_ij,
//!
//! the gradient of the particle concentration over every neighbour (walls included, so that
//! particles keep off them), with the anti-clumping term of Monaghan 2000; a shift is limited
//! to 0.1 h. Velocities and densities are not corrected (the shift is a small fraction of dx
//! per step, far below the flows' length scales). For internal flows only: no free-surface
//! treatment yet.

use rayon::prelude::*;

use crate::kernel::SmoothingKernel;
use crate::neighbors::NeighborList;
use crate::physics::fluid::FluidRecord;
use crate::vector::{Vector, dot};

/// The largest shift, as a fraction of h.
const MAX_SHIFT: f64 = 0.1;

/// dr_i of every fluid particle (the first `shift.len()` records), into `shift`: `a` is A,
/// `dx` the lattice spacing, `dt` the step just taken.
#[allow(clippy::too_many_arguments)]
pub fn shifts<const D: usize>(
    records: &[FluidRecord<D>],
    x: &[Vector<D>],
    neighbors: &NeighborList<D>,
    kernel: &SmoothingKernel,
    a: f64,
    dx: f64,
    dt: f64,
    shift: &mut [Vector<D>],
) {
    let (h, w_dx) = (kernel.h, kernel.w(dx));
    shift.par_iter_mut().enumerate().for_each(|(i, s)| {
        let mut grad_c = [0.0; D];
        neighbors.for_each_neighbor(x, i, |j, rij, r2| {
            let r = r2.sqrt();
            let ratio = kernel.w(r) / w_dx;
            let factor = records[j].volume * (1.0 + 0.2 * ratio.powi(4)) * kernel.dw_dr(r) / r;
            for k in 0..D {
                grad_c[k] += factor * rij[k];
            }
        });
        let speed = dot(&records[i].v, &records[i].v).sqrt();
        let mut d: Vector<D> = grad_c.map(|g| -a * h * speed * dt * g);
        let length = dot(&d, &d).sqrt();
        if length > MAX_SHIFT * h {
            d = d.map(|c| c * MAX_SHIFT * h / length);
        }
        *s = d;
    });
}
