//! Benchmarks of the nonlinear bicycle, single-threaded, on the benchmark bicycle of Meijaard et
//! al. (2007): one evaluation of the right-hand side, one 10 s simulation at the seed's case
//! (4.6 m/s, lean rate 0.5 rad/s, no input), and one basin column (bisection on the lean-rate kick
//! at 4.6 m/s to 0.001 rad/s, 10 s runs).
//!
//! Run with `cargo bench --bench nonlinear`. Targets: ≤ 2 µs per right-hand side, ≤ 5 ms per 10 s
//! simulation, a basin column fast enough for 10⁵ designs in under an hour on 2 cores (≤ 72 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use whipple::bike::Benchmark;
use whipple::control::simulate::Simulation;
use whipple::nonlinear::Whipple;
use whipple::nonlinear::recovery::{BasinSpec, Direction, basin};
use whipple::nonlinear::simulate::{Inputs, State, Tolerances, derivative, simulate};

fn nonlinear(c: &mut Criterion) {
    let model = Whipple::new(&Benchmark::meijaard2007());
    // A state away from upright: roll 0.1 rad, steer 0.05 rad, rates 0.3 and −0.2 rad/s, 4.6 m/s.
    let y = State::from([0.0, 0.0, 0.2, 0.1, 0.05, 0.0, 0.0, 0.3, -0.2, 4.6]);
    let none = Inputs {
        lean: 0.0,
        steer: 0.0,
        gain: [0.0; 4],
    };
    c.bench_function("nonlinear right-hand side (with the normal forces)", |b| {
        b.iter(|| derivative(black_box(&model), black_box(&y), black_box(&none)))
    });
    c.bench_function("nonlinear accelerations alone", |b| {
        b.iter(|| {
            model.motion(
                black_box(0.1),
                black_box(0.05),
                black_box([0.3, -0.2, 4.6]),
                whipple::nonlinear::Torques {
                    lean: 0.0,
                    steer: 0.0,
                },
            )
        })
    });
    let sim = Simulation {
        speed: 4.6,
        initial: [0.0, 0.0, 0.5, 0.0],
        duration: 10.0,
        step: 0.01,
        ..Default::default()
    };
    c.bench_function("nonlinear 10 s simulation, seed's case (rtol 1e-12)", |b| {
        b.iter(|| simulate(black_box(&model), black_box(&sim), Tolerances::FINE))
    });
    c.bench_function(
        "nonlinear 10 s simulation, seed's case (rtol 1e-9, studies)",
        |b| b.iter(|| simulate(black_box(&model), black_box(&sim), Tolerances::STUDY)),
    );
    let spec = BasinSpec {
        speed: 4.6,
        direction: Direction::LeanRate,
        max: 10.0,
        tolerance: 1e-3,
        duration: 10.0,
        band: 0.1,
    };
    let mut group = c.benchmark_group("basin");
    group.sample_size(10);
    group.bench_function("one basin column (lean rate to 0.001 rad/s)", |b| {
        b.iter(|| basin(black_box(&model), black_box(&spec)))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotters backend needs system fonts (see benches/engine.rs).
    config = Criterion::default().without_plots();
    targets = nonlinear
}
criterion_main!(benches);
