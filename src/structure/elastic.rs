//! An elastic body in total Lagrangian SPH (Zhang, Hu & Adams 2017; O'Connor & Rogers 2021):
//! the kernel, the neighbours and the volumes V0 are those of the reference configuration X,
//! found once and never rebuilt. With the correction
//!
//!   B_i = (sum_j V0_j X_ij (x) grad0_i W_ij)^-1,   X_ij = X_j - X_i,
//!
//! the corrected gradient g_ij = B_i^T grad0_i W_ij is exact for linear fields, and
//!
//!   F_i = sum_j V0_j x_ij (x) g_ij,
//!   rho0 dv_i/dt = sum_j V0_j (P_i g_ij - P_j g_ji) + rho0 g + f_i^HG,
//!
//! the force the exact derivative of the discrete strain energy sum_i V0_i Psi(F_i), so that
//! momentum is kept exactly and energy by the symplectic step. (g_ji = -B_j^T grad0_i W_ij.)
//!
//! The cell quadrature (`Quadrature::Cell`, the default) integrates each particle's energy
//! over its cell, a square (cube) of side s = V0_i^(1/D), with the strain's gradient too: the
//! Green-Lagrange strain taken linear across the cell, E(X) = E_i + G_ik (X - X_i)_k with
//! G_ik = dE/dX_k = sym(F_i^T H_ik), H_ik = dF_i/dX_k = sum_j V0_j x_ij (x) h_ij,k from the
//! quadratic fit's second-derivative weights, gives for a quadratic energy
//!
//!   int_cell Psi = V0_i (Psi(F_i) + s^2 / 12 sum_k Psi_0(G_ik)),
//!
//! Psi_0 Hooke's energy (exact for Saint Venant-Kirchhoff, its small-strain form for
//! neo-Hookean): a bending plate's strain, linear through its thickness, is then integrated
//! exactly, where the nodal rule misses s^2 / 12 of it in every cell (as a Taylor-expanded
//! nodal integration does; Hillman & Chen 2016). The force stays the energy's derivative: with
//! Q_ik = s^2 / 12 F_i S_ik (S = dPsi_0/dG) and P_i + s^2 / 12 sum_k H_ik S_ik in place of P_i,
//! rho0 dv_i/dt gains sum_j V0_j (Q_ik h_ij,k - Q_jk h_ji,k).
//! f^HG is Ganzenmueller 2015's hourglass control, Eq. 24: a pair force against the part of
//! x_ij that the particles' affine maps F_i X_ij and F_j X_ji do not predict,
//!
//!   f_i^HG = -alpha E / 2 sum_j V0_i V0_j W_ij / |X_ij|^2 (delta_ij + delta_ji) x_ij / |x_ij|,
//!   delta_ij + delta_ji = ((F_i + F_j) X_ij - 2 x_ij) . x_ij / |x_ij|,
//!
//! which vanishes for any deformation whose gradient is linear in X (its second-order part
//! cancels between the two maps) and damps the zero-energy modes of the particle pairs.
//!
//! A clamp (`case::elastic::Clamp`) is held, its particles at X and elastic like the rest, or reflected:
//! rigid, with no energy, each of its particles near the free ones at x_g = X_g - u_m, minus
//! the displacement of its mirror image m across the clamp's face, so that the free
//! particles' fits see the odd continuation of their field, zero on the face, and the energy
//! summed over the free particles only: m's acceleration gains -(V0_g / V0_m) times the one
//! g's stresses would give g (the chain rule).

use std::collections::HashMap;

use rayon::prelude::*;

use super::tensor::{self, Matrix};
use crate::base::vector::{Vector, dot, norm, sub};
use crate::case::elastic::ElasticMaterial;
use crate::case::elastic::{GradientOrder, Quadrature};
use crate::kernel::SmoothingKernel;

/// The reference configuration's neighbour pairs of one body, as compressed rows.
#[derive(Debug, Clone, Default)]
struct ReferencePairs<const D: usize> {
    /// Row i is `start[i]..start[i + 1]`.
    start: Vec<usize>,
    neighbor: Vec<u32>,
    /// g_ij = B_i^T grad0_i W_ij.
    own: Vec<Vector<D>>,
    /// -g_ji = B_j^T grad0_i W_ij.
    other: Vec<Vector<D>>,
    /// h_ij, the weight of x_ij in d^2 x / dX_a dX_b at i, packed (`Packed`; zero where
    /// the gradient is the linear one).
    own_hessian: Vec<Packed>,
    /// -h_ji.
    other_hessian: Vec<Packed>,
    /// X_ij.
    separation: Vec<Vector<D>>,
    /// V0_j W_ij / |X_ij|^2, the hourglass force's weight.
    hourglass_weight: Vec<f64>,
}

/// A symmetric D x D matrix's entries (a, b), a <= b, in `monomials`' order (D (D + 1) / 2
/// slots of 6): the pair loops of the cell term run over these only.
type Packed = [f64; 6];

/// `Packed`'s slot of (a, b), either order.
fn slot<const D: usize>(a: usize, b: usize) -> usize {
    let (a, b) = (a.min(b), a.max(b));
    a * D - a * (a.saturating_sub(1)) / 2 + (b - a)
}

/// D (D + 1) / 2.
const fn packed_len(d: usize) -> usize {
    d * (d + 1) / 2
}

/// Why an elastic body's state is not physical.
#[derive(Debug, Clone, PartialEq)]
pub struct Inverted {
    /// The body's particle (its place in `ElasticBody::index`).
    pub particle: usize,
    pub det_f: f64,
}

