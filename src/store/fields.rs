//! The field registry. Every per-particle field is declared once, in the `particle_fields!`
//! table of src/store/particles.rs, with its name, its rank and its roles; what a field needs
//! besides its formulas follows from that line:
//!
//! - storage: one array in `Particles` over every particle (material first, then boundary),
//!   grown by `Particles::push`;
//! - reordering: the fluid solver stores its particles in cell order (`Particles::reorder`);
//! - rollback: a `rollback` field is double-buffered (`Particles::swap_rollback`), so that a
//!   refused step goes back to the last good state;
//! - checkpoint: every field is saved and restored by name (`Particles::saved`,
//!   `Particles::restore_saved`), so a restart continues to the bit;
//! - output: an `output` field is a column of final.csv and an array of the VTU snapshots
//!   (`Particles::output_columns`);
//! - presence: an `optional` field is carried only where a case asks for it (it is empty
//!   otherwise, and every role skips it): the shift of `particles.shifting`, later the
//!   temperature of a fluid that conducts heat or the transport velocity.
//!
//! Per-step scratch that a state does not depend on (the fluid's packed records, the FPM
//! fallback flags) is not a field: it is rebuilt from the fields.

use crate::base::vector::{Vector, from_slice};

/// What a declared field does besides holding values (see the module header).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Rollback,
    Output,
    Optional,
}

/// One line of the registry.
#[derive(Debug)]
pub struct FieldInfo {
    /// The field's name in checkpoints and VTU snapshots.
    pub name: &'static str,
    /// Its final.csv column: one name, or one per axis.
    pub columns: &'static [&'static str],
    pub roles: &'static [Role],
}

impl FieldInfo {
    pub fn has(&self, role: Role) -> bool {
        self.roles.contains(&role)
    }
}

/// The value a particle holds of a field: a scalar or a vector of D components.
pub trait FieldValue: Copy + Send + Sync + 'static {
    const COMPONENTS: usize;
    fn zero() -> Self;
    fn flat(values: &[Self]) -> &[f64];
    fn from_flat(flat: &[f64]) -> Vec<Self>;
}

impl FieldValue for f64 {
    const COMPONENTS: usize = 1;
    fn zero() -> Self {
        0.0
    }
    fn flat(values: &[Self]) -> &[f64] {
        values
    }
    fn from_flat(flat: &[f64]) -> Vec<Self> {
        flat.to_vec()
    }
}

impl<const D: usize> FieldValue for Vector<D> {
    const COMPONENTS: usize = D;
    fn zero() -> Self {
        [0.0; D]
    }
    fn flat(values: &[Self]) -> &[f64] {
        values.as_flattened()
    }
    fn from_flat(flat: &[f64]) -> Vec<Self> {
        flat.chunks_exact(D).map(from_slice).collect()
    }
}

/// An operation on each declared field in turn (`Particles::visit_fields`). It sees the
/// `Vec`, not a slice, so that it can count capacities.
#[allow(clippy::ptr_arg)]
pub trait FieldVisitor<'a> {
    fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &'a Vec<T>);
}

/// An operation that may change each declared field (`Particles::visit_fields_mut`).
pub trait FieldVisitorMut {
    fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &mut Vec<T>);
}

/// One field of a checkpoint: its values in id order, vectors flattened particle-major.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedField {
    pub name: String,
    pub values: Vec<f64>,
}

/// An output field's values, flattened: particle i's are
/// `values[i * components..(i + 1) * components]`.
pub struct Column<'a> {
    pub info: &'static FieldInfo,
    pub components: usize,
    pub values: &'a [f64],
}

impl Column<'_> {
    pub fn of(&self, i: usize) -> &[f64] {
        &self.values[i * self.components..(i + 1) * self.components]
    }

    /// The final.csv names of its columns.
    pub fn names(&self) -> &'static [&'static str] {
        &self.info.columns[..self.components]
    }
}

