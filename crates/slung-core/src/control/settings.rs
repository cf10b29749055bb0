//! Settings of the robust and adaptive FT-MSSC (docs/spec.md §5), each field described
//! once for reading, checking and the exported schema.

use crate::choice;
use crate::config::{python_float, Config, Field, Path, Range, Visitor};
use crate::error::{Result, SlungError};

/// How the translational channels map force rates to jerk (docs/spec.md §5, `M_nom`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MassModel {
    /// The vehicle alone, M.
    Vehicle,
    /// Vehicle and payload as one body, M + m.
    Total,
    /// Along the cable both masses move, across it the vehicle alone:
    /// inverse mass `(I - r r^T)/M + r r^T/(M + m)`.
    #[default]
    CableAware,
}
choice!(MassModel { Vehicle = "vehicle", Total = "total", CableAware = "cable_aware" });

/// Which FT-MSSC design runs (docs/control.md §12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Structure {
    /// Six channels on a vehicle with tilting rotors, the cascade on one with fixed rotors.
    #[default]
    Auto,
    /// The paper's design: six independent chains (x, y, z, roll, pitch, yaw); needs
    /// tilting rotors.
    SixChannel,
    /// Translation chains give a desired acceleration, hence a thrust vector and an attitude
    /// reference that the attitude chains track: for fixed rotors (rank-4 input).
    Cascaded,
}
choice!(Structure { Auto = "auto", SixChannel = "six_channel", Cascaded = "cascaded" });

/// The form of the adaptive term added to each finite-time gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdaptiveForm {
    /// `nu_eff = nu + sqrt(1 + lambda^2) - 1`: equals the robust law while lambda = 0.
    #[default]
    Spec,
    /// The paper's eqs 59/73: `nu_eff = nu + sqrt(1 + lambda^2)`.
    Paper,
}
choice!(AdaptiveForm { Spec = "spec", Paper = "paper" });

/// Where the adaptation acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdaptiveTarget {
    /// The finite-time gains nu_i of every level (the paper's law).
    #[default]
    FiniteTimeGain,
    /// The switching gain D of the last level, learning the disturbance bound.
    SwitchingGain,
    /// Both.
    Both,
}
choice!(AdaptiveTarget {
    FiniteTimeGain = "finite_time_gain",
    SwitchingGain = "switching_gain",
    Both = "both",
});

/// Settings of the adaptive law (paper eqs 59, 60, 69, 73, 74).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveConfig {
    /// Adaptation rates rho_i per level: d lambda_i/dt = rho_i |s_i|^((1+Q_i) gamma) - ...
    pub rate: [f64; 3],
    /// Leakage sigma >= 0 [1/s].
    pub leakage: f64,
    /// Cap lambda_max on every adaptive gain.
    pub cap: f64,
    pub form: AdaptiveForm,
    pub target: AdaptiveTarget,
    /// Rate of the adaptive switching gain: dD/dt = switching_rate |s_3| - leakage D.
    pub switching_rate: f64,
    /// Cap on the adaptive part of the switching gain [m/s^3 or rad/s^3].
    pub switching_cap: f64,
}

impl Default for AdaptiveConfig {
    fn default() -> Self {
        AdaptiveConfig {
            rate: [1.0, 1.0, 1.0],
            leakage: 0.0,
            // Caps nu_eff - nu = sqrt(1 + cap^2) - 1 at 0.118, about the robust nu = 0.1:
            // the adaptation may at most double the finite-time gain. Larger caps leave
            // more residual swing (docs/control.md).
            cap: 0.5,
            form: AdaptiveForm::Spec,
            target: AdaptiveTarget::FiniteTimeGain,
            switching_rate: 5.0,
            switching_cap: 10.0,
        }
    }
}

