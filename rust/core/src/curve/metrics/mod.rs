//! The integrated metrics of a curve, and of many shape samples on one polygon in parallel.
//!
//! - [`integrands`]: the two integrand groups (Σ‖r − P_i‖; speed, κ², κ, |τ|);
//! - [`torsion`]: the sign changes of τ, where |τ| has a kink (breakpoints of the partition);
//! - [`engine`]: [`Metrics`], [`Accuracy`] and the adaptive integration of one curve;
//! - [`smoothness`]: the geometric metrics arc-length jerk J and max κ, on demand;
//! - [`per_polygon`]: the same batches over rows that each carry their own polygon;
//! - this file: the batch driver, the accuracy tiers and the work counters.
//!
//! Each sample's result depends only on its own λ, so the output is bitwise the same
//! whatever the number of threads. Memory is O(S): one [`Metrics`] per sample.

pub(crate) mod engine;
pub(crate) mod integrands;
pub mod per_polygon;
pub mod smoothness;
pub(crate) mod torsion;

pub use engine::{Accuracy, Metrics};
pub use per_polygon::{
    batch_jerk_energy_per_polygon, batch_metrics_per_polygon, batch_smoothness_per_polygon, polygons_of_rows,
};
pub use smoothness::{batch_smoothness, Smoothness};

use multiversion::multiversion;
use rayon::prelude::*;

use crate::cancel::Cancel;
use crate::curve::polygon::Polygon;
use crate::curve::quadrature::NP;
use crate::curve::shape::Domain;
use crate::error::{Error, Result};
use engine::{jerk_energy_of, metrics_of, MetricsWorkspace};
use integrands::{BENDING_SQRT_DIV, DISTANCE_SQRT_DIV};

/// Checks every row of `shapes` against `domain`, naming the first bad row.
pub fn check_shapes(shapes: &[[f64; 3]], domain: Domain) -> Result<()> {
    let accepted = domain.accepted_box();
    match shapes.iter().position(|s| !accepted.contains(s)) {
        Some(i) => domain.check("shapes", &shapes[i]).map_err(|e| e.in_row(i)),
        None => Ok(()),
    }
}

/// How accurately a batch integrates: today's accuracy, or a faster tier for ranking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AccuracyTier {
    /// Length to 1e-11 relative; ∫κ², ∫κ and O_d to 1e-8; ∫|τ| to 1e-6 ([`Accuracy::batch`]).
    #[default]
    Default,
    /// Every integral to 1e-6 relative ([`Accuracy::fast`]): enough to rank curves whose
    /// objectives differ in the sixth digit; not for reporting lengths to 11 digits.
    Fast,
}

impl AccuracyTier {
    /// The names the binding takes: `"default"` and `"fast"`.
    pub const NAMES: [&'static str; 2] = ["default", "fast"];

    /// The tier called `name` (one of [`AccuracyTier::NAMES`]).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "default" => Ok(AccuracyTier::Default),
            "fast" => Ok(AccuracyTier::Fast),
            other => Err(Error::invalid(
                "accuracy",
                format!("unknown tier {other:?}; expected \"default\" or \"fast\""),
            )),
        }
    }

    /// The tolerances and error control of the tier.
    pub fn accuracy(self) -> Accuracy {
        match self {
            AccuracyTier::Default => Accuracy::batch(),
            AccuracyTier::Fast => Accuracy::fast(),
        }
    }
}

/// Metrics of the curves r(·; λ_s) on `polygon` for every row λ_s of `shapes`.
///
/// # Arguments
/// * `polygon` - the control polygon.
/// * `shapes` - S shape parameters.
/// * `domain` - the box every λ must lie in.
///
/// # Returns
/// One [`Metrics`] per row, in order, at [`Accuracy::batch`].
///
/// # Example
/// ```
/// use opah_core::curve::{batch_metrics, Domain, Polygon};
/// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let m = batch_metrics(&p, &[[0.0; 3], [0.5, 0.5, 0.5]], Domain::Nonnegative).unwrap();
/// assert_eq!(m.len(), 2);
/// assert!(m[0].length > 3.0); // longer than the chord
/// ```
pub fn batch_metrics(polygon: &Polygon, shapes: &[[f64; 3]], domain: Domain) -> Result<Vec<Metrics>> {
    batch_metrics_cancellable(polygon, shapes, domain, &Cancel::new())
}

