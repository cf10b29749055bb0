//! Physical parameters with the defaults of docs/spec.md §2 (paper Table 1 where it gives a
//! value), each described once for reading, checking and the exported schema.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_6};

use crate::choice;
use crate::config::{Config, Field, Path, Range, Visitor};
use crate::error::{Result, SlungError};

/// Rotor speed for hover from the paper's Table 1: 29,700 rpm, in rad/s.
pub const NOMINAL_HOVER_SPEED: f64 = 29_700.0 * std::f64::consts::PI / 30.0;

/// The multirotor: rigid body and rotor geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleParams {
    /// Vehicle mass M [kg].
    pub mass: f64,
    /// Principal moments of inertia (Ixx, Iyy, Izz) [kg m^2].
    pub inertia: [f64; 3],
    /// Distance from the centre of mass to each rotor hub L [m].
    pub arm_length: f64,
    /// Number of rotors n (>= 2), evenly spaced, rotor 1 on the body x axis.
    pub n_rotors: usize,
    /// Thrust coefficient k_f [N s^2/rad^2]: thrust = k_f omega^2.
    pub k_f: f64,
    /// Reaction-torque coefficient k_c [N m s^2/rad^2]: torque = k_c omega^2.
    pub k_c: f64,
    /// Linear translational drag c_v [N s/m]: F_drag = -c_v (v - wind).
    pub drag: f64,
    /// Whether the rotors tilt (alpha, beta); `false` is the ordinary multirotor.
    pub tilt: bool,
}

impl Default for VehicleParams {
    fn default() -> Self {
        let k_f = 1.52e-6;
        VehicleParams {
            mass: 5.0,
            inertia: [2.07e-2, 2.07e-2, 4.14e-2],
            arm_length: 0.25,
            n_rotors: 4,
            k_f,
            k_c: 0.016 * k_f,
            drag: 0.25,
            tilt: true,
        }
    }
}

impl Config for VehicleParams {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.number(
            &Field::new("mass", R::POSITIVE, "kg", "vehicle mass M"),
            &mut self.mass,
        )?;
        v.numbers(
            &Field::new(
                "inertia",
                R::POSITIVE,
                "kg m^2",
                "principal moments of inertia (Ixx, Iyy, Izz)",
            ),
            &mut self.inertia,
        )?;
        v.number(
            &Field::new(
                "arm_length",
                R::POSITIVE,
                "m",
                "hub distance from the centre of mass L",
            ),
            &mut self.arm_length,
        )?;
        v.integer(
            &Field::plain(
                "n_rotors",
                "number of rotors n, evenly spaced, rotor 1 on body x",
            ),
            &mut self.n_rotors,
            2,
            64,
        )?;
        v.number(
            &Field::new(
                "k_f",
                R::POSITIVE,
                "N s^2/rad^2",
                "thrust coefficient: f = k_f omega^2",
            ),
            &mut self.k_f,
        )?;
        v.number(
            &Field::new(
                "k_c",
                R::NON_NEGATIVE,
                "N m s^2/rad^2",
                "reaction-torque coefficient: torque = k_c omega^2",
            ),
            &mut self.k_c,
        )?;
        v.number(
            &Field::new(
                "drag",
                R::NON_NEGATIVE,
                "N s/m",
                "linear drag c_v: F = -c_v (v - wind)",
            ),
            &mut self.drag,
        )?;
        v.flag(
            &Field::plain(
                "tilt",
                "whether the rotors tilt (alpha, beta); false: fixed rotors",
            ),
            &mut self.tilt,
        )
    }
}

/// What the cable can do (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CableModel {
    /// Always taut: the payload stays on the sphere of radius l (a negative tension is
    /// only flagged, the run's status is then `slack_cable`).
    #[default]
    Rigid,
    /// Taut while it pulls; where the tension would go negative the payload flies free
    /// until the cable is taut again, which it becomes through an inelastic impulse.
    Slack,
}
choice!(CableModel { Rigid = "rigid", Slack = "slack" });

/// The slung payload: a point mass on a massless, inextensible cable.
#[derive(Debug, Clone, PartialEq)]
pub struct PayloadParams {
    /// Payload mass m [kg].
    pub mass: f64,
    /// Cable length l [m].
    pub length: f64,
    /// Linear damping c_theta on both swing angles [N m s].
    pub damping: f64,
    /// Drag area C_d A [m^2]: F = -1/2 rho C_d A |v_L - wind| (v_L - wind).
    pub drag_area: f64,
    /// Rigid, or able to go slack.
    pub cable: CableModel,
}

impl Default for PayloadParams {
    fn default() -> Self {
        PayloadParams {
            mass: 1.0,
            length: 1.0,
            damping: 0.1,
            drag_area: 0.0,
            cable: CableModel::Rigid,
        }
    }
}

impl Config for PayloadParams {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.number(
            &Field::new("mass", R::POSITIVE, "kg", "payload mass m"),
            &mut self.mass,
        )?;
        v.number(
            &Field::new("length", R::POSITIVE, "m", "cable length l"),
            &mut self.length,
        )?;
        v.number(
            &Field::new(
                "damping",
                R::NON_NEGATIVE,
                "N m s",
                "linear damping c_theta of the swing",
            ),
            &mut self.damping,
        )?;
        v.number(
            &Field::new(
                "drag_area",
                R::NON_NEGATIVE,
                "m^2",
                "drag area C_d A: F = -rho C_d A |v_L - wind| (v_L - wind) / 2",
            ),
            &mut self.drag_area,
        )?;
        v.choice(
            &Field::plain(
                "cable",
                "rigid (always taut), or slack (the payload flies free while it would push)",
            ),
            &mut self.cable,
        )
    }
}

