//! The viscous term of seed Eq. 5 (Morris, Fox & Zhu 1997):
//! dv_i/dt = (mu_i + mu_j)/(rho_i rho_j) m_j (r_ij . grad_i W_ij)/(r^2 + eta^2) v_ij, i.e.
//! (mu / rho_i) L_i v with L_i v = 2 sum_j V_j F_ij (v_i - v_j) and uniform mu.
//!
//! The scheme (src/approx) normalises the Laplacian and cancels its first-moment error with
//! its velocity gradient; the moments are summed in the same pass, since particles move.
//! Walls enter through the fictitious velocity v_j of a wall particle, from its `WallRecord`:
//! Morris's plane rule (the box walls of v1 cases, `particles.wall_velocity = "morris"`) or
//! the `viscous_shift` of the other rules at walls of any shape (src/boundary/wall.rs).

use super::{Pair, PairTerm, Particle, Rates, dot};
use crate::base::lanes::{F64x4, LANES, Real};
use crate::base::vector::Vector;
use crate::case::Scheme;
use crate::kernel::{Kernel, SmoothingKernel};
use crate::physics::approx::{Correction, LaplacianCoefficients, Moments};
use crate::physics::records::{FluidRecord, WallRecord};

/// mu, the kernel (the FPM moments need W) and the walls' records; `SCHEME` numbers the
/// scheme.
pub struct Viscosity<'a, K, const D: usize, const SCHEME: u8> {
    pub dynamic_viscosity: f64,
    pub kernel: &'a SmoothingKernel,
    pub shape: K,
    /// The wall particles' wall records (record `fluid_records + w` has wall record w).
    pub wall_records: &'a [WallRecord<D>],
    /// n: the records before the walls' are the fluid's.
    pub fluid_records: usize,
    /// Whether each axis is periodic (`NeighborList::periodic`).
    pub periodic: [bool; D],
}

/// The viscous sums of particle i.
pub struct ViscousSums<const D: usize> {
    /// sum_j V_j F_ij (v_i - v_j), v_j the fictitious velocity for a wall particle
    laplacian: [F64x4; D],
    moments: Moments<D, F64x4>,
    /// sum_j V_j (v_i - v_j)_k W_ij and sum_j V_j (v_i - v_j)_k grad_i W_ij
    value_sum: [F64x4; D],
    gradient_sum: [[F64x4; D]; D],
}

impl<K: Kernel, const D: usize, const SCHEME: u8> PairTerm<D> for Viscosity<'_, K, D, SCHEME> {
    type Sum = ViscousSums<D>;

    #[inline(always)]
    fn start(&self, _: &Particle<D>) -> ViscousSums<D> {
        let z = F64x4::splat(0.0);
        ViscousSums {
            laplacian: [z; D],
            moments: Moments::zero(),
            value_sum: [z; D],
            gradient_sum: [[z; D]; D],
        }
    }

    #[inline(always)]
    fn add(&self, sums: &mut ViscousSums<D>, i: &Particle<D>, pair: &Pair<'_, D>) {
        let scheme = Scheme::from_index(SCHEME);
        // The viscous term sees a wall particle with a plane at its fictitious velocity
        // (Morris, Fox & Zhu 1997), v_b = v_w - (d_b / d_f) (v_i - v_w), d_b / d_f capped at
        // 1.5: then v_i - v_b = (1 + d_b / d_f) (v_i - v_w), v_i - v_w = v_ij + shift (walls of
        // any shape shift it). It weighs V_j (1 + d_b / d_f) (v_ij + shift); a chunk of four
        // fluid neighbours (j < n: the walls' records come after the fluid's) has neither
        // ratio nor shift, V_j (1 + 0) = V_j and v_ij + 0 = v_ij exactly.
        let n = self.fluid_records;
        let vj = pair.volume;
        let (viscous_volume, vij_viscous) = if pair.j.iter().any(|&j| j >= n) {
            let walls = pair.j.map(|j| {
                j.checked_sub(n)
                    .map_or(&WallRecord::FLUID, |w| &self.wall_records[w])
            });
            let ratio = morris_ratio(&walls, &pair.other, &i.record.x, &pair.rij, &self.periodic);
            let shifted: [F64x4; D] = std::array::from_fn(|k| {
                pair.vij[k] + F64x4::from_fn(|l| walls[l].viscous_shift[k])
            });
            (vj.mul_add(ratio, vj), shifted)
        } else {
            (vj, pair.vij)
        };
        let laplacian_weight = viscous_volume * pair.f_ij;
        for k in 0..D {
            sums.laplacian[k] = laplacian_weight.mul_add(vij_viscous[k], sums.laplacian[k]);
        }
        if scheme != Scheme::Sph {
            let needs_w = scheme == Scheme::Fpm;
            let w = if needs_w {
                self.kernel.w_of(&self.shape, pair.r)
            } else {
                F64x4::splat(0.0)
            };
            sums.moments
                .add_needed(scheme, vj, &pair.rij, pair.r2, &pair.grad_w, w, pair.f_ij);
            for k in 0..D {
                let weighted = viscous_volume * vij_viscous[k];
                if needs_w {
                    sums.value_sum[k] = weighted.mul_add(w, sums.value_sum[k]);
                }
                for a in 0..D {
                    sums.gradient_sum[k][a] =
                        weighted.mul_add(pair.grad_w[a], sums.gradient_sum[k][a]);
                }
            }
        }
    }

    #[inline(always)]
    fn finish(&self, sums: ViscousSums<D>, i: &Particle<D>, rates: &mut Rates<D>) {
        let scheme = Scheme::from_index(SCHEME);
        // L_i v = 2 sum_j V_j (v_i - v_j) F_ij
        let laplacian = sums.laplacian.map(|l| 2.0 * l.sum());
        let viscous = if scheme == Scheme::Sph {
            laplacian
        } else {
            let mut moments = sums.moments.lane_sum(scheme);
            if scheme == Scheme::Fpm {
                moments.shepard += i.record.volume * self.kernel.w(0.0);
            }
            let correction = Correction::new(scheme, &moments);
            rates.fell_back = correction.fell_back;
            std::array::from_fn(|k| {
                // s0 = sum V (v_j - v_i)_k W, s1 = sum V (v_j - v_i)_k grad W
                let s1 = sums.gradient_sum[k].map(|g| -g.sum());
                let gradient = correction.gradient.apply(-sums.value_sum[k].sum(), &s1);
                correction.laplacian(laplacian[k], &gradient)
            })
        };
        let mu = self.dynamic_viscosity;
        for k in 0..D {
            rates.acceleration[k] += mu / i.rho * viscous[k];
        }
    }
}

