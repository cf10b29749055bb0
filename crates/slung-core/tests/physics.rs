//! Physical properties of the plant and its integrator (docs/spec.md §2-4):
//! energy conservation and the energy-power balance, RK4 order, hover trim, the
//! small-swing frequency, cable tension, actuator limits, failure reporting and rotor
//! counts. Every run goes through the public `Simulation` API, so the tests exercise the
//! real integration loop (RK4, quaternion renormalisation, clipping, checks, logging).
//!
//! Measured values are printed (`cargo test -p slung-core --test physics -- --nocapture`).

mod common;

use common::{column, fly, max_abs_diff, row, state_at};
use nalgebra::Vector3;
use slung_core::control::OpenLoopConfig;
use slung_core::math::rotation_from_euler;
use slung_core::params::NOMINAL_HOVER_SPEED;
use slung_core::plant::{ACT, POS, RATE, SWING, VEL};
use slung_core::run_config::DisturbanceSchedules;
use slung_core::schedule::Schedule;
use slung_core::sim::Outcome;
use slung_core::{
    ControllerSpec, Disturbance, InitialState, Plant, PlantParams, RunConfig, SimSettings,
    SlungError,
};

// ---------------------------------------------------------------------------------------
// helpers

/// Default parameters without drag and pendulum damping (a conservative mechanism).
fn lossless() -> PlantParams {
    let mut p = PlantParams::default();
    p.vehicle.drag = 0.0;
    p.payload.damping = 0.0;
    p
}

fn settings(dt: f64, duration: f64) -> SimSettings {
    SimSettings {
        dt,
        duration,
        control_period: dt,
        log_every: 1,
        ..SimSettings::default()
    }
}

fn open_loop(schedule: Schedule) -> ControllerSpec {
    ControllerSpec::OpenLoop(OpenLoopConfig { schedule })
}

fn run(plant: PlantParams, settings: SimSettings, initial: InitialState) -> (Plant, Outcome) {
    run_with(
        plant,
        settings,
        initial,
        open_loop(Schedule::default()),
        DisturbanceSchedules::default(),
    )
}

fn run_with(
    plant: PlantParams,
    settings: SimSettings,
    initial: InitialState,
    controller: ControllerSpec,
    disturbance: DisturbanceSchedules,
) -> (Plant, Outcome) {
    fly(RunConfig {
        plant,
        settings,
        initial,
        disturbance,
        controller,
        ..RunConfig::default()
    })
}

fn assert_completed(out: &Outcome) {
    assert!(out.failure.is_none(), "run failed: {:?}", out.failure);
    assert!(
        out.slack_time.is_none(),
        "cable went slack at {:?}",
        out.slack_time
    );
}

// ---------------------------------------------------------------------------------------
// 1. energy conservation with the rotors off

/// Rotors "off": `Plant::new` requires k_f > 0, so k_f = 1e-300 (and k_c = 0): with the
/// rotors at 1000 rad/s the thrust is 1e-294 N, far below the round-off of any state, so
/// the mechanism is exactly conservative in floating point while the run goes through
/// the real `Simulation` (clipping, renormalisation, checks). Zero drag and damping, an
/// asymmetric body tumbling about all three axes, the payload swinging at ~0.3 rad.
/// Vehicle and payload fall freely (there is no thrust), which gravity alone does not
/// make trivial: the payload's swing equations must carry the same g as the vehicle's.
fn free_flight(dt: f64, duration: f64) -> (Plant, Outcome) {
    let mut p = lossless();
    p.vehicle.k_f = 1e-300;
    p.vehicle.k_c = 0.0;
    p.vehicle.inertia = [0.02, 0.03, 0.045];
    let initial = InitialState {
        velocity: [0.3, -0.2, 12.0],
        euler: [0.3, 0.4, 0.5],
        body_rate: [2.0, -1.5, 3.0],
        swing: [0.3, -0.25],
        swing_rate: [1.5, -0.8],
        actuators: Some([vec![0.0; 8], vec![1000.0; 4]].concat()),
        ..InitialState::default()
    };
    run(p, settings(dt, duration), initial)
}

