//! Criterion benchmarks of the Riccati solvers and the designs built on them.
//! Seeded inputs; setup outside `iter`. Sizes as in issue 3: random A/√n,
//! m = n/5, Q = I, R = I.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DMatrix;
use statespace::testing::Lcg;
use std::hint::black_box;

fn data(n: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut g = Lcg::new(seed);
    let m = (n / 5).max(1);
    let a = g.matrix(n, n) / (n as f64).sqrt();
    let b = g.matrix(n, m);
    (a, b, DMatrix::identity(n, n), DMatrix::identity(m, m))
}

fn bench_are(c: &mut Criterion) {
    let mut grp = c.benchmark_group("are");
    grp.sample_size(10);
    for &n in &[10usize, 50, 200] {
        let (a, b, q, r) = data(n, 7 + n as u64);
        grp.bench_with_input(BenchmarkId::new("dare", n), &n, |bch, _| {
            bch.iter(|| black_box(riccati::dare(&a, &b, &q, &r, None).map(|s| s.x[(0, 0)])))
        });
        grp.bench_with_input(BenchmarkId::new("care", n), &n, |bch, _| {
            bch.iter(|| black_box(riccati::care(&a, &b, &q, &r, None).map(|s| s.x[(0, 0)])))
        });
    }
    grp.finish();
}

criterion_group!(benches, bench_are);
criterion_main!(benches);
