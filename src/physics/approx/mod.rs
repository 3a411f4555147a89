//! Approximations of f, grad f and the Laplacian of f at a particle from its neighbours, for
//! each `particles.scheme` (docs/schemes.md has the formulas and their consistency):
//!
//! - `sph`: plain kernel sums.
//! - `cspm` (Chen, Beraun & Carney 1999): f normalised by the kernel sum; each derivative
//!   divided by its own kernel moment (the off-diagonal moments neglected); the Laplacian
//!   divided by its second moment after its first-moment term is cancelled with that gradient.
//! - `dfpm` (Zhang & Liu 2018): FPM's Taylor systems decoupled, so that no matrix is inverted:
//!   the gradient equations, and the D(D+1)/2 second-derivative equations of the Laplacian
//!   (`HessianMoments`), are solved by Jacobi sweeps from their diagonal estimates.
//! - `fpm` (Liu, Xie & Liu 2005): the (D+1) x (D+1) Taylor system for f and grad f solved per
//!   particle, exact for linear fields; the second-derivative system solved per particle, so
//!   that the Laplacian is exact for quadratic fields. A particle whose moment matrices are
//!   singular or ill-conditioned falls back to dfpm.
//!
//! The second-order Laplacian needs moments that only a fixed neighbourhood can afford (heat);
//! the fluid, whose moments are summed in its pair loop, uses the scalar-normalised form of
//! `Correction::laplacian` for every corrected scheme.
//!
//! Notation: r_ji = x_j - x_i, V_j = m_j / rho_j, F_ij = r dW/dr / (r^2 + eta^2) <= 0.

use crate::base::lanes::{F64x4, Real};
use crate::base::vector::Vector;
use crate::case::Scheme;
use crate::kernel::SmoothingKernel;
use crate::store::neighbors::NeighborList;

/// The kernel moments of one particle's neighbourhood: of scalars, or (`R = F64x4`) four
/// partial sums per moment, one per lane of a pair loop, added up by `lane_sum`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments<const D: usize, R = f64> {
    /// sum_j V_j W_ij
    pub shepard: R,
    /// sum_j V_j r_ji W_ij
    pub first: [R; D],
    /// sum_j V_j grad_i W_ij
    pub grad_sum: [R; D],
    /// [a][b] = sum_j V_j (r_ji)_b d_a W_ij
    pub grad_moment: [[R; D]; D],
    /// n_i = -(1/D) sum_j V_j r^2 F_ij, the Laplacian's second moment (1 on a continuum
    /// without the eta guard).
    pub laplacian_norm: R,
    /// q_i = sum_j V_j F_ij r_ji, the Laplacian's first moment (0 on symmetric neighbourhoods).
    pub laplacian_first: [R; D],
}

impl<const D: usize, R: Real> Moments<D, R> {
    pub fn zero() -> Self {
        let z = R::splat(0.0);
        Moments {
            shepard: z,
            first: [z; D],
            grad_sum: [z; D],
            grad_moment: [[z; D]; D],
            laplacian_norm: z,
            laplacian_first: [z; D],
        }
    }

    /// Adds neighbour j != i at r_ij = x_i - x_j (|r_ij|^2 = r2) with volume V_j, kernel
    /// gradient grad_w = grad_i W_ij, kernel value w and f = F_ij, but only what `scheme`'s
    /// correction reads: n and q always; the diagonal of G1 (cspm) or all of it (dfpm); for
    /// fpm also m0, m1 and g0, the only moments that need w.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn add_needed(
        &mut self,
        scheme: Scheme,
        vj: R,
        rij: &[R; D],
        r2: R,
        grad_w: &[R; D],
        w: R,
        f: R,
    ) {
        // multiply-adds with one rounding each (`Real::mul_add`)
        let vf = vj * f;
        self.laplacian_norm = vf.mul_add(r2 * R::splat(-1.0 / D as f64), self.laplacian_norm);
        // r_ji = -r_ij
        let (minus_vf, minus_vj) = (-vf, -vj);
        let minus_vr: [R; D] = std::array::from_fn(|b| minus_vj * rij[b]);
        for a in 0..D {
            self.laplacian_first[a] = minus_vf.mul_add(rij[a], self.laplacian_first[a]);
            match scheme {
                Scheme::Sph => {}
                Scheme::Cspm => {
                    self.grad_moment[a][a] = minus_vr[a].mul_add(grad_w[a], self.grad_moment[a][a])
                }
                Scheme::Dfpm | Scheme::Fpm => {
                    for b in 0..D {
                        self.grad_moment[a][b] =
                            minus_vr[b].mul_add(grad_w[a], self.grad_moment[a][b]);
                    }
                }
            }
        }
        if scheme == Scheme::Fpm {
            self.shepard = vj.mul_add(w, self.shepard);
            for a in 0..D {
                self.first[a] = minus_vr[a].mul_add(w, self.first[a]);
                self.grad_sum[a] = vj.mul_add(grad_w[a], self.grad_sum[a]);
            }
        }
    }
}

