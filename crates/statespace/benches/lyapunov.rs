//! Benchmarks of the real Schur form, its reordering, and the Lyapunov /
//! Stein solvers at n = 10, 50, 200 on seeded random stable systems.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use statespace::testing::random_system;
use statespace::{dlyap, lyap, ordschur_by, schur, sylvester, TimeDomain};
use std::hint::black_box;

const SIZES: [usize; 3] = [10, 50, 200];

fn bench_schur(c: &mut Criterion) {
    let mut g = c.benchmark_group("schur");
    for &n in &SIZES {
        let a = random_system(42, n, 1, 1, TimeDomain::Continuous)
            .a()
            .clone();
        g.bench_with_input(BenchmarkId::from_parameter(n), &a, |bch, a| {
            bch.iter(|| schur(black_box(a)).expect("schur"))
        });
    }
    g.finish();
}

fn bench_ordschur(c: &mut Criterion) {
    let mut g = c.benchmark_group("ordschur");
    for &n in &SIZES {
        // Half of the spectrum unstable, so that reordering has work to do.
        let mut a = random_system(43, n, 1, 1, TimeDomain::Continuous)
            .a()
            .clone();
        let shift = a.trace() / n as f64;
        for i in 0..n {
            a[(i, i)] -= shift;
        }
        let s = schur(&a).expect("schur");
        g.bench_with_input(BenchmarkId::from_parameter(n), &s, |bch, s| {
            bch.iter(|| ordschur_by(black_box(s), |l| l.re < 0.0).expect("ordschur"))
        });
    }
    g.finish();
}

fn bench_lyap(c: &mut Criterion) {
    let mut g = c.benchmark_group("lyap");
    for &n in &SIZES {
        let sys = random_system(44, n, 3, 2, TimeDomain::Continuous);
        let q = sys.b() * sys.b().transpose();
        g.bench_with_input(
            BenchmarkId::from_parameter(n),
            &(sys.a().clone(), q),
            |bch, (a, q)| bch.iter(|| lyap(black_box(a), black_box(q)).expect("lyap")),
        );
    }
    g.finish();
}

fn bench_dlyap(c: &mut Criterion) {
    let mut g = c.benchmark_group("dlyap");
    for &n in &SIZES {
        let sys = random_system(45, n, 3, 2, TimeDomain::Discrete { ts: 0.1 });
        let q = sys.b() * sys.b().transpose();
        g.bench_with_input(
            BenchmarkId::from_parameter(n),
            &(sys.a().clone(), q),
            |bch, (a, q)| bch.iter(|| dlyap(black_box(a), black_box(q)).expect("dlyap")),
        );
    }
    g.finish();
}

fn bench_sylvester(c: &mut Criterion) {
    let mut g = c.benchmark_group("sylvester");
    for &n in &[10usize, 50] {
        let a = random_system(46, n, 1, 1, TimeDomain::Continuous)
            .a()
            .clone();
        let b = random_system(47, n, 1, 1, TimeDomain::Continuous)
            .a()
            .clone();
        let cm = statespace::testing::Lcg::new(48).matrix(n, n);
        g.bench_with_input(
            BenchmarkId::from_parameter(n),
            &(a, b, cm),
            |bch, (a, b, cm)| {
                bch.iter(|| {
                    sylvester(black_box(a), black_box(b), black_box(cm)).expect("sylvester")
                })
            },
        );
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_schur,
    bench_ordschur,
    bench_lyap,
    bench_dlyap,
    bench_sylvester
);
criterion_main!(benches);
