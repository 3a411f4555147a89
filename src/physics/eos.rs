//! Equations of state for the weakly compressible fluid.

use crate::case::EquationOfState;

/// p(rho) and its inverse for reference density rho0 and sound speed c0.
#[derive(Debug, Clone, Copy)]
pub struct Eos {
    pub kind: EquationOfState,
    pub rho0: f64,
    pub c0: f64,
}

impl Eos {
    /// The equation of state of a material.
    pub fn of(m: &crate::case::Material) -> Eos {
        Eos {
            kind: m.equation_of_state,
            rho0: m.density,
            c0: m.sound_speed,
        }
    }

    /// Tait's exponent gamma.
    const GAMMA: f64 = 7.0;

    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        match self.kind {
            // Morris 1997: p = c0^2 (rho - rho0)
            EquationOfState::Linear => self.c0 * self.c0 * (rho - self.rho0),
            // Tait (Monaghan 1994): p = rho0 c0^2 / gamma ((rho / rho0)^gamma - 1)
            EquationOfState::Tait => {
                self.rho0 * self.c0 * self.c0 / Self::GAMMA
                    * ((rho / self.rho0).powi(Self::GAMMA as i32) - 1.0)
            }
        }
    }

    /// c^2 = dp/drho at density rho: c0^2 (linear), c0^2 (rho / rho0)^(gamma - 1) (Tait).
    #[inline(always)]
    pub fn sound_speed_squared(&self, rho: f64) -> f64 {
        match self.kind {
            EquationOfState::Linear => self.c0 * self.c0,
            EquationOfState::Tait => {
                self.c0 * self.c0 * (rho / self.rho0).powi(Self::GAMMA as i32 - 1)
            }
        }
    }

    /// The density at which the equation gives pressure p.
    #[inline(always)]
    pub fn density(&self, p: f64) -> f64 {
        match self.kind {
            EquationOfState::Linear => self.rho0 + p / (self.c0 * self.c0),
            EquationOfState::Tait => {
                let base = 1.0 + Self::GAMMA * p / (self.rho0 * self.c0 * self.c0);
                self.rho0 * base.max(0.0).powf(1.0 / Self::GAMMA)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_inverts_pressure() {
        for kind in [EquationOfState::Linear, EquationOfState::Tait] {
            let eos = Eos {
                kind,
                rho0: 1000.0,
                c0: 12.0,
            };
            assert_eq!(eos.pressure(1000.0), 0.0);
            for rho in [990.0, 1000.0, 1013.0] {
                let back = eos.density(eos.pressure(rho));
                assert!((back - rho).abs() < 1e-9, "{kind:?}: {rho} -> {back}");
            }
            // the sound speed is c0 at rho0: dp/drho = c0^2
            let d = (eos.pressure(1000.001) - eos.pressure(999.999)) / 0.002;
            assert!((d / 144.0 - 1.0).abs() < 1e-6);
            // and dp/drho elsewhere
            let d = (eos.pressure(1030.001) - eos.pressure(1029.999)) / 0.002;
            assert!((d / eos.sound_speed_squared(1030.0) - 1.0).abs() < 1e-6);
        }
    }
}
