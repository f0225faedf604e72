//! A run table: named numeric columns, one row per run (the shape of the paper's Tables 3 and 4).
//!
//! Cells arrive as text (from a CSV file, a form, a database row) and are checked here, so every
//! front end reports a bad cell the same way: by row, column and reason.

use crate::error::{Result, RsmError};
use serde::{Deserialize, Serialize};

/// Names of columns that number runs rather than describe them; they are never factors.
pub const INDEX_COLUMNS: &[&str] = &["run", "std", "order", "id", "no", "no.", "#", "run_order", "std_order"];

/// A validated table of finite numbers with unique column names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunTable {
    /// Column names, unique, in file order.
    pub columns: Vec<String>,
    /// Rows of finite values, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl RunTable {
    /// Parses text cells. `rows[i]` is data row `i + 1`, which is line `i + 2` of a CSV file with a header.
    pub fn from_text(columns: Vec<String>, rows: Vec<Vec<String>>) -> Result<Self> {
        let columns: Vec<String> = columns.into_iter().map(|c| c.trim().to_string()).collect();
        for (i, c) in columns.iter().enumerate() {
            if c.is_empty() {
                return Err(RsmError::Column { column: format!("#{}", i + 1), reason: "header is empty".into() });
            }
            if columns[..i].contains(c) {
                return Err(RsmError::Column { column: c.clone(), reason: "appears twice in the header".into() });
            }
        }
        if rows.is_empty() {
            return Err(RsmError::Model("the run table has a header but no rows".into()));
        }
        let mut out = Vec::with_capacity(rows.len());
        for (r, row) in rows.iter().enumerate() {
            let row_no = r + 1;
            if row.len() != columns.len() {
                return Err(RsmError::Cell {
                    row: row_no,
                    column: "(all)".into(),
                    reason: format!("has {} cells, the header has {} columns", row.len(), columns.len()),
                });
            }
            let mut values = Vec::with_capacity(row.len());
            for (c, cell) in row.iter().enumerate() {
                let text = cell.trim();
                let cell_err = |reason: String| RsmError::Cell { row: row_no, column: columns[c].clone(), reason };
                if text.is_empty() {
                    return Err(cell_err("is empty".into()));
                }
                let v: f64 = text.parse().map_err(|_| cell_err(format!("{text:?} is not a number")))?;
                if !v.is_finite() {
                    return Err(cell_err(format!("{text:?} is not a finite number")));
                }
                values.push(v);
            }
            out.push(values);
        }
        Ok(RunTable { columns, rows: out })
    }

    /// Index of a column by name; the error lists the columns there are.
    pub fn column(&self, name: &str) -> Result<usize> {
        self.columns.iter().position(|c| c == name).ok_or_else(|| RsmError::Column {
            column: name.to_string(),
            reason: format!("not found; the table has {}", self.columns.join(", ")),
        })
    }

    /// All values of one column.
    pub fn values(&self, col: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[col]).collect()
    }

    /// Whether a column only numbers runs (named `run`, `std`, …).
    pub fn is_index_column(name: &str) -> bool {
        INDEX_COLUMNS.contains(&name.to_ascii_lowercase().as_str())
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no runs (never true for a table built by `from_text`).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(rows: &[&[&str]]) -> Vec<Vec<String>> {
        rows.iter().map(|r| r.iter().map(|s| s.to_string()).collect()).collect()
    }

    #[test]
    fn non_numeric_cell_is_reported_by_row_and_column() {
        let e = RunTable::from_text(vec!["a".into(), "y".into()], cells(&[&["1", "2"], &["x1", "3"]])).unwrap_err();
        assert_eq!(e.to_string(), "row 2, column a: \"x1\" is not a number");
    }

    #[test]
    fn nan_infinite_empty_and_ragged_rows_are_refused() {
        for bad in ["NaN", "inf", "-inf", ""] {
            let e = RunTable::from_text(vec!["a".into()], cells(&[&["1"], &[bad]])).unwrap_err();
            assert!(e.to_string().starts_with("row 2, column a"), "{e}");
        }
        let e = RunTable::from_text(vec!["a".into(), "b".into()], cells(&[&["1"]])).unwrap_err();
        assert!(e.to_string().contains("has 1 cells"), "{e}");
    }

    #[test]
    fn duplicated_and_missing_columns_are_named() {
        let e = RunTable::from_text(vec!["a".into(), "a".into()], cells(&[&["1", "2"]])).unwrap_err();
        assert_eq!(e.to_string(), "column a: appears twice in the header");
        let t = RunTable::from_text(vec!["a".into()], cells(&[&["1"]])).unwrap();
        assert!(t.column("y").unwrap_err().to_string().contains("not found; the table has a"));
    }
}
