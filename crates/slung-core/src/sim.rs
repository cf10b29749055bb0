//! The simulation loop: RK4 over plant and controller states, zero-order-hold control,
//! strided logging and run-time checks (docs/spec.md §4).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::control::{Mssc, MsscConfig, Waypoints, CHANNELS};
use crate::error::{length, non_negative, positive, Result, SlungError};
use crate::math::{euler_from_rotation, quat_from_euler};
use crate::params::PlantParams;
use crate::plant::{
    state_name, Disturbance, Plant, Rates, WrenchMemo, ACT, POS, QUAT, RATE, SWING, SWING_RATE, VEL,
};
use crate::rk4::Rk4;
use crate::schedule::Schedule;

/// Integration, control and logging settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Integration step [s].
    pub dt: f64,
    /// Simulated time [s].
    pub duration: f64,
    /// Control period [s]: a whole multiple of dt; the input is held between samples.
    pub control_period: f64,
    /// Record every `log_every`-th step (and the last).
    pub log_every: usize,
    /// Stop with an error when the cable goes slack, instead of flagging it.
    pub stop_on_slack: bool,
    /// The run has diverged once |position| exceeds this [m].
    pub max_position: f64,
    /// The run has diverged once any |body rate| exceeds this [rad/s].
    pub max_body_rate: f64,
    /// Largest |theta_y| before the swing parametrisation's singularity [rad].
    pub swing_limit: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            dt: 1e-3,
            duration: 20.0,
            control_period: 1e-3,
            log_every: 1,
            stop_on_slack: false,
            max_position: 100.0,
            max_body_rate: 100.0,
            swing_limit: 89f64.to_radians(),
        }
    }
}

impl SimSettings {
    /// Checks the settings; returns (number of steps, steps per control sample).
    pub fn validate(&self) -> Result<(usize, usize)> {
        positive("settings.dt", self.dt)?;
        non_negative("settings.duration", self.duration)?;
        positive("settings.control_period", self.control_period)?;
        if self.log_every == 0 {
            return Err(SlungError::invalid(
                "settings.log_every",
                0,
                "an integer >= 1",
            ));
        }
        positive("settings.max_position", self.max_position)?;
        positive("settings.max_body_rate", self.max_body_rate)?;
        if !(self.swing_limit > 0.0 && self.swing_limit < std::f64::consts::FRAC_PI_2) {
            return Err(SlungError::invalid(
                "settings.swing_limit",
                self.swing_limit,
                "an angle in (0, pi/2) rad",
            ));
        }
        let ratio = self.control_period / self.dt;
        let every = ratio.round();
        if every < 1.0 || (ratio - every).abs() > 1e-9 * ratio {
            return Err(SlungError::invalid(
                "settings.control_period",
                self.control_period,
                format!("a whole multiple (>= 1) of settings.dt = {}", self.dt),
            ));
        }
        let steps = (self.duration / self.dt).round();
        if steps > 1e10 {
            return Err(SlungError::invalid(
                "settings.duration",
                self.duration,
                "at most 1e10 integration steps",
            ));
        }
        Ok((steps as usize, every as usize))
    }
}

/// Initial state in the API's terms (docs/spec.md §2: actuators at hover trim unless given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialState {
    /// Vehicle position [m].
    pub position: [f64; 3],
    /// Vehicle velocity [m/s].
    pub velocity: [f64; 3],
    /// ZYX Euler angles (roll, pitch, yaw) [rad].
    pub euler: [f64; 3],
    /// Body rates [rad/s].
    pub body_rate: [f64; 3],
    /// Swing angles (theta_x, theta_y) [rad].
    pub swing: [f64; 2],
    /// Swing rates [rad/s].
    pub swing_rate: [f64; 2],
    /// Actuator state (alpha_1..n, beta_1..n, omega_1..n) [rad, rad, rad/s];
    /// `None`: zero tilt and every rotor at the hover trim speed.
    pub actuators: Option<Vec<f64>>,
}

impl Default for InitialState {
    fn default() -> Self {
        InitialState {
            position: [0.0; 3],
            velocity: [0.0; 3],
            euler: [0.0; 3],
            body_rate: [0.0; 3],
            swing: [0.0; 2],
            swing_rate: [0.0; 2],
            actuators: None,
        }
    }
}

