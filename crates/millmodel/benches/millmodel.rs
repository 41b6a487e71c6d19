//! Criterion benchmarks of the mill model (filled in as the simulator lands).
use criterion::{criterion_group, criterion_main, Criterion};

fn setup(c: &mut Criterion) {
    let p = millmodel::MillParams::default();
    c.bench_function("operating_point_3_stands", |b| {
        b.iter(|| millmodel::OperatingPoint::new(std::hint::black_box(&p)).unwrap())
    });
}

criterion_group!(benches, setup);
criterion_main!(benches);
