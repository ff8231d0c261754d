//! Adaptive Gauss–Kronrod (15/31) quadrature of several integrands at once.
//!
//! Each interval is integrated with the 31-point Kronrod rule; |K31 − G15| with QUADPACK's
//! scaling (err = resasc · min(1, (200 |K31 − G15| / resasc)^1.5)) estimates its error. The
//! interval with the largest error relative to the tolerance is bisected until every
//! component meets max(rtol·|I|, atol) or `max_intervals` is reached. The integrand is asked
//! for all 31 nodes of an interval at once, so it can evaluate them in a vectorisable loop.
//! No allocation: the caller owns a [`Workspace`] and reuses it across integrals.
//!
//! The rule constants (QUADPACK's qk31) are typed in; a test checks that K31 integrates
//! monomials exactly to degree 46 and G15 to degree 29, which catches any wrong digit.

/// Number of nodes of the rule.
pub const NK: usize = 31;

/// Lanes an integrand is evaluated on: the 31 nodes plus one padding lane of weight 0 (at the
/// interval's centre), so that node loops and the weighted sums split evenly into SIMD lanes.
pub const NP: usize = 32;

/// Lanes of two rules evaluated together ([`Integrand::eval_pair`]): `NP` lanes each.
pub const NP2: usize = 2 * NP;

/// Kronrod nodes on [-1, 1], ascending; the odd positions (1, 3, ..., 29) are the 15 Gauss nodes.
pub const NODES: [f64; NK] = [
    -0.9980022986933971,
    -0.9879925180204854,
    -0.9677390756791391,
    -0.937273392400706,
    -0.8972645323440819,
    -0.8482065834104272,
    -0.790418501442466,
    -0.7244177313601701,
    -0.650996741297417,
    -0.5709721726085388,
    -0.4850818636402397,
    -0.3941513470775634,
    -0.29918000715316884,
    -0.20119409399743451,
    -0.1011420669187175,
    0.0,
    0.1011420669187175,
    0.20119409399743451,
    0.29918000715316884,
    0.3941513470775634,
    0.4850818636402397,
    0.5709721726085388,
    0.650996741297417,
    0.7244177313601701,
    0.790418501442466,
    0.8482065834104272,
    0.8972645323440819,
    0.937273392400706,
    0.9677390756791391,
    0.9879925180204854,
    0.9980022986933971,
];

/// Kronrod weights for [`NODES`].
pub const KRONROD: [f64; NK] = [
    0.005377479872923349,
    0.015007947329316122,
    0.02546084732671532,
    0.03534636079137585,
    0.04458975132476488,
    0.05348152469092809,
    0.06200956780067064,
    0.06985412131872826,
    0.07684968075772038,
    0.08308050282313302,
    0.08856444305621176,
    0.09312659817082532,
    0.09664272698362368,
    0.09917359872179196,
    0.10076984552387559,
    0.10133000701479154,
    0.10076984552387559,
    0.09917359872179196,
    0.09664272698362368,
    0.09312659817082532,
    0.08856444305621176,
    0.08308050282313302,
    0.07684968075772038,
    0.06985412131872826,
    0.06200956780067064,
    0.05348152469092809,
    0.04458975132476488,
    0.03534636079137585,
    0.02546084732671532,
    0.015007947329316122,
    0.005377479872923349,
];

/// Gauss weights for [`NODES`] (zero at the Kronrod-only nodes).
pub const GAUSS: [f64; NK] = [
    0.0,
    0.03075324199611727,
    0.0,
    0.07036604748810812,
    0.0,
    0.10715922046717194,
    0.0,
    0.13957067792615432,
    0.0,
    0.16626920581699392,
    0.0,
    0.1861610000155622,
    0.0,
    0.19843148532711158,
    0.0,
    0.2025782419255613,
    0.0,
    0.19843148532711158,
    0.0,
    0.1861610000155622,
    0.0,
    0.16626920581699392,
    0.0,
    0.13957067792615432,
    0.0,
    0.10715922046717194,
    0.0,
    0.07036604748810812,
    0.0,
    0.03075324199611727,
    0.0,
];

