//! A rigid body in a flow (`kind = "rigid"`, DualSPHysics's floating objects): its particles
//! are walls to the fluid that move as one, driven by gravity and the fluid's force F and
//! torque T on them (Newton-Euler),
//!
//!   M dV/dt = F + M g,   dL/dt = T,   L = I omega,   I = R I0 R^T,
//!
//! M = rho_s sum V0 and I0 = sum m (|r|^2 1 - r (x) r) (plus each particle's own cell, a square
//! or cube of side dx: m dx^2 / 6 about every axis) from its particles at rest, r from the
//! centre of mass; R the rotation from the rest configuration. A particle at r0 from the
//! centre at rest, with wall normal n0, is at
//!
//!   x = c + R r0,   n = R n0,   v = V + omega x r,   a = A + alpha x r + omega x (omega x r).
//!
//! The step is the fluid's velocity Verlet: kick V and L by dt/2 with the last F and T, drift c
//! by dt V and R by the rotation omega dt (Rodrigues' formula), and after the fluid's pass at
//! the new positions kick again with the new F and T. In 2D the rotation is about z and I is
//! I0_zz. F and T are what the fluid's pair terms exchange with the body's particles, equal and
//! opposite (src/solver/ `rigid_reactions`).

use crate::base::vector::{Vector, cross};

/// 3 x 3, row-major: rotations and inertia tensors (2D: about z).
pub type Matrix3 = [[f64; 3]; 3];

const IDENTITY: Matrix3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody<const D: usize> {
    /// Its `Particles::body` number.
    pub body: u16,
    /// M
    pub mass: f64,
    /// I0, about the centre of mass in the rest configuration.
    pub inertia: Matrix3,
    /// The centre of mass at rest.
    pub rest_center: Vector<D>,
    /// c
    pub center: Vector<D>,
    /// V
    pub velocity: Vector<D>,
    /// R
    pub rotation: Matrix3,
    /// L, about the centre of mass.
    pub angular_momentum: [f64; 3],
    /// F of the fluid at the last pass.
    pub force: Vector<D>,
    /// T of the fluid about c at the last pass.
    pub torque: [f64; 3],
    /// g
    pub gravity: Vector<D>,
}

impl<const D: usize> RigidBody<D> {
    /// At rest, from the positions of its particles, each of volume dx^D and density
    /// `density`. None for a body of no particles.
    pub fn at_rest(
        body: u16,
        positions: &[Vector<D>],
        density: f64,
        dx: f64,
        gravity: Vector<D>,
    ) -> Option<Self> {
        if positions.is_empty() {
            return None;
        }
        let m = density * dx.powi(D as i32);
        let count = positions.len() as f64;
        let center: Vector<D> =
            std::array::from_fn(|k| positions.iter().map(|x| x[k]).sum::<f64>() / count);
        let own = m * dx * dx / 6.0;
        let mut inertia = [[0.0; 3]; 3];
        for x in positions {
            let r = offset(x, &center);
            let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            for (a, row) in inertia.iter_mut().enumerate() {
                for (b, i) in row.iter_mut().enumerate() {
                    *i += m * (if a == b { r2 } else { 0.0 } - r[a] * r[b]);
                }
                row[a] += own;
            }
        }
        Some(RigidBody {
            body,
            mass: m * count,
            inertia,
            rest_center: center,
            center,
            velocity: [0.0; D],
            rotation: IDENTITY,
            angular_momentum: [0.0; 3],
            force: [0.0; D],
            torque: [0.0; 3],
            gravity,
        })
    }

    /// omega = I^-1 L, I = R I0 R^T (2D: L_z / I0_zz).
    pub fn angular_velocity(&self) -> [f64; 3] {
        let l = &self.angular_momentum;
        if D == 2 {
            return [0.0, 0.0, l[2] / self.inertia[2][2]];
        }
        // omega = R I0^-1 R^T L
        let body_l = apply_transpose(&self.rotation, l);
        apply(&self.rotation, &solve(&self.inertia, &body_l))
    }

    /// dV/dt = F / M + g.
    pub fn acceleration(&self) -> Vector<D> {
        std::array::from_fn(|k| self.force[k] / self.mass + self.gravity[k])
    }

    /// Half a kick: V and L by `half` of a step with the last F and T.
    pub fn kick(&mut self, half: f64) {
        let a = self.acceleration();
        for k in 0..D {
            self.velocity[k] += half * a[k];
        }
        for k in 0..3 {
            self.angular_momentum[k] += half * self.torque[k];
        }
    }

    /// The drift: c by dt V, R by the rotation of angle |omega| dt about omega.
    pub fn drift(&mut self, dt: f64) {
        for k in 0..D {
            self.center[k] += dt * self.velocity[k];
        }
        let w = self.angular_velocity();
        self.rotation = mul(&rotation(&w, dt), &self.rotation);
    }

