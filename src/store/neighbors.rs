//! Neighbour search: a cell-linked list on a uniform grid of cells at least one support radius
//! wide, built in O(N) by counting sort, with periodic images along periodic axes.
//!
//! Every particle visits the 3^D cells around its own in a fixed order and, within a cell,
//! particles in index order: sums over neighbours do not depend on the thread count.
//!
//! The solver iterates `NeighborList`s: per-particle lists (compressed sparse rows, in blocks)
//! of the particles within the support radius plus a skin, built from the cell grid and rebuilt only when some particle has moved
//! more than half the skin. A pair's r_ij = x_i - x_j is taken to the nearest periodic image
//! (a periodic axis holds at least 3 support radii, so the image within the support is unique),
//! which gives the same bits as the cell grid's shifted images; each list is sorted by particle
//! id. A sum over neighbours therefore depends only on the particle state, not on when the
//! lists were built nor on the thread count.

use crate::base::lanes::{F64x4, LANES, Real};
use crate::base::vector::Vector;
use crate::case::Case;

#[derive(Debug, Clone)]
pub struct CellGrid<const D: usize> {
    origin: Vector<D>,
    inv_cell_size: Vector<D>,
    dims: [usize; D],
    /// Period length along each periodic axis.
    period: [Option<f64>; D],
    radius2: f64,
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell c.
    cell_start: Vec<usize>,
    sorted: Vec<usize>,
    cell_of: Vec<usize>,
    /// Scratch for the counting sort, kept to avoid allocating in the time loop.
    fill: Vec<usize>,
}

impl<const D: usize> CellGrid<D> {
    /// A grid over [lo, hi] for search radius `radius`. On a periodic axis, [lo, hi) is one
    /// period and holds a whole number of cells; elsewhere particles beyond the bounds fall in
    /// the edge cells, which stays correct (distances are always checked) if slower.
    pub fn new(radius: f64, lo: Vector<D>, hi: Vector<D>, periodic: [bool; D]) -> Self {
        let mut dims = [1usize; D];
        let mut cell_size = [radius; D];
        let mut period = [None; D];
        for k in 0..D {
            let length = hi[k] - lo[k];
            if periodic[k] {
                // The relative slack keeps an axis of exactly 3 radii at 3 cells despite
                // rounding; pairs it could miss lie within 1e-9 radius of the support's edge,
                // where every kernel vanishes to high order.
                let n = (length / radius * (1.0 + 1e-9)).floor().max(1.0) as usize;
                assert!(
                    n >= 3,
                    "a periodic axis needs at least 3 cells (checked by Case)"
                );
                dims[k] = n;
                cell_size[k] = length / n as f64;
                period[k] = Some(length);
            } else {
                dims[k] = ((length / radius).ceil() as usize).max(1);
            }
        }
        let ncells: usize = dims.iter().product();
        CellGrid {
            origin: lo,
            inv_cell_size: std::array::from_fn(|k| 1.0 / cell_size[k]),
            dims,
            period,
            radius2: radius * radius,
            cell_start: vec![0; ncells + 1],
            sorted: Vec::new(),
            cell_of: Vec::new(),
            fill: vec![0; ncells + 1],
        }
    }

    /// Bytes held by the cell arrays.
    pub fn memory_bytes(&self) -> usize {
        8 * (self.cell_start.capacity()
            + self.sorted.capacity()
            + self.cell_of.capacity()
            + self.fill.capacity())
    }

    pub fn cell_count(&self) -> usize {
        self.cell_start.len() - 1
    }

    fn cell_coords(&self, x: &Vector<D>) -> [usize; D] {
        std::array::from_fn(|k| {
            let c = ((x[k] - self.origin[k]) * self.inv_cell_size[k]).floor();
            c.clamp(0.0, (self.dims[k] - 1) as f64) as usize
        })
    }