/// N integrands evaluated at the [`NP`] lanes `t` of one interval; `out[c][j]` = f_c(t[j]).
pub trait Integrand<const N: usize> {
    /// Every component is ≥ 0 (or NaN) everywhere: then Σ w|f| = Σ w f and the rule skips that sum.
    const NONNEGATIVE: bool = false;
    fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; N]);
    /// The lanes of two rules at once: lanes `i·NP..(i+1)·NP` of `t` and of each `out[c]` are
    /// rule i's. Each lane must be computed exactly as [`Integrand::eval`] computes it (the same
    /// operations in the same order), so pairing rules never changes a bit; it only gives the
    /// CPU twice the independent work per loop. The default evaluates the two halves in turn.
    fn eval_pair(&mut self, t: &[f64; NP2], out: &mut [[f64; NP2]; N]) {
        let mut half = [[0.0; NP]; N];
        for i in 0..2 {
            let ti: &[f64; NP] = t[i * NP..(i + 1) * NP].try_into().expect("NP lanes");
            self.eval(ti, &mut half);
            for (o, h) in out.iter_mut().zip(&half) {
                o[i * NP..(i + 1) * NP].copy_from_slice(h);
            }
        }
    }
}

/// Per-component tolerances: component c is done when its error ≤ max(rtol[c]·|I_c|, atol[c]).
#[derive(Debug, Clone, Copy)]
pub struct Tolerance<const N: usize> {
    pub rtol: [f64; N],
    pub atol: [f64; N],
}

#[derive(Debug, Clone, Copy)]
struct Interval<const N: usize> {
    a: f64,
    b: f64,
    value: [f64; N],
    error: [f64; N],
}

/// Scratch space for [`integrate`], reused to avoid allocation per integral.
#[derive(Debug, Clone)]
pub struct Workspace<const N: usize> {
    intervals: Vec<Interval<N>>,
    max_intervals: usize,
    values: [[f64; NP]; N],
    pair_values: [[f64; NP2]; N],
}

impl<const N: usize> Workspace<N> {
    pub fn new(max_intervals: usize) -> Self {
        let max_intervals = max_intervals.max(1);
        Workspace {
            intervals: Vec::with_capacity(max_intervals + 16),
            max_intervals,
            values: [[0.0; NP]; N],
            pair_values: [[0.0; NP2]; N],
        }
    }
}

/// The result of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate<const N: usize> {
    pub value: [f64; N],
    pub error: [f64; N],
    /// Number of intervals used in the end.
    pub intervals: usize,
    /// Number of rule evaluations ([`NP`] integrand lanes each) it took.
    pub rules: usize,
    /// Every component met its tolerance (false when `max_intervals` stopped the refinement).
    pub converged: bool,
}

const fn padded(w: &[f64; NK]) -> [f64; NP] {
    let mut out = [0.0; NP];
    let mut i = 0;
    while i < NK {
        out[i] = w[i];
        i += 1;
    }
    out
}

const NODES_P: [f64; NP] = padded(&NODES);
const KRONROD_P: [f64; NP] = padded(&KRONROD);
/// K31 − G15 weights: the difference of the two rules as one weighted sum.
const DIFF_P: [f64; NP] = {
    let (k, g) = (padded(&KRONROD), padded(&GAUSS));
    let mut out = [0.0; NP];
    let mut i = 0;
    while i < NP {
        out[i] = k[i] - g[i];
        i += 1;
    }
    out
};

