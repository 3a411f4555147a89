//! Interpolation at any point from the particles around it, exact for linear fields: moving
//! least squares with a linear basis and kernel weights (Lancaster & Salkauskas 1981; in SPH
//! the first-order consistent interpolation of Liu, Xie & Liu 2005 taken at a point that is
//! not a particle). Wall mirror points (heat at walls of any shape) and the point and line
//! observers use it.
//!
//! With p_j = (1, x_j - x) and weights w_j = V_j W(|x - x_j|), the fit minimises
//! sum_j w_j (f_j - a . p_j)^2; then f(x) = a_0 = sum_j c_j f_j with
//!   c_j = w_j (M^-1 p_j)_0,  M = sum_j w_j p_j p_j^T.
//! Where M is singular (fewer than D + 1 neighbours spanning D dimensions) the Shepard sum
//! c_j = w_j / sum w (exact for constants) is used instead; with no neighbour, no weights.

use crate::base::vector::Vector;

/// How an interpolation was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fit {
    /// Exact for quadratic fields (`quadratic_weights`).
    Quadratic,
    /// Exact for linear fields.
    Linear,
    /// Exact for constants only (too few neighbours for the linear fit).
    Shepard,
    /// No neighbour within the support.
    Empty,
}

/// The weights c_j of f(x) = sum_j c_j f_j from `samples` (j, x - x_j, w_j), into `weights`
/// (cleared first, in the order of `samples`).
pub fn linear_weights<const D: usize>(
    samples: &[(usize, Vector<D>, f64)],
    weights: &mut Vec<(usize, f64)>,
) -> Fit {
    weights.clear();
    let total: f64 = samples.iter().map(|s| s.2).sum();
    if samples.is_empty() || total <= 0.0 {
        return Fit::Empty;
    }
    // M = sum_j w_j p_j p_j^T with p_j = (1, x_j - x) = (1, -(x - x_j))
    let basis = |r: &Vector<D>| -> [f64; 4] {
        let mut p = [0.0; 4];
        p[0] = 1.0;
        for k in 0..D {
            p[k + 1] = -r[k];
        }
        p
    };
    let mut m = [[0.0; 4]; 4];
    for (_, r, w) in samples {
        let p = basis(r);
        for a in 0..=D {
            for b in 0..=D {
                m[a][b] += w * p[a] * p[b];
            }
        }
    }
    match super::invert(&m, D + 1) {
        Some(inverse) => {
            for (j, r, w) in samples {
                let p = basis(r);
                let c: f64 = (0..=D).map(|b| inverse[0][b] * p[b]).sum();
                weights.push((*j, w * c));
            }
            Fit::Linear
        }
        None => {
            weights.extend(samples.iter().map(|(j, _, w)| (*j, w / total)));
            Fit::Shepard
        }
    }
}

