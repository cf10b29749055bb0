//! The reference a tracking law reads, with the position set-point an outside command may
//! put in its place (`ControlLaw::set_command`: an agent moving the target, `slung.gym`).

use std::sync::Arc;

use nalgebra::Vector3;

use crate::error::{Result, SlungError};
use crate::reference::{Reference, ReferenceSample};

/// The run's reference, its position replaced by the latest set-point once one is given
/// (its derivatives, heading and attitude stay the reference's).
#[derive(Debug, Clone)]
pub struct Tracked {
    reference: Arc<dyn Reference>,
    set_point: Option<Vector3<f64>>,
}

impl Tracked {
    pub fn new(reference: Arc<dyn Reference>) -> Self {
        Tracked {
            reference,
            set_point: None,
        }
    }

    /// The reference at time `t` [s], with the set-point's position if there is one.
    #[inline]
    pub fn sample(&self, t: f64) -> ReferenceSample {
        let mut sample = self.reference.sample(t);
        if let Some(p) = self.set_point {
            sample.position = p;
        }
        sample
    }

    /// Takes `command`, a position set-point (x, y, z) [m], from the next sample on.
    pub fn set(&mut self, command: &[f64]) -> Result<()> {
        let &[x, y, z] = command else {
            return Err(SlungError::invalid(
                "command",
                format!("{} values", command.len()),
                "a position set-point (x, y, z) [m]: 3 values",
            ));
        };
        if let Some(i) = command.iter().position(|v| !v.is_finite()) {
            return Err(SlungError::invalid(
                format!("command[{i}]"),
                crate::config::python_float(command[i]),
                "a finite position [m]",
            ));
        }
        self.set_point = Some(Vector3::new(x, y, z));
        Ok(())
    }
}
