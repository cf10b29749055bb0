//! One error type for the whole core: configuration errors and run-time failures.

use thiserror::Error;

/// Everything that can go wrong in `slung-core`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SlungError {
    /// A parameter is outside its allowed range, of the wrong type or shape.
    #[error("{name} = {value}: expected {expected}")]
    InvalidParameter {
        /// The full path of the parameter, e.g. `plant.vehicle.mass`.
        name: String,
        /// The value as given, printed as Python prints it.
        value: String,
        /// What is allowed, with units.
        expected: String,
    },
    /// A configuration block holds a key that none of its fields has.
    #[error("unknown key '{name}' in {block}: expected one of {allowed}")]
    UnknownKey {
        name: String,
        /// `[plant.vehicle]`, or "the configuration" at the top.
        block: String,
        allowed: String,
    },
    /// A state became non-finite or left the region where the model is meaningful.
    #[error("simulation diverged at t = {time:.4} s: {state} = {}", show(*value))]
    Diverged {
        time: f64,
        state: String,
        value: f64,
    },
    /// The swing parametrisation is singular at |theta_y| = 90 deg.
    #[error(
        "swing angle theta_y = {angle_deg:.2} deg at t = {time:.4} s: the swing \
         parametrisation is singular at |theta_y| = 90 deg"
    )]
    SwingSingularity { time: f64, angle_deg: f64 },
    /// The rigid-cable model is invalid once the tension would be negative.
    #[error("cable went slack at t = {time:.4} s: tension = {tension:.4} N < 0")]
    SlackCable { time: f64, tension: f64 },
    /// The vehicle stayed far from its reference without getting any closer to it.
    #[error(
        "lost the reference at t = {time:.4} s: {distance:.3} m from it, and no closer \
         for {lost_time} s (settings.lost_distance, settings.lost_time)"
    )]
    Lost {
        time: f64,
        /// Distance from the reference position [m].
        distance: f64,
        /// How long it had made no progress [s].
        lost_time: f64,
    },
    /// The caller asked the run to stop (e.g. Ctrl-C from Python).
    #[error("simulation interrupted at t = {time:.4} s")]
    Interrupted { time: f64 },
}

impl SlungError {
    pub(crate) fn invalid(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        SlungError::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// A configuration error's parameter name with `prefix` in front (`runs[3].` for the
    /// fourth run of a batch); other errors unchanged.
    pub fn within(self, prefix: &str) -> Self {
        match self {
            SlungError::InvalidParameter {
                name,
                value,
                expected,
            } => SlungError::InvalidParameter {
                name: format!("{prefix}{name}"),
                value,
                expected,
            },
            SlungError::UnknownKey {
                name,
                block,
                allowed,
            } => SlungError::UnknownKey {
                name: format!("{prefix}{name}"),
                block,
                allowed,
            },
            other => other,
        }
    }
}

pub type Result<T> = std::result::Result<T, SlungError>;

/// A number as people read it: 0.25, 3110.2, 1e300, 1.52e-6.
pub(crate) fn show(value: f64) -> String {
    let magnitude = value.abs();
    if value.is_finite() && magnitude != 0.0 && !(1e-4..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}
