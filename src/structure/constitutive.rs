//! Hyperelastic materials of elastic bodies (their data in src/case/elastic.rs): the first
//! Piola-Kirchhoff stress P(F) and the strain energy density Psi(F), P = dPsi/dF. In 2D the body is in plane strain: the same
//! formulas on 2 x 2 tensors, the out-of-plane stretch 1.

use super::tensor::{self, Matrix};
use crate::case::elastic::{Constitutive, ElasticMaterial};

impl ElasticMaterial {
    /// P(F); None where det F <= 0 (the material turned inside out).
    pub fn first_piola<const D: usize>(&self, f: &Matrix<D>) -> Option<Matrix<D>> {
        let (lambda, mu) = (self.lambda(), self.mu());
        match self.constitutive {
            Constitutive::SaintVenantKirchhoff => {
                let e = green_lagrange(f);
                let tr = tensor::trace(&e);
                let s: Matrix<D> = std::array::from_fn(|r| {
                    std::array::from_fn(|c| {
                        2.0 * mu * e[r][c] + if r == c { lambda * tr } else { 0.0 }
                    })
                });
                Some(tensor::mul(f, &s))
            }
            Constitutive::NeoHookean => {
                let j = tensor::determinant(f);
                if j <= 0.0 {
                    return None;
                }
                let f_inv_t = tensor::transpose(&tensor::inverse(f)?);
                let log_j = j.ln();
                Some(std::array::from_fn(|r| {
                    std::array::from_fn(|c| {
                        mu * (f[r][c] - f_inv_t[r][c]) + lambda * log_j * f_inv_t[r][c]
                    })
                }))
            }
        }
    }

    /// Psi(F), J/m^3 (plane strain in 2D).
    pub fn strain_energy_density<const D: usize>(&self, f: &Matrix<D>) -> f64 {
        let (lambda, mu) = (self.lambda(), self.mu());
        match self.constitutive {
            Constitutive::SaintVenantKirchhoff => {
                let e = green_lagrange(f);
                let tr = tensor::trace(&e);
                0.5 * lambda * tr * tr + mu * tensor::contract(&e, &e)
            }
            Constitutive::NeoHookean => {
                let log_j = tensor::determinant(f).ln();
                let tr_c = tensor::contract(f, f);
                0.5 * mu * (tr_c - D as f64) - mu * log_j + 0.5 * lambda * log_j * log_j
            }
        }
    }
}

impl ElasticMaterial {
    /// Psi_0(G) = lambda / 2 tr(G)^2 + mu G : G, Hooke's energy of a symmetric strain G
    /// (the energy of a strain gradient across a particle's cell, elastic.rs).
    pub fn hooke_energy<const D: usize>(&self, g: &Matrix<D>) -> f64 {
        let tr = tensor::trace(g);
        0.5 * self.lambda() * tr * tr + self.mu() * tensor::contract(g, g)
    }

    /// dPsi_0/dG = lambda tr(G) I + 2 mu G.
    pub fn hooke_stress<const D: usize>(&self, g: &Matrix<D>) -> Matrix<D> {
        let (lambda, mu) = (self.lambda(), self.mu());
        let tr = tensor::trace(g);
        std::array::from_fn(|r| {
            std::array::from_fn(|c| 2.0 * mu * g[r][c] + if r == c { lambda * tr } else { 0.0 })
        })
    }
}

/// E = (F^T F - I) / 2.
fn green_lagrange<const D: usize>(f: &Matrix<D>) -> Matrix<D> {
    let c = tensor::transpose_mul(f, f);
    std::array::from_fn(|r| {
        std::array::from_fn(|col| 0.5 * (c[r][col] - if r == col { 1.0 } else { 0.0 }))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rubber(constitutive: Constitutive) -> ElasticMaterial {
        ElasticMaterial {
            density: 1000.0,
            youngs_modulus: 2e6,
            poisson_ratio: 0.3975,
            constitutive,
        }
    }

    #[test]
    fn the_stress_is_the_energy_derivative() {
        // P = dPsi/dF, by central differences, for both materials in 2D and 3D.
        for c in [Constitutive::SaintVenantKirchhoff, Constitutive::NeoHookean] {
            let m = rubber(c);
            let f: Matrix<3> = [[1.05, 0.1, -0.02], [0.03, 0.97, 0.04], [-0.01, 0.02, 1.1]];
            let p = m.first_piola(&f).unwrap();
            for r in 0..3 {
                for col in 0..3 {
                    let (mut up, mut down) = (f, f);
                    up[r][col] += 1e-6;
                    down[r][col] -= 1e-6;
                    let d = (m.strain_energy_density(&up) - m.strain_energy_density(&down)) / 2e-6;
                    assert!(
                        (d - p[r][col]).abs() < 1e-6 * m.youngs_modulus,
                        "{c:?} {r}{col}"
                    );
                }
            }
            let f2: Matrix<2> = [[1.05, 0.1], [0.03, 0.97]];
            let p2 = m.first_piola(&f2).unwrap();
            let mut up = f2;
            up[0][1] += 1e-6;
            let mut down = f2;
            down[0][1] -= 1e-6;
            let d = (m.strain_energy_density(&up) - m.strain_energy_density(&down)) / 2e-6;
            assert!((d - p2[0][1]).abs() < 1e-6 * m.youngs_modulus, "{c:?} 2D");
        }
    }

    #[test]
    fn a_rotation_is_stress_free_and_small_strains_are_hookean() {
        for c in [Constitutive::SaintVenantKirchhoff, Constitutive::NeoHookean] {
            let m = rubber(c);
            let (s, co) = 0.7f64.sin_cos();
            let p = m.first_piola(&[[co, -s], [s, co]]).unwrap();
            assert!(p.iter().flatten().all(|v| v.abs() < 1e-9), "{c:?} {p:?}");
            // Uniaxial plane strain e: sigma_xx = (lambda + 2 mu) e.
            let e = 1e-7;
            let p = m.first_piola::<2>(&[[1.0 + e, 0.0], [0.0, 1.0]]).unwrap();
            let hooke = (m.lambda() + 2.0 * m.mu()) * e;
            assert!((p[0][0] - hooke).abs() < 1e-5 * hooke, "{c:?}");
        }
        assert!(
            rubber(Constitutive::NeoHookean)
                .first_piola::<2>(&[[-1.0, 0.0], [0.0, 1.0]])
                .is_none()
        );
    }
}
