//! The simulation loop (docs/spec.md §4): RK4 over plant and controller states, zero-order
//! hold control, strided logging and run-time checks, as a run that can be advanced by
//! any number of steps and resumed.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use nalgebra::Vector3;

use crate::cable::{Cable, CableEvent};
use crate::config::Path;
use crate::control::{ControlLaw, SampleInput, StageInput};
use crate::error::{Result, SlungError};
use crate::log::{Channel, FieldSpec, Log};
use crate::math::euler_from_rotation;
use crate::plant::{
    actuator_labels, state_name, CableState, Plant, Rates, WrenchMemo, ACT, POS, RATE, SWING,
    SWING_RATE, VEL,
};
use crate::reference::Reference;
use crate::rk4::Rk4;
use crate::run_config::{Exogenous, RunConfig, SimSettings};

/// How a run ended (or stands).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunStatus {
    /// Completed (or, while running, nothing went wrong so far).
    Ok,
    /// A state became non-finite or left its bounds, or the swing reached its singularity.
    Diverged,
    /// The vehicle stayed far from its reference without getting any closer to it.
    Lost,
    /// The tension of a rigid cable went negative: the model was invalid from then on.
    SlackCable,
    /// Stopped from outside (Ctrl-C, a progress callback).
    Interrupted,
}

impl RunStatus {
    pub const ALL: [RunStatus; 5] = [
        RunStatus::Ok,
        RunStatus::Diverged,
        RunStatus::Lost,
        RunStatus::SlackCable,
        RunStatus::Interrupted,
    ];

    pub fn as_str(&self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Diverged => "diverged",
            RunStatus::Lost => "lost",
            RunStatus::SlackCable => "slack_cable",
            RunStatus::Interrupted => "interrupted",
        }
    }
}

/// The result of a run: the log up to the end or the failure, and what went wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub log: Log,
    pub status: RunStatus,
    /// Why the run stopped early, if it did.
    pub failure: Option<SlungError>,
    /// First time the cable tension was negative (a cable that can go slack: first went
    /// slack) [s].
    pub slack_time: Option<f64>,
    /// Smallest cable tension seen at any step [N].
    pub min_tension: f64,
    /// Integration steps taken.
    pub steps: usize,
    /// The final state (plant, then controller states).
    pub final_state: Vec<f64>,
    /// Where a cable that can go slack went slack and taut again, in order.
    pub cable_events: Vec<CableEvent>,
}

/// The log fields the loop itself records.
#[derive(Debug, Clone, Copy)]
struct PlantChannels {
    time: Channel,
    position: Channel,
    velocity: Channel,
    euler: Channel,
    body_rate: Channel,
    swing: Channel,
    swing_rate: Channel,
    payload_position: Channel,
    tension: Channel,
    actuators: Channel,
    u: Channel,
    saturated: Channel,
    /// Reference position, velocity and acceleration.
    reference: Option<[Channel; 3]>,
    wind: Option<Channel>,
    cable: Option<CableChannels>,
}

/// What a cable that can go slack adds to the log.
#[derive(Debug, Clone, Copy)]
struct CableChannels {
    taut: Channel,
    payload_velocity: Channel,
    payload_acceleration: Channel,
}