    fn flat(&self, c: &[usize; D]) -> usize {
        let mut f = 0;
        for k in (0..D).rev() {
            f = f * self.dims[k] + c[k];
        }
        f
    }

    /// Sorts the particles into cells (counting sort, O(N + cells)); reuses its buffers.
    pub fn rebuild(&mut self, x: &[Vector<D>]) {
        let n = x.len();
        self.cell_of.resize(n, 0);
        self.sorted.resize(n, 0);
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        for (i, xi) in x.iter().enumerate() {
            let c = self.flat(&self.cell_coords(xi));
            self.cell_of[i] = c;
            self.cell_start[c + 1] += 1;
        }
        for c in 0..self.cell_count() {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        // Fill each cell in particle order: a stable counting sort.
        self.fill.copy_from_slice(&self.cell_start);
        for i in 0..n {
            let c = self.cell_of[i];
            self.sorted[self.fill[c]] = i;
            self.fill[c] += 1;
        }
    }

    /// Calls `f(j, r_ij, r^2)` for every j with |r_ij| < radius (j = i included, r = 0), where
    /// r_ij = x_i - x_j taken to the nearest periodic image.
    #[inline]
    pub fn for_each_neighbor(
        &self,
        x: &[Vector<D>],
        i: usize,
        f: impl FnMut(usize, Vector<D>, f64),
    ) {
        self.for_each_near(x, &x[i], f);
    }

    /// Calls `f(j, point - x_j, r^2)` for every j within the radius of `point` (any position,
    /// not only a particle's), nearest periodic image.
    #[inline]
    pub fn for_each_near(
        &self,
        x: &[Vector<D>],
        point: &Vector<D>,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        let xi = *point;
        let ci = self.cell_coords(&xi);
        let offsets = 3usize.pow(D as u32);
        'cells: for o in 0..offsets {
            let mut rest = o;
            let mut c = [0usize; D];
            let mut shift = [0.0; D];
            for k in 0..D {
                let d = (rest % 3) as i64 - 1;
                rest /= 3;
                let mut ck = ci[k] as i64 + d;
                if ck < 0 || ck >= self.dims[k] as i64 {
                    match self.period[k] {
                        Some(length) => {
                            // The image of a cell past the low side sits at the high side,
                            // shifted down one period: r_ij gains +length.
                            if ck < 0 {
                                ck += self.dims[k] as i64;
                                shift[k] = length;
                            } else {
                                ck -= self.dims[k] as i64;
                                shift[k] = -length;
                            }
                        }
                        None => continue 'cells,
                    }
                }
                c[k] = ck as usize;
            }
            let cell = self.flat(&c);
            for &j in &self.sorted[self.cell_start[cell]..self.cell_start[cell + 1]] {
                let xj = &x[j];
                let rij: Vector<D> = std::array::from_fn(|k| xi[k] - xj[k] + shift[k]);
                let r2 = crate::base::vector::dot(&rij, &rij);
                if r2 < self.radius2 {
                    f(j, rij, r2);
                }
            }
        }
    }
}

/// Where a lane pair loop puts the lanes past the end of a list: far beyond any support.
pub const FAR: f64 = 1e30;

/// Particles per block of compressed rows: a block's lists are built by one thread into its
/// own two arrays, reused from build to build, so that a build allocates nothing once the
/// lists have grown and needs no serial pass to join the rows.
const BLOCK: usize = 1024;

/// The lists of one block of particles as compressed sparse rows: the block's k-th particle's
/// neighbours are `neighbors[start[k]..start[k + 1]]`.
#[derive(Debug, Clone, Default)]
struct Rows {
    start: Vec<u32>,
    neighbors: Vec<u32>,
}

