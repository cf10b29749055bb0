//! Signed fractional powers `sig^a(z) = sign(z)·|z|^a` (docs/spec.md §1), the controllers' chains'
//! one transcendental function, several lanes at a time.
//!
//! Why not libm's `pow`: a control sample needs 66 of them, and libm's scalar `pow`, one
//! value at a time, would be the largest part of a closed-loop step (figures in
//! docs/performance.md). Here `|z|^a = 2^(a·log2|z|)` is computed with straight-line
//! arithmetic (no tables, no branches on the fast path), so a level's lanes (the six
//! channels) vectorise, and one logarithm serves every power of the same base (the chains
//! raise each sliding variable to two powers).
//!
//! Accuracy, against libm's `pow` (itself within 1 ulp of the exact result), on millions
//! of random inputs: within 2 ulp for exponents 0.3 to 1.8 and bases 1e-12 to 100 (the
//! controllers'), within 4 ulp for normal bases and results with |a| <= 4. Zero,
//! subnormal, infinite and NaN bases, exponents beyond ±4 and results that would leave the
//! normal range go to libm. Only IEEE additions, multiplications and divisions are used,
//! never a fused multiply-add, so every machine and every vector width gives the same bits.

use std::f64::consts::LOG2_E;

const SIGN: u64 = 1 << 63;
const MANTISSA: u64 = (1 << 52) - 1;
const SQRT_HALF_BITS: u64 = 0x3fe6_a09e_667f_3bcd;
const ONE_BITS: u64 = 0x3ff0_0000_0000_0000;
/// Adding 1.5·2^52 rounds |v| < 2^51 to an integer held in the low mantissa bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;
/// Keeps an exponent's top 26 significant bits: times an integer below 2^27 it is exact.
const HIGH_HALF: u64 = !((1 << 27) - 1);
/// Largest |a| taken on the fast path: the round-off in `a·log2 m` grows with |a|; up to
/// 4 the result stays within 4 ulp of libm's.
const MAX_FAST_EXPONENT: f64 = 4.0;

// log(1+f) = f − f²/2 + s·(f²/2 + R(s²)), s = f/(2+f), R a minimax series (fdlibm e_log.c).
const LG1: f64 = 0.6666666666666735;
const LG2: f64 = 0.3999999999940942;
const LG3: f64 = 0.2857142874366239;
const LG4: f64 = 0.22222198432149784;
const LG5: f64 = 0.1818357216161805;
const LG6: f64 = 0.15313837699209373;
const LG7: f64 = 0.14798198605116586;

/// 2^r on |r| <= 1/2 as `1 + r·EXP2[0] + r²·(EXP2[1] + r·EXP2[2] + ...)`: the degree-11
/// polynomial interpolating 2^r at the Chebyshev nodes, coefficients rounded to doubles,
/// relative error 2.0e-17 (`scripts/exp2_coefficients.py` derives both).
const EXP2: [f64; 11] = [
    std::f64::consts::LN_2, // what c1 rounds to
    0.24022650695910158,
    0.055504108664821625,
    0.009618129107587256,
    0.001333355814640647,
    0.00015403530463724353,
    1.5252733841556773e-05,
    1.3215432535912375e-06,
    1.0178057087733941e-07,
    7.074194297288521e-09,
    4.4558179083360645e-10,
];

/// `round(v)` for |v| < 2^51, as a double and as an integer.
#[inline(always)]
fn round_to_integer(v: f64) -> (f64, i64) {
    let shifted = v + ROUNDER;
    (
        shifted - ROUNDER,
        shifted.to_bits().wrapping_sub(ROUNDER.to_bits()) as i64,
    )
}

/// `ln m` for m in [√½, √2). The series are split (Estrin) so that their terms are computed
/// side by side: the chains wait on each power in turn, so latency is what counts.
#[inline(always)]
fn ln_reduced(m: f64) -> f64 {
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let w2 = w * w;
    let even = w * ((LG2 + w * LG4) + w2 * LG6);
    let odd = z * ((LG1 + w * LG3) + w2 * (LG5 + w * LG7));
    let half_f_squared = 0.5 * f * f;
    f - (half_f_squared - s * (half_f_squared + (odd + even)))
}

/// `2^r` for |r| <= 1/2, in [√½, √2], the polynomial split (Estrin) so that its terms are
/// computed side by side. No division: this and the logarithm sit on the chains' critical
/// path, level after level.
#[inline(always)]
fn exp2_reduced(r: f64) -> f64 {
    let c = EXP2;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let low = (c[1] + r * c[2]) + r2 * (c[3] + r * c[4]);
    let middle = (c[5] + r * c[6]) + r2 * (c[7] + r * c[8]);
    let high = c[9] + r * c[10];
    let tail = (low + r4 * middle) + r8 * high;
    1.0 + (c[0] * r + r2 * tail)
}