/// Largest |E(t) - E(0)| over the run.
fn energy_drift(plant: &Plant, out: &Outcome) -> f64 {
    let e0 = plant.energy(&state_at(plant, out, 0));
    (0..out.log.len())
        .map(|k| (plant.energy(&state_at(plant, out, k)) - e0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn free_flight_conserves_energy_to_rk4_accuracy() {
    let duration = 5.0;
    let (plant, coarse) = free_flight(8e-3, duration);
    let (_, fine) = free_flight(4e-3, duration);
    assert_completed(&coarse);
    assert_completed(&fine);
    let e0 = plant.energy(&state_at(&plant, &fine, 0));
    let (d_coarse, d_fine) = (energy_drift(&plant, &coarse), energy_drift(&plant, &fine));
    let ratio = d_coarse / d_fine;
    let max_theta_y = column(&fine, "swing", 1)
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "free flight: E0 = {e0:.6} J, drift {d_coarse:.3e} J (dt 8e-3), {d_fine:.3e} J \
         (dt 4e-3), ratio {ratio:.2}, max |theta_y| {max_theta_y:.3}"
    );
    // Conserved to RK4 accuracy: over 5 s the potential and kinetic energies exchange
    // hundreds of joules; the drift must stay below 1e-9 E0 (measured ~1.5e-12 E0).
    assert!(d_fine < 1e-9 * e0.abs(), "drift {d_fine:e}");
    // Fourth order: halving dt divides the drift by 2^4 = 16 (12..20 allows for the
    // next-order term). dt = 8e-3 and 4e-3 keep round-off (eps E0 sqrt(steps), ~3e-12 J)
    // far below the drift (asserted: > 30x); at dt = 2e-3 (drift ~5e-11 J) it already
    // bends the ratio to ~13.
    let round_off = f64::EPSILON * e0.abs() * (duration / 4e-3f64).sqrt();
    assert!(
        d_fine > 30.0 * round_off,
        "drift {d_fine:e} too close to round-off"
    );
    assert!((12.0..20.0).contains(&ratio), "drift ratio {ratio}");

    // Energy alone misses work-free terms (the gyroscopic w x I w does no work). With no
    // external torque and the cable pulling at the centre of mass, the body's angular
    // momentum R I w is conserved, and so is the payload's about the system's centre of
    // mass, mu l r x (v_L - v) with mu = m M / (M + m) (gravity is uniform, the cable
    // force central). Both to RK4 accuracy: relative drift < 1e-7 (measured ~1e-9).
    let (big_m, m) = (plant.params.vehicle.mass, plant.params.payload.mass);
    let mu = m * big_m / (big_m + m);
    let inertia = plant.inertia();
    let momenta = |k: usize| {
        let x = state_at(&plant, &fine, k);
        let e = row(&fine, "euler", k);
        let omega = Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2]);
        let body = rotation_from_euler(e[0], e[1], e[2]) * inertia.component_mul(&omega);
        let rel_pos = plant.payload_position(&x) - Vector3::new(x[POS], x[POS + 1], x[POS + 2]);
        let rel_vel = plant.payload_velocity(&x) - Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2]);
        (body, rel_pos.cross(&rel_vel) * mu)
    };
    let (body0, load0) = momenta(0);
    let (mut body_drift, mut load_drift) = (0.0f64, 0.0f64);
    for k in 0..fine.log.len() {
        let (body, load) = momenta(k);
        body_drift = body_drift.max((body - body0).norm() / body0.norm());
        load_drift = load_drift.max((load - load0).norm() / load0.norm());
    }
    eprintln!(
        "free flight: angular momentum drift body {body_drift:.2e}, payload {load_drift:.2e}"
    );
    assert!(
        body_drift < 1e-7,
        "body angular momentum drifted by {body_drift:e}"
    );
    assert!(
        load_drift < 1e-7,
        "payload angular momentum drifted by {load_drift:e}"
    );
}

// ---------------------------------------------------------------------------------------
// 2. with thrust: energy change = integrated rotor power

/// Composite Simpson rule on equally spaced samples (an even number of intervals).
fn simpson(y: &[f64], h: f64) -> f64 {
    let n = y.len() - 1;
    assert!(
        n >= 2 && n.is_multiple_of(2),
        "Simpson needs an even number of intervals"
    );
    let inner: f64 = (1..n)
        .map(|i| if i % 2 == 1 { 4.0 * y[i] } else { 2.0 * y[i] })
        .sum();
    h / 3.0 * (y[0] + inner + y[n])
}

