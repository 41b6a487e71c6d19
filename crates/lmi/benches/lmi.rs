//! Criterion benchmarks: bounded real lemma at n = 10 and 30, hinfsyn_lmi on
//! the SLICOT SB10DD plant.

use criterion::{criterion_group, criterion_main, Criterion};
use lmi::{hinf_norm_lmi, hinfsyn_lmi};
use nalgebra::DMatrix;
use statespace::{testing::random_system, StateSpace, TimeDomain};

fn stable(seed: u64, n: usize) -> StateSpace {
    let s = random_system(seed, n, 2, 2, TimeDomain::Continuous);
    // shift A to make it stable: A − (max Re λ + 1) I
    let ev = statespace::linalg::eigenvalues(s.a()).unwrap();
    let shift = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max) + 1.0;
    let a = s.a() - DMatrix::identity(n, n) * shift;
    StateSpace::new(a, s.b().clone(), s.c().clone(), s.d().clone()).unwrap()
}

fn sb10dd() -> StateSpace {
    let a = DMatrix::from_row_slice(
        6,
        6,
        &[
            -0.7, 0.0, 0.3, 0.0, -0.5, -0.1, -0.6, 0.2, -0.4, -0.3, 0.0, 0.0, -0.5, 0.7, -0.1, 0.0,
            0.0, -0.8, -0.7, 0.0, 0.0, -0.5, -1.0, 0.0, 0.0, 0.3, 0.6, -0.9, 0.1, -0.4, 0.5, -0.8,
            0.0, 0.0, 0.2, -0.9,
        ],
    );
    let b = DMatrix::from_row_slice(
        6,
        5,
        &[
            -1.0, -2.0, -2.0, 1.0, 0.0, 1.0, 0.0, 1.0, -2.0, 1.0, -3.0, -4.0, 0.0, 2.0, -2.0, 1.0,
            -2.0, 1.0, 0.0, -1.0, 0.0, 1.0, -2.0, 0.0, 3.0, 1.0, 0.0, 3.0, -1.0, -2.0,
        ],
    );
    let c = DMatrix::from_row_slice(
        5,
        6,
        &[
            1.0, -1.0, 2.0, -2.0, 0.0, -3.0, -3.0, 0.0, 1.0, -1.0, 1.0, 0.0, 0.0, 2.0, 0.0, -4.0,
            0.0, -2.0, 1.0, -3.0, 0.0, 0.0, 3.0, 1.0, 0.0, 1.0, -2.0, 1.0, 0.0, -2.0,
        ],
    );
    let d = DMatrix::from_row_slice(
        5,
        5,
        &[
            1.0, -1.0, -2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 2.0, -1.0, -3.0, 0.0, 1.0, 0.0,
            1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 2.0, 1.0,
        ],
    );
    StateSpace::new_discrete(a, b, c, d, 1.0).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("brl");
    g.sample_size(10);
    for &n in &[10usize, 30] {
        let sys = stable(7, n);
        g.bench_function(format!("n{n}"), |b| {
            b.iter(|| hinf_norm_lmi(&sys).unwrap().value)
        });
    }
    g.finish();
    let mut g = c.benchmark_group("hinfsyn_lmi");
    g.sample_size(10);
    let p = sb10dd();
    g.bench_function("sb10dd", |b| {
        b.iter(|| hinfsyn_lmi(&p, 2, 2).unwrap().gamma)
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
