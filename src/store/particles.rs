//! The particle store and the registry of its fields (src/store/fields.rs): one line below per
//! field, and storage, reordering, rollback, checkpoints and outputs follow from it.

use crate::base::permutation::Permutation;
use crate::base::vector::Vector;
use crate::store::fields::{Column, SavedField};

/// Where a particle lies in the store. The store is in three sections, in this order: the
/// material (`Particles::material`: fluid, heat-conducting solid or elastic), the walls
/// (`Particles::walls`: a fluid's wall particles, with in a flow the solids' and the rigid
/// and elastic bodies' particles; a heat case's ghosts or walls), and the open boundaries'
/// buffers (`Particles::buffers`). A wall particle's rank in its section indexes what is kept
/// per wall particle: its `Surface`, its heat rule, its box wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    Material,
    /// The wall particle of this rank in the wall section.
    Wall(usize),
    Buffer,
}

/// The sizes of the store's sections (`Section`), and the indices they give.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sections {
    material: usize,
    walls: usize,
    len: usize,
}

impl Sections {
    #[inline]
    pub fn material(&self) -> std::ops::Range<usize> {
        0..self.material
    }

    #[inline]
    pub fn walls(&self) -> std::ops::Range<usize> {
        self.material..self.material + self.walls
    }

    #[inline]
    pub fn buffers(&self) -> std::ops::Range<usize> {
        self.material + self.walls..self.len
    }

    /// Every particle but the material's: the walls, then the buffers.
    #[inline]
    pub fn boundary(&self) -> std::ops::Range<usize> {
        self.material..self.len
    }

    /// The store index of the wall particle of rank `w`.
    #[inline]
    pub fn wall(&self, w: usize) -> usize {
        debug_assert!(w < self.walls, "wall {w} of {}", self.walls);
        self.material + w
    }

    /// The section of store index i, with its rank there if it is a wall particle.
    #[inline]
    pub fn section(&self, i: usize) -> Section {
        if i < self.material {
            Section::Material
        } else if i < self.material + self.walls {
            Section::Wall(i - self.material)
        } else {
            Section::Buffer
        }
    }
}

/// What a particle is, as written in the `kind` column of final.csv.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Moving fluid (physics = "fluid").
    Fluid,
    /// Heat-conducting material (physics = "heat"; in a flow, a solid body's particles, which
    /// lie among the boundary particles as the fluid's wall).
    Solid,
    /// Ghost or wall particle outside the domain.
    Boundary,
    /// A particle of an elastic body (src/structure/elastic.rs).
    Elastic,
    /// A particle of a rigid body (src/structure/rigid.rs), among the boundary particles as
    /// the fluid's wall.
    Rigid,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Fluid => "fluid",
            Kind::Solid => "solid",
            Kind::Boundary => "boundary",
            Kind::Elastic => "elastic",
            Kind::Rigid => "rigid",
        }
    }
}

