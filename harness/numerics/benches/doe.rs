//! The cost of a design study's numerics beside its model evaluations: Saltelli's design for
//! N = 2^14 base points and d = 10 parameters (196 608 rows), its mapping through uniform laws,
//! and the Sobol' indices of one output with 1000 bootstrap resamples (the defaults).
//!
//! `cargo bench -p covalid-numerics --bench doe`

use std::hint::black_box;

use covalid_numerics::doe::{
    Distribution, IndicesParams, SaltelliDesign, sobol_indices, to_parameters,
};
use criterion::{Criterion, criterion_group, criterion_main};

const N: usize = 1 << 14;
const D: usize = 10;

/// A smooth output with interactions: sum_i (i + 1) x_i + x_0 x_1 + sin(pi x_2 x_3).
fn output(x: &[f64]) -> f64 {
    let linear: f64 = x.iter().enumerate().map(|(i, v)| (i + 1) as f64 * v).sum();
    linear + x[0] * x[1] + (std::f64::consts::PI * x[2] * x[3]).sin()
}

fn doe(c: &mut Criterion) {
    let mut group = c.benchmark_group("doe_n2e14_d10");
    group.sample_size(10);
    group.bench_function("saltelli_design", |b| {
        b.iter(|| SaltelliDesign::new(black_box(N), D, 0).unwrap().unit_rows())
    });
    let design = SaltelliDesign::new(N, D, 0).unwrap();
    let unit = design.unit_rows();
    let laws = [Distribution::LogUniform {
        min: 1.0e6,
        max: 1.0e8,
    }; D];
    group.bench_function("to_parameters_log_uniform", |b| {
        b.iter(|| to_parameters(black_box(&unit), &laws).unwrap())
    });
    let y: Vec<f64> = (0..unit.nrows())
        .map(|r| output(unit.row(r).transpose().as_slice()))
        .collect();
    let params = IndicesParams::default();
    group.bench_function("sobol_indices_1000_resamples", |b| {
        b.iter(|| sobol_indices(&design, black_box(&y), &params).unwrap())
    });
    group.finish();
}

criterion_group!(benches, doe);
criterion_main!(benches);