/// Cached neighbour lists with a skin (Verlet lists).
#[derive(Debug, Clone)]
pub struct NeighborList<const D: usize> {
    support2: f64,
    skin: f64,
    period: [Option<f64>; D],
    /// 1 / period on the periodic axes.
    inverse_period: Vector<D>,
    /// The neighbours j of each particle, in increasing id, in compressed rows (`Rows`), one
    /// `Rows` per block of `BLOCK` particles.
    blocks: Vec<Rows>,
    /// The particles that have lists: the first `rows` of `x`.
    rows: usize,
    /// Positions at the last build, for the displacement test.
    reference: Vec<Vector<D>>,
    grid: CellGrid<D>,
}

impl<const D: usize> NeighborList<D> {
    /// Lists of the first `rows` particles of `x` (the others are only found as neighbours),
    /// for kernel support `support` plus `skin`, over the grid bounds of `CellGrid::new`.
    pub fn new(
        support: f64,
        skin: f64,
        lo: Vector<D>,
        hi: Vector<D>,
        periodic: [bool; D],
        rows: usize,
    ) -> Self {
        // A periodic axis must hold 3 cells of support + skin: shrink the skin if it is short
        // (Case guarantees 3 support radii, so the skin only ever shrinks, down to 0).
        let skin = (0..D)
            .filter(|&k| periodic[k])
            .map(|k| (hi[k] - lo[k]) / 3.0 * (1.0 - 1e-9) - support)
            .fold(skin, f64::min)
            .max(0.0);
        let period: [Option<f64>; D] = std::array::from_fn(|k| periodic[k].then(|| hi[k] - lo[k]));
        NeighborList {
            support2: support * support,
            skin,
            period,
            inverse_period: period.map(|l| l.map_or(0.0, |l| 1.0 / l)),
            blocks: vec![Rows::default(); rows.div_ceil(BLOCK)],
            rows,
            reference: Vec::new(),
            grid: CellGrid::new(support + skin, lo, hi, periodic),
        }
    }

    /// Lists for a case's particles: the grid spans the domain, widened on each non-periodic
    /// axis by the boundary layers and one spacing more, and wraps on the periodic axes.
    pub fn for_case(case: &Case, support: f64, skin: f64, rows: usize) -> Self {
        let pad = (case.boundary_layers + 1) as f64 * case.dx;
        let periodic: [bool; D] = std::array::from_fn(|k| case.is_periodic(k));
        let widen = |k: usize| if periodic[k] { 0.0 } else { pad };
        let lo = std::array::from_fn(|k| case.domain.min[k] - widen(k));
        let hi = std::array::from_fn(|k| case.domain.max[k] + widen(k));
        NeighborList::new(support, skin, lo, hi, periodic, rows)
    }

    /// Lists for the first `rows` particles from the next build on: where particles were
    /// removed (or, later, created).
    pub fn set_rows(&mut self, rows: usize) {
        self.rows = rows;
        self.blocks.resize(rows.div_ceil(BLOCK), Rows::default());
    }

