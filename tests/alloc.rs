//! The speeds-only path allocates nothing for a valid design (`src/run/design.rs`'s module
//! documentation): benchmark parameters → matrices → characteristic polynomial → closed-form stable
//! intervals, with no margins, no double roots and no eigenvalue table.
//!
//! Its own test binary: a global allocator applies to a whole binary, and this one counts the
//! allocations of each thread (a `thread_local!` counter with a const initializer, so that counting
//! allocates nothing itself). The designs are evaluated as a run's chunk evaluates them
//! (`src/run/execute.rs`): the cursor stepped, the parameter values appended, then
//! [`whipple::run::evaluate_design`].

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use whipple::analysis::{EigenRow, Status};
use whipple::study::{Limits, Study};

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting the allocations (and reallocations) of each thread.
struct Counting;

fn counted() {
    // `try_with`: a thread's last allocations may come after its counter is gone.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call is passed on to `System` unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        // SAFETY: the caller's contract is `System`'s.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        counted();
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        // SAFETY: as `alloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as `alloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations of this thread so far.
fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// A study of 8 × 8 × 5 = 320 valid designs around the benchmark bike, with `analysis` as its
/// `[analysis]` table.
fn study(analysis: &str) -> Study {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/alloc.toml");
    let text = format!(
        "name = \"alloc\"\nbike = \"../bikes/benchmark.toml\"\n\
         [[axis]]\nparam = \"c\"\nlinspace = {{ from = 0.04, to = 0.12, count = 8 }}\n\
         [[axis]]\nparam = \"lam_deg\"\nlinspace = {{ from = 10.0, to = 25.0, count = 8 }}\n\
         [[axis]]\nparam = \"w\"\nlinspace = {{ from = 0.9, to = 1.2, count = 5 }}\n\
         [analysis]\n{analysis}\n"
    );
    Study::from_toml_str(&text, &path, Limits::default()).expect("the study loads")
}

/// The allocations of evaluating every design of `study` after the first (evaluated once before,
/// to warm up), as a run's chunk does; every design must be analysed.
fn allocations_of_designs(study: &Study) -> u64 {
    let n = study.designs();
    let mut bike = study.base.clone();
    let mut cursor = study.cursor(0);
    study.apply(&cursor, &mut bike);
    let mut values: Vec<f64> = Vec::with_capacity(study.param_count());
    let mut eigen: Vec<EigenRow> = Vec::new();
    let mut extra: Vec<f64> = Vec::new();
    let mut records = Vec::with_capacity(n as usize);
    let mut evaluate = |cursor: &whipple::study::Cursor, bike: &whipple::bike::Bike| {
        values.clear();
        study.values_into(cursor, &mut values);
        whipple::run::evaluate_design(
            study,
            &study.analysis,
            bike,
            &values,
            cursor.index,
            &mut eigen,
            Some(&mut extra),
        )
    };
    // The warm-up: anything made once (a thread's first use of a cache) is made here.
    records.push(evaluate(&cursor, &bike));
    let before = allocations();
    for _ in 1..n {
        study.step(&mut cursor, &mut bike);
        records.push(evaluate(&cursor, &bike));
    }
    let counted = allocations() - before;
    assert_eq!(records.len() as u64, n);
    for (i, r) in records.iter().enumerate() {
        assert_eq!(r.status, Status::Ok, "design {i}: {:?}", r.reason);
    }
    counted
}

#[test]
fn the_speeds_only_path_allocates_nothing_for_a_valid_design() {
    let s = study("speeds = { from = 0.0, to = 10.0 }");
    assert!(!s.analysis.margins && !s.analysis.double_roots && s.analysis.eigen_speeds.is_empty());
    let n = allocations_of_designs(&s);
    assert_eq!(n, 0, "{n} allocations in {} designs", s.designs() - 1);
}

#[test]
fn the_counter_counts_the_allocations_of_the_eigenvalue_table() {
    // The control case: the counter sees an allocation of this thread, and the eigenvalue table's
    // rows, which a design appends to a growing list, allocate.
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(4));
    assert_eq!(allocations() - before, 1);
    drop(v);
    let s = study("eigenvalues = { count = 5 }");
    let n = allocations_of_designs(&s);
    assert!(
        n > 0,
        "the counter saw no allocation with an eigenvalue table"
    );
}
