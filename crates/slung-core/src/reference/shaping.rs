//! Input shapers (Singer & Seering, "Preshaping command inputs to reduce system
//! vibration", 1990; Singhose, Seering & Singer, "Residual vibration reduction using
//! vector diagrams to generate shaping inputs", 1994): a train of impulses whose
//! convolution with a command leaves a lightly damped mode (nearly) unexcited, and a
//! reference shaped by one (docs/references.md §3).

use super::{Reference, ReferenceSample};
use crate::choice;
use crate::config::{python_float, Config, Field, Path, Range, Visitor};
use crate::error::Result;
use crate::math::rotation_from_euler;

/// Which impulse train.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShaperMethod {
    /// Zero vibration: two impulses half a damped period apart.
    #[default]
    Zv,
    /// Zero vibration and zero derivative (with respect to the frequency): three
    /// impulses over one damped period.
    Zvd,
    /// Extra insensitive: three impulses over one period, leaving the residual V at the
    /// design frequency and none at two frequencies either side of it.
    Ei,
}
choice!(ShaperMethod { Zv = "zv", Zvd = "zvd", Ei = "ei" });

/// A shaper tuned to one mode (the `shaper` table of a reference).
#[derive(Debug, Clone, PartialEq)]
pub struct ShaperConfig {
    pub method: ShaperMethod,
    /// Natural frequency omega_n of the mode to cancel [rad/s].
    pub frequency: f64,
    /// Damping ratio zeta of that mode, in [0, 1).
    pub damping: f64,
    /// EI only: the residual vibration V left at the design frequency, in (0, 1).
    pub vibration: f64,
}

/// The swing mode of the default plant under the default robust FT-MSSC (k_s = 2 s^-1),
/// identified as docs/references.md §2 describes: omega_n [rad/s] and zeta.
pub const DEFAULT_MODE: (f64, f64) = (2.45, 0.27);

impl Default for ShaperConfig {
    fn default() -> Self {
        ShaperConfig {
            method: ShaperMethod::Zv,
            frequency: DEFAULT_MODE.0,
            damping: DEFAULT_MODE.1,
            vibration: 0.05,
        }
    }
}

impl Config for ShaperConfig {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<()> {
        v.choice(
            &Field::plain("method", "'zv', 'zvd' or 'ei' (extra insensitive)"),
            &mut self.method,
        )?;
        v.number(
            &Field::new(
                "frequency",
                Range::POSITIVE,
                "rad/s",
                "natural frequency omega_n of the mode to cancel (default: the default \
                 closed loop's swing mode)",
            ),
            &mut self.frequency,
        )?;
        v.number(
            &Field::new(
                "damping",
                Range {
                    max: 1.0,
                    max_open: true,
                    ..Range::NON_NEGATIVE
                },
                "",
                "damping ratio zeta of the mode to cancel",
            ),
            &mut self.damping,
        )?;
        v.number(
            &Field::new(
                "vibration",
                Range::open(0.0, 1.0),
                "",
                "EI only: residual vibration V left at the design frequency",
            ),
            &mut self.vibration,
        )
    }

