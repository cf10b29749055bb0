//! The air and the cable (docs/model.md §4, §8): the payload's quadratic drag against
//! closed forms, the energy balance in wind, and the cable that can go slack: its free
//! flight, the re-tension impulse, event times against closed forms, continuity across
//! the switches, and agreement with the rigid model while it stays taut.
//!
//! Measured values are printed (`cargo test -p slung-core --test air -- --nocapture`).

mod common;

use common::{column, fly, max_abs_diff, row, state_at};
use nalgebra::Vector3;
use slung_core::cable::REACH_MARGIN;
use slung_core::control::OpenLoopConfig;
use slung_core::plant::{CableState, WrenchMemo, POS, SWING, SWING_RATE, VEL};
use slung_core::schedule::{LinearSchedule, Schedule};
use slung_core::sim::Outcome;
use slung_core::{
    CableModel, ControllerSpec, Disturbance, InitialState, Plant, PlantParams, RunConfig,
    SimSettings,
};

fn settings(dt: f64, duration: f64) -> SimSettings {
    SimSettings {
        dt,
        duration,
        control_period: dt,
        log_every: 1,
        ..SimSettings::default()
    }
}

/// An open-loop run (actuators held) of `plant` from `initial` in `wind`.
fn run(
    plant: PlantParams,
    settings: SimSettings,
    initial: InitialState,
    wind: LinearSchedule,
) -> (Plant, Outcome) {
    fly(RunConfig {
        plant,
        settings,
        initial,
        wind,
        controller: ControllerSpec::OpenLoop(OpenLoopConfig {
            schedule: Schedule::default(),
        }),
        ..RunConfig::default()
    })
}

/// No drag, no hinge damping, a cable that can go slack.
fn slack_lossless() -> PlantParams {
    let mut p = PlantParams::default();
    p.vehicle.drag = 0.0;
    p.payload.damping = 0.0;
    p.payload.cable = CableModel::Slack;
    p
}

fn constant_wind(w: [f64; 3]) -> LinearSchedule {
    LinearSchedule {
        times: vec![0.0],
        values: vec![w.to_vec()],
    }
}

