//! The smooth references and the input shapers (docs/references.md): the polynomial paths'
//! continuity, boundary values and optimality, the curves' geometry, the limited move's
//! bounds, every kind's derivatives against finite differences of the one below, and the
//! shapers' impulses against the closed-form response of a damped oscillator.
//!
//! Measured values are printed (`cargo test -p slung-core --test reference -- --nocapture`).

use nalgebra::Vector3;
use slung_core::config::{read, Value};
use slung_core::reference::{
    Orbit, PolynomialPath, Profile, Reference, ReferenceSample, ReferenceSpec, ShaperConfig,
    ShaperMethod,
};
use std::sync::Arc;

fn build(spec: ReferenceSpec) -> Arc<dyn Reference> {
    spec.build().expect("reference builds")
}

/// Five points at uneven times, with headings.
fn path() -> PolynomialPath {
    PolynomialPath {
        times: vec![0.5, 1.7, 2.4, 4.0, 6.1],
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.5, 0.2],
            [1.5, -0.5, 0.4],
            [0.5, -1.0, 1.0],
            [2.0, 1.0, 0.5],
        ],
        yaws: vec![0.0, 0.3, -0.2, 0.5, 1.0],
        shaper: None,
    }
}

/// Position and its derivatives up to snap, then heading and its two derivatives.
fn derivatives(s: &ReferenceSample) -> [Vector3<f64>; 6] {
    [
        s.position,
        s.velocity,
        s.acceleration,
        s.jerk,
        s.snap,
        Vector3::new(s.yaw, s.yaw_rate, s.yaw_acceleration),
    ]
}

/// The largest gap between the one-sided limits at `t` of derivatives 0..=`up_to` (and of
/// the heading's), estimated at t -/+ 1e-9 s, relative to the derivative's scale.
fn jump(r: &dyn Reference, t: f64, up_to: usize) -> f64 {
    let (left, right) = (
        derivatives(&r.sample(t - 1e-9)),
        derivatives(&r.sample(t + 1e-9)),
    );
    (0..=up_to)
        .chain([5])
        .map(|k| (left[k] - right[k]).norm() / (1.0 + left[k].norm()))
        .fold(0.0, f64::max)
}

/// `derivative` of every sample is the central difference of `of`'s over `h`, on `times`
/// (at least `h` away from any kink): the largest error relative to its scale.
fn difference_error(
    r: &dyn Reference,
    times: impl Iterator<Item = f64>,
    of: impl Fn(&ReferenceSample) -> Vector3<f64>,
    derivative: impl Fn(&ReferenceSample) -> Vector3<f64>,
) -> f64 {
    let h = 1e-5;
    times
        .map(|t| {
            let fd = (of(&r.sample(t + h)) - of(&r.sample(t - h))) / (2.0 * h);
            let d = derivative(&r.sample(t));
            (fd - d).norm() / (1.0 + d.norm())
        })
        .fold(0.0, f64::max)
}

/// Every derivative the sample reports is the time derivative of the one below it.
fn assert_consistent(r: &dyn Reference, times: &[f64], up_to: usize, what: &str) {
    type Get = fn(&ReferenceSample) -> Vector3<f64>;
    let levels: [Get; 5] = [
        |s| s.position,
        |s| s.velocity,
        |s| s.acceleration,
        |s| s.jerk,
        |s| s.snap,
    ];
    for k in 0..up_to {
        let err = difference_error(r, times.iter().copied(), levels[k], levels[k + 1]);
        assert!(err < 1e-5, "{what}: derivative {} off by {err:.2e}", k + 1);
    }
    let yaw = difference_error(
        r,
        times.iter().copied(),
        |s| Vector3::new(s.yaw, s.yaw_rate, 0.0),
        |s| Vector3::new(s.yaw_rate, s.yaw_acceleration, 0.0),
    );
    assert!(yaw < 1e-5, "{what}: heading derivatives off by {yaw:.2e}");
}