crate::store::fields::particle_fields! {
    /// Position.
    x: Vector<D> => "x" ["x", "y", "z"] [Rollback, Output],
    /// Velocity.
    v: Vector<D> => "velocity" ["vx", "vy", "vz"] [Rollback, Output],
    /// Density.
    rho: f64 => "rho" ["rho"] [Rollback, Output],
    /// Pressure (fluid: from the density by the equation of state, or evolved by EDAC;
    /// walls: extrapolated).
    p: f64 => "p" ["p"] [Rollback, Output],
    /// Temperature.
    temperature: f64 => "T" ["T"] [Rollback, Output],
    /// Fluid: dv/dt at the current state (Eq. 5), which the next step's first kick uses.
    acceleration: Vector<D> => "acceleration" ["ax", "ay", "az"] [],
    /// Fluid: d rho/dt at the current state (Eq. 4).
    density_rate: f64 => "density_rate" ["drho_dt"] [],
    /// Heat: dT/dt at the current state (Eq. 3).
    temperature_rate: f64 => "temperature_rate" ["dT_dt"] [],
    /// Fluid with `particles.shifting`: the displacement dr of the last step
    /// (src/physics/shifting.rs), 0 for boundary particles.
    shift: Vector<D> => "shift" ["shift_x", "shift_y", "shift_z"] [Output, Optional],
    /// Fluid with `particles.transport_velocity`: a~, the background pressure's push of the
    /// transport velocity at the current state (src/physics/terms/transport_velocity.rs),
    /// which the next step's drift uses.
    transport_acceleration: Vector<D> => "transport_acceleration" ["atx", "aty", "atz"] [Optional],
    /// Free-surface flow: Marrone et al. 2010's lambda, the smallest eigenvalue of
    /// sum_j V_j r_ji (x) grad_i W_ij (src/physics/free_surface.rs), at the last output; 1 for
    /// boundary particles.
    lambda: f64 => "lambda" ["lambda"] [Output, Optional],
    /// Free-surface flow: 1 for a particle of the free surface (lambda < 0.75), else 0.
    free_surface: f64 => "free_surface" ["free_surface"] [Output, Optional],
    /// An elastic body in a flow: the fluid's force on each of its particles at the last
    /// momentum pass, which its sub-steps hold (src/solver/); 0 for the others.
    fluid_force: Vector<D> => "fluid_force" ["fx_fluid", "fy_fluid", "fz_fluid"] [Optional],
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
        let mut fields = crate::store::fields::Bytes::default();
        self.visit_fields(&mut fields);
        self.id.capacity() * std::mem::size_of::<usize>()
            + self.kind.capacity() * std::mem::size_of::<Kind>()
            + 8 * self.mass.capacity()
            + 2 * self.body.capacity()
            + fields.0
    }

    /// Where each particle is stored, in increasing id: `index_of_id()[k]` is the index of
    /// the particle with the k-th smallest id. Output files list particles in id order; the
    /// solver may store them in another (cell order), and removed particles leave gaps in the
    /// ids.
    pub fn index_of_id(&self) -> Vec<usize> {
        let mut index: Vec<usize> = (0..self.len()).collect();
        index.sort_unstable_by_key(|&i| self.id[i]);
        index
    }

    /// Removes the material particles whose index `gone[i]` is true (`gone` has one flag per
    /// material particle) from every array; the others keep their order.
    pub fn remove_material(&mut self, gone: &[bool]) {
        debug_assert_eq!(gone.len(), self.n_material);
        let removed = gone.iter().filter(|&&g| g).count();
        if removed == 0 {
            return;
        }
        crate::store::fields::retain(&mut self.id, gone);
        crate::store::fields::retain(&mut self.kind, gone);
        crate::store::fields::retain(&mut self.mass, gone);
        crate::store::fields::retain(&mut self.body, gone);
        self.remove_material_fields(gone);
        self.n_material -= removed;
    }

    /// `remove_material` on the present fields only (the last good state has no structural
    /// arrays).
    pub fn remove_material_fields(&mut self, gone: &[bool]) {
        self.visit_fields_mut(&mut crate::store::fields::Remove(gone));
    }

    /// Every array in `order` (`Permutation::apply`: the first `order.len()` particles, the
    /// material ones, move; the rest stay).
    pub fn reorder(&mut self, order: &mut Permutation) {
        order.apply(&mut self.id);
        order.apply(&mut self.kind);
        order.apply(&mut self.mass);
        order.apply(&mut self.body);
        self.reorder_fields(order);
    }

    /// Every present field in `order` (the last good state has no structural arrays).
    pub fn reorder_fields(&mut self, order: &mut Permutation) {
        self.visit_fields_mut(&mut crate::store::fields::Reorder(order));
    }

    /// Rearranges every array: new particle k is old particle `order[k]` (an index may repeat,
    /// to copy a particle, or be left out, to drop one); the first `n_material` are material.
    /// Open boundaries (src/boundary/open.rs) change roles, create and remove particles with it.
    pub fn gather(&mut self, order: &[usize], n_material: usize) {
        self.id = order.iter().map(|&i| self.id[i]).collect();
        self.kind = order.iter().map(|&i| self.kind[i]).collect();
        self.mass = order.iter().map(|&i| self.mass[i]).collect();
        self.body = order.iter().map(|&i| self.body[i]).collect();
        self.visit_fields_mut(&mut crate::store::fields::Gather(order));
        self.n_material = n_material;
    }

    /// Every present field in id order, for a checkpoint.
    pub fn saved(&self) -> Vec<SavedField> {
        let index = self.index_of_id();
        let mut save = crate::store::fields::Save {
            index: &index,
            saved: Vec::new(),
        };
        self.visit_fields(&mut save);
        save.saved
    }

    /// Puts fields saved by `saved` (in id order) back, each value to the particle of its id
    /// wherever it is stored. Refuses a set that
    /// lacks a field every particle carries, holds one of the wrong length, or one this build
    /// does not know.
    pub fn restore_saved(&mut self, saved: Vec<SavedField>) -> Result<(), String> {
        let mut restore = crate::store::fields::Restore {
            n: self.len(),
            index: self.index_of_id(),
            saved,
            error: None,
        };
        self.visit_fields_mut(&mut restore);
        if let Some(error) = restore.error {
            return Err(error);
        }
        match restore.saved.first() {
            Some(unknown) => Err(format!(
                "the state has a field `{}` this build does not know",
                unknown.name
            )),
            None => Ok(()),
        }
    }

    /// The present `output` fields, in declaration order: the positions first.
    pub fn output_columns(&self) -> Vec<Column<'_>> {
        let mut outputs = crate::store::fields::Outputs(Vec::new());
        self.visit_fields(&mut outputs);
        outputs.0
    }

    pub fn n_boundary(&self) -> usize {
        self.len() - self.n_material
    }

    /// The store's sections as they are now (`Sections`): a copy, to be taken before the
    /// arrays are borrowed apart.
    #[inline]
    pub fn sections(&self) -> Sections {
        Sections {
            material: self.n_material,
            walls: self.n_walls,
            len: self.len(),
        }
    }

    /// The material section's indices.
    #[inline]
    pub fn material(&self) -> std::ops::Range<usize> {
        self.sections().material()
    }

    /// The wall section's indices.
    #[inline]
    pub fn walls(&self) -> std::ops::Range<usize> {
        self.sections().walls()
    }

    /// The open boundaries' buffer section's indices: the last particles.
    #[inline]
    pub fn buffers(&self) -> std::ops::Range<usize> {
        self.sections().buffers()
    }

    /// The store index of the wall particle of rank `w` in the wall section.
    #[inline]
    pub fn wall(&self, w: usize) -> usize {
        self.sections().wall(w)
    }

    /// The section particle i lies in, with its rank there if it is a wall particle.
    #[inline]
    pub fn section(&self, i: usize) -> Section {
        self.sections().section(i)
    }

    /// Appends one particle at rest with pressure 0: a material particle, or with
    /// `Kind::Boundary` a wall particle (`push_buffer` appends a buffer's).
    pub fn push(&mut self, kind: Kind, x: Vector<D>, mass: f64, rho: f64, temperature: f64) {
        debug_assert!(
            kind == Kind::Boundary || self.n_material == self.len(),
            "material particles come first"
        );
        debug_assert!(
            kind != Kind::Boundary || self.buffers().is_empty(),
            "wall particles come before the buffers'"
        );
        self.id.push(self.len());
        self.kind.push(kind);
        self.mass.push(mass);
        self.body.push((kind == Kind::Boundary) as u16);
        self.visit_fields_mut(&mut crate::store::fields::PushZero);
        *self.x.last_mut().expect("pushed") = x;
        *self.rho.last_mut().expect("pushed") = rho;
        *self.temperature.last_mut().expect("pushed") = temperature;
        if kind != Kind::Boundary {
            self.n_material += 1;
        } else {
            self.n_walls += 1;
        }
    }

    /// Appends a particle of the open boundary of body `body`, at rest with pressure 0, to
    /// the buffer section.
    pub fn push_buffer(&mut self, x: Vector<D>, mass: f64, rho: f64, temperature: f64, body: u16) {
        self.push(Kind::Boundary, x, mass, rho, temperature);
        self.n_walls -= 1;
        *self.body.last_mut().expect("just pushed") = body;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::fields::{FieldInfo, FieldValue, FieldVisitor, FieldVisitorMut, Role};

    /// A value that names its field, particle and component.
    fn tag(field: usize, particle: usize, component: usize) -> f64 {
        (1000 * field + 10 * particle + component) as f64
    }

    fn field_index(info: &FieldInfo) -> usize {
        FIELDS.iter().position(|f| f.name == info.name).unwrap()
    }

    /// Sets every value of every present field to its `tag`, particle `id[i]`.
    struct Tag(Vec<usize>);
    impl FieldVisitorMut for Tag {
        fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &mut Vec<T>) {
            let f = field_index(info);
            for (i, v) in values.iter_mut().enumerate() {
                let flat: Vec<f64> = (0..T::COMPONENTS).map(|c| tag(f, self.0[i], c)).collect();
                *v = T::from_flat(&flat)[0];
            }
        }
    }

    /// Checks that every present field of particle i holds particle `id[i]`'s tags; counts
    /// the fields seen.
    struct Check(Vec<usize>, usize);
    impl FieldVisitor<'_> for Check {
        fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &Vec<T>) {
            let f = field_index(info);
            for (i, v) in values.iter().enumerate() {
                let flat = T::flat(std::slice::from_ref(v));
                for (c, value) in flat.iter().enumerate() {
                    assert_eq!(
                        *value,
                        tag(f, self.0[i], c),
                        "{} of particle {i}",
                        info.name
                    );
                }
            }
            self.1 += 1;
        }
    }

    /// Five particles, three material, with every field present and tagged.
    fn tagged() -> Particles<2> {
        let mut p = Particles::<2>::default();
        for i in 0..5 {
            let kind = if i < 3 { Kind::Fluid } else { Kind::Boundary };
            p.push(kind, [i as f64, 0.0], 1.0, 1.0, 0.0);
        }
        p.shift = vec![[0.0; 2]; 5];
        p.transport_acceleration = vec![[0.0; 2]; 5];
        p.lambda = vec![0.0; 5];
        p.free_surface = vec![0.0; 5];
        p.fluid_force = vec![[0.0; 2]; 5];
        p.visit_fields_mut(&mut Tag(p.id.clone()));
        p
    }

    /// The sections follow one another and name each particle's: material, wall (by rank),
    /// buffer; they keep their walls when the material's count changes.
    #[test]
    fn the_sections_name_material_walls_and_buffers() {
        let mut p = tagged();
        assert_eq!((p.material(), p.walls(), p.buffers()), (0..3, 3..5, 5..5));
        p.n_walls = 1;
        assert_eq!((p.walls(), p.buffers()), (3..4, 4..5));
        assert_eq!(p.wall(0), 3);
        let sections: Vec<Section> = (0..5).map(|i| p.section(i)).collect();
        assert_eq!(
            sections,
            [
                Section::Material,
                Section::Material,
                Section::Material,
                Section::Wall(0),
                Section::Buffer
            ]
        );
        p.remove_material(&[false, true, false]);
        assert_eq!((p.material(), p.walls(), p.buffers()), (0..2, 2..3, 3..4));
        assert_eq!(p.section(2), Section::Wall(0));
        p.gather(&[0, 1, 3, 2, 3], 3);
        assert_eq!((p.walls(), p.buffers()), (3..4, 4..5));
    }

    #[test]
    fn every_field_moves_with_its_particle() {
        let mut p = tagged();
        let mut order = Permutation::default();
        order.order = vec![2, 0, 1];
        p.reorder(&mut order);
        assert_eq!(p.id, [2, 0, 1, 3, 4]);
        let mut check = Check(p.id.clone(), 0);
        p.visit_fields(&mut check);
        assert_eq!(check.1, FIELDS.len());
        // An optional field the case does not carry stays empty.
        p.shift.clear();
        p.reorder(&mut order);
        assert!(p.shift.is_empty());
    }

    #[test]
    fn a_saved_state_restores_every_field_to_the_bit_and_refuses_a_bad_one() {
        let p = tagged();
        let saved = p.saved();
        assert_eq!(saved.len(), FIELDS.len());
        let mut q = Particles::<2>::default();
        for i in 0..5 {
            q.push(Kind::Fluid, [0.0; 2], 1.0, 1.0, 0.0);
            q.id[i] = i;
        }
        q.restore_saved(saved.clone()).unwrap();
        p.visit_fields(&mut Check(q.id.clone(), 0));
        q.visit_fields(&mut Check(q.id.clone(), 0));
        // Without the optional shift: restored as absent.
        let without: Vec<_> = saved
            .iter()
            .filter(|f| f.name != "shift")
            .cloned()
            .collect();
        q.restore_saved(without).unwrap();
        assert!(q.shift.is_empty());
        let missing: Vec<_> = saved.iter().filter(|f| f.name != "rho").cloned().collect();
        assert_eq!(
            q.restore_saved(missing).unwrap_err(),
            "the state has no field `rho`"
        );
        let mut short = saved.clone();
        short[1].values.pop();
        let e = q.restore_saved(short).unwrap_err();
        assert!(
            e.contains("`velocity` holds 9 values; this case needs 10"),
            "{e}"
        );
        let mut extra = saved;
        extra.push(SavedField {
            name: "vorticity".into(),
            values: vec![0.0; 5],
        });
        let e = q.restore_saved(extra).unwrap_err();
        assert!(e.contains("`vorticity` this build does not know"), "{e}");
    }

    #[test]
    fn a_refused_step_swaps_back_exactly_the_rollback_fields() {
        let mut p = tagged();
        let mut last_good = p.rollback_copy();
        for info in FIELDS {
            let copied = match info.name {
                "x" => !last_good.x.is_empty(),
                "velocity" => !last_good.v.is_empty(),
                "rho" => !last_good.rho.is_empty(),
                "p" => !last_good.p.is_empty(),
                "T" => !last_good.temperature.is_empty(),
                "acceleration" => !last_good.acceleration.is_empty(),
                "density_rate" => !last_good.density_rate.is_empty(),
                "temperature_rate" => !last_good.temperature_rate.is_empty(),
                "shift" => !last_good.shift.is_empty(),
                "transport_acceleration" => !last_good.transport_acceleration.is_empty(),
                "lambda" => !last_good.lambda.is_empty(),
                "free_surface" => !last_good.free_surface.is_empty(),
                "fluid_force" => !last_good.fluid_force.is_empty(),
                other => panic!("a field this test does not know: {other}"),
            };
            assert_eq!(copied, info.has(Role::Rollback), "{}", info.name);
        }
        p.x[0][0] = -1.0;
        p.p[0] = -1.0;
        p.swap_rollback(&mut last_good);
        assert_eq!((p.x[0][0], last_good.x[0][0]), (tag(0, 0, 0), -1.0));
        assert_eq!(
            (p.p[0], last_good.p[0]),
            (tag(3, 0, 0), -1.0),
            "p is rolled back: EDAC evolves it"
        );
    }

    #[test]
    fn positions_come_first_and_the_contract_columns_before_the_optional_ones() {
        assert_eq!(FIELDS[0].name, "x");
        let p = tagged();
        let columns = p.output_columns();
        assert_eq!(
            columns[0].info.name, "x",
            "VTU writes the first column as the points"
        );
        let names: Vec<&str> = columns.iter().flat_map(|c| c.names()).copied().collect();
        assert_eq!(
            names,
            [
                "x",
                "y",
                "vx",
                "vy",
                "rho",
                "p",
                "T",
                "shift_x",
                "shift_y",
                "lambda",
                "free_surface"
            ]
        );
    }
}
