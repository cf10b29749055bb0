//! Everything one run needs: plant, settings, initial state, disturbances, wind,
//! reference and controller, in the namespace of the scenario files.

use std::sync::Arc;

use nalgebra::Vector3;

use crate::config::{python_float, Config, Field, Path, Range, Tagged, Visitor};
use crate::control::{
    CascadedMssc, ControlLaw, Geometric, GeometricConfig, Mssc, MsscConfig, OpenLoop,
    OpenLoopConfig, Pid, PidConfig, Structure,
};
use crate::error::{Result, SlungError};
use crate::math::quat_from_euler;
use crate::params::CableModel;
use crate::params::PlantParams;
use crate::plant::{state_name, CableState, Disturbance, Plant, ACT, QUAT, RATE, VEL};
use crate::reference::{Reference, ReferenceSpec};
use crate::schedule::{LinearSchedule, Schedule};

/// Integration, control and logging settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// Integration step [s].
    pub dt: f64,
    /// Simulated time [s], at least one step.
    pub duration: f64,
    /// Control period [s]: a whole multiple of dt, at most the duration; the input is
    /// held between samples.
    pub control_period: f64,
    /// Record every `log_every`-th step (and the last).
    pub log_every: usize,
    /// Stop with an error when the cable goes slack, instead of flagging it.
    pub stop_on_slack: bool,
    /// The run has diverged once the vehicle is farther than this, on any axis, from the
    /// box spanned by its initial position and the reference position [m].
    pub max_position: f64,
    /// The run has diverged once any |body rate| exceeds this [rad/s].
    pub max_body_rate: f64,
    /// Largest |theta_y| before the swing parametrisation's singularity [rad].
    pub swing_limit: f64,
    /// Largest log a run may keep in memory [bytes].
    pub max_log_bytes: usize,
    /// The log fields to record (`time` always is); None: every field the run logs.
    pub channels: Option<Vec<String>>,
    /// A run with a reference is lost once it has been farther than this from the
    /// reference position for `lost_time` without getting any closer [m].
    pub lost_distance: f64,
    /// See `lost_distance` [s].
    pub lost_time: f64,
}

/// At most this many integration steps in one run.
const MAX_STEPS: f64 = 1e10;

/// Default `lost_distance` [m] and `lost_time` [s] (docs/reliability.md: chosen so that
/// no documented run changes status).
const LOST_DISTANCE: f64 = 10.0;
const LOST_TIME: f64 = 10.0;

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
            max_log_bytes: 2 << 30,
            channels: None,
            lost_distance: LOST_DISTANCE,
            lost_time: LOST_TIME,
        }
    }
}

impl Config for SimSettings {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.number(
            &Field::new("dt", R::POSITIVE, "s", "integration (RK4) step"),
            &mut self.dt,
        )?;
        v.number(
            &Field::new(
                "duration",
                R::POSITIVE,
                "s",
                "simulated time, at least one step",
            ),
            &mut self.duration,
        )?;
        v.number(
            &Field::new(
                "control_period",
                R::POSITIVE,
                "s",
                "control sample period, a whole multiple of dt (zero-order hold)",
            ),
            &mut self.control_period,
        )?;
        v.integer(
            &Field::plain("log_every", "record every n-th step (and the last one)"),
            &mut self.log_every,
            1,
            usize::MAX,
        )?;
        v.flag(
            &Field::plain(
                "stop_on_slack",
                "stop with an error when the cable goes slack",
            ),
            &mut self.stop_on_slack,
        )?;
        v.number(
            &Field::new(
                "max_position",
                R::POSITIVE,
                "m",
                "distance on any axis from the box spanned by the initial position and the \
                 reference position beyond which the run has diverged",
            ),
            &mut self.max_position,
        )?;
        v.number(
            &Field::new(
                "max_body_rate",
                R::POSITIVE,
                "rad/s",
                "|body rate| beyond which the run has diverged",
            ),
            &mut self.max_body_rate,
        )?;
        v.number(
            &Field::new(
                "swing_limit",
                R::open(0.0, std::f64::consts::FRAC_PI_2),
                "rad",
                "largest |theta_y| before the swing parametrisation's singularity",
            ),
            &mut self.swing_limit,
        )?;
        v.integer(
            &Field::plain(
                "max_log_bytes",
                "largest log a run may keep in memory [bytes]",
            ),
            &mut self.max_log_bytes,
            1,
            usize::MAX,
        )?;
        v.optional_names(
            &Field::plain(
                "channels",
                "names of the log fields to record (time always is); None: every field",
            ),
            &mut self.channels,
        )?;
        v.number(
            &Field::new(
                "lost_distance",
                R::POSITIVE,
                "m",
                "distance from the reference beyond which a run that gets no closer for \
                 lost_time is lost",
            ),
            &mut self.lost_distance,
        )?;
        v.number(
            &Field::new(
                "lost_time",
                R::POSITIVE,
                "s",
                "how long a run may stay beyond lost_distance from the reference without \
                 getting closer before it is lost",
            ),
            &mut self.lost_time,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        if self.duration < self.dt {
            return Err(path.key("duration").error(
                python_float(self.duration),
                format!(
                    "a duration >= {} = {} [s] (at least one step)",
                    path.key("dt"),
                    python_float(self.dt)
                ),
            ));
        }
        let steps = (self.duration / self.dt).round();
        if steps > MAX_STEPS {
            return Err(path.key("duration").error(
                python_float(self.duration),
                format!(
                    "at most {MAX_STEPS:e} integration steps of {}",
                    path.key("dt")
                ),
            ));
        }
        let ratio = self.control_period / self.dt;
        let every = ratio.round();
        if !ratio.is_finite() || every < 1.0 || (ratio - every).abs() > 1e-9 * ratio {
            return Err(path.key("control_period").error(
                python_float(self.control_period),
                format!(
                    "a whole multiple (>= 1) of {} = {} [s]",
                    path.key("dt"),
                    python_float(self.dt)
                ),
            ));
        }
        if self.control_period > self.duration {
            return Err(path.key("control_period").error(
                python_float(self.control_period),
                format!(
                    "a period <= {} = {} [s]",
                    path.key("duration"),
                    python_float(self.duration)
                ),
            ));
        }
        Ok(())
    }
}

