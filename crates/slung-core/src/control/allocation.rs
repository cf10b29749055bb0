//! Weighted minimum-norm allocation with a null-space pull and attitude priority (docs/spec.md §5).

/// The 6 x 3n input matrix B of `z3' = f + B U + d`, one column per actuator.
pub type InputMatrix = Vec<[f64; 6]>;

/// What one allocation produced.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Allocation {
    /// The actuator rates to apply, inside their bounds.
    pub u: Vec<f64>,
    /// The rates that would meet the whole demand, before any scaling.
    pub requested: Vec<f64>,
    /// Actuators whose requested rate lay outside its bounds.
    pub saturated: Vec<bool>,
    /// Fractions of the rotational demand, the translational demand and the null-space
    /// pull that were applied (1 when no limit binds).
    pub scale: [f64; 3],
}

impl Allocation {
    /// Sizes the vectors for `n` actuators (nothing to do when they already are).
    fn resize(&mut self, n: usize) {
        self.u.resize(n, 0.0);
        self.requested.resize(n, 0.0);
        self.saturated.resize(n, false);
    }
}

/// Allocation weights and work buffers (no heap allocation per call).
#[derive(Debug, Clone)]
pub struct Allocator {
    weight: Vec<f64>,
    /// Row j: W_jj B[:, j]^T, with W_jj zeroed for an actuator at a state limit.
    wbt: Vec<[f64; 6]>,
    /// The rotational, translational and null-space parts of U.
    parts: [Vec<f64>; 3],
    out: Allocation,
}

impl Allocator {
    /// `weight` is W's diagonal, `U_max^2` per actuator.
    pub fn new(weight: Vec<f64>) -> Self {
        let n = weight.len();
        let mut out = Allocation {
            scale: [1.0; 3],
            ..Allocation::default()
        };
        out.resize(n);
        Allocator {
            weight,
            wbt: vec![[0.0; 6]; n],
            parts: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            out,
        }
    }

    /// Solves `B U = demand` in the weighted minimum-norm sense and adds the null-space
    /// term `N pull` with `N = I - W B^T (B W B^T)^-1 B`. Limits are the box
    /// `lower <= U <= upper`, already tightened so that an actuator at a state limit has
    /// a one-sided box (`upper ~ 0` or `lower ~ 0`). Such actuators get zero weight: the
    /// demand is re-allocated over the actuators not at a limit (while those still span
    /// the six axes), and the pull, which W does not touch for them, brings them back
    /// inward. When rate limits bind, the rotational demand (rows 3..6) is served first,
    /// then the translational (rows 0..3), then the pull, each scaled down along its own
    /// direction just enough to stay inside the box, so no axis is distorted.
    pub fn allocate(
        &mut self,
        b: &[[f64; 6]],
        demand: &[f64; 6],
        pull: &[f64],
        lower: &[f64],
        upper: &[f64],
    ) -> &Allocation {
        let mut out = std::mem::take(&mut self.out);
        self.allocate_into(b, demand, pull, lower, upper, &mut out);
        self.out = out;
        &self.out
    }

