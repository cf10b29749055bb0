//! The ordinary quadrotor and the baselines (docs/control.md §12-13): every controller
//! holds a hover exactly and is stable when linearised there; the cascaded FT-MSSC's
//! thrust vector gives the acceleration it asks for; every controller flies the step on
//! fixed rotors; the geometric controller and the cascade track a circle (a test-only
//! reference, through the `Reference` trait).
//!
//! Measured values are printed (`cargo test -p slung-core --test quadrotor -- --nocapture`).

mod common;

use std::sync::Arc;

use common::column;
use nalgebra::{DMatrix, Vector3};
use slung_core::control::{
    CascadedMssc, ControlLaw, GeometricConfig, MsscConfig, PidConfig, SampleInput, StageInput,
    Structure,
};
use slung_core::plant::{ACT, QUAT};
use slung_core::reference::{Reference, ReferenceSample, ReferenceSpec, Waypoints};
use slung_core::RunStatus;
use slung_core::{
    ControllerSpec, Disturbance, InitialState, Plant, PlantParams, RunConfig, SimSettings,
    Simulation, VehicleParams,
};

fn plant_params(tilt: bool) -> PlantParams {
    PlantParams {
        vehicle: VehicleParams {
            tilt,
            ..VehicleParams::default()
        },
        ..PlantParams::default()
    }
}

fn hold(p: [f64; 3]) -> Arc<dyn Reference> {
    ReferenceSpec::Waypoints(Waypoints {
        times: vec![0.0],
        positions: vec![p],
        attitudes: vec![],
    })
    .build()
    .expect("a valid reference")
}

/// The chain reduced to its linear part: Q_i = 1, no finite-time terms, no switching.
fn linear_mssc() -> MsscConfig {
    MsscConfig {
        q: [1.0; 3],
        nu: [0.0; 3],
        switching_gain: 0.0,
        allow_unproven: true,
        ..MsscConfig::default()
    }
}

/// Every controller, by name, with the swing gain `swing_gain`, the FT-MSSC as `mssc`
/// (its linear part or in full) in each structure the vehicle allows.
fn controllers(
    tilt: bool,
    swing_gain: f64,
    mssc: MsscConfig,
) -> Vec<(&'static str, ControllerSpec)> {
    let mssc = MsscConfig { swing_gain, ..mssc };
    let mut out = vec![
        (
            "geometric",
            ControllerSpec::Geometric(GeometricConfig {
                swing_gain,
                ..GeometricConfig::default()
            }),
        ),
        (
            "pid",
            ControllerSpec::Pid(PidConfig {
                swing_gain,
                ..PidConfig::default()
            }),
        ),
        (
            "cascaded mssc",
            ControllerSpec::Mssc(MsscConfig {
                structure: Structure::Cascaded,
                ..mssc.clone()
            }),
        ),
    ];
    if tilt {
        out.push((
            "six-channel mssc",
            ControllerSpec::Mssc(MsscConfig {
                structure: Structure::SixChannel,
                ..mssc
            }),
        ));
    }
    out
}

/// The closed loop's state derivative with the law sampled continuously (no hold).
fn closed_loop(plant: &Plant, law: &mut dyn ControlLaw, x: &[f64], dx: &mut [f64]) {
    let n_plant = plant.n_states();
    let (xp, xc) = x.split_at(n_plant);
    let rates = plant.rates(xp, &Disturbance::default());
    let n_act = plant.n_actuators();
    let (mut u, mut saturated) = (vec![0.0; n_act], vec![false; n_act]);
    let input = SampleInput {
        t: 0.0,
        x: xp,
        states: xc,
        rates: &rates,
        plant,
        hold: 1e-3,
        tilt_trig: None,
    };
    law.sample(&input, &mut u, &mut saturated);
    plant.derivative_from_rates(xp, &rates, &u, &mut dx[..n_plant]);
    let stage = StageInput {
        t: 0.0,
        x: xp,
        states: xc,
        rates: &rates,
    };
    law.state_derivative(&stage, &mut dx[n_plant..]);
}

/// The coordinates the linearisation uses: the state without the quaternion's scalar part
/// (the attitude as `2 q_vec`, a chart of SO(3) around level), without the tilts of a
/// vehicle with fixed rotors (pinned at zero) and without the adaptive states.
struct Chart {
    n_plant: usize,
    n_rotors: usize,
    tilt: bool,
    n_law: usize,
}

impl Chart {
    /// Indices of the full state kept, in order (the quaternion's w dropped).
    fn kept(&self) -> Vec<usize> {
        let n = self.n_rotors;
        (0..self.n_plant + self.n_law)
            .filter(|&i| i != QUAT)
            .filter(|&i| self.tilt || !(ACT..ACT + 2 * n).contains(&i))
            .collect()
    }

