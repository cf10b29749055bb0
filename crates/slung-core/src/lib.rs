#![allow(clippy::needless_range_loop)] // index loops read best in numeric kernels
//! `slung-core`: a multirotor with tilting rotors and a cable-slung payload, integrated
//! with fixed-step RK4, and the finite-time multi-surface sliding mode controllers of
//! the paper (see `docs/model.md` and `docs/control.md` for equation-to-code maps).

pub mod error;
pub mod math;
pub mod params;
pub mod plant;
pub mod power;
pub mod rotors;

pub use error::{Result, SlungError};
pub use params::{ActuatorLimits, PayloadParams, PlantParams, VehicleParams};
pub use plant::{Disturbance, Plant, Rates};
pub mod control;
pub mod rk4;
pub mod schedule;
pub mod sim;

pub use sim::{simulate, simulate_many, Outcome, RunConfig, Simulation};