fn vector(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

// ---------------------------------------------------------------------------------------
// 1. the payload's drag

#[test]
fn payload_drag_holds_a_payload_at_rest_at_the_closed_form_angle() {
    // At rest in a steady wind w, with the vehicle's forces balanced from outside, the
    // payload hangs where its weight and drag F = rho C_d A |w| w / 2 (downwind) line up
    // with the cable: theta_y = -atan(F / (m g)), tension sqrt(F^2 + (m g)^2).
    let mut p = PlantParams::default();
    p.payload.drag_area = 0.05;
    let plant = Plant::new(p.clone()).unwrap();
    let (m, g, c_v) = (p.payload.mass, p.gravity, p.vehicle.drag);
    let wind = Vector3::new(8.0, 0.0, 0.0);
    let drag = 0.5 * p.air_density * p.payload.drag_area * wind.norm() * wind;
    let dist = Disturbance {
        force: -(c_v * wind + drag),
        wind,
        ..Disturbance::default()
    };
    let angle = (drag[0] / (m * g)).atan();
    let at = |theta_y: f64| {
        let x = plant.hover_state([0.0; 3], [0.0; 3], [0.0, theta_y], [0.0; 2]);
        plant.rates(&x, &dist)
    };
    let hanging = at(-angle);
    eprintln!(
        "drag {:.4} N, angle {:.4} deg, swing accel {:?}, accel {:?}, tension {:.6} N",
        drag[0],
        angle.to_degrees(),
        hanging.swing_accel,
        hanging.accel,
        hanging.tension
    );
    // Round-off of terms ~60 N over ~6 kg.
    assert!(
        hanging.swing_accel.norm() < 1e-12,
        "{:?}",
        hanging.swing_accel
    );
    assert!(hanging.accel.norm() < 1e-12, "{:?}", hanging.accel);
    let expected = (drag[0].powi(2) + (m * g).powi(2)).sqrt();
    assert!((hanging.tension - expected).abs() < 1e-12 * expected);
    // Upwind of it (or hanging straight) the drag swings it downwind: theta_y'' < 0.
    for theta_y in [0.0, angle] {
        assert!(at(theta_y).swing_accel[1] < -0.1, "theta_y = {theta_y}");
    }
}

#[test]
fn a_free_payload_falls_with_gravity_and_its_drag() {
    let mut p = slack_lossless();
    p.payload.drag_area = 0.03;
    p.payload.mass = 0.7;
    p.air_density = 1.1;
    p.vehicle.drag = 0.3;
    let plant = Plant::new(p.clone()).unwrap();
    let free = plant.n_states() - 6;
    let mut x = plant.hover_state([1.0, 2.0, 3.0], [0.1, -0.2, 0.3], [0.4, 0.2], [0.0; 2]);
    x[VEL..VEL + 3].copy_from_slice(&[0.5, -1.0, 0.2]);
    x[free..free + 3].copy_from_slice(&[1.3, 2.2, 2.4]);
    x[free + 3..free + 6].copy_from_slice(&[3.0, -2.0, -4.0]);
    let dist = Disturbance {
        force: Vector3::new(1.0, -2.0, 0.5),
        torque: Vector3::new(0.01, 0.02, -0.03),
        wind: Vector3::new(-4.0, 6.0, 1.5),
    };
    let rates = plant.rates_in(
        CableState::Slack,
        &x,
        &dist,
        &mut WrenchMemo::new(plant.n_actuators()),
    );
    let v_air = vector(&x[free + 3..free + 6]) - dist.wind;
    let k = 0.5 * p.air_density * p.payload.drag_area;
    let expected = Vector3::new(0.0, 0.0, -p.gravity) - v_air * (k * v_air.norm() / 0.7);
    assert!((rates.payload_accel - expected).norm() < 1e-14 * expected.norm());
    // Against the air: the drag's component along the airspeed is negative.
    assert!((rates.payload_accel - Vector3::new(0.0, 0.0, -p.gravity)).dot(&v_air) < 0.0);
    // The vehicle alone: M v' = R F_b - c_v (v - w) + F_dist - M g e3, no cable force.
    let taut = plant.rates(&x, &Disturbance::default());
    let vehicle_force = taut.rotation * taut.force_body
        - (vector(&x[VEL..VEL + 3]) - dist.wind) * p.vehicle.drag
        + dist.force;
    let expected = vehicle_force / p.vehicle.mass - Vector3::new(0.0, 0.0, p.gravity);
    assert!((rates.accel - expected).norm() < 1e-14 * expected.norm());
    assert_eq!(rates.tension, 0.0);
    let direction = (vector(&x[free..free + 3]) - vector(&x[POS..POS + 3])).normalize();
    assert!((rates.cable - direction).norm() < 1e-15);
}

// ---------------------------------------------------------------------------------------
// 2. energy balance in wind

/// Composite Simpson rule on equally spaced samples (an even number of intervals).
fn simpson(y: &[f64], h: f64) -> f64 {
    let n = y.len() - 1;
    assert!(n >= 2 && n.is_multiple_of(2));
    let inner: f64 = (1..n)
        .map(|i| if i % 2 == 1 { 4.0 * y[i] } else { 2.0 * y[i] })
        .sum();
    h / 3.0 * (y[0] + inner + y[n])
}

#[test]
fn energy_change_equals_the_work_of_rotors_and_drag_in_wind() {
    let mut p = PlantParams::default();
    p.payload.damping = 0.0;
    p.payload.drag_area = 0.08;
    p.vehicle.drag = 0.4;
    let w = Plant::new(p.clone()).unwrap().hover_speed();
    let (dt, duration) = (2e-3, 2.0);
    let initial = InitialState {
        velocity: [2.0, -1.5, 0.5],
        euler: [0.2, -0.1, 0.4],
        body_rate: [0.5, -0.3, 0.8],
        swing: [0.2, -0.1],
        swing_rate: [0.3, 0.5],
        actuators: Some(vec![
            0.05,
            -0.03,
            0.04,
            0.02,
            -0.02,
            0.03,
            0.01,
            -0.04,
            1.03 * w,
            0.99 * w,
            1.02 * w,
            1.005 * w,
        ]),
        ..InitialState::default()
    };
    // A wind that turns and strengthens over the run (smooth within it).
    let wind = LinearSchedule {
        times: vec![0.0, duration],
        values: vec![vec![-6.0, 3.0, 1.0], vec![-10.0, -2.0, -1.0]],
    };
    let (plant, out) = run(p.clone(), settings(dt, duration), initial, wind);
    assert!(out.failure.is_none() && out.slack_time.is_none());
    let k = 0.5 * p.air_density * p.payload.drag_area;
    let n = out.log.len();
    let (mut rotor, mut drag) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let x = state_at(&plant, &out, i);
        let w = vector(row(&out, "wind", i));
        let (v, v_load) = (vector(&x[VEL..VEL + 3]), plant.payload_velocity(&x));
        let f_vehicle = -(v - w) * p.vehicle.drag;
        let f_load = -(v_load - w) * (k * (v_load - w).norm());
        rotor[i] = plant.rotor_power(&x);
        drag[i] = f_vehicle.dot(&v) + f_load.dot(&v_load);
    }
    let (w_rotor, w_drag) = (simpson(&rotor, dt), simpson(&drag, dt));
    let gained =
        plant.energy(&state_at(&plant, &out, n - 1)) - plant.energy(&state_at(&plant, &out, 0));
    let scale: f64 = rotor.iter().chain(&drag).map(|p| p.abs()).sum::<f64>() * dt;
    let rel = (gained - w_rotor - w_drag).abs() / scale;
    eprintln!(
        "energy balance in wind: dE = {gained:.9} J, rotors {w_rotor:.9} J, drag {w_drag:.9} J, \
         mismatch {rel:.2e} of int |P|"
    );
    // As the rotor-power balance in physics.rs (RK4 and Simpson, ~1e-9 here); the drag's
    // work is several joules, so a wrong sign or a missing term is off by >> 1e-7.
    assert!(rel < 1e-7, "mismatch {rel:e}");
    assert!(w_drag.abs() > 1.0, "the drag must do real work: {w_drag}");
}

