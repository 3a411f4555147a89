//! Weakly compressible viscous flow, seed Eqs. 4-5 in the convention of docs/equations.md §1, §3:
//!
//!   d rho_i/dt = rho_i sum_j V_j v_ij . grad_i W_ij                                    (Eq. 4)
//!   dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij
//!             + sum_j m_j (mu_i + mu_j)/(rho_i rho_j) (r_ij . grad_i W_ij)/(r^2 + eta^2) v_ij + F_i   (Eq. 5)
//!
//! with the viscous term of Morris, Fox & Zhu 1997.

use rayon::prelude::*;

use super::eos::Eos;
pub use super::records::{FluidRecord, WallPlane, WallRecord, pack, pack_fluid, pack_walls};
use super::terms::{
    ArtificialViscosity, BodyForce, ConcentrationGradient, Continuity, DensitySummation, Diffusion,
    EdacPressure, Pair, PairTerm, Particle, PressureGradient, Rates, SignalSpeed,
    TransportVelocity, Viscosity, WallRepulsion,
};
use crate::base::lanes::{F64x4, Real};
use crate::base::vector::Vector;
use crate::case::Scheme;
use crate::kernel::{CubicSpline, Kernel, KernelKind, QuinticSpline, SmoothingKernel, WendlandC2};
use crate::store::neighbors::NeighborList;
use crate::store::particles::Particles;

/// Pressure of every fluid particle from its density.
pub fn update_pressure<const D: usize>(particles: &mut Particles<D>, eos: &Eos) {
    let n = particles.n_material;
    particles.p[..n]
        .par_iter_mut()
        .zip(&particles.rho[..n])
        .for_each(|(p, &rho)| *p = eos.pressure(rho));
}

/// The pair loop of Eqs. 4-5: what it reads besides each particle's record.
///
/// `scheme` selects the viscous Laplacian (src/approx): plain SPH is Morris's term; the
/// corrected schemes normalise it and cancel its first-moment error with the scheme's
/// velocity gradient. The moments are summed in the same pass, since particles move.
/// Continuity and the pressure gradient keep the symmetric SPH forms of Eqs. 4-5 for every
/// scheme: they conserve mass and momentum exactly, which the corrected gradients do not.
///
/// Each particle sums its neighbours four at a time in `F64x4` lanes (src/base/lanes.rs), in list
/// order, and adds the lanes up in one fixed order: the result depends neither on the thread
/// count nor on the machine's vector instructions.
pub struct FluidPairs<'a, const D: usize> {
    /// `pack`'s records of every particle.
    pub records: &'a [FluidRecord<D>],
    /// The wall particles' wall records (record n + w has wall record w).
    pub wall_records: &'a [WallRecord<D>],
    pub neighbors: &'a NeighborList<D>,
    pub kernel: &'a SmoothingKernel,
    pub dynamic_viscosity: f64,
    pub body_force: Vector<D>,
    pub scheme: Scheme,
    /// The density diffusion added to the continuity equation.
    pub diffusion: Diffusion<'a, D>,
    /// alpha c0 h of Monaghan 1992's artificial viscosity (0: none).
    pub artificial_viscosity: f64,
    /// Monaghan 1994's repulsive wall force (`WallRepulsion::NONE`: none), in the
    /// free-surface set of terms.
    pub wall_repulsion: WallRepulsion,
    /// Measure the pair speed of Monaghan & Kos's adaptive step (`SignalSpeed`).
    pub pair_speed: bool,
    /// What keeps the particles ordered, summed in the momentum pass.
    pub remedy: Remedy<'a, D>,
}

/// What the EDAC pass gives a fluid particle (`EdacPressure`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureRates<const D: usize> {
    /// dp_i/dt
    pub rate: f64,
    /// p~_i, the neighbours' mean pressure
    pub mean: f64,
    /// G_i, the symmetric gradient of a uniform unit pressure
    pub unit_gradient: Vector<D>,
}

impl<const D: usize> PressureRates<D> {
    pub const ZERO: Self = PressureRates {
        rate: 0.0,
        mean: 0.0,
        unit_gradient: [0.0; D],
    };
}

/// The momentum pass's part of a disorder remedy (`particles.shifting`,
/// `particles.transport_velocity`).
pub enum Remedy<'a, const D: usize> {
    None,
    /// Particle shifting: the concentration gradient (`ConcentrationGradient`), 1 / W(dx).
    Shifting {
        inverse_w_dx: f64,
    },
    /// The transport velocity's background pressure and stress (`TransportVelocity`).
    TransportVelocity(TransportVelocity<'a, D>),
}

/// The momentum pass's terms for the case's kernel shape and scheme, handed to `$pass` as
/// (shape, terms): the free-surface terms (artificial viscosity, the adaptive step's pair
/// speed, the walls' repulsion) come as one set, without the laminar viscosity where mu = 0.
macro_rules! momentum_terms {
    ($pairs:expr, $n:expr, $pass:ident) => {{
        macro_rules! with_terms {
            ($shape:expr, $scheme:expr) => {{
                let viscosity = $pairs.viscosity::<_, { $scheme as u8 }>($shape, $n);
                let body_force = BodyForce($pairs.body_force);
                if $pairs.artificial_viscosity != 0.0
                    || $pairs.pair_speed
                    || $pairs.wall_repulsion.is_on()
                {
                    let artificial = ArtificialViscosity {
                        coefficient: $pairs.artificial_viscosity,
                        fluid_records: $n,
                    };
                    let speed = SignalSpeed($pairs.kernel.h);
                    // the pressure and the walls' push on the particles that come too close
                    let normal = (PressureGradient, $pairs.wall_repulsion);
                    if $pairs.dynamic_viscosity == 0.0 {
                        $pass!($shape, (normal, artificial, speed, body_force))
                    } else {
                        $pass!($shape, (normal, viscosity, artificial, speed, body_force))
                    }
                } else {
                    $pass!($shape, (PressureGradient, viscosity, body_force))
                }
            }};
        }
        macro_rules! for_scheme {
            ($shape:expr) => {
                match $pairs.scheme {
                    Scheme::Sph => with_terms!($shape, Scheme::Sph),
                    Scheme::Cspm => with_terms!($shape, Scheme::Cspm),
                    Scheme::Dfpm => with_terms!($shape, Scheme::Dfpm),
                    Scheme::Fpm => with_terms!($shape, Scheme::Fpm),
                }
            };
        }
        match $pairs.kernel.kind {
            KernelKind::Cubic => for_scheme!(CubicSpline),
            KernelKind::Quintic => for_scheme!(QuinticSpline),
            KernelKind::WendlandC2 => for_scheme!(WendlandC2),
        }
    }};
}

