//! The core's seams: a control law plugged in through the trait, the named log, the
//! steppable run and its chunked log, the run status, the wind input and the schema.

mod common;

use common::column;
use nalgebra::Vector3;
use slung_core::config::{read, schema, to_value, Value};
use slung_core::control::{
    AdaptiveConfig, ControlLaw, MsscConfig, OpenLoopConfig, SampleInput, StageInput,
};
use slung_core::log::{Channel, FieldSpec, Log};
use slung_core::reference::{ReferenceSpec, Waypoints};
use slung_core::schedule::{LinearSchedule, Schedule};
use slung_core::sim::Outcome;
use slung_core::{
    ControllerSpec, Disturbance, InitialState, Plant, PlantParams, RunConfig, RunStatus,
    SimSettings, Simulation, SlungError,
};

/// A law that exists only here: every rotor accelerates at a constant rate, the tilts
/// stay put, and one state integrates the mean rotor speed.
struct ConstantRate {
    rate: f64,
    n_rotors: usize,
    integral: Channel,
}

impl ControlLaw for ConstantRate {
    fn n_states(&self) -> usize {
        1
    }

    fn state_name(&self, _i: usize) -> String {
        "speed_integral".into()
    }

    fn declare_log(&mut self, log: &mut Log) {
        self.integral = log.declare(FieldSpec::new(
            "speed_integral",
            &[],
            "rad",
            "integral of the mean rotor speed",
        ));
    }

    fn sample(&mut self, _input: &SampleInput<'_>, u: &mut [f64], saturated: &mut [bool]) {
        let n = self.n_rotors;
        u[..2 * n].fill(0.0);
        u[2 * n..].fill(self.rate);
        saturated.fill(false);
    }

    fn record(&self, log: &mut Log, states: &[f64]) {
        log.put(self.integral, states);
    }

    fn state_derivative(&self, input: &StageInput<'_>, out: &mut [f64]) {
        let n = self.n_rotors;
        let speeds = &input.x[17 + 2 * n..17 + 3 * n];
        out[0] = speeds.iter().sum::<f64>() / n as f64;
    }
}

fn short(duration: f64) -> SimSettings {
    SimSettings {
        duration,
        ..SimSettings::default()
    }
}

#[test]
fn a_law_plugged_in_through_the_trait_runs_without_touching_the_loop() {
    let config = RunConfig {
        settings: short(0.5),
        ..RunConfig::default()
    };
    let rate = 200.0;
    let law = ConstantRate {
        rate,
        n_rotors: 4,
        integral: Channel::default(),
    };
    let out = Simulation::with_law(config, Box::new(law))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(out.status, RunStatus::Ok);
    let omega0 = PlantParams::default().hover_speed();
    let t = column(&out, "time", 0);
    let speed = column(&out, "actuators", 8);
    let integral = column(&out, "speed_integral", 0);
    for k in 0..t.len() {
        // RK4 is exact on these polynomials: omega = omega0 + rate t, its integral.
        let expected_speed = omega0 + rate * t[k];
        let expected_integral = omega0 * t[k] + 0.5 * rate * t[k] * t[k];
        assert!((speed[k] - expected_speed).abs() < 1e-9 * omega0, "k = {k}");
        assert!(
            (integral[k] - expected_integral).abs() < 1e-9 * omega0,
            "k = {k}"
        );
    }
    let spec = out.log.field("speed_integral").unwrap().spec;
    assert_eq!((spec.unit.as_str(), spec.width()), ("rad", 1));
    // The climb the law causes is the plant's own: more thrust, upward acceleration.
    assert!(column(&out, "position", 2).last().unwrap() > &0.0);
}

fn adaptive_step(duration: f64) -> RunConfig {
    common::paper_step(
        ControllerSpec::Mssc(MsscConfig {
            adaptive: Some(AdaptiveConfig::default()),
            ..MsscConfig::default()
        }),
        SimSettings {
            duration,
            control_period: 5e-3,
            log_every: 7,
            ..SimSettings::default()
        },
    )
}

#[test]
fn n_steps_then_m_steps_equal_n_plus_m_steps_bit_for_bit() {
    let whole = Simulation::new(adaptive_step(3.0)).unwrap().run().unwrap();
    let mut sim = Simulation::new(adaptive_step(3.0)).unwrap();
    let mut log: Option<Log> = None;
    // Chunks of awkward sizes, across control samples and log strides.
    for chunk in [1, 777, 3, 1000, 13, 5000].iter().cycle() {
        let finished = sim.advance(*chunk);
        let part = sim.take_log();
        match &mut log {
            None => log = Some(part),
            Some(l) => l.append(part),
        }
        if finished {
            break;
        }
    }
    let pieces = sim.finish();
    assert!(
        pieces.log.is_empty(),
        "every row was handed over in a chunk"
    );
    let chunked = Outcome {
        log: log.unwrap(),
        ..pieces
    };
    assert_eq!(chunked, whole);
    assert_eq!(whole.steps, 3000);
    assert!(whole.log.len() > 400);
}