#[test]
fn energy_change_equals_integrated_rotor_power() {
    let p = lossless();
    let w = Plant::new(p.clone()).unwrap().hover_speed();
    let (dt, duration) = (2e-3, 2.0);
    // Constant, unequal speeds and tilts (no actuator moves, none at a limit): the
    // rotors push, lift and twist the vehicle; the payload swings; nothing dissipates.
    let actuators = vec![
        0.05,
        -0.03,
        0.04,
        0.02, // alpha
        -0.02,
        0.03,
        0.01,
        -0.04, // beta
        1.03 * w,
        0.99 * w,
        1.02 * w,
        1.005 * w,
    ];
    let initial = InitialState {
        velocity: [0.5, -0.3, 0.2],
        euler: [0.2, -0.1, 0.4],
        body_rate: [0.5, -0.3, 0.8],
        swing: [0.2, -0.1],
        swing_rate: [0.3, 0.5],
        actuators: Some(actuators),
        ..InitialState::default()
    };
    let (plant, out) = run(p, settings(dt, duration), initial);
    assert_completed(&out);
    let n = out.log.len();
    let power: Vec<f64> = (0..n)
        .map(|k| plant.rotor_power(&state_at(&plant, &out, k)))
        .collect();
    let work = simpson(&power, dt);
    let gained =
        plant.energy(&state_at(&plant, &out, n - 1)) - plant.energy(&state_at(&plant, &out, 0));
    let scale: f64 = power.iter().map(|p| p.abs()).sum::<f64>() * dt;
    let rel = (gained - work).abs() / scale;
    eprintln!(
        "energy balance: dE = {gained:.9} J, int P dt = {work:.9} J, int |P| dt = {scale:.4} J, \
         mismatch {rel:.2e} of int |P|"
    );
    // RK4 (global error O(dt^4)) and Simpson (O(dt^4)) at dt = 2 ms on motions with
    // time scales >= 0.1 s leave ~1e-9 relative; 1e-7 is tight enough to catch a missing
    // torque-power term or a wrongly rotated force (both O(1) of the work).
    assert!(
        rel < 1e-7,
        "energy change {gained} vs work {work} (rel {rel:e})"
    );
    assert!(
        gained.abs() > 10.0,
        "the test needs the thrust to do real work"
    );
}

// ---------------------------------------------------------------------------------------
// 3. RK4 order

#[test]
fn rk4_converges_with_fourth_order() {
    // Default plant (drag and damping on: smooth), constant actuators, none at a limit,
    // tilted and spinning start, swinging payload.
    let w = Plant::new(PlantParams::default()).unwrap().hover_speed();
    let final_state = |dt: f64| {
        let initial = InitialState {
            velocity: [0.4, 0.1, -0.2],
            euler: [0.3, 0.4, 0.5],
            body_rate: [1.0, -0.7, 0.5],
            swing: [0.3, -0.2],
            swing_rate: [0.5, 0.8],
            actuators: Some(vec![
                0.1,
                -0.05,
                0.0,
                0.05,
                0.02,
                0.0,
                -0.1,
                0.03,
                1.01 * w,
                0.995 * w,
                1.0 * w,
                1.02 * w,
            ]),
            ..InitialState::default()
        };
        let (plant, out) = run(PlantParams::default(), settings(dt, 2.0), initial);
        assert_completed(&out);
        out.final_state[..plant.n_states()].to_vec()
    };
    let (x1, x2, x4) = (final_state(4e-3), final_state(2e-3), final_state(1e-3));
    let (d12, d24) = (max_abs_diff(&x1, &x2), max_abs_diff(&x2, &x4));
    let ratio = d12 / d24;
    eprintln!("rk4 order: |x(dt) - x(dt/2)| = {d12:.3e}, |x(dt/2) - x(dt/4)| = {d24:.3e}, ratio {ratio:.3}, order {:.3}", ratio.log2());
    // Order 4: ratio 2^4 = 16; 14..18 leaves room for the next-order term. The
    // differences (>1e-10) are far above round-off (~1e-14).
    assert!(d24 > 1e-12, "differences too close to round-off: {d24:e}");
    assert!((14.0..18.0).contains(&ratio), "ratio {ratio}");
}

// ---------------------------------------------------------------------------------------
// 4. hover

