//! The particle store: struct of arrays, material particles first (`0..n_material`), then
//! boundary particles. `id` is the particle's stable number in the output files; the fluid
//! solver stores its material particles in cell order (`Simulation`), so index and id differ.

use crate::reorder::Permutation;
use crate::vector::Vector;

/// What a particle is, as written in the `kind` column of final.csv.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Moving fluid (physics = "fluid").
    Fluid,
    /// Heat-conducting material (physics = "heat").
    Solid,
    /// Ghost or wall particle outside the domain.
    Boundary,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Fluid => "fluid",
            Kind::Solid => "solid",
            Kind::Boundary => "boundary",
        }
    }
}

#[derive(Debug, Clone, Default)]
pub struct Particles<const D: usize> {
    pub id: Vec<usize>,
    pub kind: Vec<Kind>,
    pub x: Vec<Vector<D>>,
    pub v: Vec<Vector<D>>,
    pub mass: Vec<f64>,
    pub rho: Vec<f64>,
    pub p: Vec<f64>,
    pub temperature: Vec<f64>,
    /// The body each particle belongs to (`Simulation::body_names`): v1 cases have two,
    /// 0 the material and 1 the boundary; v2 cases index `Case::bodies`.
    pub body: Vec<u16>,
    /// Particles `0..n_material` are material (fluid or solid); the rest are boundary.
    pub n_material: usize,
}

impl<const D: usize> Particles<D> {
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Bytes held by the arrays (their capacities).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let f = |v: &Vec<f64>| v.capacity() * 8;
        self.id.capacity() * size_of_val(&0usize)
            + self.kind.capacity() * std::mem::size_of::<Kind>()
            + (self.x.capacity() + self.v.capacity()) * 8 * D
            + f(&self.mass)
            + f(&self.rho)
            + f(&self.p)
            + f(&self.temperature)
            + 2 * self.body.capacity()
    }

    /// The index of each id: `index_of_id()[id]` is where particle `id` is stored. Output files
    /// list particles in id order; the solver may store them in another (cell order).
    pub fn index_of_id(&self) -> Vec<usize> {
        let mut index = vec![0; self.len()];
        for (i, &id) in self.id.iter().enumerate() {
            index[id] = i;
        }
        index
    }

    /// Every array in `order` (`Permutation::apply`: the first `order.len()` particles, the
    /// material ones, move; the rest stay).
    pub fn reorder(&mut self, order: &mut Permutation) {
        order.apply(&mut self.id);
        order.apply(&mut self.kind);
        order.apply(&mut self.x);
        order.apply(&mut self.v);
        order.apply(&mut self.mass);
        order.apply(&mut self.rho);
        order.apply(&mut self.p);
        order.apply(&mut self.temperature);
        order.apply(&mut self.body);
    }

    pub fn n_boundary(&self) -> usize {
        self.len() - self.n_material
    }

    /// Appends one particle at rest with pressure 0.
    pub fn push(&mut self, kind: Kind, x: Vector<D>, mass: f64, rho: f64, temperature: f64) {
        debug_assert!(
            kind == Kind::Boundary || self.n_material == self.len(),
            "material particles come first"
        );
        self.id.push(self.len());
        self.kind.push(kind);
        self.x.push(x);
        self.v.push([0.0; D]);
        self.mass.push(mass);
        self.rho.push(rho);
        self.p.push(0.0);
        self.temperature.push(temperature);
        self.body.push((kind == Kind::Boundary) as u16);
        if kind != Kind::Boundary {
            self.n_material += 1;
        }
    }
}
