//! Physical parameters with the defaults of docs/spec.md §2 (paper Table 1 where it gives a value).

use serde::{Deserialize, Serialize};

use crate::error::{finite, in_open, non_negative, positive, Result, SlungError};

/// Rotor speed for hover from the paper's Table 1: 29,700 rpm, in rad/s.
pub const NOMINAL_HOVER_SPEED: f64 = 29_700.0 * std::f64::consts::PI / 30.0;

/// The multirotor: rigid body and rotor geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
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
    /// Linear translational drag c_v [N s/m]: F_drag = -c_v v.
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

impl VehicleParams {
    pub fn validate(&self) -> Result<()> {
        positive("vehicle.mass", self.mass)?;
        for (axis, &value) in ["xx", "yy", "zz"].iter().zip(&self.inertia) {
            positive(&format!("vehicle.inertia[{axis}]"), value)?;
        }
        positive("vehicle.arm_length", self.arm_length)?;
        if !(2..=64).contains(&self.n_rotors) {
            return Err(SlungError::invalid(
                "vehicle.n_rotors",
                self.n_rotors,
                "an integer in 2..=64",
            ));
        }
        positive("vehicle.k_f", self.k_f)?;
        non_negative("vehicle.k_c", self.k_c)?;
        non_negative("vehicle.drag", self.drag)
    }
}

/// The slung payload: a point mass on a rigid massless cable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PayloadParams {
    /// Payload mass m [kg].
    pub mass: f64,
    /// Cable length l [m].
    pub length: f64,
    /// Linear damping c_theta on both swing angles [N m s].
    pub damping: f64,
}

impl Default for PayloadParams {
    fn default() -> Self {
        PayloadParams {
            mass: 1.0,
            length: 1.0,
            damping: 0.1,
        }
    }
}

impl PayloadParams {
    pub fn validate(&self) -> Result<()> {
        positive("payload.mass", self.mass)?;
        positive("payload.length", self.length)?;
        non_negative("payload.damping", self.damping)
    }
}

/// Actuator limits: tilt angles, rotor speeds, and their rates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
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
            tilt_max: std::f64::consts::FRAC_PI_6,
            tilt_rate_max: 10.0,
            omega_min: 0.2 * NOMINAL_HOVER_SPEED,
            omega_max: 1.6 * NOMINAL_HOVER_SPEED,
            omega_rate_max: 1e5,
        }
    }
}

impl ActuatorLimits {
    pub fn validate(&self) -> Result<()> {
        in_open(
            "limits.tilt_max",
            self.tilt_max,
            0.0,
            std::f64::consts::FRAC_PI_2,
        )?;
        positive("limits.tilt_rate_max", self.tilt_rate_max)?;
        positive("limits.omega_min", self.omega_min)?;
        finite("limits.omega_max", self.omega_max)?;
        if self.omega_max <= self.omega_min {
            return Err(SlungError::invalid(
                "limits.omega_max",
                self.omega_max,
                format!("a speed > limits.omega_min = {}", self.omega_min),
            ));
        }
        positive("limits.omega_rate_max", self.omega_rate_max)
    }
}

/// Everything physical about the system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantParams {
    pub vehicle: VehicleParams,
    pub payload: PayloadParams,
    pub limits: ActuatorLimits,
    /// Gravitational acceleration g [m/s^2], along -z.
    pub gravity: f64,
}

impl PlantParams {
    pub fn validate(&self) -> Result<()> {
        self.vehicle.validate()?;
        self.payload.validate()?;
        self.limits.validate()?;
        positive("gravity", self.gravity)
    }
}

impl Default for PlantParams {
    fn default() -> Self {
        PlantParams {
            vehicle: VehicleParams::default(),
            payload: PayloadParams::default(),
            limits: ActuatorLimits::default(),
            gravity: 9.81,
        }
    }
}
