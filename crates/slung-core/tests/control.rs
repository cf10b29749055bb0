//! The robust and adaptive FT-MSSC in closed loop (docs/spec.md §5): allocation,
//! the chain formulas against an independent implementation, the paper's step for both
//! laws, swing suppression, finite-time character, robustness to a constant force,
//! adaptive-gain bounds, control rate vs integration step, the `paper` preset and the
//! six-channel design refused on fixed rotors. Runs go through the public `simulate` entry point.
//!
//! Measured values are printed (`cargo test -p slung-core --test control -- --nocapture`).

mod common;

use common::{column, max_abs_diff, state_at};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use slung_core::control::{
    evaluate_chains, AdaptiveConfig, AdaptiveTarget, Allocator, ChainGains, ChainInput,
    ChainOutput, ChainPowers, Mssc, MsscConfig, Structure,
};
use slung_core::plant::{ACT, RATE, VEL};
use slung_core::reference::{Reference as Tracked, ReferenceSpec, Waypoints};
use slung_core::schedule::Schedule;
use slung_core::sim::Outcome;
use slung_core::{simulate, Disturbance, PayloadParams, Plant, PlantParams, RunConfig, SlungError};
use slung_core::{ControllerSpec, InitialState, SimSettings};

// ---------------------------------------------------------------------------------------
// helpers

const TARGET: [f64; 3] = common::STEP_TARGET;

/// The paper's scenario 1 (`common::paper_step`) at the specification's default 1 ms /
/// 1 kHz for 20 s.
fn paper_step(config: MsscConfig) -> RunConfig {
    common::paper_step(ControllerSpec::Mssc(config), SimSettings::default())
}

fn hold_at(p: [f64; 3]) -> Waypoints {
    Waypoints {
        times: vec![0.0],
        positions: vec![p],
        attitudes: vec![],
    }
}

fn hold_ref(p: [f64; 3]) -> std::sync::Arc<dyn Tracked> {
    ReferenceSpec::Waypoints(hold_at(p))
        .build()
        .expect("waypoints build")
}

fn adaptive() -> MsscConfig {
    MsscConfig {
        adaptive: Some(AdaptiveConfig::default()),
        ..MsscConfig::default()
    }
}

fn run(config: RunConfig) -> Outcome {
    simulate(config).expect("a valid configuration")
}

/// First time after which |y - target| <= band for every later sample (the first sample
/// after the last one outside; no interpolation, so at most one log interval late).
/// None if the last sample is still outside.
fn settling_time(t: &[f64], y: &[f64], target: f64, band: f64) -> Option<f64> {
    match y.iter().rposition(|v| (v - target).abs() > band) {
        None => Some(t[0]),
        Some(k) if k + 1 < t.len() => Some(t[k + 1]),
        Some(_) => None,
    }
}

/// Largest |theta_x|, |theta_y| [deg] over samples with t in [from, to] (per-axis swing, as
/// `slung.metrics.swing_stats` defines it).
fn max_swing_deg(out: &Outcome, from: f64, to: f64) -> f64 {
    let t = column(out, "time", 0);
    let mut m: f64 = 0.0;
    for a in 0..2 {
        let s = column(out, "swing", a);
        for (ti, si) in t.iter().zip(&s) {
            if *ti >= from && *ti <= to {
                m = m.max(si.abs());
            }
        }
    }
    m.to_degrees()
}

/// What scenario 1 measures.
#[derive(Debug)]
struct StepMetrics {
    /// Settling time of x, y, z into 2 % of each axis' step [s].
    settle: [f64; 3],
    /// Time after which all three Euler angles stay within 0.5 deg of level [s].
    level: f64,
    peak_swing: f64,
    swing_after_10: f64,
    min_tension: f64,
}

fn step_metrics(out: &Outcome) -> StepMetrics {
    assert!(out.failure.is_none(), "run failed: {:?}", out.failure);
    let t = column(out, "time", 0);
    assert!(
        (t[t.len() - 1] - 20.0).abs() < 1e-9,
        "run did not reach 20 s"
    );
    let mut settle = [0.0; 3];
    for a in 0..3 {
        let y = column(out, "position", a);
        settle[a] = settling_time(&t, &y, TARGET[a], 0.02 * TARGET[a].abs())
            .unwrap_or_else(|| panic!("axis {a} never settles"));
    }
    let level = (0..3)
        .map(|a| {
            settling_time(&t, &column(out, "euler", a), 0.0, 0.5f64.to_radians())
                .unwrap_or(f64::INFINITY)
        })
        .fold(0.0, f64::max);
    StepMetrics {
        settle,
        level,
        peak_swing: max_swing_deg(out, 0.0, 20.0),
        swing_after_10: max_swing_deg(out, 10.0, 20.0),
        min_tension: out.min_tension,
    }
}

// ---------------------------------------------------------------------------------------
// 1. allocation

/// A hovering state with every actuator off trim and everything else a little off zero,
/// so that B has no special structure (tilted rotors, uneven speeds, tilted cable).
fn off_trim_state(plant: &Plant) -> Vec<f64> {
    let n = plant.n_rotors();
    let mut x = plant.hover_state(
        [0.02, -0.01, 0.015],
        [0.04, -0.03, 0.08],
        [0.05, -0.04],
        [0.1, -0.05],
    );
    x[VEL..VEL + 3].copy_from_slice(&[0.03, -0.02, 0.01]);
    x[RATE..RATE + 3].copy_from_slice(&[0.02, -0.01, 0.03]);
    for i in 0..n {
        let f = i as f64;
        x[ACT + i] = 0.05 * (1.3 * f + 0.4).sin();
        x[ACT + n + i] = -0.04 * (0.7 * f + 0.9).cos();
        x[ACT + 2 * n + i] = plant.hover_speed() * (1.0 + 0.02 * (f - 1.5));
    }
    x
}

/// B of `z3' = f + B U` built here from the wrench Jacobian (docs/spec.md §5): translation rows
/// `R dF_b/da / M_nom` with the cable-aware inverse mass, rotation rows `I^-1 dtau_b/da`.
fn input_matrix(
    plant: &Plant,
    x: &[f64],
    rotation: &Matrix3<f64>,
    cable: &Vector3<f64>,
) -> DMatrix<f64> {
    let n_act = plant.n_actuators();
    let mut columns = vec![[0.0; 6]; n_act];
    plant
        .rotors
        .wrench_jacobian(&x[ACT..ACT + n_act], &mut columns);
    let jac = DMatrix::from_fn(6, n_act, |r, j| columns[j][r]);
    let (big_m, total) = (plant.params.vehicle.mass, plant.total_mass());
    let rr = cable * cable.transpose();
    let inv_mass = (Matrix3::identity() - rr) / big_m + rr / total;
    let map = inv_mass * rotation;
    let inertia = plant.inertia();
    let mut b = DMatrix::zeros(6, n_act);
    for j in 0..n_act {
        let df = jac.fixed_view::<3, 1>(0, j).into_owned();
        let dt = map * df;
        for r in 0..3 {
            b[(r, j)] = dt[r];
            b[(r + 3, j)] = jac[(r + 3, j)] / inertia[r];
        }
    }
    b
}