// ---------------------------------------------------------------------------------------
// 3. the cable that can go slack

#[test]
fn re_tension_is_an_inelastic_impulse_along_the_cable() {
    let p = slack_lossless();
    let plant = Plant::new(p.clone()).unwrap();
    let (big_m, m, l) = (p.vehicle.mass, p.payload.mass, p.payload.length);
    let free = plant.n_states() - 6;
    let mut x = plant.hover_state([0.5, -1.0, 2.0], [0.0; 3], [0.0; 2], [0.0; 2]);
    let n = Vector3::new(0.3, -0.4, -0.8).normalize();
    let p_load = vector(&x[POS..POS + 3]) + n * l;
    x[VEL..VEL + 3].copy_from_slice(&[0.4, 0.3, -0.2]);
    x[free..free + 3].copy_from_slice(p_load.as_slice());
    x[free + 3..free + 6].copy_from_slice(&[1.5, -2.0, -3.0]);
    let (v, v_load) = (vector(&x[VEL..VEL + 3]), vector(&x[free + 3..free + 6]));
    let separating = n.dot(&(v_load - v));
    assert!(separating > 1.0);
    let momentum = |x: &[f64]| vector(&x[VEL..VEL + 3]) * big_m + plant.payload_velocity(x) * m;
    let (before, energy_before) = (momentum(&x), plant.energy(&x));
    let lost = plant.retension(&mut x);
    let mu = big_m * m / (big_m + m);
    let relative = plant.payload_velocity(&x) - vector(&x[VEL..VEL + 3]);
    eprintln!(
        "re-tension: v_r = {separating:.4} m/s, lost {lost:.6} J, momentum change {:.2e}",
        (momentum(&x) - before).norm()
    );
    assert!((lost - 0.5 * mu * separating * separating).abs() < 1e-14 * lost);
    assert!((energy_before - plant.energy(&x) - lost).abs() < 1e-12 * lost);
    assert!((momentum(&x) - before).norm() < 1e-14 * before.norm());
    assert!(
        relative.dot(&n).abs() < 1e-14,
        "radial speed {}",
        relative.dot(&n)
    );
    // The tangential relative velocity is untouched.
    let tangential = |r: Vector3<f64>| r - n * n.dot(&r);
    assert!((tangential(relative) - tangential(v_load - v)).norm() < 1e-14);
    // The state now describes the taut cable: its swing angles point along n, and the
    // free payload agrees with the taut description.
    let (sx, cx) = x[SWING].sin_cos();
    let (sy, cy) = x[SWING + 1].sin_cos();
    assert!((Vector3::new(-sy, sx * cy, -cx * cy) - n).norm() < 1e-15);
    let mut taut = x.clone();
    plant.sync(CableState::Taut, &mut taut);
    assert!(max_abs_diff(&taut, &x) < 1e-15);
    // A payload moving inward is not pulled.
    let mut inward = x.clone();
    inward[free + 3..free + 6].copy_from_slice((vector(&x[VEL..VEL + 3]) - n).as_slice());
    assert_eq!(plant.retension(&mut inward), 0.0);
}

