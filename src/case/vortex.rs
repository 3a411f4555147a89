//! The Taylor-Green vortex's exact field (Taylor & Green 1937), which its observer compares the
//! fluid with (src/validation/taylor_green.rs reads it from a case).
//!
//! On the periodic square of side L, with (x, y) measured from the domain's low corner,
//! k = 2 pi / L and b = -2 nu k^2:
//!   u = -U e^(bt) cos(k x) sin(k y),   v = U e^(bt) sin(k x) cos(k y).

use std::f64::consts::PI;

use crate::base::vector::Vector;

/// A case's vortex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vortex {
    /// U, the initial largest speed (negative: the vortex turns the other way).
    pub amplitude: f64,
    /// L, the period along both axes.
    pub length: f64,
    /// The domain's low corner.
    pub origin: [f64; 2],
    /// b = -8 pi^2 nu / L^2
    pub decay: f64,
}

impl Vortex {
    /// The exact velocity at `x` (absolute coordinates) and time t.
    pub fn velocity(&self, x: &[f64], t: f64) -> [f64; 2] {
        let k = 2.0 * PI / self.length;
        let (kx, ky) = (k * (x[0] - self.origin[0]), k * (x[1] - self.origin[1]));
        let u = self.amplitude * (self.decay * t).exp();
        [-u * kx.cos() * ky.sin(), u * kx.sin() * ky.cos()]
    }

    /// The observer's row at time t (its columns: max_speed, l1, closest): the fluid's
    /// positions and velocities `x`, `v`, and the closest pair's distance in dx, measured by
    /// the caller from the neighbour lists.
    pub fn row<const D: usize>(
        &self,
        x: &[Vector<D>],
        v: &[Vector<D>],
        t: f64,
        closest: f64,
    ) -> Vec<f64> {
        let (mut max_speed, mut error, mut norm) = (0.0_f64, 0.0, 0.0);
        for (x, v) in x.iter().zip(v) {
            let exact = self.velocity(x, t);
            max_speed = max_speed.max(v[0].hypot(v[1]));
            error += (v[0] - exact[0]).hypot(v[1] - exact[1]);
            norm += exact[0].hypot(exact[1]);
        }
        vec![max_speed, error / norm, closest]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vortex() -> Vortex {
        Vortex {
            amplitude: 2.0,
            length: 0.5,
            origin: [1.0, -1.0],
            decay: -0.3,
        }
    }

    #[test]
    fn the_exact_field_is_divergence_free_and_decays() {
        let w = vortex();
        let (x, h) = ([1.13, -0.71], 1e-6);
        let du = (w.velocity(&[x[0] + h, x[1]], 0.0)[0] - w.velocity(&[x[0] - h, x[1]], 0.0)[0])
            / (2.0 * h);
        let dv = (w.velocity(&[x[0], x[1] + h], 0.0)[1] - w.velocity(&[x[0], x[1] - h], 0.0)[1])
            / (2.0 * h);
        assert!((du + dv).abs() < 1e-6, "div v = {}", du + dv);
        let ratio = w.velocity(&x, 2.0)[0] / w.velocity(&x, 0.0)[0];
        assert!((ratio - (-0.6_f64).exp()).abs() < 1e-12);
        // v = U at (L/4, 0) from the origin
        assert!((w.velocity(&[1.125, -1.0], 0.0)[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_exact_field_at_the_particles_has_no_error() {
        let w = vortex();
        let x: Vec<[f64; 2]> = (0..50)
            .map(|i| [1.0 + 0.01 * i as f64, -1.0 + 0.007 * i as f64])
            .collect();
        let v: Vec<[f64; 2]> = x.iter().map(|x| w.velocity(x, 0.5)).collect();
        let row = w.row(&x, &v, 0.5, 0.8);
        assert!(row[1] < 1e-12 && row[2] == 0.8);
        let slower: Vec<[f64; 2]> = v.iter().map(|v| [0.9 * v[0], 0.9 * v[1]]).collect();
        assert!((w.row(&x, &slower, 0.5, 0.8)[1] - 0.1).abs() < 1e-12);
    }
}