    fn check(&self, path: &Path) -> Result<()> {
        if self.method == ShaperMethod::Ei {
            // The middle impulse 1 - (1 + V/K)(1 + K^2)/(1 + K)^2 is positive while
            // V < 2 K^2/(1 + K^2): a heavily damped mode leaves room for little V.
            let k2 = self.decay().powi(2);
            let bound = 2.0 * k2 / (1.0 + k2);
            if self.vibration >= bound {
                return Err(path.key("vibration").error(
                    python_float(self.vibration),
                    format!(
                        "a number < {} (2K^2/(1 + K^2) at damping {}: above it the EI's \
                         middle impulse is not positive)",
                        python_float(bound),
                        python_float(self.damping)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// A train of impulses: amplitude `amplitudes[i]` at time `times[i]` [s] (the first at
/// 0); the amplitudes are positive and sum to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Impulses {
    pub times: Vec<f64>,
    pub amplitudes: Vec<f64>,
}

impl ShaperConfig {
    /// K = exp(-zeta pi/sqrt(1 - zeta^2)): how much the mode decays over half a period.
    fn decay(&self) -> f64 {
        let root = (1.0 - self.damping * self.damping).sqrt();
        (-self.damping * std::f64::consts::PI / root).exp()
    }

    /// The shaper's impulses, at multiples of half the damped period
    /// T_d = 2 pi/(omega_n sqrt(1 - zeta^2)), with K = exp(-zeta pi/sqrt(1 - zeta^2)) the
    /// mode's decay over half a period:
    /// - ZV: [1, K]/(1 + K) at [0, T_d/2];
    /// - ZVD: [1, 2K, K^2]/(1 + K)^2 at [0, T_d/2, T_d];
    /// - EI: A_1 = (1 + V/K)/(1 + K)^2, A_3 = K^2 A_1, A_2 = 1 - A_1 - A_3 at
    ///   [0, T_d/2, T_d]: the first and last impulse equal once the mode's decay is
    ///   counted, and exactly V left at the design frequency (Singhose's
    ///   [(1+V)/4, (1-V)/2, (1+V)/4] when zeta = 0).
    ///
    /// ZV and ZVD cancel the damped mode exactly.
    pub fn impulses(&self) -> Impulses {
        let root = (1.0 - self.damping * self.damping).sqrt();
        let half_period = std::f64::consts::PI / (self.frequency * root);
        let k = self.decay();
        let amplitudes = match self.method {
            ShaperMethod::Zv => vec![1.0 / (1.0 + k), k / (1.0 + k)],
            ShaperMethod::Zvd => {
                let total = (1.0 + k) * (1.0 + k);
                vec![1.0 / total, 2.0 * k / total, k * k / total]
            }
            ShaperMethod::Ei => {
                let first = (1.0 + self.vibration / k) / ((1.0 + k) * (1.0 + k));
                let last = k * k * first;
                vec![first, 1.0 - first - last, last]
            }
        };
        Impulses {
            times: (0..amplitudes.len())
                .map(|i| i as f64 * half_period)
                .collect(),
            amplitudes,
        }
    }
}

/// A reference convolved with a shaper's impulses: position, its derivatives and the
/// heading are the impulse-weighted sums of the base reference at the delayed times.
/// Before the base starts and once the last delayed copy has ended, the base itself is
/// returned (exactly its first and last point).
#[derive(Debug)]
pub struct Shaped<R> {
    base: R,
    impulses: Impulses,
    /// When the base reference starts and ends [s].
    start: f64,
    end: f64,
}

impl<R: Reference> Shaped<R> {
    pub fn new(base: R, impulses: Impulses, start: f64, end: f64) -> Self {
        Shaped {
            base,
            impulses,
            start,
            end,
        }
    }
}

impl<R: Reference> Reference for Shaped<R> {
    fn sample(&self, t: f64) -> ReferenceSample {
        let last = *self.impulses.times.last().unwrap_or(&0.0);
        if t <= self.start || t >= self.end + last {
            return self.base.sample(t);
        }
        let mut out = ReferenceSample::at_rest(Default::default(), Default::default(), 0.0);
        for (&delay, &a) in self.impulses.times.iter().zip(&self.impulses.amplitudes) {
            let s = self.base.sample(t - delay);
            out.position += s.position * a;
            out.velocity += s.velocity * a;
            out.acceleration += s.acceleration * a;
            out.jerk += s.jerk * a;
            out.snap += s.snap * a;
            out.yaw += s.yaw * a;
            out.yaw_rate += s.yaw_rate * a;
            out.yaw_acceleration += s.yaw_acceleration * a;
        }
        out.attitude = rotation_from_euler(0.0, 0.0, out.yaw);
        out
    }
}