/// Σ_j w[j]·f[j] by a fixed pairwise tree over the 32 lanes: lane j is added to lane j + 16,
/// then j + 8, then j + 4, and the last four as (0 + 2) + (1 + 3). Elementwise adds that
/// vectorise along the lanes, and the same bits whatever the SIMD width (the order of
/// operations is fixed here, not by the compiler). `f` is given as a function of the lane so
/// that the products feed the first adds directly: a row of products built first and summed
/// after made the compiler shuffle whole rows between registers.
#[inline(always)]
fn tree_sum(w: &[f64; NP], f: impl Fn(usize) -> f64) -> f64 {
    let mut s = [0.0; 16];
    for j in 0..16 {
        s[j] = w[j] * f(j) + w[j + 16] * f(j + 16);
    }
    for j in 0..8 {
        s[j] += s[j + 8];
    }
    for j in 0..4 {
        s[j] += s[j + 4];
    }
    (s[0] + s[2]) + (s[1] + s[3])
}

/// The rule's lanes on [a, b]: the 31 nodes, then the centre (the padding lane).
#[inline(always)]
fn lanes(a: f64, b: f64, t: &mut [f64]) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    for (tj, x) in t.iter_mut().zip(NODES_P.iter()) {
        *tj = c + h * x;
    }
}

#[inline(always)]
fn rule<const N: usize, F: Integrand<N>>(f: &mut F, a: f64, b: f64, fv: &mut [[f64; NP]; N]) -> Interval<N> {
    let mut t = [0.0; NP];
    lanes(a, b, &mut t);
    f.eval(&t, fv);
    let rows: [&[f64; NP]; N] = std::array::from_fn(|k| &fv[k]);
    finish::<N, F>(a, b, rows)
}

/// Two rules, on [a0, b0] and [a1, b1], from one [`Integrand::eval_pair`]: bitwise the two
/// [`rule`]s, with twice the independent work in flight (the rule's sums end in short
/// dependency chains that one rule alone leaves the CPU waiting on).
#[inline(always)]
fn rule_pair<const N: usize, F: Integrand<N>>(
    f: &mut F,
    (a0, b0): (f64, f64),
    (a1, b1): (f64, f64),
    fv: &mut [[f64; NP2]; N],
) -> [Interval<N>; 2] {
    let mut t = [0.0; NP2];
    lanes(a0, b0, &mut t[..NP]);
    lanes(a1, b1, &mut t[NP..]);
    f.eval_pair(&t, fv);
    let half = |i: usize| -> [&[f64; NP]; N] {
        std::array::from_fn(|k| fv[k][i * NP..(i + 1) * NP].try_into().expect("NP lanes"))
    };
    [finish::<N, F>(a0, b0, half(0)), finish::<N, F>(a1, b1, half(1))]
}

/// The rule's value and error estimate on [a, b] from the integrand's values `fv` at its lanes.
#[inline(always)]
fn finish<const N: usize, F: Integrand<N>>(a: f64, b: f64, fv: [&[f64; NP]; N]) -> Interval<N> {
    let h = 0.5 * (b - a);
    let ah = h.abs();
    let mut value = [0.0; N];
    let mut error = [0.0; N];
    for k in 0..N {
        let f = fv[k];
        let rk = tree_sum(&KRONROD_P, |j| f[j]);
        // K31 − G15 in one sum (weights differenced exactly in the constants' precision).
        let diff = tree_sum(&DIFF_P, |j| f[j]);
        let mean = 0.5 * rk;
        let dev = tree_sum(&KRONROD_P, |j| (f[j] - mean).abs());
        let rabs = if F::NONNEGATIVE { rk } else { tree_sum(&KRONROD_P, |j| f[j].abs()) };
        value[k] = rk * h;
        error[k] = scaled_error(diff * h, dev * ah, rabs * ah);
    }
    Interval { a, b, value, error }
}