impl<const D: usize> Moments<D, F64x4> {
    /// The moments `add_needed` summed for `scheme`: each one's lanes added up
    /// (`F64x4::sum`), the others 0.
    #[inline(always)]
    pub fn lane_sum(&self, scheme: Scheme) -> Moments<D> {
        let mut m = Moments::zero();
        m.laplacian_norm = self.laplacian_norm.sum();
        m.laplacian_first = self.laplacian_first.map(F64x4::sum);
        for a in 0..D {
            match scheme {
                Scheme::Sph => {}
                Scheme::Cspm => m.grad_moment[a][a] = self.grad_moment[a][a].sum(),
                Scheme::Dfpm | Scheme::Fpm => {
                    m.grad_moment[a] = self.grad_moment[a].map(F64x4::sum)
                }
            }
        }
        if scheme == Scheme::Fpm {
            m.shepard = self.shepard.sum();
            m.first = self.first.map(F64x4::sum);
            m.grad_sum = self.grad_sum.map(F64x4::sum);
        }
        m
    }
}

impl<const D: usize> Moments<D> {
    /// Both moment sets of particle i, summed in one pass over its neighbours (all particles,
    /// boundary included).
    pub fn of(
        i: usize,
        x: &[Vector<D>],
        volume: impl Fn(usize) -> f64,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
    ) -> (Self, HessianMoments<D>) {
        let eta2 = crate::physics::eta2(kernel.h);
        let (mut m, mut hm) = (Moments::zero(), HessianMoments::zero());
        m.shepard = volume(i) * kernel.w(0.0);
        neighbors.for_each_neighbor(x, i, |j, rij, r2| {
            let r = r2.sqrt();
            let (w, dw) = (kernel.w(r), kernel.dw_dr(r));
            let grad_w: Vector<D> = std::array::from_fn(|a| rij[a] * dw / r);
            let (vj, f) = (volume(j), r * dw / (r2 + eta2));
            m.add_needed(Scheme::Fpm, vj, &rij, r2, &grad_w, w, f);
            hm.add_neighbor(vj, &rij, r2, &grad_w, w, f);
        });
        (m, hm)
    }

    /// FPM's Taylor system [[m0, m1^T], [g0, G1]] for (f_i, grad f_i), tested against W and
    /// grad W (Liu, Xie & Liu 2005), in the leading (D+1) x (D+1) block.
    fn taylor_matrix(&self) -> [[f64; 4]; 4] {
        let mut a = [[0.0; 4]; 4];
        a[0][0] = self.shepard;
        for b in 0..D {
            a[0][b + 1] = self.first[b];
            a[b + 1][0] = self.grad_sum[b];
            for c in 0..D {
                a[b + 1][c + 1] = self.grad_moment[b][c];
            }
        }
        a
    }
}

/// Q = D(D+1)/2, the number of independent second derivatives: 3 in 2D, 6 in 3D.
const fn quadratics(d: usize) -> usize {
    d * (d + 1) / 2
}

/// The quadratic forms Y_k(r) = r^T E_k r / r^2 (even in r), k < Q: E_0 = I (Y_0 = 1) and
/// trace-free E_k, the l = 2 harmonics, orthogonal to each other and to Y_0 over any full or
/// half sphere of directions. Every symmetric H is H = sum_k h_k E_k, with tr H = D h_0.
///   2D: 1, (x^2 - y^2)/r^2, 2xy/r^2
///   3D: 1, (x^2 - y^2)/r^2, (2z^2 - x^2 - y^2)/(sqrt(3) r^2), 2xy/r^2, 2yz/r^2, 2zx/r^2
#[inline(always)]
fn quadratic_forms<const D: usize>(r: &Vector<D>, r2: f64) -> [f64; 6] {
    let mut y = [0.0; 6];
    y[0] = 1.0;
    let (x, yy) = (r[0] / r2.sqrt(), r[1] / r2.sqrt());
    match r.get(2) {
        None => {
            y[1] = x * x - yy * yy;
            y[2] = 2.0 * x * yy;
        }
        Some(&z) => {
            let z = z / r2.sqrt();
            y[1] = x * x - yy * yy;
            y[2] = (2.0 * z * z - x * x - yy * yy) / 3f64.sqrt();
            y[3] = 2.0 * x * yy;
            y[4] = 2.0 * yy * z;
            y[5] = 2.0 * z * x;
        }
    }
    y
}