    /// [`Allocator::allocate`] into `out` (sized to B's columns), for a caller that keeps
    /// the result: it saves copying it.
    pub fn allocate_into(
        &mut self,
        b: &[[f64; 6]],
        demand: &[f64; 6],
        pull: &[f64],
        lower: &[f64],
        upper: &[f64],
        out: &mut Allocation,
    ) {
        let n = b.len();
        out.resize(n);
        // Everything sliced to B's length: the index loops below need no bounds checks.
        let (weight, wbt) = (&self.weight[..n], &mut self.wbt[..n]);
        let (pull, lower, upper) = (&pull[..n], &lower[..n], &upper[..n]);
        let (u, requested, saturated) = (
            &mut out.u[..n],
            &mut out.requested[..n],
            &mut out.saturated[..n],
        );

        // One pass over the actuators: the weights, the rows W_jj B_j^T and the lower
        // triangle of B W B^T. Sums of adjacent entries are kept as pairs (gram[r][p]
        // holds G[r][2p] and G[r][2p + 1], those with 2p <= r): the compiler keeps a pair
        // in one vector register and updates it with one instruction, adding in the same
        // order as one entry at a time.
        let mut gram = [[[0.0; 2]; 3]; 6];
        for j in 0..n {
            let col = b[j];
            saturated[j] = at_limit(lower[j], upper[j]);
            let w = if saturated[j] { 0.0 } else { weight[j] };
            let row: [f64; 6] = std::array::from_fn(|r| w * col[r]);
            wbt[j] = row;
            for r in 0..6 {
                for p in 0..=r / 2 {
                    for h in 0..2 {
                        gram[r][p][h] += row[r] * col[2 * p + h];
                    }
                }
            }
        }
        let gram = std::array::from_fn(|r| std::array::from_fn(|c| gram[r][c / 2][c % 2]));
        let mut b_pull = [0.0; 6];
        for j in 0..n {
            for r in 0..6 {
                b_pull[r] += b[j][r] * pull[j];
            }
        }
        // The rotational demand, the translational demand and B pull, side by side.
        let rhs = std::array::from_fn(|r| {
            if r < 3 {
                [0.0, demand[r], b_pull[r]]
            } else {
                [demand[r], 0.0, b_pull[r]]
            }
        });
        let y = solve_gram(&gram, rhs);

        // The parts W B^T Y (all zero without a solution: no actuator authority at all,
        // rotors stopped, and only the pull toward the preferred state acts), the
        // requested rates and the largest step along the rotational part.
        let [rot, trans, null] = &mut self.parts;
        let (rot, trans, null) = (&mut rot[..n], &mut trans[..n], &mut null[..n]);
        let mut c_rot = 1.0;
        for j in 0..n {
            let mut d = [0.0; 3];
            if let Some(y) = &y {
                for r in 0..6 {
                    for k in 0..3 {
                        d[k] += wbt[j][r] * y[r][k];
                    }
                }
            }
            // Locals, not reads of the slices just written: the compiler cannot tell that
            // these do not alias and would load every value back.
            let (r, t, p) = (d[0], d[1], pull[j] - d[2]);
            (rot[j], trans[j], null[j]) = (r, t, p);
            let req = r + t + p;
            requested[j] = req;
            saturated[j] |= req < lower[j] || req > upper[j];
            u[j] = 0.0;
            c_rot = step(c_rot, 0.0, r, lower[j], upper[j]);
        }
        // Each part in turn, scaled by the largest c in [0, 1] that keeps U in the box;
        // the pass adding one part finds the step along the next.
        let c_rot = c_rot.clamp(0.0, 1.0);
        let c_trans = add_and_step(u, c_rot, rot, trans, lower, upper);
        let c_null = add_and_step(u, c_trans, trans, null, lower, upper);
        for j in 0..n {
            u[j] += c_null * null[j];
        }
        out.scale = [c_rot, c_trans, c_null];
    }
}

/// An actuator is at a state limit when its hold-tightened box is (almost) one-sided:
/// less than 1 % of it lies on one side of zero. The tolerance matters: the rate gate
/// of the plant stops an actuator at the RK4 stage that lands on its limit, so it closes
/// the last gap by 5/6 per step and never arrives exactly, and a tiny remaining side
/// would otherwise scale the whole demand down to nothing.
#[inline]
fn at_limit(lower: f64, upper: f64) -> bool {
    let tolerance = 0.01 * (upper - lower);
    upper <= tolerance || lower >= -tolerance
}

/// Ridge added to B W B^T, relative to its largest diagonal entry, when the free
/// actuators do not span the six axes: small enough to leave the served part of the
/// demand exact to ~1e-9, large enough to bound what round-off in the null directions
/// can do.
const RIDGE: f64 = 1e-9;

/// `Y = G^-1 RHS` for the Gram matrix `G = B W B^T` (lower triangle); when G is singular
/// (the free actuators do not span the six axes: every tilt at its limit leaves the rotor
/// speeds, thrust and three torques), `(G + RIDGE max_i G_ii I)^-1 RHS`, the least-squares
/// part of the demand that lies in their range, instead of stopping at the blocked ones.
/// None when that fails too.
fn solve_gram(gram: &[[f64; 6]; 6], rhs: [[f64; 3]; 6]) -> Option<[[f64; 3]; 6]> {
    let largest = (0..6).fold(0.0_f64, |m, i| m.max(gram[i][i]));
    // Without ridge: adding 0 * largest to the diagonal would change nothing, unless G
    // overflowed (0 * inf = NaN, a failed solve).
    let plain = if largest.is_finite() {
        solve_spd(gram, rhs)
    } else {
        None
    };
    plain.or_else(|| {
        let mut ridged = *gram;
        for (i, row) in ridged.iter_mut().enumerate() {
            row[i] += RIDGE * largest;
        }
        solve_spd(&ridged, rhs)
    })
}