/// Vehicle at hover thrust (M + m) g, level, no drag; payload at rest at swing angle
/// theta_x = `theta0` above the horizontal: the cable is slack from t = 0 (its tension
/// would be negative) and the payload falls freely.
fn thrown_up(theta0: f64, duration: f64) -> (Plant, Outcome) {
    let initial = InitialState {
        swing: [theta0, 0.0],
        ..InitialState::default()
    };
    run(
        slack_lossless(),
        settings(1e-3, duration),
        initial,
        LinearSchedule::default(),
    )
}

#[test]
fn re_tension_time_matches_the_closed_form_ballistic_flight() {
    // Slack, the vehicle rises at m g / M (thrust (M + m) g on mass M), the payload falls
    // at g: their separation rho = l r0 - a t^2 / 2 e3, a = g (1 + m / M). The cable is
    // taut again when |rho| = l (1 + REACH_MARGIN), the re-tension threshold:
    // a t^2 / 2 = -l cos(theta0) + sqrt(l^2 (1 + margin)^2 - l^2 sin^2(theta0)).
    let theta0 = 150f64.to_radians();
    let (plant, out) = thrown_up(theta0, 0.8);
    let p = &plant.params;
    let (big_m, m, l, g) = (p.vehicle.mass, p.payload.mass, p.payload.length, p.gravity);
    let a = g * (1.0 + m / big_m);
    let reach = l * (1.0 + REACH_MARGIN);
    let t_taut = (2.0 / a
        * (-l * theta0.cos() + (reach.powi(2) - (l * theta0.sin()).powi(2)).sqrt()))
    .sqrt();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let events = &out.cable_events;
    eprintln!("events {events:?}, closed form {t_taut:.15} s");
    assert!(events.len() >= 2);
    assert!(!events[0].taut && events[0].time == 0.0);
    assert!(events[1].taut);
    // Located within the step (a step-boundary switch would be up to 1 ms off). RK4 is
    // exact on these constant accelerations; the location's tolerance is 1e-15 s.
    let error = (events[1].time - t_taut).abs();
    assert!(
        error < 1e-12,
        "re-tension at {} vs {t_taut} ({error:e} s)",
        events[1].time
    );
    // The impulse takes out the separating speed v_r = |rho|' = -a t cos(theta0).
    let mu = big_m * m / (big_m + m);
    let v_r = -a * t_taut * theta0.cos();
    let expected = 0.5 * mu * v_r * v_r;
    assert!((events[1].energy_lost - expected).abs() < 1e-9 * expected);
    // Thrust balances the total weight and nothing else acts: the total momentum stays
    // zero through the free flight, the impulse and the taut motion after it.
    let worst = (0..out.log.len())
        .map(|k| {
            (vector(row(&out, "velocity", k)) * big_m
                + vector(row(&out, "payload_velocity", k)) * m)
                .norm()
        })
        .fold(0.0, f64::max);
    let scale = column(&out, "velocity", 2)
        .iter()
        .fold(0.0f64, |s, v| s.max(big_m * v.abs()));
    eprintln!("largest total momentum {worst:.2e} kg m/s (vehicle's up to {scale:.2})");
    // Round-off: the thrust balances the weight to ~1e-16 relative, over 800 steps.
    assert!(worst < 1e-11 * scale, "momentum {worst:e}");
    // While slack the logged cable state says so, and the swing angles follow the
    // direction to the payload, continuously.
    let taut = column(&out, "cable_taut", 0);
    let k_taut = (events[1].time / 1e-3).ceil() as usize;
    assert!(taut[..k_taut].iter().all(|&f| f == 0.0));
    assert_eq!(taut[k_taut], 1.0);
    for k in (0..k_taut).step_by(50) {
        let s = row(&out, "swing", k);
        let (sx, cx) = s[0].sin_cos();
        let (sy, cy) = s[1].sin_cos();
        let direction = vector(row(&out, "payload_position", k)) - vector(row(&out, "position", k));
        let r = Vector3::new(-sy, sx * cy, -cx * cy);
        assert!((r - direction.normalize()).norm() < 1e-12, "sample {k}");
    }
    let theta_x = column(&out, "swing", 0);
    let jumps = theta_x
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    assert!(jumps < 0.1, "theta_x jumps by {jumps}");
    // Falling straight down past the vehicle, the payload meets the cable's reach at
    // the mirror image of where it started, theta_x = 180 deg - theta0.
    let mirror = std::f64::consts::PI - theta0;
    assert!(
        (theta_x[k_taut] - mirror).abs() < 1e-2,
        "{} vs {mirror}",
        theta_x[k_taut]
    );
}

