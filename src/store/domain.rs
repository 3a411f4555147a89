//! The domain's periodic sides: positions brought back into it.

use crate::base::vector::Vector;
use crate::case::Case;

/// Positions brought back into the domain across its periodic sides (those that moved past
/// one by less than a period), hoisted out of the particle loops.
#[derive(Debug, Clone, Copy)]
pub struct PeriodicWrap<const D: usize> {
    min: Vector<D>,
    max: Vector<D>,
    periodic: [bool; D],
}

impl<const D: usize> PeriodicWrap<D> {
    pub fn of(case: &Case) -> Self {
        PeriodicWrap {
            min: std::array::from_fn(|k| case.domain.min[k]),
            max: std::array::from_fn(|k| case.domain.max[k]),
            periodic: std::array::from_fn(|k| case.is_periodic(k)),
        }
    }

    #[inline(always)]
    pub fn apply(&self, mut x: Vector<D>) -> Vector<D> {
        for k in 0..D {
            if self.periodic[k] {
                let length = self.max[k] - self.min[k];
                if x[k] >= self.max[k] {
                    x[k] -= length;
                } else if x[k] < self.min[k] {
                    x[k] += length;
                }
            }
        }
        x
    }
}