impl PlantChannels {
    fn declare(log: &mut Log, n_rotors: usize, reference: bool, wind: bool, slack: bool) -> Self {
        let xyz = ["x", "y", "z"];
        let swing = ["theta_x", "theta_y"];
        let actuator_units = "rad (tilts), rad/s (rotor speeds)";
        let rate_units = "rad/s (tilt rates), rad/s^2 (rotor accelerations)";
        let n_act = 3 * n_rotors;
        let vec3 = |log: &mut Log, name, unit, description| {
            log.declare(FieldSpec::new(name, &[3], unit, description).labels(xyz))
        };
        PlantChannels {
            time: log.declare(FieldSpec::new("time", &[], "s", "sample time")),
            position: vec3(log, "position", "m", "vehicle position, world frame"),
            velocity: vec3(log, "velocity", "m/s", "vehicle velocity, world frame"),
            euler: log.declare(
                FieldSpec::new("euler", &[3], "rad", "attitude as ZYX Euler angles")
                    .labels(["roll", "pitch", "yaw"]),
            ),
            body_rate: vec3(log, "body_rate", "rad/s", "body angular rates, body frame"),
            swing: log.declare(
                FieldSpec::new("swing", &[2], "rad", "swing angles about world x and y")
                    .labels(swing),
            ),
            swing_rate: log
                .declare(FieldSpec::new("swing_rate", &[2], "rad/s", "swing rates").labels(swing)),
            payload_position: vec3(
                log,
                "payload_position",
                "m",
                "payload position, world frame",
            ),
            tension: log.declare(FieldSpec::new("tension", &[], "N", "cable tension")),
            actuators: log.declare(
                FieldSpec::new("actuators", &[n_act], actuator_units, "actuator state")
                    .labels(actuator_labels(n_rotors)),
            ),
            u: log.declare(
                FieldSpec::new("u", &[n_act], rate_units, "applied actuator rates U")
                    .labels(actuator_labels(n_rotors)),
            ),
            saturated: log.declare(
                FieldSpec::new(
                    "saturated",
                    &[n_act],
                    "flag",
                    "whether a limit bound the actuator during that control sample",
                )
                .labels(actuator_labels(n_rotors))
                .flags(),
            ),
            reference: reference.then(|| {
                [
                    vec3(
                        log,
                        "reference",
                        "m",
                        "reference position at the sample time",
                    ),
                    vec3(
                        log,
                        "reference_velocity",
                        "m/s",
                        "reference velocity at the sample time",
                    ),
                    vec3(
                        log,
                        "reference_acceleration",
                        "m/s^2",
                        "reference acceleration at the sample time",
                    ),
                ]
            }),
            wind: wind.then(|| vec3(log, "wind", "m/s", "wind velocity, world frame")),
            cable: slack.then(|| CableChannels {
                taut: log.declare(
                    FieldSpec::new("cable_taut", &[], "flag", "whether the cable was taut").flags(),
                ),
                payload_velocity: vec3(
                    log,
                    "payload_velocity",
                    "m/s",
                    "payload velocity, world frame",
                ),
                payload_acceleration: vec3(
                    log,
                    "payload_acceleration",
                    "m/s^2",
                    "payload acceleration, world frame",
                ),
            }),
        }
    }
}

/// A configured run. `advance` moves it on by some steps (it can be resumed any number
/// of times); `finish` hands over its outcome. `run` does both at once.
pub struct Simulation {
    plant: Plant,
    settings: SimSettings,
    steps: usize,
    control_every: usize,
    exogenous: Exogenous,
    reference: Option<Arc<dyn Reference>>,
    law: Box<dyn ControlLaw>,
    /// Values of the state vector that are the plant's (the law's follow).
    n_plant: usize,
    x: Vec<f64>,
    k1: Vec<f64>,
    rk4: Rk4,
    memo: WrenchMemo,
    u: Vec<f64>,
    saturated: Vec<bool>,
    /// Integration steps taken.
    step: usize,
    /// The next step due for each periodic task (a modulo per step would cost a division).
    next_control: usize,
    next_log: usize,
    finished: bool,
    failure: Option<SlungError>,
    slack_time: Option<f64>,
    min_tension: f64,
    log: Log,
    channels: PlantChannels,
    /// Bytes of the schedules the run holds (counted in its memory bound).
    schedule_bytes: usize,
    /// The state of a cable that can go slack (None: a rigid cable).
    cable: Option<Cable>,
    tracking: Tracking,
}

/// The least approach that counts as progress in the lost check, as a share of
/// `lost_distance` (10 cm with the default 10 m).
pub const LOST_PROGRESS: f64 = 0.01;

/// Steps between readings of the reference position for the checks that need it (the
/// position bounds and the lost check): 10 ms at the default step. Reading it at every
/// step would cost the loop about 0.7 % (docs/reliability.md).
pub const TRACKING_STRIDE: usize = 10;

/// Per axis, the (lowest, highest) position allowed [m].
type Bounds = [(f64, f64); 3];