    /// Where the particle at `rest` (at t = 0) is now, and its normal `rest_normal` turned.
    pub fn place(&self, rest: &Vector<D>, rest_normal: &Vector<D>) -> (Vector<D>, Vector<D>) {
        let r0 = offset(rest, &self.rest_center);
        let r = apply(&self.rotation, &r0);
        let n = apply(&self.rotation, &lift(rest_normal));
        (
            std::array::from_fn(|k| self.center[k] + r[k]),
            std::array::from_fn(|k| n[k]),
        )
    }

    /// v = V + omega x (x - c) at x.
    pub fn velocity_at(&self, x: &Vector<D>) -> Vector<D> {
        let r = offset(x, &self.center);
        let spin = cross(&self.angular_velocity(), &r);
        std::array::from_fn(|k| self.velocity[k] + spin[k])
    }

    /// a = A + alpha x r + omega x (omega x r) at x, alpha = I^-1 (T - omega x L).
    pub fn acceleration_at(&self, x: &Vector<D>) -> Vector<D> {
        let r = offset(x, &self.center);
        let w = self.angular_velocity();
        let alpha = if D == 2 {
            [0.0, 0.0, self.torque[2] / self.inertia[2][2]]
        } else {
            let gyro = cross(&w, &self.angular_momentum);
            let t: [f64; 3] = std::array::from_fn(|k| self.torque[k] - gyro[k]);
            apply(
                &self.rotation,
                &solve(&self.inertia, &apply_transpose(&self.rotation, &t)),
            )
        };
        let (tangential, centripetal) = (cross(&alpha, &r), cross(&w, &cross(&w, &r)));
        let a = self.acceleration();
        std::array::from_fn(|k| a[k] + tangential[k] + centripetal[k])
    }

    /// The angle turned about z (2D), or the rotation vector's components (3D: axis times
    /// angle).
    pub fn turned(&self) -> [f64; 3] {
        let r = &self.rotation;
        if D == 2 {
            return [0.0, 0.0, r[1][0].atan2(r[0][0])];
        }
        let trace = r[0][0] + r[1][1] + r[2][2];
        let angle = (0.5 * (trace - 1.0)).clamp(-1.0, 1.0).acos();
        let axis = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
        let s = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if s < 1e-300 {
            return [0.0; 3];
        }
        axis.map(|a| a / s * angle)
    }

    /// The evolving state for a checkpoint: c, V, R, L, F, T.
    pub fn state(&self) -> Vec<f64> {
        let mut s = Vec::with_capacity(Self::STATE_LEN);
        s.extend_from_slice(&self.center);
        s.extend_from_slice(&self.velocity);
        s.extend(self.rotation.iter().flatten());
        s.extend_from_slice(&self.angular_momentum);
        s.extend_from_slice(&self.force);
        s.extend_from_slice(&self.torque);
        s
    }

    /// Values in `state`.
    pub const STATE_LEN: usize = 3 * D + 15;

    /// Puts a `state` back (its length checked by the caller).
    pub fn restore(&mut self, s: &[f64]) {
        let (c, s) = s.split_at(D);
        let (v, s) = s.split_at(D);
        let (r, s) = s.split_at(9);
        let (l, s) = s.split_at(3);
        let (f, t) = s.split_at(D);
        self.center.copy_from_slice(c);
        self.velocity.copy_from_slice(v);
        for (row, saved) in self.rotation.iter_mut().zip(r.chunks_exact(3)) {
            row.copy_from_slice(saved);
        }
        self.angular_momentum.copy_from_slice(l);
        self.force.copy_from_slice(f);
        self.torque.copy_from_slice(t);
    }
}

/// a - b in three components.
fn offset<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> [f64; 3] {
    std::array::from_fn(|k| if k < D { a[k] - b[k] } else { 0.0 })
}

fn lift<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    std::array::from_fn(|k| if k < D { v[k] } else { 0.0 })
}

fn apply(m: &Matrix3, v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| (0..3).map(|c| m[r][c] * v[c]).sum())
}

fn apply_transpose(m: &Matrix3, v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|c| (0..3).map(|r| m[r][c] * v[r]).sum())
}

fn mul(a: &Matrix3, b: &Matrix3) -> Matrix3 {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}

/// x with m x = b, m symmetric positive definite (an inertia tensor), by Cramer's rule.
fn solve(m: &Matrix3, b: &[f64; 3]) -> [f64; 3] {
    let det = |m: &Matrix3| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(m);
    std::array::from_fn(|c| {
        let mut with_b = *m;
        for r in 0..3 {
            with_b[r][c] = b[r];
        }
        det(&with_b) / d
    })
}

