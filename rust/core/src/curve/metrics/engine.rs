//! The metrics engine of one curve: [`Metrics`], the requested [`Accuracy`], and
//! [`metrics_of`], which integrates both integrand groups adaptively.

use super::integrands::{Bending, Distance};
use super::torsion::torsion_breaks;
use crate::curve::polygon::Coefficients;
use crate::curve::quadrature::{integrate, Tolerance, Workspace};
use crate::geom::{dist, dot, norm};

/// Scratch for [`metrics_of`]: one quadrature workspace per integrand group.
#[derive(Debug, Clone)]
pub(crate) struct MetricsWorkspace {
    distance: Workspace<1>,
    bending: Workspace<4>,
}

impl MetricsWorkspace {
    pub(crate) fn new(max_intervals: usize) -> Self {
        MetricsWorkspace { distance: Workspace::new(max_intervals), bending: Workspace::new(max_intervals) }
    }
}

/// The integrated metrics of one curve (docs/design.md §2 step 3), all in the curve's parameter u.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// L = ∫ ||r'|| du.
    pub length: f64,
    /// O_κ = ∫ κ² du.
    pub curvature_energy: f64,
    /// O_J = ∫ ||r'''||² du (closed form).
    pub jerk_energy: f64,
    /// ∫ κ du.
    pub mean_curvature: f64,
    /// ∫ |τ| du.
    pub mean_abs_torsion: f64,
    /// O_d = ∫ Σ_i ||r - P_i|| du.
    pub distance_objective: f64,
}

impl Metrics {
    /// The six values in the order of the fields above (length, ∫κ², O_J, ∫κ, ∫|τ|, O_d).
    ///
    /// ```
    /// use opah_core::curve::Metrics;
    /// let m = Metrics { length: 1.0, distance_objective: 6.0, ..Metrics::default() };
    /// assert_eq!(m.values(), [1.0, 0.0, 0.0, 0.0, 0.0, 6.0]);
    /// ```
    pub fn values(&self) -> [f64; 6] {
        [
            self.length,
            self.curvature_energy,
            self.jerk_energy,
            self.mean_curvature,
            self.mean_abs_torsion,
            self.distance_objective,
        ]
    }
}

/// Accuracy requested of the quadrature; see [`Accuracy::batch`], [`Accuracy::fast`] and
/// [`Accuracy::single`].
#[derive(Debug, Clone, Copy)]
pub struct Accuracy {
    /// Relative (and absolute) tolerance of (length, ∫κ², ∫κ, ∫|τ|, O_d).
    pub tol: Tolerance<5>,
    pub max_intervals: usize,
    /// Start O_d from the halves of [0, 1] (true) or from [0, 1] itself (false: at the fast
    /// tier's tolerance one K31 rule on [0, 1] meets it for most samples).
    pub distance_from_halves: bool,
    /// Start (speed, κ², κ, |τ|) from the halves (true) or from [0, 1] (false; both are split
    /// further at τ's sign changes and near an end whose speed is small).
    pub bending_from_halves: bool,
}

impl Accuracy {
    /// Used by the batch sweeps: length to 1e-11 relative, ∫κ², ∫κ and O_d to 1e-8, ∫|τ| to 1e-6.
    pub fn batch() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-11, 1e-8, 1e-8, 1e-6, 1e-8], atol: [0.0; 5] },
            max_intervals: 200,
            distance_from_halves: true,
            bending_from_halves: true,
        }
    }
    /// The fast tier of the batches, for ranking: every integral to 1e-6 relative, O_d
    /// started from [0, 1]; the same error estimate as [`Accuracy::batch`].
    pub fn fast() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-6; 5], atol: [0.0; 5] },
            distance_from_halves: false,
            ..Accuracy::batch()
        }
    }
    /// Used for one curve: every integral to 1e-13 relative (length) or 1e-11 (the others).
    pub fn single() -> Self {
        Accuracy {
            tol: Tolerance { rtol: [1e-13, 1e-11, 1e-11, 1e-9, 1e-13], atol: [0.0; 5] },
            max_intervals: 2000,
            distance_from_halves: true,
            bending_from_halves: true,
        }
    }
}