/// The moments of the second-derivative system of one particle's neighbourhood. Taylor,
///   f_j - f_i - r_ji . grad f_i = 1/2 r_ji^T H_i r_ji + O(r^3) = 1/2 r^2 sum_l h_l Y_l + O(r^3),
/// tested with V_j F_ij Y_k (the weights V_j F_ij r_a r_b / r^2 recombined, a <= b) gives
///   P_k - T_k . grad f_i = sum_l A_kl h_l,   P_k = sum_j V_j F_ij Y_k (f_j - f_i),
/// whose matrix A is made of the fourth moments sum_j V_j F_ij r_a r_b r_c r_d / r^2; then
/// lap f_i = tr H_i = D h_0. Test 0 is the plain Laplacian sum (P_0 = -L_i f / 2, T_0 = q_i,
/// A_00 = -D n_i / 2), so the system's diagonal estimate h_0 = (P_0 - q_i . grad f_i) / A_00
/// is the scalar form (L_i f + 2 grad f_i . q_i) / n_i. On a regular lattice A is diagonal
/// (on a continuum also next to a straight edge); disorder couples the equations at O(jitter).
/// The gradient's own second-order error enters through S and R: for a quadratic f the
/// gradient sums are s0 = m1 . grad f_i + sum_l S_l h_l and s1 = G1 grad f_i + R h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HessianMoments<const D: usize> {
    /// A_kl = 1/2 sum_j V_j F_ij r^2 Y_k Y_l
    pub matrix: [[f64; 6]; 6],
    /// T_k = sum_j V_j F_ij Y_k r_ji
    pub first: [Vector<D>; 6],
    /// S_l = 1/2 sum_j V_j W_ij r^2 Y_l
    pub value: [f64; 6],
    /// R[a][l] = 1/2 sum_j V_j d_a W_ij r^2 Y_l
    pub gradient: [[f64; 6]; D],
}

/// Jacobi sweeps of the Laplacian's second-derivative system (dfpm), chosen by measurement
/// (docs/schemes.md). Each multiplies the error by the coupling of A (about 0.13 in 2D, 0.19 in
/// 3D at jitter 0.2). The number must be even: after an odd number the trace keeps a bias of
/// one sign, -h_0 sum_k A_0k A_k0 / (A_00 A_kk) after one sweep (the heat source then
/// plateaus at L2 1.2e-2), while after an even number the residual is of random sign. Two
/// sweeps are within 1.4x of the converged error on quadratics; four gain nothing measurable.
pub const DFPM_LAPLACIAN_SWEEPS: usize = 2;

impl<const D: usize> HessianMoments<D> {
    pub fn zero() -> Self {
        HessianMoments {
            matrix: [[0.0; 6]; 6],
            first: [[0.0; D]; 6],
            value: [0.0; 6],
            gradient: [[0.0; 6]; D],
        }
    }

    /// Adds neighbour j as `Moments::add_needed` does.
    #[inline(always)]
    pub fn add_neighbor(
        &mut self,
        vj: f64,
        rij: &Vector<D>,
        r2: f64,
        grad_w: &Vector<D>,
        w: f64,
        f: f64,
    ) {
        let q = quadratics(D);
        let y = quadratic_forms(rij, r2);
        for k in 0..q {
            for l in 0..q {
                self.matrix[k][l] += 0.5 * vj * f * r2 * y[k] * y[l];
            }
            self.value[k] += 0.5 * vj * w * r2 * y[k];
            for a in 0..D {
                // r_ji = -r_ij
                self.first[k][a] -= vj * f * y[k] * rij[a];
                self.gradient[a][k] += 0.5 * vj * grad_w[a] * r2 * y[k];
            }
        }
    }