/// What the position checks measure from: where the vehicle started and, for a run with a
/// reference, where it should be and how it follows it (docs/reliability.md).
#[derive(Debug, Clone)]
struct Tracking {
    /// Initial vehicle position [m].
    start: Vector3<f64>,
    /// The position bounds from the reference position read last.
    bounds: Bounds,
    /// The step at which the reference position is read next.
    next: usize,
    /// The reference position read last [m].
    last_target: Vector3<f64>,
    /// While the vehicle is farther than `lost_distance` from the reference: its closest
    /// approach [m] (grown by however far the reference itself moved since) and when [s].
    excursion: Option<(f64, f64)>,
}

impl Tracking {
    fn new(settings: &SimSettings, start: Vector3<f64>, reference: Option<&dyn Reference>) -> Self {
        let target = reference.map_or(start, |r| r.position(0.0));
        Tracking {
            start,
            bounds: bounds(settings, &start, &target),
            next: 0,
            last_target: target,
            excursion: None,
        }
    }

    /// Every run-time check of the state x at `step` (time t), docs/model.md §6.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn check(
        &mut self,
        settings: &SimSettings,
        plant: &Plant,
        law: &dyn ControlLaw,
        reference: Option<&dyn Reference>,
        step: usize,
        t: f64,
        x: &[f64],
        cable: CableState,
    ) -> Result<()> {
        if step != self.next {
            return check(settings, plant, law, t, x, cable, &self.bounds);
        }
        self.next += TRACKING_STRIDE;
        let target = reference.map_or(self.start, |r| r.position(t));
        self.bounds = bounds(settings, &self.start, &target);
        check(settings, plant, law, t, x, cable, &self.bounds)?;
        if reference.is_some() {
            self.follow(settings, t, x, target)
        } else {
            Ok(())
        }
    }

    /// The lost check: beyond `lost_distance` from the reference, the vehicle must keep
    /// getting closer to it, by [`LOST_PROGRESS`] of `lost_distance` at a time (the
    /// reference moving away is not held against it); with no such progress for
    /// `lost_time` the run is lost.
    fn follow(
        &mut self,
        settings: &SimSettings,
        t: f64,
        x: &[f64],
        target: Vector3<f64>,
    ) -> Result<()> {
        let moved = (target - self.last_target).norm();
        self.last_target = target;
        let distance = (Vector3::new(x[POS], x[POS + 1], x[POS + 2]) - target).norm();
        if distance <= settings.lost_distance {
            self.excursion = None;
            return Ok(());
        }
        match &mut self.excursion {
            None => self.excursion = Some((distance, t)),
            Some((closest, since)) => {
                *closest += moved;
                if distance < *closest - LOST_PROGRESS * settings.lost_distance {
                    (*closest, *since) = (distance, t);
                } else if t - *since >= settings.lost_time {
                    return Err(SlungError::Lost {
                        time: t,
                        distance,
                        lost_time: settings.lost_time,
                    });
                }
            }
        }
        Ok(())
    }
}

/// The position bounds: `max_position` around the box spanned by where the vehicle
/// started and where it should be.
fn bounds(settings: &SimSettings, start: &Vector3<f64>, target: &Vector3<f64>) -> Bounds {
    let m = settings.max_position;
    std::array::from_fn(|i| (start[i].min(target[i]) - m, start[i].max(target[i]) + m))
}

impl Simulation {
    /// Validates everything (one call for the whole configuration) and builds the run.
    pub fn new(config: RunConfig) -> Result<Self> {
        Self::build(config, None)
    }

    /// As [`Simulation::new`], with `law` setting the actuator rates instead of the
    /// configuration's controller: any [`ControlLaw`] plugs in here.
    pub fn with_law(config: RunConfig, law: Box<dyn ControlLaw>) -> Result<Self> {
        Self::build(config, Some(law))
    }

