#![allow(clippy::needless_range_loop)] // index loops read best in numeric kernels
//! `slung-core`: a multirotor with tilting rotors and a cable-slung payload, integrated
//! with fixed-step RK4, and the finite-time multi-surface sliding mode controllers of
//! the paper (see `docs/model.md` and `docs/control.md` for equation-to-code maps).
//!
//! The seams: a run's configuration is one schema ([`config`], [`run_config`]),
//! controllers implement [`control::ControlLaw`], references implement
//! [`reference::Reference`], and a [`Simulation`] can be advanced step by step, handing
//! over its [`log::Log`] in chunks.

pub mod cable;
pub mod config;
pub mod control;
pub mod error;
pub mod log;
pub mod math;
pub mod params;
pub mod plant;
pub mod power;
pub mod reference;
pub mod rk4;
pub mod rotors;
pub mod run_config;
pub mod schedule;
pub mod sim;
pub mod turbulence;

pub use error::{Result, SlungError};
pub use params::{ActuatorLimits, CableModel, PayloadParams, PlantParams, VehicleParams};
pub use plant::{Disturbance, Plant, Rates};
pub use run_config::{ControllerSpec, InitialState, RunConfig, SimSettings};
pub use sim::{run_many, simulate, Outcome, RunStatus, Simulation};