#[derive(Debug, Clone)]
pub struct ElasticBody<const D: usize> {
    /// Its `Particles::body` number.
    pub body: u16,
    pub model: ElasticModel,
    /// The particle store's index of each of the body's particles.
    pub index: Vec<usize>,
    /// X, the reference positions.
    pub reference: Vec<Vector<D>>,
    /// V0.
    pub volume: Vec<f64>,
    /// Held at X, at rest.
    pub clamped: Vec<bool>,
    /// A reflected clamp's (`ReferenceParticles::mirror`): each clamped particle's mirror
    /// image, whose displacement it takes reversed; empty for a held clamp.
    mirror: Vec<Option<u32>>,
    /// `mirror` turned round, in compressed rows: the clamp particles whose image particle
    /// i is are `reflected_onto[reflected_start[i]..reflected_start[i + 1]]`, in their order.
    reflected_start: Vec<u32>,
    reflected_onto: Vec<u32>,
    /// x of the last `update_stress`, a reflected clamp's particles at their images'.
    position: Vec<Vector<D>>,
    /// s_i^2 / 12 = V0_i^(2/D) / 12, the cell term's weight (module doc).
    cell_weight: Vec<f64>,
    pairs: ReferencePairs<D>,
    /// F of the last `update_stress`.
    pub deformation: Vec<Matrix<D>>,
    /// The derivative of a particle's energy in F_i, P(F_i) and the cell term's (module doc).
    pub stress: Vec<Matrix<D>>,
    /// H_ik = dF_i/dX_k of the last `update_stress` (zero where the gradient is the linear one).
    curvature: Vec<[Matrix<D>; D]>,
    /// Q_i, the derivative of a particle's energy in its second derivatives d^2 x_r / dX_a
    /// dX_b, `[r][slot(a, b)]`: Q_ik[r][a] + Q_ia[r][k] off the diagonal.
    hyperstress: Vec<[Packed; D]>,
}

/// How an elastic body is modelled: its material and the scheme's choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticModel {
    pub material: ElasticMaterial,
    /// alpha of the hourglass control.
    pub hourglass: f64,
    pub gradient: GradientOrder,
    pub quadrature: Quadrature,
}

/// The particles of an elastic body in its reference configuration.
#[derive(Debug, Clone, Default)]
pub struct ReferenceParticles<const D: usize> {
    /// Each particle's index in the particle store.
    pub index: Vec<usize>,
    /// X.
    pub position: Vec<Vector<D>>,
    /// V0.
    pub volume: Vec<f64>,
    pub clamped: Vec<bool>,
    /// Empty, or each clamped particle's mirror image across the clamp's face
    /// (`clamp_mirrors`): the clamp is then reflected. Its particles stay held, carry no
    /// strain energy (the clamp is rigid), and the fits of the free particles near its face
    /// see them displaced as -u of their images, the odd continuation of the free field,
    /// which vanishes on the face. A held clamp's particles (at u = 0, their own energy
    /// counted) put a kink in u at the face that the fits smooth, where a bending plate's
    /// strain is largest: it softens a clamped plate as if the clamp's face sat about 0.8
    /// particle spacings farther out.
    pub mirror: Vec<Option<u32>>,
}

impl<const D: usize> ElasticBody<D> {
    pub fn new(
        body: u16,
        model: ElasticModel,
        particles: ReferenceParticles<D>,
        kernel: &SmoothingKernel,
    ) -> Self {
        let n = particles.position.len();
        let pairs = reference_pairs(
            &particles.position,
            &particles.volume,
            kernel,
            model.gradient,
        );
        let (reflected_start, reflected_onto) = turned_round(&particles.mirror, n);
        ElasticBody {
            body,
            model,
            index: particles.index,
            reference: particles.position,
            cell_weight: particles
                .volume
                .iter()
                .map(|v| v.powf(2.0 / D as f64) / 12.0)
                .collect(),
            volume: particles.volume,
            clamped: particles.clamped,
            mirror: particles.mirror,
            reflected_start,
            reflected_onto,
            position: vec![[0.0; D]; n],
            pairs,
            deformation: vec![tensor::identity(); n],
            stress: vec![tensor::zero(); n],
            curvature: vec![[tensor::zero(); D]; n],
            hyperstress: vec![[[0.0; 6]; D]; n],
        }
    }

    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// Whether its clamp is reflected (`ReferenceParticles::mirror`).
    pub fn reflected(&self) -> bool {
        !self.mirror.is_empty()
    }