/// The jerk energy ∫₀¹ ‖r‴‖² dt of every curve r(·; λ_s) on `polygon`: closed form, the
/// same bits as [`batch_metrics`]'s `jerk_energy`, for a bound that needs only it (a plan's
/// screening bound of OP). One thread: a few dozen operations per row.
///
/// # Example
/// ```
/// use opah_core::curve::{batch_jerk_energy, batch_metrics, Domain, Polygon};
/// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
/// let s = [[0.0; 3], [0.5, -0.5, 1.5]];
/// let j = batch_jerk_energy(&p, &s, Domain::Nonnegative).unwrap();
/// let m = batch_metrics(&p, &s, Domain::Nonnegative).unwrap();
/// assert_eq!(j, [m[0].jerk_energy, m[1].jerk_energy]);
/// ```
pub fn batch_jerk_energy(polygon: &Polygon, shapes: &[[f64; 3]], domain: Domain) -> Result<Vec<f64>> {
    check_shapes(shapes, domain)?;
    Ok(shapes.iter().map(|s| jerk_energy_of(&polygon.coefficients(s))).collect())
}

/// [`batch_metrics`] that stops with [`Error::Cancelled`] once `cancel` is cancelled. The
/// token is polled once per chunk of [`CHUNK`] samples.
pub fn batch_metrics_cancellable(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    domain: Domain,
    cancel: &Cancel,
) -> Result<Vec<Metrics>> {
    batch_metrics_with(polygon, shapes, domain, AccuracyTier::Default, cancel)
}

/// [`batch_metrics_cancellable`] at the accuracy `tier`. Bitwise the same for any number of
/// threads, at either tier.
pub fn batch_metrics_with(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    domain: Domain,
    tier: AccuracyTier,
    cancel: &Cancel,
) -> Result<Vec<Metrics>> {
    check_shapes(shapes, domain)?;
    let acc = tier.accuracy();
    let mut out = vec![Metrics::default(); shapes.len()];
    out.par_chunks_mut(CHUNK).zip(shapes.par_chunks(CHUNK)).try_for_each(|(o, s)| {
        cancel.check()?;
        metrics_chunk(polygon, s, o, &acc);
        Ok(())
    })?;
    Ok(out)
}

/// The quadrature work of a batch: rule evaluations of each integrand group over all samples.
/// Each rule evaluates its integrands on [`NP`] lanes; the counts of square roots and divisions
/// follow from the integrands' own per-lane counts (what bounds the batch's speed: the bench's
/// roofline line compares them with the machine's sqrt and div throughput).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchWork {
    pub samples: usize,
    pub bending_rules: usize,
    pub distance_rules: usize,
    /// Samples whose every integral met its tolerance (the rest stopped at the interval cap).
    pub converged: usize,
}

impl BatchWork {
    /// Adds the counts of another batch (the work of several batches as one).
    pub fn add(&mut self, other: &BatchWork) {
        self.samples += other.samples;
        self.bending_rules += other.bending_rules;
        self.distance_rules += other.distance_rules;
        self.converged += other.converged;
    }
    fn per_sample(&self, rules: usize) -> f64 {
        rules as f64 / self.samples.max(1) as f64
    }
    pub fn bending_rules_per_sample(&self) -> f64 {
        self.per_sample(self.bending_rules)
    }
    pub fn distance_rules_per_sample(&self) -> f64 {
        self.per_sample(self.distance_rules)
    }
    /// Vector square roots per sample (lanes × per-lane count, the padding lane included).
    pub fn sqrt_per_sample(&self) -> f64 {
        self.per_sample(
            NP * (self.bending_rules * BENDING_SQRT_DIV[0] + self.distance_rules * DISTANCE_SQRT_DIV[0]),
        )
    }
    /// Vector divisions per sample.
    pub fn div_per_sample(&self) -> f64 {
        self.per_sample(
            NP * (self.bending_rules * BENDING_SQRT_DIV[1] + self.distance_rules * DISTANCE_SQRT_DIV[1]),
        )
    }
}