fn inside_segments(times: &[f64]) -> Vec<f64> {
    times
        .windows(2)
        .flat_map(|w| (1..10).map(move |k| w[0] + (w[1] - w[0]) * k as f64 / 10.0))
        .collect()
}

#[test]
fn polynomial_paths_pass_their_points_at_rest_ends_and_are_smooth_at_the_joins() {
    for (spec, order, continuous) in [
        (ReferenceSpec::MinJerk(path()), 3, 4),
        (ReferenceSpec::MinSnap(path()), 4, 4),
    ] {
        let kind = spec.clone();
        let r = build(spec);
        let p = path();
        for (t, pos) in p.times.iter().zip(&p.positions) {
            let s = r.sample(*t);
            assert!(
                (s.position - Vector3::from(*pos)).norm() < 1e-12,
                "{kind:?} at {t}"
            );
        }
        for (t, inward) in [(p.times[0], 1e-9), (*p.times.last().unwrap(), -1e-9)] {
            // At rest at both ends: derivatives 1 .. order - 1 tend to 0 from inside, the
            // next one does not.
            let d = derivatives(&r.sample(t + inward));
            for (k, v) in d.iter().enumerate().take(order).skip(1) {
                assert!(v.norm() < 1e-6, "{kind:?}: derivative {k} = {v} at {t}");
            }
            assert!(
                d[order].norm() > 1e-2,
                "{kind:?}: derivative {order} vanishes at {t}"
            );
            // Held before the start and after the end.
            let outside = if t == p.times[0] { t - 1.0 } else { t + 1.0 };
            assert_eq!(r.sample(outside).position, r.sample(t).position);
        }
        let worst = p.times[1..p.times.len() - 1]
            .iter()
            .map(|&t| jump(r.as_ref(), t, continuous))
            .fold(0.0, f64::max);
        println!("order {order}: largest jump at a join (position..snap) {worst:.2e}");
        assert!(worst < 1e-6, "a derivative jumps at a join: {worst:.2e}");
        assert_consistent(r.as_ref(), &inside_segments(&p.times), 4, "spline");
    }
}

/// The minimiser of the integral of (d^r x/dt^r)^2 under the path's constraints is
/// orthogonal to every admissible variation: a polynomial phi vanishing at every point,
/// with r - 1 zero derivatives at both ends, has integral of x^(r) phi^(r) = 0 (the first
/// variation). Tested for both orders, against a quadrature of the sampled derivative.
#[test]
fn polynomial_paths_are_stationary_for_their_cost() {
    let p = path();
    let (t0, t1) = (p.times[0], *p.times.last().unwrap());
    for (spec, order) in [
        (ReferenceSpec::MinJerk(p.clone()), 3usize),
        (ReferenceSpec::MinSnap(p.clone()), 4),
    ] {
        let r = build(spec);
        // phi = (t - t0)^r (t1 - t)^r prod (t - t_k) over the interior points, as
        // coefficients of t^i, and its r-th derivative exactly.
        let mut phi = vec![1.0];
        let roots = p.times[1..p.times.len() - 1].iter().copied();
        for (root, sign) in std::iter::repeat_n((t0, 1.0), order)
            .chain(std::iter::repeat_n((t1, -1.0), order))
            .chain(roots.map(|r| (r, 1.0)))
        {
            // times sign (t - root)
            let mut next = vec![0.0; phi.len() + 1];
            for (i, c) in phi.iter().enumerate() {
                next[i + 1] += sign * c;
                next[i] -= sign * root * c;
            }
            phi = next;
        }
        let phi_r = |t: f64| {
            (order..phi.len())
                .map(|i| {
                    let falling: f64 = ((i - order + 1)..=i).map(|m| m as f64).product();
                    phi[i] * falling * t.powi((i - order) as i32)
                })
                .sum::<f64>()
        };
        let x_r = |t: f64| {
            let s = r.sample(t);
            if order == 3 {
                s.jerk.x
            } else {
                s.snap.x
            }
        };
        let n = 20_000;
        let step = (t1 - t0) / n as f64;
        let (mut inner, mut xx, mut pp) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let t = t0 + (i as f64 + 0.5) * step;
            inner += x_r(t) * phi_r(t) * step;
            xx += x_r(t).powi(2) * step;
            pp += phi_r(t).powi(2) * step;
        }
        let cosine = inner / (xx * pp).sqrt();
        println!("order {order}: first variation / norms = {cosine:.2e}");
        assert!(cosine.abs() < 1e-6, "not stationary: {cosine:.2e}");
    }
}

