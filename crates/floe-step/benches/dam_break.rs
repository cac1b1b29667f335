//! Criterion benchmarks of the dam break: one right-hand-side evaluation and one full TVD RK3
//! step (three right-hand sides, neighbour lists and checks), in 2D (≈40k particles) and 3D
//! (≈100k particles).
//!
//! Both scenes are the classic dam break of a water column of height `H = 1 m` and width `2H`
//! resting against the left wall of a closed tank `5.366 H` long and `2H` high (3D: `H` deep
//! along y). The scenes are built once per benchmark and take one step before timing, so that
//! the particles are sorted along the neighbour grid as in a running simulation (the lattice
//! order of a fresh fill has a much worse memory locality, in 3D especially). The step
//! benchmark advances the same simulation from one iteration to the next, which changes its
//! cost very little over the few hundred (tiny) steps criterion takes. `current_derivatives`
//! rebuilds the neighbour lists (without reordering) and returns a copy of the derivatives, so
//! the `rhs` figure includes both; the step rebuilds the lists once and refreshes them between
//! stages only when needed.
//!
//! Run with `cargo bench -p floe-step` (`-- --quick` for a fast estimate). The thread count is
//! one per core unless `FLOE_BENCH_THREADS` says otherwise.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

/// Height of the water column [m].
const H: f64 = 1.0;
/// Length of the tank over the column height (Colagrossi & Landrini 2003).
const TANK_LENGTH: f64 = 5.366;
/// Spacing of the 2D case: 286 × 143 ≈ 40.9k particles.
const DX_2D: f64 = 0.007;
/// Spacing of the 3D case: 74 × 37 × 37 ≈ 101.3k particles.
const DX_3D: f64 = 1.0 / 37.0;

/// Worker threads: `FLOE_BENCH_THREADS`, or 0 (one per core).
fn threads() -> usize {
    std::env::var("FLOE_BENCH_THREADS").ok().and_then(|s| s.parse().ok()).unwrap_or(0)
}

/// The 2D dam break at spacing `dx`.
fn dam_break_2d(dx: f64) -> floe_step::d2::Simulation {
    let mut scene = floe_step::d2::presets::dam_break(dx, H, TANK_LENGTH).expect("2D dam break scene");
    scene.threads = threads();
    scene.build().expect("2D dam break")
}

/// The 3D dam break at spacing `dx` (column spanning the tank's depth along y).
fn dam_break_3d(dx: f64) -> floe_step::d3::Simulation {
    let mut scene = floe_step::d3::presets::dam_break(dx, H, TANK_LENGTH).expect("3D dam break scene");
    scene.threads = threads();
    scene.build().expect("3D dam break")
}

/// Benchmarks one right-hand side and one RK3 step of the 2D dam break.
fn bench_2d(c: &mut Criterion) {
    let mut sim = dam_break_2d(DX_2D);
    sim.step(f64::INFINITY).expect("first 2D step");
    let n = sim.particles.len() as u64;
    let mut group = c.benchmark_group(format!("dam_break_2d_{n}"));
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(5));
    group.throughput(Throughput::Elements(n));
    group.bench_function("rhs", |b| b.iter(|| black_box(sim.current_derivatives())));
    group.bench_function("rk3_step", |b| b.iter(|| black_box(sim.step(f64::INFINITY).expect("2D step"))));
    group.finish();
}

/// Benchmarks one right-hand side and one RK3 step of the 3D dam break.
fn bench_3d(c: &mut Criterion) {
    let mut sim = dam_break_3d(DX_3D);
    sim.step(f64::INFINITY).expect("first 3D step");
    let n = sim.particles.len() as u64;
    let mut group = c.benchmark_group(format!("dam_break_3d_{n}"));
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    group.throughput(Throughput::Elements(n));
    group.bench_function("rhs", |b| b.iter(|| black_box(sim.current_derivatives())));
    group.bench_function("rk3_step", |b| b.iter(|| black_box(sim.step(f64::INFINITY).expect("3D step"))));
    group.finish();
}

criterion_group!(benches, bench_2d, bench_3d);
criterion_main!(benches);