/// Morris, Fox & Zhu 1997: d_b / d_f for fluid particle i at `xi` and its neighbours `other`
/// with wall records `walls`, d_f = c_b - n_b . x_i its distance to wall particle b's plane
/// (`WallPlane`), x_i taken at its image nearest b, x_b + r_ij, on the periodic axes; capped at
/// 1.5, which d_f <= 0 (i level with the plane or behind it) takes too. 0 where d_b = 0.
#[inline(always)]
fn morris_ratio<const D: usize>(
    walls: &[&WallRecord<D>; LANES],
    other: &[&FluidRecord<D>; LANES],
    xi: &Vector<D>,
    rij: &[F64x4; D],
    periodic: &[bool; D],
) -> F64x4 {
    let plane = |l: usize| &walls[l].plane;
    let x_image: [F64x4; D] = std::array::from_fn(|k| {
        if periodic[k] {
            F64x4::from_fn(|l| other[l].x[k]) + rij[k]
        } else {
            F64x4::splat(xi[k])
        }
    });
    let n_b: [F64x4; D] = std::array::from_fn(|k| F64x4::from_fn(|l| plane(l).normal[k]));
    let d_f = F64x4::from_fn(|l| plane(l).offset) - dot(&n_b, &x_image);
    // 1 / d_f stays finite, so that d_b = 0 gives 0 (not 0 * inf) and d_f <= 0 the cap.
    let inverse_d_f = F64x4::splat(1.0) / d_f.max(F64x4::splat(f64::MIN_POSITIVE));
    (F64x4::from_fn(|l| plane(l).depth) * inverse_d_f).min(F64x4::splat(1.5))
}

/// The viscous term with fpm's or dfpm's own second-order Laplacian
/// (`particles.viscous_laplacian = "second-order"`, src/approx `HessianMoments`):
///   dv_i/dt += (mu / rho_i) sum_j a_ij (v_j - v_i),
/// a_ij the scheme's coefficients (`LaplacianCoefficients`; exact for quadratic fields with
/// fpm), and a wall neighbour's v_i - v_j the pair loop's, (1 + d_b / d_f) (v_ib + shift). A
/// pass of its own after the pair loop: each particle's moments need all its neighbours before
/// the first coefficient. `fell_back` records fpm's fallbacks.
#[allow(clippy::too_many_arguments)]
pub fn add_second_order_viscosity<const D: usize>(
    scheme: Scheme,
    dynamic_viscosity: f64,
    particles: &crate::store::particles::Particles<D>,
    (records, wall_records): (&[FluidRecord<D>], &[WallRecord<D>]),
    neighbors: &crate::store::neighbors::NeighborList<D>,
    kernel: &SmoothingKernel,
    acceleration: &mut [Vector<D>],
    fell_back: &mut [bool],
) {
    use rayon::prelude::*;
    let (x, rho) = (&particles.x, &particles.rho);
    let n = particles.n_material;
    let eta2 = crate::physics::eta2(kernel.h);
    let periodic = neighbors.periodic();
    let volume = |j: usize| records[j].volume;
    acceleration
        .par_iter_mut()
        .zip(fell_back.par_iter_mut())
        .enumerate()
        .for_each(|(i, (a, fell_back))| {
            let (m, hm) = Moments::of(i, x, volume, neighbors, kernel);
            let correction = Correction::with_hessian(scheme, &m, &hm);
            *fell_back = correction.fell_back;
            let coefficients = LaplacianCoefficients::new(&correction);
            let vi = records[i].v;
            let mut laplacian = [0.0; D];
            neighbors.for_each_neighbor(x, i, |j, rij, r2| {
                let r = r2.sqrt();
                let (w, dw) = (kernel.w(r), kernel.dw_dr(r));
                let a_ij = coefficients.of(volume(j), &rij, r2, w, dw, r * dw / (r2 + eta2));
                let vj = records[j].v;
                let (ratio, shift) = match j.checked_sub(n) {
                    None => (0.0, [0.0; D]),
                    Some(b) => {
                        let wall = &wall_records[b];
                        let x_image: Vector<D> = std::array::from_fn(|k| {
                            if periodic[k] {
                                x[j][k] + rij[k]
                            } else {
                                x[i][k]
                            }
                        });
                        (wall.plane.ratio(&x_image), wall.viscous_shift)
                    }
                };
                for k in 0..D {
                    laplacian[k] -= a_ij * (1.0 + ratio) * (vi[k] - vj[k] + shift[k]);
                }
            });
            for k in 0..D {
                a[k] += dynamic_viscosity / rho[i] * laplacian[k];
            }
        });
}