#[test]
fn hover_trim_stays_put() {
    let p = PlantParams::default();
    let (big_m, m, g) = (p.vehicle.mass, p.payload.mass, p.gravity);
    // The paper's numbers: 4 k_f w_h^2 = (M + m) g at 29,700 rpm (agrees to 0.08 %).
    let lift = 4.0 * p.vehicle.k_f * NOMINAL_HOVER_SPEED * NOMINAL_HOVER_SPEED;
    let rel = lift / ((big_m + m) * g) - 1.0;
    eprintln!(
        "hover: 4 k_f w_h^2 = {lift:.4} N vs (M+m) g = {:.4} N, rel {rel:.2e}",
        (big_m + m) * g
    );
    assert!(rel.abs() < 1e-3, "4 k_f w_h^2 / ((M+m) g) - 1 = {rel}");

    // Runs start at the exact trim speed, level, payload hanging (defaults).
    let (plant, out) = run(p.clone(), settings(1e-3, 10.0), InitialState::default());
    assert_completed(&out);
    assert_eq!(out.log.len(), 10_001);
    let x0 = plant.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
    let w_h = plant.hover_speed();
    assert!((w_h / NOMINAL_HOVER_SPEED - 1.0).abs() < 1e-3);
    // Largest excursion of each signal over the 10 s. At trim every force and torque
    // balances to round-off (~1e-15 m/s^2, ~1e-14 rad/s^2), which 10 s of integration
    // turns into < 1e-12: 1e-9 leaves margin yet catches any real imbalance (a 1e-9 N
    // force moves the vehicle 1e-8 m in 10 s).
    for (name, width) in [
        ("position", 3),
        ("velocity", 3),
        ("euler", 3),
        ("body_rate", 3),
        ("swing", 2),
        ("swing_rate", 2),
        ("payload_position", 3),
    ] {
        for i in 0..width {
            let initial = column(&out, name, i)[0];
            let drift = column(&out, name, i)
                .iter()
                .fold(0.0f64, |d, v| d.max((v - initial).abs()));
            assert!(drift < 1e-9, "{name}[{i}] drifted by {drift:e}");
        }
    }
    assert_eq!(
        row(&out, "payload_position", 0),
        &[0.0, 0.0, -p.payload.length]
    );
    let final_drift = max_abs_diff(&out.final_state[..ACT], &x0[..ACT]);
    assert!(final_drift < 1e-9, "final state off by {final_drift:e}");
    // Actuators are not commanded: they hold exactly.
    assert_eq!(&out.final_state[ACT..], &x0[ACT..]);
    // The hanging payload's cable carries its weight: T = m g (to round-off).
    for t in column(&out, "tension", 0) {
        assert!(
            (t - m * g).abs() < 1e-12 * m * g,
            "tension {t} vs m g {}",
            m * g
        );
    }
    assert!(column(&out, "saturated", 0).iter().all(|&s| s == 0.0));
}

// ---------------------------------------------------------------------------------------
// 5. small-swing frequency

/// Times where `y` crosses zero (linear interpolation between samples).
fn zero_crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    (1..y.len())
        .filter(|&k| (y[k - 1] < 0.0) != (y[k] < 0.0))
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * y[k - 1] / (y[k - 1] - y[k]))
        .collect()
}