    /// Bytes held by its arrays.
    pub fn memory_bytes(&self) -> usize {
        let v = std::mem::size_of::<Vector<D>>();
        let m = std::mem::size_of::<Matrix<D>>();
        let p = &self.pairs;
        self.index.capacity() * 8
            + self.reference.capacity() * v
            + (self.volume.capacity() + self.cell_weight.capacity()) * 8
            + self.clamped.capacity()
            + self.mirror.capacity() * 8
            + (self.reflected_start.capacity() + self.reflected_onto.capacity()) * 4
            + self.position.capacity() * v
            + (self.deformation.capacity() + self.stress.capacity()) * m
            + self.curvature.capacity() * D * m
            + self.hyperstress.capacity() * std::mem::size_of::<[Packed; D]>()
            + p.start.capacity() * 8
            + p.neighbor.capacity() * 4
            + (p.own.capacity() + p.other.capacity() + p.separation.capacity()) * v
            + p.hourglass_weight.capacity() * 8
            + (p.own_hessian.capacity() + p.other_hessian.capacity())
                * std::mem::size_of::<Packed>()
    }

    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }

    /// F_i, H_ik and the stresses from the current positions, `x[index[i]]` the body's
    /// particle i's.
    pub fn update_stress(&mut self, x: &[Vector<D>]) -> Result<(), Inverted> {
        let (index, reference, mirror) = (&self.index, &self.reference, &self.mirror);
        self.position
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, at)| {
                *at = match mirror.get(i).copied().flatten() {
                    // u_i = -u_m.
                    Some(m) => {
                        let m = m as usize;
                        std::array::from_fn(|k| reference[i][k] + reference[m][k] - x[index[m]][k])
                    }
                    None => x[index[i]],
                }
            });
        let pairs = &self.pairs;
        let (volume, position) = (&self.volume, &self.position);
        let x = |i: usize| &position[i];
        let cell = self.model.quadrature == Quadrature::Cell;
        self.deformation
            .par_iter_mut()
            .zip(self.curvature.par_iter_mut())
            .enumerate()
            .for_each(|(i, (f, h))| {
                let mut sum = tensor::zero::<D>();
                let mut second = [[0.0; 6]; D];
                for p in pairs.start[i]..pairs.start[i + 1] {
                    let j = pairs.neighbor[p] as usize;
                    let x_ij = sub(x(j), x(i));
                    let (g, hessian) = (&pairs.own[p], &pairs.own_hessian[p]);
                    for r in 0..D {
                        let vx = volume[j] * x_ij[r];
                        for c in 0..D {
                            sum[r][c] += vx * g[c];
                        }
                        if cell {
                            for m in 0..packed_len(D) {
                                second[r][m] += vx * hessian[m];
                            }
                        }
                    }
                }
                *f = sum;
                if cell {
                    *h = std::array::from_fn(|k| {
                        std::array::from_fn(|r| std::array::from_fn(|a| second[r][slot::<D>(a, k)]))
                    });
                }
            });
        let material = &self.model.material;
        let (reflected, clamped) = (self.reflected(), &self.clamped);
        let rigid = |i: usize| reflected && clamped[i];
        let failed = self
            .stress
            .par_iter_mut()
            .zip(self.hyperstress.par_iter_mut())
            .enumerate()
            .filter_map(|(i, (p, q))| {
                if rigid(i) {
                    // A reflected clamp's particle: no energy of its own.
                    (*p, *q) = (tensor::zero(), [[0.0; 6]; D]);
                    return None;
                }
                let f = &self.deformation[i];
                let Some(mut stress) = material.first_piola(f) else {
                    return Some(i);
                };
                if cell {
                    // The cell term (module doc): Psi_0(G_k) weighed by s^2 / 12, with
                    // dPsi_0/dF = sum_k H_k S_k and dPsi_0/dH_k = F S_k, whose (a, k) and
                    // (k, a) entries meet in one slot (H_k[r][a] = H_a[r][k]).
                    let weight = self.cell_weight[i];
                    *q = [[0.0; 6]; D];
                    for (k, h_k) in self.curvature[i].iter().enumerate() {
                        let s_k = material.hooke_stress(&strain_gradient(f, h_k));
                        let (hs, fs) = (tensor::mul(h_k, &s_k), tensor::mul(f, &s_k));
                        for r in 0..D {
                            for c in 0..D {
                                stress[r][c] += weight * hs[r][c];
                                q[r][slot::<D>(c, k)] += weight * fs[r][c];
                            }
                        }
                    }
                }
                *p = stress;
                None
            })
            .min();
        match failed {
            Some(particle) => Err(Inverted {
                particle,
                det_f: tensor::determinant(&self.deformation[particle]),
            }),
            None => Ok(()),
        }
    }

    /// dv/dt of every particle of the body (in its order) from the stresses and positions of
    /// the last `update_stress` and gravity, into `a`; 0 for clamped ones. A reflected clamp's
    /// particle passes the force on it to its image, reversed (its displacement is minus the
    /// image's: the chain rule of the energy).
    pub fn accelerations(&self, gravity: &Vector<D>, a: &mut [Vector<D>]) {
        let pairs = &self.pairs;
        let x = |i: usize| &self.position[i];
        let (volume, stress, deformation) = (&self.volume, &self.stress, &self.deformation);
        let (hyperstress, cell) = (&self.hyperstress, self.model.quadrature == Quadrature::Cell);
        let rho0 = self.model.material.density;
        let hourglass = 0.5 * self.model.hourglass * self.model.material.youngs_modulus;
        // -dE/dx_i / (rho0 V0_i).
        let internal = |i: usize| -> Vector<D> {
            let mut sum = [0.0; D];
            for p in pairs.start[i]..pairs.start[i + 1] {
                let j = pairs.neighbor[p] as usize;
                let (pi, pj) = (
                    tensor::apply(&stress[i], &pairs.own[p]),
                    tensor::apply(&stress[j], &pairs.other[p]),
                );
                for k in 0..D {
                    sum[k] += volume[j] * (pi[k] + pj[k]);
                }
                if cell {
                    let (own, other) = (&pairs.own_hessian[p], &pairs.other_hessian[p]);
                    let (qi, qj) = (&hyperstress[i], &hyperstress[j]);
                    for r in 0..D {
                        sum[r] += volume[j]
                            * (0..packed_len(D))
                                .map(|m| qi[r][m] * own[m] + qj[r][m] * other[m])
                                .sum::<f64>();
                    }
                }
                if hourglass > 0.0 {
                    let x_ij = sub(x(j), x(i));
                    let r = norm(&x_ij);
                    let predicted = {
                        let (fi, fj) = (
                            tensor::apply(&deformation[i], &pairs.separation[p]),
                            tensor::apply(&deformation[j], &pairs.separation[p]),
                        );
                        std::array::from_fn::<f64, D, _>(|k| fi[k] + fj[k] - 2.0 * x_ij[k])
                    };
                    let delta = dot(&predicted, &x_ij) / r;
                    let push = -hourglass * pairs.hourglass_weight[p] * delta / r;
                    for k in 0..D {
                        sum[k] += push * x_ij[k];
                    }
                }
            }
            sum.map(|s| s / rho0)
        };
        let reflected = self.reflected();
        let (start, onto) = (&self.reflected_start, &self.reflected_onto);
        a.par_iter_mut().enumerate().for_each(|(i, a)| {
            *a = if self.clamped[i] {
                [0.0; D]
            } else {
                let f = internal(i);
                let mut a_i: Vector<D> = std::array::from_fn(|k| f[k] + gravity[k]);
                // the forces of the clamp particles whose image i is, reversed
                if reflected {
                    for &c in &onto[start[i] as usize..start[i + 1] as usize] {
                        let c = c as usize;
                        let (f, ratio) = (internal(c), volume[c] / volume[i]);
                        for k in 0..D {
                            a_i[k] -= ratio * f[k];
                        }
                    }
                }
                a_i
            };
        });
    }

    /// The discrete strain energy of the last `update_stress`, sum_i V0_i Psi(F_i) and the
    /// cell terms, J (per metre of depth in 2D).
    pub fn strain_energy(&self) -> f64 {
        let material = &self.model.material;
        let cell = self.model.quadrature == Quadrature::Cell;
        (0..self.len())
            .filter(|&i| !(self.reflected() && self.clamped[i]))
            .map(|i| {
                let (f, v) = (&self.deformation[i], self.volume[i]);
                let gradient = if cell {
                    self.cell_weight[i]
                        * self.curvature[i]
                            .iter()
                            .map(|h_k| material.hooke_energy(&strain_gradient(f, h_k)))
                            .sum::<f64>()
                } else {
                    0.0
                };
                v * (material.strain_energy_density(f) + gradient)
            })
            .sum()
    }
}