/// Quadratic moving least squares at a point: the weights of the value and of the gradient,
/// f(x) = sum_j c_j f_j and grad f(x) = sum_j g_j f_j, exact for quadratic fields (basis 1, d,
/// d d^T in d = (x_j - x) / `scale`, which keeps the moment matrix well scaled). Falls back to
/// the linear fit (gradient exact for linear fields) and to Shepard (no gradient) where the
/// neighbours do not span the basis.
pub fn quadratic_weights<const D: usize>(
    samples: &[(usize, Vector<D>, f64)],
    scale: f64,
    weights: &mut Vec<(usize, f64, Vector<D>)>,
) -> Fit {
    weights.clear();
    let total: f64 = samples.iter().map(|s| s.2).sum();
    if samples.is_empty() || total <= 0.0 {
        return Fit::Empty;
    }
    let size = 1 + D + D * (D + 1) / 2;
    let basis = |r: &Vector<D>, terms: usize| -> [f64; 10] {
        let mut p = [0.0; 10];
        p[0] = 1.0;
        let d: Vector<D> = std::array::from_fn(|k| -r[k] / scale);
        p[1..=D].copy_from_slice(&d);
        if terms > 1 + D {
            let mut at = 1 + D;
            for k in 0..D {
                for l in k..D {
                    p[at] = d[k] * d[l];
                    at += 1;
                }
            }
        }
        p
    };
    for (terms, fit) in [(size, Fit::Quadratic), (1 + D, Fit::Linear)] {
        let mut m = [[0.0; 10]; 10];
        for (_, r, w) in samples {
            let p = basis(r, terms);
            for a in 0..terms {
                for b in 0..terms {
                    m[a][b] += w * p[a] * p[b];
                }
            }
        }
        if let Some(inverse) = super::invert(&m, terms) {
            for (j, r, w) in samples {
                let p = basis(r, terms);
                let row = |a: usize| (0..terms).map(|b| inverse[a][b] * p[b]).sum::<f64>();
                let gradient = std::array::from_fn(|k| w * row(1 + k) / scale);
                weights.push((*j, w * row(0), gradient));
            }
            return fit;
        }
    }
    weights.extend(samples.iter().map(|(j, _, w)| (*j, w / total, [0.0; D])));
    Fit::Shepard
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A half-plane of particles (spacing 0.1) below y = 0 and a point above it, 0.05 off the
    /// lattice: the point, the positions, and the samples within `radius` (weights
    /// (1 - d / radius)^3). A fit there is one-sided.
    #[allow(clippy::type_complexity)]
    fn one_sided(radius: f64) -> ([f64; 2], Vec<[f64; 2]>, Vec<(usize, [f64; 2], f64)>) {
        let point = [0.13, 0.05];
        let mut samples = Vec::new();
        let mut xs = Vec::new();
        for i in -4..=4 {
            for j in -4..0 {
                let x = [0.1 * i as f64, 0.1 * j as f64 + 0.05];
                let r: [f64; 2] = [point[0] - x[0], point[1] - x[1]];
                let d = (r[0] * r[0] + r[1] * r[1]).sqrt();
                if d < radius {
                    samples.push((xs.len(), r, (1.0 - d / radius).powi(3)));
                    xs.push(x);
                }
            }
        }
        (point, xs, samples)
    }

    #[test]
    fn linear_fields_are_reproduced_at_one_sided_points() {
        let (point, xs, samples) = one_sided(0.3);
        let mut weights = Vec::new();
        assert_eq!(linear_weights(&samples, &mut weights), Fit::Linear);
        let f = |x: &[f64; 2]| 2.0 + 3.0 * x[0] - 5.0 * x[1];
        let value: f64 = weights.iter().map(|(j, c)| c * f(&xs[*j])).sum();
        assert!((value - f(&point)).abs() < 1e-12, "{value}");
    }

    #[test]
    fn quadratic_fields_and_their_gradients_are_reproduced_at_one_sided_points() {
        let (point, xs, samples) = one_sided(0.45);
        let mut weights = Vec::new();
        assert_eq!(
            quadratic_weights(&samples, 0.1, &mut weights),
            Fit::Quadratic
        );
        let f =
            |x: &[f64; 2]| 2.0 + 3.0 * x[0] - 5.0 * x[1] + 7.0 * x[0] * x[1] - 4.0 * x[1] * x[1];
        let value: f64 = weights.iter().map(|(j, c, _)| c * f(&xs[*j])).sum();
        let gradient: [f64; 2] =
            std::array::from_fn(|k| weights.iter().map(|(j, _, g)| g[k] * f(&xs[*j])).sum());
        let exact = [3.0 + 7.0 * point[1], -5.0 + 7.0 * point[0] - 8.0 * point[1]];
        assert!((value - f(&point)).abs() < 1e-11, "{value}");
        for k in 0..2 {
            assert!(
                (gradient[k] - exact[k]).abs() < 1e-10,
                "{gradient:?} {exact:?}"
            );
        }
        // Collinear neighbours: neither fit spans, Shepard with no gradient.
        let line = [
            (0, [0.1, 0.0], 1.0),
            (1, [-0.1, 0.0], 3.0),
            (2, [0.2, 0.0], 1.0),
        ];
        assert_eq!(quadratic_weights(&line, 0.1, &mut weights), Fit::Shepard);
        assert!(weights.iter().all(|w| w.2 == [0.0; 2]));
    }

    #[test]
    fn too_few_neighbours_fall_back_to_shepard() {
        let samples = [(0, [0.1, 0.0], 1.0), (1, [-0.1, 0.0], 3.0)];
        let mut weights = Vec::new();
        assert_eq!(linear_weights(&samples, &mut weights), Fit::Shepard);
        assert_eq!(weights, vec![(0, 0.25), (1, 0.75)]);
        assert_eq!(linear_weights::<2>(&[], &mut weights), Fit::Empty);
        assert!(weights.is_empty());
    }
}
