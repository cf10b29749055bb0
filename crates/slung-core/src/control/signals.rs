//! The FT-MSSC's logged signals, the same for the six-channel design (`mssc.rs`) and the
//! cascade (`cascaded.rs`): the sliding variables and virtual controls of the six chains,
//! the allocation's request and scale, and the adaptive gains.

use super::adaptation::{CHANNELS, LAMBDAS};
use super::chain::ChainOutput;
use crate::log::{Channel, FieldSpec, Log};
use crate::plant::actuator_labels;

/// The channels' names, the labels of their log components.
pub const CHANNEL_NAMES: [&str; CHANNELS] = ["x", "y", "z", "roll", "pitch", "yaw"];

/// The log fields both designs write, declared in this order.
#[derive(Debug, Clone, Copy, Default)]
pub struct ChainChannels {
    sliding: Channel,
    z2d: Channel,
    z3d: Channel,
    w: Channel,
    u_requested: Channel,
    allocation_scale: Channel,
    adaptive_gain: Channel,
    adaptive_switching_gain: Channel,
}

/// A unit per channel group: translation (x, y, z), then rotation (roll, pitch, yaw).
fn mixed(translation: &str, rotation: &str) -> String {
    format!("{translation} (x, y, z), {rotation} (roll, pitch, yaw)")
}

impl ChainChannels {
    /// Declares the fields for a vehicle of `n_rotors`; `sliding` describes the sliding
    /// variables (the designs differ in the attitude error they slide on).
    pub fn declare(log: &mut Log, n_rotors: usize, sliding: &'static str) -> Self {
        let per_level: Vec<String> = CHANNEL_NAMES
            .iter()
            .flat_map(|c| (1..=3).map(move |level| format!("{c}_{level}")))
            .collect();
        let per_channel = CHANNEL_NAMES;
        let per_channel_field = |name, unit, description| {
            FieldSpec::new(name, &[CHANNELS], unit, description).labels(per_channel)
        };
        ChainChannels {
            sliding: log.declare(
                FieldSpec::new(
                    "sliding",
                    &[CHANNELS, 3],
                    "units of the error to the power 1/Q_i",
                    sliding,
                )
                .labels(per_level.clone()),
            ),
            z2d: log.declare(per_channel_field(
                "z2d",
                mixed("m/s", "rad/s"),
                "velocity-level virtual control per channel",
            )),
            z3d: log.declare(per_channel_field(
                "z3d",
                mixed("m/s^2", "rad/s^2"),
                "acceleration-level virtual control per channel",
            )),
            w: log.declare(per_channel_field(
                "w",
                mixed("m/s^3", "rad/s^3"),
                "commanded rate of z3 per channel",
            )),
            u_requested: log.declare(
                FieldSpec::new(
                    "u_requested",
                    &[3 * n_rotors],
                    "rad/s (tilt rates), rad/s^2 (rotor accelerations)",
                    "actuator rates the allocation asked for, before limits",
                )
                .labels(actuator_labels(n_rotors)),
            ),
            allocation_scale: log.declare(
                FieldSpec::new(
                    "allocation_scale",
                    &[3],
                    "1",
                    "fractions of the rotational and translational demand and the null-space pull applied",
                )
                .labels(["rotation", "translation", "null_space"]),
            ),
            adaptive_gain: log.declare(
                FieldSpec::new(
                    "adaptive_gain",
                    &[CHANNELS, 3],
                    "1",
                    "adaptive gains lambda per channel and level",
                )
                .labels(per_level),
            ),
            adaptive_switching_gain: log.declare(per_channel_field(
                "adaptive_switching_gain",
                mixed("m/s^3", "rad/s^3"),
                "adaptive part of the switching gain D per channel",
            )),
        }
    }

    /// Records one control sample: the chains, the allocation's requested rates and
    /// scale, and `adaptive`, the adaptive states (lambdas, then switching gains), or
    /// None for a robust law (zeros).
    pub fn record(
        &self,
        log: &mut Log,
        chains: &[ChainOutput; CHANNELS],
        requested: &[f64],
        scale: &[f64],
        adaptive: Option<&[f64]>,
    ) {
        log.put_iter(self.sliding, chains.iter().flat_map(|c| c.s));
        log.put_iter(self.z2d, chains.iter().map(|c| c.z2d));
        log.put_iter(self.z3d, chains.iter().map(|c| c.z3d));
        log.put_iter(self.w, chains.iter().map(|c| c.w));
        log.put(self.u_requested, requested);
        log.put(self.allocation_scale, scale);
        match adaptive {
            Some(states) => {
                log.put(self.adaptive_gain, &states[..LAMBDAS]);
                log.put(
                    self.adaptive_switching_gain,
                    &states[LAMBDAS..LAMBDAS + CHANNELS],
                );
            }
            None => {
                log.put(self.adaptive_gain, &[0.0; LAMBDAS]);
                log.put(self.adaptive_switching_gain, &[0.0; CHANNELS]);
            }
        }
    }
}