impl<const D: usize> FluidPairs<'_, D> {
    /// d rho/dt of every fluid particle (the first `drhodt.len()` records): the continuity
    /// equation (Eq. 4) and the density diffusion, the first pass of a step.
    pub fn density_rates(&self, drhodt: &mut [f64]) {
        drhodt.par_iter_mut().enumerate().for_each(|(i, drhodt_i)| {
            *drhodt_i = self.density_rate_for(i);
        });
    }

    /// rho of every fluid particle (the first `rho.len()` records) by summation, the first
    /// pass of a step under the transport velocity (`DensitySummation`), for particles filled
    /// on the lattice of spacing `dx`.
    pub fn summed_densities(&self, rho: &mut [f64], dx: f64) {
        let inverse = 1.0 / self.kernel.lattice_sum(dx);
        rho.par_iter_mut().enumerate().for_each(|(i, rho_i)| {
            *rho_i = match self.kernel.kind {
                KernelKind::Cubic => self.summed_density(i, CubicSpline, inverse),
                KernelKind::Quintic => self.summed_density(i, QuinticSpline, inverse),
                KernelKind::WendlandC2 => self.summed_density(i, WendlandC2, inverse),
            };
        });
    }

    #[inline(always)]
    fn summed_density<K: Kernel>(&self, i: usize, shape: K, inverse_lattice_sum: f64) -> f64 {
        let term = DensitySummation {
            kernel: self.kernel,
            shape,
            inverse_lattice_sum,
        };
        self.particle_rates(i, &term.shape, &term).summed_density
    }

    /// EDAC's dp/dt, mean pressure and unit-pressure gradient of every fluid particle (the
    /// first `out.len()` records), a pass of its own after the density's.
    pub fn pressure_rates(&self, edac: &EdacPressure, out: &mut [PressureRates<D>]) {
        out.par_iter_mut().enumerate().for_each(|(i, out_i)| {
            let rates = match self.kernel.kind {
                KernelKind::Cubic => self.particle_rates(i, &CubicSpline, edac),
                KernelKind::Quintic => self.particle_rates(i, &QuinticSpline, edac),
                KernelKind::WendlandC2 => self.particle_rates(i, &WendlandC2, edac),
            };
            *out_i = PressureRates {
                rate: rates.pressure_rate,
                mean: rates.mean_pressure,
                unit_gradient: rates.unit_pressure_gradient,
            };
        });
    }

    /// dv/dt of every fluid particle (the first `dvdt.len()` records), the momentum equation
    /// (Eq. 5 with the artificial viscosity), the second pass of a step; `fell_back[i]`
    /// reports an FPM particle that fell back to the decoupled gradient. Returns the largest
    /// pair speed (`Rates::pair_speed`; 0 unless `pair_speed`). With a `remedy`, its vector
    /// goes to `remedy_out` (as long as `dvdt`): the concentration gradient for shifting, the
    /// transport velocity's acceleration a~.
    pub fn accelerations(
        &self,
        dvdt: &mut [Vector<D>],
        fell_back: &mut [bool],
        remedy_out: &mut [Vector<D>],
    ) -> f64 {
        let n = dvdt.len();
        let rates = |i: usize, dvdt_i: &mut Vector<D>, fell_back_i: &mut bool| {
            let rates = self.acceleration_for(i, n);
            (*dvdt_i, *fell_back_i) = (rates.acceleration, rates.fell_back);
            rates
        };
        match self.remedy {
            Remedy::None => dvdt
                .par_iter_mut()
                .zip(fell_back.par_iter_mut())
                .enumerate()
                .map(|(i, (dvdt_i, fell_back_i))| rates(i, dvdt_i, fell_back_i).pair_speed)
                .reduce(|| 0.0, f64::max),
            _ => dvdt
                .par_iter_mut()
                .zip(fell_back.par_iter_mut())
                .zip(remedy_out[..n].par_iter_mut())
                .enumerate()
                .map(|(i, ((dvdt_i, fell_back_i), out))| {
                    let rates = rates(i, dvdt_i, fell_back_i);
                    *out = match self.remedy {
                        Remedy::Shifting { .. } => rates.concentration_gradient,
                        _ => rates.transport_acceleration,
                    };
                    rates.pair_speed
                })
                .reduce(|| 0.0, f64::max),
        }
    }

    /// d rho/dt and dv/dt of every fluid particle (the first `dvdt.len()` records) in one
    /// pass, the continuity equation summed beside the momentum equation's terms: the
    /// kick-drift-kick step's (no density diffusion, no remedy). Returns the largest pair speed.
    pub fn rates(&self, drhodt: &mut [f64], dvdt: &mut [Vector<D>], fell_back: &mut [bool]) -> f64 {
        debug_assert!(matches!(
            (&self.remedy, &self.diffusion),
            (Remedy::None, Diffusion::None)
        ));
        let n = dvdt.len();
        drhodt
            .par_iter_mut()
            .zip(dvdt.par_iter_mut())
            .zip(fell_back.par_iter_mut())
            .enumerate()
            .map(|(i, ((drhodt_i, dvdt_i), fell_back_i))| {
                let rates = self.rates_for(i, n);
                (*drhodt_i, *dvdt_i, *fell_back_i) =
                    (rates.density_rate, rates.acceleration, rates.fell_back);
                rates.pair_speed
            })
            .reduce(|| 0.0, f64::max)
    }

    /// The continuity pass compiled for each kernel shape and density diffusion.
    #[inline(always)]
    fn density_rate_for(&self, i: usize) -> f64 {
        macro_rules! with_diffusion {
            ($shape:expr) => {
                match &self.diffusion {
                    Diffusion::None => self.particle_rates(i, &$shape, &Continuity),
                    Diffusion::Molteni(d) => self.particle_rates(i, &$shape, &(Continuity, d)),
                    Diffusion::Fourtakas(d) => self.particle_rates(i, &$shape, &(Continuity, d)),
                    Diffusion::Antuono(d) => self.particle_rates(i, &$shape, &(Continuity, d)),
                }
            };
        }
        let rates = match self.kernel.kind {
            KernelKind::Cubic => with_diffusion!(CubicSpline),
            KernelKind::Quintic => with_diffusion!(QuinticSpline),
            KernelKind::WendlandC2 => with_diffusion!(WendlandC2),
        };
        rates.density_rate
    }

    /// The momentum pass compiled for each kernel shape, scheme, set of terms (src/physics/terms)
    /// and remedy, so that the pair loop does not branch on them and holds only the sums its
    /// terms need; the first `n` records are the fluid's.
    #[inline(always)]
    fn acceleration_for(&self, i: usize, n: usize) -> Rates<D> {
        macro_rules! with_remedy {
            ($shape:expr, $terms:expr) => {
                match &self.remedy {
                    Remedy::None => self.particle_rates(i, &$shape, &$terms),
                    Remedy::Shifting { inverse_w_dx } => {
                        let concentration = ConcentrationGradient {
                            kernel: self.kernel,
                            shape: $shape,
                            inverse_w_dx: *inverse_w_dx,
                        };
                        self.particle_rates(i, &$shape, &($terms, concentration))
                    }
                    Remedy::TransportVelocity(transport) => {
                        self.particle_rates(i, &$shape, &($terms, transport))
                    }
                }
            };
        }
        momentum_terms!(self, n, with_remedy)
    }

    /// The continuity and momentum passes as one (`rates`), compiled as `acceleration_for`.
    #[inline(always)]
    fn rates_for(&self, i: usize, n: usize) -> Rates<D> {
        macro_rules! with_continuity {
            ($shape:expr, $terms:expr) => {
                self.particle_rates(i, &$shape, &(Continuity, $terms))
            };
        }
        momentum_terms!(self, n, with_continuity)
    }

    /// The pair viscosity of scheme `S` for kernel `shape`, the first `n` records the fluid's.
    #[inline(always)]
    fn viscosity<K: Kernel, const S: u8>(&self, shape: K, n: usize) -> Viscosity<'_, K, D, S> {
        Viscosity {
            dynamic_viscosity: self.dynamic_viscosity,
            kernel: self.kernel,
            shape,
            wall_records: self.wall_records,
            fluid_records: n,
            periodic: self.neighbors.periodic(),
        }
    }

    /// The part of dv_i/dt of fluid particle i that its neighbours j with `of(j)` give it
    /// through the pressure gradient, the pair viscosity and the walls' repulsion: what fluid
    /// and wall particles exchange, so that minus m_i times it is the force of i on them
    /// (a rigid body's, src/solver/). The plain scheme only (its pair forces do not
    /// depend on the other neighbours; the corrected schemes' do). The first `n` records are
    /// the fluid's.
    pub fn acceleration_from(&self, i: usize, n: usize, of: &impl Fn(usize) -> bool) -> Vector<D> {
        debug_assert_eq!(self.scheme, Scheme::Sph);
        macro_rules! exchanged {
            ($shape:expr) => {{
                let viscosity = self.viscosity::<_, { Scheme::Sph as u8 }>($shape, n);
                let terms = (PressureGradient, viscosity, self.wall_repulsion);
                self.particle_rates_from(i, &$shape, &terms, of)
            }};
        }
        let rates = match self.kernel.kind {
            KernelKind::Cubic => exchanged!(CubicSpline),
            KernelKind::Quintic => exchanged!(QuinticSpline),
            KernelKind::WendlandC2 => exchanged!(WendlandC2),
        };
        rates.acceleration
    }

    /// `particle_rates` over the neighbours j with `of(j)` alone: the others' lanes are put
    /// beyond the support, where every term gives exactly 0.
    fn particle_rates_from<K: Kernel, T: PairTerm<D>>(
        &self,
        i: usize,
        shape: &K,
        terms: &T,
        of: &impl Fn(usize) -> bool,
    ) -> Rates<D> {
        let me = Particle::of(i, &self.records[i]);
        let eta2 = F64x4::splat(super::eta2(self.kernel.h));
        let mut sums = terms.start(&me);
        for (j, other, mut rij) in self.neighbors.lanes(self.records, |r| &r.x, i) {
            let keep = j.map(of);
            if !keep.contains(&true) {
                continue;
            }
            let first = rij[0].to_array();
            rij[0] = F64x4::from_fn(|l| {
                if keep[l] {
                    first[l]
                } else {
                    crate::store::neighbors::FAR
                }
            });
            let pair = Pair::new(j, other, rij, &me, self.kernel, shape, eta2);
            terms.add(&mut sums, &me, &pair);
        }
        let mut rates = Rates::zero();
        terms.finish(sums, &me, &mut rates);
        rates
    }

    /// Eqs. 4-5 at fluid particle i: `terms` summed over its neighbours, four at a time in
    /// lanes, in list order, for kernel `shape`.
    #[inline(always)]
    fn particle_rates<K: Kernel, T: PairTerm<D>>(
        &self,
        i: usize,
        shape: &K,
        terms: &T,
    ) -> Rates<D> {
        let me = Particle::of(i, &self.records[i]);
        let eta2 = F64x4::splat(super::eta2(self.kernel.h));
        let mut sums = terms.start(&me);
        for (j, other, rij) in self.neighbors.lanes(self.records, |r| &r.x, i) {
            let pair = Pair::new(j, other, rij, &me, self.kernel, shape, eta2);
            terms.add(&mut sums, &me, &pair);
        }
        let mut rates = Rates::zero();
        terms.finish(sums, &me, &mut rates);
        rates
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::bundled::Bundled;
    use crate::base::rng::SplitMix64;
    use crate::base::vector::dot;
    use crate::boundary::wall::{SurfaceWalls, pack_surface_walls};
    use crate::case::{Case, Override, WallVelocity};
    use crate::physics::approx::{Correction, Moments};
    use crate::physics::terms::{DensityDiffusion, HydrostaticDensityDiffusion, TransportVelocity};
    use crate::setup::box_walls::WallParticle;
    use crate::setup::fill;
    use crate::setup::lattice;
    use crate::store::particles::Kind;

    /// The wall particles of a fixture: the box walls of a v1 case or walls of any shape.
    #[allow(clippy::large_enum_variant)] // a test fixture, built once
    enum Walls<const D: usize> {
        Box(Vec<WallParticle<D>>),
        Surfaces(SurfaceWalls<D>),
    }

    impl<const D: usize> Walls<D> {
        /// The velocity the viscous term sees wall particle w at, at `x_b`, for fluid particle
        /// i with velocity `vi` at r_ij = `rij` (nearest image) from it, from each rule's
        /// definition.
        fn viscous_velocity(
            &self,
            w: usize,
            x_b: &Vector<D>,
            rij: &Vector<D>,
            vi: &Vector<D>,
        ) -> Vector<D> {
            let walls = match self {
                Walls::Box(walls) => {
                    let xi = std::array::from_fn(|k| x_b[k] + rij[k]);
                    return walls[w].fictitious_velocity(&xi, vi);
                }
                Walls::Surfaces(walls) => walls,
            };
            let (v_s, u) = (walls.surface_velocity[w], walls.fluid_velocity[w]);
            if walls.slip[w] {
                return u;
            }
            match walls.model {
                WallVelocity::Mirror | WallVelocity::Adami => {
                    std::array::from_fn(|k| 2.0 * v_s[k] - u[k])
                }
                WallVelocity::Morris => {
                    // Morris, Fox & Zhu 1997: v_b = v_w - (d_b / d_f) (v_i - v_w), d_b / d_f
                    // capped at 1.5, d_f the distance of x_i (its image nearest b) to the
                    // tangent plane at b's surface point s_b.
                    let s = &walls.surface[w];
                    let s_b = s.surface_point(x_b);
                    let xi: Vector<D> = std::array::from_fn(|k| x_b[k] + rij[k]);
                    let d_f = dot(&s.normal, &std::array::from_fn(|k| s_b[k] - xi[k]));
                    let ratio = if d_f > 0.0 {
                        (s.depth / d_f).min(1.5)
                    } else {
                        1.5
                    };
                    std::array::from_fn(|k| v_s[k] - ratio * (vi[k] - v_s[k]))
                }
            }
        }
    }

    /// Eqs. 4-5 at fluid particle i, one neighbour at a time, as written in the module header,
    /// with the scheme's viscous correction (src/approx) built from moments summed here from
    /// their definitions in `Moments`: the reference the lane loop is checked against.
    /// Returns (dv_i/dt, d rho_i/dt, whether FPM fell back).
    #[allow(clippy::too_many_arguments)]
    fn reference_rates<const D: usize>(
        i: usize,
        p: &Particles<D>,
        walls: &Walls<D>,
        neighbors: &NeighborList<D>,
        kernel: &SmoothingKernel,
        mu: f64,
        body_force: &Vector<D>,
        scheme: Scheme,
        density_diffusion: f64,
        free: Option<&FreeSurfaceTerms<D>>,
    ) -> (Vector<D>, f64, bool, f64) {
        let n = p.n_material;
        let mut artificial = [0.0; D];
        let mut pair_speed: f64 = 0.0;
        let (vi, rhoi) = (p.v[i], p.rho[i]);
        let eta2 = super::super::eta2(kernel.h);
        let (mut divergence, mut pressure, mut laplacian) = (0.0, [0.0; D], [0.0; D]);
        // Molteni & Colagrossi 2009: delta h c0 sum_j 2 (rho_j - rho_i) (r_ji . grad_i W_ij)
        // / (r^2 + eta^2) V_j, as written there.
        let mut diffusion = 0.0;
        let mut m = Moments::<D>::zero();
        // FPM's m0 = sum_j V_j W_ij runs over i itself too (r_ii = 0 adds nothing elsewhere).
        m.shepard = p.mass[i] / rhoi * kernel.w(0.0);
        // s0 = sum_j V_j (v_j - v_i) W_ij and s1 = sum_j V_j (v_j - v_i) grad_i W_ij, per
        // velocity component, v_j the fictitious velocity for a wall particle.
        let mut s0 = [0.0; D];
        let mut s1 = [[0.0; D]; D];
        neighbors.for_each_neighbor(&p.x, i, |j, rij, r2| {
            let r = r2.sqrt();
            let (w, dw) = (kernel.w(r), kernel.dw_dr(r));
            let grad: Vector<D> = std::array::from_fn(|k| rij[k] * dw / r);
            let vj = p.mass[j] / p.rho[j];
            let v_viscous = if j < n {
                p.v[j]
            } else {
                walls.viscous_velocity(j - n, &p.x[j], &rij, &vi)
            };
            let vij: Vector<D> = std::array::from_fn(|k| vi[k] - p.v[j][k]);
            divergence += vj * dot(&vij, &grad);
            let rji: Vector<D> = std::array::from_fn(|k| -rij[k]);
            match free {
                None => diffusion += 2.0 * (p.rho[j] - rhoi) * dot(&rji, &grad) / (r2 + eta2) * vj,
                Some(f) => {
                    // Fourtakas et al. 2019 over fluid pairs, rho_ji^H = rho_i |g| (z_i - z_j)
                    // / c_i^2, z = -g . x / |g|
                    if j < n {
                        let g_norm = crate::base::vector::norm(&f.gravity);
                        let z = |x: &Vector<D>| -dot(&f.gravity, x) / g_norm;
                        let zi_minus_zj = z(&rij);
                        let hydrostatic =
                            rhoi * g_norm * zi_minus_zj / f.eos.sound_speed_squared(rhoi);
                        diffusion += 2.0 * (p.rho[j] - rhoi - hydrostatic) * dot(&rji, &grad)
                            / (r2 + eta2)
                            * vj;
                    }
                    // Monaghan 1992, over fluid pairs
                    let mu_ij = dot(&vij, &rij) / (r2 + eta2);
                    if mu_ij < 0.0 && j < n {
                        let pi_ij = -f.alpha_c0_h * mu_ij / (0.5 * (rhoi + p.rho[j]));
                        for k in 0..D {
                            artificial[k] -= p.mass[j] * pi_ij * grad[k];
                        }
                    }
                    pair_speed = pair_speed.max((kernel.h * mu_ij).abs());
                }
            }
            let pj = p.p[j] / (p.rho[j] * p.rho[j]);
            let f = r * dw / (r2 + eta2);
            // The moments, r_ji = -r_ij.
            m.shepard += vj * w;
            m.laplacian_norm -= vj * r2 * f / D as f64;
            for a in 0..D {
                m.first[a] -= vj * rij[a] * w;
                m.grad_sum[a] += vj * grad[a];
                m.laplacian_first[a] -= vj * f * rij[a];
                for b in 0..D {
                    m.grad_moment[a][b] -= vj * rij[b] * grad[a];
                }
            }
            for k in 0..D {
                pressure[k] -= p.mass[j] * (p.p[i] / (rhoi * rhoi) + pj) * grad[k];
                laplacian[k] += 2.0 * vj * f * (vi[k] - v_viscous[k]);
                s0[k] += vj * (v_viscous[k] - vi[k]) * w;
                for a in 0..D {
                    s1[k][a] += vj * (v_viscous[k] - vi[k]) * grad[a];
                }
            }
        });
        let correction = Correction::new(scheme, &m);
        let viscous: Vector<D> = std::array::from_fn(|k| {
            if scheme == Scheme::Sph {
                laplacian[k]
            } else {
                let gradient = correction.gradient.apply(s0[k], &s1[k]);
                correction.laplacian(laplacian[k], &gradient)
            }
        });
        (
            std::array::from_fn(|k| {
                pressure[k] + mu / rhoi * viscous[k] + artificial[k] + body_force[k]
            }),
            rhoi * divergence + density_diffusion * diffusion,
            correction.fell_back,
            pair_speed,
        )
    }

    /// The free-surface terms a reference evaluation adds (`reference_rates`).
    struct FreeSurfaceTerms<const D: usize> {
        alpha_c0_h: f64,
        gravity: Vector<D>,
        eos: Eos,
    }

    /// A fixture's particles with disturbed velocities and densities (the fluid's positions
    /// jittered by the case), its walls, lists and records; the walls of any shape in motion
    /// at t = 0.3 with their pressures and mirrored velocities extrapolated.
    fn fixture<const D: usize>(
        case: &Case,
        kernel: &SmoothingKernel,
    ) -> (
        Particles<D>,
        Walls<D>,
        NeighborList<D>,
        Vec<FluidRecord<D>>,
        Vec<WallRecord<D>>,
    ) {
        let mass = case.dx.powi(D as i32);
        let mut p = Particles::<D>::default();
        let mut rng = SplitMix64::new(5);
        let mut push_fluid = |p: &mut Particles<D>, x| {
            p.push(Kind::Fluid, x, mass, 1.0, 0.0);
            let last = p.len() - 1;
            p.v[last] = std::array::from_fn(|_| 1e-5 * rng.symmetric());
            p.rho[last] = 1.0 + 1e-3 * rng.symmetric();
        };
        let pressure = |rho: &f64| 0.01 * (rho - 1.0);
        let (mut records, mut wall_records) = (Vec::new(), Vec::new());
        if case.bodies.is_empty() {
            for x in lattice::material_lattice::<D>(case) {
                push_fluid(&mut p, x);
            }
            let walls = crate::setup::box_walls::push_walls(case, &mut p, mass, 1.0);
            for rho in &mut p.rho[p.n_material..] {
                *rho = 1.0 + 1e-3 * rng.symmetric();
            }
            p.p = p.rho.iter().map(pressure).collect();
            let mut neighbors =
                NeighborList::for_case(case, kernel.support_radius(), 0.1 * case.h, p.len());
            neighbors.build(&p.x, &p.id);
            pack(&p, &walls, &mut records, &mut wall_records);
            return (p, Walls::Box(walls), neighbors, records, wall_records);
        }
        let filled = fill::fill::<D>(case).unwrap();
        let mut jitter = SplitMix64::new(case.seed);
        for (x, _) in filled.material {
            push_fluid(
                &mut p,
                x.map(|xk| xk + case.jitter * case.dx * jitter.symmetric()),
            );
        }
        let mut surfaces = Vec::new();
        for (x, surface) in filled.walls {
            p.push(Kind::Boundary, x, mass, 1.0, 0.0);
            surfaces.push(surface);
        }
        let mut walls = SurfaceWalls::new(case, surfaces, &p.x);
        walls.set_motion(case, &mut p, 0.3);
        p.p = p.rho.iter().map(pressure).collect();
        let mut neighbors =
            NeighborList::for_case(case, kernel.support_radius(), 0.1 * case.h, p.len());
        neighbors.build(&p.x, &p.id);
        let eos = Eos::of(&case.material);
        walls.extrapolate(&mut p, &neighbors, kernel, &eos, &[0.0; D]);
        pack_fluid(&p, 0.0, &mut records);
        pack_surface_walls(&p, &walls, 0.0, &mut records, &mut wall_records);
        (p, Walls::Surfaces(walls), neighbors, records, wall_records)
    }

    /// The lane loop against `reference_rates` on case `text` named `name` (with `sets`), for
    /// every scheme and kernel, with a body force and disturbed positions (jitter 0.1 dx, so
    /// that the off-diagonal moments dfpm and fpm use are not zero), velocities and
    /// densities. The lanes and the reference must also agree on each particle's FPM fallback.
    fn lanes_match_the_reference<const D: usize>(text: &str, name: &str, sets: &[&str]) {
        for free_surface in [false, true] {
            lanes_match_the_reference_with::<D>(text, name, sets, free_surface);
        }
    }

    /// `lanes_match_the_reference`, with Molteni's diffusion, or (`free_surface`) Fourtakas's,
    /// Monaghan's artificial viscosity and the adaptive step's pair speed.
    fn lanes_match_the_reference_with<const D: usize>(
        text: &str,
        name: &str,
        sets: &[&str],
        free_surface: bool,
    ) {
        // Small against the pressure term (about 0.1-1 here) so that it does not set the
        // tolerance's scale, yet 1e7 times the tolerance: a force missed or counted twice fails.
        let body_force: Vector<D> = std::array::from_fn(|k| [1e-4, -2e-4, 3e-5][k]);
        for kernel_kind in KernelKind::ALL {
            for scheme in [Scheme::Sph, Scheme::Cspm, Scheme::Dfpm, Scheme::Fpm] {
                let mut set: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
                set.push(format!("particles.scheme={}", scheme.name()));
                set.push(format!("particles.kernel={}", kernel_kind.name()));
                set.push("particles.jitter=0.1".into());
                let set: Vec<Override> = set.iter().map(|s| Override::parse(s).unwrap()).collect();
                let case = Case::parse(text, name, &set).unwrap();
                let kernel = SmoothingKernel::new(case.kernel, case.h, D);
                let (p, walls, neighbors, records, wall_records) = fixture::<D>(&case, &kernel);
                let n = p.n_material;
                let (mut dvdt, mut drhodt, mut fell_back) =
                    (vec![[0.0; D]; n], vec![0.0; n], vec![false; n]);
                let mu = 1e-6;
                // delta h c0 with delta = 0.1 and c0 = 0.1 (the pressures are c0^2 (rho - 1)):
                // of the size of the divergence term here.
                let density_diffusion = 0.1 * kernel.h * 0.1;
                let eos = Eos {
                    kind: crate::case::EquationOfState::Tait,
                    rho0: 1.0,
                    c0: 0.1,
                };
                // Of the size of the pressure terms.
                let free_terms = FreeSurfaceTerms {
                    alpha_c0_h: 0.1,
                    gravity: std::array::from_fn(|k| [0.3, -1.0, 0.2][k]),
                    eos,
                };
                let free = free_surface.then_some(&free_terms);
                let diffusion = match free {
                    None => Diffusion::Molteni(DensityDiffusion(density_diffusion)),
                    Some(f) => Diffusion::Fourtakas(HydrostaticDensityDiffusion {
                        coefficient: density_diffusion,
                        gravity: f.gravity,
                        eos: f.eos,
                        fluid_records: n,
                    }),
                };
                let pairs = FluidPairs {
                    records: &records,
                    wall_records: &wall_records,
                    neighbors: &neighbors,
                    kernel: &kernel,
                    dynamic_viscosity: mu,
                    body_force,
                    scheme,
                    diffusion,
                    artificial_viscosity: free.map_or(0.0, |f| f.alpha_c0_h),
                    wall_repulsion: WallRepulsion::NONE,
                    pair_speed: free.is_some(),
                    remedy: Remedy::None,
                };
                pairs.density_rates(&mut drhodt);
                let pair_speed = pairs.accelerations(&mut dvdt, &mut fell_back, &mut []);
                let scale_a = dvdt
                    .iter()
                    .flat_map(|a| a.iter().map(|ak| ak.abs()))
                    .fold(0.0, f64::max);
                let scale_rho = drhodt.iter().map(|d| d.abs()).fold(0.0, f64::max);
                assert!(scale_a > 0.0 && scale_rho > 0.0);
                let what = format!(
                    "{name} {D}D {scheme:?} {} (free-surface terms: {free_surface})",
                    kernel_kind.name()
                );
                let mut largest_pair_speed: f64 = 0.0;
                for i in 0..n {
                    let (a, drho, fell, speed) = reference_rates(
                        i,
                        &p,
                        &walls,
                        &neighbors,
                        &kernel,
                        mu,
                        &body_force,
                        scheme,
                        density_diffusion,
                        free,
                    );
                    largest_pair_speed = largest_pair_speed.max(speed);
                    for k in 0..D {
                        assert!(
                            (dvdt[i][k] - a[k]).abs() <= 1e-11 * scale_a,
                            "{what}: particle {i} dv/dt[{k}]: lanes {} reference {}",
                            dvdt[i][k],
                            a[k]
                        );
                    }
                    assert!(
                        (drhodt[i] - drho).abs() <= 1e-11 * scale_rho,
                        "{what}: particle {i} d rho/dt: lanes {} reference {drho}",
                        drhodt[i]
                    );
                    assert_eq!(fell_back[i], fell, "{what}: particle {i} FPM fallback");
                }
                assert!(
                    (pair_speed - largest_pair_speed).abs() <= 1e-12 * largest_pair_speed,
                    "{what}: pair speed: lanes {pair_speed} reference {largest_pair_speed}"
                );
            }
        }
    }

    /// The Couette channel at dx = 5e-5 with its fluid jittered by 0.1 dx, and its kernel.
    fn jittered_couette() -> (Case, SmoothingKernel) {
        let set: Vec<Override> = ["particles.dx=5e-5", "particles.jitter=0.1"]
            .iter()
            .map(|s| Override::parse(s).unwrap())
            .collect();
        let case = Case::parse(Bundled::find("couette").unwrap().text, "couette", &set).unwrap();
        let kernel = SmoothingKernel::new(case.kernel, case.h, 2);
        (case, kernel)
    }

    /// Plain sph with the laminar viscosity only, and `remedy`.
    fn laminar_pairs<'a>(
        records: &'a [FluidRecord<2>],
        wall_records: &'a [WallRecord<2>],
        neighbors: &'a NeighborList<2>,
        kernel: &'a SmoothingKernel,
        remedy: Remedy<'a, 2>,
    ) -> FluidPairs<'a, 2> {
        FluidPairs {
            records,
            wall_records,
            neighbors,
            kernel,
            dynamic_viscosity: 1e-3,
            body_force: [0.0; 2],
            scheme: Scheme::Sph,
            diffusion: Diffusion::None,
            artificial_viscosity: 0.0,
            wall_repulsion: WallRepulsion::NONE,
            pair_speed: false,
            remedy,
        }
    }

    /// fpm's second-order viscous Laplacian (`particles.viscous_laplacian = "second-order"`)
    /// is exact for a quadratic velocity on jittered particles whose support is full, where
    /// the scalar form of the pair loop errs by the jitter (6 % at 0.1 dx); dfpm's two sweeps
    /// come within 7e-4.
    #[test]
    fn the_second_order_viscous_laplacian_is_exact_for_quadratic_velocities() {
        let (case, kernel) = jittered_couette();
        let (mut p, _, neighbors, mut records, wall_records) = fixture::<2>(&case, &kernel);
        let n = p.n_material;
        let length = case.domain.max[1] - case.domain.min[1];
        // v = (y^2, 3 y^2 - y) / L^2: lap v = (2, 6) / L^2 (x is periodic)
        let field = |x: &Vector<2>| {
            let y = x[1] / length;
            [y * y, 3.0 * y * y - y]
        };
        for i in 0..n {
            p.v[i] = field(&p.x[i]);
            records[i].v = p.v[i];
            records[i].p_over_rho2 = 0.0;
        }
        let mu = 1e-3;
        let interior: Vec<usize> = (0..n)
            .filter(|&i| {
                let y = p.x[i][1];
                y > kernel.support_radius() && y < length - kernel.support_radius()
            })
            .collect();
        assert!(interior.len() > n / 4);
        // The largest error over the interior, relative to mu / rho |lap v|.
        let error = |a: &[Vector<2>]| {
            interior
                .iter()
                .map(|&i| {
                    let exact = [2.0, 6.0].map(|l| mu / p.rho[i] * l / (length * length));
                    let e = ((a[i][0] - exact[0]).powi(2) + (a[i][1] - exact[1]).powi(2)).sqrt();
                    e / (exact[0].hypot(exact[1]))
                })
                .fold(0.0, f64::max)
        };
        for (scheme, bound) in [(Scheme::Fpm, 1e-9), (Scheme::Dfpm, 2e-3)] {
            let mut second_order = vec![[0.0; 2]; n];
            let mut fell_back = vec![false; n];
            crate::physics::terms::viscosity::add_second_order_viscosity(
                scheme,
                mu,
                &p,
                (&records, &wall_records),
                &neighbors,
                &kernel,
                &mut second_order,
                &mut fell_back,
            );
            let mut scalar = vec![[0.0; 2]; n];
            let mut pairs =
                laminar_pairs(&records, &wall_records, &neighbors, &kernel, Remedy::None);
            pairs.dynamic_viscosity = mu;
            pairs.scheme = scheme;
            pairs.accelerations(&mut scalar, &mut fell_back, &mut []);
            let (e2, e_scalar) = (error(&second_order), error(&scalar));
            assert!(
                e2 <= bound && e_scalar > 0.02,
                "{scheme:?}: second-order {e2:e}, scalar {e_scalar:e}"
            );
        }
    }

    /// The repulsive wall force (src/physics/terms/wall_repulsion.rs) against its formula, one
    /// wall neighbour at a time, on jittered particles by a moving wall: what it adds to
    /// dv/dt is D ((r0 / r)^12 - (r0 / r)^4) r_ib / r^2 over the approaching walls closer
    /// than r0, and nothing where none is.
    #[test]
    fn wall_repulsion_adds_its_formula() {
        let (case, kernel) = jittered_couette();
        let (p, _, neighbors, records, wall_records) = fixture::<2>(&case, &kernel);
        let n = p.n_material;
        let repulsion = WallRepulsion::new(1.5, case.dx, 10.0, n..records.len());
        let mut without = laminar_pairs(&records, &wall_records, &neighbors, &kernel, Remedy::None);
        // The free-surface set of terms with no artificial viscosity, with and without the
        // repulsion, so that the two differ by it alone.
        without.pair_speed = true;
        let mut with = laminar_pairs(&records, &wall_records, &neighbors, &kernel, Remedy::None);
        with.pair_speed = true;
        with.wall_repulsion = repulsion;
        let (mut a0, mut a1) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
        let mut fell_back = vec![false; n];
        without.accelerations(&mut a0, &mut fell_back, &mut []);
        with.accelerations(&mut a1, &mut fell_back, &mut []);
        let r0 = 1.5 * case.dx;
        let (mut pushed, mut largest) = (0, 0.0_f64);
        for i in 0..n {
            let mut expected = [0.0; 2];
            neighbors.for_each_neighbor(&p.x, i, |j, rij, r2| {
                let vij: Vector<2> = std::array::from_fn(|k| records[i].v[k] - records[j].v[k]);
                if j >= n && r2 < r0 * r0 && dot(&vij, &rij) < 0.0 {
                    let q4 = (r0 * r0 / r2).powi(2);
                    for k in 0..2 {
                        expected[k] += repulsion.strength * (q4 * q4 * q4 - q4) * rij[k] / r2;
                    }
                }
            });
            if expected != [0.0; 2] {
                pushed += 1;
            }
            for k in 0..2 {
                largest = largest.max(expected[k].abs());
                let added = a1[i][k] - a0[i][k];
                let tolerance = 1e-12 * (a0[i][k].abs() + expected[k].abs()) + 1e-300;
                assert!(
                    (added - expected[k]).abs() <= tolerance,
                    "particle {i}: {added} {}",
                    expected[k]
                );
            }
        }
        assert!(
            pushed > 0 && pushed < n && largest > 0.0,
            "{pushed} of {n} pushed"
        );
    }

    /// EDAC's pass against its formulas (src/physics/terms/edac.rs), one neighbour at a time,
    /// on jittered particles by a moving wall: dp/dt, the neighbours' mean pressure (i among
    /// them) and the gradient of a uniform unit pressure.
    #[test]
    fn edac_sums_match_their_formulas() {
        let (case, kernel) = jittered_couette();
        let (p, _, neighbors, records, wall_records) = fixture::<2>(&case, &kernel);
        let n = p.n_material;
        let pairs = laminar_pairs(&records, &wall_records, &neighbors, &kernel, Remedy::None);
        let edac = EdacPressure {
            sound_speed_squared: 4.0,
            damping: 3e-4,
            support_radius: kernel.support_radius(),
        };
        let mut out = vec![PressureRates::ZERO; n];
        pairs.pressure_rates(&edac, &mut out);
        let eta2 = super::super::eta2(kernel.h);
        let state = |r: &FluidRecord<2>| {
            let rho = r.mass / r.volume;
            (rho, r.p_over_rho2 * rho * rho)
        };
        let (mut divergence, mut laplacian, mut mean, mut unit) = (vec![], vec![], vec![], vec![]);
        for i in 0..n {
            let (rho_i, p_i) = state(&records[i]);
            let (mut d, mut l, mut sum, mut count, mut g) = (0.0, 0.0, p_i, 1.0, [0.0; 2]);
            neighbors.for_each_neighbor(&p.x, i, |j, rij, r2| {
                let r = r2.sqrt();
                let grad: Vector<2> = std::array::from_fn(|k| rij[k] * kernel.dw_dr(r) / r);
                let (rho_j, p_j) = state(&records[j]);
                let (vj, mj) = (records[j].volume, records[j].mass);
                let vij: Vector<2> = std::array::from_fn(|k| records[i].v[k] - records[j].v[k]);
                d += vj * dot(&vij, &grad);
                // Brookshaw: 2 sum_j V_j (p_i - p_j) r dW/dr / (r^2 + eta^2)
                l += vj * (p_i - p_j) * r * kernel.dw_dr(r) / (r2 + eta2);
                sum += p_j;
                count += 1.0;
                for k in 0..2 {
                    g[k] += mj * (1.0 / (rho_i * rho_i) + 1.0 / (rho_j * rho_j)) * grad[k];
                }
            });
            divergence.push(rho_i * edac.sound_speed_squared * d);
            laplacian.push(2.0 * edac.damping * l);
            mean.push(sum / count);
            unit.push(g);
        }
        let scale = |v: &[f64]| v.iter().fold(0.0, |m: f64, c| m.max(c.abs()));
        let (sd, sl) = (scale(&divergence), scale(&laplacian));
        assert!(sd > 0.0 && sl > 0.0 && sl > 1e-3 * sd, "{sd} {sl}");
        let su = unit.iter().flatten().fold(0.0, |m: f64, c| m.max(c.abs()));
        for i in 0..n {
            let rate = divergence[i] + laplacian[i];
            assert!(
                (out[i].rate - rate).abs() <= 1e-11 * (sd + sl),
                "dp/dt at {i}"
            );
            assert!(
                (out[i].mean - mean[i]).abs() <= 1e-12 * scale(&mean),
                "mean at {i}: {} {}",
                out[i].mean,
                mean[i]
            );
            for k in 0..2 {
                assert!(
                    (out[i].unit_gradient[k] - unit[i][k]).abs() <= 1e-11 * su,
                    "G at {i}"
                );
            }
        }
    }

    /// The disorder remedies' sums against their formulas, one neighbour at a time, on
    /// jittered particles by a moving wall: shifting's concentration gradient (which adds
    /// nothing to dv/dt), and the transport velocity's push a~ and the acceleration its stress
    /// term adds (src/physics/terms/concentration.rs, transport_velocity.rs).
    #[test]
    fn remedy_sums_match_their_formulas() {
        let (case, kernel) = jittered_couette();
        let (p, _, neighbors, records, wall_records) = fixture::<2>(&case, &kernel);
        let n = p.n_material;
        // a made-up v~ - v (large, so that its stress term stands out of the rounding of
        // the other terms)
        let transport: Vec<Vector<2>> = (0..n)
            .map(|i| [(i as f64).sin(), 2.0 * (0.7 * i as f64).cos()])
            .collect();
        let pairs = |remedy| laminar_pairs(&records, &wall_records, &neighbors, &kernel, remedy);
        let rates = |remedy| {
            let (mut dvdt, mut fell_back, mut out) =
                (vec![[0.0; 2]; n], vec![false; n], vec![[0.0; 2]; n]);
            pairs(remedy).accelerations(&mut dvdt, &mut fell_back, &mut out);
            (dvdt, out)
        };
        let (plain, _) = rates(Remedy::None);
        let w_dx = kernel.w(case.dx);
        let (shifted, grad_c) = rates(Remedy::Shifting {
            inverse_w_dx: 1.0 / w_dx,
        });
        let background_pressure = 0.7;
        let (transported, a_tilde) = rates(Remedy::TransportVelocity(TransportVelocity {
            background_pressure,
            transport: &transport,
        }));
        let scale = |v: &[Vector<2>]| v.iter().flatten().fold(0.0, |m: f64, c| m.max(c.abs()));
        let (mut reference_c, mut reference_a, mut reference_stress) =
            (Vec::new(), Vec::new(), Vec::new());
        for i in 0..n {
            let (mi, vi) = (p.mass[i], p.mass[i] / p.rho[i]);
            let (mut c, mut background, mut stress) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            neighbors.for_each_neighbor(&p.x, i, |j, rij, r2| {
                let r = r2.sqrt();
                let grad: Vector<2> = std::array::from_fn(|k| rij[k] * kernel.dw_dr(r) / r);
                let vj = records[j].volume;
                let ratio = kernel.w(r) / w_dx;
                // Lind et al. 2012 with Monaghan 2000's factor
                let volumes2 = vi * vi + vj * vj;
                // A = rho v (x) (v~ - v), 0 at walls; (A . grad W)_a = rho v_a (dv . grad W)
                let a_dot = |k: usize| {
                    if k < n {
                        p.rho[k] * dot(&transport[k], &grad)
                    } else {
                        0.0
                    }
                };
                for a in 0..2 {
                    c[a] += vj * (1.0 + 0.2 * ratio.powi(4)) * grad[a];
                    background[a] += volumes2 * grad[a];
                    let (a_i, a_j) = (a_dot(i) * p.v[i][a], a_dot(j) * p.v[j][a]);
                    stress[a] += volumes2 * 0.5 * (a_i + a_j) / mi;
                }
            });
            reference_c.push(c);
            reference_a.push(background.map(|b| -background_pressure / mi * b));
            reference_stress.push(stress);
        }
        let added: Vec<Vector<2>> = (0..n)
            .map(|i| std::array::from_fn(|k| transported[i][k] - plain[i][k]))
            .collect();
        assert!(
            scale(&reference_stress) > 1e-6 * scale(&plain),
            "{} {}",
            scale(&reference_stress),
            scale(&plain)
        );
        for (what, lanes, reference, tolerance) in [
            ("grad C", &grad_c, &reference_c, 1e-12),
            ("a~", &a_tilde, &reference_a, 1e-12),
            // a difference of two accelerations, the stress term's part of them
            ("stress term", &added, &reference_stress, 1e-6),
        ] {
            let s = scale(reference);
            assert!(s > 0.0, "{what}");
            for i in 0..n {
                for k in 0..2 {
                    assert!(
                        (lanes[i][k] - reference[i][k]).abs() <= tolerance * s,
                        "{what}: particle {i} [{k}]: lanes {} reference {}",
                        lanes[i][k],
                        reference[i][k]
                    );
                }
            }
        }
        assert_eq!(
            shifted, plain,
            "the concentration gradient adds nothing to dv/dt"
        );
    }

    /// The 2D Couette channel: a moving wall (fictitious velocities), periodic sides.
    #[test]
    fn lane_pair_loop_matches_the_pairwise_formulas_in_2d() {
        // 10 x 20 fluid particles: the periodic x axis must be 3 support radii (9 dx quintic).
        let text = Bundled::find("couette").unwrap().text;
        lanes_match_the_reference::<2>(text, "couette", &["particles.dx=5e-5"]);
    }

    /// The 3D Poiseuille channel, periodic along x and z, resting walls at y = 0 and y = L.
    #[test]
    fn lane_pair_loop_matches_the_pairwise_formulas_in_3d() {
        // 10 x 10 x 10 fluid particles (a cube, 10 dx per periodic axis).
        let text = Bundled::find("poiseuille-3d").unwrap().text;
        lanes_match_the_reference::<3>(
            text,
            "poiseuille-3d",
            &["particles.dx=1e-4", "domain.max=[1.0e-3, 1.0e-3, 1.0e-3]"],
        );
    }

    /// Walls of any shape in a channel periodic along x: its moving sides, a turning rotor
    /// within a support of the periodic side (pairs across it, with normals along x) and a
    /// free-slip post.
    const OBSTACLES_2D: &str = r#"name = "obstacles"