fn orbit() -> Orbit {
    Orbit {
        center: [1.0, -2.0, 1.5],
        radius: 2.0,
        period: 8.0,
        yaw: 0.4,
        ramp: 3.0,
        phase: 0.7,
        start_time: 1.0,
    }
}

#[test]
fn the_circle_starts_at_rest_on_it_and_reaches_its_speed_smoothly() {
    let o = orbit();
    let r = build(ReferenceSpec::Circle(o.clone()));
    let c = Vector3::from(o.center);
    let omega = 2.0 * std::f64::consts::PI / o.period;
    let start = c + o.radius * Vector3::new(o.phase.cos(), o.phase.sin(), 0.0);
    let before = r.sample(0.0);
    assert!((before.position - start).norm() < 1e-12);
    assert_eq!(before.velocity, Vector3::zeros());
    for k in 0..400 {
        let s = r.sample(k as f64 * 0.05);
        assert!(((s.position - c).norm() - o.radius).abs() < 1e-12);
        assert_eq!((s.yaw, s.yaw_rate), (o.yaw, 0.0));
    }
    // Full speed after the ramp: |v| = R omega, centripetal |a| = R omega^2.
    let s = r.sample(o.start_time + o.ramp + 2.5);
    assert!((s.velocity.norm() - o.radius * omega).abs() < 1e-12);
    assert!((s.acceleration.norm() - o.radius * omega * omega).abs() < 1e-12);
    // Continuous up to the jerk where the ramp starts and ends.
    for t in [o.start_time, o.start_time + o.ramp] {
        let j = jump(r.as_ref(), t, 3);
        assert!(j < 1e-6, "jump {j:.2e} at {t}");
    }
    let times: Vec<f64> = (1..200).map(|k| k as f64 * 0.0503).collect();
    assert_consistent(r.as_ref(), &times, 4, "circle");
}

#[test]
fn the_figure_eight_is_geronos_lemniscate_and_smooth() {
    let o = Orbit {
        phase: 0.0,
        ..orbit()
    };
    let r = build(ReferenceSpec::FigureEight(o.clone()));
    let c = Vector3::from(o.center);
    assert!(
        (r.sample(0.0).position - c).norm() < 1e-12,
        "starts at the crossing"
    );
    for k in 0..400 {
        let d = r.sample(k as f64 * 0.05).position - c;
        // (R/2) sin 2θ = R sin θ cos θ: y^2 = x^2 (1 - x^2/R^2).
        let (x, y) = (d.x / o.radius, d.y / o.radius);
        assert!((y * y - x * x * (1.0 - x * x)).abs() < 1e-12);
        assert!(d.z.abs() < 1e-12 && x.abs() <= 1.0 + 1e-12);
    }
    let times: Vec<f64> = (1..200).map(|k| k as f64 * 0.0503).collect();
    assert_consistent(r.as_ref(), &times, 4, "figure-eight");
}

fn step_move() -> Profile {
    Profile {
        start: [0.0, 0.0, 0.0],
        target: [3.0, 2.0, 1.0],
        start_time: 0.5,
        v_max: 1.0,
        a_max: 1.5,
        j_max: 20.0,
        yaw: 0.2,
        shaper: None,
    }
}

/// Peak |velocity|, |acceleration|, |jerk| along a fine grid, and when the move ends.
fn peaks(r: &dyn Reference, until: f64) -> ([f64; 3], f64) {
    let mut out = [0.0f64; 3];
    let mut end = 0.0;
    let last = r.sample(until).position;
    for k in 0..=((until / 1e-4) as usize) {
        let t = k as f64 * 1e-4;
        let s = r.sample(t);
        for (o, v) in out.iter_mut().zip([s.velocity, s.acceleration, s.jerk]) {
            *o = o.max(v.norm());
        }
        if s.position != last || s.velocity != Vector3::zeros() {
            end = t;
        }
    }
    (out, end)
}