    fn full(&self, base: &[f64], z: &[f64]) -> Vec<f64> {
        let mut x = base.to_vec();
        for (&i, &v) in self.kept().iter().zip(z) {
            x[i] = v;
        }
        let v: f64 = x[QUAT + 1..QUAT + 4].iter().map(|q| q * q).sum();
        x[QUAT] = (1.0 - v).sqrt();
        x
    }
}

/// Eigenvalues of the closed loop linearised at `x0` by central differences (step
/// 1e-6 of each coordinate's scale: 1 for lengths, angles and rates, the hover speed for
/// rotor speeds).
fn linearised_eigenvalues(plant: &Plant, law: &mut dyn ControlLaw, x0: &[f64]) -> Vec<(f64, f64)> {
    let chart = Chart {
        n_plant: plant.n_states(),
        n_rotors: plant.n_rotors(),
        tilt: plant.params.vehicle.tilt,
        n_law: law.n_states(),
    };
    let kept = chart.kept();
    let z0: Vec<f64> = kept.iter().map(|&i| x0[i]).collect();
    let m = kept.len();
    let mut jac = DMatrix::zeros(m, m);
    let mut dx = vec![0.0; x0.len()];
    let mut reduced = |z: &[f64], law: &mut dyn ControlLaw| {
        let x = chart.full(x0, z);
        closed_loop(plant, law, &x, &mut dx);
        // d(2 q_vec)/dt, and the other coordinates' own derivatives.
        kept.iter().map(|&i| dx[i]).collect::<Vec<f64>>()
    };
    let scale: Vec<f64> = kept
        .iter()
        .map(|&i| {
            if i >= ACT + 2 * plant.n_rotors() && i < plant.n_states() {
                plant.hover_speed()
            } else {
                1.0
            }
        })
        .collect();
    for col in 0..m {
        let h = 1e-6 * scale[col];
        let (mut up, mut down) = (z0.clone(), z0.clone());
        up[col] += h;
        down[col] -= h;
        let (f_up, f_down) = (reduced(&up, law), reduced(&down, law));
        // In coordinates scaled to their scale (a similar matrix: the same eigenvalues,
        // better balanced for the QR iteration).
        for row in 0..m {
            jac[(row, col)] = (f_up[row] - f_down[row]) / (2.0 * h) * scale[col] / scale[row];
        }
    }
    assert!(jac.iter().all(|v| v.is_finite()), "non-finite Jacobian");
    let schur = nalgebra::linalg::Schur::try_new(jac, 1e-12, 1_000_000)
        .expect("the Schur decomposition of the closed loop's Jacobian converges");
    schur
        .complex_eigenvalues()
        .iter()
        .map(|e| (e.re, e.im))
        .collect()
}

#[test]
fn every_controller_is_stable_linearised_at_hover() {
    for tilt in [false, true] {
        for swing_gain in [0.0, 2.0] {
            for (name, spec) in controllers(tilt, swing_gain, linear_mssc()) {
                let plant = Plant::new(plant_params(tilt)).unwrap();
                let x0 = plant.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
                let mut x0 = x0;
                let mut law = spec.build(&plant, Some(hold([0.0; 3]))).unwrap();
                x0.extend(std::iter::repeat_n(0.0, law.n_states()));
                let eig = linearised_eigenvalues(&plant, &mut *law, &x0);
                let slowest = eig.iter().copied().fold((f64::NEG_INFINITY, 0.0), |a, e| {
                    if e.0 > a.0 {
                        e
                    } else {
                        a
                    }
                });
                let mut pendulum: Vec<_> = eig
                    .iter()
                    .filter(|e| e.1 > 2.0 && e.1 < 5.0)
                    .map(|e| format!("{:.3}{:+.3}j", e.0, e.1))
                    .collect();
                pendulum.dedup();
                println!(
                    "tilt {tilt}, k_s {swing_gain}, {name}: {} eigenvalues, largest real part \
                     {:.4} ({:.4}{:+.4}j); 2-5 rad/s modes {pendulum:?}",
                    eig.len(),
                    slowest.0,
                    slowest.0,
                    slowest.1
                );
                assert!(
                    slowest.0 < 0.0,
                    "{name} (tilt {tilt}, k_s {swing_gain}): {slowest:?}"
                );
            }
        }
    }
}