impl InitialState {
    /// The plant state vector this describes.
    pub fn to_state(&self, plant: &Plant) -> Result<Vec<f64>> {
        let mut x = plant.hover_state(self.position, self.euler, self.swing, self.swing_rate);
        x[VEL..VEL + 3].copy_from_slice(&self.velocity);
        x[RATE..RATE + 3].copy_from_slice(&self.body_rate);
        if let Some(a) = &self.actuators {
            length("initial.actuators", a.len(), plant.n_actuators())?;
            x[ACT..].copy_from_slice(a);
        }
        x[QUAT..QUAT + 4].copy_from_slice(&quat_from_euler(
            self.euler[0],
            self.euler[1],
            self.euler[2],
        ));
        plant.validate_state(&x)?;
        Ok(x)
    }
}

/// Disturbance schedules: force on the vehicle (world frame) [N] and torque (body) [N m].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct DisturbanceSchedules {
    pub force: Schedule,
    pub torque: Schedule,
}

impl DisturbanceSchedules {
    #[inline(always)]
    fn at(&self, t: f64) -> Disturbance {
        let pick = |s: &Schedule| {
            s.at(t)
                .map_or_else(Vector3::zeros, |v| Vector3::new(v[0], v[1], v[2]))
        };
        Disturbance {
            force: pick(&self.force),
            torque: pick(&self.torque),
        }
    }
}

/// Who sets the actuator rates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // built once per run
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControlSpec {
    /// A piecewise-constant actuator-rate schedule (3n values per row).
    OpenLoop {
        #[serde(default)]
        schedule: Schedule,
    },
    /// The robust or adaptive FT-MSSC tracking waypoints.
    Mssc {
        #[serde(default)]
        config: MsscConfig,
        reference: Waypoints,
    },
}

/// Everything one run needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    #[serde(default)]
    pub plant: PlantParams,
    #[serde(default)]
    pub settings: SimSettings,
    #[serde(default)]
    pub initial: InitialState,
    #[serde(default)]
    pub disturbance: DisturbanceSchedules,
    pub control: ControlSpec,
}

/// A recorded signal: `data` holds `width` values per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct LogField {
    pub name: &'static str,
    pub width: usize,
    pub data: Vec<f64>,
}

/// The recorded signals of one run, one row per logged sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    pub fields: Vec<LogField>,
}