/// QUADPACK's estimate from the rule difference, the rule's |f − mean| sum and its |f| sum (all
/// already scaled by the half-width). Branch-free, so that the components' estimates vectorise.
#[inline(always)]
fn scaled_error(diff: f64, rasc: f64, rabs: f64) -> f64 {
    let err = diff.abs();
    // err = resasc · min(1, (200 err / resasc)^1.5). The factor 200 is not slack to trade
    // for speed on the metrics' integrands: docs/accuracy.md measures smaller ones.
    let x = 200.0 * err / rasc;
    let scaled = rasc * (x * x.sqrt()).min(1.0);
    let err = if rasc != 0.0 && err != 0.0 { scaled } else { err };
    // Rounding floor: never claim more than ~50 ulps of the absolute integrand.
    err.max(50.0 * f64::EPSILON * rabs)
}

/// Integrates N functions over [breaks[0], breaks[last]], starting from the pieces between
/// consecutive `breaks` (put known kinks there), bisecting adaptively. [`Estimate::rules`]
/// counts the rule evaluations.
#[inline(always)]
pub fn integrate<const N: usize, F: Integrand<N>>(
    f: &mut F,
    breaks: &[f64],
    tol: &Tolerance<N>,
    ws: &mut Workspace<N>,
) -> Estimate<N> {
    ws.intervals.clear();
    let mut rules = 0;
    // The starting pieces, two rules at a time (in order, so the partition is as before).
    let mut pending: Option<(f64, f64)> = None;
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            match pending.take() {
                None => pending = Some((w[0], w[1])),
                Some(p) => {
                    let [l, r] = rule_pair(f, p, (w[0], w[1]), &mut ws.pair_values);
                    ws.intervals.push(l);
                    ws.intervals.push(r);
                    rules += 2;
                }
            }
        }
    }
    if let Some((a, b)) = pending {
        ws.intervals.push(rule(f, a, b, &mut ws.values));
        rules += 1;
    }
    loop {
        let mut value = [0.0; N];
        let mut error = [0.0; N];
        for iv in &ws.intervals {
            for k in 0..N {
                value[k] += iv.value[k];
                error[k] += iv.error[k];
            }
        }
        let mut bound = [0.0; N];
        let mut done = true;
        for k in 0..N {
            bound[k] = (tol.rtol[k] * value[k].abs()).max(tol.atol[k]);
            done &= error[k] <= bound[k];
        }
        let n = ws.intervals.len();
        if done || n >= ws.max_intervals {
            return Estimate { value, error, intervals: n, rules, converged: done };
        }
        // Bisect the interval that contributes most to the worst relative excess.
        let mut worst = 0;
        let mut worst_score = -1.0;
        for (i, iv) in ws.intervals.iter().enumerate() {
            let mut score: f64 = 0.0;
            for k in 0..N {
                if error[k] > bound[k] {
                    score = score.max(iv.error[k] / bound[k].max(f64::MIN_POSITIVE));
                }
            }
            if score > worst_score {
                worst_score = score;
                worst = i;
            }
        }
        let iv = ws.intervals[worst];
        let m = 0.5 * (iv.a + iv.b);
        if !(m > iv.a && m < iv.b) {
            // The interval can no longer be split in floating point.
            return Estimate { value, error, intervals: n, rules, converged: false };
        }
        let [left, right] = rule_pair(f, (iv.a, m), (m, iv.b), &mut ws.pair_values);
        ws.intervals[worst] = left;
        ws.intervals.push(right);
        rules += 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Monomials;
    impl Integrand<47> for Monomials {
        fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 47]) {
            for (k, row) in out.iter_mut().enumerate() {
                for j in 0..NP {
                    row[j] = t[j].powi(k as i32);
                }
            }
        }
    }

    #[test]
    fn kronrod_rule_is_exact_to_degree_46_and_gauss_to_29() {
        // The rule constants are typed in: exactness on monomials catches any wrong digit.
        let iv = rule(&mut Monomials, 0.0, 1.0, &mut [[0.0; NP]; 47]);
        for k in 0..47 {
            let exact = 1.0 / (k as f64 + 1.0);
            assert!((iv.value[k] - exact).abs() < 4e-16, "K31 on t^{k}: {}", iv.value[k]);
        }
        let mut g = [0.0; 30];
        for (k, gk) in g.iter_mut().enumerate() {
            for j in 0..NK {
                *gk += 0.5 * GAUSS[j] * (0.5 + 0.5 * NODES[j]).powi(k as i32);
            }
            assert!((*gk - 1.0 / (k as f64 + 1.0)).abs() < 4e-16, "G15 on t^{k}");
        }
        assert!((KRONROD.iter().sum::<f64>() - 2.0).abs() < 1e-15);
    }

    struct Peak;
    impl Peak {
        fn lanes<const L: usize>(t: &[f64; L], out: &mut [f64; L]) {
            for j in 0..L {
                out[j] = 1.0 / ((t[j] - 0.3).powi(2) + 1e-6);
            }
        }
    }
    impl Integrand<1> for Peak {
        fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 1]) {
            Peak::lanes(t, &mut out[0]);
        }
        fn eval_pair(&mut self, t: &[f64; NP2], out: &mut [[f64; NP2]; 1]) {
            Peak::lanes(t, &mut out[0]);
        }
    }

    /// Peak with the trait's default `eval_pair` (two `eval`s), and a sign change so that the
    /// |f| sum of a signed integrand is exercised too.
    struct SignedPeak;
    impl Integrand<2> for SignedPeak {
        fn eval(&mut self, t: &[f64; NP], out: &mut [[f64; NP]; 2]) {
            for j in 0..NP {
                out[0][j] = 1.0 / ((t[j] - 0.3).powi(2) + 1e-6);
                out[1][j] = (t[j] - 0.61).sin() * (3.0 * t[j]).exp();
            }
        }
    }

    #[test]
    fn a_rule_pair_is_bitwise_the_two_rules() {
        let bits = |iv: &Interval<2>| {
            (iv.a.to_bits(), iv.b.to_bits(), iv.value.map(f64::to_bits), iv.error.map(f64::to_bits))
        };
        let pieces = [(0.0, 0.5), (0.5, 1.0), (0.25, 0.3125), (0.9, 0.95), (1.0 / 3.0, 0.7), (0.0, 1e-9)];
        for p in pieces {
            for q in pieces {
                let [l, r] = rule_pair(&mut SignedPeak, p, q, &mut [[0.0; NP2]; 2]);
                let mut fv = [[0.0; NP]; 2];
                assert_eq!(bits(&l), bits(&rule(&mut SignedPeak, p.0, p.1, &mut fv)));
                assert_eq!(bits(&r), bits(&rule(&mut SignedPeak, q.0, q.1, &mut fv)));
                // And with an integrand's own 2·NP-lane loop.
                let [l, r] = rule_pair(&mut Peak, p, q, &mut [[0.0; NP2]; 1]);
                let (l1, r1) = (
                    rule(&mut Peak, p.0, p.1, &mut [[0.0; NP]; 1]),
                    rule(&mut Peak, q.0, q.1, &mut [[0.0; NP]; 1]),
                );
                assert_eq!(
                    (l.value[0].to_bits(), l.error[0].to_bits()),
                    (l1.value[0].to_bits(), l1.error[0].to_bits())
                );
                assert_eq!(
                    (r.value[0].to_bits(), r.error[0].to_bits()),
                    (r1.value[0].to_bits(), r1.error[0].to_bits())
                );
            }
        }
    }

    #[test]
    fn adaptive_refinement_reaches_a_sharp_peak() {
        let mut ws = Workspace::new(400);
        let tol = Tolerance { rtol: [1e-12], atol: [0.0] };
        let est = integrate(&mut Peak, &[0.0, 1.0], &tol, &mut ws);
        let exact = 1e3 * ((0.7f64 / 1e-3).atan() + (0.3f64 / 1e-3).atan());
        assert!(est.converged);
        assert!(((est.value[0] - exact) / exact).abs() < 1e-12, "{} vs {exact}", est.value[0]);
    }
}
