//! Granular collapses of the thesis §6.2 (tables 6.3–6.6). They take a few seconds each in a
//! release build and minutes in a debug one, so they are ignored here and run by the Python
//! suite (tests/test_granular.py, on the release module); run them here with
//! `cargo test --release -p floe-step --test dem_collapse -- --ignored --nocapture`.

use floe_step::d2::dem_presets;
use floe_step::d2::DemSimulation;

/// 2D collapse (table 6.3): 1024 discs, R = 0.03 m, ρ = 1000 kg/m³, k_n = 1e5 N/m, ε = 0.8,
/// in a 2.5 m × 2.5 m column (32 × 32 lattice of pitch 2.5/32 m). Returns (mean vertical floor
/// force, mean horizontal floor force over the last second, run-out r∞, height h∞, largest
/// overlap / diameter).
fn collapse_2d(phi: f64, duration: f64) -> (f64, f64, f64, f64, f64) {
    let (set, materials) =
        dem_presets::granular_column([32, 32], 0.03, 2.5 / 32.0, 1000.0, dem_presets::grain_material(phi), 0.05)
            .unwrap();
    let settings = floe_step::d2::contact::ContactSettings::default();
    let mut sim = DemSimulation::new(set, materials, settings, None, 0).unwrap();
    let floor = sim.bodies.len() - 1;
    let (mut fz, mut fx, mut weight) = (0.0, 0.0, 0.0);
    let mut worst: f64 = 0.0;
    while sim.time() < duration {
        sim.step().unwrap();
        for r in sim.contact_records() {
            worst = worst.max(r.overlap / 0.06);
        }
        if sim.time() > duration - 1.0 {
            let load = sim.contact_loads()[floor];
            fz += load.force.y * sim.last_dt();
            fx += load.force.x * sim.last_dt();
            weight += sim.last_dt();
        }
    }
    let grains = &sim.bodies.bodies[..floor];
    // The deposit is the largest cluster of grains in contact (grains that rolled away alone
    // are not part of it: without rolling resistance they never stop, METHOD-NOTES §10).
    let mut parent: Vec<usize> = (0..floor).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for r in sim.contact_records() {
        let (a, b) = (r.a as usize, r.b as usize);
        if a < floor && b < floor {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            parent[ra] = rb;
        }
    }
    let mut size = vec![0usize; floor];
    for i in 0..floor {
        let r = root(&mut parent, i);
        size[r] += 1;
    }
    let biggest = (0..floor).max_by_key(|&i| size[i]).unwrap();
    let run_out = (0..floor)
        .filter(|&i| root(&mut parent, i) == biggest)
        .map(|i| grains[i].state.com.x.abs() + 0.03)
        .fold(0.0, f64::max);
    let height = grains.iter().filter(|b| b.state.com.x.abs() < 0.1).map(|b| b.state.com.y + 0.03).fold(0.0, f64::max);
    (fz / weight, fx / weight, run_out, height, worst)
}

#[test]
#[ignore]
fn granular_collapse_2d_carries_its_weight() {
    let bulk = 1024.0 * 1000.0 * 9.81 * std::f64::consts::PI * 0.03 * 0.03;
    let mut last_run_out = 0.0;
    for (phi, thesis) in [(40.0, (2.9, 1.1)), (30.0, (3.4, 1.0)), (20.0, (4.3, 0.94))] {
        let t0 = std::time::Instant::now();
        let (fz, fx, r, h, overlap) = collapse_2d(phi, 6.0);
        println!(
            "φ {phi}°: Fz/W {:.5}, Fx/W {:+.2e}, r∞ {r:.2} m (thesis {}), h∞ {h:.2} m (thesis {}), max overlap {:.3}% of d, {:.1} s",
            -fz / bulk,
            fx / bulk,
            thesis.0,
            thesis.1,
            100.0 * overlap,
            t0.elapsed().as_secs_f64()
        );
        assert!((-fz / bulk - 1.0).abs() < 0.01 && (fx / bulk).abs() < 0.01);
        assert!(r > last_run_out, "run-out grows as φ falls");
        last_run_out = r;
    }
}
