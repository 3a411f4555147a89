//! Heat conduction, seed Eq. 3, in the form of Cleary & Monaghan 1999 (docs/equations.md §2):
//!
//!   c_i dT_i/dt = sum_j m_j / (rho_i rho_j) (k_i + k_j) (T_i - T_j) (r_ij . grad_i W_ij) / (r^2 + eta^2)
//!                 + Q_i / rho_i
//!
//! For a uniform material this is dT_i/dt = (k lap_i T + Q) / (rho_i c) with the SPH Laplacian
//! lap_i T = L_i T = 2 sum_j V_j (T_i - T_j) F_ij, which the corrected schemes replace
//! (src/approx). Heat particles never move, so every scheme's Laplacian is a fixed linear
//! combination lap_i T = sum_j a_ij (T_j - T_i): `ConductionOperator` builds the a_ij once and
//! each time step is one sparse product.
//!
//! Where bodies of different materials touch, k_i + k_j becomes 4 k_i k_j / (k_i + k_j), twice
//! the harmonic mean k_ij (Cleary & Monaghan 1999): the flux between two particles dx apart
//! across an interface is then exactly the series flux through their two half-cells. The
//! operator folds k_ij / k_i into each a_ij of a pair of different materials, so that
//! rho_i c_i dT_i/dt = k_i sum_j a_ij (k_ij / k_i) (T_j - T_i) + Q_i; a pair of one material
//! keeps its a_ij to the bit. Boundary particles continue the material of the row they serve.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::case::Material;
use crate::kernel::SmoothingKernel;
use crate::physics::approx::{Correction, LaplacianCoefficients};
use crate::store::neighbors::NeighborList;
use crate::store::particles::Particles;

/// lap_i T = sum_j a_ij (T_j - T_i) for every material particle i.
///
/// Rows are stored once per distinct content: a row is its neighbours' offsets j - i with
/// their a_ij, and rows equal bit for bit share one stored pattern. On a lattice the a_ij
/// depend only on the bits of the r_ij (and every derived sum, the corrections included), so
/// the interior rows collapse into a few patterns: 7 750 for the 1000 x 1000 heat-source plate
/// (a 2.2 MB table against 292 MB of plain rows), which keeps the product out of main memory.
/// On disordered particles every row is its own pattern and the layout is plain compressed rows
/// plus one index per row. The product is the same, bit for bit, as over plain rows.
#[derive(Debug, Clone, Default)]
pub struct ConductionOperator {
    /// Each row's k, c and Q.
    properties: HeatProperties,
    /// Row i is pattern `row_pattern[i]`.
    row_pattern: Vec<u32>,
    /// Pattern p is `pattern_start[p]..pattern_start[p + 1]` of `offset` and `coefficient`.
    pattern_start: Vec<usize>,
    /// j - i of each entry.
    offset: Vec<i32>,
    coefficient: Vec<f64>,
}

/// A conducting material's k, c and Q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conductor {
    pub conductivity: f64,
    pub specific_heat: f64,
    pub heat_source: f64,
}

impl Conductor {
    pub fn of(material: &Material) -> Self {
        Conductor {
            conductivity: material.conductivity,
            specific_heat: material.specific_heat,
            heat_source: material.heat_source,
        }
    }
}

/// The conductor of every material row: one for a case of one material (no per-row index),
/// else row i's is `conductors[row_conductor[i]]`.
#[derive(Debug, Clone, Default)]
pub struct HeatProperties {
    conductors: Vec<Conductor>,
    row_conductor: Vec<u16>,
}

impl HeatProperties {
    /// One material for every row.
    pub fn uniform(material: &Material) -> Self {
        HeatProperties {
            conductors: vec![Conductor::of(material)],
            row_conductor: Vec::new(),
        }
    }