/// A circle in a horizontal plane, started at rest on it: the angular speed rises from 0 to
/// 2 pi/period over `ramp` with a minimum-jerk profile, `phi' = Omega (10 s^3 - 15 s^4 + 6 s^5)`,
/// s = t/ramp (test-only; the shipped circle reference is the reference module's).
#[derive(Debug)]
struct Circle {
    center: Vector3<f64>,
    radius: f64,
    period: f64,
    ramp: f64,
    yaw: f64,
}

impl Circle {
    /// phi and its first four derivatives.
    fn phase(&self, t: f64) -> [f64; 5] {
        let omega = std::f64::consts::TAU / self.period;
        let ramp = self.ramp;
        if t >= ramp {
            return [omega * (ramp / 2.0 + t - ramp), omega, 0.0, 0.0, 0.0];
        }
        let s = t.max(0.0) / ramp;
        [
            omega * ramp * s.powi(4) * (2.5 - 3.0 * s + s * s),
            omega * s.powi(3) * (10.0 - 15.0 * s + 6.0 * s * s),
            omega / ramp * s * s * (30.0 - 60.0 * s + 30.0 * s * s),
            omega / ramp.powi(2) * s * (60.0 - 180.0 * s + 120.0 * s * s),
            omega / ramp.powi(3) * (60.0 - 360.0 * s + 360.0 * s * s),
        ]
    }
}

impl Reference for Circle {
    fn sample(&self, t: f64) -> ReferenceSample {
        // z = r e^(i phi) and its derivatives, each a complex factor times z.
        let [phi, w1, w2, w3, w4] = self.phase(t);
        let (s, c) = phi.sin_cos();
        let at =
            |re: f64, im: f64| Vector3::new(re * c - im * s, re * s + im * c, 0.0) * self.radius;
        let mut sample = ReferenceSample::at_rest(
            self.center + at(1.0, 0.0),
            slung_core::math::rotation_from_euler(0.0, 0.0, self.yaw),
            self.yaw,
        );
        sample.velocity = at(0.0, w1);
        sample.acceleration = at(-w1 * w1, w2);
        sample.jerk = at(-3.0 * w1 * w2, w3 - w1.powi(3));
        sample.snap = at(
            w1.powi(4) - 4.0 * w1 * w3 - 3.0 * w2 * w2,
            w4 - 6.0 * w1 * w1 * w2,
        );
        sample
    }
}

fn circle() -> Circle {
    Circle {
        center: Vector3::new(0.0, 0.0, 1.0),
        radius: 2.0,
        period: 10.0,
        ramp: 3.0,
        yaw: 0.0,
    }
}

#[test]
fn the_test_circle_has_consistent_derivatives() {
    let c = circle();
    let h = 1e-4;
    for k in 0..60 {
        let t = 0.1 + 0.15 * k as f64;
        let (s, up, down) = (c.sample(t), c.sample(t + h), c.sample(t - h));
        let d = |a: Vector3<f64>, b: Vector3<f64>| (a - b) / (2.0 * h);
        assert!((d(up.position, down.position) - s.velocity).norm() < 1e-6);
        assert!((d(up.velocity, down.velocity) - s.acceleration).norm() < 1e-6);
        assert!((d(up.acceleration, down.acceleration) - s.jerk).norm() < 1e-5);
        assert!((d(up.jerk, down.jerk) - s.snap).norm() < 1e-4, "t = {t}");
    }
    let start = c.sample(0.0);
    assert_eq!(start.position, Vector3::new(2.0, 0.0, 1.0));
    assert_eq!(start.velocity, Vector3::zeros());
}

/// A run of `law` on the quadrotor from rest at `start`, level, for `duration`.
fn fly(
    law: Box<dyn ControlLaw>,
    start: [f64; 3],
    euler: [f64; 3],
    duration: f64,
) -> slung_core::Outcome {
    let config = RunConfig {
        plant: plant_params(false),
        settings: SimSettings {
            duration,
            ..SimSettings::default()
        },
        initial: InitialState {
            position: start,
            euler,
            ..InitialState::default()
        },
        ..RunConfig::default()
    };
    Simulation::with_law(config, law).unwrap().run().unwrap()
}