/// G_k = sym(F^T H_k) = dE/dX_k, the Green-Lagrange strain's gradient along X_k.
fn strain_gradient<const D: usize>(f: &Matrix<D>, h_k: &Matrix<D>) -> Matrix<D> {
    let g = tensor::transpose_mul(f, h_k);
    std::array::from_fn(|r| std::array::from_fn(|c| 0.5 * (g[r][c] + g[c][r])))
}

/// grad0_i W_ij = dW/dr (X_i - X_j) / r.
fn kernel_gradient<const D: usize>(kernel: &SmoothingKernel, x_ij: &Vector<D>) -> Vector<D> {
    let r = norm(x_ij);
    let dw = kernel.dw_dr(r);
    std::array::from_fn(|k| -dw * x_ij[k] / r)
}

/// The monomials of a quadratic fit of X_ij, the quadratic ones over h (for conditioning):
/// D linear, then D (D + 1) / 2 quadratic, in the first `D + D (D + 1) / 2` slots.
fn monomials<const D: usize>(x: &Vector<D>, h: f64) -> [f64; 9] {
    let mut p = [0.0; 9];
    p[..D].copy_from_slice(x);
    let mut k = D;
    for a in 0..D {
        for b in a..D {
            p[k] = x[a] * x[b] / h;
            k += 1;
        }
    }
    p
}

/// How one particle's corrected gradient weighs its neighbours.
// Held only while the reference pairs are built, one per particle: the variants' sizes differ
// at no cost worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
enum GradientWeights<const D: usize> {
    /// g_ij = B_i^T grad0_i W_ij.
    Linear(Matrix<D>),
    /// g_ij = G_i W_ij p(X_ij), G_i the first D rows of A_i^-1, A_i = sum_j V0_j W_ij
    /// p(X_ij) (x) p(X_ij): sum_j V0_j (f_j - f_i) g_ij is then the gradient of every
    /// quadratic f. The other D (D + 1) / 2 rows of A_i^-1 give the fit's second
    /// derivatives the same way.
    Quadratic {
        gradient: [[f64; 9]; D],
        hessian: [[f64; 9]; 6],
    },
}

impl<const D: usize> GradientWeights<D> {
    fn weigh(&self, kernel: &SmoothingKernel, x_ij: &Vector<D>) -> Vector<D> {
        match self {
            GradientWeights::Linear(b) => {
                tensor::apply_transpose(b, &kernel_gradient(kernel, x_ij))
            }
            GradientWeights::Quadratic { gradient, .. } => {
                let w = kernel.w(norm(x_ij));
                let p = monomials(x_ij, kernel.h);
                std::array::from_fn(|a| w * (0..9).map(|b| gradient[a][b] * p[b]).sum::<f64>())
            }
        }
    }

    /// h_ij, packed: sum_j V0_j (f_j - f_i) h_ij[slot(a, b)] is d^2 f / dX_a dX_b of the
    /// quadratic fit; zero for the linear gradient (no fit).
    fn weigh_hessian(&self, kernel: &SmoothingKernel, x_ij: &Vector<D>) -> Packed {
        let mut out = [0.0; 6];
        let GradientWeights::Quadratic { hessian, .. } = self else {
            return out;
        };
        let w = kernel.w(norm(x_ij));
        let p = monomials(x_ij, kernel.h);
        // The fit's coefficient of X_a X_b / h (a <= b, in `monomials`' order) is c; the
        // second derivative is c / h for a != b and 2 c / h for a = b.
        for a in 0..D {
            for b in a..D {
                let m = slot::<D>(a, b);
                let c = w * (0..9).map(|n| hessian[m][n] * p[n]).sum::<f64>() / kernel.h;
                out[m] = if a == b { 2.0 * c } else { c };
            }
        }
        out
    }
}

