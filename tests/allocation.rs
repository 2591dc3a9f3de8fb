//! The implicit ride step allocates nothing once it has run for a while (issue 9: the
//! step "allocation-free"): a global allocator counts the heap over 400 steps of
//! `smoke_short`'s ride (0.2 s at 5e-4 s, with Jacobian refreshes), after 400 steps that
//! let every buffer reach its size. What may allocate and is kept out of the window:
//! rapier's pair finding (its broad phase allocates when it reports new pairs or
//! rebalances its tree, 15 times in these 400 steps) and the symbolic analysis of a new
//! contact pattern. Its own binary,
//! so no other test's allocations are counted.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use trackdyn::scenario::study::starting_state;
use trackdyn::sim::Stepper;

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

#[test]
fn implicit_ride_steps_allocate_nothing() {
    let scenario = common::implicit_smoke(0.4, Vec::new());
    let p = scenario.prepare().unwrap();
    let (mut state, _) = starting_state(&scenario, &p).unwrap();
    let mut ride = scenario.ride(&p, &mut state).unwrap();
    let mut stepper = Stepper::new(p.integrator(), &ride.mechanism, state.t_s, f64::INFINITY);
    for _ in 0..400 {
        stepper.step(&ride, &mut state).unwrap();
    }
    // rapier's broad phase allocates now and then, and a new contact pattern needs a new
    // symbolic analysis: the window keeps the pairs found last, and opens once a refresh
    // has analysed their pattern.
    ride.mechanism.contact.as_mut().unwrap().pair_period_s = f64::INFINITY;
    let refreshes = stepper.integ.stats().jacobian_refreshes;
    while stepper.integ.stats().jacobian_refreshes == refreshes {
        stepper.step(&ride, &mut state).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let stats = stepper.integ.stats();
    for _ in 0..400 {
        stepper.step(&ride, &mut state).unwrap();
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    let after = stepper.integ.stats();
    // The window holds what could allocate: matrix refreshes (121 of them when written).
    assert!(after.jacobian_refreshes > stats.jacobian_refreshes);
    assert_eq!(after.symbolic_analyses, stats.symbolic_analyses);
    assert_eq!(allocations, 0, "heap allocations in 400 ride steps");
}