#[test]
fn the_run_status_says_how_it_ended() {
    let ok = Simulation::new(RunConfig {
        settings: short(0.1),
        ..RunConfig::default()
    })
    .unwrap()
    .run()
    .unwrap();
    assert_eq!((ok.status, ok.failure.clone()), (RunStatus::Ok, None));

    let spinning = RunConfig {
        settings: short(2.0),
        disturbance: slung_core::run_config::DisturbanceSchedules {
            torque: Schedule::constant(vec![50.0, 0.0, 0.0]),
            ..Default::default()
        },
        ..RunConfig::default()
    };
    let diverged = Simulation::new(spinning).unwrap().run().unwrap();
    assert_eq!(diverged.status, RunStatus::Diverged);
    assert!(matches!(
        diverged.failure,
        Some(SlungError::Diverged { .. })
    ));

    let swinging = RunConfig {
        settings: short(1.0),
        initial: InitialState {
            swing: [1.2, 0.0],
            swing_rate: [3.0, 0.0],
            ..InitialState::default()
        },
        ..RunConfig::default()
    };
    let slack = Simulation::new(swinging.clone()).unwrap().run().unwrap();
    assert_eq!(
        (slack.status, slack.failure.is_none()),
        (RunStatus::SlackCable, true)
    );
    assert!(slack.slack_time.is_some_and(|t| t > 0.0 && t < 1.0));

    let mut sim = Simulation::new(swinging).unwrap();
    assert!(!sim.advance(100));
    sim.interrupt();
    assert!(sim.advance(100), "an interrupted run is finished");
    let stopped = sim.finish();
    assert_eq!(
        (stopped.status, stopped.steps),
        (RunStatus::Interrupted, 100)
    );
    let names: Vec<&str> = RunStatus::ALL.iter().map(RunStatus::as_str).collect();
    assert_eq!(
        names,
        ["ok", "diverged", "lost", "slack_cable", "interrupted"]
    );
}

#[test]
fn the_initial_sample_is_checked_like_every_other() {
    let out = Simulation::new(RunConfig {
        settings: short(1.0),
        initial: InitialState {
            body_rate: [0.0, 120.0, 0.0],
            ..InitialState::default()
        },
        ..RunConfig::default()
    })
    .unwrap()
    .run()
    .unwrap();
    assert_eq!(
        (out.status, out.steps, out.log.len()),
        (RunStatus::Diverged, 0, 1)
    );
    assert!(matches!(out.failure, Some(SlungError::Diverged { time, .. }) if time == 0.0));
}

#[test]
fn wind_acts_through_the_vehicle_drag_on_the_air_relative_velocity() {
    let plant = Plant::new(PlantParams::default()).unwrap();
    let x = plant.hover_state([0.0; 3], [0.1, -0.2, 0.3], [0.2, -0.1], [0.5, 0.3]);
    let wind = Vector3::new(8.0, -2.0, 0.5);
    let with_wind = plant.rates(
        &x,
        &Disturbance {
            wind,
            ..Disturbance::default()
        },
    );
    // At rest, air moving at w drags the vehicle as a force c_v w would.
    let as_force = plant.rates(
        &x,
        &Disturbance {
            force: wind * plant.params.vehicle.drag,
            ..Disturbance::default()
        },
    );
    assert_eq!(with_wind.accel, as_force.accel);
    assert_eq!(with_wind.swing_accel, as_force.swing_accel);

    // In a run, the wind schedule is linear between its samples and is logged.
    let config = RunConfig {
        settings: short(0.5),
        wind: LinearSchedule {
            times: vec![0.0, 0.4],
            values: vec![vec![0.0, 0.0, 0.0], vec![4.0, 0.0, 0.0]],
        },
        ..RunConfig::default()
    };
    let out = Simulation::new(config).unwrap().run().unwrap();
    let t = column(&out, "time", 0);
    let wx = column(&out, "wind", 0);
    for (ti, wi) in t.iter().zip(&wx) {
        let expected = 10.0 * ti.min(0.4);
        assert!((wi - expected).abs() < 1e-12, "t = {ti}: {wi}");
    }
    assert!(
        column(&out, "velocity", 0).last().unwrap() > &0.0,
        "blown downwind"
    );
}

#[test]
fn a_run_shorter_than_a_step_and_control_periods_beyond_the_run_are_refused() {
    let refused = |settings: SimSettings| {
        let config = RunConfig {
            settings,
            ..RunConfig::default()
        };
        match Simulation::new(config) {
            Err(SlungError::InvalidParameter { name, .. }) => name,
            other => panic!("expected a refusal, got {:?}", other.map(|_| ())),
        }
    };
    assert_eq!(refused(short(5e-4)), "settings.duration");
    for period in [2.0, 1e300] {
        let settings = SimSettings {
            control_period: period,
            ..short(1.0)
        };
        assert_eq!(refused(settings), "settings.control_period");
    }
}

