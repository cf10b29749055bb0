//! The run-time checks (docs/reliability.md): position bounds around the box spanned by
//! the start and the reference, the lost check, chunked stepping that never changes a run.

mod common;

use common::column;
use slung_core::control::MsscConfig;
use slung_core::reference::{ReferenceSpec, Waypoints};
use slung_core::schedule::Schedule;
use slung_core::sim::{Outcome, Pacer, TRACKING_STRIDE};
use slung_core::{
    ControllerSpec, InitialState, RunConfig, RunStatus, SimSettings, Simulation, SlungError,
};

fn settings(duration: f64) -> SimSettings {
    SimSettings {
        duration,
        ..SimSettings::default()
    }
}

fn hold(p: [f64; 3]) -> Option<ReferenceSpec> {
    waypoints(&[0.0], &[p])
}

fn waypoints(times: &[f64], positions: &[[f64; 3]]) -> Option<ReferenceSpec> {
    Some(ReferenceSpec::Waypoints(Waypoints {
        times: times.to_vec(),
        positions: positions.to_vec(),
        attitudes: vec![],
    }))
}

fn run(config: RunConfig) -> Outcome {
    Simulation::new(config).unwrap().run().unwrap()
}

/// The open loop at hover trim with a constant force `fx` [N] along x on the vehicle.
fn pushed(fx: f64, duration: f64) -> RunConfig {
    RunConfig {
        settings: settings(duration),
        disturbance: slung_core::run_config::DisturbanceSchedules {
            force: Schedule::constant(vec![fx, 0.0, 0.0]),
            ..Default::default()
        },
        ..RunConfig::default()
    }
}

fn diverged_at(out: &Outcome) -> (String, f64) {
    match &out.failure {
        Some(SlungError::Diverged { state, value, .. }) => (state.clone(), *value),
        other => panic!("expected a divergence, got {other:?}"),
    }
}

#[test]
fn the_position_bound_is_around_the_start_and_the_reference_not_the_origin() {
    // Far from the origin, with no reference: the box is around the start.
    let far = run(RunConfig {
        settings: settings(0.5),
        initial: InitialState {
            position: [500.0, -300.0, 20.0],
            ..InitialState::default()
        },
        ..RunConfig::default()
    });
    assert_eq!(far.status, RunStatus::Ok);

    // A vehicle pushed along +x leaves its bounds 1 m beyond the far side of the box
    // spanned by the start (x = 0) and the reference: x = 1 without a reference or with
    // one behind it (x = -3), x = 4 with one ahead (x = 3).
    let bound = |reference: Option<ReferenceSpec>| {
        let mut config = pushed(5.0, 20.0);
        config.settings.max_position = 1.0;
        config.reference = reference;
        let out = run(config);
        let (state, value) = diverged_at(&out);
        assert_eq!(state, "position.x");
        value
    };
    // The vehicle moves less than 3 mm per step here, so the failing value is within
    // 3 mm past the bound.
    for (reference, edge) in [
        (None, 1.0),
        (hold([-3.0, 0.0, 0.0]), 1.0),
        (hold([3.0, 0.0, 0.0]), 4.0),
    ] {
        let value = bound(reference);
        assert!(value > edge && value < edge + 3e-3, "{value} vs {edge}");
    }
}

#[test]
fn a_far_target_is_reached_without_divergence_or_loss() {
    // 150 m away with the default 100 m bound and 10 m / 10 s lost check: the FT-MSSC
    // flies there at its v_max and arrives.
    let out = run(RunConfig {
        settings: SimSettings {
            log_every: 1000,
            ..settings(170.0)
        },
        reference: hold([150.0, 0.0, 0.0]),
        controller: ControllerSpec::Mssc(MsscConfig::default()),
        ..RunConfig::default()
    });
    assert_eq!(out.status, RunStatus::Ok, "{:?}", out.failure);
    let x = column(&out, "position", 0);
    assert!((x.last().unwrap() - 150.0).abs() < 0.01, "{x:?}");
}

