//! Storing particles in a new order in place: `Permutation` applies one order to any number of
//! arrays by following its cycles, with one reusable scratch buffer, so the fluid solver can
//! put its particles in cell order at every list rebuild without allocating.

/// An order `order` (a permutation of 0..n: new element k is old element `order[k]`) and the
/// scratch that applying it in place needs.
#[derive(Debug, Clone, Default)]
pub struct Permutation {
    pub order: Vec<u32>,
    visited: Vec<bool>,
}

impl Permutation {
    /// Whether the order leaves every element in place.
    pub fn is_identity(&self) -> bool {
        self.order.iter().enumerate().all(|(k, &o)| o as usize == k)
    }

    /// values[k] = old values[order[k]] for k < order.len(); elements past it stay.
    pub fn apply<T: Copy>(&mut self, values: &mut [T]) {
        let n = self.order.len();
        self.visited.clear();
        self.visited.resize(n, false);
        for start in 0..n {
            if self.visited[start] {
                continue;
            }
            // Walk the cycle start <- order[start] <- ...; each value moves once.
            let first = values[start];
            let mut k = start;
            loop {
                self.visited[k] = true;
                let from = self.order[k] as usize;
                if from == start {
                    values[k] = first;
                    break;
                }
                values[k] = values[from];
                k = from;
            }
        }
    }
}

/// A random order of 0..n (Fisher-Yates, from `seed`): what a flow that has mixed its particles
/// looks like in memory, for tests and benchmarks of the storage order.
pub fn random_order(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = crate::base::rng::SplitMix64::new(seed);
    let mut order: Vec<u32> = (0..n as u32).collect();
    for k in (1..n).rev() {
        order.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn applies_any_order_and_leaves_the_tail() {
        for n in [0usize, 1, 2, 5, 100] {
            let order = random_order(n, 7);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert!(sorted.iter().enumerate().all(|(k, &o)| o as usize == k));
            let old: Vec<usize> = (0..n + 3).map(|k| 10 * k).collect();
            let mut values = old.clone();
            let mut p = Permutation {
                order: order.clone(),
                ..Default::default()
            };
            p.apply(&mut values);
            for k in 0..n {
                assert_eq!(values[k], old[order[k] as usize]);
            }
            assert_eq!(values[n..], old[n..]);
            // Twice on a second array with the same scratch.
            let mut again = old.clone();
            p.apply(&mut again);
            assert_eq!(again, values);
        }
        let identity = Permutation {
            order: vec![0, 1, 2],
            ..Default::default()
        };
        assert!(identity.is_identity());
        assert!(
            !Permutation {
                order: vec![1, 0],
                ..Default::default()
            }
            .is_identity()
        );
    }
}
