//! Control laws behind one seam ([`ControlLaw`]): the open loop and the robust and
//! adaptive finite-time multi-surface sliding mode controllers (paper §2.3-2.4,
//! docs/spec.md §5) with their chain, allocation and settings.

mod allocation;
mod chain;
mod law;
mod mssc;
mod open_loop;
mod settings;

pub use allocation::{Allocation, Allocator};
pub use chain::{evaluate_chains, ChainGains, ChainInput, ChainOutput, ChainPowers};
pub use law::{ControlLaw, SampleInput, StageInput};
pub use mssc::{ControlSample, Mssc, CHANNELS};
pub use open_loop::{OpenLoop, OpenLoopConfig};
pub use settings::{AdaptiveConfig, AdaptiveForm, AdaptiveTarget, MassModel, MsscConfig};
