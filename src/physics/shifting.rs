//! Particle shifting against the disorder that shear brings (Lind, Xu, Stansby & Rogers 2012,
//! with the diffusion coefficient of Skillen, Lind, Stansby & Rogers 2013): after each step
//! every fluid particle moves by
//!
//!   dr_i = -A h |v_i| dt grad C_i,
//!
//! grad C_i the concentration gradient the step's momentum pass summed at its end
//! (src/physics/terms/concentration.rs); a shift is limited to 0.1 h. Velocities and
//! densities are not corrected (the shift is a small fraction of dx per step, far below the
//! flows' length scales). For internal flows only: no free-surface treatment yet.

use rayon::prelude::*;

use crate::base::vector::{Vector, dot};

/// The largest shift, as a fraction of h.
const MAX_SHIFT: f64 = 0.1;

/// dr_i of every fluid particle into `shift`, from its concentration gradient and velocity:
/// `a` is A, `dt` the step just taken.
pub fn shifts<const D: usize>(
    concentration_gradient: &[Vector<D>],
    v: &[Vector<D>],
    h: f64,
    a: f64,
    dt: f64,
    shift: &mut [Vector<D>],
) {
    shift
        .par_iter_mut()
        .zip(concentration_gradient)
        .zip(v)
        .for_each(|((s, grad_c), v)| {
            let speed = dot(v, v).sqrt();
            let mut d: Vector<D> = grad_c.map(|g| -a * h * speed * dt * g);
            let length = dot(&d, &d).sqrt();
            if length > MAX_SHIFT * h {
                d = d.map(|c| c * MAX_SHIFT * h / length);
            }
            *s = d;
        });
}
