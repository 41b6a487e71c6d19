//! Benchmarks of the matrix exponential, ZOH discretisation and simulation
//! at n = 10, 50, 200 on seeded random stable systems (setup outside `iter`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DMatrix;
use statespace::testing::{random_system, Lcg};
use statespace::{c2d, expm, lsim, Discretization, TimeDomain};
use std::hint::black_box;

const SIZES: [usize; 3] = [10, 50, 200];

fn bench_expm(c: &mut Criterion) {
    let mut g = c.benchmark_group("expm");
    for &n in &SIZES {
        // ‖A‖ of order a few units: the degree-13 branch with squarings.
        let a = random_system(11, n, 1, 1, TimeDomain::Continuous)
            .a()
            .clone();
        g.bench_with_input(BenchmarkId::from_parameter(n), &a, |bch, a| {
            bch.iter(|| expm(black_box(a)).expect("expm"))
        });
    }
    g.finish();
}

fn bench_c2d_zoh(c: &mut Criterion) {
    let mut g = c.benchmark_group("c2d_zoh");
    for &n in &SIZES {
        let sys = random_system(12, n, 2, 2, TimeDomain::Continuous);
        g.bench_with_input(BenchmarkId::from_parameter(n), &sys, |bch, sys| {
            bch.iter(|| c2d(black_box(sys), 0.01, Discretization::Zoh).expect("c2d"))
        });
    }
    g.finish();
}

fn bench_lsim(c: &mut Criterion) {
    let mut g = c.benchmark_group("lsim_6000_steps");
    g.sample_size(20);
    let steps = 6000;
    let ts = 0.002;
    for &n in &SIZES {
        let sys = random_system(13, n, 2, 2, TimeDomain::Discrete { ts });
        let mut r = Lcg::new(14);
        let u: DMatrix<f64> = r.matrix(steps, 2);
        let t: Vec<f64> = (0..steps).map(|k| k as f64 * ts).collect();
        g.bench_with_input(BenchmarkId::from_parameter(n), &sys, |bch, sys| {
            bch.iter(|| lsim(black_box(sys), black_box(&u), &t, None).expect("lsim"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_expm, bench_c2d_zoh, bench_lsim);
criterion_main!(benches);
