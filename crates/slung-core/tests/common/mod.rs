//! Helpers shared by the integration tests: the paper's step, reading a run's log back.
#![allow(dead_code)] // each test crate uses its own subset

use slung_core::math::quat_from_euler;
use slung_core::plant::{ACT, POS, QUAT, RATE, SWING, SWING_RATE, VEL};
use slung_core::reference::{ReferenceSpec, Waypoints};
use slung_core::sim::Outcome;
use slung_core::{ControllerSpec, InitialState, Plant, RunConfig, SimSettings, Simulation};

/// The paper's step target (3, 2, 1) m.
pub const STEP_TARGET: [f64; 3] = [3.0, 2.0, 1.0];

/// The paper's scenario 1 flown by `controller` with `settings`: from rest at the origin
/// with attitude (0.3, 0.4, 0.5) rad to [`STEP_TARGET`], level attitude reference, the
/// default plant.
pub fn paper_step(controller: ControllerSpec, settings: SimSettings) -> RunConfig {
    RunConfig {
        settings,
        initial: InitialState {
            euler: [0.3, 0.4, 0.5],
            ..InitialState::default()
        },
        reference: Some(ReferenceSpec::Waypoints(Waypoints {
            times: vec![0.0],
            positions: vec![STEP_TARGET],
            attitudes: vec![],
        })),
        controller,
        ..RunConfig::default()
    }
}

/// Runs `config` to its end, with the plant it built (for energies and states).
pub fn fly(config: RunConfig) -> (Plant, Outcome) {
    let sim = Simulation::new(config).expect("valid configuration");
    let plant = sim.plant().clone();
    (plant, sim.run().expect("the log fits in memory"))
}

/// Column `i` of the logged field `name`.
pub fn column(out: &Outcome, name: &str, i: usize) -> Vec<f64> {
    let f = out
        .log
        .field(name)
        .unwrap_or_else(|| panic!("no log field {name}"));
    assert!(i < f.width());
    f.data.iter().skip(i).step_by(f.width()).copied().collect()
}

/// Row `k` of the logged field `name`.
pub fn row<'a>(out: &'a Outcome, name: &str, k: usize) -> &'a [f64] {
    let f = out.log.field(name).expect("logged field");
    &f.data[k * f.width()..(k + 1) * f.width()]
}

/// The plant state at logged sample `k`, rebuilt from the log (attitude through the
/// logged Euler angles: the quaternion may come back with the opposite sign, which is
/// the same rotation; a cable that can go slack: the free payload from the logged
/// payload position and velocity).
pub fn state_at(plant: &Plant, out: &Outcome, k: usize) -> Vec<f64> {
    let mut x = vec![0.0; plant.n_states()];
    x[POS..POS + 3].copy_from_slice(row(out, "position", k));
    x[VEL..VEL + 3].copy_from_slice(row(out, "velocity", k));
    let e = row(out, "euler", k);
    x[QUAT..QUAT + 4].copy_from_slice(&quat_from_euler(e[0], e[1], e[2]));
    x[RATE..RATE + 3].copy_from_slice(row(out, "body_rate", k));
    x[SWING..SWING + 2].copy_from_slice(row(out, "swing", k));
    x[SWING_RATE..SWING_RATE + 2].copy_from_slice(row(out, "swing_rate", k));
    let n_act = plant.n_actuators();
    x[ACT..ACT + n_act].copy_from_slice(row(out, "actuators", k));
    if plant.cable_can_go_slack() {
        let free = ACT + n_act;
        x[free..free + 3].copy_from_slice(row(out, "payload_position", k));
        x[free + 3..free + 6].copy_from_slice(row(out, "payload_velocity", k));
    }
    x
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
