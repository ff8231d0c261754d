//! A uniform grid of cells over a box of λ, and the per-sample lookup in it.
//!
//! A sweep certifies whole cells of λ at once (`opah.engine.cells`); every block then asks,
//! for each of its λ rows, which cell holds it. That is a few operations per row, too few to
//! pay numpy's per-call overhead on rows of three, so it runs here.

use crate::error::{Error, Result};

/// `n³` equal cells over the closed box `[low, high]`, indexed `(i·n + j)·n + k`.
///
/// # Example
/// ```
/// use opah_core::cells::CellGrid;
/// let grid = CellGrid::new([0.0; 3], [1.0; 3], 4).unwrap();
/// assert_eq!(grid.index(&[0.0, 0.0, 0.3]), Some(1));
/// assert_eq!(grid.index(&[1.0, 1.0, 1.0]), Some(63)); // the box is closed
/// assert_eq!(grid.index(&[0.5, 1.5, 0.5]), None);
/// ```
#[derive(Clone, Debug)]
pub struct CellGrid {
    low: [f64; 3],
    scale: [f64; 3],
    n: usize,
}

impl CellGrid {
    /// The grid of `n` cells per axis; `low < high` finite, `1 ≤ n ≤ 2^20`.
    pub fn new(low: [f64; 3], high: [f64; 3], n: usize) -> Result<Self> {
        if !(1..=1 << 20).contains(&n) {
            return Err(Error::invalid("n", format!("must be in 1..=2^20, got {n}")));
        }
        let mut scale = [0.0; 3];
        for k in 0..3 {
            let (a, b) = (low[k], high[k]);
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(Error::invalid("low, high", format!("need finite low < high, got {a}, {b}")));
            }
            scale[k] = n as f64 / (b - a);
        }
        Ok(CellGrid { low, scale, n })
    }

    /// Cells per axis.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The flat index of the cell holding `lam`, or None outside the box (or for NaN).
    #[inline]
    pub fn index(&self, lam: &[f64; 3]) -> Option<usize> {
        let n = self.n as f64;
        let mut flat = 0usize;
        for ((&l, &lo), &s) in lam.iter().zip(&self.low).zip(&self.scale) {
            let x = (l - lo) * s;
            if !(0.0..=n).contains(&x) {
                return None;
            }
            flat = flat * self.n + (x as usize).min(self.n - 1);
        }
        Some(flat)
    }
}

/// For each row of `shapes`, `verdict[cell]`; `outside` for rows outside the box. `verdict`
/// holds one value per cell (`n³`).
pub fn lookup(grid: &CellGrid, verdict: &[i8], outside: i8, shapes: &[[f64; 3]]) -> Result<Vec<i8>> {
    let cells = grid.n.pow(3);
    if verdict.len() != cells {
        return Err(Error::shape("verdict", format!("({cells},)"), format!("({},)", verdict.len())));
    }
    Ok(shapes.iter().map(|lam| grid.index(lam).map_or(outside, |c| verdict[c])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_is_the_floor_of_the_scaled_offset() {
        let grid = CellGrid::new([-2.0, -1.0, -1.0], [1.0, 2.0, 3.0], 32).unwrap();
        let mut state = 1u64;
        for _ in 0..10_000 {
            let mut lam = [0.0; 3];
            let mut want = 0usize;
            for (k, (lo, hi)) in [(-2.0, 1.0), (-1.0, 2.0), (-1.0, 3.0)].into_iter().enumerate() {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                lam[k] = lo + u * (hi - lo);
                want = want * 32 + (((lam[k] - lo) / (hi - lo) * 32.0).floor() as usize).min(31);
            }
            assert_eq!(grid.index(&lam), Some(want));
        }
        assert_eq!(grid.index(&[f64::NAN, 0.0, 0.0]), None);
        assert_eq!(grid.index(&[-2.0 - 1e-12, 0.0, 0.0]), None);
    }

    #[test]
    fn bad_grids_and_tables_are_errors() {
        assert!(CellGrid::new([0.0; 3], [1.0, 0.0, 1.0], 4).is_err());
        assert!(CellGrid::new([0.0; 3], [1.0; 3], 0).is_err());
        let grid = CellGrid::new([0.0; 3], [1.0; 3], 2).unwrap();
        assert!(lookup(&grid, &[0; 7], 0, &[]).is_err());
        let v = lookup(&grid, &[1, 2, 3, 4, 5, 6, 7, 8], -1, &[[0.9; 3], [2.0; 3], [0.1; 3]]).unwrap();
        assert_eq!(v, [8, -1, 1]);
    }
}
