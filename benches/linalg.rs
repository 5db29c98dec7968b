//! The dense routines of `magmap::linalg` (shape-checked with `assert!` in
//! release builds) against nalgebra's own Cholesky, on a random symmetric
//! positive-definite matrix of the sizes the exact models factor: the
//! figure that decides whether the hand-blocked code earns its keep.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use navtwin::services::magmap::linalg;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded n × n SPD matrix: B Bᵀ + n I.
fn spd(n: usize) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let b = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    &b * b.transpose() + DMatrix::identity(n, n) * n as f64
}

fn cholesky(c: &mut Criterion) {
    let mut group = c.benchmark_group("cholesky");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    for n in [500, 1500] {
        let a = spd(n);
        group.bench_with_input(BenchmarkId::new("linalg_blocked", n), &a, |bench, a| {
            let mut tmp = DMatrix::zeros(n, linalg::BLOCK);
            bench.iter(|| {
                let mut l = a.clone();
                linalg::cholesky_in_place(&mut l, &mut tmp).expect("spd");
                black_box(l)
            })
        });
        group.bench_with_input(BenchmarkId::new("nalgebra", n), &a, |bench, a| {
            bench.iter(|| black_box(a.clone().cholesky().expect("spd")))
        });
    }
    group.finish();
}

fn gemm(c: &mut Criterion) {
    let mut group = c.benchmark_group("gemm_nn");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    let n = 800;
    let a = spd(n);
    group.bench_function(BenchmarkId::new("linalg", n), |bench| {
        let mut out = DMatrix::zeros(n, n);
        bench.iter(|| {
            linalg::gemm_nn(1.0, &a, &a, 0.0, &mut out);
            black_box(out[(0, 0)])
        })
    });
    group.bench_function(BenchmarkId::new("nalgebra", n), |bench| {
        bench.iter(|| black_box(&a * &a))
    });
    group.finish();
}

criterion_group!(benches, cholesky, gemm);
criterion_main!(benches);