/// G_i of `GradientWeights::Quadratic` from a particle's neighbours (X_ij, V0_j); None where
/// A_i is singular (too few neighbours for a quadratic fit).
fn quadratic_weights<const D: usize>(
    neighbours: impl Iterator<Item = (Vector<D>, f64)>,
    kernel: &SmoothingKernel,
) -> Option<GradientWeights<D>> {
    let size = D + D * (D + 1) / 2;
    let mut a = [[0.0; 9]; 9];
    for (x_ij, v) in neighbours {
        let w = v * kernel.w(norm(&x_ij));
        let p = monomials(&x_ij, kernel.h);
        for r in 0..size {
            for c in 0..size {
                a[r][c] += w * p[r] * p[c];
            }
        }
    }
    let inverse = crate::physics::approx::invert(&a, size)?;
    Some(GradientWeights::Quadratic {
        gradient: std::array::from_fn(|r| inverse[r]),
        hessian: std::array::from_fn(|r| {
            if D + r < size {
                inverse[D + r]
            } else {
                [0.0; 9]
            }
        }),
    })
}

/// Each particle's neighbours within `radius` in the reference configuration, sorted (the
/// sums' order, and so their bits, then do not depend on the hash map's), from a cell grid of
/// that size (built once: a hash map serves).
fn neighbour_rows<const D: usize>(reference: &[Vector<D>], radius: f64) -> Vec<Vec<u32>> {
    let cell =
        |x: &Vector<D>| -> [i64; D] { std::array::from_fn(|k| (x[k] / radius).floor() as i64) };
    let mut grid: HashMap<[i64; D], Vec<u32>> = HashMap::new();
    for (i, x) in reference.iter().enumerate() {
        grid.entry(cell(x)).or_default().push(i as u32);
    }
    let offsets: Vec<[i64; D]> = (0..3usize.pow(D as u32))
        .map(|mut o| {
            std::array::from_fn(|_| {
                let d = (o % 3) as i64 - 1;
                o /= 3;
                d
            })
        })
        .collect();
    reference
        .par_iter()
        .enumerate()
        .map(|(i, x)| {
            let c = cell(x);
            let mut row = Vec::new();
            for o in &offsets {
                let key: [i64; D] = std::array::from_fn(|k| c[k] + o[k]);
                for &j in grid.get(&key).into_iter().flatten() {
                    if j as usize != i && norm(&sub(&reference[j as usize], x)) < radius {
                        row.push(j);
                    }
                }
            }
            row.sort_unstable();
            row
        })
        .collect()
}

