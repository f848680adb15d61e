//! Panda forward kinematics + Jacobian (`update`) and ∂(J q̇)/∂q
//! (`jacobian_rate_derivative`), on seeded random configurations.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use mpc_kinematics::Chain;
use nalgebra::Isometry3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Number of distinct (q, q̇) pairs cycled through.
const SAMPLES: usize = 256;

fn random_inputs(chain: &Chain) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let limits = chain.limits();
    (0..SAMPLES)
        .map(|_| {
            let q = (0..chain.dof())
                .map(|i| rng.random_range(limits.position_min[i]..limits.position_max[i]))
                .collect();
            let qdot = limits
                .velocity_max
                .iter()
                .map(|&limit| rng.random_range(-limit..limit))
                .collect();
            (q, qdot)
        })
        .collect()
}

fn panda(c: &mut Criterion) {
    let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let inputs = random_inputs(&chain);
    let mut ws = chain.workspace();
    let mut group = c.benchmark_group("panda");

    let mut index = 0;
    group.bench_function("update (FK + Jacobian)", |b| {
        b.iter(|| {
            let (q, _) = &inputs[index % SAMPLES];
            index += 1;
            chain.update(black_box(q), &mut ws).unwrap();
            black_box(ws.jacobian());
        })
    });

    let mut index = 0;
    group.bench_function("jacobian_rate_derivative", |b| {
        b.iter(|| {
            let (_, qdot) = &inputs[index % SAMPLES];
            index += 1;
            chain
                .jacobian_rate_derivative(black_box(qdot), &mut ws)
                .unwrap();
            black_box(ws.linear_rate_derivative());
        })
    });

    let mut index = 0;
    group.bench_function("update + jacobian_rate_derivative", |b| {
        b.iter(|| {
            let (q, qdot) = &inputs[index % SAMPLES];
            index += 1;
            chain.update(black_box(q), &mut ws).unwrap();
            chain
                .jacobian_rate_derivative(black_box(qdot), &mut ws)
                .unwrap();
            black_box((ws.jacobian(), ws.linear_rate_derivative()));
        })
    });
    group.finish();
}

criterion_group!(benches, panda);
criterion_main!(benches);