/// The work [`batch_metrics_with`] does on `shapes` at `tier` (one thread, same computation;
/// the shapes are not checked against a domain).
pub fn batch_work(polygon: &Polygon, shapes: &[[f64; 3]], tier: AccuracyTier) -> BatchWork {
    let acc = tier.accuracy();
    let mut ws = MetricsWorkspace::new(acc.max_intervals);
    let mut w = BatchWork { samples: shapes.len(), ..Default::default() };
    for s in shapes {
        let coef = polygon.coefficients(s);
        let (_, _, work) = metrics_of(&coef, polygon.points(), jerk_energy_of(&coef), &acc, &mut ws);
        w.bending_rules += work.bending_rules;
        w.distance_rules += work.distance_rules;
        w.converged += usize::from(work.converged);
    }
    w
}

/// Samples per parallel task: large enough to amortise scheduling, small enough to balance.
pub const CHUNK: usize = 512;

/// The per-sample loop, compiled for several instruction sets and picked at run time, so the
/// node loops of the integrand vectorise (AVX2/AVX-512) where the CPU has them. IEEE results
/// do not depend on the vector width: no reassociation is allowed, so the output is the same.
fn metrics_chunk(polygon: &Polygon, shapes: &[[f64; 3]], out: &mut [Metrics], acc: &Accuracy) {
    metrics_chunk_in(polygon, shapes, out, acc, &mut MetricsWorkspace::new(acc.max_intervals));
}

/// [`metrics_chunk`] in the workspace `ws` (of `acc.max_intervals`), which a thread reuses
/// across chunks: the quadrature's scratch, which no value depends on.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
pub(crate) fn metrics_chunk_in(
    polygon: &Polygon,
    shapes: &[[f64; 3]],
    out: &mut [Metrics],
    acc: &Accuracy,
    ws: &mut MetricsWorkspace,
) {
    let points = polygon.points();
    for (o, shape) in out.iter_mut().zip(shapes) {
        let coef = polygon.coefficients(shape);
        *o = metrics_of(&coef, points, jerk_energy_of(&coef), acc, ws).0;
    }
}

#[cfg(test)]
mod tests {
    use super::torsion::torsion_breaks;
    use super::*;
    use crate::curve::bezier::{jet, Curve};
    use rand::{rngs::StdRng, Rng, SeedableRng};

    fn example1_r4() -> Polygon {
        Polygon::new(&[27.25, 9., 14., 22., 15., 12., 22., 14., 22., 37.25, 29., 29.], 3).unwrap()
    }

    /// A seeded, genuinely 3-D polygon whose torsion changes sign for many λ (unlike r_4).
    fn random_polygon(rng: &mut StdRng) -> Polygon {
        let flat: Vec<f64> = (0..12).map(|_| rng.random_range(-10.0..10.0)).collect();
        Polygon::new(&flat, 3).unwrap()
    }