/// What [`metrics_of`] did: rule evaluations of each integrand group, and whether every
/// component met its tolerance.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Work {
    pub(crate) bending_rules: usize,
    pub(crate) distance_rules: usize,
    pub(crate) converged: bool,
}

/// All integrated metrics of the curve with coefficients `coef` over polygon `points`.
///
/// Two integrand groups, each adaptive on its own partition of [0, 1] (every integral is
/// still one rule summed over one partition): Σ||r − P_i||, and (speed, κ², κ, |τ|).
#[inline(always)]
pub(crate) fn metrics_of(
    coef: &Coefficients,
    points: &[[f64; 3]; 4],
    jerk_energy: f64,
    acc: &Accuracy,
    ws: &mut MetricsWorkspace,
) -> (Metrics, bool, Work) {
    let (rt, at) = (&acc.tol.rtol, &acc.tol.atol);
    // O_d is smooth on [0, 1] (its square roots vanish only at the ends, where |r − P_0| and
    // |r − P_3| are t·√(…) and (1 − t)·√(…), analytic there).
    let tol = Tolerance { rtol: [rt[4]], atol: [at[4]] };
    let halves: &[f64] = if acc.distance_from_halves { &[0.0, 0.5, 1.0] } else { &[0.0, 1.0] };
    let di = integrate(&mut Distance { coef, points }, halves, &tol, &mut ws.distance);
    // The bending terms start from the halves (almost every sample needs them anyway) and are
    // split further at the sign changes of τ, where |τ| has a kink.
    let mut breaks = [0.0; 19];
    let n = torsion_breaks(coef, &mut breaks);
    let mut m = n + 2;
    // Where the end speed is small against the polygon's legs, κ peaks within a few percent
    // of that end; a break 5% from it saves the bisections the peak would cost (measured on
    // r_4 of Example 1 over the paper's box: 3.84 → 3.38 evaluations of the rule per sample).
    let legs = dist(&points[1], &points[0]) + dist(&points[2], &points[1]) + dist(&points[3], &points[2]);
    let mut end_speed = [0.0; 3];
    for (k, v) in end_speed.iter_mut().enumerate() {
        *v = coef[1][k] + 2.0 * coef[2][k] + 3.0 * coef[3][k] + 4.0 * coef[4][k];
    }
    let half = if acc.bending_from_halves { f64::NEG_INFINITY } else { f64::INFINITY };
    for (t, speed) in [(0.5, half), (0.05, norm(&coef[1])), (0.95, norm(&end_speed))] {
        if speed < 0.25 * legs && !breaks[..m].contains(&t) {
            breaks[m] = t;
            m += 1;
        }
    }
    breaks[..m].sort_unstable_by(f64::total_cmp);
    let mut bending = Bending::new(coef);
    let unscale = bending.unscale();
    let tol = Tolerance {
        rtol: [rt[0], rt[1], rt[2], rt[3]],
        atol: [at[0] / unscale[0], at[1] / unscale[1], at[2] / unscale[2], at[3] / unscale[3]],
    };
    let mut be = integrate(&mut bending, &breaks[..m], &tol, &mut ws.bending);
    for (v, u) in be.value.iter_mut().zip(unscale) {
        *v *= u;
    }
    (
        Metrics {
            length: be.value[0],
            curvature_energy: be.value[1],
            jerk_energy,
            mean_curvature: be.value[2],
            mean_abs_torsion: be.value[3],
            distance_objective: di.value[0],
        },
        di.converged && be.converged,
        Work { bending_rules: be.rules, distance_rules: di.rules, converged: di.converged && be.converged },
    )
}

/// ∫||r'''||² from the two top power coefficients: r''' = 6 c3 + 24 c4 t.
#[inline]
pub(crate) fn jerk_energy_of(c: &Coefficients) -> f64 {
    36.0 * dot(&c[3], &c[3]) + 144.0 * dot(&c[3], &c[4]) + 192.0 * dot(&c[4], &c[4])
}
