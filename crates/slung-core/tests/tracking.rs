//! The FT-MSSC on smooth references (docs/control.md §2, §7): it uses the reference's
//! derivatives, its swing feedback leaves the quasi-static swing of a curve alone, and the
//! feedback's washout lets the vehicle hold its point under a steady payload offset while
//! still damping the swing.
//!
//! Measured values are printed (`cargo test -p slung-core --test tracking -- --nocapture`).

mod common;

use common::column;
use nalgebra::Vector3;
use slung_core::control::{Mssc, MsscConfig};
use slung_core::plant::{POS, SWING, VEL};
use slung_core::reference::{
    Orbit, PolynomialPath, Reference, ReferenceSample, ReferenceSpec, Waypoints,
};
use slung_core::sim::Outcome;
use slung_core::{
    simulate, ControllerSpec, Disturbance, InitialState, Plant, PlantParams, RunConfig,
    SimSettings, Simulation,
};
use std::sync::Arc;

fn circle() -> Orbit {
    Orbit {
        center: [0.0, 0.0, 1.0],
        radius: 1.5,
        period: 6.0,
        ramp: 4.0,
        ..Orbit::default()
    }
}

/// A run tracking `reference` from rest at its start, 16 s.
fn config(reference: ReferenceSpec, controller: MsscConfig) -> RunConfig {
    let start = reference.build().unwrap().sample(0.0).position;
    RunConfig {
        settings: SimSettings {
            duration: 16.0,
            ..SimSettings::default()
        },
        initial: InitialState {
            position: start.into(),
            ..InitialState::default()
        },
        reference: Some(reference),
        controller: ControllerSpec::Mssc(controller),
        ..RunConfig::default()
    }
}

/// RMS distance from the reference over t >= `from` [m].
fn tracking_rms(out: &Outcome, from: f64) -> f64 {
    let t = column(out, "time", 0);
    let (mut sum, mut n) = (0.0, 0);
    for k in (0..t.len()).filter(|&k| t[k] >= from) {
        let d: f64 = (0..3)
            .map(|a| (column(out, "position", a)[k] - column(out, "reference", a)[k]).powi(2))
            .sum();
        sum += d;
        n += 1;
    }
    (sum / n as f64).sqrt()
}

/// The reference's position alone, its derivatives withheld: what a step-only controller
/// would make of it.
#[derive(Debug)]
struct PositionOnly(Arc<dyn Reference>);

impl Reference for PositionOnly {
    fn sample(&self, t: f64) -> ReferenceSample {
        let s = self.0.sample(t);
        ReferenceSample::at_rest(s.position, s.attitude, s.yaw)
    }
}

#[test]
fn the_derivatives_of_a_circle_are_fed_forward() {
    let cfg = config(ReferenceSpec::Circle(circle()), MsscConfig::default());
    let with = simulate(cfg.clone()).unwrap();
    let plant = Plant::new(cfg.plant.clone()).unwrap();
    let reference = ReferenceSpec::Circle(circle()).build().unwrap();
    let law = Mssc::new(
        MsscConfig::default(),
        Arc::new(PositionOnly(reference)),
        &plant,
    )
    .unwrap();
    let without = Simulation::with_law(cfg, Box::new(law))
        .unwrap()
        .run()
        .unwrap();
    let (fed, withheld) = (tracking_rms(&with, 6.0), tracking_rms(&without, 6.0));
    println!("circle at full speed: RMS error {fed:.4} m fed forward, {withheld:.4} m without");
    assert!(with.failure.is_none() && without.failure.is_none());
    assert!(fed < 0.02 && fed < withheld / 10.0, "{fed} vs {withheld}");
}