/// Hover thrust, no drag or damping, the payload hanging with swing rate `omega0` about
/// world x. Relative to the vehicle it is a pendulum of reduced mass in the effective
/// gravity g_eff = (M + m) g / M: tension mu (g_eff cos(theta) + l theta'^2) (theta
/// from hanging), energy theta'^2 = omega0^2 - 2 g_eff (1 - cos(theta)) / l.
fn swung(omega0: f64, cable: CableModel, duration: f64) -> (Plant, Outcome) {
    let mut p = slack_lossless();
    p.payload.cable = cable;
    let initial = InitialState {
        swing_rate: [omega0, 0.0],
        ..InitialState::default()
    };
    run(
        p,
        settings(1e-3, duration),
        initial,
        LinearSchedule::default(),
    )
}

#[test]
fn slack_onset_matches_the_pendulum_in_effective_gravity() {
    let p = slack_lossless();
    let (big_m, m, l, g) = (p.vehicle.mass, p.payload.mass, p.payload.length, p.gravity);
    let g_eff = g * (big_m + m) / big_m;
    // l omega0^2 = 3.5 g_eff: the tension vanishes at cos(theta_s) = 2/3 - l omega0^2 /
    // (3 g_eff) = -1/2, theta_s = 120 deg.
    let omega0 = (3.5 * g_eff / l).sqrt();
    let theta_s = 120f64.to_radians();
    let (_, out) = swung(omega0, CableModel::Slack, 1.5);
    assert!(out.failure.is_none(), "{:?}", out.failure);
    // t_s = int_0^theta_s d theta / theta'(theta), by Gauss-Legendre quadrature on
    // panels (the integrand is smooth and positive up to theta_s).
    let rate = |theta: f64| (omega0 * omega0 - 2.0 * g_eff * (1.0 - theta.cos()) / l).sqrt();
    let nodes = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.0, 0.568_888_888_888_889),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    let panels = 400;
    let width = theta_s / panels as f64;
    let t_s: f64 = (0..panels)
        .map(|i| {
            let mid = (i as f64 + 0.5) * width;
            nodes
                .iter()
                .map(|(x, w)| w * 0.5 * width / rate(mid + 0.5 * width * x))
                .sum::<f64>()
        })
        .sum();
    let onset = out.cable_events[0];
    eprintln!(
        "slack onset at {:.12} s vs quadrature {t_s:.12} s ({:.2e} s); events {:?}",
        onset.time,
        onset.time - t_s,
        out.cable_events
    );
    assert!(!onset.taut);
    // RK4's trajectory error at dt = 1 ms on this swing (~1e-9 s in time); a switch at a
    // step boundary would be up to 1e-3 s off.
    assert!((onset.time - t_s).abs() < 1e-8, "{} vs {t_s}", onset.time);
    // The swing angle there is the closed-form one (the first sample after the onset is
    // within a step of it: theta' dt ~ 2.4e-3 rad).
    let k = (onset.time / 1e-3).ceil() as usize;
    let theta = column(&out, "swing", 0);
    assert!(
        (theta[k] - theta_s).abs() < 3e-3,
        "{} vs {theta_s}",
        theta[k]
    );
    // Continuity: at the onset the tension is zero, so both bodies' accelerations are
    // continuous; second differences of the velocities show no kink beyond those of
    // the smooth taut swing before it.
    let second = |name: &str, k: usize| {
        (vector(row(&out, name, k + 1)) - vector(row(&out, name, k)) * 2.0
            + vector(row(&out, name, k - 1)))
        .norm()
    };
    for name in [
        "velocity",
        "payload_velocity",
        "position",
        "payload_position",
    ] {
        let typical = (k - 40..k - 10)
            .map(|i| second(name, i))
            .fold(0.0, f64::max);
        let across = (k - 2..k + 2).map(|i| second(name, i)).fold(0.0, f64::max);
        eprintln!("{name}: second difference across the onset {across:.2e}, before {typical:.2e}");
        assert!(
            across < 1.5 * typical + 1e-12,
            "{name}: {across:e} vs {typical:e}"
        );
    }
    // Up to the onset the run is the rigid model's.
    let (_, rigid) = swung(omega0, CableModel::Rigid, 1.5);
    let before = (0..k).map(|i| max_abs_diff(row(&out, "position", i), row(&rigid, "position", i)));
    assert!(before.fold(0.0, f64::max) < 1e-12);
}