    /// Row i of the material of body `body[i]`, `bodies[b]` being body b's (contract v2).
    pub fn per_body(bodies: &[Material], body: &[u16]) -> Self {
        let mut conductors: Vec<Conductor> = Vec::new();
        let of_body: Vec<u16> = bodies
            .iter()
            .map(|m| {
                let c = Conductor::of(m);
                let k = conductors.iter().position(|o| *o == c).unwrap_or_else(|| {
                    conductors.push(c);
                    conductors.len() - 1
                });
                k as u16
            })
            .collect();
        let row_conductor: Vec<u16> = body.iter().map(|&b| of_body[b as usize]).collect();
        if row_conductor.iter().all(|&c| c == row_conductor[0]) {
            let one = row_conductor.first().map_or(0, |&c| c as usize);
            return HeatProperties {
                conductors: vec![conductors[one]],
                row_conductor: Vec::new(),
            };
        }
        HeatProperties {
            conductors,
            row_conductor,
        }
    }

    /// Row i's conductor.
    #[inline(always)]
    pub fn at(&self, i: usize) -> &Conductor {
        match self.row_conductor.get(i) {
            Some(&c) => &self.conductors[c as usize],
            None => &self.conductors[0],
        }
    }

    /// k_ij / k_i between rows i and j (module doc), exactly 1 within one material.
    #[inline(always)]
    fn pair_factor(&self, i: usize, j: usize) -> f64 {
        let (Some(&ci), Some(&cj)) = (self.row_conductor.get(i), self.row_conductor.get(j)) else {
            return 1.0;
        };
        if ci == cj {
            return 1.0;
        }
        let (ki, kj) = (
            self.conductors[ci as usize].conductivity,
            self.conductors[cj as usize].conductivity,
        );
        // k_ij = 2 k_i k_j / (k_i + k_j)
        2.0 * kj / (ki + kj)
    }
}

/// Rows whose rates `ConductionOperator::temperature_rate` sums into one buffer.
const RATE_BLOCK: usize = 64;

/// Rows assembled per parallel task before their patterns are merged.
const ROWS_PER_TASK: usize = 4096;

/// Distinct rows numbered in order of first appearance: `patterns[k]` is pattern k.
#[derive(Default)]
struct PatternTable {
    index: HashMap<Vec<(i32, u64)>, u32>,
    patterns: Vec<Vec<(i32, u64)>>,
}

impl PatternTable {
    fn id(&mut self, row: Vec<(i32, u64)>) -> u32 {
        if let Some(&id) = self.index.get(&row) {
            return id;
        }
        let id = self.patterns.len() as u32;
        self.patterns.push(row.clone());
        self.index.insert(row, id);
        id
    }
}

impl ConductionOperator {
    /// The coefficients a_ij of each material particle's Laplacian under its scheme
    /// correction, lap T_i = sum_j a_ij (T_j - T_i) (src/approx, `LaplacianCoefficients`),
    /// times k_ij / k_i between materials (module doc).
    pub fn new<const D: usize>(
        particles: &Particles<D>,
        lists: &NeighborList<D>,
        kernel: &SmoothingKernel,
        corrections: &[Correction<D>],
        properties: HeatProperties,
    ) -> Self {
        assert!(
            particles.len() <= i32::MAX as usize,
            "offsets j - i are stored as i32"
        );
        let eta2 = super::eta2(kernel.h);
        let (x, m, rho) = (&particles.x, &particles.mass, &particles.rho);
        let row = |i: usize| {
            let coefficients = LaplacianCoefficients::new(&corrections[i]);
            let mut row = Vec::new();
            lists.for_each_neighbor(x, i, |j, rij, r2| {
                let r = r2.sqrt();
                let (w, dw) = (kernel.w(r), kernel.dw_dr(r));
                // (r_ij . grad_i W_ij) / (r^2 + eta^2) = r dW/dr / (r^2 + eta^2)
                let f_ij = r * dw / (r2 + eta2);
                let a = coefficients.of(m[j] / rho[j], &rij, r2, w, dw, f_ij)
                    * properties.pair_factor(i, j);
                row.push((j as i32 - i as i32, a.to_bits()));
            });
            row
        };
        // Each task finds the distinct rows of its block; merging the blocks in order numbers
        // the patterns by first appearance, the same for any thread count.
        let n = particles.n_material;
        let blocks: Vec<(PatternTable, Vec<u32>)> = (0..n.div_ceil(ROWS_PER_TASK))
            .into_par_iter()
            .map(|b| {
                let mut table = PatternTable::default();
                let rows = b * ROWS_PER_TASK..((b + 1) * ROWS_PER_TASK).min(n);
                let ids = rows.map(|i| table.id(row(i))).collect();
                (table, ids)
            })
            .collect();
        let mut table = PatternTable::default();
        let mut row_pattern = Vec::with_capacity(n);
        for (block, ids) in blocks {
            let global: Vec<u32> = block.patterns.into_iter().map(|p| table.id(p)).collect();
            row_pattern.extend(ids.iter().map(|&k| global[k as usize]));
        }
        let mut op = ConductionOperator {
            properties,
            row_pattern,
            pattern_start: vec![0],
            ..Default::default()
        };
        for pattern in table.patterns {
            for (offset, bits) in pattern {
                op.offset.push(offset);
                op.coefficient.push(f64::from_bits(bits));
            }
            op.pattern_start.push(op.offset.len());
        }
        op
    }