#[test]
fn the_swing_feedback_leaves_a_curves_quasi_static_swing_alone() {
    let out = simulate(config(
        ReferenceSpec::Circle(circle()),
        MsscConfig::default(),
    ))
    .unwrap();
    let cfg = MsscConfig::default();
    let gain = cfg.swing_gain * PlantParams::default().payload.length;
    let t = column(&out, "time", 0);
    let (tx, ty) = (column(&out, "swing", 0), column(&out, "swing", 1));
    let (fx, fy) = (
        column(&out, "swing_feedback", 0),
        column(&out, "swing_feedback", 1),
    );
    let (mut applied, mut plain) = (0.0, 0.0);
    for k in (0..t.len()).filter(|&k| t[k] >= 8.0) {
        // r = Rx(theta_x) Ry(theta_y) (-e3): the uncompensated feedback k_s l r_x,y.
        let r = [-ty[k].sin(), tx[k].sin() * ty[k].cos()];
        plain += gain * (r[0].hypot(r[1]));
        applied += fx[k].hypot(fy[k]);
    }
    println!(
        "steady circle: mean |swing feedback| {applied:.3e} against {plain:.3e} uncompensated"
    );
    assert!(plain > 0.0 && applied < plain / 20.0);
}

#[test]
fn a_heading_given_per_point_is_tracked() {
    let path = PolynomialPath {
        times: vec![0.0, 3.0, 6.0],
        positions: vec![[0.0, 0.0, 0.0], [1.0, 1.0, 0.5], [2.0, 0.0, 0.0]],
        yaws: vec![0.0, 1.0, -0.5],
        shaper: None,
    };
    let out = simulate(config(
        ReferenceSpec::MinSnap(path.clone()),
        MsscConfig::default(),
    ))
    .unwrap();
    let reference = ReferenceSpec::MinSnap(path).build().unwrap();
    let t = column(&out, "time", 0);
    let yaw = column(&out, "euler", 2);
    let worst = t
        .iter()
        .zip(&yaw)
        .map(|(&t, &y)| (y - reference.sample(t).yaw).abs())
        .fold(0.0, f64::max);
    println!(
        "heading from 0 to 1 to -0.5 rad in 6 s: largest error {:.3} deg",
        worst.to_degrees()
    );
    assert!(out.failure.is_none() && worst.to_degrees() < 0.5);
}