    fn build(mut config: RunConfig, law: Option<Box<dyn ControlLaw>>) -> Result<Self> {
        crate::config::validate(&mut config, &Path::root())?;
        let RunConfig {
            plant,
            settings,
            initial,
            disturbance,
            wind,
            reference,
            controller,
        } = config;
        let plant = Plant::new(plant)?;
        let reference = reference.map(|r| r.build()).transpose()?;
        let mut law = match law {
            Some(law) => law,
            None => controller.build(&plant, reference.clone())?,
        };
        let mut x = initial.to_state(&plant, &Path::root().key("initial"))?;
        let tracking = Tracking::new(
            &settings,
            Vector3::from(initial.position),
            reference.as_deref(),
        );
        let n_plant = x.len();
        x.extend(std::iter::repeat_n(0.0, law.n_states()));
        let selection = settings.channels.clone().map(|mut names| {
            names.push("time".to_string());
            names
        });
        let mut log = Log::selecting(selection);
        let channels = PlantChannels::declare(
            &mut log,
            plant.n_rotors(),
            reference.is_some(),
            !wind.is_empty(),
            plant.cable_can_go_slack(),
        );
        law.declare_log(&mut log);
        log.check_selection(&Path::root().key("settings").key("channels"))?;
        let n_act = plant.n_actuators();
        let schedule_bytes = 8 * [
            &disturbance.force.values,
            &disturbance.torque.values,
            &wind.values,
        ]
        .iter()
        .map(|rows| rows.iter().map(|r| r.len() + 1).sum::<usize>())
        .sum::<usize>();
        let memo = if law.uses_tilt_trig() {
            WrenchMemo::keeping_trig(n_act)
        } else {
            WrenchMemo::new(n_act)
        };
        let cable = plant
            .cable_can_go_slack()
            .then(|| Cable::new(x.len(), n_act));
        Ok(Simulation {
            cable,
            steps: settings.steps(),
            control_every: settings.control_every(),
            exogenous: Exogenous { disturbance, wind },
            reference,
            law,
            n_plant,
            k1: vec![0.0; x.len()],
            rk4: Rk4::new(x.len()),
            x,
            memo,
            u: vec![0.0; n_act],
            saturated: vec![false; n_act],
            step: 0,
            next_control: 0,
            next_log: 0,
            finished: false,
            failure: None,
            slack_time: None,
            min_tension: f64::INFINITY,
            log,
            channels,
            schedule_bytes,
            tracking,
            settings,
            plant,
        })
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// Total number of integration steps of the run.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Integration steps taken so far.
    pub fn steps_done(&self) -> usize {
        self.step
    }

    /// Simulated time reached [s].
    pub fn time(&self) -> f64 {
        self.step as f64 * self.settings.dt
    }

    /// The current state (plant, then controller states).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The fields the run records.
    pub fn log_fields(&self) -> &[FieldSpec] {
        self.log.specs()
    }

    /// Samples the run will log (the initial and the final included).
    pub fn log_rows(&self) -> usize {
        let every = self.settings.log_every;
        self.steps / every + 1 + usize::from(!self.steps.is_multiple_of(every))
    }

    /// Memory the run holds with its whole log kept [bytes]: the log and the schedules.
    pub fn memory_bytes(&self) -> usize {
        self.log_rows()
            .saturating_mul(self.log.row_width())
            .saturating_mul(8)
            .saturating_add(self.schedule_bytes)
    }

    /// Refuses a run whose whole log would not fit `settings.max_log_bytes`, and reserves
    /// the log's memory (an allocation that fails is an error, not an abort).
    pub fn keep_log_in_memory(&mut self) -> Result<()> {
        self.check_memory()?;
        self.log.try_reserve(self.log_rows())
    }

    /// Refuses a run whose whole log (and schedules) would not fit
    /// `settings.max_log_bytes`, without reserving anything.
    pub fn check_memory(&self) -> Result<()> {
        let bytes = self.memory_bytes();
        let limit = self.settings.max_log_bytes;
        if bytes > limit {
            return Err(SlungError::invalid(
                "settings.max_log_bytes",
                limit,
                format!(
                    "at least the {bytes} bytes this run would hold ({} samples of {} values, \
                     {:.0} MB): log fewer samples (a larger settings.log_every), fewer \
                     channels, stream the run to a file, or raise settings.max_log_bytes",
                    self.log_rows(),
                    self.log.row_width(),
                    bytes as f64 / 1e6
                ),
            ));
        }
        Ok(())
    }

    /// Sets the controller's command (see [`ControlLaw::set_command`]).
    pub fn set_command(&mut self, command: &[f64]) -> Result<()> {
        self.law.set_command(command)
    }

    /// Stops the run: it ends as interrupted at the current time.
    pub fn interrupt(&mut self) {
        if !self.finished {
            self.failure = Some(SlungError::Interrupted { time: self.time() });
            self.finished = true;
        }
    }

    /// The rows logged since the last call, handed over (the run keeps recording).
    pub fn take_log(&mut self) -> Log {
        self.log.take_rows()
    }

    /// Runs to the end (or the first failure) with the whole log kept.
    pub fn run(mut self) -> Result<Outcome> {
        self.keep_log_in_memory()?;
        while !self.advance(usize::MAX) {}
        Ok(self.finish())
    }

    /// The outcome: the log still held, the status and the final state.
    pub fn finish(self) -> Outcome {
        let status = match &self.failure {
            Some(SlungError::Interrupted { .. }) => RunStatus::Interrupted,
            Some(SlungError::SlackCable { .. }) => RunStatus::SlackCable,
            Some(SlungError::Lost { .. }) => RunStatus::Lost,
            Some(_) => RunStatus::Diverged,
            None if self.slack_time.is_some() => RunStatus::SlackCable,
            None => RunStatus::Ok,
        };
        let (slack_time, cable_events) = match self.cable {
            Some(cable) => (cable.first_slack(), cable.events),
            None => (self.slack_time, Vec::new()),
        };
        Outcome {
            log: self.log,
            status,
            failure: self.failure,
            slack_time,
            min_tension: self.min_tension,
            steps: self.step,
            final_state: self.x,
            cable_events,
        }
    }

    /// Takes up to `max_steps` integration steps; returns whether the run has finished
    /// (its last sample logged, or a failure). Resuming continues exactly where it
    /// stopped: N steps then M steps equal N + M steps.
    pub fn advance(&mut self, max_steps: usize) -> bool {
        if self.finished || max_steps == 0 {
            return self.finished;
        }
        let Simulation {
            plant,
            settings,
            steps,
            control_every,
            exogenous,
            reference,
            law,
            n_plant,
            x,
            k1,
            rk4,
            memo,
            u,
            saturated,
            step,
            next_control,
            next_log,
            finished,
            failure,
            slack_time,
            min_tension,
            log,
            channels,
            cable,
            tracking,
            ..
        } = self;
        let (plant, law, n_plant, steps) = (&*plant, &mut **law, *n_plant, *steps);
        let n_act = plant.n_actuators();
        let dt = settings.dt;
        let hold = settings.control_period;
        let has_states = law.n_states() > 0;
        let mut taken = 0;
        loop {
            let t = *step as f64 * dt;
            let mut cable_state = cable.as_ref().map_or(CableState::Taut, |c| c.state);
            if *step == 0 {
                let reference = reference.as_deref();
                if let Err(e) =
                    tracking.check(settings, plant, law, reference, 0, t, x, cable_state)
                {
                    *failure = Some(e);
                }
            }
            let dist = exogenous.at(t);
            let mut rates = plant.rates_in(cable_state, x, &dist, memo);
            if let Some(c) = cable.as_mut().filter(|_| rates.tension < 0.0) {
                // Only at the start of a run: within the run every event is located in
                // the step where it happens.
                c.go_slack(plant, t, x);
                cable_state = CableState::Slack;
                rates = plant.rates_in(cable_state, x, &dist, memo);
            }
            let sampled = *step == *next_control;
            if sampled {
                *next_control += *control_every;
                let (xp, xc) = x.split_at(n_plant);
                let input = SampleInput {
                    t,
                    x: xp,
                    states: xc,
                    rates: &rates,
                    plant,
                    hold,
                    tilt_trig: memo.tilt_trig(),
                };
                law.sample(&input, u, saturated);
            }
            // Whether no RK4 stage of this step can reach an actuator limit: then the limit
            // gate, the saturation check below and the projection's clamp are no-ops.
            let inside = plant.rates_stay_inside(&x[ACT..], u, dt);
            if sampled && !inside {
                for j in 0..n_act {
                    if plant.actuator_rate(j, x[ACT + j], u[j]) != u[j] {
                        saturated[j] = true;
                    }
                }
            }
            *min_tension = min_tension.min(rates.tension);
            if rates.tension < 0.0 && slack_time.is_none() {
                *slack_time = Some(t);
                if settings.stop_on_slack {
                    *failure = Some(SlungError::SlackCable {
                        time: t,
                        tension: rates.tension,
                    });
                }
            }
            if *step == *next_log || *step == steps || failure.is_some() {
                *next_log += settings.log_every;
                let sample = Recorded {
                    t,
                    x,
                    rates: &rates,
                    u,
                    saturated,
                    wind: &dist.wind,
                    taut: cable_state == CableState::Taut,
                };
                record(
                    log,
                    channels,
                    plant,
                    reference.as_deref(),
                    &*law,
                    n_plant,
                    &sample,
                );
            }
            if failure.is_some() || *step == steps {
                *finished = true;
                return true;
            }

            let derivative = |xs: &[f64], r: &Rates, dx: &mut [f64]| {
                if inside {
                    plant.derivative_from_rates_ungated(xs, r, u, dx);
                } else {
                    plant.derivative_from_rates(xs, r, u, dx);
                }
            };
            derivative(x, &rates, k1);
            if cable.is_some() {
                plant.cable_derivative(cable_state, x, &rates, k1);
            }
            if has_states {
                let (xp, xc) = x.split_at(n_plant);
                let input = StageInput {
                    t,
                    x: xp,
                    states: xc,
                    rates: &rates,
                };
                if sampled {
                    law.state_derivative_at_sample(&input, &mut k1[n_plant..]);
                } else {
                    law.state_derivative(&input, &mut k1[n_plant..]);
                }
            }
            let stage = Stage {
                plant,
                law: &*law,
                exogenous,
                plant_derivative: derivative,
                has_states,
                n_plant,
            };
            let t_end = (*step + 1) as f64 * dt;
            match cable.as_mut() {
                None => {
                    rk4.step(t, dt, x, k1, |ts, xs, dx| {
                        stage.derivative(memo, None, ts, xs, dx)
                    });
                    if inside {
                        plant.normalise_quaternion(x);
                    } else {
                        plant.project(x);
                    }
                }
                Some(c) => {
                    let mut stage = |state, ts, xs: &[f64], dx: &mut [f64]| {
                        stage.derivative(memo, Some(state), ts, xs, dx)
                    };
                    if let Err(e) = c.step(plant, exogenous, rk4, t, t_end, x, k1, &mut stage) {
                        *failure = Some(e);
                        *finished = true;
                        return true;
                    }
                    cable_state = c.state;
                }
            }
            *step += 1;
            let reference = reference.as_deref();
            let (law, step_now) = (&*law, *step);
            if let Err(e) = tracking.check(
                settings,
                plant,
                law,
                reference,
                step_now,
                t_end,
                x,
                cable_state,
            ) {
                *failure = Some(e);
                *finished = true;
                return true;
            }
            taken += 1;
            if taken == max_steps {
                return false;
            }
        }
    }
}

/// What the derivative at an RK4 stage needs besides the state.
struct Stage<'a, D> {
    plant: &'a Plant,
    law: &'a dyn ControlLaw,
    exogenous: &'a Exogenous,
    /// The plant-state derivative from the dynamics (with or without the limit gate).
    plant_derivative: D,
    has_states: bool,
    n_plant: usize,
}