/// N exponents, each split once into a high part with 26 significant bits and the rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponents<const N: usize> {
    a: [f64; N],
    high: [f64; N],
    low: [f64; N],
    /// a / ln 2, which turns `ln m` into a's share of `log2 m` in one product.
    per_ln2: [f64; N],
    /// Every |a| within the fast path's range.
    fast: bool,
}

impl<const N: usize> Exponents<N> {
    #[inline(always)]
    pub fn new(a: [f64; N]) -> Self {
        let high = a.map(|y| f64::from_bits(y.to_bits() & HIGH_HALF));
        Self {
            a,
            high,
            low: std::array::from_fn(|i| a[i] - high[i]),
            per_ln2: a.map(|y| y * LOG2_E),
            fast: a.iter().all(|y| y.abs() <= MAX_FAST_EXPONENT),
        }
    }
}

/// The logarithms of N bases, ready to raise each to any number of exponents.
#[derive(Debug, Clone, Copy)]
pub struct SignedLog<const N: usize> {
    z: [f64; N],
    /// |z| = 2^k · m with m in [√½, √2); k is NaN where |z| is zero, subnormal, within
    /// a factor of 2√2 of either end of the normal range, infinite or NaN, which sends
    /// those lanes to libm.
    k: [f64; N],
    ln_m: [f64; N],
}

impl<const N: usize> SignedLog<N> {
    #[inline(always)]
    pub fn new(z: [f64; N]) -> Self {
        let mut k = [0.0; N];
        let mut ln_m = [0.0; N];
        for i in 0..N {
            let bits = z[i].to_bits() & !SIGN;
            // Moves |z|'s mantissa into [√½, √2), carrying into the exponent above √2.
            let shifted = bits.wrapping_add(ONE_BITS - SQRT_HALF_BITS);
            let biased = shifted >> 52;
            let exponent = f64::from_bits(ROUNDER.to_bits() | biased) - (ROUNDER + 1023.0);
            // A subnormal's mantissa can carry it to k = -1022: that k is refused too.
            k[i] = if exponent.abs() <= 1021.0 {
                exponent
            } else {
                f64::NAN
            };
            let m = f64::from_bits((shifted & MANTISSA) + SQRT_HALF_BITS);
            ln_m[i] = ln_reduced(m);
        }
        Self { z, k, ln_m }
    }

    /// `sig^a(z)` lane by lane.
    #[inline(always)]
    pub fn sig(&self, a: &Exponents<N>) -> [f64; N] {
        let mut out = [0.0; N];
        let mut all_fast = a.fast;
        for i in 0..N {
            let fast;
            (out[i], fast) = self.fast_lane(i, a);
            all_fast &= fast;
        }
        if !all_fast {
            self.redo_slow_lanes(a, &mut out);
        }
        out
    }

    /// Lane i's power, and whether the fast path holds for its base and result.
    #[inline(always)]
    fn fast_lane(&self, i: usize, a: &Exponents<N>) -> (f64, bool) {
        let k = self.k[i];
        // a·log2|z| = a·k + a·log2 m, with a·k's high part exact so that its integer part
        // is: what is left is below 2.5 in size and carries an absolute error of ~2e-16.
        let high_k = a.high[i] * k;
        let (n, n_int) = round_to_integer(high_k);
        let fraction = (high_k - n) + (a.low[i] * k + a.per_ln2[i] * self.ln_m[i]);
        let (j, j_int) = round_to_integer(fraction);
        let mantissa = exp2_reduced(fraction - j);
        let magnitude = mantissa
            .to_bits()
            .wrapping_add((n_int.wrapping_add(j_int) as u64) << 52);
        let fast = (n + j).abs() <= 1021.0;
        (
            f64::from_bits(magnitude | (self.z[i].to_bits() & SIGN)),
            fast,
        )
    }

    #[cold]
    #[inline(never)]
    fn redo_slow_lanes(&self, a: &Exponents<N>, out: &mut [f64; N]) {
        for i in 0..N {
            if !(a.a[i].abs() <= MAX_FAST_EXPONENT && self.fast_lane(i, a).1) {
                out[i] = sig_libm(self.z[i], a.a[i]);
            }
        }
    }
}