    /// The second-order Laplacian of `scheme` (fpm, dfpm) with the scheme's `gradient`, and
    /// whether fpm fell back to dfpm's sweeps; None (the scalar form) where the sweeps would not
    /// converge.
    ///
    /// The gradient is the linear map grad f_i = a0 s0 + A1 s1; for a quadratic f it is
    /// grad f_i + E h with E = a0 S^T + A1 R (zero for linear f only if the map is exact for
    /// linear fields, as fpm's is). The system with it on the right-hand side is therefore
    ///   (A - T E) h = P - T grad f_i,
    /// exact for quadratics with fpm's gradient. With c^T = D e_0^T (A - T E)^-1 (or the
    /// sweeps' linear map in place of the inverse), lap f_i = sum_k c_k (P_k - T_k . grad f_i),
    /// which is `LaplacianWeights` with p = -sum_k c_k T_k.
    pub fn laplacian(
        &self,
        scheme: Scheme,
        gradient: &GradientOperator<D>,
    ) -> (Option<LaplacianWeights<D>>, bool) {
        let q = quadratics(D);
        let (a0, a1) = gradient.linear_map();
        let mut a = self.matrix;
        for (k, row) in a.iter_mut().enumerate().take(q) {
            for (l, a_kl) in row.iter_mut().enumerate().take(q) {
                for b in 0..D {
                    let mut e_bl = a0[b] * self.value[l];
                    for c in 0..D {
                        e_bl += a1[b][c] * self.gradient[c][l];
                    }
                    *a_kl -= self.first[k][b] * e_bl;
                }
            }
        }
        let d = D as f64;
        // The sweeps converge where A - T E is strictly diagonally dominant: at every heat
        // particle of the bundled cases up to jitter 0.3 (ghost-completed supports), not at a
        // truncated edge (there T E is O(1)).
        let swept = || {
            let usable = (0..q).all(|k| {
                let off: f64 = (0..q).filter(|&l| l != k).map(|l| a[k][l].abs()).sum();
                a[k][k].abs() > off
            });
            usable.then(|| {
                // c_m = D (J e_m)_0, J the sweeps' linear map
                std::array::from_fn(|m| {
                    if m >= q {
                        return 0.0;
                    }
                    let mut e = [0.0; 6];
                    e[m] = 1.0;
                    d * jacobi(&a, q, &e, DFPM_LAPLACIAN_SWEEPS)[0]
                })
            })
        };
        let (c, fell_back): (Option<[f64; 6]>, bool) = match scheme {
            Scheme::Fpm => match invert(&a, q) {
                Some(inv) if norm1(&a, q) * norm1(&inv, q) < FPM_MAX_CONDITION => {
                    (Some(std::array::from_fn(|m| d * inv[0][m])), false)
                }
                _ => (swept(), true),
            },
            _ => (swept(), false),
        };
        let weights = c.map(|c| {
            let p = std::array::from_fn(|b| -(0..q).map(|k| c[k] * self.first[k][b]).sum::<f64>());
            LaplacianWeights { c, p }
        });
        (weights, fell_back)
    }
}

/// A Laplacian as a linear form in the neighbour differences and the scheme's gradient:
///   lap f_i = sum_j V_j F_ij w(r_ji) (f_j - f_i) + p_i . grad f_i,   w(r) = sum_k c_k Y_k(r).
/// The scalar form (L_i f + 2 grad f_i . q_i) / n_i, with L_i f = -2 sum_j V_j F_ij (f_j - f_i),
/// is c = (-2 / n_i, 0, ..), p = 2 q_i / n_i; plain SPH's L_i f is c_0 = -2, p = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaplacianWeights<const D: usize> {
    pub c: [f64; 6],
    pub p: Vector<D>,
}

impl<const D: usize> LaplacianWeights<D> {
    /// w(r) for the neighbour at r_ij = x_i - x_j, |r_ij|^2 = r2 (w is even).
    #[inline(always)]
    pub fn pair(&self, rij: &Vector<D>, r2: f64) -> f64 {
        let y = quadratic_forms(rij, r2);
        (0..quadratics(D)).map(|k| self.c[k] * y[k]).sum()
    }
}