impl SimSettings {
    /// Number of integration steps (the settings must have passed their checks).
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// Integration steps per control sample.
    pub fn control_every(&self) -> usize {
        (self.control_period / self.dt).round() as usize
    }
}

/// Initial state in the API's terms (docs/spec.md §2: actuators at hover trim unless given).
#[derive(Debug, Clone, PartialEq, Default)]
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

impl Config for InitialState {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        let any = Range::ANY;
        v.numbers(
            &Field::new("position", any, "m", "vehicle position"),
            &mut self.position,
        )?;
        v.numbers(
            &Field::new("velocity", any, "m/s", "vehicle velocity"),
            &mut self.velocity,
        )?;
        v.numbers(
            &Field::new("euler", any, "rad", "ZYX Euler angles (roll, pitch, yaw)"),
            &mut self.euler,
        )?;
        v.numbers(
            &Field::new("body_rate", any, "rad/s", "body angular rates"),
            &mut self.body_rate,
        )?;
        v.numbers(
            &Field::new(
                "swing",
                any,
                "rad",
                "swing angles (theta_x, theta_y) about world x and y; |theta_y| < pi/2",
            ),
            &mut self.swing,
        )?;
        v.numbers(
            &Field::new("swing_rate", any, "rad/s", "swing rates"),
            &mut self.swing_rate,
        )?;
        v.optional_vector(
            &Field::new(
                "actuators",
                any,
                "rad, rad, rad/s",
                "actuator state (alpha_1..n, beta_1..n, omega_1..n); None: trim",
            ),
            &mut self.actuators,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        let singular = Range::open(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        if !singular.contains(self.swing[1]) {
            return Err(path.key("swing").index(1).error(
                python_float(self.swing[1]),
                format!(
                    "{} [rad] (theta_y: the swing parametrisation is singular at +-pi/2)",
                    singular.describe()
                ),
            ));
        }
        Ok(())
    }
}

impl InitialState {
    /// The plant state vector this describes; `path` names the block in errors.
    pub fn to_state(&self, plant: &Plant, path: &Path) -> Result<Vec<f64>> {
        let mut x = plant.hover_state(self.position, self.euler, self.swing, self.swing_rate);
        x[VEL..VEL + 3].copy_from_slice(&self.velocity);
        x[RATE..RATE + 3].copy_from_slice(&self.body_rate);
        if let Some(a) = &self.actuators {
            let n_act = plant.n_actuators();
            if a.len() != n_act {
                return Err(path.key("actuators").error(
                    format!("{} values", a.len()),
                    format!(
                        "{n_act} values (alpha, beta, omega of each of the {} rotors)",
                        n_act / 3
                    ),
                ));
            }
            for (j, &v) in a.iter().enumerate() {
                let (lo, hi) = plant.actuator_bounds(j);
                if v < lo - 1e-12 || v > hi + 1e-12 {
                    return Err(path.key("actuators").index(j).error(
                        python_float(v),
                        format!(
                            "a value in [{}, {}] ({}: the actuator limits)",
                            python_float(lo),
                            python_float(hi),
                            state_name(ACT + j, plant.n_rotors())
                        ),
                    ));
                }
            }
            x[ACT..ACT + n_act].copy_from_slice(a);
        }
        x[QUAT..QUAT + 4].copy_from_slice(&quat_from_euler(
            self.euler[0],
            self.euler[1],
            self.euler[2],
        ));
        plant.sync(CableState::Taut, &mut x);
        Ok(x)
    }
}

/// Disturbance schedules: force on the vehicle (world frame) [N] and torque (body) [N m].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DisturbanceSchedules {
    pub force: Schedule,
    pub torque: Schedule,
}