    /// The number of rows (material particles).
    pub fn rows(&self) -> usize {
        self.row_pattern.len()
    }

    /// The number of distinct stored rows.
    pub fn patterns(&self) -> usize {
        self.pattern_start.len().saturating_sub(1)
    }

    /// Row i as (j, a_ij) in neighbour order.
    pub fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (offset, coefficient) = self.pattern(i);
        offset
            .iter()
            .zip(coefficient)
            .map(move |(&o, &a)| ((i as isize + o as isize) as usize, a))
    }

    #[inline(always)]
    fn pattern(&self, i: usize) -> (&[i32], &[f64]) {
        let p = self.row_pattern[i] as usize;
        let (lo, hi) = (self.pattern_start[p], self.pattern_start[p + 1]);
        (&self.offset[lo..hi], &self.coefficient[lo..hi])
    }

    /// Bytes held by the row index and the patterns.
    pub fn memory_bytes(&self) -> usize {
        4 * self.row_pattern.capacity()
            + 8 * self.pattern_start.capacity()
            + 4 * self.offset.capacity()
            + 8 * self.coefficient.capacity()
    }

    /// lap_i T for material particle i.
    #[inline(always)]
    pub fn laplacian(&self, t: &[f64], i: usize) -> f64 {
        let (offset, coefficient) = self.pattern(i);
        let ti = t[i];
        let mut sum = 0.0;
        for (&o, &a) in offset.iter().zip(coefficient) {
            sum += a * (t[(i as isize + o as isize) as usize] - ti);
        }
        sum
    }

    /// Row i's conductor.
    pub fn conductor(&self, i: usize) -> &Conductor {
        self.properties.at(i)
    }

    /// dT/dt = (k lap T + Q) / (rho c) for every material particle, into `rate`.
    ///
    /// The rows of each block of `RATE_BLOCK` go into a buffer on the stack, copied out
    /// whole. Stored row by row, rate[i] shares its address bits 0-11 with T[i] whenever the
    /// two arrays are allocated alike (page-aligned, as `Particles` holds them), and the next
    /// row's load of T[i] then waits for that store, whose value is the row's last result: the
    /// rows run one after the other instead of overlapping (heat-2d-1e5 at 0.7-0.8x the speed
    /// of a layout without the aliasing). The buffer's own stores alias a row's loads in only
    /// a few blocks. The same arithmetic, so the same bits.
    pub fn temperature_rate(&self, t: &[f64], rho: &[f64], rate: &mut [f64]) {
        rate[..self.rows()]
            .par_chunks_mut(RATE_BLOCK)
            .enumerate()
            .for_each(|(b, block)| {
                let mut buffer = [0.0; RATE_BLOCK];
                let rows = b * RATE_BLOCK..b * RATE_BLOCK + block.len();
                for (r, i) in buffer.iter_mut().zip(rows) {
                    let c = self.properties.at(i);
                    *r = (c.conductivity * self.laplacian(t, i) + c.heat_source)
                        / (rho[i] * c.specific_heat);
                }
                block.copy_from_slice(&buffer[..block.len()]);
            });
    }
}