impl Config for AdaptiveConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.numbers(
            &Field::new(
                "rate",
                R::NON_NEGATIVE,
                "",
                "adaptation rates rho_i of the three levels",
            ),
            &mut self.rate,
        )?;
        v.number(
            &Field::new(
                "leakage",
                R::NON_NEGATIVE,
                "1/s",
                "leakage sigma; 0: gains never decrease",
            ),
            &mut self.leakage,
        )?;
        v.number(
            &Field::new(
                "cap",
                R::POSITIVE,
                "",
                "cap lambda_max on every adaptive gain",
            ),
            &mut self.cap,
        )?;
        v.choice(
            &Field::plain(
                "form",
                "'spec': nu + sqrt(1 + lambda^2) - 1; 'paper': without the -1",
            ),
            &mut self.form,
        )?;
        v.choice(
            &Field::plain("target", "where the adaptation acts"),
            &mut self.target,
        )?;
        v.number(
            &Field::new(
                "switching_rate",
                R::NON_NEGATIVE,
                "",
                "rate of the adaptive switching gain: dD/dt = rate |s_3|",
            ),
            &mut self.switching_rate,
        )?;
        v.number(
            &Field::new(
                "switching_cap",
                R::POSITIVE,
                "m/s^3 or rad/s^3",
                "cap on the adaptive part of the switching gain",
            ),
            &mut self.switching_cap,
        )
    }
}

/// Settings of the FT-MSSC (docs/spec.md §5 defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct MsscConfig {
    /// Powers Q_i = p_i/q_i of the three levels (paper Table 1: 6/10, 15/19, 9/13).
    pub q: [f64; 3],
    /// Finite-time exponent gamma; the theory needs 0 < gamma < 1.
    pub gamma: f64,
    /// Linear gains k_i per level (paper: 2, 6, 50).
    pub k: [f64; 3],
    /// Finite-time gains nu_i per level.
    pub nu: [f64; 3],
    /// Switching gain D (eq 55) [m/s^3 or rad/s^3].
    pub switching_gain: f64,
    /// Boundary layer phi of sat(s3/phi).
    pub boundary_layer: f64,
    /// Limit on the translational velocity virtual control |z2d| [m/s].
    pub v_max: f64,
    /// Limit on the translational acceleration virtual control |z3d| [m/s^2].
    pub a_max: f64,
    /// Payload-offset feedback at the velocity level k_s [1/s]; 0 = off.
    pub swing_gain: f64,
    /// Time constant tau of the washout (high-pass) filter on the swing feedback's
    /// input [s]; 0 = no washout.
    pub swing_washout: f64,
    /// Null-space pull toward the preferred actuator state K_n [1/s].
    pub null_space_gain: f64,
    pub mass_model: MassModel,
    /// Six channels or the cascade (for fixed rotors).
    pub structure: Structure,
    /// Linear gains of the cascade's attitude chains [1/s] (the six-channel design uses
    /// `k` for every channel).
    pub attitude_k: [f64; 3],
    /// The adaptive law; `None` is the robust controller.
    pub adaptive: Option<AdaptiveConfig>,
    /// Accept values outside the theory's conditions (the paper's own Table 1).
    pub allow_unproven: bool,
}

impl Default for MsscConfig {
    fn default() -> Self {
        MsscConfig {
            q: [6.0 / 10.0, 15.0 / 19.0, 9.0 / 13.0],
            gamma: 0.9,
            k: [2.0, 6.0, 50.0],
            nu: [0.1, 0.1, 0.1],
            switching_gain: 1.0,
            boundary_layer: 0.05,
            v_max: 1.0,
            a_max: 1.5,
            swing_gain: 2.0,
            swing_washout: 0.0,
            null_space_gain: 1.0,
            mass_model: MassModel::CableAware,
            structure: Structure::Auto,
            // The attitude loop is the cascade's inner loop: faster than the translation's
            // velocity level (k_2 = 6/s) that it serves (docs/control.md §12).
            attitude_k: [10.0, 25.0, 60.0],
            adaptive: None,
            allow_unproven: false,
        }
    }
}