#[test]
fn geometric_and_cascade_track_the_circle() {
    let plant = Plant::new(plant_params(false)).unwrap();
    for swing_gain in [0.0, 2.0] {
        for (name, spec) in controllers(false, swing_gain, MsscConfig::default()) {
            let c = circle();
            let law = spec.build(&plant, Some(Arc::new(circle()))).unwrap();
            let out = fly(law, [2.0, 0.0, 1.0], [0.0; 3], 20.0);
            let t = column(&out, "time", 0);
            let (mut sum, mut count, mut worst) = (0.0, 0, 0.0f64);
            for (k, &tk) in t.iter().enumerate() {
                if tk >= 5.0 {
                    let p = Vector3::from_fn(|a, _| column(&out, "position", a)[k]);
                    let e = (p - c.sample(tk).position).norm();
                    sum += e * e;
                    count += 1;
                    worst = worst.max(e);
                }
            }
            let rms = (sum / count as f64).sqrt();
            println!(
                "{name}, k_s {swing_gain}: {:?}, position RMS {rms:.4} m, max {worst:.4} m over \
                 t >= 5 s",
                out.status
            );
            assert_eq!(out.status, RunStatus::Ok);
            // With the reference's feed-forward the error is millimetres. The swing feedback
            // acts on the payload's offset beyond the quasi-static one of the circle's
            // acceleration, so it keeps them millimetres (on the plain offset, 6-9 cm).
            assert!(rms < 0.02, "{name}, k_s {swing_gain}: RMS {rms}");
        }
    }
}

/// The largest |position error| [m], |Euler angle| [rad], |swing angle| [rad] and
/// |actuator - trim| of a 5 s run of `spec` started at rest at its hover target.
fn hover_drift(tilt: bool, spec: ControllerSpec) -> [f64; 4] {
    let target = [1.0, -1.0, 0.5];
    let config = RunConfig {
        plant: plant_params(tilt),
        settings: SimSettings {
            duration: 5.0,
            ..SimSettings::default()
        },
        initial: InitialState {
            position: target,
            ..InitialState::default()
        },
        reference: Some(ReferenceSpec::Waypoints(Waypoints {
            times: vec![0.0],
            positions: vec![target],
            attitudes: vec![],
        })),
        controller: spec,
        ..RunConfig::default()
    };
    let out = slung_core::simulate(config).unwrap();
    let plant = Plant::new(plant_params(tilt)).unwrap();
    let n = plant.n_rotors();
    let mut worst = [0.0f64; 4];
    for k in 0..out.log.len() {
        let x = common::state_at(&plant, &out, k);
        for a in 0..3 {
            worst[0] = worst[0].max((x[a] - target[a]).abs());
            worst[1] = worst[1].max(common::row(&out, "euler", k)[a].abs());
        }
        worst[2] = worst[2].max(x[13].abs().max(x[14].abs()));
        for j in 0..3 * n {
            let trim = if j >= 2 * n { plant.hover_speed() } else { 0.0 };
            worst[3] = worst[3].max((x[ACT + j] - trim).abs());
        }
    }
    worst
}

#[test]
fn every_controller_holds_a_hover_exactly() {
    // Zero error stays zero to round-off. The FT-MSSC's finite-time terms (nu > 0) raise the
    // round-off to fractional powers (sig^0.44(1e-16) ~ 1e-7): with them it holds to that
    // level, without them (its linear and switching terms) to round-off.
    let linear_and_switching = MsscConfig {
        nu: [0.0; 3],
        ..MsscConfig::default()
    };
    for tilt in [false, true] {
        for (nu, mssc) in [
            (0.0, linear_and_switching.clone()),
            (0.1, MsscConfig::default()),
        ] {
            for (name, spec) in controllers(tilt, 2.0, mssc) {
                let is_mssc = matches!(spec, ControllerSpec::Mssc(_));
                if nu > 0.0 && !is_mssc {
                    continue;
                }
                let worst = hover_drift(tilt, spec);
                println!(
                    "tilt {tilt}, {name}{}: largest |position error| {:.1e} m, |attitude| \
                     {:.1e} rad, |swing| {:.1e} rad, |actuator - trim| {:.1e} over 5 s",
                    if is_mssc {
                        format!(", nu = {nu}")
                    } else {
                        String::new()
                    },
                    worst[0],
                    worst[1],
                    worst[2],
                    worst[3]
                );
                let bound = if nu > 0.0 {
                    [1e-6, 1e-5, 1e-6, 1e-2]
                } else {
                    [1e-12, 1e-12, 1e-12, 1e-9]
                };
                for (w, b) in worst.iter().zip(bound) {
                    assert!(w < &b, "tilt {tilt}, {name}, nu {nu}: {worst:?}");
                }
            }
        }
    }
}

/// The paper's step (from rest at the origin, attitude (0.3, 0.4, 0.5) rad, to (3, 2, 1) m)
/// on fixed rotors.
fn quad_step(spec: ControllerSpec) -> RunConfig {
    RunConfig {
        plant: plant_params(false),
        ..common::paper_step(spec, SimSettings::default())
    }
}