/// One particle's Laplacian as coefficients of its neighbour differences,
///   lap f_i = sum_j a_ij (f_j - f_i),
///   a_ij = V_j F_ij w_i(r_ji) + p_i . (a0 V_j W_ij + A1 V_j grad_i W_ij),
/// from its correction's `LaplacianWeights` (w, p) and gradient map grad f_i = a0 s0 + A1 s1,
/// s0 = sum_j V_j W_ij (f_j - f_i), s1 = sum_j V_j grad_i W_ij (f_j - f_i). Plain SPH: w = -2,
/// p = 0; the scalar form: w = -2 / n_i, p = 2 q_i / n_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaplacianCoefficients<const D: usize> {
    weights: LaplacianWeights<D>,
    a0: Vector<D>,
    a1: [[f64; D]; D],
    uses_gradient: bool,
}

impl<const D: usize> LaplacianCoefficients<D> {
    pub fn new(correction: &Correction<D>) -> Self {
        let (a0, a1) = correction.gradient.linear_map();
        let weights = correction.weights();
        LaplacianCoefficients {
            uses_gradient: weights.p.iter().any(|&p| p != 0.0),
            weights,
            a0,
            a1,
        }
    }

    /// a_ij for the neighbour at r_ij = x_i - x_j, r2 = |r_ij|^2, of volume `vj`, with W_ij,
    /// dW/dr and F_ij = r dW/dr / (r^2 + eta^2).
    #[inline(always)]
    pub fn of(&self, vj: f64, rij: &Vector<D>, r2: f64, w: f64, dw_dr: f64, f_ij: f64) -> f64 {
        let mut a = vj * f_ij * self.weights.pair(rij, r2);
        if self.uses_gradient {
            let r = r2.sqrt();
            for (alpha, p_alpha) in self.weights.p.iter().enumerate() {
                let mut g = self.a0[alpha] * w;
                for b in 0..D {
                    g += self.a1[alpha][b] * rij[b] * dw_dr / r;
                }
                a += p_alpha * vj * g;
            }
        }
        a
    }
}

/// How a scheme turns raw neighbour sums into a gradient at one particle, built once from the
/// particle's moments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GradientOperator<const D: usize> {
    /// grad f = sum_j V_j (f_j - f_i) grad W
    Plain,
    /// (grad f)_a = sum_j V_j (f_j - f_i) d_a W / sum_j V_j (r_ji)_a d_a W (cspm)
    Diagonal(Vector<D>),
    /// dfpm: the decoupled equations G1 grad f = s1 solved one component at a time, the
    /// off-diagonal moments moved to the right-hand side with the previous estimate
    /// (`DFPM_SWEEPS` Jacobi sweeps from the diagonal estimate): no matrix is inverted.
    Decoupled([[f64; D]; D]),
    /// FPM: rows 1..D of the inverse of [[m0, m1^T], [g0, G1]] (a (D+1) x (D+1) matrix, stored
    /// as its D x (D+1) lower rows), applied to [sum V (f_j - f_i) W, sum V (f_j - f_i) grad W].
    Full([[f64; 4]; D]),
}

/// Jacobi sweeps of the decoupled gradient: each divides the error of the diagonal estimate by
/// about the ratio of off-diagonal to diagonal moments (0.1 at jitter 0.2).
pub const DFPM_SWEEPS: usize = 2;

/// Condition numbers above this make FPM fall back to the decoupled gradient.
pub const FPM_MAX_CONDITION: f64 = 1e10;

impl<const D: usize> GradientOperator<D> {
    /// The operator of `scheme` for a particle with moments `m`, and whether FPM had to fall
    /// back (singular or ill-conditioned moment matrix).
    #[inline(always)]
    pub fn new(scheme: Scheme, m: &Moments<D>) -> (Self, bool) {
        let diagonal = || {
            let d: Vector<D> = std::array::from_fn(|a| {
                let g = m.grad_moment[a][a];
                if g.abs() > 0.0 { 1.0 / g } else { 0.0 }
            });
            GradientOperator::Diagonal(d)
        };
        let decoupled = || {
            let usable = (0..D).all(|a| m.grad_moment[a][a].abs() > 0.0);
            if usable {
                GradientOperator::Decoupled(m.grad_moment)
            } else {
                diagonal()
            }
        };
        match scheme {
            Scheme::Sph => (GradientOperator::Plain, false),
            Scheme::Cspm => (diagonal(), false),
            Scheme::Dfpm => (decoupled(), false),
            Scheme::Fpm => {
                let (a, n) = (m.taylor_matrix(), D + 1);
                match invert(&a, n) {
                    Some(inv) if norm1(&a, n) * norm1(&inv, n) < FPM_MAX_CONDITION => {
                        let rows = std::array::from_fn(|r| inv[r + 1]);
                        (GradientOperator::Full(rows), false)
                    }
                    _ => (decoupled(), true),
                }
            }
        }
    }