/// Per-row residual of `B u = d` relative to the row's round-off scale `sum_j |B_rj u_j|`.
fn relative_residual(b: &DMatrix<f64>, u: &[f64], d: &Vector6<f64>) -> f64 {
    (0..6)
        .map(|r| {
            let (mut sum, mut scale) = (0.0_f64, 0.0_f64);
            for (j, uj) in u.iter().enumerate() {
                sum += b[(r, j)] * uj;
                scale += (b[(r, j)] * uj).abs();
            }
            (sum - d[r]).abs() / scale.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

#[test]
fn allocation_meets_the_demand_and_the_null_space_term_changes_nothing_of_bu() {
    let plant = Plant::new(PlantParams::default()).unwrap();
    let x = off_trim_state(&plant);
    let rates = plant.rates(&x, &Disturbance::default());
    let b = input_matrix(&plant, &x, &rates.rotation, &rates.cable);
    let n_act = plant.n_actuators();
    let weight = DVector::from_fn(n_act, |j, _| plant.actuator_rate_max(j).powi(2));
    let gram = &b * DMatrix::from_diagonal(&weight) * b.transpose();
    let sv = gram.singular_values();
    let cond = sv.max() / sv.min();
    println!("condition number of B W B^T: {cond:.2e}");
    assert!(cond < 1e6);

    // Through the controller: small errors, so no limit binds.
    let sample_with = |null_space_gain: f64| {
        let config = MsscConfig {
            null_space_gain,
            ..MsscConfig::default()
        };
        let mut m = Mssc::new(config, hold_ref([0.0; 3]), &plant).unwrap();
        m.sample(0.0, &x, &rates, &[], &plant, 1e-3).clone()
    };
    let s = sample_with(1.0);
    assert_eq!(s.allocation.scale, [1.0, 1.0, 1.0], "a limit is active");
    assert!(
        s.allocation.saturated.iter().all(|v| !v),
        "an actuator saturates"
    );
    let demand = Vector6::from_fn(|c, _| s.chains[c].w) - s.drift;
    let res = relative_residual(&b, &s.allocation.u, &demand);
    // Round-off: U comes from an L D L^T solve with B W B^T (condition number 7.7e4 here).
    // A backward-stable solve leaves a residual of a few eps of the row scale
    // sum_j |B_rj U_j| (measured 1e-15); 1e-10 is above even the forward-error bound
    // cond * eps = 1.7e-11. A wrong formula (B, f or the projector) gives O(1).
    println!("sample: max relative residual of B U = w - f: {res:.2e}");
    assert!(res < 1e-10, "B U - (w - f) relative residual {res:e}");

    let s0 = sample_with(0.0);
    let du: Vec<f64> = (0..n_act)
        .map(|j| s.allocation.u[j] - s0.allocation.u[j])
        .collect();
    let du_norm = du.iter().map(|v| v * v).sum::<f64>().sqrt();
    let bu = |u: &[f64]| &b * DVector::from_column_slice(u);
    let (bu1, bu0) = (bu(&s.allocation.u), bu(&s0.allocation.u));
    let scale = (0..6)
        .map(|r| (0..n_act).map(|j| (b[(r, j)] * du[j]).abs()).sum::<f64>())
        .collect::<Vec<_>>();
    println!(
        "null-space pull: |dU| = {du_norm:.3e}, B dU = {:.2e}",
        (&bu1 - &bu0).norm()
    );
    assert!(du_norm > 1e-3, "the pull did nothing: |dU| = {du_norm:e}");
    for r in 0..6 {
        assert!(
            (bu1[r] - bu0[r]).abs() <= 1e-10 * scale[r].max(f64::MIN_POSITIVE),
            "row {r}: the null-space term changed B U by {:e} (scale {:e})",
            bu1[r] - bu0[r],
            scale[r]
        );
    }

    // The allocator alone, with the same B, a pull in every direction and no limits.
    let mut alloc = Allocator::new(weight.iter().copied().collect());
    let demand = Vector6::new(0.4, -0.3, 0.2, 1.5, -2.0, 0.7);
    let pull: Vec<f64> = (0..n_act)
        .map(|j| {
            if j < 2 * plant.n_rotors() {
                0.3 * (j as f64 + 0.5).sin()
            } else {
                -50.0 * (j as f64).cos()
            }
        })
        .collect();
    let big = vec![1e12; n_act];
    let neg: Vec<f64> = big.iter().map(|v| -v).collect();
    let columns: Vec<[f64; 6]> = (0..n_act)
        .map(|j| std::array::from_fn(|r| b[(r, j)]))
        .collect();
    let demand_array: [f64; 6] = std::array::from_fn(|r| demand[r]);
    let with = alloc
        .allocate(&columns, &demand_array, &pull, &neg, &big)
        .clone();
    let without = alloc
        .allocate(&columns, &demand_array, &vec![0.0; n_act], &neg, &big)
        .clone();
    assert_eq!(with.scale, [1.0, 1.0, 1.0]);
    let r1 = relative_residual(&b, &with.u, &demand);
    let r0 = relative_residual(&b, &without.u, &demand);
    println!("allocator: relative residuals {r1:.2e} (pull), {r0:.2e} (none)");
    assert!(r1 < 1e-10 && r0 < 1e-10);
    let du: Vec<f64> = (0..n_act).map(|j| with.u[j] - without.u[j]).collect();
    assert!(du.iter().map(|v| v * v).sum::<f64>().sqrt() > 1.0);
    assert!(relative_residual(&b, &du, &Vector6::zeros()) < 1e-10);
}

// ---------------------------------------------------------------------------------------
// 2. chain formulas

/// A value of the spec's chain and the scale its round-off is relative to: the sum of the
/// magnitudes of the terms it adds up (the levels add terms of opposite sign, so a value
/// can be far smaller than its terms).
#[derive(Debug, Clone, Copy)]
struct Reference {
    value: f64,
    scale: f64,
}

/// docs/spec.md §5's pseudo-code, written out again with `f64::powf` and `signum`, each level fed
/// the previous level's output of the chain under test (`got`), so that every level is
/// compared with its own arithmetic only: s1, s2, s3, z2d, z3d, w.
#[allow(clippy::too_many_arguments)]
fn chain_by_the_spec(
    q: [f64; 3],
    gamma: f64,
    k: [f64; 3],
    nu: [f64; 3],
    d: f64,
    phi: f64,
    v_max: f64,
    a_max: f64,
    offset: f64,
    z: [f64; 3],
    got: &ChainOutput,
) -> [Reference; 6] {
    let sig = |x: f64, a: f64| x.signum() * x.abs().powf(a);
    let limit = |x: f64, m: f64| if x.abs() > m { m * x.signum() } else { x };
    let sum = |terms: &[f64]| Reference {
        value: terms.iter().sum(),
        scale: terms.iter().map(|t| t.abs()).sum(),
    };
    let limited = |r: Reference, m: f64| Reference {
        value: limit(r.value, m),
        scale: r.scale,
    };
    let finite = |level: usize| (1.0 + q[level]) * gamma - 1.0;
    let s1 = sig(z[0], 1.0 / q[0]);
    // Literally, unless s1 underflowed to 0 or a subnormal (|z1| ~ 1e-300): then only the
    // identities sig^(Q1)(s1) = z1 and sig^(e)(s1) = sig^(e/Q1)(z1) keep double precision.
    let (linear, finite_1) = if s1.abs() < f64::MIN_POSITIVE && z[0] != 0.0 {
        (z[0], sig(z[0], finite(0) / q[0]))
    } else {
        (sig(s1, q[0]), sig(s1, finite(0)))
    };
    let z2d = limited(sum(&[-k[0] * linear, -nu[0] * finite_1, offset]), v_max);
    let s2 = sum(&[sig(z[1], 1.0 / q[1]), -sig(got.z2d, 1.0 / q[1])]);
    let z3d = limited(
        sum(&[
            -k[1] * sig(got.s[1], q[1]),
            -nu[1] * sig(got.s[1], finite(1)),
        ]),
        a_max,
    );
    let s3 = sum(&[sig(z[2], 1.0 / q[2]), -sig(got.z3d, 1.0 / q[2])]);
    let s3_got = got.s[2];
    let w = sum(&[
        -k[2] * sig(s3_got, q[2]),
        -nu[2] * sig(s3_got, finite(2)),
        -d * (s3_got / phi).clamp(-1.0, 1.0),
    ]);
    let exact = |value: f64| Reference {
        value,
        scale: value.abs(),
    };
    [exact(s1), s2, s3, z2d, z3d, w]
}

/// splitmix64: a small deterministic generator (no dev-dependency needed).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// A signed value: exact zero, negative zero, +-1e-300 (its powers underflow), or
    /// log-uniform in [1e-12, 30] with either sign: values near zero, negative values and
    /// large ones all appear.
    fn error(&mut self) -> f64 {
        let sign = if self.unit() < 0.5 { -1.0 } else { 1.0 };
        match (self.unit() * 20.0) as u32 {
            0 => 0.0,
            1 => -0.0,
            2 => sign * 1e-300,
            _ => sign * 10f64.powf(self.range(-12.0, 1.5)),
        }
    }
}

/// Agreement to 1e-12 of the value's scale: a transcription of the same formula differs
/// only by the rounding of a few operations (~1e-16 each); a wrong exponent, sign, gain or
/// limit differs at O(1).
fn agree(got: f64, reference: Reference) -> bool {
    got == reference.value || (got - reference.value).abs() <= 1e-12 * reference.scale
}

#[test]
fn chain_matches_an_independent_implementation_of_the_spec() {
    let mut rng = Rng(0x5EED);
    let defaults = MsscConfig::default();
    let (mut clipped_v, mut clipped_a, mut cases) = (0, 0, 0);
    for case in 0..400 {
        // Gains: the defaults first, then random ones satisfying 0 < gamma < 1 and
        // (1 + Q_i) gamma > 1 (every exponent positive).
        let (q, gamma) = if case == 0 {
            (defaults.q, defaults.gamma)
        } else {
            loop {
                let q = [
                    rng.range(0.3, 0.99),
                    rng.range(0.3, 0.99),
                    rng.range(0.3, 0.99),
                ];
                let g = rng.range(0.55, 0.99);
                if q.iter().all(|qi| (1.0 + qi) * g > 1.0 + 1e-3) {
                    break (q, g);
                }
            }
        };
        let k = [
            rng.range(0.5, 10.0),
            rng.range(1.0, 20.0),
            rng.range(5.0, 80.0),
        ];
        let limited = case % 2 == 1;
        let (v_max, a_max) = if limited {
            (rng.range(0.05, 2.0), rng.range(0.05, 3.0))
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let d = if case % 3 == 0 {
            0.0
        } else {
            rng.range(0.0, 5.0)
        };
        let phi = rng.range(0.01, 1.0);
        let gains = ChainGains {
            q,
            gamma,
            k,
            switching_gain: d,
            boundary_layer: phi,
            z2d_max: v_max,
            z3d_max: a_max,
        };
        for _ in 0..100 {
            let nu = if rng.unit() < 0.2 {
                [0.0; 3]
            } else {
                [
                    rng.range(0.0, 3.0),
                    rng.range(0.0, 3.0),
                    rng.range(0.0, 3.0),
                ]
            };
            let offset = if rng.unit() < 0.5 {
                0.0
            } else {
                rng.range(-2.0, 2.0)
            };
            let z = [rng.error(), rng.error(), rng.error()];
            let got = gains.evaluate(z, nu, offset, d);
            let spec = chain_by_the_spec(q, gamma, k, nu, d, phi, v_max, a_max, offset, z, &got);
            let [s1, s2, s3, z2d, z3d, w] = spec;
            let ok = agree(got.s[0], s1)
                && agree(got.s[1], s2)
                && agree(got.s[2], s3)
                && agree(got.z2d, z2d)
                && agree(got.z3d, z3d)
                && agree(got.w, w);
            assert!(
                ok,
                "z = {z:?}, nu = {nu:?}, offset = {offset}, gains = {gains:?}:\n \
                 got {got:?}\n spec (s1, s2, s3, z2d, z3d, w) = {spec:?}"
            );
            cases += 1;
            clipped_v += usize::from(limited && z2d.value.abs() == v_max);
            clipped_a += usize::from(limited && z3d.value.abs() == a_max);
        }
    }
    println!("chain: {cases} cases, z2d limited in {clipped_v}, z3d limited in {clipped_a}");
    // Both limits must have been exercised, and left unexercised in many cases too.
    assert!(
        clipped_v > 2000 && clipped_v < 18000,
        "z2d limited {clipped_v} times"
    );
    assert!(
        clipped_a > 2000 && clipped_a < 18000,
        "z3d limited {clipped_a} times"
    );
}

/// Gains satisfying 0 < γ < 1 and (1 + Q_i) γ > 1, limits sometimes infinite.
fn random_chain_gains(rng: &mut Rng) -> ChainGains {
    ChainGains {
        q: [
            rng.range(0.5, 0.99),
            rng.range(0.5, 0.99),
            rng.range(0.5, 0.99),
        ],
        gamma: rng.range(0.8, 0.99),
        k: [
            rng.range(0.5, 10.0),
            rng.range(1.0, 20.0),
            rng.range(5.0, 80.0),
        ],
        switching_gain: rng.range(0.0, 3.0),
        boundary_layer: rng.range(0.01, 0.1),
        z2d_max: rng.range(0.05, 2.0),
        z3d_max: if rng.unit() < 0.5 {
            f64::INFINITY
        } else {
            rng.range(0.05, 3.0)
        },
    }
}

/// The six channels evaluated together, level by level (as a control sample does), give
/// each channel's `evaluate` bit for bit, with different gains, limits and inputs per
/// channel and the commanded rate left out on request.
#[test]
fn chains_evaluated_together_equal_each_alone() {
    let mut rng = Rng(0xC4A1);
    for _ in 0..2000 {
        let gains: [ChainGains; 6] = std::array::from_fn(|_| random_chain_gains(&mut rng));
        let inputs: [ChainInput; 6] = std::array::from_fn(|_| ChainInput {
            z: [rng.error(), rng.error(), rng.error()],
            nu: [
                rng.range(0.0, 1.0),
                rng.range(0.0, 1.0),
                rng.range(0.0, 1.0),
            ],
            z2d_offset: rng.range(-1.0, 1.0),
            switching_gain: rng.range(0.0, 3.0),
        });
        let refs: [&ChainGains; 6] = std::array::from_fn(|c| &gains[c]);
        let powers = ChainPowers::new(refs);
        let together = evaluate_chains(refs, &powers, &inputs, true);
        let without_w = evaluate_chains(refs, &powers, &inputs, false);
        for c in 0..6 {
            let i = &inputs[c];
            let alone = gains[c].evaluate(i.z, i.nu, i.z2d_offset, i.switching_gain);
            let bits = |o: &slung_core::control::ChainOutput| {
                [o.s[0], o.s[1], o.s[2], o.z2d, o.z3d, o.w].map(f64::to_bits)
            };
            assert_eq!(bits(&together[c]), bits(&alone), "channel {c}: {i:?}");
            assert_eq!(bits(&without_w[c])[..5], bits(&alone)[..5]);
            assert!(without_w[c].w.is_nan());
        }
    }
}

/// The adaptive law's driving terms are |s_i|^((1+Q_i)γ) (paper eq 60) of each channel's
/// own sliding variables, with each channel's own powers: libm's to 4 ulp.
#[test]
fn adaptation_drives_are_the_laws_powers() {
    let mut rng = Rng(0xD41E);
    let gains: [ChainGains; 6] = std::array::from_fn(|_| random_chain_gains(&mut rng));
    let refs: [&ChainGains; 6] = std::array::from_fn(|c| &gains[c]);
    let powers = ChainPowers::new(refs);
    for _ in 0..1000 {
        let chains: [ChainOutput; 6] = std::array::from_fn(|_| ChainOutput {
            s: [rng.error(), rng.error(), rng.error()],
            ..ChainOutput::default()
        });
        let drives = powers.adaptation_drives(&chains);
        for (c, (chain, g)) in chains.iter().zip(&gains).enumerate() {
            for (level, &got) in drives[c].iter().enumerate() {
                let expected = chain.s[level].abs().powf((1.0 + g.q[level]) * g.gamma);
                assert!(
                    got == expected || (got - expected).abs() <= 4.0 * f64::EPSILON * expected,
                    "channel {c} level {level}: {got} vs {expected}"
                );
            }
        }
    }
}

/// The adaptive law's first RK4 stage reuses the control sample's chains: the gains' rates
/// from them equal those the law computes afresh at that state.
#[test]
fn adaptive_rates_from_the_sample_equal_the_direct_ones() {
    let plant = Plant::new(PlantParams::default()).unwrap();
    let x = off_trim_state(&plant);
    let rates = plant.rates(&x, &Disturbance::default());
    let mut m = Mssc::new(adaptive(), hold_ref(TARGET), &plant).unwrap();
    let mut rng = Rng(42);
    let states: Vec<f64> = (0..m.n_states()).map(|_| rng.range(0.0, 0.4)).collect();
    for t in [0.0, 0.5, 3.0] {
        // As in a run: the sample (which also sets the hold the law's cap gate uses) first.
        let chains = m.sample(t, &x, &rates, &states, &plant, 1e-3).chains;
        let mut direct = vec![0.0; m.n_states()];
        m.state_derivative(t, &x, &rates, &states, &mut direct);
        let mut reused = vec![0.0; m.n_states()];
        m.adaptation_rates(&chains, &states, &mut reused);
        assert_eq!(reused, direct, "t = {t}");
        assert!(direct.iter().any(|v| *v != 0.0));
    }
}

/// What the log holds under "reference", "sliding", "z2d", "z3d" and "w" is what the chain
/// of docs/spec.md §5 gives at the logged state: the state is rebuilt from the log and
/// the errors and the chain are evaluated again, independently of the controller code.
#[test]
fn logged_controller_signals_match_an_independent_evaluation_at_the_logged_state() {
    let config = MsscConfig::default();
    let mut cfg = paper_step(config.clone());
    cfg.settings.duration = 2.0;
    let out = run(cfg.clone());
    let plant = Plant::new(cfg.plant.clone()).unwrap();
    let l = plant.params.payload.length;
    let width = |name: &str| out.log.field(name).unwrap().width();
    assert_eq!(
        (width("sliding"), width("z2d"), width("reference")),
        (18, 6, 3)
    );
    let (mut compared, mut moving) = (0, 0);
    for k in (0..out.log.len()).step_by(97) {
        let x = state_at(&plant, &out, k);
        let rates = plant.rates(&x, &Disturbance::default());
        assert_eq!(common::row(&out, "reference", k), &TARGET[..], "sample {k}");
        let attitude_error = slung_core::math::log_so3(&rates.rotation);
        let offset = rates.cable * (config.swing_gain * l);
        for c in 0..6 {
            let (z, z2d_offset, v_max, a_max) = if c < 3 {
                let e = [x[c] - TARGET[c], x[VEL + c], rates.accel[c]];
                let off = if c < 2 { offset[c] } else { 0.0 };
                (e, off, config.v_max, config.a_max)
            } else {
                let a = c - 3;
                let e = [attitude_error[a], x[RATE + a], rates.ang_accel[a]];
                (e, 0.0, f64::INFINITY, f64::INFINITY)
            };
            let logged = |name: &str, i: usize| common::row(&out, name, k)[i];
            let got = ChainOutput {
                s: [
                    logged("sliding", 3 * c),
                    logged("sliding", 3 * c + 1),
                    logged("sliding", 3 * c + 2),
                ],
                z2d: logged("z2d", c),
                z3d: logged("z3d", c),
                w: logged("w", c),
            };
            let expected = chain_by_the_spec(
                config.q,
                config.gamma,
                config.k,
                config.nu,
                config.switching_gain,
                config.boundary_layer,
                v_max,
                a_max,
                z2d_offset,
                z,
                &got,
            );
            let values = [got.s[0], got.s[1], got.s[2], got.z2d, got.z3d, got.w];
            for (i, (v, e)) in values.iter().zip(expected).enumerate() {
                // The rebuilt attitude differs from the logged run's by the round-trip
                // through Euler angles (~1e-16): agreement to 1e-7 of each term's scale.
                let close = (v - e.value).abs() <= 1e-7 * e.scale.max(1e-9);
                assert!(
                    close,
                    "sample {k}, channel {c}, value {i}: {v} logged, {} evaluated",
                    e.value
                );
            }
            moving += usize::from(got.w.abs() > 1e-3);
            compared += 1;
        }
    }
    assert!(
        compared >= 100 && moving > 20,
        "{compared} channels compared, {moving} moving"
    );
}

// ---------------------------------------------------------------------------------------
// 3. the paper's step, robust and adaptive

#[test]
fn robust_step_settles_levels_and_suppresses_swing() {
    let out = run(paper_step(MsscConfig::default()));
    let m = step_metrics(&out);
    println!("robust step: {m:?}");
    // The closed-loop bars the project set itself (docs/control.md §6).
    for (a, t) in m.settle.iter().enumerate() {
        assert!(*t <= 6.0, "axis {a} settles at {t} s");
    }
    assert!(
        m.level <= 3.0,
        "attitude within 0.5 deg of level only at {} s",
        m.level
    );
    assert!(m.peak_swing <= 16.0, "peak swing {} deg", m.peak_swing);
    assert!(
        m.swing_after_10 <= 0.5,
        "swing after 10 s {} deg",
        m.swing_after_10
    );
    assert!(m.min_tension > 0.0 && out.slack_time.is_none());
}

#[test]
fn adaptive_step_meets_its_own_measured_bounds() {
    let out = run(paper_step(adaptive()));
    let m = step_metrics(&out);
    println!("adaptive step: {m:?}");
    // Honest bounds, a small margin above what the adaptive law (spec form, rho = 1,
    // cap 0.5, no leakage) achieves: measured settle = (5.69, 3.72, 1.82) s, level at
    // 1.41 s, peak swing 14.4 deg, swing after 10 s 0.32 deg, min tension 8.53 N.
    // It is no better than the robust law (4.70, 3.70, 1.94 s; 13.6 deg; 0.15 deg): the
    // gains run to their cap during the transient and the stiffer outer loop leaves a
    // little more swing (docs/spec.md §5: larger nu, more swing). With cap 10 it is far worse
    // (7.5, 15.4, 1.8 s; 34 deg; 22 deg), see docs/control.md.
    for (a, (t, bound)) in m.settle.iter().zip([6.0, 4.0, 2.0]).enumerate() {
        assert!(*t <= bound, "axis {a} settles at {t} s");
    }
    assert!(m.level <= 1.6, "level only at {} s", m.level);
    assert!(m.peak_swing <= 15.0, "peak swing {} deg", m.peak_swing);
    assert!(
        m.swing_after_10 <= 0.4,
        "swing after 10 s {} deg",
        m.swing_after_10
    );
    assert!(m.min_tension > 8.0 && out.slack_time.is_none());
}

// ---------------------------------------------------------------------------------------
// 4. swing suppression

#[test]
fn swing_feedback_cuts_the_residual_swing_after_arrival() {
    let with = run(paper_step(MsscConfig::default()));
    let without = run(paper_step(MsscConfig {
        swing_gain: 0.0,
        ..MsscConfig::default()
    }));
    assert!(with.failure.is_none() && without.failure.is_none());
    let (r2, r0) = (
        max_swing_deg(&with, 8.0, 20.0),
        max_swing_deg(&without, 8.0, 20.0),
    );
    println!(
        "residual swing over [8, 20] s: k_s = 2: {r2:.4} deg, k_s = 0: {r0:.4} deg, ratio {:.4}",
        r2 / r0
    );
    assert!(r2 <= 0.2 * r0, "k_s = 2 leaves {r2} deg, k_s = 0 {r0} deg");
}

/// Hover at the origin with the payload released from 10 deg (theta_x): the decay rate of
/// the swing envelope, from its peaks over [0, 4] s and [16, 20] s.
fn swing_decay_rate(swing_gain: f64) -> (f64, f64, f64) {
    let out = run(RunConfig {
        plant: PlantParams::default(),
        settings: SimSettings::default(),
        initial: InitialState {
            swing: [10f64.to_radians(), 0.0],
            ..InitialState::default()
        },
        disturbance: Default::default(),
        wind: Default::default(),
        reference: Some(ReferenceSpec::Waypoints(hold_at([0.0; 3]))),
        controller: ControllerSpec::Mssc(MsscConfig {
            swing_gain,
            ..MsscConfig::default()
        }),
    });
    assert!(out.failure.is_none());
    let a1 = max_swing_deg(&out, 0.0, 4.0);
    let a2 = max_swing_deg(&out, 16.0, 20.0);
    ((a1 / a2).ln() / 16.0, a1, a2)
}

#[test]
fn swing_feedback_damps_much_faster_than_the_pendulum_alone() {
    let p = PayloadParams::default();
    // A pendulum on a fixed pivot decays at c / (2 m l^2) [1/s].
    let natural = p.damping / (2.0 * p.mass * p.length * p.length);
    let (r0, a0, b0) = swing_decay_rate(0.0);
    let (r2, a2, b2) = swing_decay_rate(2.0);
    println!(
        "swing decay from 10 deg: natural c/(2 m l^2) = {natural:.4}/s; k_s = 0: {r0:.4}/s \
         ({a0:.3} -> {b0:.3} deg); k_s = 2: {r2:.4}/s ({a2:.3} -> {b2:.2e} deg)"
    );
    // Without feedback the position loop holds the pivot and the swing decays at the
    // pendulum's own rate: measured 0.0466/s against 0.05/s (the moving pivot of the real
    // vehicle shifts it a little; 20 % allowed).
    assert!(
        (r0 - natural).abs() <= 0.2 * natural,
        "k_s = 0 decays at {r0}/s"
    );
    // With k_s = 2 the rate is 0.556/s measured over [0, 4] -> [16, 20] s (a lower bound:
    // the envelope is near its ~1e-3 deg floor by then): over ten times the pendulum's.
    assert!(r2 >= 8.0 * natural, "k_s = 2 decays at only {r2}/s");
}

// ---------------------------------------------------------------------------------------
// 5. finite-time character

/// A 5 cm step in z from a level hover with the payload hanging still, 10 s.
fn small_z_step(nu: f64) -> Outcome {
    run(RunConfig {
        plant: PlantParams::default(),
        settings: SimSettings {
            duration: 10.0,
            ..SimSettings::default()
        },
        initial: InitialState::default(),
        disturbance: Default::default(),
        wind: Default::default(),
        reference: Some(ReferenceSpec::Waypoints(hold_at([0.0, 0.0, 0.05]))),
        controller: ControllerSpec::Mssc(MsscConfig {
            nu: [nu; 3],
            ..MsscConfig::default()
        }),
    })
}

/// Time after which |e| stays below `level` (the first sample after the last one above).
fn last_above(t: &[f64], e: &[f64], level: f64) -> f64 {
    match e.iter().rposition(|v| v.abs() >= level) {
        None => t[0],
        Some(k) if k + 1 < t.len() => t[k + 1],
        Some(_) => f64::INFINITY,
    }
}

struct FiniteTime {
    reach: f64,
    far_slope: f64,
    near_slope: f64,
    tail: f64,
}

fn finite_time_metrics(nu: f64) -> FiniteTime {
    let out = small_z_step(nu);
    assert!(out.failure.is_none());
    let t = column(&out, "time", 0);
    // No active limit anywhere: no actuator saturates, the allocation is never scaled, and
    // the z channel's virtual controls stay inside v_max, a_max.
    let sat = &out.log.field("saturated").unwrap().data;
    assert!(
        sat.iter().all(|s| *s == 0.0),
        "nu = {nu}: an actuator saturated"
    );
    let scale = &out.log.field("allocation_scale").unwrap().data;
    assert!(
        scale.iter().all(|s| *s == 1.0),
        "nu = {nu}: allocation scaled"
    );
    let c = MsscConfig::default();
    assert!(column(&out, "z2d", 2).iter().all(|v| v.abs() < c.v_max));
    assert!(column(&out, "z3d", 2).iter().all(|v| v.abs() < c.a_max));
    // The payload hangs straight below: a vertical step does not excite it (round-off
    // seeds ~1e-6 deg with nu = 0.5; its effect on z, l theta^2 / 2 ~ 1e-16 m, is nil).
    let sw = max_swing_deg(&out, 0.0, 10.0);
    assert!(sw < 1e-4, "swing {sw:e} deg");
    let e: Vec<f64> = column(&out, "position", 2)
        .iter()
        .map(|z| z - 0.05)
        .collect();
    // d ln|e|/dt on the envelope (the time after which |e| stays below a level), over
    // half a decade far from zero (1.6 cm -> 5 mm) and half a decade nearer (0.5 -> 0.16 mm).
    let level = |i: i32| 0.05 * 10f64.powf(-0.25 * i as f64);
    let slope = |i: i32, j: i32| {
        (level(i) / level(j)).ln() / (last_above(&t, &e, level(j)) - last_above(&t, &e, level(i)))
    };
    let tail = t
        .iter()
        .zip(&e)
        .filter(|(ti, _)| **ti >= 8.0)
        .fold(0.0f64, |m, (_, v)| m.max(v.abs()));
    FiniteTime {
        reach: last_above(&t, &e, 1e-6),
        far_slope: slope(2, 4),
        near_slope: slope(8, 10),
        tail,
    }
}

#[test]
fn finite_time_terms_reach_zero_sooner_and_steepen_near_it() {
    // The z channel: vertical motion leaves the hanging payload still and the cable-aware
    // M_nom is then exactly M + m, so the channel is the chain of docs/spec.md §5 on a clean
    // triple integrator (drag aside) with no payload coupling to mask it.
    let lin = finite_time_metrics(0.0);
    // The linear law (nu = 0) converges exponentially: its slope settles to a constant,
    // measured 2.78/s far and 3.05/s near (the far window still holds the transient).
    assert!(
        lin.near_slope <= 1.2 * lin.far_slope,
        "linear law: {} -> {}/s",
        lin.far_slope,
        lin.near_slope
    );
    let mut tail = 0.0;
    for nu in [0.1, 0.5] {
        let ft = finite_time_metrics(nu);
        tail = ft.tail;
        println!(
            "nu = {nu}: |e| < 1e-6 from {:.3} s (linear law: {:.3} s); d ln|e|/dt far {:.2}/s, \
             near {:.2}/s (linear: {:.2}, {:.2}); max |e| over [8, 10] s {:.1e} m (linear {:.1e})",
            ft.reach,
            lin.reach,
            ft.far_slope,
            ft.near_slope,
            lin.far_slope,
            lin.near_slope,
            ft.tail,
            lin.tail
        );
        // Measured: 1e-6 reached at 2.99 s (nu = 0.1) and 2.47 s (nu = 0.5) against 3.82 s
        // for the linear law; slope far -> near 3.40 -> 6.26/s and 6.06 -> 9.51/s.
        assert!(
            ft.reach <= 0.9 * lin.reach,
            "nu = {nu}: 1e-6 only at {} s",
            ft.reach
        );
        assert!(
            ft.near_slope >= 1.4 * ft.far_slope,
            "nu = {nu}: slope {} -> {}/s does not steepen",
            ft.far_slope,
            ft.near_slope
        );
        assert!(ft.near_slope > lin.near_slope);
    }
    // Not finite time in the strict sense: below ~1e-4 m the approach turns oscillatory
    // and, with nu = 0.5, ends in a ~5 Hz limit cycle of ~2e-8 m (max |e| over [8, 10] s).
    // The same cycle appears in the bare chain on an exact triple integrator, at 1e-3 and
    // at 1e-4 s steps alike (and 3.4e-6 m with nu = 2): a property of the law with these
    // exponents, not of sampling or of the plant. Checked: the plant's residual is the
    // bare chain's, within a factor 2.
    for dt in [1e-3, 1e-4] {
        let bare = bare_chain_tail(0.5, dt);
        println!("bare chain, nu = 0.5, step {dt} s: max |e| over [8, 10] s {bare:.2e} m");
        assert!(tail <= 2.0 * bare && bare <= 2.0 * tail);
    }
}

/// The z chain alone on an exact triple integrator z1' = z2, z2' = z3, z3' = w (w held
/// over each step, as the 1 kHz hold does): max |z1| over [8, 10] s after a -5 cm error.
fn bare_chain_tail(nu: f64, dt: f64) -> f64 {
    let c = MsscConfig::default();
    let gains = ChainGains {
        q: c.q,
        gamma: c.gamma,
        k: c.k,
        switching_gain: c.switching_gain,
        boundary_layer: c.boundary_layer,
        z2d_max: c.v_max,
        z3d_max: c.a_max,
    };
    let mut z = [-0.05, 0.0, 0.0];
    let mut tail: f64 = 0.0;
    let steps = (10.0 / dt).round() as usize;
    for k in 1..=steps {
        let w = gains.evaluate(z, [nu; 3], 0.0, c.switching_gain).w;
        z = [
            z[0] + z[1] * dt + z[2] * dt * dt / 2.0 + w * dt * dt * dt / 6.0,
            z[1] + z[2] * dt + w * dt * dt / 2.0,
            z[2] + w * dt,
        ];
        if k as f64 * dt >= 8.0 {
            tail = tail.max(z[0].abs());
        }
    }
    tail
}

// ---------------------------------------------------------------------------------------
// 6. robustness to a constant force

#[test]
fn position_settles_under_a_constant_force_on_the_vehicle() {
    let force = vec![3.0, 2.0, 0.0];
    // (a) on from t = 0 during the paper's step;
    let mut cfg = paper_step(MsscConfig::default());
    cfg.disturbance.force = Schedule::constant(force.clone());
    let out = run(cfg);
    let m = step_metrics(&out);
    println!("3 N x, 2 N y from t = 0: {m:?}");
    // The step's own bars hold (measured settle 4.70, 3.69, 1.95 s; swing after 10 s
    // 0.149 deg): z3 is the vehicle's measured acceleration, so a constant force only
    // enters z3' at its onset, an impulse the chain rejects like an initial error.
    for a in 0..3 {
        assert!(m.settle[a] <= 6.0, "axis {a} settles at {} s", m.settle[a]);
    }
    assert!(m.swing_after_10 <= 0.5 && m.min_tension > 0.0);
    // (b) switched on at 10 s, after arrival.
    let mut cfg = paper_step(MsscConfig::default());
    cfg.disturbance.force = Schedule {
        times: vec![10.0],
        values: vec![force],
    };
    let out = run(cfg);
    assert!(out.failure.is_none());
    let t = column(&out, "time", 0);
    let mut dev = [0.0f64; 3];
    let mut fin = [0.0f64; 3];
    for a in 0..3 {
        let y = column(&out, "position", a);
        for (ti, yi) in t.iter().zip(&y) {
            if *ti >= 10.0 {
                dev[a] = dev[a].max((yi - TARGET[a]).abs());
            }
        }
        fin[a] = (y[y.len() - 1] - TARGET[a]).abs();
    }
    println!(
        "3 N x, 2 N y from t = 10 s: max deviation after onset {:.2e}, {:.2e}, {:.2e} m; \
         at 20 s {:.2e}, {:.2e}, {:.2e} m; swing after 12 s {:.3} deg",
        dev[0],
        dev[1],
        dev[2],
        fin[0],
        fin[1],
        fin[2],
        max_swing_deg(&out, 12.0, 20.0)
    );
    // Measured: at most 1.55 mm off after the onset, 12 um at 20 s. Bounds: 5 mm (a
    // twelfth of the x band of the step) and 0.1 mm (settled, no steady-state error).
    for a in 0..3 {
        assert!(dev[a] <= 5e-3, "axis {a} pushed {} m off", dev[a]);
        assert!(fin[a] <= 1e-4, "axis {a} still {} m off at 20 s", fin[a]);
    }
}

/// docs/spec.md §5: with limits binding, attitude has priority. A large late force pulse (0.3 s of
/// M x 10 m/s^2 on every axis at t = 12 s) drives every tilt to its limit; the actuators
/// at a limit are left out, the rotor speeds serve the part of the demand they can reach
/// (all of the rotational part), and the attitude holds (measured: rotational scale 1
/// throughout, 0.016 deg;
/// the specification's prototype without priority lost 41 deg; with a single scale over all actuators
/// the rotational scale fell to 0 for ~0.2 s).
#[test]
fn attitude_keeps_priority_under_a_large_late_pulse() {
    let mut cfg = paper_step(MsscConfig::default());
    let force = 10.0 * cfg.plant.vehicle.mass;
    cfg.disturbance.force = Schedule {
        times: vec![12.0, 12.3],
        values: vec![vec![force; 3], vec![0.0; 3]],
    };
    let out = run(cfg);
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let t = column(&out, "time", 0);
    let in_window: Vec<usize> = (0..t.len())
        .filter(|&k| t[k] > 11.9 && t[k] < 14.0)
        .collect();
    let tilts_at_limit = (0..8).any(|j| {
        in_window
            .iter()
            .any(|&k| column(&out, "actuators", j)[k].abs() > 30f64.to_radians() - 1e-3)
    });
    assert!(
        tilts_at_limit,
        "the pulse should drive tilts to their limit"
    );
    let rot_scale = column(&out, "allocation_scale", 0);
    let worst_scale = in_window.iter().map(|&k| rot_scale[k]).fold(1.0, f64::min);
    let worst_attitude = (0..3)
        .map(|a| {
            let e = column(&out, "euler", a);
            in_window.iter().map(|&k| e[k].abs()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
        .to_degrees();
    println!("late pulse: worst rotational scale {worst_scale}, attitude {worst_attitude} deg");
    assert!(
        worst_scale > 0.99,
        "rotational demand scaled to {worst_scale}"
    );
    assert!(
        worst_attitude < 0.1,
        "attitude off level by {worst_attitude} deg"
    );
}

// ---------------------------------------------------------------------------------------
// 7. adaptive gains

fn check_adaptive_gains(out: &Outcome, field: &str, width: usize, cap: f64) -> (f64, usize) {
    let f = out.log.field(field).unwrap();
    assert_eq!(f.width(), width);
    let rows = f.data.len() / width;
    let mut top: f64 = 0.0;
    let mut at_cap = 0;
    for i in 0..width {
        let mut prev = 0.0;
        for k in 0..rows {
            let v = f.data[k * width + i];
            assert!(
                v >= 0.0 && v <= cap,
                "{field}[{i}] = {v} at sample {k} (cap {cap})"
            );
            assert!(
                v >= prev,
                "{field}[{i}] fell from {prev} to {v} at sample {k}"
            );
            prev = v;
        }
        top = top.max(prev);
        at_cap += usize::from(prev >= cap * (1.0 - 1e-6));
    }
    (top, at_cap)
}

#[test]
fn adaptive_gains_are_bounded_and_non_decreasing_without_leakage() {
    let out = run(paper_step(adaptive()));
    assert!(out.failure.is_none());
    let cap = AdaptiveConfig::default().cap;
    let (top, at_cap) = check_adaptive_gains(&out, "adaptive_gain", 18, cap);
    println!("default adaptive: largest gain {top}, {at_cap} of 18 at the cap {cap}");
    // lambda_x,1 reaches its cap within ~1 s: the cap itself is exercised.
    assert!(at_cap >= 1);
    // Every target, with caps small enough that several gains reach them.
    let small = AdaptiveConfig {
        target: AdaptiveTarget::Both,
        cap: 0.5,
        switching_cap: 0.5,
        ..AdaptiveConfig::default()
    };
    let out = run(paper_step(MsscConfig {
        adaptive: Some(small),
        ..MsscConfig::default()
    }));
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let (top1, cap1) = check_adaptive_gains(&out, "adaptive_gain", 18, 0.5);
    let (top2, cap2) = check_adaptive_gains(&out, "adaptive_switching_gain", 6, 0.5);
    println!(
        "both targets, caps 0.5: lambda max {top1} ({cap1} of 18 at cap), \
         D-hat max {top2} ({cap2} of 6 at cap)"
    );
    assert!(cap1 >= 3 && cap2 >= 3);
}

// ---------------------------------------------------------------------------------------
// 8. control rate vs integration step

#[test]
fn control_at_1_khz_is_close_to_control_at_every_finer_step() {
    let coarse = run(paper_step(MsscConfig::default()));
    let mut fine = paper_step(MsscConfig::default());
    fine.settings.dt = 2.5e-4;
    fine.settings.control_period = 2.5e-4;
    fine.settings.log_every = 4;
    let fine = run(fine);
    assert!(coarse.failure.is_none() && fine.failure.is_none());
    let (tc, tf) = (column(&coarse, "time", 0), column(&fine, "time", 0));
    assert!(max_abs_diff(&tc, &tf) < 1e-9);
    let dp = (0..3)
        .map(|a| {
            max_abs_diff(
                &column(&coarse, "position", a),
                &column(&fine, "position", a),
            )
        })
        .fold(0.0, f64::max);
    let ds = (0..2)
        .map(|a| max_abs_diff(&column(&coarse, "swing", a), &column(&fine, "swing", a)))
        .fold(0.0, f64::max)
        .to_degrees();
    let de = (0..3)
        .map(|a| max_abs_diff(&column(&coarse, "euler", a), &column(&fine, "euler", a)))
        .fold(0.0, f64::max)
        .to_degrees();
    println!(
        "1 kHz vs 4 kHz control: max |dp| {dp:.3e} m, max |dtheta| {ds:.3e} deg, \
         max |deuler| {de:.3e} deg"
    );
    // Measured 0.42 mm, 0.021 deg and 0.0097 deg over the whole 20 s (the 1 kHz hold adds
    // ~0.4 ms of delay). Bounds: 1 mm in position (1/60 of the x band), 0.05 deg of swing
    // and 0.02 deg of attitude.
    assert!(dp <= 1e-3, "position differs by {dp} m");
    assert!(ds <= 0.05, "swing differs by {ds} deg");
    assert!(de <= 0.02, "attitude differs by {de} deg");
}

// ---------------------------------------------------------------------------------------
// 9. the paper preset

/// `slung.control.paper_controller()`: Table 1 (Q = 6/10, 15/19, 9/13, gamma = 1.5),
/// k = 2, 6, 50 (paper §3), none of the specification's additions (no virtual-control limits, which the
/// validation wants finite, hence 1e6; no swing feedback), accepted despite the theorem.
fn paper_preset() -> MsscConfig {
    MsscConfig {
        q: [6.0 / 10.0, 15.0 / 19.0, 9.0 / 13.0],
        gamma: 1.5,
        k: [2.0, 6.0, 50.0],
        v_max: 1e6,
        a_max: 1e6,
        swing_gain: 0.0,
        allow_unproven: true,
        ..MsscConfig::default()
    }
}

#[test]
fn paper_preset_is_refused_without_allow_unproven_and_reported_with_it() {
    let strict = MsscConfig {
        allow_unproven: false,
        ..paper_preset()
    };
    let plant = Plant::new(PlantParams::default()).unwrap();
    match Mssc::new(strict.clone(), hold_ref(TARGET), &plant) {
        Err(SlungError::InvalidParameter { name, expected, .. }) => {
            assert!(name.contains("gamma"), "error names {name}");
            println!("without allow_unproven: {name}: {expected}");
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    assert!(matches!(
        simulate(paper_step(strict)),
        Err(SlungError::InvalidParameter { .. })
    ));

    // With it, the run is reported, not a crash: the actuators saturate from t = 0, the
    // cable goes slack (measured from 8.55 s) and the vehicle leaves the 100 m
    // max_position box (Diverged, position.z, measured at 12.68 s; the specification's prototype
    // diverged at 7.5 s). Small changes of the allocation move these times a lot (a
    // swing singularity at 2.24 s with an earlier version): the run is chaotic.
    let out = run(paper_step(paper_preset()));
    println!(
        "paper preset: failure {:?}, slack {:?}, min tension {:.3} N",
        out.failure, out.slack_time, out.min_tension
    );
    let time = match (&out.failure, out.slack_time) {
        (Some(SlungError::Diverged { time, .. }), _)
        | (Some(SlungError::SwingSingularity { time, .. }), _) => *time,
        (None, Some(time)) => time,
        other => panic!("expected divergence or a slack cable, got {other:?}"),
    };
    assert!(time > 1.0 && time < 20.0, "reported at {time} s");
    // What breaks it is the lifted virtual-control limits, made fatal by gamma (measured,
    // docs/control.md §10): gamma = 1.5 with the specification's v_max = 1, a_max = 1.5 runs 20 s
    // without failure; gamma = 0.9 without limits ends with a slack cable but on target;
    // the preset with k_s = 2 hits the swing singularity at 3.39 s.
}

// ---------------------------------------------------------------------------------------
// 10. fixed rotors

#[test]
fn fixed_rotors_take_the_cascade_and_refuse_the_six_channel_design() {
    // The default structure picks the cascade for fixed rotors (docs/control.md §12; its
    // flights are in tests/quadrotor.rs); the six-channel design, asked for, is refused.
    let mut cfg = paper_step(MsscConfig {
        structure: Structure::SixChannel,
        ..MsscConfig::default()
    });
    cfg.plant.vehicle.tilt = false;
    match simulate(cfg.clone()) {
        Err(SlungError::InvalidParameter { name, expected, .. }) => {
            assert_eq!(name, "controller.structure");
            assert!(expected.contains("fixed rotors"), "{expected}");
        }
        other => panic!(
            "expected InvalidParameter naming controller.structure, got {:?}",
            other.map(|o| o.failure)
        ),
    }
    let plant = Plant::new(cfg.plant.clone()).unwrap();
    assert!(matches!(
        Mssc::new(MsscConfig::default(), hold_ref(TARGET), &plant),
        Err(SlungError::InvalidParameter { ref name, .. }) if name == "plant.vehicle.tilt"
    ));
    cfg.controller = ControllerSpec::Mssc(MsscConfig::default());
    cfg.settings.duration = 1.0;
    assert!(simulate(cfg).unwrap().failure.is_none());
}
