//! Free-surface particles (Marrone, Colagrossi, Le Touze & Graziani 2010): lambda_i, the
//! smallest eigenvalue of B_i = sum_j V_j r_ji (x) grad_i W_ij, is 1 inside the fluid (on a
//! lattice, to the kernel's consistency) and falls to about 0.5 at the surface, where half
//! the support is empty. B_i is symmetric (grad_i W_ij lies along r_ij) and positive: its
//! eigenvalues are real. Wall particles count as neighbours, so that the fluid along a wall is
//! not taken for a surface. A particle with lambda < `THRESHOLD` is a surface particle: on a
//! lattice that is the outer layer (measured: the second layer's lambda is above 0.8 for the
//! quintic, h = dx).

use crate::base::vector::Vector;
use crate::kernel::SmoothingKernel;
use crate::store::neighbors::NeighborList;

/// Marrone et al.'s bound for the surface's neighbourhood.
pub const THRESHOLD: f64 = 0.75;

/// lambda_i of the first `lambda.len()` particles (the fluid), from the current lists.
pub fn lambdas<const D: usize>(
    x: &[Vector<D>],
    mass: &[f64],
    rho: &[f64],
    neighbors: &NeighborList<D>,
    kernel: &SmoothingKernel,
    lambda: &mut [f64],
) {
    use rayon::prelude::*;
    lambda.par_iter_mut().enumerate().for_each(|(i, l)| {
        let mut b = [[0.0; D]; D];
        neighbors.for_each_neighbor(x, i, |j, rij, r2| {
            if r2 == 0.0 {
                return;
            }
            let r = r2.sqrt();
            // V_j r_ji (x) grad_i W_ij = -V_j r_ij (x) r_ij dW/dr / r
            let factor = -mass[j] / rho[j] * kernel.dw_dr(r) / r;
            for a in 0..D {
                for c in 0..D {
                    b[a][c] += factor * rij[a] * rij[c];
                }
            }
        });
        *l = smallest_eigenvalue(&b);
    });
}

/// The smallest eigenvalue of a symmetric 2x2 or 3x3 matrix (3x3: the trigonometric form of
/// the cubic's roots, Smith 1961).
pub fn smallest_eigenvalue<const D: usize>(m: &[[f64; D]; D]) -> f64 {
    if D == 2 {
        let (a, b, d) = (m[0][0], m[0][1], m[1][1]);
        let mean = 0.5 * (a + d);
        return mean - (0.25 * (a - d) * (a - d) + b * b).sqrt();
    }
    let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    if off == 0.0 {
        return m[0][0].min(m[1][1]).min(m[2][2]);
    }
    let p2 = (0..3).map(|k| (m[k][k] - q).powi(2)).sum::<f64>() + 2.0 * off;
    let p = (p2 / 6.0).sqrt();
    // B = (M - q I) / p; det(B) / 2 = cos(3 phi)
    let b = |r: usize, c: usize| (m[r][c] - if r == c { q } else { 0.0 }) / p;
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1))
        - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    // the smallest of q + 2 p cos(phi + 2 pi k / 3)
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smallest_eigenvalues_of_symmetric_matrices() {
        assert!((smallest_eigenvalue(&[[2.0, 1.0], [1.0, 2.0]]) - 1.0).abs() < 1e-14);
        assert!((smallest_eigenvalue(&[[0.5, 0.0], [0.0, 1.0]]) - 0.5).abs() < 1e-14);
        // eigenvalues 1, 2, 4 of a rotated diagonal matrix
        let m = [[2.0, 0.0, 0.0], [0.0, 2.5, 1.5], [0.0, 1.5, 2.5]];
        assert!(
            (smallest_eigenvalue(&m) - 1.0).abs() < 1e-12,
            "{}",
            smallest_eigenvalue(&m)
        );
        let m = [[3.0, 1.0, 1.0], [1.0, 3.0, 1.0], [1.0, 1.0, 3.0]];
        assert!((smallest_eigenvalue(&m) - 2.0).abs() < 1e-12);
        assert_eq!(
            smallest_eigenvalue(&[[1.0, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 2.0]]),
            0.3
        );
    }
}