impl<D: Fn(&[f64], &Rates, &mut [f64])> Stage<'_, D> {
    /// The whole derivative at (ts, xs); `cable`: the state of a cable that can go slack
    /// (None: a rigid one; inlined, the rigid cable's stages are then exactly as without
    /// the slack model).
    #[inline(always)]
    fn derivative(
        &self,
        memo: &mut WrenchMemo,
        cable: Option<CableState>,
        ts: f64,
        xs: &[f64],
        dx: &mut [f64],
    ) {
        let d = self.exogenous.at(ts);
        let r = self
            .plant
            .rates_in(cable.unwrap_or(CableState::Taut), xs, &d, memo);
        (self.plant_derivative)(xs, &r, dx);
        if let Some(state) = cable {
            self.plant.cable_derivative(state, xs, &r, dx);
        }
        if self.has_states {
            let n_plant = self.n_plant;
            let (xp, xc) = xs.split_at(n_plant);
            let input = StageInput {
                t: ts,
                x: xp,
                states: xc,
                rates: &r,
            };
            self.law.state_derivative(&input, &mut dx[n_plant..]);
        }
    }
}

/// Run-time checks of a state: finite, within its position bounds, bounded body rates,
/// away from the swing singularity (which only the taut cable's description has).
#[inline(always)]
fn check(
    settings: &SimSettings,
    plant: &Plant,
    law: &dyn ControlLaw,
    t: f64,
    x: &[f64],
    cable: CableState,
    bounds: &Bounds,
) -> Result<()> {
    // Every test in one expression without early exit (it vectorises); only a failing
    // state goes on to find what failed.
    let head = &x[..ACT];
    let placed = (0..3).fold(true, |ok, i| {
        ok & (head[POS + i] >= bounds[i].0) & (head[POS + i] <= bounds[i].1)
    });
    let healthy = x.iter().fold(true, |ok, v| ok & v.is_finite())
        & placed
        & head[RATE..RATE + 3]
            .iter()
            .fold(true, |ok, v| ok & (v.abs() <= settings.max_body_rate))
        & ((head[SWING + 1].abs() <= settings.swing_limit) | (cable == CableState::Slack));
    if healthy {
        Ok(())
    } else {
        diagnose(settings, plant, law, t, x, cable, bounds)
    }
}

