//! Micro-benchmarks of the engine's hot paths, single-threaded, on the benchmark bicycle of
//! Meijaard et al. (2007): what one design of a sweep costs.
//!
//! Run with `cargo bench --bench engine`. Targets: the weave and capsize speeds of one design from its
//! benchmark parameters under 300 ns, the eigenvalues at one speed under 400 ns, the full analysis
//! of one design (every interval, double root and bounded interval, margins) under 8 µs.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use whipple::bike::Benchmark;
use whipple::eigen;
use whipple::linear::Matrices;
use whipple::stability::{self, CharPoly, MarginOptions};

/// The four benchmarks. Inputs pass through `black_box` so nothing is computed at compile time.
fn engine(c: &mut Criterion) {
    let bike = Benchmark::meijaard2007();

    // (a) The fast path of a sweep: parameters → matrices → characteristic polynomial → weave and
    // capsize speeds over [0, 10] m/s (closed-form roots, no eigenvalues).
    c.bench_function("weave and capsize speeds for one design", |b| {
        b.iter(|| {
            let m = Matrices::from_benchmark(black_box(&bike));
            let cp = CharPoly::new(&m);
            stability::critical_speeds(&cp, black_box(0.0), black_box(10.0))
        })
    });

    // (b) Everything for one design: stable intervals, double roots and margins (default options).
    c.bench_function("full analysis for one design", |b| {
        b.iter(|| {
            let m = Matrices::from_benchmark(black_box(&bike));
            whipple::analysis::analyze(
                &m,
                black_box(0.0),
                black_box(10.0),
                MarginOptions::default(),
            )
        })
    });

    // (b') What a study computes per design with `margins = true` and `double_roots = true`: the
    // stable set, the first double root, the exact max_stability and the bounded set, without
    // allocating (the path of `studies/bench-1e6-margins.toml`).
    let spec = whipple::analysis::AnalysisSpec {
        speed_from: 0.0,
        speed_to: 10.0,
        margins: true,
        double_roots: true,
        eigen_speeds: Vec::new(),
        margin_options: MarginOptions::default(),
        control: None,
        simulate: None,
        nonlinear: None,
        basin: None,
    };
    c.bench_function(
        "margins and double roots for one design (study path)",
        |b| {
            b.iter(|| {
                let m = Matrices::from_benchmark(black_box(&bike));
                let cp = CharPoly::new(&m);
                whipple::analysis::Summary::of(&m, &cp, black_box(&spec))
            })
        },
    );

    // (c) The eigenvalues at one speed, from a characteristic polynomial computed once.
    let cp = CharPoly::new(&Matrices::from_benchmark(&bike));
    c.bench_function("eigenvalues at one speed", |b| {
        b.iter(|| eigen::eigenvalues(black_box(&cp), black_box(5.0)))
    });

    // (d) The matrices alone.
    c.bench_function("matrices from benchmark parameters", |b| {
        b.iter(|| Matrices::from_benchmark(black_box(&bike)))
    });
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts, which build machines often lack (it
    // panics with FontUnavailable); the numbers are in the terminal output and target/criterion.
    config = Criterion::default().without_plots();
    targets = engine
}
criterion_main!(benches);