    /// The operator as the linear map grad f = a0 s0 + A1 s1 (every variant is linear).
    pub fn linear_map(&self) -> (Vector<D>, [[f64; D]; D]) {
        let a0 = self.apply(1.0, &[0.0; D]);
        let columns: [Vector<D>; D] = std::array::from_fn(|b| {
            let mut e = [0.0; D];
            e[b] = 1.0;
            self.apply(0.0, &e)
        });
        (
            a0,
            std::array::from_fn(|a| std::array::from_fn(|b| columns[b][a])),
        )
    }

    /// The gradient from the sums s0 = sum_j V_j (f_j - f_i) W_ij and
    /// s1 = sum_j V_j (f_j - f_i) grad_i W_ij.
    #[inline(always)]
    pub fn apply(&self, s0: f64, s1: &Vector<D>) -> Vector<D> {
        match self {
            GradientOperator::Plain => *s1,
            GradientOperator::Diagonal(d) => std::array::from_fn(|a| d[a] * s1[a]),
            GradientOperator::Decoupled(g) => jacobi(g, D, s1, DFPM_SWEEPS),
            GradientOperator::Full(rows) => std::array::from_fn(|a| {
                let mut g = rows[a][0] * s0;
                for b in 0..D {
                    g += rows[a][b + 1] * s1[b];
                }
                g
            }),
        }
    }
}

/// How a scheme corrects the Laplacian sum L_i f = 2 sum_j V_j (f_i - f_j) F_ij:
///   lap f_i = (L_i f + 2 grad f_i . q_i) / n_i
/// for the corrected schemes, each with its own gradient; plain SPH keeps L_i f.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaplacianCorrection {
    pub scale: f64,
    pub uses_gradient: bool,
}

impl LaplacianCorrection {
    pub fn new<const D: usize>(scheme: Scheme, m: &Moments<D>) -> Self {
        let scale = if scheme == Scheme::Sph || m.laplacian_norm <= 0.0 {
            1.0
        } else {
            1.0 / m.laplacian_norm
        };
        LaplacianCorrection {
            scale,
            uses_gradient: scheme != Scheme::Sph,
        }
    }
}

/// One particle's corrections for a scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correction<const D: usize> {
    pub gradient: GradientOperator<D>,
    /// The scalar-normalised Laplacian.
    pub laplacian: LaplacianCorrection,
    /// q_i, the Laplacian's first moment.
    pub laplacian_first: Vector<D>,
    /// The second-order Laplacian of fpm and dfpm, where the `HessianMoments` were summed
    /// (`with_hessian`); None: the scalar form.
    pub hessian: Option<LaplacianWeights<D>>,
    /// FPM fell back to the decoupled gradient or sweeps at this particle.
    pub fell_back: bool,
}

impl<const D: usize> Correction<D> {
    /// The gradient and the scalar-normalised Laplacian, from the moments alone (the fluid's).
    #[inline(always)]
    pub fn new(scheme: Scheme, m: &Moments<D>) -> Self {
        let (gradient, fell_back) = GradientOperator::new(scheme, m);
        Correction {
            gradient,
            laplacian: LaplacianCorrection::new(scheme, m),
            laplacian_first: m.laplacian_first,
            hessian: None,
            fell_back,
        }
    }

    /// As `new`, with the second-order Laplacian for fpm and dfpm (cspm keeps Chen's scalar
    /// normalisation).
    pub fn with_hessian(scheme: Scheme, m: &Moments<D>, hm: &HessianMoments<D>) -> Self {
        let mut c = Correction::new(scheme, m);
        if matches!(scheme, Scheme::Fpm | Scheme::Dfpm) {
            let (hessian, fell_back) = hm.laplacian(scheme, &c.gradient);
            c.hessian = hessian;
            c.fell_back |= fell_back;
        }
        c
    }

    /// The Laplacian this correction applies, as a linear form (`LaplacianWeights`).
    pub fn weights(&self) -> LaplacianWeights<D> {
        self.hessian.unwrap_or_else(|| {
            let s = self.laplacian.scale;
            let mut c = [0.0; 6];
            c[0] = -2.0 * s;
            let p = if self.laplacian.uses_gradient {
                std::array::from_fn(|a| 2.0 * s * self.laplacian_first[a])
            } else {
                [0.0; D]
            };
            LaplacianWeights { c, p }
        })
    }