impl Config for DisturbanceSchedules {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.table(
            &Field::plain(
                "force",
                "force on the vehicle, world frame [N]: rows (x, y, z)",
            ),
            &mut self.force,
        )?;
        v.table(
            &Field::plain(
                "torque",
                "torque on the vehicle, body frame [N m]: rows (x, y, z)",
            ),
            &mut self.torque,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        self.force
            .check_width(&path.key("force"), 3, "x, y, z [N]")?;
        self.torque
            .check_width(&path.key("torque"), 3, "x, y, z [N m]")
    }
}

/// What acts on the system from outside, at the stages of a step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Exogenous {
    pub disturbance: DisturbanceSchedules,
    /// Wind velocity, world frame [m/s], linear between its samples.
    pub wind: LinearSchedule,
}

impl Exogenous {
    /// The disturbance and wind at time t.
    #[inline(always)]
    pub fn at(&self, t: f64) -> Disturbance {
        let pick = |s: &Schedule| {
            s.at(t)
                .map_or_else(Vector3::zeros, |v| Vector3::new(v[0], v[1], v[2]))
        };
        let mut wind = Vector3::zeros();
        if !self.wind.is_empty() {
            self.wind.fill(t, wind.as_mut_slice());
        }
        Disturbance {
            force: pick(&self.disturbance.force),
            torque: pick(&self.disturbance.torque),
            wind,
        }
    }
}

/// Who sets the actuator rates, by kind (the `[controller]` block).
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // built once per run
pub enum ControllerSpec {
    /// A piecewise-constant actuator-rate schedule (or commands from outside).
    OpenLoop(OpenLoopConfig),
    /// The robust or adaptive FT-MSSC tracking the reference: six channels, or cascaded
    /// (`structure`; by default the cascade for fixed rotors).
    Mssc(MsscConfig),
    /// Geometric tracking on SE(3) (Lee, Leok & McClamroch), a baseline.
    Geometric(GeometricConfig),
    /// Cascaded PID, a baseline.
    Pid(PidConfig),
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec::OpenLoop(OpenLoopConfig::default())
    }
}

impl Tagged for ControllerSpec {
    const KINDS: &'static [&'static str] = &["open_loop", "mssc", "geometric", "pid"];

    fn kind(&self) -> &'static str {
        match self {
            ControllerSpec::OpenLoop(_) => "open_loop",
            ControllerSpec::Mssc(_) => "mssc",
            ControllerSpec::Geometric(_) => "geometric",
            ControllerSpec::Pid(_) => "pid",
        }
    }

    fn of_kind(kind: &str) -> Self {
        match kind {
            "mssc" => ControllerSpec::Mssc(MsscConfig::default()),
            "geometric" => ControllerSpec::Geometric(GeometricConfig::default()),
            "pid" => ControllerSpec::Pid(PidConfig::default()),
            _ => ControllerSpec::default(),
        }
    }

    fn visit_kind<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        match self {
            ControllerSpec::OpenLoop(c) => c.visit(v),
            ControllerSpec::Mssc(c) => c.visit(v),
            ControllerSpec::Geometric(c) => c.visit(v),
            ControllerSpec::Pid(c) => c.visit(v),
        }
    }

    fn check(&self, path: &Path) -> Result<()> {
        match self {
            ControllerSpec::OpenLoop(c) => c.check(path),
            ControllerSpec::Mssc(c) => c.check(path),
            ControllerSpec::Geometric(c) => c.check(path),
            ControllerSpec::Pid(c) => c.check(path),
        }
    }
}