/// Solves `G Y = RHS` for a symmetric positive definite 6 x 6 `G` (lower triangle used)
/// by `G = L D L^T`, L unit lower triangular; None when G is singular (rotors stopped,
/// too few free actuators), judged by a pivot below 1e-10 of its diagonal entry:
/// rank-deficient G otherwise passes with a round-off pivot and gives an arbitrary, huge
/// solution. Not Cholesky's `L L^T`: its six square roots, each waiting on the one before,
/// would sit on the path from the state to U in every control sample.
///
/// Every loop runs over the constant 0..6, with the triangle as a condition: the compiler
/// then unrolls the whole solve and keeps the factors in registers (it leaves loops bounded
/// by i and j rolled). Inlined into both calls of `solve_gram`, the solution stays in
/// place instead of being copied out twice through memcpy.
#[inline(always)]
fn solve_spd(g: &[[f64; 6]; 6], mut rhs: [[f64; 3]; 6]) -> Option<[[f64; 3]; 6]> {
    // `ld` holds L D below the diagonal, `l` holds L, `inv_d` the inverse pivots.
    let mut ld = [[0.0; 6]; 6];
    let mut l = [[0.0; 6]; 6];
    let mut inv_d = [0.0; 6];
    for i in 0..6 {
        for j in 0..6 {
            if j > i {
                continue;
            }
            let mut sum = g[i][j];
            for k in 0..6 {
                if k < j {
                    sum -= ld[i][k] * l[j][k];
                }
            }
            if i == j {
                if sum.is_nan() || sum <= 1e-10 * g[i][i] {
                    return None;
                }
                inv_d[i] = 1.0 / sum;
            } else {
                ld[i][j] = sum;
                l[i][j] = sum * inv_d[j];
            }
        }
    }
    for i in 0..6 {
        for k in 0..6 {
            if k < i {
                for c in 0..3 {
                    rhs[i][c] -= l[i][k] * rhs[k][c];
                }
            }
        }
    }
    for i in (0..6).rev() {
        for c in 0..3 {
            rhs[i][c] *= inv_d[i];
        }
        for k in 0..6 {
            if k > i {
                for c in 0..3 {
                    rhs[i][c] -= l[k][i] * rhs[k][c];
                }
            }
        }
    }
    Some(rhs)
}

/// The largest step `c' <= c` with `lower <= base + c' dir <= upper` (base inside the box).
#[inline]
fn step(c: f64, base: f64, dir: f64, lower: f64, upper: f64) -> f64 {
    let limit = if dir > 0.0 {
        (upper - base) / dir
    } else if dir < 0.0 {
        (lower - base) / dir
    } else {
        return c;
    };
    // `c.min(limit)` (c is never NaN, a NaN limit is ignored) in one instruction.
    if limit < c {
        limit
    } else {
        c
    }
}

