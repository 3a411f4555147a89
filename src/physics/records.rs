//! The records the fluid's pair passes read of each neighbour, packed once a pass: the
//! particle's own (`FluidRecord`) and, for wall particles, the plane and shift of the viscous
//! term (`WallRecord`).

use rayon::prelude::*;

use crate::base::vector::{Vector, dot};
use crate::setup::box_walls::WallParticle;
use crate::setup::fill::Surface;
use crate::store::particles::Particles;

/// What a pair reads of its neighbour j, packed in one record so that each neighbour costs
/// one memory access.
#[derive(Debug, Clone, Copy)]
pub struct FluidRecord<const D: usize> {
    pub x: Vector<D>,
    pub v: Vector<D>,
    pub mass: f64,
    /// V_j = m_j / rho_j
    pub volume: f64,
    /// p_j / rho_j^2
    pub p_over_rho2: f64,
}

/// What the viscous term reads of a wall neighbour besides its `FluidRecord`, in an array of
/// its own (wall particle w is record n + w): the pairs of fluid neighbours, nearly all of
/// them, read only the smaller fluid records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallRecord<const D: usize> {
    /// The plane of Morris's fictitious velocity (`WallPlane::NONE` for walls whose viscous
    /// velocity is built otherwise).
    pub plane: WallPlane<D>,
    /// What the viscous term adds to v_i - v_b for a wall particle of any shape (Adami, Hu &
    /// Adams 2012; src/boundary/wall.rs): 0 for the box walls of v1 cases.
    pub viscous_shift: Vector<D>,
}

impl<const D: usize> WallRecord<D> {
    /// What a fluid neighbour is to the viscous term: no plane, no shift.
    pub const FLUID: Self = WallRecord {
        plane: WallPlane::NONE,
        viscous_shift: [0.0; D],
    };
}

/// Morris, Fox & Zhu 1997's wall at wall particle b: the tangent plane of its wall at its
/// surface point s_b = x_b - d_b n_b. Fluid particle i's distance to it is
/// d_f = n_b . (s_b - x_i) = c_b - n_b . x_i (x_i's image nearest b on periodic axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPlane<const D: usize> {
    /// d_b, the wall particle's depth behind the plane (0: no plane, the ratio d_b / d_f is 0).
    pub depth: f64,
    /// n_b, the plane's unit normal into the wall.
    pub normal: Vector<D>,
    /// c_b = n_b . s_b
    pub offset: f64,
}

impl<const D: usize> WallPlane<D> {
    /// No plane: d_b / d_f = 0, the viscous term sees the particle at its own velocity.
    pub const NONE: Self = WallPlane {
        depth: 0.0,
        normal: [0.0; D],
        offset: 0.0,
    };

    /// d_b / d_f for a fluid particle at `x` (its image nearest b on periodic axes), capped at
    /// 1.5 as `morris_ratio` does (src/physics/terms/viscosity.rs); 0 without a plane.
    pub fn ratio(&self, x: &Vector<D>) -> f64 {
        let d_f = self.offset - dot(&self.normal, x);
        (self.depth / d_f.max(f64::MIN_POSITIVE)).min(1.5)
    }

    /// The plane of a box side: `axis` at coordinate `plane`, on the `high` side. The offset
    /// is the plane's coordinate itself (not n_b . (x_b - d_b n_b), which rounds), so that d_f
    /// is exactly |x_i[axis] - plane| for fluid inside the domain.
    pub fn box_side(axis: usize, plane: f64, high: bool, depth: f64) -> Self {
        let sign = if high { 1.0 } else { -1.0 };
        let mut normal = [0.0; D];
        normal[axis] = sign;
        WallPlane {
            depth,
            normal,
            offset: sign * plane,
        }
    }

    /// The tangent plane of a wall of any shape at the surface point of the wall particle at
    /// `x` (src/setup/fill.rs).
    pub fn surface(x: &Vector<D>, surface: &Surface<D>) -> Self {
        WallPlane {
            depth: surface.depth,
            normal: surface.normal,
            offset: dot(&surface.normal, &surface.surface_point(x)),
        }
    }
}

impl<const D: usize> FluidRecord<D> {
    /// The record of a fluid particle.
    #[inline(always)]
    pub fn fluid(x: Vector<D>, v: Vector<D>, mass: f64, rho: f64, p: f64) -> Self {
        FluidRecord {
            x,
            v,
            mass,
            volume: mass / rho,
            p_over_rho2: p / (rho * rho),
        }
    }
}

/// Packs every particle's record (fluid and v1 walls) into `records` and the walls' into
/// `wall_records`, reusing their storage.
pub fn pack<const D: usize>(
    particles: &Particles<D>,
    walls: &[WallParticle<D>],
    records: &mut Vec<FluidRecord<D>>,
    wall_records: &mut Vec<WallRecord<D>>,
) {
    pack_fluid(particles, 0.0, records);
    pack_walls(particles, walls, 0.0, records, wall_records);
}

/// Sizes `records` for every particle and packs the fluid particles' records, their
/// pressures raised by the pressure gradient's `background` pressure (`Case::background_pressure`).
pub fn pack_fluid<const D: usize>(
    particles: &Particles<D>,
    background: f64,
    records: &mut Vec<FluidRecord<D>>,
) {
    let p = particles;
    let n = p.n_material;
    records.resize(
        p.len(),
        FluidRecord::fluid([0.0; D], [0.0; D], 0.0, 1.0, 0.0),
    );
    records[..n].par_iter_mut().enumerate().for_each(|(i, r)| {
        *r = FluidRecord::fluid(p.x[i], p.v[i], p.mass[i], p.rho[i], p.p[i] + background);
    });
}

/// Packs the box walls' records (`records[n_material..]`, with their current pressure, raised
/// by `background`, and density) and their wall records (`wall_records`: the plane of the
/// side each lies behind).
pub fn pack_walls<const D: usize>(
    particles: &Particles<D>,
    walls: &[WallParticle<D>],
    background: f64,
    records: &mut [FluidRecord<D>],
    wall_records: &mut Vec<WallRecord<D>>,
) {
    let p = particles;
    let n = p.n_material;
    wall_records.resize(walls.len(), WallRecord::FLUID);
    records[n..]
        .par_iter_mut()
        .zip(wall_records.par_iter_mut())
        .zip(walls)
        .enumerate()
        .for_each(|(w, ((r, wall_record), wall))| {
            let j = n + w;
            let high = p.x[j][wall.axis] > wall.plane;
            *r = FluidRecord::fluid(p.x[j], p.v[j], p.mass[j], p.rho[j], p.p[j] + background);
            *wall_record = WallRecord {
                plane: WallPlane::box_side(wall.axis, wall.plane, high, wall.depth),
                viscous_shift: [0.0; D],
            };
        });
}