/// What failed the run-time checks.
#[cold]
#[inline(never)]
fn diagnose(
    settings: &SimSettings,
    plant: &Plant,
    law: &dyn ControlLaw,
    t: f64,
    x: &[f64],
    cable: CableState,
    bounds: &Bounds,
) -> Result<()> {
    let n_plant = plant.n_states();
    let name = |i: usize| {
        if i >= n_plant {
            law.state_name(i - n_plant)
        } else {
            state_name(i, plant.n_rotors())
        }
    };
    let misplaced = || {
        (0..3)
            .find(|&i| !(bounds[i].0..=bounds[i].1).contains(&x[POS + i]))
            .map(|i| POS + i)
    };
    let offending = x
        .iter()
        .position(|v| !v.is_finite())
        .or_else(misplaced)
        .or_else(|| (RATE..RATE + 3).find(|&i| x[i].abs() > settings.max_body_rate));
    if let Some(i) = offending {
        return Err(SlungError::Diverged {
            time: t,
            state: name(i),
            value: x[i],
        });
    }
    if cable == CableState::Taut && x[SWING + 1].abs() > settings.swing_limit {
        return Err(SlungError::SwingSingularity {
            time: t,
            angle_deg: x[SWING + 1].to_degrees(),
        });
    }
    Ok(())
}