#[test]
fn small_swing_frequency_under_a_free_vehicle() {
    // Thrust at hover trim balances (M + m) g, the vehicle is level and free to move
    // sideways. Linearised: M x'' = T theta, m (x'' + l theta'') = -T theta with T = m g,
    // so theta'' = -(g / l) (M + m) / M theta.
    let p = lossless();
    let (big_m, m, l, g) = (p.vehicle.mass, p.payload.mass, p.payload.length, p.gravity);
    let expected = (g / l * (big_m + m) / big_m).sqrt();
    for axis in 0..2 {
        let mut swing = [0.0; 2];
        swing[axis] = 0.02;
        let initial = InitialState {
            swing,
            ..InitialState::default()
        };
        let (_, out) = run(p.clone(), settings(1e-3, 10.0), initial);
        assert_completed(&out);
        let t = column(&out, "time", 0);
        let theta = column(&out, "swing", axis);
        let crossings = zero_crossings(&t, &theta);
        assert!(
            crossings.len() >= 10,
            "only {} zero crossings",
            crossings.len()
        );
        let half_period =
            (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let measured = std::f64::consts::PI / half_period;
        let rel = measured / expected - 1.0;
        eprintln!(
            "swing axis {axis}: {} crossings, omega = {measured:.6} rad/s vs {expected:.6} \
             (rel {rel:.2e}; a pinned pendulum would give {:.4})",
            crossings.len(),
            (g / l).sqrt()
        );
        // 0.5 %: the finite amplitude shifts the frequency by ~theta0^2 / 16 = 2.5e-5,
        // the interpolated crossings by < 1e-6 s; a pinned-vehicle pendulum (sqrt(g/l))
        // is 9 % off, a wrong mass ratio more.
        assert!(rel.abs() < 5e-3, "swing frequency {measured} vs {expected}");
        // No horizontal external force: the horizontal centre of mass stays put.
        let com = |k: usize| {
            let (pv, pl) = (row(&out, "position", k), row(&out, "payload_position", k));
            [big_m * pv[0] + m * pl[0], big_m * pv[1] + m * pl[1]]
        };
        let c0 = com(0);
        let com_drift = (0..out.log.len())
            .map(|k| max_abs_diff(&com(k), &c0))
            .fold(0.0, f64::max);
        assert!(
            com_drift < 1e-9,
            "horizontal centre of mass moved {com_drift:e}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 6. cable tension

#[test]
fn tension_matches_the_payload_acceleration() {
    let p = PlantParams::default();
    let w = Plant::new(p.clone()).unwrap().hover_speed();
    let dt = 1e-3;
    let initial = InitialState {
        velocity: [0.5, -0.3, 0.2],
        euler: [0.2, -0.1, 0.4],
        body_rate: [0.5, -0.3, 0.8],
        swing: [0.4, -0.3],
        swing_rate: [1.0, -0.6],
        actuators: Some(vec![
            0.1,
            0.0,
            -0.1,
            0.0,
            0.0,
            0.05,
            0.0,
            0.05,
            1.1 * w,
            0.95 * w,
            1.05 * w,
            0.98 * w,
        ]),
        ..InitialState::default()
    };
    let (plant, out) = run(p.clone(), settings(dt, 0.5), initial);
    assert_completed(&out);
    let (m, g) = (p.payload.mass, p.gravity);
    let n = out.log.len();
    let v: Vec<_> = (0..n)
        .map(|k| plant.payload_velocity(&state_at(&plant, &out, k)))
        .collect();
    let tension = column(&out, "tension", 0);
    let mut worst: f64 = 0.0;
    let (mut t_min, mut t_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 2..n - 2 {
        // Fourth-order central difference of the payload velocity along the RK4 run.
        let a = (v[k - 2] - v[k - 1] * 8.0 + v[k + 1] * 8.0 - v[k + 2]) / (12.0 * dt);
        let x = state_at(&plant, &out, k);
        let (sx, cx) = x[SWING].sin_cos();
        let (sy, cy) = x[SWING + 1].sin_cos();
        let r = Vector3::new(-sy, sx * cy, -cx * cy);
        let independent = -m * r.dot(&(a + Vector3::new(0.0, 0.0, g)));
        worst = worst.max((independent - tension[k]).abs());
        t_min = t_min.min(tension[k]);
        t_max = t_max.max(tension[k]);
    }
    eprintln!("tension: range [{t_min:.4}, {t_max:.4}] N, worst mismatch {worst:.2e} N");
    // The tension must vary for this to test anything.
    assert!(t_max - t_min > 0.5, "tension range [{t_min}, {t_max}]");
    // Difference error ~ dt^4 |d5 v| / 30 and the RK4 trajectory error's derivative are
    // both < 1e-9 N here; round-off 1e-16 * 1 m/s / 1e-3 s ~ 1e-13. A wrong tension
    // formula (sign, missing centripetal or gravity term) is off by >= 0.1 N.
    assert!(worst < 1e-6, "tension off by {worst:e} N");
}

// ---------------------------------------------------------------------------------------
// 7. actuator limits

#[test]
fn limits_clip_and_report_saturation() {
    let p = PlantParams::default();
    let (dt, t_on) = (1e-3, 0.2005);
    // Index j of actuator: alpha_i = i, beta_i = 4 + i, omega_i = 8 + i (rotors 0..3).
    // Paired commands (rotors 0 & 2, 1 & 3) keep the wrench nearly balanced so the run
    // itself stays tame; what is tested is the actuator logic.
    let mut cmd = vec![0.0; 12];
    cmd[0] = 1.0; // alpha_0 -> +tilt_max at 1 rad/s (within its rate limit)
    cmd[2] = -1.0; // alpha_2 -> -tilt_max
    cmd[5] = -20.0; // beta_1: rate beyond tilt_rate_max = 10, then -tilt_max
    cmd[7] = -20.0; // beta_3
    cmd[8] = 2e4; // omega_0 -> omega_max (within its rate limit)
    cmd[10] = 2e4; // omega_2
    cmd[9] = -2e5; // omega_1: rate beyond omega_rate_max = 1e5, then omega_min
    cmd[11] = -2e5; // omega_3
    let schedule = Schedule {
        times: vec![0.0, t_on],
        values: vec![vec![0.0; 12], cmd.clone()],
    };
    let (plant, out) = run_with(
        p,
        settings(dt, 1.0),
        InitialState::default(),
        open_loop(schedule),
        DisturbanceSchedules::default(),
    );
    assert_completed(&out);
    let t = column(&out, "time", 0);
    let first_on = t.iter().position(|&s| s > t_on).unwrap(); // first sample applying cmd
    let t_start = t[first_on];
    for (j, &command) in cmd.iter().enumerate() {
        let (lo, hi) = plant.actuator_bounds(j);
        let rate_max = plant.actuator_rate_max(j);
        let x = column(&out, "actuators", j);
        let u = column(&out, "u", j);
        let sat = column(&out, "saturated", j);
        let x0 = x[0];
        // The state never leaves its range (the clamp is exact; 1e-12 for round-off).
        for &v in &x {
            assert!(
                v >= lo - 1e-12 && v <= hi + 1e-12,
                "actuator {j} = {v} outside [{lo}, {hi}]"
            );
        }
        // Before the command nothing moves and nothing is flagged.
        for k in 0..first_on {
            assert_eq!(sat[k], 0.0, "actuator {j} flagged at t = {}", t[k]);
            assert_eq!(x[k], x0);
        }
        if command == 0.0 {
            assert!(sat.iter().all(|&s| s == 0.0), "idle actuator {j} flagged");
            assert!(x.iter().all(|&v| v == x0), "idle actuator {j} moved");
            continue;
        }
        let rate_limited = command.abs() > rate_max;
        let applied = command.clamp(-rate_max, rate_max);
        let target = if applied > 0.0 { hi } else { lo };
        let t_hit = t_start + (target - x0) / applied;
        assert!(
            t_hit < 0.9,
            "actuator {j} would not reach its limit in the run"
        );
        for k in first_on..t.len() {
            // The rate actually applied is the clipped one.
            assert_eq!(u[k], applied, "actuator {j} rate at t = {}", t[k]);
            if t[k] < t_hit - 2.0 * dt {
                // A constant rate integrates exactly: x = x0 + rate (t - t_start).
                let expected = x0 + applied * (t[k] - t_start);
                assert!((x[k] - expected).abs() < 1e-9 * expected.abs().max(1.0));
                let want = if rate_limited { 1.0 } else { 0.0 };
                assert_eq!(
                    sat[k], want,
                    "actuator {j} flag at t = {} (before its limit)",
                    t[k]
                );
            } else if t[k] > t_hit + 2.0 * dt {
                // Held at the limit, and flagged while it binds.
                assert!(
                    (x[k] - target).abs() < 1e-12,
                    "actuator {j} = {} at t = {}",
                    x[k],
                    t[k]
                );
                assert_eq!(
                    sat[k], 1.0,
                    "actuator {j} not flagged at its limit, t = {}",
                    t[k]
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// 8. failure reporting

#[test]
fn swing_singularity_is_reported_with_its_time() {
    // A hard kick of the swing rate sends the payload over toward theta_y = 90 deg.
    let initial = InitialState {
        swing_rate: [0.0, 10.0],
        ..InitialState::default()
    };
    let s = settings(1e-3, 5.0);
    let limit = s.swing_limit;
    let (_, out) = run(PlantParams::default(), s, initial);
    let Some(SlungError::SwingSingularity { time, angle_deg }) = out.failure.clone() else {
        panic!("expected a swing singularity, got {:?}", out.failure);
    };
    eprintln!("swing singularity at t = {time:.4} s, theta_y = {angle_deg:.3} deg");
    assert!(time > 0.0 && time < 5.0);
    assert!(
        (time - out.steps as f64 * 1e-3).abs() < 1e-12,
        "time is the failing step's"
    );
    assert!(angle_deg.abs() > limit.to_degrees() && angle_deg.abs() < 90.0);
    assert!(out.final_state[SWING + 1].abs() > limit);
    // Everything logged before is on the valid side.
    let theta_y = column(&out, "swing", 1);
    assert!(theta_y.iter().all(|v| v.abs() <= limit));
    assert!(*column(&out, "time", 0).last().unwrap() < time);
}

#[test]
fn runaway_body_rate_is_reported_as_divergence() {
    // A huge torque disturbance about each principal axis in turn (both signs).
    for (axis, torque) in [(0, 50.0), (1, -50.0), (2, 50.0)] {
        let p = PlantParams::default();
        let (inertia, dt) = (p.vehicle.inertia[axis], 1e-3);
        let s = settings(dt, 1.0);
        let max_rate = s.max_body_rate;
        let mut tau = vec![0.0; 3];
        tau[axis] = torque;
        let disturbance = DisturbanceSchedules {
            torque: Schedule::constant(tau),
            ..DisturbanceSchedules::default()
        };
        let (_, out) = run_with(
            p,
            s,
            InitialState::default(),
            open_loop(Schedule::default()),
            disturbance,
        );
        let Some(SlungError::Diverged { time, state, value }) = out.failure.clone() else {
            panic!("axis {axis}: expected divergence, got {:?}", out.failure);
        };
        eprintln!("diverged at t = {time:.4} s: {state} = {value:.3}");
        assert_eq!(state, format!("body_rate.{}", ["x", "y", "z"][axis]));
        assert!(value.abs() > max_rate);
        // About a principal axis from rest, w x I w = 0: w = (torque / I) t exactly (RK4
        // is exact for a constant acceleration), so the run must stop at the first step
        // past t* = max_rate I / |torque|.
        let t_star = max_rate * inertia / torque.abs();
        assert!(
            time > t_star && time <= t_star + dt + 1e-12,
            "axis {axis}: stopped at {time}, t* = {t_star}"
        );
        assert!((value - torque / inertia * time).abs() < 1e-9 * value.abs());
    }
}

// ---------------------------------------------------------------------------------------
// 9. rotor counts

#[test]
fn two_four_and_six_rotors_hover_at_trim() {
    for n in [2, 3, 4, 6] {
        let mut p = PlantParams::default();
        p.vehicle.n_rotors = n;
        let plant = Plant::new(p.clone()).unwrap();
        let x0 = plant.hover_state([0.0; 3], [0.0; 3], [0.0; 2], [0.0; 2]);
        let rates = plant.rates(&x0, &Disturbance::default());
        let (total, g) = (plant.total_mass(), p.gravity);
        // n k_f w^2 = (M + m) g, straight up.
        let f = rates.force_body;
        assert!(
            (f.z - total * g).abs() < 1e-12 * total * g,
            "n={n}: thrust {}",
            f.z
        );
        assert!(f.x.abs() < 1e-12 && f.y.abs() < 1e-12, "n={n}: {f:?}");
        let w2 = plant.hover_speed().powi(2);
        let yaw = p.vehicle.k_c * w2;
        if n % 2 == 1 {
            // Control: an odd rotor count leaves one unpaired reaction torque, -k_c w^2 e3.
            let t = rates.torque_body;
            assert!((t.z + yaw).abs() < 1e-9 * yaw, "n={n}: {t:?}");
            continue;
        }
        // Even n: spins alternate, the reaction torques and the arm moments cancel.
        assert!(
            rates.torque_body.norm() < 1e-12,
            "n={n}: {:?}",
            rates.torque_body
        );
        let (_, out) = run(p, settings(1e-3, 2.0), InitialState::default());
        assert_completed(&out);
        let drift = max_abs_diff(&out.final_state, &x0);
        eprintln!("n = {n}: hover drift after 2 s {drift:.2e}");
        assert!(drift < 1e-9, "n={n}: drifted {drift:e}");
    }
}