#[test]
fn a_cable_that_stays_taut_follows_the_rigid_model() {
    // A swing that never slackens: the slack-capable model is the rigid one, logged the
    // same (to round-off: its steps end at (k + 1) dt rather than t + dt).
    let omega0 = 3.0;
    let (plant, slack) = swung(omega0, CableModel::Slack, 3.0);
    let (_, rigid) = swung(omega0, CableModel::Rigid, 3.0);
    assert!(slack.cable_events.is_empty() && slack.slack_time.is_none());
    for name in [
        "position",
        "velocity",
        "swing",
        "swing_rate",
        "payload_position",
        "tension",
    ] {
        let f = rigid.log.field(name).unwrap();
        let g = slack.log.field(name).unwrap();
        let diff = max_abs_diff(f.data, g.data);
        assert!(diff < 1e-9, "{name} differs by {diff:e}");
    }
    // The free payload's slots hold the taut payload's velocity.
    let k = rigid.log.len() / 2;
    let x = state_at(&plant, &slack, k);
    let v = vector(&x[VEL..VEL + 3]);
    let (sx, cx) = x[SWING].sin_cos();
    let (sy, cy) = x[SWING + 1].sin_cos();
    let jx = Vector3::new(0.0, cx * cy, sx * cy);
    let jy = Vector3::new(-cy, -sx * sy, cx * sy);
    let expected = v + (jx * x[SWING_RATE] + jy * x[SWING_RATE + 1]) * plant.params.payload.length;
    assert!((vector(row(&slack, "payload_velocity", k)) - expected).norm() < 1e-12);
}

#[test]
fn the_rigid_cable_still_only_flags_a_negative_tension() {
    let (_, out) = swung((3.5 * 9.81 * 1.2f64).sqrt(), CableModel::Rigid, 1.0);
    assert_eq!(out.status, slung_core::RunStatus::SlackCable);
    assert!(out.cable_events.is_empty() && out.slack_time.is_some());
    assert!(out.log.field("cable_taut").is_none());
}

#[test]
fn a_wind_schedule_reaches_both_bodies() {
    // Steady wind, rotors at trim: the logged wind is the schedule's, and both the
    // payload (its drag) and the vehicle (its drag, and the cable) drift downwind.
    let mut p = PlantParams::default();
    p.payload.drag_area = 0.05;
    let w = [3.0, -1.0, 0.0];
    let (_, windy) = run(
        p.clone(),
        settings(1e-3, 0.5),
        InitialState::default(),
        constant_wind(w),
    );
    let (_, still) = run(
        p,
        settings(1e-3, 0.5),
        InitialState::default(),
        LinearSchedule::default(),
    );
    assert!((0..windy.log.len()).all(|k| row(&windy, "wind", k) == w));
    assert!(still.log.field("wind").is_none());
    let swing = column(&windy, "swing", 1);
    assert!(
        swing.last().unwrap() < &-1e-3,
        "the payload drifts downwind"
    );
    let drift = column(&windy, "position", 0);
    assert!(drift.last().unwrap() > &1e-3, "the vehicle drifts downwind");
}
