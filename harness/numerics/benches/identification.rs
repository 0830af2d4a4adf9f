//! The whole identification ([`identify`]: pLSCF orders 1 to 40, the diagram, the selection,
//! LSFD with the output-error refinement) of the 5-mass chain of `tests/identification.rs`:
//! 2000 lines, 3 outputs x 1 input, and for scale 10 x 1 and 3 x 3, with 0.1 % noise (seeded)
//! so that the diagram holds the noise poles a measurement gives.
//!
//! `cargo bench -p covalid-numerics --bench identification`

use std::hint::black_box;

use covalid_numerics::identification::{IdentificationParams, identify};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

#[path = "../tests/common/mod.rs"]
mod common;

use common::{chain, lines, with_noise};

fn identification(c: &mut Criterion) {
    let s = chain(&[1.0, 1.2, 0.9, 1.1, 1.0], &[3e6, 2e6, 2e6, 1.5e6, 1e6]).rayleigh(2.0, 2e-5);
    let f = lines(0.25, 0.25, 2000);
    let params = IdentificationParams::default();
    let mut group = c.benchmark_group("identify_5dof_2000_lines_orders_40");
    group.sample_size(20);
    for (name, outputs, inputs) in [
        ("3x1", vec![0, 2, 4], vec![0]),
        ("10x1", vec![0, 1, 2, 3, 4, 0, 1, 2, 3, 4], vec![0]),
        ("3x3", vec![0, 2, 4], vec![0, 2, 4]),
    ] {
        let frf = with_noise(&s.frf(&f, &outputs, &inputs), 0.001, 3);
        group.bench_with_input(BenchmarkId::from_parameter(name), &frf, |b, frf| {
            b.iter(|| identify(black_box(frf), &params).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, identification);
criterion_main!(benches);