#[test]
fn the_memory_a_run_would_hold_is_bounded_before_it_runs() {
    let config = RunConfig {
        plant: PlantParams {
            vehicle: slung_core::VehicleParams {
                n_rotors: 64,
                ..Default::default()
            },
            ..Default::default()
        },
        settings: SimSettings {
            duration: 17_000.0,
            ..SimSettings::default()
        },
        ..RunConfig::default()
    };
    let mut sim = Simulation::new(config).unwrap();
    assert!(sim.memory_bytes() > 2 << 30);
    match sim.keep_log_in_memory() {
        Err(SlungError::InvalidParameter { name, expected, .. }) => {
            assert_eq!(name, "settings.max_log_bytes");
            assert!(expected.contains("settings.log_every") && expected.contains("stream"));
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn every_schema_field_reads_back_what_it_writes_and_names_its_path() {
    let fields = schema::<RunConfig>();
    let paths: Vec<&str> = fields.iter().map(|f| f.path.as_str()).collect();
    for path in [
        "plant.vehicle.mass",
        "plant.payload.length",
        "controller.gamma",
        "controller.adaptive.cap",
        "settings.duration",
        "reference.times",
        "initial.position",
    ] {
        assert!(paths.contains(&path), "{path} missing from the schema");
    }
    // A configuration written to plain data and read back is the same configuration.
    let config = adaptive_step(2.0);
    let value = to_value(&config);
    assert_eq!(read::<RunConfig>(&value).unwrap(), config);
    // A wrong type deep inside the controller block keeps its field name and value.
    let Value::Map(mut entries) = value else {
        unreachable!()
    };
    let controller = entries.iter_mut().find(|(k, _)| k == "controller").unwrap();
    let Value::Map(c) = &mut controller.1 else {
        unreachable!()
    };
    let adaptive = c.iter_mut().find(|(k, _)| k == "adaptive").unwrap();
    let Value::Map(a) = &mut adaptive.1 else {
        unreachable!()
    };
    a.iter_mut().find(|(k, _)| k == "cap").unwrap().1 = Value::Str("x".into());
    let err = read::<RunConfig>(&Value::Map(entries)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "controller.adaptive.cap = 'x': expected a finite number > 0"
    );
}

#[test]
fn the_open_loop_takes_commands_from_outside_clipped_to_its_limits() {
    let config = RunConfig {
        settings: short(0.1),
        controller: ControllerSpec::OpenLoop(OpenLoopConfig::default()),
        ..RunConfig::default()
    };
    let mut sim = Simulation::new(config).unwrap();
    let mut command = vec![0.0; 12];
    command[0] = 50.0; // beyond the 10 rad/s tilt-rate limit
    command[8] = 100.0;
    sim.set_command(&command).unwrap();
    assert!(sim.set_command(&[0.0; 3]).is_err());
    sim.keep_log_in_memory().unwrap();
    while !sim.advance(10) {}
    let out = sim.finish();
    let u = common::row(&out, "u", 1);
    assert_eq!((u[0], u[8]), (10.0, 100.0));
    assert_eq!(common::row(&out, "saturated", 1)[0], 1.0);
}

#[test]
fn the_mssc_takes_a_position_set_point_in_place_of_the_reference_position() {
    // The adaptive law (its states' derivative reads the set-point too) at a control
    // period of 5 steps: commanding (3, 2, 1) on a reference held at the origin is the run
    // whose reference holds (3, 2, 1), bit for bit, in every field but the logged reference.
    let tracked = adaptive_step(1.0);
    let mut commanded = adaptive_step(1.0);
    commanded.reference = Some(ReferenceSpec::Waypoints(Waypoints {
        times: vec![0.0],
        positions: vec![[0.0, 0.0, 0.0]],
        attitudes: vec![],
    }));
    let mut sim = Simulation::new(commanded).unwrap();
    sim.set_command(&[3.0, 2.0, 1.0]).unwrap();
    for bad in [&[1.0, 2.0][..], &[0.0, f64::NAN, 0.0][..]] {
        assert!(matches!(
            sim.set_command(bad),
            Err(SlungError::InvalidParameter { .. })
        ));
    }
    sim.keep_log_in_memory().unwrap();
    while !sim.advance(100) {}
    let (a, b) = (
        Simulation::new(tracked).unwrap().run().unwrap(),
        sim.finish(),
    );
    assert_eq!(a.status, RunStatus::Ok);
    for spec in a.log.specs() {
        let (x, y) = (
            a.log.field(spec.name).unwrap(),
            b.log.field(spec.name).unwrap(),
        );
        if spec.name == "reference" {
            assert_ne!(x.data, y.data);
        } else {
            assert_eq!(x.data, y.data, "{}", spec.name);
        }
    }
    assert_eq!(a.final_state, b.final_state);
}