#[test]
fn the_limited_move_reaches_its_limits_and_ends_on_time() {
    let p = step_move();
    let r = build(ReferenceSpec::Profile(p.clone()));
    let distance = 14f64.sqrt();
    let ([v, a, j], end) = peaks(r.as_ref(), 8.0);
    let expected = p.start_time + distance / p.v_max + p.v_max / p.a_max + p.a_max / p.j_max;
    println!("peak speed {v:.6}, acceleration {a:.6}, jerk {j:.6}; ends at {end:.4} s");
    assert!((v - p.v_max).abs() < 1e-9 && (a - p.a_max).abs() < 1e-9);
    assert!((j - p.j_max).abs() < 1e-9);
    assert!(
        (end - expected).abs() < 2e-4,
        "ends at {end}, expected {expected}"
    );
    // Along the straight line, heading held.
    for k in 0..100 {
        let s = r.sample(k as f64 * 0.07);
        assert!(s.position.cross(&Vector3::new(3.0, 2.0, 1.0)).norm() < 1e-12);
        assert_eq!(s.yaw, p.yaw);
    }
    let times: Vec<f64> = (1..300).map(|k| k as f64 * 0.01731).collect();
    assert_consistent(r.as_ref(), &times, 3, "profile");
    // A move too short to cruise stays below both limits.
    let short = Profile {
        target: [0.3, 0.0, 0.0],
        ..p
    };
    let ([v, a, _], _) = peaks(build(ReferenceSpec::Profile(short)).as_ref(), 3.0);
    assert!(v < 1.0 && a <= 1.5 + 1e-12, "short move: {v}, {a}");
}

#[test]
fn a_shaped_move_keeps_its_limits_and_holds_its_ends_exactly() {
    for method in [ShaperMethod::Zv, ShaperMethod::Zvd, ShaperMethod::Ei] {
        let shaper = ShaperConfig {
            method,
            ..ShaperConfig::default()
        };
        let p = Profile {
            shaper: Some(shaper.clone()),
            ..step_move()
        };
        let r = build(ReferenceSpec::Profile(p.clone()));
        let ([v, a, j], end) = peaks(r.as_ref(), 12.0);
        println!("{method:?}: peak speed {v:.6}, acceleration {a:.6}, jerk {j:.4}; ends {end:.3}");
        // The copies' acceleration pulses do not overlap here: the shaped peak is the limit.
        assert!((v - 1.0).abs() < 1e-9 && (a - 1.5).abs() < 1e-9, "{v} {a}");
        assert!(j <= 20.0 + 1e-9);
        assert_eq!(r.sample(p.start_time).position, Vector3::zeros());
        assert_eq!(r.sample(end + 1e-3).position, Vector3::new(3.0, 2.0, 1.0));
        let times: Vec<f64> = (1..400).map(|k| k as f64 * 0.02131).collect();
        assert_consistent(r.as_ref(), &times, 3, "shaped profile");
    }
}

/// The response of x'' + 2 zeta w x' + w^2 x = w^2 u to a unit step at t = 0.
fn step_response(w: f64, zeta: f64, t: f64) -> f64 {
    if t < 0.0 {
        return 0.0;
    }
    let root = (1.0 - zeta * zeta).sqrt();
    let wd = w * root;
    1.0 - (-zeta * w * t).exp() * ((wd * t).cos() + zeta / root * (wd * t).sin())
}

