//! Heat in a flow (issue 15; DESIGN.md "Heat in a flow"). A fluid whose material gives
//! `conductivity` carries a temperature with its particles (Lagrangian: no advection term) and
//! conducts by seed Eq. 3 in Cleary & Monaghan 1999's form over the moving particles,
//!
//!   rho_i c dT_i/dt = sum_j V_j 2 k (T_i - T_j) F_ij + Q,   F_ij = r dW/dr / (r^2 + eta^2),
//!
//! walls at a temperature or a heat flux included at the temperatures `set_wall_temperatures`
//! gives them, insulated walls left out: no pair crosses them, so no heat does, and as the
//! pair fluxes between fluid particles are equal and opposite, an insulated box keeps its heat
//! sum m c T to round-off (the kernel's missing part acts as the zero flux). With
//! `thermal_expansion` the fluid is Boussinesq: it feels -beta (T - T_ref) g in place of g,
//! and its pressure is the deviation from hydrostatic (`add_buoyancy`). The temperature is
//! advanced explicitly, T' = T + dt dT/dt, with the rates of the step's start.

use rayon::prelude::*;

use crate::body::fill::Surface;
use crate::case::{Case, Material, Thermal};
use crate::kernel::SmoothingKernel;
use crate::neighbors::NeighborList;
use crate::particles::Particles;
use crate::vector::Vector;

/// What the fluid's heat needs of its material and the case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalFlow<const D: usize> {
    pub conductivity: f64,
    pub specific_heat: f64,
    pub heat_source: f64,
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
        let m: &Material = &case.material;
        Some(ThermalFlow {
            conductivity: m.conductivity,
            specific_heat: m.specific_heat,
            heat_source: m.heat_source,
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

/// The wall particles' temperatures from the fluid's, by the rules of heat walls
/// (src/body/wall.rs `mirror_rules`: the linear MLS fit of the fluid at each wall particle's
/// mirror point, then 2 T_w - T_mirror at a wall at T_w, T_mirror + 2 d_b q / k under a heat
/// flux q, T_mirror at an insulated wall). The particles move: the rules are found anew each
/// step.
pub fn set_wall_temperatures<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
    surfaces: &[Surface<D>],
    lists: &NeighborList<D>,
    kernel: &SmoothingKernel,
) {
    let rules = crate::body::wall::mirror_rules(case, particles, surfaces, lists, kernel);
    let n = particles.n_material;
    let (fluid, walls) = particles.temperature.split_at_mut(n);
    walls[..surfaces.len()]
        .par_iter_mut()
        .enumerate()
        .for_each(|(w, t)| *t = rules.temperature(w, fluid));
}

/// Whether each wall particle is of an insulated wall (module doc: it takes no part).
pub fn insulated<const D: usize>(case: &Case, surfaces: &[Surface<D>]) -> Vec<bool> {
    surfaces
        .iter()
        .map(|s| {
            case.bodies[s.body as usize]
                .wall
                .as_ref()
                .is_none_or(|w| w.thermal == Thermal::Insulated)
        })
        .collect()
}

/// dT_i/dt of every fluid particle into `rates` (module doc); `insulated[w]` for wall
/// particle n + w.
pub fn temperature_rates<const D: usize>(
    thermal: &ThermalFlow<D>,
    particles: &Particles<D>,
    insulated: &[bool],
    lists: &NeighborList<D>,
    kernel: &SmoothingKernel,
    rates: &mut [f64],
) {
    let n = particles.n_material;
    let eta2 = super::eta2(kernel.h);
    let (x, m, rho, t) = (
        &particles.x,
        &particles.mass,
        &particles.rho,
        &particles.temperature,
    );
    let scale = 2.0 * thermal.conductivity;
    rates.par_iter_mut().enumerate().for_each(|(i, rate)| {
        let mut sum = 0.0;
        lists.for_each_neighbor(x, i, |j, _, r2| {
            if j >= n && insulated[j - n] {
                return;
            }
            let r = r2.sqrt();
            let f_ij = r * kernel.dw_dr(r) / (r2 + eta2);
            sum += m[j] / rho[j] * (t[i] - t[j]) * f_ij;
        });
        *rate = (scale * sum + thermal.heat_source) / (rho[i] * thermal.specific_heat);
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
