//! Criterion benchmarks of the DEM: one full step (three soft-contact stages with tangential
//! history, or hard impulses at the end of the step) of
//! - a dense 3D pile of 27³ = 19,683 soft spheres (R = 1 cm, touching on a cubic lattice,
//!   μ_f = tan 40°), after 100 steps of settling under gravity;
//! - a dense 2D pile of 141² = 19,881 soft discs, likewise;
//! - 10³ = 1000 boxes with hard contacts (ε = 0.5, μ_f = 0.3) falling onto a floor, after 400
//!   steps (so that most are in contact).
//!
//! Criterion reports grain-steps per second as "elements". Run with `cargo bench -p floe-step
//! --bench dem` (`-- --quick` for a fast estimate); threads: `FLOE_BENCH_THREADS` or one per core.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use floe_step::d2::dem_presets as presets2;
use floe_step::d3::dem_presets as presets3;
use std::time::Duration;

fn threads() -> usize {
    std::env::var("FLOE_BENCH_THREADS").ok().and_then(|s| s.parse().ok()).unwrap_or(0)
}

/// The 3D sphere pile, settled for `settle` steps.
pub fn sphere_pile(settle: usize) -> floe_step::d3::DemSimulation {
    let (set, materials) =
        presets3::granular_column([27, 27, 27], 0.01, 0.02, 2500.0, presets3::grain_material(40.0), 0.0).unwrap();
    let settings = floe_step::d3::contact::ContactSettings::default();
    let mut sim = floe_step::d3::DemSimulation::new(set, materials, settings, None, threads()).unwrap();
    for _ in 0..settle {
        sim.step().unwrap();
    }
    sim
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("dem");
    group.sample_size(10).measurement_time(Duration::from_secs(10));

    let mut sim = sphere_pile(100);
    group.throughput(Throughput::Elements(27 * 27 * 27));
    group.bench_function("step_3d_sphere_pile_19683", |b| b.iter(|| sim.step().unwrap()));

    let (set, materials) =
        presets2::granular_column([141, 141], 0.01, 0.02, 2500.0, presets2::grain_material(40.0), 0.0).unwrap();
    let settings = floe_step::d2::contact::ContactSettings::default();
    let mut sim = floe_step::d2::DemSimulation::new(set, materials, settings, None, threads()).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    group.throughput(Throughput::Elements(141 * 141));
    group.bench_function("step_2d_disc_pile_19881", |b| b.iter(|| sim.step().unwrap()));

    let half = floe_step::d3::body::math::Vector::new(0.05, 0.03, 0.02);
    let (set, materials) = presets3::box_pile([10, 10, 10], half, 0.13).unwrap();
    let settings = floe_step::d3::contact::ContactSettings::default();
    let mut sim = floe_step::d3::DemSimulation::new(set, materials, settings, None, threads()).unwrap();
    for _ in 0..400 {
        sim.step().unwrap();
    }
    group.throughput(Throughput::Elements(1000));
    group.bench_function("step_3d_hard_boxes_1000", |b| b.iter(|| sim.step().unwrap()));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