#[cfg(test)]
mod tests {
    use crate::base::bundled::Bundled;
    use crate::case::{Case, Override};
    use crate::solver::Simulation;

    /// The bundled heat-source plate at `dx` with `extra` overrides, plain SPH.
    fn plate(dx: f64, extra: &[&str]) -> Simulation<2> {
        let mut overrides = vec![
            Override::parse(&format!("particles.dx={dx:?}")).unwrap(),
            Override::parse("particles.scheme=\"sph\"").unwrap(),
        ];
        overrides.extend(extra.iter().map(|o| Override::parse(o).unwrap()));
        let text = Bundled::find("heat-source").unwrap().text;
        Simulation::new(&Case::parse(text, "heat-source", &overrides).unwrap()).unwrap()
    }

    /// max_i |op lap_i T - lap_i T| / max_i sum_j |term_ij|, the reference being plain SPH's
    /// Laplacian -2 sum_j V_j F_ij (T_j - T_i) summed over every particle within the support
    /// (no neighbour list), for a field T that is not smooth.
    fn error_against_all_pairs(sim: &Simulation<2>) -> f64 {
        let p = &sim.particles;
        let (kernel, eta2) = (&sim.kernel, super::super::eta2(sim.kernel.h));
        let t: Vec<f64> = (0..p.len())
            .map(|i| ((i * 7919) % 101) as f64 / 101.0)
            .collect();
        let (mut error, mut scale) = (0.0f64, 0.0f64);
        for i in 0..p.n_material {
            let (mut lap, mut size) = (0.0, 0.0);
            for j in 0..p.len() {
                let r2 = (0..2).map(|k| (p.x[i][k] - p.x[j][k]).powi(2)).sum::<f64>();
                if j == i || r2 >= kernel.support_radius().powi(2) {
                    continue;
                }
                let r = r2.sqrt();
                let term =
                    -2.0 * p.mass[j] / p.rho[j] * r * kernel.dw_dr(r) / (r2 + eta2) * (t[j] - t[i]);
                lap += term;
                size += term.abs();
            }
            error = error.max((sim.conduction().unwrap().laplacian(&t, i) - lap).abs());
            scale = scale.max(size);
        }
        error / scale
    }

    #[test]
    fn lattice_rows_share_patterns_and_keep_the_product() {
        // dx = 1/64: every r_ij is exact, so all interior rows (58 x 58 of 64 x 64) are one.
        let sim = plate(1.0 / 64.0, &[]);
        let op = sim.conduction().unwrap();
        assert_eq!(op.rows(), 4096);
        assert!(op.patterns() < op.rows() / 4, "{} patterns", op.patterns());
        let e = error_against_all_pairs(&sim);
        assert!(e < 1e-14, "relative error {e:e}");
    }

    #[test]
    fn disordered_rows_keep_their_own_patterns_and_the_product() {
        let sim = plate(1.0 / 20.0, &["particles.jitter=0.2"]);
        let op = sim.conduction().unwrap();
        // Jittered interior rows are all different (the boundary's may still repeat).
        assert!(op.patterns() > op.rows() / 2, "{} patterns", op.patterns());
        let e = error_against_all_pairs(&sim);
        assert!(e < 1e-14, "relative error {e:e}");
    }

    #[test]
    fn rows_list_each_neighbour_once_with_its_coefficient() {
        let sim = plate(1.0 / 20.0, &["particles.jitter=0.2"]);
        let op = sim.conduction().unwrap();
        let t: Vec<f64> = (0..sim.particles.len()).map(|i| (i as f64).sin()).collect();
        for i in 0..op.rows() {
            let mut js: Vec<usize> = op.row(i).map(|(j, _)| j).collect();
            let from_row: f64 = op.row(i).map(|(j, a)| a * (t[j] - t[i])).sum();
            assert_eq!(from_row.to_bits(), op.laplacian(&t, i).to_bits(), "row {i}");
            js.dedup();
            assert_eq!(js.len(), op.row(i).count(), "row {i} repeats a neighbour");
            assert!(js.iter().all(|&j| j != i && j < sim.particles.len()));
        }
    }
}