[domain]
min = [0.0, 0.0]
max = [0.6, 0.4]
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[particles]
dx = 0.02
[material]
density = 1.0
kinematic_viscosity = 0.1
sound_speed = 1.0
[[body]]
name = "fluid"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.0], max = [0.6, 0.4] }
[[body]]
name = "channel"
kind = "wall"
container = true
velocity = [0.5, 0.0]
shape = { type = "box", min = [0.0, 0.0], max = [0.6, 0.4] }
[[body]]
name = "rotor"
kind = "wall"
angular_velocity = 3.0
shape = { type = "circle", center = [0.11, 0.2], radius = 0.1 }
[[body]]
name = "post"
kind = "wall"
slip = true
shape = { type = "circle", center = [0.4, 0.2], radius = 0.06 }
[time]
end = 1.0
"#;

    /// The same in 3D, periodic along x and z, a sphere turning about a skew axis.
    const OBSTACLES_3D: &str = r#"name = "obstacles"
[domain]
min = [0.0, 0.0, 0.0]
max = [0.5, 0.4, 0.5]
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.front]
type = "periodic"
[boundary.back]
type = "periodic"
[particles]
dx = 0.05
[material]
density = 1.0
kinematic_viscosity = 0.1
sound_speed = 1.0
[[body]]
name = "fluid"
kind = "fluid"
shape = { type = "box", min = [0.0, 0.0, 0.0], max = [0.5, 0.4, 0.5] }
[[body]]
name = "channel"
kind = "wall"
container = true
velocity = [0.3, 0.0, 0.1]
shape = { type = "box", min = [0.0, 0.0, 0.0], max = [0.5, 0.4, 0.5] }
[[body]]
name = "rotor"
kind = "wall"
angular_velocity = [1.0, 0.5, 2.0]
shape = { type = "sphere", center = [0.13, 0.2, 0.25], radius = 0.12 }
[time]
end = 1.0
"#;

    #[test]
    fn lane_pair_loop_matches_morris_at_walls_of_any_shape() {
        let morris = ["particles.wall_velocity=morris"];
        lanes_match_the_reference::<2>(OBSTACLES_2D, "obstacles", &morris);
        lanes_match_the_reference::<3>(OBSTACLES_3D, "obstacles", &morris);
    }

    #[test]
    fn lane_pair_loop_matches_the_mirror_rule_at_walls_of_any_shape() {
        lanes_match_the_reference::<2>(OBSTACLES_2D, "obstacles", &[]);
        lanes_match_the_reference::<3>(OBSTACLES_3D, "obstacles", &[]);
    }
}