/// Actuator limits: tilt angles, rotor speeds, and their rates.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorLimits {
    /// Largest |alpha|, |beta| [rad].
    pub tilt_max: f64,
    /// Largest |d alpha/dt|, |d beta/dt| [rad/s].
    pub tilt_rate_max: f64,
    /// Slowest rotor speed [rad/s].
    pub omega_min: f64,
    /// Fastest rotor speed [rad/s].
    pub omega_max: f64,
    /// Largest |d omega/dt| [rad/s^2].
    pub omega_rate_max: f64,
}

impl Default for ActuatorLimits {
    fn default() -> Self {
        ActuatorLimits {
            tilt_max: FRAC_PI_6,
            tilt_rate_max: 10.0,
            omega_min: 0.2 * NOMINAL_HOVER_SPEED,
            omega_max: 1.6 * NOMINAL_HOVER_SPEED,
            omega_rate_max: 1e5,
        }
    }
}

impl Config for ActuatorLimits {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.number(
            &Field::new(
                "tilt_max",
                R::open(0.0, FRAC_PI_2),
                "rad",
                "largest |alpha|, |beta|",
            ),
            &mut self.tilt_max,
        )?;
        v.number(
            &Field::new("tilt_rate_max", R::POSITIVE, "rad/s", "largest tilt rate"),
            &mut self.tilt_rate_max,
        )?;
        v.number(
            &Field::new("omega_min", R::POSITIVE, "rad/s", "slowest rotor speed"),
            &mut self.omega_min,
        )?;
        v.number(
            &Field::new(
                "omega_max",
                R::POSITIVE,
                "rad/s",
                "fastest rotor speed (> omega_min)",
            ),
            &mut self.omega_max,
        )?;
        v.number(
            &Field::new(
                "omega_rate_max",
                R::POSITIVE,
                "rad/s^2",
                "largest rotor acceleration",
            ),
            &mut self.omega_rate_max,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        if self.omega_max <= self.omega_min {
            return Err(path.key("omega_max").error(
                crate::config::python_float(self.omega_max),
                format!(
                    "a speed > {} = {} [rad/s]",
                    path.key("omega_min"),
                    crate::config::python_float(self.omega_min)
                ),
            ));
        }
        Ok(())
    }
}

/// Everything physical about the system.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantParams {
    pub vehicle: VehicleParams,
    pub payload: PayloadParams,
    pub limits: ActuatorLimits,
    /// Gravitational acceleration g [m/s^2], along -z.
    pub gravity: f64,
    /// Air density rho [kg/m^3] (of the payload's quadratic drag).
    pub air_density: f64,
}

impl Default for PlantParams {
    fn default() -> Self {
        PlantParams {
            vehicle: VehicleParams::default(),
            payload: PayloadParams::default(),
            limits: ActuatorLimits::default(),
            gravity: 9.81,
            air_density: 1.225,
        }
    }
}

impl Config for PlantParams {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.table(
            &Field::plain("vehicle", "the multirotor"),
            &mut self.vehicle,
        )?;
        v.table(
            &Field::plain("payload", "the slung payload"),
            &mut self.payload,
        )?;
        v.table(&Field::plain("limits", "actuator limits"), &mut self.limits)?;
        v.number(
            &Field::new(
                "gravity",
                Range::POSITIVE,
                "m/s^2",
                "gravitational acceleration g, along -z",
            ),
            &mut self.gravity,
        )?;
        v.number(
            &Field::new(
                "air_density",
                Range::NON_NEGATIVE,
                "kg/m^3",
                "air density rho of the payload's drag (sea level: 1.225)",
            ),
            &mut self.air_density,
        )
    }
}

impl PlantParams {
    /// Checks every parameter; errors name them under `plant.`.
    pub fn validate(&self) -> Result<()> {
        crate::config::validate(&mut self.clone(), &Path::root().key("plant"))
    }

    /// Rotor speed at which n equal untilted rotors carry the total weight [rad/s].
    pub fn hover_speed(&self) -> f64 {
        let v = &self.vehicle;
        ((v.mass + self.payload.mass) * self.gravity / (v.n_rotors as f64 * v.k_f)).sqrt()
    }

    /// Refuses a plant whose rotors cannot carry its weight within their speed limits (or
    /// must spin below their minimum to hover), saying by how much.
    pub fn check_hover(&self, path: &Path) -> Result<()> {
        let hover = self.hover_speed();
        let limits = &self.limits;
        let weight = (self.vehicle.mass + self.payload.mass) * self.gravity;
        if hover > limits.omega_max {
            let capacity =
                self.vehicle.n_rotors as f64 * self.vehicle.k_f * limits.omega_max.powi(2);
            return Err(SlungError::invalid(
                path.key("payload.mass").as_str(),
                crate::config::python_float(self.payload.mass),
                format!(
                    "a payload the vehicle can carry: hovering with vehicle and payload ({:.1} N) \
                     needs rotor speed {:.1} rad/s, above limits.omega_max = {:.1} rad/s (the \
                     rotors lift at most {:.1} N, {:.0} % of the weight); lighten the payload or \
                     the vehicle, or raise limits.omega_max or vehicle.k_f",
                    weight,
                    hover,
                    limits.omega_max,
                    capacity,
                    100.0 * capacity / weight
                ),
            ));
        }
        if hover < limits.omega_min {
            return Err(SlungError::invalid(
                path.key("limits.omega_min").as_str(),
                crate::config::python_float(limits.omega_min),
                format!(
                    "a speed <= the hover speed {hover:.1} rad/s: the rotors cannot spin slowly \
                     enough to hover"
                ),
            ));
        }
        Ok(())
    }
}