/// `sig^a(z)` for one value.
#[inline]
pub fn sig(z: f64, a: f64) -> f64 {
    SignedLog::new([z]).sig(&Exponents::new([a]))[0]
}

/// The inputs the fast path does not take: zero, subnormal, infinite or NaN, or a result
/// outside the normal range.
#[cold]
#[inline(never)]
fn sig_libm(z: f64, a: f64) -> f64 {
    if z == 0.0 {
        0.0
    } else {
        z.signum() * z.abs().powf(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of `reference`.
    fn ulps(value: f64, reference: f64) -> f64 {
        if value == reference {
            return 0.0;
        }
        let ulp = f64::from_bits(reference.abs().to_bits() + 1) - reference.abs();
        (value - reference).abs() / ulp
    }

    /// A small deterministic generator (splitmix64), so failures reproduce.
    struct Numbers(u64);
    impl Numbers {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn uniform(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn within_four_ulp_of_libm_over_the_double_range() {
        let mut numbers = Numbers(7);
        let mut worst: f64 = 0.0;
        for _ in 0..400_000 {
            let z = f64::from_bits(numbers.next() & !SIGN);
            let a = MAX_FAST_EXPONENT * (2.0 * numbers.uniform() - 1.0);
            let reference = z.powf(a);
            if !(f64::MIN_POSITIVE..f64::MAX).contains(&reference) {
                continue;
            }
            worst = worst.max(ulps(sig(z, a), reference));
        }
        assert!(worst <= 4.0, "worst {worst} ulp");
    }

    #[test]
    fn within_two_ulp_for_the_controllers_exponents_and_errors() {
        let gamma = 0.9;
        let mut exponents = vec![];
        for q in [6.0 / 10.0, 15.0 / 19.0, 9.0 / 13.0] {
            exponents.extend([q, 1.0 / q, (1.0 + q) * gamma - 1.0, (1.0 + q) * gamma]);
        }
        let mut numbers = Numbers(11);
        let mut worst: f64 = 0.0;
        for _ in 0..100_000 {
            let z = 10f64.powf(-12.0 + 14.0 * numbers.uniform());
            for &a in &exponents {
                worst = worst.max(ulps(sig(z, a), z.powf(a)));
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    fn exact_where_the_result_is_representable() {
        assert_eq!(sig(4.0, 0.5), 2.0);
        assert_eq!(sig(-8.0, 1.0 / 3.0), -2.0);
        assert_eq!(sig(2.0, 10.0), 1024.0);
        assert_eq!(sig(0.25, 1.5), 0.125);
        assert_eq!(sig(1.0, 0.37), 1.0);
    }

    #[test]
    fn odd_in_z() {
        let mut numbers = Numbers(3);
        for _ in 0..10_000 {
            let z = 1e3 * (numbers.uniform() - 0.5);
            let a = 2.0 * numbers.uniform();
            assert_eq!(sig(-z, a).to_bits(), (-sig(z, a)).to_bits());
        }
    }

    #[test]
    fn inputs_off_the_fast_path_match_libm() {
        let tiny = f64::MIN_POSITIVE / 8.0;
        // A subnormal whose mantissa reaches past √½: the reduction carries it into the
        // normal range.
        let carried = f64::MIN_POSITIVE * 0.75;
        let cases = [
            (carried, 0.94),
            (f64::MIN_POSITIVE, 0.5),
            (f64::MAX, 0.5),
            (0.0, 0.6),
            (-0.0, 0.6),
            (tiny, 0.6),
            (-tiny, 1.7),
            (f64::INFINITY, 0.6),
            (f64::NEG_INFINITY, 0.6),
            (1e-300, 1.7),
            (1e300, 1.7),
            (3.0, 4.5),
            (0.7, -9.0),
            (3.0, f64::NAN),
        ];
        for (z, a) in cases {
            assert_eq!(
                sig(z, a).to_bits(),
                sig_libm(z, a).to_bits(),
                "z = {z}, a = {a}"
            );
        }
        assert!(sig(f64::NAN, 0.6).is_nan());
    }

    #[test]
    fn every_lane_equals_the_single_value() {
        let z = [
            0.3,
            -2.5e-7,
            0.0,
            1e300,
            17.0,
            -4.0,
            f64::MIN_POSITIVE / 2.0,
        ];
        let a = [0.44, 1.6, 0.6, 1.7, 0.79, 1.27, 0.69];
        let lanes = SignedLog::new(z).sig(&Exponents::new(a));
        for i in 0..z.len() {
            assert_eq!(lanes[i].to_bits(), sig(z[i], a[i]).to_bits(), "lane {i}");
        }
    }
}