#[test]
fn every_controller_flies_the_step_on_fixed_rotors() {
    let adaptive = MsscConfig {
        adaptive: Some(slung_core::control::AdaptiveConfig::default()),
        ..MsscConfig::default()
    };
    let mut specs = controllers(false, 2.0, MsscConfig::default());
    specs.push(("adaptive cascaded mssc", ControllerSpec::Mssc(adaptive)));
    for (name, spec) in specs {
        let out = slung_core::simulate(quad_step(spec)).unwrap();
        let t = column(&out, "time", 0);
        let mut error: f64 = 0.0;
        for (a, target) in [3.0, 2.0, 1.0].into_iter().enumerate() {
            let p = column(&out, "position", a);
            for (tk, pk) in t.iter().zip(&p) {
                if *tk >= 18.0 {
                    error = error.max((pk - target).abs() / target);
                }
            }
        }
        let mut peak: f64 = 0.0;
        for a in 0..2 {
            peak = column(&out, "swing", a)
                .iter()
                .fold(peak, |m, v| m.max(v.abs()));
        }
        println!(
            "{name}: {:?}, largest relative error over the last 2 s {:.3} %, peak swing {:.2} deg",
            out.status,
            100.0 * error,
            peak.to_degrees()
        );
        assert_eq!(out.status, RunStatus::Ok, "{name}");
        assert!(error < 0.02, "{name}: {error}");
        assert!(peak.to_degrees() < 25.0, "{name}: {}", peak.to_degrees());
    }
}

#[test]
fn the_cascades_thrust_vector_gives_the_acceleration_it_asks_for() {
    // At states of a flight, put the rotor force the cascade asks for (F_d, equal rotor
    // speeds, attitude with body z along F_d) into the plant: with the cable-aware mass the
    // vehicle then accelerates at a_d = a_ref + z3d exactly (the plant's own Lagrange
    // dynamics, docs/model.md §4, against the controller's inverse mass).
    let out = slung_core::simulate(quad_step(ControllerSpec::Mssc(MsscConfig::default()))).unwrap();
    let plant = Plant::new(plant_params(false)).unwrap();
    let mut law = CascadedMssc::new(MsscConfig::default(), hold([3.0, 2.0, 1.0]), &plant).unwrap();
    let n = plant.n_rotors();
    let mut worst: f64 = 0.0;
    for k in (0..out.log.len()).step_by(997) {
        let x = common::state_at(&plant, &out, k);
        let rates = plant.rates(&x, &Disturbance::default());
        let (mut u, mut saturated) = (vec![0.0; 3 * n], vec![false; 3 * n]);
        let input = SampleInput {
            t: column(&out, "time", 0)[k],
            x: &x,
            states: &[],
            rates: &rates,
            plant: &plant,
            hold: 1e-3,
            tilt_trig: None,
        };
        law.sample(&input, &mut u, &mut saturated);
        let sample = law.last_sample();
        let target = sample.target.expect("a sample was taken").rotation;
        let force = sample.force;
        assert!((target.column(2) - force / force.norm()).norm() < 1e-14);
        let mut pointed = x.clone();
        let e = slung_core::math::euler_from_rotation(&target);
        pointed[QUAT..QUAT + 4]
            .copy_from_slice(&slung_core::math::quat_from_euler(e[0], e[1], e[2]));
        let speed = (force.norm() / (n as f64 * plant.params.vehicle.k_f)).sqrt();
        pointed[ACT + 2 * n..ACT + 3 * n].fill(speed);
        let accel = plant.rates(&pointed, &Disturbance::default()).accel;
        let asked = Vector3::from_fn(|c, _| sample.chains[c].z3d);
        worst = worst.max((accel - asked).norm());
        assert!(
            (accel - asked).norm() < 1e-9,
            "sample {k}: {accel:?} vs {asked:?}"
        );
    }
    println!("largest |a - a_d| {worst:.1e} m/s^2");
}

#[test]
fn the_six_channel_design_is_refused_on_fixed_rotors_and_the_baselines_keep_tilts_at_zero() {
    let six = ControllerSpec::Mssc(MsscConfig {
        structure: Structure::SixChannel,
        ..MsscConfig::default()
    });
    let err = slung_core::simulate(quad_step(six))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("controller.structure") && err.contains("cascaded"),
        "{err}"
    );
    for spec in [
        ControllerSpec::Geometric(GeometricConfig::default()),
        ControllerSpec::Pid(PidConfig::default()),
    ] {
        let mut config = quad_step(spec);
        config.plant = plant_params(true);
        config.settings.duration = 5.0;
        let out = slung_core::simulate(config).unwrap();
        assert_eq!(out.status, RunStatus::Ok);
        for j in 0..8 {
            assert!(column(&out, "actuators", j).iter().all(|&a| a == 0.0));
        }
    }
}
