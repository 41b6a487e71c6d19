//! Benchmarks of the analysis module at n = 10, 50, 200 on seeded random
//! stable systems (`statespace::testing::random_system`): transmission zeros
//! (strictly proper 2×2, so the pencil reduction has work to do), minimal
//! realisation (two orthogonal staircases), and the stabilisability test
//! with a single input (the staircase's worst case: one state per step).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DMatrix;
use statespace::testing::random_system;
use statespace::{is_stabilizable, minreal, tzeros, StateSpace, TimeDomain};
use std::hint::black_box;

const SIZES: [usize; 3] = [10, 50, 200];

fn strictly_proper(seed: u64, n: usize, m: usize, p: usize) -> StateSpace {
    let g = random_system(seed, n, m, p, TimeDomain::Continuous);
    let (a, b, c, _) = g.into_parts();
    StateSpace::new(a, b, c, DMatrix::zeros(p, m)).expect("consistent")
}

fn bench_tzeros(c: &mut Criterion) {
    let mut g = c.benchmark_group("tzeros");
    for &n in &SIZES {
        let sys = strictly_proper(11, n, 2, 2);
        g.bench_with_input(BenchmarkId::from_parameter(n), &sys, |bch, s| {
            bch.iter(|| tzeros(black_box(s)).expect("tzeros"))
        });
    }
    g.finish();
}

fn bench_minreal(c: &mut Criterion) {
    let mut g = c.benchmark_group("minreal");
    for &n in &SIZES {
        let sys = random_system(12, n, 2, 2, TimeDomain::Continuous);
        g.bench_with_input(BenchmarkId::from_parameter(n), &sys, |bch, s| {
            bch.iter(|| minreal(black_box(s), None).expect("minreal"))
        });
    }
    g.finish();
}

fn bench_stabilizable(c: &mut Criterion) {
    let mut g = c.benchmark_group("is_stabilizable_single_input");
    for &n in &SIZES {
        let sys = random_system(13, n, 1, 1, TimeDomain::Continuous);
        g.bench_with_input(BenchmarkId::from_parameter(n), &sys, |bch, s| {
            bch.iter(|| {
                is_stabilizable(
                    black_box(s.a()),
                    black_box(s.b()),
                    TimeDomain::Continuous,
                    None,
                )
                .expect("staircase")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_tzeros, bench_minreal, bench_stabilizable);
criterion_main!(benches);
