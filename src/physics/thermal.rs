//! Heat in a flow (issue 15; docs/equations.md §6). A fluid whose
//! material gives `conductivity` carries a temperature with its particles (Lagrangian: no
//! advection term), and so do the solid bodies in the flow, which are its walls too
//! (conjugate heat transfer). Both conduct by seed Eq. 3 in Cleary & Monaghan 1999's form over
//! the moving particles,
//!
//!   rho_i c_i dT_i/dt = sum_j V_j 2 k_ij (T_i - T_j) F_ij + Q_i,   F_ij = r dW/dr / (r^2 + eta^2),
//!
//! k_ij = 2 k_i k_j / (k_i + k_j) the harmonic mean, exact for the flux through an interface
//! where k jumps (k_ij = k_i within a material). Walls at a temperature or a heat flux are
//! included at the temperatures `set_wall_temperatures` gives them (with k_ij = k_i),
//! insulated walls left out: no pair crosses them, so no heat does, and as the pair fluxes
//! V_i V_j 2 k_ij (T_i - T_j) F_ij between carriers are equal and opposite, an insulated box
//! keeps its heat, sum m c T over the fluid and rho c V T over the solids, to round-off (the
//! kernel's missing part acts as the zero flux). A solid's particles are the fluid's wall
//! particles, whose mass and density are the flow's: the heat takes the solid's own density
//! and its rest volume dx^D instead. With `thermal_expansion` the fluid is Boussinesq: it
//! feels -beta (T - T_ref) g in place of g, and its pressure is the deviation from
//! hydrostatic (`add_buoyancy`). The temperature is advanced explicitly, T' = T + dt dT/dt,
//! with the rates of the step's start.

use rayon::prelude::*;

use crate::base::vector::Vector;
use crate::case::{BodyKind, Case, Material, Thermal};
use crate::kernel::SmoothingKernel;
use crate::store::neighbors::NeighborList;
use crate::store::particles::Particles;

/// What a body's material gives a carrier of heat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Carrier {
    pub conductivity: f64,
    pub specific_heat: f64,
    /// Q, W/m^3.
    pub heat_source: f64,
    /// A solid's density and its particles' rest volume dx^D (module doc); none for the
    /// fluid, whose particles' own m and rho are its.
    pub solid: Option<(f64, f64)>,
}

/// How a body's particles take part in the heat of a flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeatRole {
    /// A fluid, or a solid in the flow: its particles carry a temperature.
    Carries(Carrier),
    /// A wall at a temperature or a heat flux: its particles' temperatures follow the mirror
    /// rules.
    Ghost,
    /// An insulated wall: left out.
    Insulated,
}

/// What the heat of a flow needs of its bodies and the case.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalFlow<const D: usize> {
    /// Per body (`Particles::body`).
    pub roles: Vec<HeatRole>,
    pub thermal_expansion: f64,
    pub reference_temperature: f64,
    /// g of the buoyancy (zero unless the fluid is Boussinesq).
    pub gravity: Vector<D>,
}

impl<const D: usize> ThermalFlow<D> {
    /// The case's, if its fluid carries a temperature.
    pub fn of(case: &Case) -> Option<Self> {
        if !case.thermal_flow() {
            return None;
        }
        let volume = case.dx.powi(D as i32);
        let carrier = |m: &Material, solid: bool| Carrier {
            conductivity: m.conductivity,
            specific_heat: m.specific_heat,
            heat_source: m.heat_source,
            solid: solid.then_some((m.density, volume)),
        };
        let roles = case
            .bodies
            .iter()
            .map(|b| match (b.kind, b.wall.as_ref().map(|w| w.thermal)) {
                (BodyKind::Fluid, _) => HeatRole::Carries(carrier(&b.material, false)),
                (BodyKind::Solid, _) => HeatRole::Carries(carrier(&b.material, true)),
                (_, Some(Thermal::Temperature(_) | Thermal::HeatFlux(_))) => HeatRole::Ghost,
                _ => HeatRole::Insulated,
            })
            .collect();
        let m: &Material = &case.material;
        Some(ThermalFlow {
            roles,
            thermal_expansion: m.thermal_expansion,
            reference_temperature: m.reference_temperature,
            gravity: std::array::from_fn(|k| {
                if case.boussinesq {
                    case.gravity[k]
                } else {
                    0.0
                }
            }),
        })
    }
}

/// dT_i/dt of every particle into `rates` (module doc): 0 for those that carry no temperature.
pub fn temperature_rates<const D: usize>(
    thermal: &ThermalFlow<D>,
    particles: &Particles<D>,
    lists: &NeighborList<D>,
    kernel: &SmoothingKernel,
    rates: &mut [f64],
) {
    let eta2 = super::eta2(kernel.h);
    let (x, m, rho, t, body) = (
        &particles.x,
        &particles.mass,
        &particles.rho,
        &particles.temperature,
        &particles.body,
    );
    let roles = &thermal.roles;
    rates.par_iter_mut().enumerate().for_each(|(i, rate)| {
        let HeatRole::Carries(own) = roles[body[i] as usize] else {
            *rate = 0.0;
            return;
        };
        let k_i = own.conductivity;
        let mut sum = 0.0;
        lists.for_each_neighbor(x, i, |j, _, r2| {
            // k_ij / k_i and V_j
            let (ratio, volume) = match &roles[body[j] as usize] {
                HeatRole::Insulated => return,
                HeatRole::Ghost => (1.0, m[j] / rho[j]),
                HeatRole::Carries(other) => (
                    if other.conductivity == k_i {
                        1.0
                    } else {
                        2.0 * other.conductivity / (k_i + other.conductivity)
                    },
                    other.solid.map_or(m[j] / rho[j], |(_, v)| v),
                ),
            };
            let r = r2.sqrt();
            let f_ij = r * kernel.dw_dr(r) / (r2 + eta2);
            sum += volume * (t[i] - t[j]) * f_ij * ratio;
        });
        let density = own.solid.map_or(rho[i], |(density, _)| density);
        *rate = (2.0 * k_i * sum + own.heat_source) / (density * own.specific_heat);
    });
}

/// Boussinesq: a_i += -beta (T_i - T_ref) g (the fluid's own weight is the hydrostatic part,
/// removed with gravity from the body force).
pub fn add_buoyancy<const D: usize>(
    thermal: &ThermalFlow<D>,
    temperature: &[f64],
    acceleration: &mut [Vector<D>],
) {
    let (beta, t_ref, g) = (
        thermal.thermal_expansion,
        thermal.reference_temperature,
        thermal.gravity,
    );
    acceleration
        .par_iter_mut()
        .zip(temperature)
        .for_each(|(a, &t)| {
            for k in 0..D {
                a[k] -= beta * (t - t_ref) * g[k];
            }
        });
}