/// The law at the hold point (vehicle at rest on the reference, hovering) with the payload
/// offset by a steady swing: the velocity it asks of x, with the washout states after
/// `seconds` of that offset (integrated by RK4 from zero).
fn held_offset_demand(washout: f64, seconds: f64) -> f64 {
    let config = MsscConfig {
        swing_washout: washout,
        ..MsscConfig::default()
    };
    let plant = Plant::new(PlantParams::default()).unwrap();
    let hold = Waypoints {
        times: vec![0.0],
        positions: vec![[0.0; 3]],
        attitudes: vec![],
    };
    let mut law = Mssc::new(
        config,
        ReferenceSpec::Waypoints(hold).build().unwrap(),
        &plant,
    )
    .unwrap();
    let mut x = plant.hover_state([0.0; 3], [0.0; 3], [0.0, 0.1], [0.0, 0.0]);
    x[POS..VEL + 3].fill(0.0);
    let rates = plant.rates(&x, &Disturbance::default());
    let n = law.n_states();
    let mut states = vec![0.0; n];
    let h = 1e-3;
    for step in 0..(seconds / h).round() as usize {
        let t = step as f64 * h;
        let f = |s: &[f64]| {
            let mut d = vec![0.0; n];
            law.state_derivative(t, &x, &rates, s, &mut d);
            d
        };
        let k1 = f(&states);
        let mid: Vec<f64> = states
            .iter()
            .zip(&k1)
            .map(|(s, k)| s + 0.5 * h * k)
            .collect();
        let k2 = f(&mid);
        let mid: Vec<f64> = states
            .iter()
            .zip(&k2)
            .map(|(s, k)| s + 0.5 * h * k)
            .collect();
        let k3 = f(&mid);
        let end: Vec<f64> = states.iter().zip(&k3).map(|(s, k)| s + h * k).collect();
        let k4 = f(&end);
        for i in 0..n {
            states[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    assert_eq!(x[SWING + 1], 0.1);
    law.sample(seconds, &x, &rates, &states, &plant, 1e-3)
        .chains[0]
        .z2d
}

#[test]
fn with_a_washout_a_steady_payload_offset_does_not_move_the_vehicle_off_its_hold_point() {
    let tau = 2.0;
    let plain = held_offset_demand(0.0, 5.0 * tau);
    let start = held_offset_demand(tau, 0.0);
    let washed = held_offset_demand(tau, 5.0 * tau);
    // theta_y = 0.1 rad puts the payload at r_x = -sin 0.1: the plain feedback asks for
    // k_s l r_x at the hold point for as long as the offset lasts.
    let expected = -2.0 * 0.1f64.sin();
    println!(
        "velocity asked at the hold point [m/s]: plain {plain:.5}, washout at 0 s {start:.5}, \
         after 5 tau {washed:.2e}"
    );
    assert!((plain - expected).abs() < 1e-9 && (start - expected).abs() < 1e-9);
    // The washout's state follows the offset with time constant tau: e^-5 of it is left.
    assert!(
        (washed / plain - (-5.0f64).exp()).abs() < 1e-4,
        "{}",
        washed / plain
    );
}

/// Largest |theta| [deg] over t >= 8 s of a hover with the payload released from 10 deg.
fn residual_after_release(swing_gain: f64, washout: f64) -> f64 {
    let cfg = RunConfig {
        settings: SimSettings {
            duration: 12.0,
            ..SimSettings::default()
        },
        initial: InitialState {
            swing: [0.0, 10f64.to_radians()],
            ..InitialState::default()
        },
        reference: Some(ReferenceSpec::Waypoints(Waypoints {
            times: vec![0.0],
            positions: vec![[0.0; 3]],
            attitudes: vec![],
        })),
        controller: ControllerSpec::Mssc(MsscConfig {
            swing_gain,
            swing_washout: washout,
            ..MsscConfig::default()
        }),
        ..RunConfig::default()
    };
    let out = simulate(cfg).unwrap();
    let t = column(&out, "time", 0);
    let theta = column(&out, "swing", 1);
    t.iter()
        .zip(&theta)
        .filter(|(t, _)| **t >= 8.0)
        .map(|(_, v)| v.abs().to_degrees())
        .fold(0.0, f64::max)
}

#[test]
fn the_washed_out_feedback_still_damps_the_swing() {
    let none = residual_after_release(0.0, 0.0);
    let plain = residual_after_release(2.0, 0.0);
    let washed = residual_after_release(2.0, 2.0);
    println!("swing after 8 s from 10 deg: {none:.3} deg without feedback, {plain:.4} plain, {washed:.4} with a 2 s washout");
    assert!(washed < none / 20.0, "{washed} vs {none}");
}

#[test]
fn on_a_steady_circle_the_vehicle_flies_its_radius_and_the_payload_rides_outside() {
    // Rigid rotation at Ω: the payload, at radius R + l sin φ, hangs at
    // tan φ = (R + l sin φ) Ω²/g (solved by fixed point). The vehicle stays on the
    // reference's radius: the feedback does not pull it out toward its payload.
    let o = circle();
    let out = simulate(config(
        ReferenceSpec::Circle(o.clone()),
        MsscConfig::default(),
    ))
    .unwrap();
    let (l, g) = (1.0, 9.81);
    let omega = 2.0 * std::f64::consts::PI / o.period;
    let mut phi: f64 = 0.0;
    for _ in 0..100 {
        phi = ((o.radius + l * phi.sin()) * omega * omega / g).atan();
    }
    let t = column(&out, "time", 0);
    let (tx, ty) = (column(&out, "swing", 0), column(&out, "swing", 1));
    let (px, py) = (column(&out, "position", 0), column(&out, "position", 1));
    let steady: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= 8.0).collect();
    let mean =
        |f: &dyn Fn(usize) -> f64| steady.iter().map(|&k| f(k)).sum::<f64>() / steady.len() as f64;
    let angle = mean(&|k| {
        Vector3::new(-ty[k].sin(), tx[k].sin() * ty[k].cos(), 0.0)
            .norm()
            .asin()
    });
    let radius = mean(&|k| px[k].hypot(py[k]));
    println!(
        "steady circle: cable angle {:.3} deg (rigid rotation {:.3} deg), vehicle radius {radius:.4} m",
        angle.to_degrees(),
        phi.to_degrees()
    );
    assert!((angle - phi).abs() < 0.01 * phi);
    assert!((radius - o.radius).abs() < 5e-3);
}
