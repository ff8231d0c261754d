//! Adaptive Gauss–Kronrod (7/15) quadrature of several integrands at once.
//!
//! Each interval is integrated with the 15-point Kronrod rule; |K15 − G7| with QUADPACK's
//! scaling (err = resasc · min(1, (200 |K15 − G7| / resasc)^1.5)) estimates its error. The
//! interval with the largest error relative to the tolerance is bisected until every
//! component meets max(rtol·|I|, atol) or `max_intervals` is reached. The integrand is asked
//! for all 15 nodes of an interval at once, so it can evaluate them in a vectorisable loop.
//! No allocation: the caller owns a [`Workspace`] and reuses it across integrals.

/// Kronrod nodes on [-1, 1], ascending; the odd positions (1, 3, ..., 13) are the 7 Gauss nodes.
pub const NODES: [f64; 15] = [
    -0.991_455_371_120_812_6,
    -0.949_107_912_342_758_5,
    -0.864_864_423_359_769_1,
    -0.741_531_185_599_394_4,
    -0.586_087_235_467_691_1,
    -0.405_845_151_377_397_2,
    -0.207_784_955_007_898_5,
    0.0,
    0.207_784_955_007_898_5,
    0.405_845_151_377_397_2,
    0.586_087_235_467_691_1,
    0.741_531_185_599_394_4,
    0.864_864_423_359_769_1,
    0.949_107_912_342_758_5,
    0.991_455_371_120_812_6,
];

/// Kronrod weights for [`NODES`].
pub const KRONROD: [f64; 15] = [
    0.022_935_322_010_529_225,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
    0.204_432_940_075_298_9,
    0.190_350_578_064_785_4,
    0.169_004_726_639_267_9,
    0.140_653_259_715_525_92,
    0.104_790_010_322_250_18,
    0.063_092_092_629_978_55,
    0.022_935_322_010_529_225,
];

/// Gauss weights for [`NODES`] (zero at the Kronrod-only nodes).
pub const GAUSS: [f64; 15] = [
    0.0,
    0.129_484_966_168_869_7,
    0.0,
    0.279_705_391_489_276_7,
    0.0,
    0.381_830_050_505_118_9,
    0.0,
    0.417_959_183_673_469_4,
    0.0,
    0.381_830_050_505_118_9,
    0.0,
    0.279_705_391_489_276_7,
    0.0,
    0.129_484_966_168_869_7,
    0.0,
];

/// N integrands evaluated at the 15 nodes `t` of one interval; `out[c][j]` = f_c(t[j]).
pub trait Integrand<const N: usize> {
    fn eval15(&mut self, t: &[f64; 15], out: &mut [[f64; 15]; N]);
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
}

impl<const N: usize> Workspace<N> {
    pub fn new(max_intervals: usize) -> Self {
        let max_intervals = max_intervals.max(1);
        Workspace { intervals: Vec::with_capacity(max_intervals + 16), max_intervals }
    }
}

/// The result of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate<const N: usize> {
    pub value: [f64; N],
    pub error: [f64; N],
    /// Number of intervals used in the end.
    pub intervals: usize,
    /// Every component met its tolerance (false when `max_intervals` stopped the refinement).
    pub converged: bool,
}

fn rule<const N: usize>(f: &mut impl Integrand<N>, a: f64, b: f64) -> Interval<N> {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut t = [0.0; 15];
    for (tj, x) in t.iter_mut().zip(NODES.iter()) {
        *tj = c + h * x;
    }
    let mut fv = [[0.0; 15]; N];
    f.eval15(&t, &mut fv);
    let mut value = [0.0; N];
    let mut error = [0.0; N];
    for k in 0..N {
        let row = &fv[k];
        let (mut rk, mut rg, mut rabs) = (0.0, 0.0, 0.0);
        for j in 0..15 {
            rk += KRONROD[j] * row[j];
            rg += GAUSS[j] * row[j];
            rabs += KRONROD[j] * row[j].abs();
        }
        let mean = 0.5 * rk;
        let mut rasc = 0.0;
        for j in 0..15 {
            rasc += KRONROD[j] * (row[j] - mean).abs();
        }
        let (rk, rabs, rasc) = (rk * h, rabs * h.abs(), rasc * h.abs());
        let mut err = ((rk - rg * h) * 1.0).abs();
        if rasc != 0.0 && err != 0.0 {
            err = rasc * (200.0 * err / rasc).powf(1.5).min(1.0);
        }
        // Rounding floor: never claim more than ~50 ulps of the absolute integrand.
        err = err.max(50.0 * f64::EPSILON * rabs);
        value[k] = rk;
        error[k] = err;
    }
    Interval { a, b, value, error }
}

/// Integrates N functions over [breaks[0], breaks[last]], starting from the pieces between
/// consecutive `breaks` (put known kinks there), bisecting adaptively.
pub fn integrate<const N: usize>(
    f: &mut impl Integrand<N>,
    breaks: &[f64],
    tol: &Tolerance<N>,
    ws: &mut Workspace<N>,
) -> Estimate<N> {
    ws.intervals.clear();
    for w in breaks.windows(2) {
        if w[1] > w[0] {
            ws.intervals.push(rule(f, w[0], w[1]));
        }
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
            return Estimate { value, error, intervals: n, converged: done };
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
            return Estimate { value, error, intervals: n, converged: false };
        }
        ws.intervals[worst] = rule(f, iv.a, m);
        ws.intervals.push(rule(f, m, iv.b));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Monomials;
    impl Integrand<23> for Monomials {
        fn eval15(&mut self, t: &[f64; 15], out: &mut [[f64; 15]; 23]) {
            for (k, row) in out.iter_mut().enumerate() {
                for j in 0..15 {
                    row[j] = t[j].powi(k as i32);
                }
            }
        }
    }

    #[test]
    fn kronrod_rule_is_exact_to_degree_22_and_gauss_to_13() {
        // The rule constants are typed in: exactness on monomials catches any wrong digit.
        let iv = rule(&mut Monomials, 0.0, 1.0);
        for k in 0..23 {
            let exact = 1.0 / (k as f64 + 1.0);
            assert!((iv.value[k] - exact).abs() < 4e-16, "K15 on t^{k}: {}", iv.value[k]);
        }
        let mut g = [0.0; 14];
        for (k, gk) in g.iter_mut().enumerate() {
            for j in 0..15 {
                *gk += 0.5 * GAUSS[j] * (0.5 + 0.5 * NODES[j]).powi(k as i32);
            }
            assert!((*gk - 1.0 / (k as f64 + 1.0)).abs() < 4e-16, "G7 on t^{k}");
        }
        assert!((KRONROD.iter().sum::<f64>() - 2.0).abs() < 1e-15);
    }

    struct Peak;
    impl Integrand<1> for Peak {
        fn eval15(&mut self, t: &[f64; 15], out: &mut [[f64; 15]; 1]) {
            for j in 0..15 {
                out[0][j] = 1.0 / ((t[j] - 0.3).powi(2) + 1e-6);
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
