//! Walls whose particles move (`moves = true`: a piston, a towed plate, a turning paddle):
//! each such wall body moves rigidly, translated by X(t) = int_0^t v(s) ds and turned by
//! theta = omega t about its centre c(t) = c0 + X(t). A wall particle at x0 with normal n0 at
//! t = 0 is at
//!
//!   x(t) = c0 + X(t) + R(omega t) (x0 - c0),   n(t) = R(omega t) n0,
//!
//! R the rotation by the angle |omega| t about omega (2D: about z). X is summed step by step
//! with Simpson's rule, exact for velocities up to cubic in t; it is part of the run's state
//! (`WallMotion::state`), so a restart continues to the bit.
//!
//! A rigid body's particles are walls that move too, placed by the body's own motion
//! (src/structure/rigid.rs): its first half kick and drift when the walls are moved to the end
//! of a step, its second half kick after the fluid's pass there (`kick_rigid`).

use crate::base::vector::{Vector, cross};
use crate::case::{BodyKind, Case};
use crate::setup::fill::Surface;
use crate::structure::RigidBody;

/// The motion of a case's moving walls.
#[derive(Debug, Clone)]
pub struct WallMotion<const D: usize> {
    /// Per body (`Case::bodies`): whether its particles move.
    moves: Vec<bool>,
    /// Per body: X at `time`.
    translation: Vec<[f64; 3]>,
    /// The time X was summed to.
    time: f64,
    /// Each wall particle's position and normal at t = 0.
    rest: Vec<(Vector<D>, Vector<D>)>,
    /// The rigid bodies, in body order.
    pub rigid: Vec<RigidBody<D>>,
    /// Their state at the start of the step in progress, for a refused one.
    last_good: Vec<RigidBody<D>>,
}

impl<const D: usize> WallMotion<D> {
    /// The motion of the wall particles at `x` (at t = 0) with surfaces `surface`, or None
    /// when no wall of the case moves.
    pub fn new(case: &Case, surface: &[Surface<D>], x: &[Vector<D>]) -> Option<Self> {
        let moves: Vec<bool> = case
            .bodies
            .iter()
            .map(|b| b.wall.as_ref().is_some_and(|w| w.moves))
            .collect();
        let g: Vector<D> = std::array::from_fn(|k| case.gravity[k]);
        let rigid: Vec<RigidBody<D>> = (0..case.bodies.len())
            .filter(|&b| case.bodies[b].kind == BodyKind::Rigid)
            .filter_map(|b| {
                let at: Vec<Vector<D>> = surface
                    .iter()
                    .zip(x)
                    .filter(|(s, _)| s.body as usize == b)
                    .map(|(_, x)| *x)
                    .collect();
                let density = case.bodies[b].material.density;
                RigidBody::at_rest(b as u16, &at, density, case.dx, g)
            })
            .collect();
        moves.contains(&true).then(|| WallMotion {
            translation: vec![[0.0; 3]; moves.len()],
            moves,
            time: 0.0,
            rest: x.iter().zip(surface).map(|(x, s)| (*x, s.normal)).collect(),
            last_good: rigid.clone(),
            rigid,
        })
    }

    /// The rigid body of body `b`, if it is one.
    pub fn rigid(&self, b: u16) -> Option<&RigidBody<D>> {
        self.rigid.iter().find(|r| r.body == b)
    }

    /// The rigid bodies' second half kick of a step, with the fluid's force at its end.
    pub fn kick_rigid(&mut self, half: f64) {
        for body in &mut self.rigid {
            body.kick(half);
        }
    }

    /// Puts the rigid bodies back where the refused step started.
    pub fn rollback(&mut self) {
        self.rigid.clone_from(&self.last_good);
    }

    /// Sums X from the last time to `t` (Simpson's rule over the interval).
    pub fn advance_to(&mut self, case: &Case, t: f64) {
        let (t0, dt) = (self.time, t - self.time);
        if dt == 0.0 {
            return;
        }
        // Velocity Verlet's first half kick and drift of the rigid bodies.
        self.last_good.clone_from(&self.rigid);
        for body in &mut self.rigid {
            body.kick(0.5 * dt);
            body.drift(dt);
        }
        for (b, body) in case.bodies.iter().enumerate() {
            let Some(wall) = body
                .wall
                .as_ref()
                .filter(|_| self.moves[b] && body.kind != BodyKind::Rigid)
            else {
                continue;
            };
            for (k, v) in wall.velocity.iter().enumerate() {
                let (a, m, e) = (v.eval(&[t0]), v.eval(&[t0 + 0.5 * dt]), v.eval(&[t]));
                self.translation[b][k] += dt / 6.0 * (a + 4.0 * m + e);
            }
        }
        self.time = t;
    }