impl Log {
    fn with_fields(spec: &[(&'static str, usize)], capacity: usize) -> Self {
        Log {
            fields: spec
                .iter()
                .map(|&(name, width)| LogField {
                    name,
                    width,
                    data: Vec::with_capacity(width * capacity),
                })
                .collect(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.fields
            .first()
            .map_or(0, |f| f.data.len() / f.width.max(1))
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn field(&self, name: &str) -> Option<&LogField> {
        self.fields.iter().find(|f| f.name == name)
    }
}

/// The result of a run: the log up to the end or the failure, and what went wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub log: Log,
    /// Why the run stopped early, if it did.
    pub failure: Option<SlungError>,
    /// First time the cable tension was negative [s].
    pub slack_time: Option<f64>,
    /// Smallest cable tension seen at any step [N].
    pub min_tension: f64,
    /// Integration steps taken.
    pub steps: usize,
    /// The final state (plant, then controller states).
    pub final_state: Vec<f64>,
}

enum Controller {
    OpenLoop(Schedule),
    Mssc(Box<Mssc>),
}

/// A configured run, ready to execute.
pub struct Simulation {
    plant: Plant,
    settings: SimSettings,
    steps: usize,
    control_every: usize,
    disturbance: DisturbanceSchedules,
    controller: Controller,
    x0: Vec<f64>,
}

const PLANT_FIELDS: [(&str, usize); 9] = [
    ("time", 1),
    ("position", 3),
    ("velocity", 3),
    ("euler", 3),
    ("body_rate", 3),
    ("swing", 2),
    ("swing_rate", 2),
    ("payload_position", 3),
    ("tension", 1),
];

impl Simulation {
    /// Validates everything and builds the run.
    pub fn new(config: RunConfig) -> Result<Self> {
        let plant = Plant::new(config.plant)?;
        let (steps, control_every) = config.settings.validate()?;
        config.disturbance.force.validate("disturbance.force", 3)?;
        config
            .disturbance
            .torque
            .validate("disturbance.torque", 3)?;
        let controller = match config.control {
            ControlSpec::OpenLoop { schedule } => {
                schedule.validate("control.schedule", plant.n_actuators())?;
                Controller::OpenLoop(schedule)
            }
            ControlSpec::Mssc {
                config: c,
                reference,
            } => Controller::Mssc(Box::new(Mssc::new(c, &reference, &plant)?)),
        };
        let mut x0 = config.initial.to_state(&plant)?;
        if let Controller::Mssc(m) = &controller {
            x0.extend(std::iter::repeat_n(0.0, m.n_states()));
        }
        Ok(Simulation {
            plant,
            settings: config.settings,
            steps,
            control_every,
            disturbance: config.disturbance,
            controller,
            x0,
        })
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// Total number of integration steps.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Runs to the end (or the first failure).
    pub fn run(&mut self) -> Outcome {
        self.run_with_progress(|_| true)
    }

    /// Runs, calling `progress(steps_done)` about a hundred times along the way; the run
    /// stops with `SlungError::Interrupted` when it returns false.
    pub fn run_with_progress(&mut self, mut progress: impl FnMut(usize) -> bool) -> Outcome {
        let plant = &self.plant;
        let n_act = plant.n_actuators();
        let n_plant = plant.n_states();
        let dt = self.settings.dt;
        let hold = self.settings.control_period;
        let log_every = self.settings.log_every;
        let mut fields: Vec<(&'static str, usize)> = PLANT_FIELDS.to_vec();
        fields.extend([("actuators", n_act), ("u", n_act), ("saturated", n_act)]);
        let mssc_fields = [
            ("reference", 3),
            ("sliding", 3 * CHANNELS),
            ("z2d", CHANNELS),
            ("z3d", CHANNELS),
            ("w", CHANNELS),
            ("u_requested", n_act),
            ("allocation_scale", 3),
            ("adaptive_gain", 3 * CHANNELS),
            ("adaptive_switching_gain", CHANNELS),
        ];
        if matches!(self.controller, Controller::Mssc(_)) {
            fields.extend(mssc_fields);
        }
        let capacity = self.steps / log_every + 2;
        let mut log = Log::with_fields(&fields, capacity.min(1 << 24));

        let mut x = self.x0.clone();
        let n_total = x.len();
        let mut k1 = vec![0.0; n_total];
        let mut rk4 = Rk4::new(n_total);
        let mut memo = match self.controller {
            Controller::Mssc(_) => WrenchMemo::keeping_trig(n_act),
            Controller::OpenLoop(_) => WrenchMemo::new(n_act),
        };
        let mut u = vec![0.0; n_act];
        let mut saturated = vec![false; n_act];
        // Open loop: the schedule row held in `u`, and which of its rates were clipped.
        let (mut held_row, mut rate_limited) = (None, vec![false; n_act]);
        let mut failure = None;
        let mut slack_time = None;
        let mut min_tension = f64::INFINITY;
        let progress_every = (self.steps / 100).max(1);
        let mut step = 0;
        // The next step due for each periodic task (a modulo per step would cost a division).
        let (mut next_control, mut next_log, mut next_progress) = (0, 0, progress_every);
        loop {
            let t = step as f64 * dt;
            let dist = self.disturbance.at(t);
            let rates = plant.rates_memo(&x, &dist, &mut memo);
            let sampled = step == next_control;
            if sampled {
                next_control += self.control_every;
                match &mut self.controller {
                    Controller::OpenLoop(schedule) => {
                        // The clipped row and its flags change only when the row does.
                        let row = schedule.row_index(t);
                        if held_row != Some(row) {
                            held_row = Some(row);
                            schedule.fill(t, &mut u);
                            for j in 0..n_act {
                                let r = plant.actuator_rate_max(j);
                                rate_limited[j] = u[j].abs() > r;
                                u[j] = u[j].clamp(-r, r);
                            }
                        }
                        saturated.copy_from_slice(&rate_limited);
                    }
                    Controller::Mssc(m) => {
                        let states = &x[n_plant..];
                        let trig = memo.tilt_trig();
                        let s = m.sample_at(t, &x, &rates, states, plant, hold, trig);
                        u.copy_from_slice(&s.allocation.u);
                        saturated.copy_from_slice(&s.allocation.saturated);
                    }
                }
            }
            // Whether no RK4 stage of this step can reach an actuator limit: then the limit
            // gate, the saturation check below and the projection's clamp are no-ops.
            let inside = plant.rates_stay_inside(&x[ACT..], &u, dt);
            if sampled && !inside {
                for j in 0..n_act {
                    if plant.actuator_rate(j, x[ACT + j], u[j]) != u[j] {
                        saturated[j] = true;
                    }
                }
            }
            min_tension = min_tension.min(rates.tension);
            if rates.tension < 0.0 && slack_time.is_none() {
                slack_time = Some(t);
                if self.settings.stop_on_slack {
                    failure = Some(SlungError::SlackCable {
                        time: t,
                        tension: rates.tension,
                    });
                }
            }
            if step == next_log || step == self.steps || failure.is_some() {
                next_log += log_every;
                let sample = match &self.controller {
                    Controller::Mssc(m) => Some(m.last_sample()),
                    Controller::OpenLoop(_) => None,
                };
                record(
                    &mut log, plant, t, &x, &rates, &u, &saturated, sample, n_plant,
                );
            }
            if failure.is_some() || step == self.steps {
                break;
            }

            let derivative = |xs: &[f64], r: &Rates, dx: &mut [f64]| {
                if inside {
                    plant.derivative_from_rates_ungated(xs, r, &u, dx);
                } else {
                    plant.derivative_from_rates(xs, r, &u, dx);
                }
            };
            derivative(&x, &rates, &mut k1);
            if let Controller::Mssc(m) = &self.controller {
                let (xp, xc) = x.split_at(n_plant);
                if sampled {
                    m.adaptation_rates(&m.last_sample().chains, xc, &mut k1[n_plant..]);
                } else {
                    m.state_derivative(t, xp, &rates, xc, &mut k1[n_plant..]);
                }
            }
            let disturbance = &self.disturbance;
            let controller = &self.controller;
            rk4.step(t, dt, &mut x, &k1, |ts, xs, dx| {
                let d = disturbance.at(ts);
                let r = plant.rates_memo(xs, &d, &mut memo);
                derivative(xs, &r, dx);
                if let Controller::Mssc(m) = controller {
                    let (xp, xc) = xs.split_at(n_plant);
                    m.state_derivative(ts, xp, &r, xc, &mut dx[n_plant..]);
                }
            });
            if inside {
                plant.normalise_quaternion(&mut x);
            } else {
                plant.project(&mut x);
            }
            step += 1;
            if let Err(e) = self.check(step as f64 * dt, &x) {
                failure = Some(e);
                break;
            }
            if step == next_progress {
                next_progress += progress_every;
                if !progress(step) {
                    failure = Some(SlungError::Interrupted {
                        time: step as f64 * dt,
                    });
                    break;
                }
            }
        }
        progress(step);
        Outcome {
            log,
            failure,
            slack_time,
            min_tension,
            steps: step,
            final_state: x,
        }
    }

    /// Run-time checks after a step: finite, bounded, away from the swing singularity.
    #[inline(always)]
    fn check(&self, t: f64, x: &[f64]) -> Result<()> {
        // Every test in one expression without early exit (it vectorises); only a failing
        // state goes on to find what failed.
        let settings = &self.settings;
        let head = &x[..ACT];
        let within = |range: std::ops::Range<usize>, bound: f64| {
            head[range]
                .iter()
                .fold(true, |ok, v| ok & (v.abs() <= bound))
        };
        let healthy = x.iter().fold(true, |ok, v| ok & v.is_finite())
            & within(POS..POS + 3, settings.max_position)
            & within(RATE..RATE + 3, settings.max_body_rate)
            & (head[SWING + 1].abs() <= settings.swing_limit);
        if healthy {
            Ok(())
        } else {
            self.diagnose(t, x)
        }
    }

    /// What failed the run-time checks.
    #[cold]
    #[inline(never)]
    fn diagnose(&self, t: f64, x: &[f64]) -> Result<()> {
        let n = self.plant.n_rotors();
        let name = |i: usize| match &self.controller {
            Controller::Mssc(m) if i >= self.plant.n_states() => {
                m.state_name(i - self.plant.n_states())
            }
            _ => state_name(i, n),
        };
        let beyond = |range: std::ops::Range<usize>, bound: f64| {
            range.into_iter().find(|&i| x[i].abs() > bound)
        };
        let offending = x
            .iter()
            .position(|v| !v.is_finite())
            .or_else(|| beyond(POS..POS + 3, self.settings.max_position))
            .or_else(|| beyond(RATE..RATE + 3, self.settings.max_body_rate));
        if let Some(i) = offending {
            return Err(SlungError::Diverged {
                time: t,
                state: name(i),
                value: x[i],
            });
        }
        if x[SWING + 1].abs() > self.settings.swing_limit {
            return Err(SlungError::SwingSingularity {
                time: t,
                angle_deg: x[SWING + 1].to_degrees(),
            });
        }
        Ok(())
    }
}

#[allow(clippy::too_many_arguments)]
fn record(
    log: &mut Log,
    plant: &Plant,
    t: f64,
    x: &[f64],
    rates: &Rates,
    u: &[f64],
    saturated: &[bool],
    sample: Option<&crate::control::ControlSample>,
    n_plant: usize,
) {
    let euler = euler_from_rotation(&rates.rotation);
    let payload = plant.payload_position(x);
    let f = &mut log.fields;
    f[0].data.push(t);
    f[1].data.extend_from_slice(&x[POS..POS + 3]);
    f[2].data.extend_from_slice(&x[VEL..VEL + 3]);
    f[3].data.extend_from_slice(&euler);
    f[4].data.extend_from_slice(&x[RATE..RATE + 3]);
    f[5].data.extend_from_slice(&x[SWING..SWING + 2]);
    f[6].data.extend_from_slice(&x[SWING_RATE..SWING_RATE + 2]);
    f[7].data.extend_from_slice(payload.as_slice());
    f[8].data.push(rates.tension);
    f[9].data.extend_from_slice(&x[ACT..n_plant]);
    f[10].data.extend_from_slice(u);
    f[11]
        .data
        .extend(saturated.iter().map(|&s| if s { 1.0 } else { 0.0 }));
    if let Some(s) = sample {
        f[12].data.extend_from_slice(s.reference.as_slice());
        f[13].data.extend(s.chains.iter().flat_map(|c| c.s));
        f[14].data.extend(s.chains.iter().map(|c| c.z2d));
        f[15].data.extend(s.chains.iter().map(|c| c.z3d));
        f[16].data.extend(s.chains.iter().map(|c| c.w));
        f[17].data.extend_from_slice(&s.allocation.requested);
        f[18].data.extend_from_slice(&s.allocation.scale);
        let states = &x[n_plant..];
        if states.is_empty() {
            f[19].data.extend(std::iter::repeat_n(0.0, 3 * CHANNELS));
            f[20].data.extend(std::iter::repeat_n(0.0, CHANNELS));
        } else {
            f[19].data.extend_from_slice(&states[..3 * CHANNELS]);
            f[20].data.extend_from_slice(&states[3 * CHANNELS..]);
        }
    }
}

/// Validates and runs one configuration.
pub fn simulate(config: RunConfig) -> Result<Outcome> {
    Ok(Simulation::new(config)?.run())
}

/// Runs many configurations on `threads` worker threads (0: one per core). Each run is
/// independent and deterministic, so every result equals the one its configuration gives
/// alone; the order of the results is the order of `configs`.
pub fn simulate_many(configs: Vec<RunConfig>, threads: usize) -> Vec<Result<Outcome>> {
    use rayon::prelude::*;
    let run_all = || configs.into_par_iter().map(simulate).collect();
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(run_all),
        Err(_) => run_all(),
    }
}