    /// 2000 uniform λ in the paper's box, then 500 near-singular ones (λ3 ∈ [2.99, 3): the end
    /// speed (3 − λ3)·|P3 − P2| nearly vanishes and κ spikes at t = 1).
    fn samples(rng: &mut StdRng) -> Vec<[f64; 3]> {
        let mut s: Vec<[f64; 3]> = (0..2000)
            .map(|_| [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)])
            .collect();
        s.extend((0..500).map(|_| {
            [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(2.99..3.0)]
        }));
        s.retain(|l| l[0] > -2.0 && l[1] > -1.0 && l[2] > -1.0);
        s
    }

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            ((a - b) / b).abs()
        }
    }

    #[test]
    fn batch_metrics_match_the_tight_single_curve_metrics() {
        // The batch requests rtol 1e-11 (length), 1e-8 (κ², κ, O_d) and 1e-6 (|τ|), and the test
        // holds it to exactly that. QUADPACK's error estimate is an estimate, not a bound, but
        // it is conservative here: the worst errors measured are ≥ 10× below the requests
        // (length ~1e-15, κ² ~1e-9 near λ3 = 3). The reference, Curve::metrics at
        // Accuracy::single (1e-13 / 1e-11 / 1e-9), is ≥ 100× tighter, so its own error cannot
        // decide the outcome; it is checked against an independent quadrature in the next test.
        let mut rng = StdRng::seed_from_u64(2022);
        let polygons = [example1_r4(), random_polygon(&mut rng)];
        for (pi, polygon) in polygons.iter().enumerate() {
            let shapes = samples(&mut rng);
            // Worst error / request per component (asserts every value finite and the closed-form
            // jerk energy equal to the single curve's), turned back into relative errors.
            let rtol = AccuracyTier::Default.accuracy().tol.rtol;
            let mut worst = worst_over_request(polygon, &shapes, AccuracyTier::Default);
            for (w, r) in worst.iter_mut().zip(rtol) {
                *w *= r;
            }
            println!(
                "polygon {pi}: worst relative errors: length {:.1e}, κ² {:.1e}, κ {:.1e}, |τ| {:.1e}, O_d {:.1e}",
                worst[0], worst[1], worst[2], worst[3], worst[4]
            );
            assert!(worst[0] <= 1e-11, "length {:e}", worst[0]);
            assert!(worst[1] <= 1e-8, "κ² {:e}", worst[1]);
            assert!(worst[2] <= 1e-8, "κ {:e}", worst[2]);
            assert!(worst[3] <= 1e-6, "|τ| {:e}", worst[3]);
            assert!(worst[4] <= 1e-8, "O_d {:e}", worst[4]);
        }
    }

    #[test]
    fn single_curve_metrics_match_an_independent_composite_gauss_legendre() {
        // 4000 panels of 5-point Gauss–Legendre on the public pointwise API (speed from
        // derivative, κ and τ from curvature/torsion): error ~ (1/4000)^10 · f^(10) for the
        // smooth integrands, and O(h²) = 6e-8 × |τ'| at a sign change of τ inside a panel;
        // tolerances 1e-10 (length, O_d), 1e-9 (κ², κ), 1e-6 (|τ|) leave room for that.
        let x = [
            0.0,
            0.538_469_310_105_683_1,
            -0.538_469_310_105_683_1,
            0.906_179_845_938_664,
            -0.906_179_845_938_664,
        ];
        let w = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let mut rng = StdRng::seed_from_u64(7);
        let polygons = [example1_r4(), random_polygon(&mut rng)];
        for polygon in &polygons {
            for _ in 0..6 {
                let s =
                    [rng.random_range(-1.9..0.9), rng.random_range(-0.9..1.9), rng.random_range(-0.9..2.5)];
                let c = Curve::new(polygon.clone(), s, Domain::Paper).unwrap();
                let panels = 4000;
                let mut sum = [0.0f64; 5];
                for p in 0..panels {
                    let (a, h) = (p as f64 / panels as f64, 0.5 / panels as f64);
                    for (xi, wi) in x.iter().zip(&w) {
                        let t = a + h * (1.0 + xi);
                        let d1 = c.derivative(t, 1).unwrap();
                        let r = c.point(t).unwrap();
                        let k = c.curvature(t).unwrap();
                        let dist: f64 = polygon
                            .points()
                            .iter()
                            .map(|q| {
                                ((r[0] - q[0]).powi(2) + (r[1] - q[1]).powi(2) + (r[2] - q[2]).powi(2)).sqrt()
                            })
                            .sum();
                        let f = [
                            (d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]).sqrt(),
                            k * k,
                            k,
                            c.torsion(t).unwrap().abs(),
                            dist,
                        ];
                        for (sk, fk) in sum.iter_mut().zip(f) {
                            *sk += wi * h * fk;
                        }
                    }
                }
                let m = c.metrics();
                let got = [
                    m.length,
                    m.curvature_energy,
                    m.mean_curvature,
                    m.mean_abs_torsion,
                    m.distance_objective,
                ];
                let tol = [1e-10, 1e-9, 1e-9, 1e-6, 1e-10];
                for k in 0..5 {
                    assert!(
                        rel(got[k], sum[k]) <= tol[k],
                        "λ = {s:?}, component {k}: {} vs {}",
                        got[k],
                        sum[k]
                    );
                }
            }
        }
    }

    #[test]
    fn batch_metrics_are_bitwise_independent_of_the_thread_count() {
        let mut rng = StdRng::seed_from_u64(11);
        let polygon = random_polygon(&mut rng);
        let shapes = samples(&mut rng);
        let many = batch_metrics(&polygon, &shapes, Domain::Paper).unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let one = pool.install(|| batch_metrics(&polygon, &shapes, Domain::Paper).unwrap());
        let bits = |m: &Metrics| m.values().map(f64::to_bits);
        assert!(many.iter().zip(&one).all(|(a, b)| bits(a) == bits(b)));
        // And the same as one curve at a time in the batch accuracy.
        let acc = Accuracy::batch();
        let mut ws = MetricsWorkspace::new(acc.max_intervals);
        for (m, s) in many.iter().zip(&shapes).step_by(97) {
            let coef = polygon.coefficients(s);
            let single = metrics_of(&coef, polygon.points(), jerk_energy_of(&coef), &acc, &mut ws).0;
            assert_eq!(bits(m), bits(&single));
        }
    }

    #[test]
    fn torsion_breaks_are_the_sign_changes_of_the_triple_product() {
        // g(t) = (r' × r'')·r''' from the jet (not the cubic's coefficients) on a fine grid: every
        // sign change found there must be matched by a break within the grid cell, and g must
        // change sign across each break. On the curves of a control polygon g keeps one sign on
        // (0, 1) for every λ tried (the brute scan finds none either), so the root finder is
        // exercised on generic quartic power forms.
        let mut rng = StdRng::seed_from_u64(5);
        let g = |c: &crate::curve::polygon::Coefficients, t: f64| {
            let [_, d1, d2, d3] = jet(c, t);
            let x =
                [d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]];
            x[0] * d3[0] + x[1] * d3[1] + x[2] * d3[2]
        };
        let mut total = 0;
        for _ in 0..300 {
            let mut c = [[0.0; 3]; 5];
            for v in c.iter_mut().flatten() {
                *v = rng.random_range(-10.0..10.0);
            }
            let mut breaks = [0.0; 19];
            let n = torsion_breaks(&c, &mut breaks);
            let grid = 4096;
            let mut changes = vec![];
            let mut g0 = g(&c, 0.0);
            for i in 1..=grid {
                let t = i as f64 / grid as f64;
                let g1 = g(&c, t);
                if g0 * g1 < 0.0 {
                    changes.push(t);
                }
                g0 = g1;
            }
            for t in &changes {
                assert!(
                    breaks[1..=n].iter().any(|b| (b - t).abs() <= 1.0 / grid as f64),
                    "missed {t}: {:?}",
                    &breaks[..n + 2]
                );
            }
            for b in &breaks[1..=n] {
                let (lo, hi) = (g(&c, b - 1e-7), g(&c, b + 1e-7));
                assert!(lo * hi <= 0.0, "no sign change at {b}");
            }
            assert!(breaks[..n + 2].windows(2).all(|w| w[0] < w[1]));
            total += n;
        }
        assert!(total > 50, "the random polygons must exercise the root finder ({total} breaks)");
    }

    #[test]
    fn cancelled_before_or_while_running() {
        let p = example1_r4();
        let few = vec![[0.5, 0.5, 0.5]; 4 * CHUNK];
        let cancel = Cancel::new();
        let whole = batch_metrics_cancellable(&p, &few, Domain::Nonnegative, &cancel).unwrap();
        assert_eq!(whole, batch_metrics(&p, &few, Domain::Nonnegative).unwrap());
        cancel.cancel();
        assert_eq!(batch_metrics_cancellable(&p, &few, Domain::Nonnegative, &cancel), Err(Error::Cancelled));
        // Seconds of work, cancelled after a few milliseconds from another thread.
        let many = vec![[0.5, 0.5, 0.5]; 1 << 20];
        let cancel = Cancel::new();
        let remote = cancel.clone();
        let t = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(5));
            remote.cancel();
        });
        assert_eq!(batch_metrics_cancellable(&p, &many, Domain::Nonnegative, &cancel), Err(Error::Cancelled));
        t.join().unwrap();
    }

    fn sci(v: &[f64]) -> String {
        v.iter().map(|x| format!("{x:.1e}")).collect::<Vec<_>>().join(", ")
    }

    /// Worst |batch − single| / request per component over `shapes` on `polygon` at `tier`
    /// (length, κ², κ, |τ|, O_d), the reference being Curve::metrics at Accuracy::single.
    /// Asserts on the way that every batch value is finite and that the closed-form jerk
    /// energy is the single curve's, bit for bit (the same code).
    fn worst_over_request(polygon: &Polygon, shapes: &[[f64; 3]], tier: AccuracyTier) -> [f64; 5] {
        let rtol = tier.accuracy().tol.rtol;
        let got = batch_metrics_with(polygon, shapes, Domain::Any, tier, &Cancel::new()).unwrap();
        let mut worst = [0.0f64; 5];
        for (m, s) in got.iter().zip(shapes) {
            let r = Curve::new(polygon.clone(), *s, Domain::Any).unwrap().metrics();
            let vals =
                [m.length, m.curvature_energy, m.mean_curvature, m.mean_abs_torsion, m.distance_objective];
            assert!(vals.iter().all(|v| v.is_finite()), "λ = {s:?}: {m:?}");
            assert_eq!(m.jerk_energy, r.jerk_energy, "jerk energy is closed form, the same code");
            let e = [
                rel(m.length, r.length),
                rel(m.curvature_energy, r.curvature_energy),
                rel(m.mean_curvature, r.mean_curvature),
                rel(m.mean_abs_torsion, r.mean_abs_torsion),
                rel(m.distance_objective, r.distance_objective),
            ];
            for k in 0..5 {
                assert!(e[k].is_finite(), "λ = {s:?}: {m:?}");
                worst[k] = worst[k].max(e[k] / rtol[k]);
            }
        }
        worst
    }

    #[test]
    fn fast_tier_meets_its_documented_tolerance() {
        // The fast tier requests 1e-6 relative for every integral (docs/accuracy.md) and is held
        // to exactly that, on the sample sets of the default tier's test (uniform λ in the
        // paper's box, and λ3 ∈ [2.99, 3) where κ spikes at t = 1), against the single-curve
        // accuracy (≥ 1000× tighter).
        let mut rng = StdRng::seed_from_u64(2023);
        let polygons = [example1_r4(), random_polygon(&mut rng)];
        for (pi, polygon) in polygons.iter().enumerate() {
            let shapes = samples(&mut rng);
            let worst = worst_over_request(polygon, &shapes, AccuracyTier::Fast);
            println!("polygon {pi}: fast tier, worst error / request (L, κ², κ, |τ|, O_d): {}", sci(&worst));
            assert!(worst.iter().all(|&w| w <= 1.0), "{worst:?}");
            // And it is a different, cheaper computation than the default tier.
            let (f, d) = (
                batch_work(polygon, &shapes, AccuracyTier::Fast),
                batch_work(polygon, &shapes, AccuracyTier::Default),
            );
            assert!(f.sqrt_per_sample() < d.sqrt_per_sample(), "{f:?} vs {d:?}");
            assert_eq!((f.converged, d.converged), (shapes.len(), shapes.len()));
        }
    }

    #[test]
    fn fast_tier_is_bitwise_independent_of_the_thread_count() {
        let mut rng = StdRng::seed_from_u64(12);
        let polygon = random_polygon(&mut rng);
        let shapes = samples(&mut rng);
        let run = || batch_metrics_with(&polygon, &shapes, Domain::Paper, AccuracyTier::Fast, &Cancel::new());
        let many = run().unwrap();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        assert_eq!(many, pool.install(run).unwrap());
    }

    #[test]
    fn accuracy_tiers_by_name() {
        for (name, tier) in AccuracyTier::NAMES.iter().zip([AccuracyTier::Default, AccuracyTier::Fast]) {
            assert_eq!(AccuracyTier::from_name(name), Ok(tier));
        }
        let e = AccuracyTier::from_name("exact").unwrap_err();
        assert_eq!(e.arg(), "accuracy");
        assert!(e.to_string().contains("\"exact\""), "{e}");
    }

    /// The survey behind docs/accuracy.md (run with `cargo test --release -- --ignored survey
    /// --nocapture`): worst error / request of both tiers over 40 seeded random polygons ×
    /// 1000 λ (a quarter of them near the singular corner λ3 → 3), and the work per sample.
    #[test]
    #[ignore]
    fn survey_of_the_tiers_error_over_request() {
        let mut rng = StdRng::seed_from_u64(99);
        let sets: Vec<(Polygon, Vec<[f64; 3]>)> = (0..40)
            .map(|_| {
                let polygon = random_polygon(&mut rng);
                let mut shapes: Vec<[f64; 3]> = (0..750)
                    .map(|_| {
                        [
                            rng.random_range(-2.0..1.0),
                            rng.random_range(-1.0..2.0),
                            rng.random_range(-1.0..3.0),
                        ]
                    })
                    .collect();
                shapes.extend((0..250).map(|_| {
                    [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(2.99..3.0)]
                }));
                shapes.retain(|l| l[0] > -2.0 && l[1] > -1.0 && l[2] > -1.0);
                (polygon, shapes)
            })
            .collect();
        for tier in [AccuracyTier::Default, AccuracyTier::Fast] {
            let mut worst = [0.0f64; 5];
            let mut work = BatchWork::default();
            for (polygon, shapes) in &sets {
                let w = worst_over_request(polygon, shapes, tier);
                for k in 0..5 {
                    worst[k] = worst[k].max(w[k]);
                }
                work.add(&batch_work(polygon, shapes, tier));
            }
            println!(
                "{tier:?}: worst error / request (L, κ², κ, |τ|, O_d) {}; {:.0} sqrt + {:.0} div per sample; {} of {} converged",
                sci(&worst),
                work.sqrt_per_sample(),
                work.div_per_sample(),
                work.converged,
                work.samples
            );
        }
        // The paper's r_4 over the bench's box: the work per sample of each tier.
        let polygon = example1_r4();
        let shapes: Vec<[f64; 3]> = (0..5000)
            .map(|_| [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)])
            .collect();
        for tier in [AccuracyTier::Default, AccuracyTier::Fast] {
            let w = batch_work(&polygon, &shapes, tier);
            let worst = worst_over_request(&polygon, &shapes, tier);
            println!(
                "r_4 {tier:?}: worst error / request {}; {:.0} sqrt + {:.0} div per sample",
                sci(&worst),
                w.sqrt_per_sample(),
                w.div_per_sample()
            );
        }
    }
}