    /// Whether body `b`'s particles move.
    pub fn moves(&self, b: u16) -> bool {
        self.moves[b as usize]
    }

    /// X(t) of body b (0 for a body that stays in place).
    pub fn translation(&self, b: u16) -> Vector<D> {
        let x = &self.translation[b as usize];
        std::array::from_fn(|k| x[k])
    }

    /// Where wall particle w of moving body b is now, and its normal.
    pub fn place(&self, case: &Case, w: usize, b: u16) -> (Vector<D>, Vector<D>) {
        if let Some(body) = self.rigid(b) {
            let (x0, n0) = &self.rest[w];
            return body.place(x0, n0);
        }
        let wall = case.bodies[b as usize]
            .wall
            .as_ref()
            .expect("moving bodies are walls");
        let (x0, n0) = &self.rest[w];
        let c0: Vector<D> = std::array::from_fn(|k| wall.center[k]);
        let turn = |r: Vector<D>| rotate(&wall.angular_velocity, self.time, &r);
        let arm = turn(std::array::from_fn(|k| x0[k] - c0[k]));
        let x = std::array::from_fn(|k| c0[k] + self.translation[b as usize][k] + arm[k]);
        (x, turn(*n0))
    }

    /// The motion's state for a checkpoint: the time, X of every body, then each rigid
    /// body's state.
    pub fn state(&self) -> Vec<f64> {
        std::iter::once(self.time)
            .chain(self.translation.iter().flatten().copied())
            .chain(self.rigid.iter().flat_map(|r| r.state()))
            .collect()
    }

    /// Puts a state taken by `state` back; refuses one of another case.
    pub fn restore(&mut self, state: &[f64]) -> Result<(), String> {
        let walls = 1 + 3 * self.translation.len();
        let expected = walls + self.rigid.len() * RigidBody::<D>::STATE_LEN;
        if state.len() != expected {
            return Err(format!(
                "the state holds {} wall motion values; this case's {} bodies ({} rigid) need {expected}",
                state.len(),
                self.translation.len(),
                self.rigid.len(),
            ));
        }
        self.time = state[0];
        for (x, saved) in self
            .translation
            .iter_mut()
            .zip(state[1..walls].chunks_exact(3))
        {
            x.copy_from_slice(saved);
        }
        let saved = state[walls..].chunks_exact(RigidBody::<D>::STATE_LEN);
        for (body, saved) in self.rigid.iter_mut().zip(saved) {
            body.restore(saved);
        }
        self.last_good.clone_from(&self.rigid);
        Ok(())
    }
}

/// r turned by the angle |omega| t about omega (Rodrigues' formula; in 2D omega = (0, 0, w_z)).
fn rotate<const D: usize>(omega: &[f64; 3], t: f64, r: &Vector<D>) -> Vector<D> {
    let rate = (omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]).sqrt();
    if rate == 0.0 {
        return *r;
    }
    let (sin, cos) = (rate * t).sin_cos();
    let axis = omega.map(|w| w / rate);
    let r3 = [r[0], r[1], if D == 3 { r[2] } else { 0.0 }];
    let along = axis[0] * r3[0] + axis[1] * r3[1] + axis[2] * r3[2];
    let across = cross(&axis, &r3);
    // R r = r cos + (a x r) sin + a (a . r)(1 - cos)
    std::array::from_fn(|k| r3[k] * cos + across[k] * sin + axis[k] * along * (1.0 - cos))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_turns_by_the_angle_about_the_axis() {
        // 2D, a quarter turn counter-clockwise.
        let r = rotate(&[0.0, 0.0, 2.0], std::f64::consts::PI / 4.0, &[1.0, 0.0]);
        assert!((r[0]).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-15, "{r:?}");
        // 3D about x by a half turn: y -> -y, the axis component stays.
        let r = rotate(&[1.0, 0.0, 0.0], std::f64::consts::PI, &[0.5, 1.0, 0.0]);
        assert!(
            (r[0] - 0.5).abs() < 1e-15 && (r[1] + 1.0).abs() < 1e-15,
            "{r:?}"
        );
        assert_eq!(rotate(&[0.0; 3], 1.0, &[0.3, 0.4]), [0.3, 0.4]);
    }
}