/// Adds `c dir` to u and returns the largest c' in [0, 1] with `u + c' next` in the box.
fn add_and_step(
    u: &mut [f64],
    c: f64,
    dir: &[f64],
    next: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> f64 {
    let n = u.len();
    let (dir, next, lower, upper) = (&dir[..n], &next[..n], &lower[..n], &upper[..n]);
    let mut c_next = 1.0;
    for j in 0..n {
        u[j] += c * dir[j];
        c_next = step(c_next, u[j], next[j], lower[j], upper[j]);
    }
    c_next.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(n: usize) -> InputMatrix {
        (0..n)
            .map(|c| {
                let mut col = [0.0; 6];
                for (r, v) in col.iter_mut().enumerate() {
                    *v = ((r * 7 + c * 3) as f64 * 0.37).sin() + if r == c % 6 { 2.0 } else { 0.0 };
                }
                col
            })
            .collect()
    }

    fn product(b: &InputMatrix, u: &[f64]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (col, &uj) in b.iter().zip(u) {
            for r in 0..6 {
                out[r] += col[r] * uj;
            }
        }
        out
    }

    #[test]
    fn ldl_solve_inverts_the_gram_matrix() {
        let b = example(12);
        let mut g = [[0.0; 6]; 6];
        for col in &b {
            for r in 0..6 {
                for c in 0..6 {
                    g[r][c] += col[r] * col[c];
                }
            }
        }
        let mut rhs = [[0.0; 3]; 6];
        for (r, row) in rhs.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = ((r * 3 + c) as f64).cos();
            }
        }
        let y = solve_spd(&g, rhs).unwrap();
        for r in 0..6 {
            for c in 0..3 {
                let back: f64 = (0..6).map(|k| g[r][k] * y[k][c]).sum();
                assert!((back - rhs[r][c]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn ldl_solve_agrees_with_nalgebra_on_ill_conditioned_and_singular_matrices() {
        use nalgebra::{Matrix6, Matrix6x3, SMatrix};
        fn entries<const C: usize>(m: &SMatrix<f64, 6, C>) -> [[f64; C]; 6] {
            std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
        }
        // G = Q diag(10^-k) Q^T with Q orthogonal from a QR: condition numbers up to 1e8.
        let q = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) as f64 * 0.37).sin())
            .qr()
            .q();
        let rhs = Matrix6x3::from_fn(|r, c| ((r * 3 + c) as f64).cos());
        for decades in [2, 5, 8] {
            let spread = Matrix6::from_diagonal(&nalgebra::Vector6::from_fn(|i, _| {
                10f64.powf(-(decades as f64) * i as f64 / 5.0)
            }));
            let g = q * spread * q.transpose();
            let expected = g.cholesky().unwrap().solve(&rhs);
            let y = solve_spd(&entries(&g), entries(&rhs)).unwrap();
            let scale = expected.amax();
            let tolerance = 1e-15 * 10f64.powi(decades) * scale;
            for r in 0..6 {
                for c in 0..3 {
                    let error = (y[r][c] - expected[(r, c)]).abs();
                    assert!(error < tolerance, "1e{decades}: {error:e} at ({r}, {c})");
                }
            }
        }
        // Rank 5: the last pivot is round-off, below 1e-10 of its diagonal entry.
        let mut spread = nalgebra::Vector6::repeat(1.0);
        spread[5] = 0.0;
        let g = q * Matrix6::from_diagonal(&spread) * q.transpose();
        assert!(solve_spd(&entries(&g), [[1.0; 3]; 6]).is_none());
    }

    #[test]
    fn meets_the_demand_when_no_limit_binds() {
        let b = example(12);
        let mut alloc = Allocator::new((0..12).map(|j| 1.0 + j as f64).collect());
        let demand = [0.3, -0.2, 0.1, 0.05, -0.4, 0.2];
        let pull: Vec<f64> = (0..12).map(|j| 0.1 * (j as f64).cos()).collect();
        let big = vec![1e9; 12];
        let neg: Vec<f64> = big.iter().map(|v| -v).collect();
        let out = alloc.allocate(&b, &demand, &pull, &neg, &big).clone();
        let achieved = product(&b, &out.u);
        for r in 0..6 {
            assert!((achieved[r] - demand[r]).abs() < 1e-12);
        }
        assert_eq!(out.scale, [1.0, 1.0, 1.0]);
        // The pull lies in B's null space: it changes nothing of B U.
        let without = alloc.allocate(&b, &demand, &[0.0; 12], &neg, &big);
        let achieved0 = product(&b, &without.u);
        for r in 0..6 {
            assert!((achieved0[r] - demand[r]).abs() < 1e-12);
        }
    }

    #[test]
    fn reallocates_over_the_actuators_not_at_a_limit() {
        let b = example(12);
        let mut alloc = Allocator::new(vec![1.0; 12]);
        let demand = [0.3, -0.2, 0.1, 0.05, -0.4, 0.2];
        let mut upper = vec![1e9; 12];
        let mut lower = vec![-1e9; 12];
        let free = alloc
            .allocate(&b, &demand, &[0.0; 12], &lower, &upper)
            .clone();
        // Put the actuator that does the most at its state limit, in the direction it was
        // used: its box becomes one-sided at zero.
        let j = (0..12)
            .max_by(|&a, &c| free.u[a].abs().total_cmp(&free.u[c].abs()))
            .unwrap();
        if free.u[j] > 0.0 {
            upper[j] = 0.0;
        } else {
            lower[j] = 0.0;
        }
        let pull: Vec<f64> = (0..12)
            .map(|k| if k == j { -free.u[j] } else { 0.0 })
            .collect();
        let out = alloc.allocate(&b, &demand, &pull, &lower, &upper).clone();
        // The other eleven still span the six axes: the whole demand is met without it,
        // and the pull moves it back inward while the others compensate.
        assert_eq!(out.scale, [1.0, 1.0, 1.0]);
        assert!(out.u[j] * free.u[j] < 0.0, "it moves back inward");
        let achieved = product(&b, &out.u);
        for r in 0..6 {
            assert!((achieved[r] - demand[r]).abs() < 1e-10, "row {r}");
        }
    }

    #[test]
    fn serves_attitude_first_when_limits_bind() {
        let b = example(12);
        let mut alloc = Allocator::new(vec![1.0; 12]);
        let demand = [50.0, -40.0, 30.0, 0.01, -0.02, 0.01];
        let upper = vec![0.5; 12];
        let lower = vec![-0.5; 12];
        let out = alloc.allocate(&b, &demand, &[0.0; 12], &lower, &upper);
        assert_eq!(out.scale[0], 1.0);
        assert!(out.scale[1] < 1.0);
        assert!(out.saturated.iter().any(|s| *s));
        let achieved = product(&b, &out.u);
        for r in 3..6 {
            assert!((achieved[r] - demand[r]).abs() < 1e-12);
        }
        for r in 0..3 {
            assert!((achieved[r] - out.scale[1] * demand[r]).abs() < 1e-9);
        }
        assert!(out.u.iter().all(|u| u.abs() <= 0.5 + 1e-12));
    }

    #[test]
    fn allocate_into_sizes_and_fills_an_empty_allocation_like_allocate() {
        let b = example(12);
        let mut alloc = Allocator::new((0..12).map(|j| 1.0 + j as f64).collect());
        let demand = [3.0, -2.0, 1.0, 0.05, -0.4, 0.2];
        let pull: Vec<f64> = (0..12).map(|j| 0.1 * (j as f64).sin()).collect();
        let (lower, upper) = (vec![-0.5; 12], vec![0.5; 12]);
        let expected = alloc.allocate(&b, &demand, &pull, &lower, &upper).clone();
        assert!(expected.scale[1] < 1.0, "a limit should bind");
        let mut out = Allocation::default();
        alloc.allocate_into(&b, &demand, &pull, &lower, &upper, &mut out);
        assert_eq!(out, expected);
    }

    #[test]
    fn serves_the_reachable_part_when_the_free_actuators_do_not_span_the_axes() {
        // Eight of twelve actuators at a state limit: the four left span four axes, the
        // ridge solve gives the least-squares part of the demand in their range.
        let b = example(12);
        let mut alloc = Allocator::new(vec![1.0; 12]);
        let demand = [0.3, -0.2, 0.1, 0.05, -0.4, 0.2];
        let lower = vec![-1e9; 12];
        let upper: Vec<f64> = (0..12).map(|j| if j < 8 { 0.0 } else { 1e9 }).collect();
        let out = alloc.allocate(&b, &demand, &[0.0; 12], &lower, &upper);
        assert_eq!(out.scale, [1.0, 1.0, 1.0]);
        assert!(out.u[..8].iter().all(|&u| u == 0.0));
        let achieved = product(&b, &out.u);
        let miss: Vec<f64> = (0..6).map(|r| demand[r] - achieved[r]).collect();
        assert!(
            miss.iter().any(|m| m.abs() > 1e-3),
            "six axes cannot all be met"
        );
        for col in &b[8..] {
            let along: f64 = (0..6).map(|r| col[r] * miss[r]).sum();
            assert!(
                along.abs() < 1e-6,
                "the miss has a part {along:e} in their range"
            );
        }
    }

    #[test]
    fn an_overflowing_gram_matrix_leaves_only_the_pull() {
        // B W B^T = inf: no solve is trusted, as with no actuator authority at all.
        let b: InputMatrix = example(12).iter().map(|c| c.map(|v| v * 1e200)).collect();
        let mut alloc = Allocator::new(vec![1.0; 12]);
        let pull: Vec<f64> = (0..12).map(|j| 0.1 * (j as f64).cos()).collect();
        let (lower, upper) = (vec![-1.0; 12], vec![1.0; 12]);
        let out = alloc.allocate(&b, &[1.0; 6], &pull, &lower, &upper);
        assert_eq!(out.u, pull);
        assert_eq!(out.requested, pull);
        assert_eq!(out.scale, [1.0, 1.0, 1.0]);
    }
}
