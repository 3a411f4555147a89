//! Peak heap use. `PeakTracker` is a global allocator over the system's that counts the bytes
//! in use and the most ever in use; the `sph` binary installs it, and `sph bench` reports each
//! benchmark's peak per particle (set-up included: lattice, lists, the conduction operator's
//! assembly). In a program that does not install it the counters stay at 0 and `peak_since`
//! returns `None`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// The system allocator, counting. Install with
/// `#[global_allocator] static A: sph::base::memory::PeakTracker = sph::base::memory::PeakTracker;`.
pub struct PeakTracker;

fn grew(bytes: usize) {
    let now = IN_USE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

fn shrank(bytes: usize) {
    IN_USE.fetch_sub(bytes, Ordering::Relaxed);
}

// SAFETY: every call is forwarded unchanged to `System`; the counters only observe sizes.
unsafe impl GlobalAlloc for PeakTracker {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        shrank(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size > layout.size() {
                grew(new_size - layout.size());
            } else {
                shrank(layout.size() - new_size);
            }
        }
        p
    }
}

/// A mark to measure a peak from: the bytes in use now, which also become the peak so far.
#[derive(Debug, Clone, Copy)]
pub struct Mark(usize);

pub fn mark() -> Mark {
    let now = IN_USE.load(Ordering::Relaxed);
    PEAK.store(now, Ordering::Relaxed);
    Mark(now)
}

/// The most bytes in use since `mark` beyond those in use at it; `None` when `PeakTracker` is
/// not the global allocator.
pub fn peak_since(mark: Mark) -> Option<usize> {
    let peak = PEAK.load(Ordering::Relaxed);
    (peak > 0).then(|| peak.saturating_sub(mark.0))
}