impl ControllerSpec {
    /// Whether the controller tracks a reference.
    pub fn needs_reference(&self) -> bool {
        !matches!(self, ControllerSpec::OpenLoop(_))
    }

    /// The control law for `plant` (`reference`: the run's, present when needed).
    pub fn build(
        &self,
        plant: &Plant,
        reference: Option<Arc<dyn Reference>>,
    ) -> Result<Box<dyn ControlLaw>> {
        let tracked = || reference.clone().ok_or_else(|| missing_reference(self));
        Ok(match self {
            ControllerSpec::OpenLoop(c) => Box::new(OpenLoop::new(c, plant)),
            ControllerSpec::Mssc(c) => match (c.structure, plant.params.vehicle.tilt) {
                (Structure::SixChannel, false) => {
                    return Err(SlungError::invalid(
                        "controller.structure",
                        "'six_channel'",
                        "'cascaded' or 'auto' for a vehicle with fixed rotors \
                         (plant.vehicle.tilt = False): with fixed rotors B has rank 4 and the \
                         six-channel design is ill posed",
                    ))
                }
                (Structure::Cascaded, _) | (Structure::Auto, false) => {
                    Box::new(CascadedMssc::new(c.clone(), tracked()?, plant)?)
                }
                (Structure::SixChannel | Structure::Auto, true) => {
                    Box::new(Mssc::new(c.clone(), tracked()?, plant)?)
                }
            },
            ControllerSpec::Geometric(c) => Box::new(Geometric::new(c.clone(), tracked()?, plant)?),
            ControllerSpec::Pid(c) => Box::new(Pid::new(c.clone(), tracked()?, plant)?),
        })
    }
}

fn missing_reference(controller: &ControllerSpec) -> SlungError {
    SlungError::invalid(
        "reference",
        "None",
        format!(
            "a reference to track (e.g. waypoints) for controller.kind = '{}'",
            controller.kind()
        ),
    )
}

/// Everything one run needs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunConfig {
    pub plant: PlantParams,
    pub settings: SimSettings,
    pub initial: InitialState,
    pub disturbance: DisturbanceSchedules,
    /// Wind velocity, world frame [m/s], linear between samples (empty: still air).
    pub wind: LinearSchedule,
    /// What the controller tracks (None for the open loop).
    pub reference: Option<ReferenceSpec>,
    pub controller: ControllerSpec,
}

impl Config for RunConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.table(
            &Field::plain("plant", "vehicle, payload, limits, gravity"),
            &mut self.plant,
        )?;
        v.table(
            &Field::plain("settings", "integration, control and logging"),
            &mut self.settings,
        )?;
        v.table(
            &Field::plain("initial", "the initial state"),
            &mut self.initial,
        )?;
        v.table(
            &Field::plain("disturbance", "force and torque schedules on the vehicle"),
            &mut self.disturbance,
        )?;
        v.table(
            &Field::plain(
                "wind",
                "wind velocity [m/s], world frame: rows (x, y, z), linear between times",
            ),
            &mut self.wind,
        )?;
        v.optional_tagged(
            &Field::plain(
                "reference",
                "what the controller tracks; None for the open loop",
            ),
            &mut self.reference,
        )?;
        v.tagged(
            &Field::plain("controller", "who sets the actuator rates"),
            &mut self.controller,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        self.wind
            .check_width(&path.key("wind"), 3, "x, y, z [m/s]")?;
        let n_act = 3 * self.plant.vehicle.n_rotors;
        if let ControllerSpec::OpenLoop(c) = &self.controller {
            c.schedule.check_width(
                &path.key("controller").key("schedule"),
                n_act,
                "3n actuator rates: alpha, beta, omega of each rotor",
            )?;
        }
        if self.controller.needs_reference() && self.reference.is_none() {
            return Err(missing_reference(&self.controller));
        }
        if self.initial.actuators.is_none() {
            self.plant.check_hover(&path.key("plant"))?;
        }
        if self.settings.stop_on_slack && self.plant.payload.cable == CableModel::Slack {
            return Err(path.key("settings").key("stop_on_slack").error(
                "True",
                "False with plant.payload.cable = 'slack' (a slack cable is modelled, not an \
                 error)",
            ));
        }
        Ok(())
    }
}

impl RunConfig {
    /// Reads a run configuration from plain data (every field checked, errors named by
    /// their paths).
    pub fn from_value(value: &crate::config::Value) -> Result<Self> {
        crate::config::read(value)
    }
}