    /// Rebuilds every list from the current positions, each sorted by `id`. Reuses the lists'
    /// storage, so after the first build it allocates only where a list outgrows its capacity.
    pub fn build(&mut self, x: &[Vector<D>], id: &[usize]) {
        use rayon::prelude::*;
        assert!(x.len() <= u32::MAX as usize, "at most 2^32 particles");
        self.grid.rebuild(x);
        let (grid, rows) = (&self.grid, self.rows);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| {
                block.start.clear();
                block.neighbors.clear();
                for i in b * BLOCK..rows.min((b + 1) * BLOCK) {
                    let start = block.neighbors.len();
                    block.start.push(start as u32);
                    grid.for_each_neighbor(x, i, |j, _, _| {
                        if j != i {
                            block.neighbors.push(j as u32);
                        }
                    });
                    block.neighbors[start..].sort_unstable_by_key(|&j| id[j as usize]);
                }
                block.start.push(block.neighbors.len() as u32);
            });
        self.reference.clear();
        self.reference.extend_from_slice(x);
    }

    /// Calls `f(j, point - x_j, r^2)` for every particle j of `x` within `radius` (at most the
    /// support) of `point`, in the grid's fixed order. `x` must have moved less than half the
    /// skin since the last build (as between the solver's rebuilds).
    pub fn for_each_near(
        &self,
        x: &[Vector<D>],
        point: &Vector<D>,
        radius: f64,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        let radius2 = radius * radius;
        self.grid.for_each_near(x, point, |j, _, _| {
            let r = self.nearest_image(crate::base::vector::sub(point, &x[j]));
            let r2 = crate::base::vector::dot(&r, &r);
            if r2 < radius2 {
                f(j, r, r2);
            }
        });
    }

    /// `for_each_near` in increasing particle id (`id`): a sum over the particles found then
    /// does not depend on the order the particles are stored in (which a restart changes).
    pub fn for_each_near_by_id(
        &self,
        x: &[Vector<D>],
        id: &[usize],
        point: &Vector<D>,
        radius: f64,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        let mut found = Vec::new();
        self.for_each_near(x, point, radius, |j, r, r2| found.push((id[j], j, r, r2)));
        found.sort_unstable_by_key(|&(id, ..)| id);
        for (_, j, r, r2) in found {
            f(j, r, r2);
        }
    }

    /// The first `n` particles of `x` in cell order, into `order`: cells in the grid's order
    /// (axis 0 fastest), particles in index order within a cell. Particles near in space are
    /// then near in memory.
    pub fn cell_order(&mut self, x: &[Vector<D>], n: usize, order: &mut Vec<u32>) {
        self.grid.rebuild(x);
        order.clear();
        order.extend(
            self.grid
                .sorted
                .iter()
                .filter(|&&k| k < n)
                .map(|&k| k as u32),
        );
    }

    /// The positions the lists were last built from (those of the displacement test).
    pub fn built_from(&self) -> &[Vector<D>] {
        &self.reference
    }

    /// x_i - x_j (the difference `d` given) taken to the nearest periodic image:
    /// d - L round(d / L) on each periodic axis, which adds exactly 0 or +-L.
    #[inline(always)]
    fn nearest_image(&self, mut d: Vector<D>) -> Vector<D> {
        for k in 0..D {
            if let Some(l) = self.period[k] {
                d[k] -= l * (d[k] * self.inverse_period[k]).round_ties_even();
            }
        }
        d
    }

    /// Whether some particle moved more than half the skin since the last build (then a pair
    /// could have come within the support unseen).
    pub fn needs_rebuild(&self, x: &[Vector<D>]) -> bool {
        use rayon::prelude::*;
        x.par_iter()
            .enumerate()
            .any(|(i, now)| self.has_moved_too_far(i, now))
    }

    /// Whether particle i, now at `now`, moved more than half the skin since the last build.
    /// A particle that wrapped through a periodic side has moved by its nearest-image
    /// displacement.
    #[inline]
    pub fn has_moved_too_far(&self, i: usize, now: &Vector<D>) -> bool {
        let then = &self.reference[i];
        let d = self.nearest_image(std::array::from_fn(|k| now[k] - then[k]));
        crate::base::vector::dot(&d, &d) > 0.25 * self.skin * self.skin
    }

    /// Calls `f(j, r_ij, r^2)` for every j != i with |r_ij| < support, in increasing id, where
    /// r_ij = x_i - x_j is taken to the pair's periodic image.
    #[inline]
    pub fn for_each_neighbor(
        &self,
        x: &[Vector<D>],
        i: usize,
        mut f: impl FnMut(usize, Vector<D>, f64),
    ) {
        self.for_each_neighbor_in(x, |p| p, i, |j, _, rij, r2| f(j, rij, r2));
    }

    /// As `for_each_neighbor`, over any per-particle records that hold a position: `f(j,
    /// &data[j], r_ij, r^2)`. Solvers pack what a pair needs into one record per particle.
    #[inline(always)]
    pub fn for_each_neighbor_in<T>(
        &self,
        data: &[T],
        position: impl Fn(&T) -> &Vector<D>,
        i: usize,
        mut f: impl FnMut(usize, &T, Vector<D>, f64),
    ) {
        let xi = *position(&data[i]);
        for &j in self.list(i) {
            let dj = &data[j as usize];
            let xj = position(dj);
            let rij = self.nearest_image(std::array::from_fn(|k| xi[k] - xj[k]));
            let r2 = crate::base::vector::dot(&rij, &rij);
            if r2 < self.support2 {
                f(j as usize, dj, rij, r2);
            }
        }
    }

    /// The candidates of particle i four at a time, for pair loops over `F64x4` lanes: an
    /// iterator of `(j, records, r_ij)` with each lane's index j, its record `&data[j]` and
    /// r_ij = x_i - x_j
    /// to the nearest periodic image, in list order (increasing id). Unlike
    /// `for_each_neighbor` the candidates are not filtered by distance: the list holds every
    /// particle within support + skin, and the lanes past its end hold i itself at a distance
    /// of 1e30. The pair formula must vanish beyond the support (the kernels are branch-free
    /// and exactly zero there, so that a lane beyond it adds exactly 0).
    ///
    /// (An iterator rather than a closure, so that the pair loop is compiled inside the
    /// caller's function.)
    #[inline(always)]
    pub fn lanes<'a, T, P: Fn(&T) -> &Vector<D>>(
        &'a self,
        data: &'a [T],
        position: P,
        i: usize,
    ) -> NeighborLanes<'a, T, P, D> {
        let (chunks, tail) = self.list(i).as_chunks::<LANES>();
        NeighborLanes {
            i,
            xi: *position(&data[i]),
            chunks: chunks.iter(),
            tail,
            data,
            position,
            list: self,
        }
    }

    /// The neighbours of particle i, in increasing id (i < `rows`).
    #[inline(always)]
    fn list(&self, i: usize) -> &[u32] {
        let rows = &self.blocks[i / BLOCK];
        let k = i % BLOCK;
        &rows.neighbors[rows.start[k] as usize..rows.start[k + 1] as usize]
    }

    /// Whether each axis is periodic (then r_ij is the nearest image's).
    pub fn periodic(&self) -> [bool; D] {
        std::array::from_fn(|k| self.period[k].is_some())
    }

    /// Bytes held by the lists, their reference positions and the cell grid.
    pub fn memory_bytes(&self) -> usize {
        let lists: usize = self
            .blocks
            .iter()
            .map(|b| 48 + 4 * (b.start.capacity() + b.neighbors.capacity()))
            .sum();
        lists + self.reference.capacity() * 8 * D + self.grid.memory_bytes()
    }
}

