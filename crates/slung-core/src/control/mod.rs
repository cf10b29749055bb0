//! Control laws behind one seam ([`ControlLaw`]): the open loop, the robust and adaptive
//! finite-time multi-surface sliding mode controllers (paper §2.3-2.4, docs/spec.md §5) on
//! six channels and, for fixed rotors, cascaded, with their chain, allocation and settings,
//! and two baselines, geometric tracking on SE(3) and cascaded PID (docs/control.md §12-13).

mod adaptation;
mod allocation;
mod attitude;
mod baseline;
mod cascaded;
mod chain;
mod fixed_rotors;
mod geometric;
mod law;
mod mssc;
mod open_loop;
mod pid;
mod setpoint;
mod settings;
mod signals;
mod swing;

pub use allocation::{Allocation, Allocator};
pub use attitude::{attitude_from_thrust, AttitudeTarget, Jet};
pub use cascaded::{CascadeSample, CascadedMssc};
pub use chain::{evaluate_chains, ChainGains, ChainInput, ChainOutput, ChainPowers};
pub use fixed_rotors::{rate_box, FixedRotors, RotorServo};
pub use geometric::{attitude_errors, Geometric, GeometricConfig};
pub use law::{ControlLaw, SampleInput, StageInput};
pub use mssc::{ControlSample, Mssc, CHANNELS};
pub use open_loop::{OpenLoop, OpenLoopConfig};
pub use pid::{Pid, PidConfig};
pub use settings::{
    AdaptiveConfig, AdaptiveForm, AdaptiveTarget, MassModel, MsscConfig, Structure,
};