/// The clamp particles reflected onto each of `n` particles, from each one's image (`mirror`,
/// empty for a held clamp): compressed rows, each in the clamp particles' order.
fn turned_round(mirror: &[Option<u32>], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for &m in mirror.iter().flatten() {
        start[m as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut onto = vec![0u32; start[n] as usize];
    for (c, &m) in mirror.iter().enumerate() {
        if let Some(m) = m {
            onto[next[m as usize] as usize] = c as u32;
            next[m as usize] += 1;
        }
    }
    (start, onto)
}

/// `ReferenceParticles::mirror` of a clamp, `clamp_distance` its signed distance (negative
/// inside): each clamped particle's image across the clamp's face, found along the line to
/// its nearest free neighbour (within `support`), where that line crosses the face. None
/// (the clamp is held) unless every clamped particle within `support` of a free one has a
/// free particle at its image, to within 1e-6 `support`, and none on the face: a face along
/// the lattice's planes halfway between two rows of particles (as a box clamp on a
/// lattice-filled box has).
pub fn clamp_mirrors<const D: usize>(
    reference: &[Vector<D>],
    clamped: &[bool],
    support: f64,
    clamp_distance: impl Fn(&Vector<D>) -> f64,
) -> Option<Vec<Option<u32>>> {
    let rows = neighbour_rows(reference, support);
    let tolerance = 1e-6 * support;
    let image = |g: usize| -> Result<Option<u32>, ()> {
        let free = |j: &&u32| !clamped[**j as usize];
        let distance = |j: &u32| norm(&sub(&reference[*j as usize], &reference[g]));
        let Some(&f) = rows[g]
            .iter()
            .filter(free)
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        else {
            return Ok(None);
        };
        let (x_g, x_f) = (&reference[g], &reference[f as usize]);
        if clamp_distance(x_f) < tolerance {
            // A free particle on the face, where u should vanish.
            return Err(());
        }
        let along = sub(x_f, x_g);
        let at = |t: f64| -> Vector<D> { std::array::from_fn(|k| x_g[k] + t * along[k]) };
        // The face between them by bisection: inside at t = 0, outside at t = 1.
        let (mut inside, mut outside) = (0.0, 1.0);
        for _ in 0..60 {
            let t = 0.5 * (inside + outside);
            if clamp_distance(&at(t)) < 0.0 {
                inside = t;
            } else {
                outside = t;
            }
        }
        let mirrored = at(inside + outside);
        std::iter::once(&f)
            .chain(&rows[f as usize])
            .filter(free)
            .find(|&&j| norm(&sub(&reference[j as usize], &mirrored)) < tolerance)
            .map(|&j| Some(j))
            .ok_or(())
    };
    (0..reference.len())
        .map(|g| if clamped[g] { image(g) } else { Ok(None) })
        .collect::<Result<Vec<_>, ()>>()
        .ok()
}

/// The pairs within the kernel's support in the reference configuration, with each
/// particle's corrected gradient.
fn reference_pairs<const D: usize>(
    reference: &[Vector<D>],
    volume: &[f64],
    kernel: &SmoothingKernel,
    gradient_order: GradientOrder,
) -> ReferencePairs<D> {
    let rows = neighbour_rows(reference, kernel.support_radius());
    let weights: Vec<GradientWeights<D>> = rows
        .par_iter()
        .enumerate()
        .map(|(i, row)| {
            let neighbours = row.iter().map(|&j| {
                let j = j as usize;
                (sub(&reference[j], &reference[i]), volume[j])
            });
            let quadratic = (gradient_order == GradientOrder::Quadratic)
                .then(|| quadratic_weights::<D>(neighbours.clone(), kernel))
                .flatten();
            quadratic.unwrap_or_else(|| {
                // B_i, the identity where the moment matrix is singular (too few neighbours
                // to correct).
                let mut m = tensor::zero::<D>();
                for (x_ij, v) in neighbours {
                    let o = tensor::outer(&x_ij, &kernel_gradient(kernel, &x_ij));
                    for r in 0..D {
                        for c in 0..D {
                            m[r][c] += v * o[r][c];
                        }
                    }
                }
                GradientWeights::Linear(tensor::inverse(&m).unwrap_or_else(tensor::identity))
            })
        })
        .collect();
    let mut pairs = ReferencePairs {
        start: vec![0],
        ..ReferencePairs::default()
    };
    for (i, row) in rows.iter().enumerate() {
        for &j in row {
            let ju = j as usize;
            let x_ij = sub(&reference[ju], &reference[i]);
            let r = norm(&x_ij);
            let x_ji = x_ij.map(|c| -c);
            pairs.neighbor.push(j);
            pairs.own.push(weights[i].weigh(kernel, &x_ij));
            pairs
                .other
                .push(weights[ju].weigh(kernel, &x_ji).map(|c| -c));
            pairs
                .own_hessian
                .push(weights[i].weigh_hessian(kernel, &x_ij));
            pairs
                .other_hessian
                .push(weights[ju].weigh_hessian(kernel, &x_ji).map(|c| -c));
            pairs.separation.push(x_ij);
            pairs
                .hourglass_weight
                .push(volume[ju] * kernel.w(r) / (r * r));
        }
        pairs.start.push(pairs.neighbor.len());
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::elastic::Constitutive;
    use crate::kernel::KernelKind;

    /// A 2D block of n x m particles dx apart and its body.
    fn block(n: usize, m: usize, constitutive: Constitutive) -> ElasticBody<2> {
        block_of(n, m, constitutive, GradientOrder::Quadratic)
    }

    fn block_of(
        n: usize,
        m: usize,
        constitutive: Constitutive,
        order: GradientOrder,
    ) -> ElasticBody<2> {
        let dx = 0.01;
        let kernel = SmoothingKernel::new(KernelKind::WendlandC2, 1.3 * dx, 2);
        let reference: Vec<Vector<2>> = (0..n * m)
            .map(|k| [(k % n) as f64 * dx, (k / n) as f64 * dx])
            .collect();
        let count = reference.len();
        ElasticBody::new(
            0,
            ElasticModel {
                material: ElasticMaterial {
                    density: 1000.0,
                    youngs_modulus: 1e6,
                    poisson_ratio: 0.3,
                    constitutive,
                },
                hourglass: 0.0,
                gradient: order,
                quadrature: Quadrature::Cell,
            },
            ReferenceParticles {
                index: (0..count).collect(),
                position: reference,
                volume: vec![dx * dx; count],
                clamped: vec![false; count],
                mirror: Vec::new(),
            },
            &kernel,
        )
    }

    /// `block`'s kernel support.
    fn support() -> f64 {
        SmoothingKernel::new(KernelKind::WendlandC2, 1.3 * 0.01, 2).support_radius()
    }

    /// `block` with its first `columns` columns of particles clamped, the clamp reflected
    /// (its face halfway between columns `columns - 1` and `columns`, at x = face), and face.
    fn clamped_block(n: usize, m: usize, columns: usize) -> (ElasticBody<2>, f64) {
        let body = block(n, m, Constitutive::NeoHookean);
        let face = (columns as f64 - 0.5) * 0.01;
        let clamped: Vec<bool> = body.reference.iter().map(|r| r[0] < face).collect();
        let mirror = clamp_mirrors(&body.reference, &clamped, support(), |x: &Vector<2>| {
            x[0] - face
        })
        .expect("a face halfway between columns mirrors them");
        let particles = ReferenceParticles {
            index: body.index.clone(),
            position: body.reference.clone(),
            volume: body.volume.clone(),
            clamped,
            mirror,
        };
        let kernel = SmoothingKernel::new(KernelKind::WendlandC2, 1.3 * 0.01, 2);
        (ElasticBody::new(0, body.model, particles, &kernel), face)
    }

    #[test]
    fn a_reflected_clamp_continues_a_field_that_vanishes_on_its_face() {
        // u = a (X - face) along x, zero on the face: its odd continuation is itself, so every
        // free particle's F is I + a (x) e_x exactly, at the face too; the clamp has no energy.
        let (mut body, face) = clamped_block(12, 8, 3);
        assert!(body.reflected());
        assert_eq!(
            body.mirror.iter().filter(|m| m.is_some()).count(),
            2 * 8,
            "the clamped columns within a support (2.6 dx) of the free ones have their images"
        );
        let a = [0.02, -0.03];
        let x: Vec<Vector<2>> = body
            .reference
            .iter()
            .zip(&body.clamped)
            .map(|(r, &held)| {
                let d = if held { 0.0 } else { r[0] - face };
                [r[0] + a[0] * d, r[1] + a[1] * d]
            })
            .collect();
        body.update_stress(&x).unwrap();
        for (i, f) in body.deformation.iter().enumerate() {
            if body.clamped[i] {
                continue;
            }
            let exact = [[1.0 + a[0], 0.0], [a[1], 1.0]];
            for r in 0..2 {
                for c in 0..2 {
                    assert!((f[r][c] - exact[r][c]).abs() < 1e-12, "{i}: {f:?}");
                }
            }
        }
        let rigid = (0..body.len()).filter(|&i| body.clamped[i]);
        assert!(rigid.clone().all(|i| body.stress[i] == tensor::zero()));
        // Held, the free particles near the face see the kink and err.
        let mut held = body.clone();
        held.mirror.clear();
        held.update_stress(&x).unwrap();
        let worst = (0..held.len())
            .filter(|&i| !held.clamped[i])
            .map(|i| (held.deformation[i][0][0] - 1.0 - a[0]).abs())
            .fold(0.0, f64::max);
        assert!(worst > 1e-3 * a[0].abs(), "{worst}");
    }

    #[test]
    fn with_a_reflected_clamp_the_force_is_the_energy_gradient() {
        // The free particles' energy through their images' displacements too: -dE/dx_k
        // against m_k a_k for free particles near the face and away from it.
        let (mut body, _) = clamped_block(10, 6, 3);
        let x: Vec<Vector<2>> = body
            .reference
            .iter()
            .zip(&body.clamped)
            .map(|(r, &held)| {
                if held {
                    *r
                } else {
                    [
                        r[0] + 0.2 * r[1] * r[0],
                        r[1] + 0.3 * r[0] * r[0] + 0.1 * r[0],
                    ]
                }
            })
            .collect();
        body.update_stress(&x).unwrap();
        let mut a = vec![[0.0; 2]; body.len()];
        body.accelerations(&[0.0, 0.0], &mut a);
        // Particles (column, row): at the face, one off it, and inside.
        for k in [3, 4 + 10, 3 + 20 * 2 + 10, 7 + 10 * 4] {
            assert!(!body.clamped[k]);
            for c in 0..2 {
                let energy = |step: f64| {
                    let mut moved = x.clone();
                    moved[k][c] += step;
                    let mut b = body.clone();
                    b.update_stress(&moved).unwrap();
                    b.strain_energy()
                };
                let force = -(energy(1e-7) - energy(-1e-7)) / 2e-7;
                let m_a = 1000.0 * body.volume[k] * a[k][c];
                assert!(
                    (force - m_a).abs() < 1e-5 * force.abs().max(1.0),
                    "{k} {c}: {force} {m_a}"
                );
            }
        }
    }

    #[test]
    fn a_clamp_whose_face_does_not_mirror_the_particles_is_held() {
        let body = block(10, 6, Constitutive::NeoHookean);
        let support = support();
        // A face through a column, and a tilted one.
        for distance in [
            (|x: &Vector<2>| x[0] - 0.02) as fn(&Vector<2>) -> f64,
            |x: &Vector<2>| x[0] + 0.3 * x[1] - 0.025,
        ] {
            let clamped: Vec<bool> = body.reference.iter().map(|r| distance(r) < 0.0).collect();
            assert!(clamped.iter().any(|&c| c));
            assert!(clamp_mirrors(&body.reference, &clamped, support, distance).is_none());
        }
    }

    fn largest_stress<const D: usize>(body: &ElasticBody<D>) -> f64 {
        body.stress
            .iter()
            .flatten()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn a_linear_displacement_gives_its_gradient_exactly() {
        // x = A X + b, everywhere, the surface included: F = A to round-off.
        let mut body = block(12, 9, Constitutive::SaintVenantKirchhoff);
        let a = [[1.1, 0.2], [-0.15, 0.95]];
        let x: Vec<Vector<2>> = body
            .reference
            .iter()
            .map(|r| {
                let ar = tensor::apply(&a, r);
                [ar[0] + 0.3, ar[1] - 0.7]
            })
            .collect();
        body.update_stress(&x).unwrap();
        for f in &body.deformation {
            for r in 0..2 {
                for c in 0..2 {
                    assert!((f[r][c] - a[r][c]).abs() < 1e-12, "{f:?}");
                }
            }
        }
    }

    #[test]
    fn a_quadratic_displacement_gives_its_gradient_exactly() {
        // x = X + Q(X), Q quadratic: F = I + grad Q at every particle, the surface included
        // (the quadratic gradient); the linear one errs at the surface.
        let q = |r: &Vector<2>| {
            [
                0.3 * r[0] * r[1] + 0.1 * r[1] * r[1],
                -0.2 * r[0] * r[0] + 0.4 * r[0] * r[1],
            ]
        };
        let grad = |r: &Vector<2>| {
            [
                [0.3 * r[1], 0.3 * r[0] + 0.2 * r[1]],
                [-0.4 * r[0] + 0.4 * r[1], 0.4 * r[0]],
            ]
        };
        for (order, exact) in [
            (GradientOrder::Quadratic, true),
            (GradientOrder::Linear, false),
        ] {
            let mut body = block_of(12, 9, Constitutive::SaintVenantKirchhoff, order);
            let x: Vec<Vector<2>> = body
                .reference
                .iter()
                .map(|r| {
                    let d = q(r);
                    [r[0] + d[0], r[1] + d[1]]
                })
                .collect();
            body.update_stress(&x).unwrap();
            let worst = body
                .deformation
                .iter()
                .zip(&body.reference)
                .map(|(f, r)| {
                    let g = grad(r);
                    (0..2)
                        .flat_map(|a| (0..2).map(move |b| (a, b)))
                        .map(|(a, b)| (f[a][b] - g[a][b] - if a == b { 1.0 } else { 0.0 }).abs())
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            assert_eq!(worst < 1e-11, exact, "{order:?}: {worst}");
        }
    }

    #[test]
    fn in_3d_a_quadratic_displacement_gives_its_gradient_and_a_rotation_no_stress() {
        let dx = 0.01;
        let kernel = SmoothingKernel::new(KernelKind::Cubic, 1.2 * dx, 3);
        let reference: Vec<Vector<3>> = (0..7 * 6 * 5)
            .map(|k| {
                [
                    (k % 7) as f64 * dx,
                    (k / 7 % 6) as f64 * dx,
                    (k / 42) as f64 * dx,
                ]
            })
            .collect();
        let count = reference.len();
        let mut body = ElasticBody::new(
            0,
            ElasticModel {
                material: ElasticMaterial {
                    density: 1000.0,
                    youngs_modulus: 1e6,
                    poisson_ratio: 0.3,
                    constitutive: Constitutive::NeoHookean,
                },
                hourglass: 0.0,
                gradient: GradientOrder::Quadratic,
                quadrature: Quadrature::Cell,
            },
            ReferenceParticles {
                index: (0..count).collect(),
                position: reference,
                volume: vec![dx * dx * dx; count],
                clamped: vec![false; count],
                mirror: Vec::new(),
            },
            &kernel,
        );
        // x = X + (0.2 y z, 0.1 x^2, 0.3 x z): grad = [[0, 0.2 z, 0.2 y], [0.2 x, 0, 0], [0.3 z, 0, 0.3 x]].
        let x: Vec<Vector<3>> = body
            .reference
            .iter()
            .map(|r| {
                [
                    r[0] + 0.2 * r[1] * r[2],
                    r[1] + 0.1 * r[0] * r[0],
                    r[2] + 0.3 * r[0] * r[2],
                ]
            })
            .collect();
        body.update_stress(&x).unwrap();
        for (f, r) in body.deformation.iter().zip(&body.reference) {
            let g = [
                [1.0, 0.2 * r[2], 0.2 * r[1]],
                [0.2 * r[0], 1.0, 0.0],
                [0.3 * r[2], 0.0, 1.0 + 0.3 * r[0]],
            ];
            for a in 0..3 {
                for b in 0..3 {
                    assert!((f[a][b] - g[a][b]).abs() < 1e-10, "{r:?}: {f:?}");
                }
            }
        }
        // A turn by 0.9 rad about (1, 2, 2) / 3: no stress.
        let (s, c) = 0.9f64.sin_cos();
        let n = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0];
        let turn: Matrix<3> = std::array::from_fn(|a| {
            std::array::from_fn(|b| {
                let cross = [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]][a][b];
                c * if a == b { 1.0 } else { 0.0 } + s * cross + (1.0 - c) * n[a] * n[b]
            })
        });
        let x: Vec<Vector<3>> = body
            .reference
            .iter()
            .map(|r| tensor::apply(&turn, r))
            .collect();
        body.update_stress(&x).unwrap();
        let largest = largest_stress(&body);
        assert!(largest < 1e-8 * 1e6, "{largest}");
    }

    #[test]
    fn a_rigid_rotation_gives_no_stress_and_no_force() {
        for c in [Constitutive::SaintVenantKirchhoff, Constitutive::NeoHookean] {
            let mut body = block(10, 10, c);
            let (s, co) = 1.1f64.sin_cos();
            let x: Vec<Vector<2>> = body
                .reference
                .iter()
                .map(|r| [co * r[0] - s * r[1] + 2.0, s * r[0] + co * r[1]])
                .collect();
            body.update_stress(&x).unwrap();
            let largest = largest_stress(&body);
            assert!(
                largest < 1e-9 * body.model.material.youngs_modulus,
                "{c:?}: {largest}"
            );
            let mut a = vec![[0.0; 2]; body.len()];
            body.accelerations(&[0.0, 0.0], &mut a);
            assert!(a.iter().flatten().all(|v| v.abs() < 1e-6), "{c:?}");
        }
    }

    #[test]
    fn a_uniform_stress_gives_no_force_inside() {
        // Uniaxial stretch: P uniform; the particles farther than two supports from the
        // surface (whose neighbours' gradients are all the interior's: g_ji is j's) feel
        // nothing, those at the surface the traction the stretch needs.
        let mut body = block(20, 20, Constitutive::SaintVenantKirchhoff);
        let x: Vec<Vector<2>> = body.reference.iter().map(|r| [1.01 * r[0], r[1]]).collect();
        body.update_stress(&x).unwrap();
        let mut a = vec![[0.0; 2]; body.len()];
        body.accelerations(&[0.0, 0.0], &mut a);
        let support = 2.0 * 2.0 * 1.3 * 0.01;
        let inside = |r: &Vector<2>| r.iter().all(|&c| c > support && c < 0.19 - support);
        let surface_push = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for (r, a) in body.reference.iter().zip(&a) {
            if inside(r) {
                assert!(
                    norm(a) < 1e-9 * surface_push,
                    "{r:?}: {a:?} against {surface_push}"
                );
            }
        }
        // Momentum: the pair forces are equal and opposite.
        let total: Vec<f64> = (0..2)
            .map(|k| a.iter().map(|a| a[k]).sum::<f64>())
            .collect();
        assert!(
            total.iter().all(|t| t.abs() < 1e-9 * surface_push),
            "{total:?}"
        );
    }

    #[test]
    fn the_force_is_the_energy_gradient() {
        // -dE/dx_k of the discrete strain energy against m_k a_k, for a bent block.
        let mut body = block(8, 6, Constitutive::NeoHookean);
        let x: Vec<Vector<2>> = body
            .reference
            .iter()
            .map(|r| [r[0] + 0.02 * r[1] * r[0] * 10.0, r[1] + 0.3 * r[0] * r[0]])
            .collect();
        body.update_stress(&x).unwrap();
        let mut a = vec![[0.0; 2]; body.len()];
        body.accelerations(&[0.0, 0.0], &mut a);
        for k in [0, 13, 27, 47] {
            for c in 0..2 {
                let mut up = x.clone();
                up[k][c] += 1e-7;
                let mut down = x.clone();
                down[k][c] -= 1e-7;
                body.update_stress(&up).unwrap();
                let e_up = body.strain_energy();
                body.update_stress(&down).unwrap();
                let e_down = body.strain_energy();
                let force = -(e_up - e_down) / 2e-7;
                let m_a = 1000.0 * body.volume[k] * a[k][c];
                assert!(
                    (force - m_a).abs() < 1e-5 * force.abs().max(1.0),
                    "{k} {c}: {force} {m_a}"
                );
            }
        }
    }
}