/// Declares the particle store: the structural arrays every particle has (id, kind, mass,
/// body), then one array per registry line
/// `/// doc` `name: Type => "saved name" ["column", ...] [Role, ...]`,
/// and the visitors every operation of this module is written with.
macro_rules! particle_fields {
    ($(
        $(#[$doc:meta])*
        $field:ident : $ty:ty => $name:literal [$($column:literal),+] [$($role:ident),*]
    ),+ $(,)?) => {
        /// The particle store: struct of arrays, material particles first
        /// (`0..n_material`), then boundary particles. `id` is the particle's stable number
        /// in the output files; the fluid solver stores its material particles in cell order
        /// (`Simulation`), so index and id differ. The arrays after `n_walls` are the
        /// registry's fields (src/store/fields.rs).
        #[derive(Debug, Clone, Default)]
        pub struct Particles<const D: usize> {
            pub id: Vec<usize>,
            pub kind: Vec<Kind>,
            pub mass: Vec<f64>,
            /// The body each particle belongs to (`Core::body_names`): v1 cases have
            /// two, 0 the material and 1 the boundary; v2 cases index `Case::bodies`.
            pub body: Vec<u16>,
            /// Particles `0..n_material` are material (fluid, solid or elastic); the rest are
            /// boundary: first the walls, then the open boundaries' buffers
            /// (`Particles::section`).
            pub n_material: usize,
            /// The wall section's particles, after the material (`Particles::walls`).
            pub n_walls: usize,
            $( $(#[$doc])* pub $field: Vec<$ty>, )+
        }

        /// The registry, in declaration order.
        pub const FIELDS: &[$crate::store::fields::FieldInfo] = &[$(
            $crate::store::fields::FieldInfo {
                name: $name,
                columns: &[$($column),+],
                roles: &[$($crate::store::fields::Role::$role),*],
            },
        )+];

        impl<const D: usize> Particles<D> {
            /// `visitor` on every field, in declaration order.
            #[allow(unused_assignments)]
            pub fn visit_fields<'a>(&'a self, visitor: &mut impl $crate::store::fields::FieldVisitor<'a>) {
                let mut k = 0;
                $( visitor.visit(&FIELDS[k], &self.$field); k += 1; )+
            }

            /// `visitor` on every field, in declaration order, with leave to change it.
            #[allow(unused_assignments)]
            pub fn visit_fields_mut(&mut self, visitor: &mut impl $crate::store::fields::FieldVisitorMut) {
                let mut k = 0;
                $( visitor.visit(&FIELDS[k], &mut self.$field); k += 1; )+
            }

            /// Exchanges every `rollback` field with `other`'s (the last good state): O(1).
            #[allow(unused_assignments)]
            pub fn swap_rollback(&mut self, other: &mut Self) {
                let mut k = 0;
                $(
                    if FIELDS[k].has($crate::store::fields::Role::Rollback) {
                        std::mem::swap(&mut self.$field, &mut other.$field);
                    }
                    k += 1;
                )+
            }

            /// Copies the `rollback` fields into `other` (reusing its storage).
            #[allow(unused_assignments)]
            pub fn copy_rollback_into(&self, other: &mut Self) {
                let mut k = 0;
                $(
                    if FIELDS[k].has($crate::store::fields::Role::Rollback) {
                        other.$field.clone_from(&self.$field);
                    }
                    k += 1;
                )+
            }

            /// A copy of the `rollback` fields only (the rest empty): the last good state.
            #[allow(unused_assignments)]
            pub fn rollback_copy(&self) -> Self {
                let mut copy = Self::default();
                let mut k = 0;
                $(
                    if FIELDS[k].has($crate::store::fields::Role::Rollback) {
                        copy.$field = self.$field.clone();
                    }
                    k += 1;
                )+
                copy
            }
        }
    };
}
pub(crate) use particle_fields;

/// Applies `order` to every field that is present.
pub(crate) struct Reorder<'a>(pub &'a mut crate::base::permutation::Permutation);

impl FieldVisitorMut for Reorder<'_> {
    fn visit<T: FieldValue>(&mut self, _: &'static FieldInfo, values: &mut Vec<T>) {
        if !values.is_empty() {
            self.0.apply(values);
        }
    }
}