/// `NeighborList::lanes`.
pub struct NeighborLanes<'a, T, P, const D: usize> {
    i: usize,
    xi: Vector<D>,
    chunks: std::slice::Iter<'a, [u32; LANES]>,
    tail: &'a [u32],
    data: &'a [T],
    position: P,
    list: &'a NeighborList<D>,
}

impl<'a, T, P: Fn(&T) -> &Vector<D>, const D: usize> Iterator for NeighborLanes<'a, T, P, D> {
    type Item = ([usize; LANES], [&'a T; LANES], [F64x4; D]);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        let (j, used) = match self.chunks.next() {
            Some(chunk) => (chunk.map(|j| j as usize), LANES),
            None if !self.tail.is_empty() => {
                let mut j = [self.i; LANES];
                for (l, &e) in self.tail.iter().enumerate() {
                    j[l] = e as usize;
                }
                (j, std::mem::take(&mut self.tail).len())
            }
            None => return None,
        };
        let records: [&T; LANES] = j.map(|j| &self.data[j]);
        let mut rij: [F64x4; D] = std::array::from_fn(|k| {
            let d = F64x4::from_fn(|l| self.xi[k] - (self.position)(records[l])[k]);
            match self.list.period[k] {
                // as `nearest_image`, lane-wise
                Some(l) => {
                    d - F64x4::splat(l) * (d * F64x4::splat(self.list.inverse_period[k])).round()
                }
                None => d,
            }
        });
        if used < LANES {
            let first = rij[0].to_array();
            rij[0] = F64x4::from_fn(|l| if l < used { first[l] } else { FAR });
        }
        Some((j, records, rij))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::SplitMix64;

    fn brute_force<const D: usize>(
        x: &[Vector<D>],
        i: usize,
        radius: f64,
        period: [Option<f64>; D],
    ) -> Vec<(usize, Vector<D>)> {
        let mut out = Vec::new();
        for (j, xj) in x.iter().enumerate() {
            let mut rij = [0.0; D];
            for k in 0..D {
                let mut d = x[i][k] - xj[k];
                if let Some(l) = period[k] {
                    d -= l * (d / l).round();
                }
                rij[k] = d;
            }
            if crate::base::vector::dot(&rij, &rij) < radius * radius {
                out.push((j, rij));
            }
        }
        out
    }

    fn check<const D: usize>(periodic: [bool; D], seed: u64) {
        let mut rng = SplitMix64::new(seed);
        let lo = [0.0; D];
        let hi: Vector<D> = std::array::from_fn(|k| 1.0 + 0.3 * k as f64);
        let n = if D == 2 { 600 } else { 1500 };
        // Some particles outside the non-periodic bounds, to exercise the edge cells.
        let x: Vec<Vector<D>> = (0..n)
            .map(|_| {
                std::array::from_fn(|k| {
                    let u = 0.5 * (rng.symmetric() + 1.0);
                    if periodic[k] {
                        u * hi[k]
                    } else {
                        -0.1 + 1.2 * u * hi[k]
                    }
                })
            })
            .collect();
        let radius = 0.13;
        let mut grid = CellGrid::new(radius, lo, hi, periodic);
        grid.rebuild(&x);
        let period: [Option<f64>; D] = std::array::from_fn(|k| periodic[k].then_some(hi[k]));
        for i in 0..n {
            let mut found = Vec::new();
            grid.for_each_neighbor(&x, i, |j, rij, r2| {
                assert!((crate::base::vector::dot(&rij, &rij) - r2).abs() < 1e-15);
                found.push((j, rij));
            });
            let mut expected = brute_force(&x, i, radius, period);
            found.sort_by_key(|p| p.0);
            expected.sort_by_key(|p| p.0);
            assert_eq!(found.len(), expected.len(), "particle {i}");
            for ((j, r), (je, re)) in found.iter().zip(&expected) {
                assert_eq!(j, je);
                for k in 0..D {
                    assert!((r[k] - re[k]).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn lists_match_the_grid_and_know_when_to_rebuild() {
        let mut rng = SplitMix64::new(9);
        let n = 500;
        let mut x: Vec<Vector<2>> = (0..n)
            .map(|_| [0.5 * (rng.symmetric() + 1.0), 0.5 * (rng.symmetric() + 1.0)])
            .collect();
        let id: Vec<usize> = (0..n).rev().collect();
        let (support, skin) = (0.1, 0.02);
        let mut lists = NeighborList::new(support, skin, [0.0; 2], [1.0; 2], [true, false], n);
        lists.build(&x, &id);
        // Move every particle by less than half the skin, none through the periodic side: no
        // rebuild needed, and the lists still find every pair.
        for p in x.iter_mut() {
            if p[0] + 0.009 < 1.0 {
                p[0] += 0.009;
            }
        }
        assert!(!lists.needs_rebuild(&x));
        let mut grid = CellGrid::new(support, [0.0; 2], [1.0; 2], [true, false]);
        grid.rebuild(&x);
        for i in 0..n {
            let mut from_list = Vec::new();
            lists.for_each_neighbor(&x, i, |j, rij, _| from_list.push((id[j], j, rij)));
            // sorted by id
            assert!(from_list.windows(2).all(|w| w[0].0 < w[1].0));
            let mut from_grid = Vec::new();
            grid.for_each_neighbor(&x, i, |j, rij, _| {
                if j != i {
                    from_grid.push((id[j], j, rij));
                }
            });
            from_grid.sort_by_key(|p| p.0);
            assert_eq!(from_list.len(), from_grid.len(), "particle {i}");
            for (a, b) in from_list.iter().zip(&from_grid) {
                assert_eq!(a.1, b.1);
                assert!((a.2[0] - b.2[0]).abs() < 1e-12 && (a.2[1] - b.2[1]).abs() < 1e-12);
            }
        }
        let mut moved = x.clone();
        moved[3][1] += 0.011;
        assert!(lists.needs_rebuild(&moved));
        // A particle wrapping through the periodic side has moved by 0.009 only: the lists,
        // which take every pair to its nearest image, stay valid.
        let edge = (0..n).max_by(|&a, &b| x[a][0].total_cmp(&x[b][0])).unwrap();
        let mut wrapped = x.clone();
        wrapped[edge][0] = (wrapped[edge][0] + 0.009).rem_euclid(1.0);
        assert!(wrapped[edge][0] < 0.5);
        assert!(!lists.needs_rebuild(&wrapped));
        let (mut from_list, mut expected) = (Vec::new(), Vec::new());
        lists.for_each_neighbor(&wrapped, edge, |j, rij, _| from_list.push((j, rij)));
        grid.rebuild(&wrapped);
        grid.for_each_neighbor(&wrapped, edge, |j, rij, _| {
            if j != edge {
                expected.push((j, rij));
            }
        });
        from_list.sort_by_key(|p| p.0);
        expected.sort_by_key(|p| p.0);
        assert_eq!(
            from_list, expected,
            "the same pairs and the same bits as the grid"
        );
    }

    #[test]
    fn lanes_hold_the_list_four_at_a_time() {
        let mut rng = SplitMix64::new(21);
        let n = 400;
        let x: Vec<Vector<2>> = (0..n)
            .map(|_| [0.5 * (rng.symmetric() + 1.0), 0.5 * (rng.symmetric() + 1.0)])
            .collect();
        let id: Vec<usize> = (0..n).collect();
        let support = 0.12;
        let mut lists = NeighborList::new(support, 0.01, [0.0; 2], [1.0; 2], [true, false], n);
        lists.build(&x, &id);
        for i in 0..n {
            let mut from_list = Vec::new();
            lists.for_each_neighbor(&x, i, |j, rij, _| from_list.push((j, rij)));
            let (mut from_lanes, mut padding) = (Vec::new(), 0);
            for (j, _, rij) in lists.lanes(&x, |x| x, i) {
                let r = rij.map(F64x4::to_array);
                for l in 0..LANES {
                    let rl = [r[0][l], r[1][l]];
                    if crate::base::vector::dot(&rl, &rl) < support * support {
                        from_lanes.push((j[l], rl));
                    } else if rl[0] == FAR {
                        // past the end of the list: i itself, far away
                        assert_eq!(j[l], i);
                        padding += 1;
                    }
                }
            }
            assert_eq!(
                from_lanes, from_list,
                "particle {i}: same pairs, order and bits"
            );
            assert!(padding < LANES);
        }
    }

    #[test]
    fn matches_brute_force_2d() {
        check::<2>([false, false], 1);
        check::<2>([true, false], 2);
        check::<2>([true, true], 3);
    }

    #[test]
    fn matches_brute_force_3d() {
        check::<3>([false, false, false], 4);
        check::<3>([true, false, true], 5);
        check::<3>([true, true, true], 6);
    }
}
