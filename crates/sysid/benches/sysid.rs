//! Criterion benchmarks of the identification routines.
use criterion::{criterion_group, criterion_main, Criterion};
use sysid::{mseq_input, Channel};

fn bench_mseq(c: &mut Criterion) {
    c.bench_function("mseq_input 6000x2", |b| {
        b.iter(|| mseq_input(6000, 12, &[Channel::new(1.0), Channel::new(1.0)]).unwrap())
    });
}

criterion_group!(benches, bench_mseq);
criterion_main!(benches);