/// The largest |x - 1| after the last impulse, for the shaped unit step driving a mode
/// (w, zeta), relative to what the unshaped step leaves over the same span after its
/// first impulse's time: the residual vibration ratio.
fn residual(shaper: &ShaperConfig, w: f64, zeta: f64) -> f64 {
    let imp = shaper.impulses();
    let last = *imp.times.last().unwrap();
    let period = 2.0 * std::f64::consts::PI / (w * (1.0 - zeta * zeta).sqrt());
    let (mut shaped, mut plain) = (0.0f64, 0.0f64);
    for k in 0..2000 {
        let t = last + period * k as f64 / 1000.0;
        let x: f64 = imp
            .times
            .iter()
            .zip(&imp.amplitudes)
            .map(|(ti, a)| a * step_response(w, zeta, t - ti))
            .sum();
        shaped = shaped.max((x - 1.0).abs());
        plain = plain.max((step_response(w, zeta, t - last) - 1.0).abs());
    }
    shaped / plain
}

#[test]
fn shapers_sum_to_one_and_zv_and_zvd_cancel_their_mode() {
    for zeta in [0.0, 0.05, 0.27, 0.6] {
        for method in [ShaperMethod::Zv, ShaperMethod::Zvd] {
            let s = ShaperConfig {
                method,
                frequency: 2.45,
                damping: zeta,
                vibration: 0.05,
            };
            let imp = s.impulses();
            let total: f64 = imp.amplitudes.iter().sum();
            assert!((total - 1.0).abs() < 1e-15 && imp.amplitudes.iter().all(|&a| a > 0.0));
            assert_eq!(imp.times[0], 0.0);
            let left = residual(&s, 2.45, zeta);
            println!("{method:?} zeta {zeta}: residual {left:.1e}");
            assert!(left < 1e-13, "{method:?} at zeta {zeta} leaves {left:.2e}");
        }
    }
}

#[test]
fn zvd_is_flat_in_frequency_and_ei_leaves_v_with_a_wider_band() {
    let at = |method, w: f64| {
        let s = ShaperConfig {
            method,
            frequency: 2.45,
            damping: 0.0,
            vibration: 0.05,
        };
        residual(&s, w, 0.0)
    };
    // ZV's residual grows linearly off its frequency, ZVD's quadratically.
    let (zv, zvd) = (
        at(ShaperMethod::Zv, 2.45 * 1.01),
        at(ShaperMethod::Zvd, 2.45 * 1.01),
    );
    println!("1 % off: ZV {zv:.2e}, ZVD {zvd:.2e}");
    assert!(zvd < zv / 20.0);
    // EI: exactly V at its frequency, and at most V over a band wider than ZVD's.
    let ei = at(ShaperMethod::Ei, 2.45);
    assert!((ei - 0.05).abs() < 1e-9, "EI leaves {ei}");
    let band = |method| {
        let inside = |r: f64| at(method, 2.45 * r) <= 0.05 + 1e-12;
        let (mut lo, mut hi) = (1.0, 1.0);
        while inside(lo - 0.001) {
            lo -= 0.001;
        }
        while inside(hi + 0.001) {
            hi += 0.001;
        }
        (lo, hi)
    };
    let (zvd_band, ei_band) = (band(ShaperMethod::Zvd), band(ShaperMethod::Ei));
    println!("V <= 5 % for omega/omega_0 in ZVD {zvd_band:?}, EI {ei_band:?}");
    assert!(ei_band.1 - ei_band.0 > 1.3 * (zvd_band.1 - zvd_band.0));
}

#[test]
fn damped_ei_leaves_exactly_v_and_refuses_a_v_it_cannot_leave() {
    let s = ShaperConfig {
        method: ShaperMethod::Ei,
        frequency: 2.45,
        damping: 0.27,
        vibration: 0.05,
    };
    let imp = s.impulses();
    assert!((imp.amplitudes.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    assert!((residual(&s, 2.45, 0.27) - 0.05).abs() < 1e-9);
    // Heavily damped, the middle impulse would not be positive: refused, naming the field.
    let value = Value::Map(vec![
        ("method".into(), Value::Str("ei".into())),
        ("damping".into(), Value::Float(0.6)),
        ("vibration".into(), Value::Float(0.2)),
    ]);
    let err = read::<ShaperConfig>(&value).unwrap_err().to_string();
    assert!(
        err.contains("vibration") && err.contains("middle impulse"),
        "{err}"
    );
}