#[test]
fn a_run_that_stays_away_from_its_reference_is_lost_after_lost_time() {
    // Hovering at the origin with the reference 50 m away: farther than lost_distance
    // from t = 0 on and never closer (by more than round-off: progress must be
    // LOST_PROGRESS of lost_distance), so lost at the first check at or after lost_time.
    let out = run(RunConfig {
        settings: SimSettings {
            lost_time: 2.0,
            ..settings(5.0)
        },
        reference: hold([50.0, 0.0, 0.0]),
        ..RunConfig::default()
    });
    assert_eq!(out.status, RunStatus::Lost);
    match out.failure {
        Some(SlungError::Lost { time, distance, .. }) => {
            assert!((2.0..2.0 + 1e-3 * TRACKING_STRIDE as f64).contains(&time));
            assert!((distance - 50.0).abs() < 1e-6);
        }
        other => panic!("expected lost, got {other:?}"),
    }
    // Within lost_distance of it, the same run is ok.
    let near = run(RunConfig {
        settings: SimSettings {
            lost_time: 2.0,
            lost_distance: 60.0,
            ..settings(5.0)
        },
        reference: hold([50.0, 0.0, 0.0]),
        ..RunConfig::default()
    });
    assert_eq!(near.status, RunStatus::Ok);
}

#[test]
fn a_closed_loop_run_blown_away_inside_its_bounds_is_lost() {
    // A force beyond the tilt authority (about 34 N) pushes the FT-MSSC off its target
    // against a large drag, at a few m/s: inside the 100 m bound for long after it has
    // been more than 10 m off and getting farther for 10 s.
    let mut config = pushed(60.0, 40.0);
    config.plant.vehicle.drag = 10.0;
    config.reference = hold([0.0, 0.0, 0.0]);
    config.controller = ControllerSpec::Mssc(MsscConfig::default());
    let out = run(config);
    assert_eq!(out.status, RunStatus::Lost, "{:?}", out.failure);
    let x = column(&out, "position", 0);
    let last = *x.last().unwrap();
    assert!(last > 10.0 && last < 100.0, "{last}");
}

#[test]
fn the_reference_moving_away_is_not_held_against_an_approaching_vehicle() {
    // The FT-MSSC approaches a target 30 m away at its v_max (about 1 m/s); at 5 s the
    // target jumps 30 m farther. The vehicle goes on approaching, so it is never lost,
    // although it is farther from the new target than its closest approach to the old one
    // for well over lost_time.
    let out = run(RunConfig {
        settings: SimSettings {
            log_every: 1000,
            ..settings(40.0)
        },
        reference: waypoints(&[0.0, 5.0], &[[30.0, 0.0, 0.0], [60.0, 0.0, 0.0]]),
        controller: ControllerSpec::Mssc(MsscConfig::default()),
        ..RunConfig::default()
    });
    assert_eq!(out.status, RunStatus::Ok, "{:?}", out.failure);
    let x = column(&out, "position", 0);
    assert!(*x.last().unwrap() > 25.0 && *x.last().unwrap() < 60.0);
}

#[test]
fn stepping_in_paced_chunks_gives_the_run_of_one_call_bit_for_bit() {
    let config = || RunConfig {
        settings: settings(1.5),
        reference: hold([1.0, -0.5, 0.3]),
        controller: ControllerSpec::Mssc(MsscConfig::default()),
        ..RunConfig::default()
    };
    let whole = run(config());
    let mut sim = Simulation::new(config()).unwrap();
    sim.keep_log_in_memory().unwrap();
    let mut pacer = Pacer::default();
    let mut chunks = 0;
    while !pacer.advance(&mut sim, 777) {
        chunks += 1;
    }
    let paced = sim.finish();
    assert!(chunks > 1);
    assert_eq!(paced, whole);
}