/// The rotation by the angle |w| dt about w (Rodrigues' formula).
fn rotation(w: &[f64; 3], dt: f64) -> Matrix3 {
    let rate = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if rate * dt == 0.0 {
        return IDENTITY;
    }
    let k = w.map(|c| c / rate);
    let (sin, cos) = (rate * dt).sin_cos();
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let outer = (1.0 - cos) * k[r] * k[c];
            let skew = match (r, c) {
                (0, 1) => -k[2],
                (0, 2) => k[1],
                (1, 0) => k[2],
                (1, 2) => -k[0],
                (2, 0) => -k[1],
                (2, 1) => k[0],
                _ => 0.0,
            };
            (if r == c { cos } else { 0.0 }) + outer + sin * skew
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_of_points(side: usize, dx: f64) -> Vec<[f64; 2]> {
        let mut x = Vec::new();
        for i in 0..side {
            for j in 0..side {
                x.push([(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx]);
            }
        }
        x
    }

    #[test]
    fn a_box_has_the_mass_and_inertia_of_its_shape() {
        // 10 x 10 particles of dx = 0.1: a 1 x 1 square of density 600.
        let x = square_of_points(10, 0.1);
        let b = RigidBody::at_rest(0, &x, 600.0, 0.1, [0.0, -9.81]).unwrap();
        assert!((b.mass - 600.0).abs() < 1e-9);
        assert!((b.center[0] - 0.5).abs() < 1e-12 && (b.center[1] - 0.5).abs() < 1e-12);
        // I_z = M (a^2 + b^2) / 12, exact with each particle's own cell.
        assert!(
            (b.inertia[2][2] - 600.0 * 2.0 / 12.0).abs() < 1e-9,
            "{:?}",
            b.inertia
        );
        assert!(RigidBody::<2>::at_rest(0, &[], 600.0, 0.1, [0.0; 2]).is_none());
    }

    #[test]
    fn free_fall_and_free_rotation_are_exact() {
        let x = square_of_points(4, 0.25);
        let mut b = RigidBody::at_rest(0, &x, 1000.0, 0.25, [0.0, -2.0]).unwrap();
        b.angular_momentum = [0.0, 0.0, 0.3 * b.inertia[2][2]];
        let dt = 0.01;
        for _ in 0..100 {
            b.kick(0.5 * dt);
            b.drift(dt);
            b.kick(0.5 * dt);
        }
        // y = -g t^2 / 2 and theta = omega t at t = 1, exact for the Verlet step.
        assert!((b.center[1] - 0.5 + 1.0).abs() < 1e-12, "{:?}", b.center);
        assert!((b.velocity[1] + 2.0).abs() < 1e-12);
        assert!((b.turned()[2] - 0.3).abs() < 1e-12, "{:?}", b.turned());
        // A point on the body moves with v = V + omega x r.
        let (p, n) = b.place(&[1.0, 0.5], &[1.0, 0.0]);
        let r = [p[0] - b.center[0], p[1] - b.center[1]];
        assert!(
            (r[0] - 0.5 * 0.3f64.cos()).abs() < 1e-12 && (r[1] - 0.5 * 0.3f64.sin()).abs() < 1e-12
        );
        assert!((n[0] - 0.3f64.cos()).abs() < 1e-12);
        let v = b.velocity_at(&p);
        assert!((v[0] + 0.3 * r[1]).abs() < 1e-12 && (v[1] + 2.0 - 0.3 * r[0]).abs() < 1e-12);
        let a = b.acceleration_at(&p);
        assert!((a[0] + 0.09 * r[0]).abs() < 1e-12 && (a[1] + 2.0 + 0.09 * r[1]).abs() < 1e-12);
    }

    #[test]
    fn a_3d_body_keeps_its_angular_momentum_and_energy_in_free_rotation() {
        let mut x = Vec::new();
        for i in 0..6 {
            for j in 0..3 {
                for k in 0..2 {
                    x.push([i as f64 * 0.1, j as f64 * 0.1, k as f64 * 0.1]);
                }
            }
        }
        let mut b = RigidBody::at_rest(0, &x, 1000.0, 0.1, [0.0; 3]).unwrap();
        b.angular_momentum = [0.01, 0.2, 0.05];
        let energy = |b: &RigidBody<3>| {
            let w = b.angular_velocity();
            0.5 * (0..3).map(|k| w[k] * b.angular_momentum[k]).sum::<f64>()
        };
        let e0 = energy(&b);
        for _ in 0..2000 {
            b.kick(0.0005);
            b.drift(0.001);
            b.kick(0.0005);
        }
        assert_eq!(b.angular_momentum, [0.01, 0.2, 0.05]);
        assert!(((energy(&b) - e0) / e0).abs() < 2e-3, "{} {e0}", energy(&b));
        let r = &b.rotation;
        let orthogonal = mul(
            r,
            &std::array::from_fn(|i| std::array::from_fn(|j| r[j][i])),
        );
        for (i, row) in orthogonal.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        let mut restored = b.clone();
        restored.restore(
            &RigidBody::<3>::at_rest(0, &x, 1.0, 0.1, [0.0; 3])
                .unwrap()
                .state(),
        );
        restored.restore(&b.state());
        assert_eq!(restored, b);
    }
}
