//! Criterion benchmarks of the hot paths: one plant RK4 step, one controller sample and a
//! full 20 s closed-loop scenario. Run with `cargo bench -p slung-bench`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use slung_core::control::{Mssc, MsscConfig};
use slung_core::reference::{ReferenceSpec, Waypoints};
use slung_core::rk4::Rk4;
use slung_core::{
    simulate, ControllerSpec, Disturbance, InitialState, Plant, PlantParams, RunConfig, SimSettings,
};

fn step_reference() -> Waypoints {
    Waypoints {
        times: vec![0.0],
        positions: vec![[3.0, 2.0, 1.0]],
        attitudes: vec![],
    }
}

/// A generic state: tilted rotors, off-trim speeds, a swinging payload, a tumbling body.
fn generic_state(plant: &Plant) -> Vec<f64> {
    let n = plant.n_rotors();
    let mut x = plant.hover_state([0.0; 3], [0.3, 0.4, 0.5], [0.2, -0.1], [0.5, 0.3]);
    for i in 0..n {
        x[17 + i] = 0.1 * (i as f64 + 1.0).sin();
        x[17 + n + i] = -0.1 * (i as f64 + 1.0).cos();
        x[17 + 2 * n + i] *= 1.0 + 0.05 * i as f64;
    }
    x[10..13].copy_from_slice(&[0.4, -0.2, 0.1]);
    x
}

fn plant_step(c: &mut Criterion) {
    let plant = Plant::new(PlantParams::default()).unwrap();
    let x0 = generic_state(&plant);
    let u: Vec<f64> = (0..plant.n_actuators()).map(|j| 0.1 * j as f64).collect();
    let dist = Disturbance::default();
    let mut rk4 = Rk4::new(x0.len());
    let mut k1 = vec![0.0; x0.len()];
    c.bench_function("plant RK4 step", |b| {
        b.iter(|| {
            let mut x = x0.clone();
            plant.derivative(&x, &u, &dist, &mut k1);
            rk4.step(0.0, 1e-3, &mut x, &k1, |_, xs, dx| {
                plant.derivative(xs, &u, &dist, dx);
            });
            plant.project(&mut x);
            black_box(x)
        })
    });
}

fn controller_sample(c: &mut Criterion) {
    let plant = Plant::new(PlantParams::default()).unwrap();
    let x = generic_state(&plant);
    let rates = plant.rates(&x, &Disturbance::default());
    let reference = ReferenceSpec::Waypoints(step_reference())
        .build()
        .expect("waypoints build");
    let mut mssc = Mssc::new(MsscConfig::default(), reference, &plant).unwrap();
    c.bench_function("controller sample", |b| {
        b.iter(|| {
            let s = mssc.sample(0.0, black_box(&x), &rates, &[], &plant, 1e-3);
            black_box(s.allocation.u[0])
        })
    });
}

fn full_scenario(c: &mut Criterion) {
    let config = RunConfig {
        plant: PlantParams::default(),
        settings: SimSettings {
            log_every: 10,
            ..SimSettings::default()
        },
        initial: InitialState {
            euler: [0.3, 0.4, 0.5],
            ..InitialState::default()
        },
        reference: Some(ReferenceSpec::Waypoints(step_reference())),
        controller: ControllerSpec::Mssc(MsscConfig::default()),
        ..RunConfig::default()
    };
    let mut group = c.benchmark_group("scenario");
    group.sample_size(10);
    group.bench_function("20 s step, robust, control at 1 kHz", |b| {
        b.iter(|| black_box(simulate(config.clone()).unwrap().steps))
    });
    group.finish();
}

criterion_group!(benches, plant_step, controller_sample, full_scenario);
criterion_main!(benches);