    /// The identity correction (plain SPH).
    pub fn plain() -> Self {
        Correction {
            gradient: GradientOperator::Plain,
            laplacian: LaplacianCorrection {
                scale: 1.0,
                uses_gradient: false,
            },
            laplacian_first: [0.0; D],
            hessian: None,
            fell_back: false,
        }
    }

    /// The scalar-normalised lap f_i = (L_i f + 2 grad f_i . q_i) / n_i from the plain sum
    /// L_i f and the gradient at i, whatever `hessian` holds: the form the fluid uses, whose
    /// pair loop sums L_i f only (the second-order form needs the sums P_k).
    #[inline(always)]
    pub fn laplacian(&self, plain_sum: f64, gradient: &Vector<D>) -> f64 {
        let mut s = plain_sum;
        if self.laplacian.uses_gradient {
            s += 2.0 * crate::base::vector::dot(gradient, &self.laplacian_first);
        }
        s * self.laplacian.scale
    }
}

/// The scheme's value of f at particle i: the plain sum for sph, the Shepard-normalised sum for
/// cspm and dfpm, and FPM's first unknown (exact for linear fields) for fpm.
pub fn interpolate<const D: usize>(
    scheme: Scheme,
    m: &Moments<D>,
    f_i: f64,
    plain_sum: f64,
    s0: f64,
    s1: &Vector<D>,
) -> f64 {
    match scheme {
        Scheme::Sph => plain_sum,
        Scheme::Cspm | Scheme::Dfpm => plain_sum / m.shepard,
        Scheme::Fpm => match invert(&m.taylor_matrix(), D + 1) {
            Some(inv) => {
                let mut delta = inv[0][0] * s0;
                for b in 0..D {
                    delta += inv[0][b + 1] * s1[b];
                }
                f_i + delta
            }
            None => plain_sum / m.shepard,
        },
    }
}

/// Jacobi sweeps on the leading n x n block of a x = b from the diagonal estimate
/// x_k = b_k / a_kk: x_k <- (b_k - sum_{l != k} a_kl x_l) / a_kk.
#[inline(always)]
fn jacobi<const N: usize>(a: &[[f64; N]; N], n: usize, b: &[f64; N], sweeps: usize) -> [f64; N] {
    let mut x: [f64; N] = std::array::from_fn(|k| if k < n { b[k] / a[k][k] } else { 0.0 });
    for _ in 0..sweeps {
        let previous = x;
        for k in 0..n {
            let mut rhs = b[k];
            for l in 0..n {
                if l != k {
                    rhs -= a[k][l] * previous[l];
                }
            }
            x[k] = rhs / a[k][k];
        }
    }
    x
}

/// Gauss-Jordan inverse with partial pivoting of the leading n x n block; None if singular.
pub(crate) fn invert<const N: usize>(a: &[[f64; N]; N], n: usize) -> Option<[[f64; N]; N]> {
    let mut m = *a;
    let mut inv = [[0.0; N]; N];
    for (k, row) in inv.iter_mut().enumerate().take(n) {
        row[k] = 1.0;
    }
    let scale = norm1(a, n);
    for col in 0..n {
        let pivot = (col..n).max_by(|&p, &q| m[p][col].abs().total_cmp(&m[q][col].abs()))?;
        // A NaN pivot fails this test too.
        if m[pivot][col].abs().partial_cmp(&(1e-14 * scale)) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        m.swap(col, pivot);
        inv.swap(col, pivot);
        let p = m[col][col];
        for k in 0..n {
            m[col][k] /= p;
            inv[col][k] /= p;
        }
        for r in 0..n {
            if r != col {
                let f = m[r][col];
                for k in 0..n {
                    m[r][k] -= f * m[col][k];
                    inv[r][k] -= f * inv[col][k];
                }
            }
        }
    }
    Some(inv)
}

/// The 1-norm (largest column sum) of the leading n x n block.
fn norm1<const N: usize>(a: &[[f64; N]; N], n: usize) -> f64 {
    (0..n)
        .map(|c| (0..n).map(|r| a[r][c].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

pub mod mls;

#[cfg(test)]
mod tests;
