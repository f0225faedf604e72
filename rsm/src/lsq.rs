//! Least squares with a rank check, on nalgebra's QR decomposition.
//!
//! Columns are screened in model order by modified Gram–Schmidt: a column that lies in the span of
//! the columns kept before it (its residual norm below `RANK_TOL` of its own norm) is aliased and
//! left out, and the combination of earlier columns it equals is reported. The kept columns are
//! then of full rank and solved by QR, which never forms XᵀX.

use nalgebra::{DMatrix, DVector};

/// Relative residual norm below which a column counts as a combination of earlier ones. Coded
/// design columns are O(1), so 1e-8 separates exact aliasing (rounding noise, ~1e-15) from weak
/// but real information by many orders of magnitude.
pub const RANK_TOL: f64 = 1e-8;

/// The result of screening columns for aliasing.
#[derive(Debug, Clone)]
pub struct Screen {
    /// Indices of the independent columns, in order.
    pub kept: Vec<usize>,
    /// Each left-out column with the kept columns (index, coefficient) it equals.
    pub aliased: Vec<(usize, Vec<(usize, f64)>)>,
}

/// Screens the columns of `x` in order; see the module documentation.
pub fn screen(x: &DMatrix<f64>) -> Screen {
    let n = x.nrows();
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    let mut aliased_cols = Vec::new();
    for j in 0..x.ncols() {
        let col = x.column(j).into_owned();
        let norm = col.norm();
        let mut r = col.clone();
        for q in &basis {
            let c = q.dot(&r);
            r -= q * c;
        }
        if norm == 0.0 || r.norm() <= RANK_TOL * norm.max(1.0) || basis.len() >= n {
            aliased_cols.push(j);
        } else {
            let rn = r.norm();
            basis.push(r / rn);
            kept.push(j);
        }
    }
    let aliased = aliased_cols
        .into_iter()
        .map(|j| {
            let xk = x.select_columns(&kept);
            let target = x.column(j).into_owned();
            let combo = solve(&xk, &target)
                .map(|s| {
                    s.beta.iter().enumerate().filter(|(_, b)| b.abs() > 1e-6).map(|(i, b)| (kept[i], *b)).collect()
                })
                .unwrap_or_default();
            (j, combo)
        })
        .collect();
    Screen { kept, aliased }
}

/// A full-rank least-squares solution.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Coefficients, one per column.
    pub beta: DVector<f64>,
    /// (XᵀX)⁻¹, the unscaled covariance of the coefficients.
    pub xtx_inv: DMatrix<f64>,
    /// Fitted values Xβ.
    pub fitted: DVector<f64>,
    /// Diagonal of the hat matrix X(XᵀX)⁻¹Xᵀ.
    pub leverage: DVector<f64>,
}

/// Solves min ‖Xβ − y‖ for `x` of full column rank with at least as many rows as columns; `None`
/// when R has a zero on its diagonal (callers screen columns first, so this means a bug upstream or
/// a degenerate matrix).
pub fn solve(x: &DMatrix<f64>, y: &DVector<f64>) -> Option<Solution> {
    let (n, p) = x.shape();
    if p == 0 || n < p {
        return None;
    }
    let qr = x.clone().qr();
    let q = qr.q();
    let r = qr.r();
    if (0..p).any(|i| r[(i, i)].abs() < 1e-12) {
        return None;
    }
    let qty = q.transpose() * y;
    let beta = r.solve_upper_triangular(&qty)?;
    let r_inv = r.solve_upper_triangular(&DMatrix::identity(p, p))?;
    let xtx_inv = &r_inv * r_inv.transpose();
    let fitted = x * &beta;
    let leverage = DVector::from_iterator(n, (0..n).map(|i| q.row(i).norm_squared()));
    Some(Solution { beta, xtx_inv, fitted, leverage })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_is_recovered_with_unit_leverage_sum() {
        let x = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0]);
        let y = DVector::from_vec(vec![1.0, 3.0, 5.0, 7.0]);
        let s = solve(&x, &y).unwrap();
        assert!((s.beta[0] - 1.0).abs() < 1e-12 && (s.beta[1] - 2.0).abs() < 1e-12);
        // The hat matrix is a projection of rank p: its trace is the number of columns.
        assert!((s.leverage.sum() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_column_equal_to_another_is_screened_out_and_named() {
        // Third column = 2 × second: aliased.
        let x = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 2.0, 1.0, -1.0, -2.0, 1.0, 0.0, 0.0]);
        let s = screen(&x);
        assert_eq!(s.kept, vec![0, 1]);
        assert_eq!(s.aliased.len(), 1);
        let (j, combo) = &s.aliased[0];
        assert_eq!(*j, 2);
        assert_eq!(combo.len(), 1);
        assert_eq!(combo[0].0, 1);
        assert!((combo[0].1 - 2.0).abs() < 1e-9);
    }
}
