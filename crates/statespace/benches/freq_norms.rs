//! Benchmarks of the frequency response and the H∞ norm on seeded random
//! stable systems (`statespace::testing::random_system`).
//!
//! `cargo bench -p statespace --bench freq_norms -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use statespace::testing::random_system;
use statespace::{freqresp, hinf_norm, logspace, TimeDomain};
use std::hint::black_box;

fn bench_hinf(c: &mut Criterion) {
    let mut group = c.benchmark_group("hinf_norm");
    group.sample_size(10);
    for &(n, m, p) in &[(10, 2, 2), (50, 4, 4), (200, 40, 3)] {
        let g = random_system(42, n, m, p, TimeDomain::Continuous);
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("n{n}_m{m}_p{p}")),
            &g,
            |b, g| b.iter(|| hinf_norm(black_box(g)).expect("stable")),
        );
    }
    let g = random_system(42, 50, 4, 4, TimeDomain::Discrete { ts: 0.01 });
    group.bench_with_input(
        BenchmarkId::from_parameter("discrete_n50_m4_p4"),
        &g,
        |b, g| b.iter(|| hinf_norm(black_box(g)).expect("stable")),
    );
    group.finish();
}

fn bench_freqresp(c: &mut Criterion) {
    let mut group = c.benchmark_group("freqresp_1000");
    group.sample_size(10);
    let w = logspace(-2.0, 3.0, 1000);
    for &(n, m, p) in &[(10, 2, 2), (50, 4, 4), (200, 40, 3)] {
        let g = random_system(7, n, m, p, TimeDomain::Continuous);
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("n{n}_m{m}_p{p}")),
            &g,
            |b, g| b.iter(|| freqresp(black_box(g), black_box(&w)).expect("no pole on the grid")),
        );
    }
    group.finish();
}

criterion_group!(benches, bench_hinf, bench_freqresp);
criterion_main!(benches);
