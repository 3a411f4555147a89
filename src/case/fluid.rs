//! A fluid's numerical choices whose defaults follow the physics: the disorder remedy, how
//! the density is found and what sets the pressure (docs/case-format.md).

use super::schema::{self, Physics};
use super::values::{non_negative, positive};
use super::{Density, Disorder, Material, Pressure};
use crate::base::error::{Error, Result};

/// `particles.shifting`, `particles.transport_velocity` and `particles.background_pressure`:
/// at most one remedy; by default the transport velocity for an `enclosed` flow (a fluid of
/// bodies without gravity: docs/case-format.md has the rule), none otherwise. Returns the
/// remedy and the pressure gradient's background pressure: p_b goes to the transport velocity
/// when it is on, else to the pressure gradient (0 unless given).
pub fn check_disorder(
    p: &schema::RawParticles,
    material: &Material,
    free_surface: bool,
    enclosed: bool,
) -> Result<(Disorder, f64)> {
    if let Some(a) = p.shifting {
        non_negative("particles.shifting", a)?;
    }
    if let Some(pb) = p.background_pressure {
        positive("particles.background_pressure", pb)?;
    }
    let shifting = p.shifting.filter(|&a| a > 0.0);
    let transport = p
        .transport_velocity
        .unwrap_or(enclosed && shifting.is_none());
    if transport && shifting.is_some() {
        return Err(Error::input(
            "particles.shifting and particles.transport_velocity both keep the particles ordered: give one",
        ));
    }
    if transport && free_surface {
        return Err(Error::input(
            "particles.transport_velocity = true pulls a free surface inwards (its background pressure acts where the fluid ends): it is for enclosed flows, without forces.gravity",
        ));
    }
    if p.background_pressure.is_some() && free_surface {
        return Err(Error::input(
            "particles.background_pressure pulls a free surface inwards (it acts where the fluid ends): it is for flows without forces.gravity",
        ));
    }
    Ok(if transport {
        let rho0_c0_2 = material.density * material.sound_speed * material.sound_speed;
        let pb = p.background_pressure.unwrap_or(rho0_c0_2);
        (Disorder::TransportVelocity(pb), 0.0)
    } else {
        let disorder = shifting.map_or(Disorder::None, Disorder::Shifting);
        (disorder, p.background_pressure.unwrap_or(0.0))
    })
}

/// `particles.density`: summed with the transport velocity (Adami, Hu & Adams 2013 sum it;
/// continuity is refused with it), by the continuity equation otherwise. A sum counts the
/// neighbours there are, so it is refused under a free surface, where the support is cut.
/// Density diffusion acts on the continuity equation: it is refused with a sum asked for.
pub fn check_density(
    p: &schema::RawParticles,
    disorder: Disorder,
    free_surface: bool,
) -> Result<Density> {
    let transport = matches!(disorder, Disorder::TransportVelocity(_));
    let density = match p.density {
        None if transport => Density::Summation,
        None | Some(schema::RawDensity::Continuity) => Density::Continuity,
        Some(schema::RawDensity::Summation) => Density::Summation,
    };
    if transport && density == Density::Continuity {
        return Err(Error::input(
            "particles.density = \"continuity\": the transport velocity sums the density (Adami, Hu & Adams 2013); give \"summation\" or leave it out",
        ));
    }
    if p.density == Some(schema::RawDensity::Summation) {
        if free_surface {
            return Err(Error::input(
                "particles.density = \"summation\" counts the neighbours, which a free surface cuts off: it is for flows without forces.gravity",
            ));
        }
        if p.density_diffusion.is_some_and(|d| d > 0.0) {
            return Err(Error::input(
                "particles.density_diffusion acts on the continuity equation: particles.density = \"summation\" has none",
            ));
        }
    }
    Ok(density)
}

/// `particles.pressure` and `particles.edac_alpha`. EDAC is built for enclosed and periodic
/// flows: a free surface needs p = 0 where the fluid ends, and the open boundaries set the
/// pressure of their buffers from the equation of state; both are refused, by name.
pub fn check_pressure(
    p: &schema::RawParticles,
    physics: Physics,
    free_surface: bool,
    open: bool,
) -> Result<Pressure> {
    match p.pressure {
        schema::PressureKind::Eos => {
            if p.edac_alpha.is_some() {
                return Err(Error::input(
                    "particles.edac_alpha is EDAC's damping: it needs particles.pressure = \"edac\"",
                ));
            }
            Ok(Pressure::EquationOfState)
        }
        schema::PressureKind::Edac => {
            let alpha = p.edac_alpha.unwrap_or(0.5);
            positive("particles.edac_alpha", alpha)?;
            let refused = if physics != Physics::Fluid {
                Some("a heat case has no fluid pressure")
            } else if free_surface {
                Some("a free surface (forces.gravity) is not built for it yet")
            } else if open {
                Some("open boundaries are not built for it yet")
            } else {
                None
            };
            match refused {
                Some(why) => Err(Error::input(format!(
                    "particles.pressure = \"edac\": {why}"
                ))),
                None => Ok(Pressure::Edac { alpha }),
            }
        }
    }
}