/// One logged sample's inputs.
struct Recorded<'a> {
    t: f64,
    x: &'a [f64],
    rates: &'a Rates,
    u: &'a [f64],
    saturated: &'a [bool],
    wind: &'a nalgebra::Vector3<f64>,
    /// Whether the cable was taut.
    taut: bool,
}

fn record(
    log: &mut Log,
    c: &PlantChannels,
    plant: &Plant,
    reference: Option<&dyn Reference>,
    law: &dyn ControlLaw,
    n_plant: usize,
    s: &Recorded<'_>,
) {
    let x = s.x;
    log.put(c.time, &[s.t]);
    log.put(c.position, &x[POS..POS + 3]);
    log.put(c.velocity, &x[VEL..VEL + 3]);
    if c.euler.is_recorded() {
        log.put(c.euler, &euler_from_rotation(&s.rates.rotation));
    }
    log.put(c.body_rate, &x[RATE..RATE + 3]);
    log.put(c.swing, &x[SWING..SWING + 2]);
    log.put(c.swing_rate, &x[SWING_RATE..SWING_RATE + 2]);
    if c.payload_position.is_recorded() {
        log.put(c.payload_position, plant.payload_position(x).as_slice());
    }
    log.put(c.tension, &[s.rates.tension]);
    log.put(c.actuators, &x[ACT..ACT + plant.n_actuators()]);
    log.put(c.u, s.u);
    log.put_iter(
        c.saturated,
        s.saturated.iter().map(|&v| if v { 1.0 } else { 0.0 }),
    );
    if let (Some([position, velocity, acceleration]), Some(reference)) = (c.reference, reference) {
        if position.is_recorded() || velocity.is_recorded() || acceleration.is_recorded() {
            let r = reference.sample(s.t);
            log.put(position, r.position.as_slice());
            log.put(velocity, r.velocity.as_slice());
            log.put(acceleration, r.acceleration.as_slice());
        }
    }
    if let Some(channel) = c.wind {
        log.put(channel, s.wind.as_slice());
    }
    if let Some(cable) = c.cable {
        log.put(cable.taut, &[if s.taut { 1.0 } else { 0.0 }]);
        log.put(cable.payload_velocity, plant.payload_velocity(x).as_slice());
        log.put(cable.payload_acceleration, s.rates.payload_accel.as_slice());
    }
    law.record(log, &x[n_plant..]);
    log.end_row();
}

