//! `memory::PeakTracker` counts the heap bytes in use and their peak (sph bench's peak memory
//! per particle).

use sph::base::memory::{PeakTracker, mark, peak_since};

#[global_allocator]
static A: PeakTracker = PeakTracker;

#[test]
fn the_peak_counts_allocations_growth_and_frees() {
    let m = mark();
    let big = vec![1u8; 10 << 20];
    let mut grown: Vec<u64> = Vec::new();
    for k in 0..(1u64 << 20) {
        grown.push(k);
    }
    // 10 MiB, then 8 MiB more grown by reallocation (the peak of growing holds old and new).
    let peak = peak_since(m).unwrap();
    assert!(peak >= (18 << 20), "{peak}");
    assert!(peak < (40 << 20), "{peak}");
    drop(big);
    drop(grown);
    // Freed: a new mark starts from what is in use now, and a small allocation is small.
    let m = mark();
    let small = vec![0u8; 1000];
    let peak = peak_since(m).unwrap();
    assert!((1000..(1 << 20)).contains(&peak), "{peak}");
    drop(small);
}