/// Drops the entries whose flag in `gone` is true (`gone` covers the first `gone.len()`
/// entries, the material particles; the rest stay), keeping the others' order.
pub(crate) fn retain<T>(values: &mut Vec<T>, gone: &[bool]) {
    let mut k = 0;
    values.retain(|_| {
        let keep = k >= gone.len() || !gone[k];
        k += 1;
        keep
    });
}

/// Drops the removed material particles from every field that is present.
pub(crate) struct Remove<'a>(pub &'a [bool]);

impl FieldVisitorMut for Remove<'_> {
    fn visit<T: FieldValue>(&mut self, _: &'static FieldInfo, values: &mut Vec<T>) {
        if !values.is_empty() {
            retain(values, self.0);
        }
    }
}

/// Rearranges every present field (`Particles::gather`).
pub(crate) struct Gather<'a>(pub &'a [usize]);

impl FieldVisitorMut for Gather<'_> {
    fn visit<T: FieldValue>(&mut self, _: &'static FieldInfo, values: &mut Vec<T>) {
        if !values.is_empty() {
            *values = self.0.iter().map(|&i| values[i]).collect();
        }
    }
}

/// Appends a zero to every field a particle always carries.
pub(crate) struct PushZero;

impl FieldVisitorMut for PushZero {
    fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &mut Vec<T>) {
        if !info.has(Role::Optional) {
            values.push(T::zero());
        }
    }
}

/// Bytes held by the fields (their capacities).
#[derive(Default)]
pub(crate) struct Bytes(pub usize);

impl FieldVisitor<'_> for Bytes {
    fn visit<T: FieldValue>(&mut self, _: &'static FieldInfo, values: &Vec<T>) {
        self.0 += values.capacity() * std::mem::size_of::<T>();
    }
}

/// Every present field in the order `index` gives (id order: `index[id]` is where particle
/// `id` is stored).
pub(crate) struct Save<'a> {
    pub index: &'a [usize],
    pub saved: Vec<SavedField>,
}

impl FieldVisitor<'_> for Save<'_> {
    fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &Vec<T>) {
        if values.is_empty() {
            return;
        }
        let values = self
            .index
            .iter()
            .flat_map(|&i| T::flat(std::slice::from_ref(&values[i])).iter().copied())
            .collect();
        self.saved.push(SavedField {
            name: info.name.to_string(),
            values,
        });
    }
}

/// Puts saved fields (in id order) in place, `n` particles, the k-th smallest id's values at
/// `index[k]`: every field the store always carries must be there; an optional field that is
/// absent becomes empty.
pub(crate) struct Restore {
    pub n: usize,
    pub index: Vec<usize>,
    pub saved: Vec<SavedField>,
    pub error: Option<String>,
}

impl FieldVisitorMut for Restore {
    fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &mut Vec<T>) {
        if self.error.is_some() {
            return;
        }
        let Some(k) = self.saved.iter().position(|s| s.name == info.name) else {
            if info.has(Role::Optional) {
                values.clear();
            } else {
                self.error = Some(format!("the state has no field `{}`", info.name));
            }
            return;
        };
        let saved = self.saved.swap_remove(k);
        let want = self.n * T::COMPONENTS;
        if saved.values.len() != want {
            self.error = Some(format!(
                "the state's field `{}` holds {} values; this case needs {want} ({} particles)",
                info.name,
                saved.values.len(),
                self.n
            ));
            return;
        }
        let flat = T::from_flat(&saved.values);
        values.clear();
        values.resize(self.n, T::zero());
        for (k, value) in flat.into_iter().enumerate() {
            values[self.index[k]] = value;
        }
    }
}

/// The present `output` fields, in declaration order.
pub(crate) struct Outputs<'a>(pub Vec<Column<'a>>);

impl<'a> FieldVisitor<'a> for Outputs<'a> {
    fn visit<T: FieldValue>(&mut self, info: &'static FieldInfo, values: &'a Vec<T>) {
        if info.has(Role::Output) && !values.is_empty() {
            self.0.push(Column {
                info,
                components: T::COMPONENTS,
                values: T::flat(values),
            });
        }
    }
}