/// Validates and runs one configuration.
pub fn simulate(config: RunConfig) -> Result<Outcome> {
    Simulation::new(config)?.run()
}

/// Wall-clock time between looks at a stop flag or for Ctrl-C while a run advances.
pub const STOP_CHECK_INTERVAL: Duration = Duration::from_millis(20);

/// Chunks of steps that each take about [`STOP_CHECK_INTERVAL`], whatever a step costs (a
/// 4-rotor open loop steps in a few microseconds, a 64-rotor FT-MSSC in tens), so that
/// whoever advances a run in chunks looks at its stop flag often enough. The first chunk
/// is 100 steps; each next one is scaled by how long the last took (at most doubled).
/// Chunking never changes a run: N steps then M steps equal N + M steps.
#[derive(Debug, Clone)]
pub struct Pacer {
    steps: usize,
}

impl Default for Pacer {
    fn default() -> Self {
        Pacer { steps: 100 }
    }
}

impl Pacer {
    /// Advances `sim` by one chunk of at most `limit` steps; returns whether the run has
    /// finished.
    pub fn advance(&mut self, sim: &mut Simulation, limit: usize) -> bool {
        let n = self.steps.min(limit);
        let started = Instant::now();
        let finished = sim.advance(n);
        if n == self.steps {
            let ratio = STOP_CHECK_INTERVAL.as_secs_f64() / started.elapsed().as_secs_f64();
            let scaled = (n as f64 * ratio.min(2.0)) as usize;
            self.steps = scaled.clamp(1, 1 << 24);
        }
        finished
    }
}

/// Runs many simulations on `threads` worker threads (0: one per core), each with its
/// whole log kept. Each run is independent and deterministic, so every result equals the
/// one it gives alone; the order of the results is the order of `sims`. Once `stop` is
/// set, running runs end as interrupted within about [`STOP_CHECK_INTERVAL`] and runs not
/// yet started give `SlungError::Interrupted` at t = 0.
pub fn run_many(sims: Vec<Simulation>, threads: usize, stop: &AtomicBool) -> Vec<Result<Outcome>> {
    use rayon::prelude::*;
    let run_one = |mut sim: Simulation| -> Result<Outcome> {
        if stop.load(Ordering::Relaxed) {
            return Err(SlungError::Interrupted { time: 0.0 });
        }
        sim.keep_log_in_memory()?;
        let mut pacer = Pacer::default();
        while !pacer.advance(&mut sim, usize::MAX) {
            if stop.load(Ordering::Relaxed) {
                sim.interrupt();
            }
        }
        Ok(sim.finish())
    };
    let run_all = || sims.into_par_iter().map(run_one).collect();
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.install(run_all),
        Err(_) => run_all(),
    }
}