impl Config for MsscConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        use Range as R;
        v.numbers(
            &Field::new(
                "q",
                R::POSITIVE,
                "",
                "powers Q_i = p_i/q_i of the three levels",
            ),
            &mut self.q,
        )?;
        v.number(
            &Field::new(
                "gamma",
                R::POSITIVE,
                "",
                "finite-time exponent; the theory needs 0 < gamma < 1",
            ),
            &mut self.gamma,
        )?;
        v.numbers(
            &Field::new(
                "k",
                R::POSITIVE,
                "1/s",
                "linear gains k_i of the three levels",
            ),
            &mut self.k,
        )?;
        v.numbers(
            &Field::new(
                "nu",
                R::NON_NEGATIVE,
                "",
                "finite-time gains nu_i of the three levels",
            ),
            &mut self.nu,
        )?;
        v.number(
            &Field::new(
                "switching_gain",
                R::NON_NEGATIVE,
                "m/s^3 or rad/s^3",
                "switching gain D for the disturbance bound",
            ),
            &mut self.switching_gain,
        )?;
        v.number(
            &Field::new(
                "boundary_layer",
                R::NON_NEGATIVE,
                "",
                "boundary layer phi of sat(s3/phi); > 0 whenever D > 0",
            ),
            &mut self.boundary_layer,
        )?;
        v.number(
            &Field::new(
                "v_max",
                R::POSITIVE,
                "m/s",
                "limit on the velocity virtual control",
            ),
            &mut self.v_max,
        )?;
        v.number(
            &Field::new(
                "a_max",
                R::POSITIVE,
                "m/s^2",
                "limit on the acceleration virtual control",
            ),
            &mut self.a_max,
        )?;
        v.number(
            &Field::new(
                "swing_gain",
                R::NON_NEGATIVE,
                "1/s",
                "payload-offset feedback k_s at the velocity level; 0: off",
            ),
            &mut self.swing_gain,
        )?;
        v.number(
            &Field::new(
                "swing_washout",
                R::NON_NEGATIVE,
                "s",
                "time constant of a washout on the swing feedback, so that a steady payload \
                 offset does not move the vehicle; 0: off",
            ),
            &mut self.swing_washout,
        )?;
        v.number(
            &Field::new(
                "null_space_gain",
                R::NON_NEGATIVE,
                "1/s",
                "pull K_n of the actuators toward trim in the null space of B",
            ),
            &mut self.null_space_gain,
        )?;
        v.choice(
            &Field::plain("mass_model", "M_nom of the translational channels"),
            &mut self.mass_model,
        )?;
        v.choice(
            &Field::plain(
                "structure",
                "'six_channel' (tilting rotors), 'cascaded' (fixed rotors) or 'auto': by the vehicle",
            ),
            &mut self.structure,
        )?;
        v.numbers(
            &Field::new(
                "attitude_k",
                R::POSITIVE,
                "1/s",
                "linear gains of the cascade's attitude chains",
            ),
            &mut self.attitude_k,
        )?;
        v.optional_table(
            &Field::plain("adaptive", "the adaptive law; None: the robust controller"),
            &mut self.adaptive,
        )?;
        v.flag(
            &Field::plain(
                "allow_unproven",
                "run settings that break the theorem's conditions",
            ),
            &mut self.allow_unproven,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        let adaptive_switching = self
            .adaptive
            .as_ref()
            .is_some_and(|a| a.target != AdaptiveTarget::FiniteTimeGain);
        if (self.switching_gain > 0.0 || adaptive_switching) && self.boundary_layer <= 0.0 {
            return Err(path.key("boundary_layer").error(
                python_float(self.boundary_layer),
                "a number > 0 while the switching gain acts (controller.switching_gain > 0 or \
                 an adaptive switching gain)",
            ));
        }
        let broken = self.theory_violations();
        if !broken.is_empty() && !self.allow_unproven {
            return Err(SlungError::invalid(
                format!("{} / {}", path.key("gamma"), path.key("q")),
                broken.join("; "),
                "0 < gamma < 1 and (1 + Q_i) gamma > 1 for every level \
                 (set allow_unproven, as the `paper` preset does, to run anyway)",
            ));
        }
        Ok(())
    }
}

impl MsscConfig {
    /// The conditions of the paper's Theorem 2 that these settings break (empty when none).
    pub fn theory_violations(&self) -> Vec<String> {
        let mut broken = Vec::new();
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            broken.push(format!("0 < gamma < 1 (gamma = {})", self.gamma));
        }
        for (i, q) in self.q.iter().enumerate() {
            let p = (1.0 + q) * self.gamma;
            if p <= 1.0 {
                broken.push(format!(
                    "(1 + Q_{}) gamma > 1 (it is {p:.4}): the virtual control is discontinuous",
                    i + 1
                ));
            }
            if *q >= 1.0 {
                broken.push(format!("Q_{} < 1 (Q_{} = {q})", i + 1, i + 1));
            }
        }
        broken
    }

    /// Checks every setting; errors name them under `controller.`.
    pub fn validate(&self) -> Result<()> {
        crate::config::validate(&mut self.clone(), &Path::root().key("controller"))
    }
}
