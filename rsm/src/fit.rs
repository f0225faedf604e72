//! Fitting a polynomial model to a run table by least squares, in coded units.
//!
//! `FitData` is the validated input (factors with their coding, coded points, response); `Fit` is
//! the fitted model. They are different types so that nothing can ask an unfitted model for a
//! prediction.

use crate::data::RunTable;
use crate::error::{Result, RsmError};
use crate::factor::{Factor, check_factors};
use crate::lsq;
use crate::model::ModelKind;
use crate::term::Term;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Fewest and most factors a fit accepts: one factor is a curve, not a response surface, and no
/// design this crate builds has more than seven.
pub const MIN_FACTORS: usize = 2;
/// See [`MIN_FACTORS`].
pub const MAX_FACTORS: usize = 7;

/// Validated input of a fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitData {
    /// Response name (a column of the run table).
    pub response: String,
    /// Factors with the coding used for the fit (natural `low` ↦ −1, `high` ↦ +1).
    pub factors: Vec<Factor>,
    /// Run labels as the user knows them (the table's `run` column, else 1, 2, …).
    pub runs: Vec<usize>,
    /// Coded factor values, one row per run.
    pub coded: Vec<Vec<f64>>,
    /// Response values, one per run.
    pub y: Vec<f64>,
}

impl FitData {
    /// Checks and codes natural factor values.
    pub fn new(response: &str, factors: Vec<Factor>, natural: &[Vec<f64>], y: Vec<f64>) -> Result<Self> {
        check_factors("a response-surface fit", &factors, MIN_FACTORS, MAX_FACTORS)?;
        if natural.len() != y.len() {
            return Err(RsmError::Model(format!("{} factor rows but {} responses", natural.len(), y.len())));
        }
        for (r, row) in natural.iter().enumerate() {
            if row.len() != factors.len() {
                return Err(RsmError::Cell {
                    row: r + 1,
                    column: "(factors)".into(),
                    reason: format!("has {} factor values, expected {}", row.len(), factors.len()),
                });
            }
            if let Some(c) = row.iter().position(|v| !v.is_finite()) {
                return Err(RsmError::Cell {
                    row: r + 1,
                    column: factors[c].name.clone(),
                    reason: "is not finite".into(),
                });
            }
        }
        if let Some(r) = y.iter().position(|v| !v.is_finite()) {
            return Err(RsmError::Cell { row: r + 1, column: response.into(), reason: "is not finite".into() });
        }
        if y.iter().all(|&v| v == y[0]) {
            return Err(RsmError::Column {
                column: response.into(),
                reason: format!("the response is constant (every run is {}): there is nothing to fit", y[0]),
            });
        }
        for (i, f) in factors.iter().enumerate() {
            let first = natural[0][i];
            if natural.iter().all(|row| row[i] == first) {
                return Err(RsmError::Factor {
                    factor: f.name.clone(),
                    reason: format!("has the single level {first} in every run, so its effect cannot be estimated"),
                });
            }
        }
        let coded = natural.iter().map(|row| row.iter().zip(&factors).map(|(&v, f)| f.to_coded(v)).collect()).collect();
        Ok(FitData { response: response.into(), factors, runs: (1..=y.len()).collect(), coded, y })
    }

    /// Takes the response and factor columns from a run table. Factors default to every column that
    /// is neither the response nor a run index; `coding` defaults to each factor's observed
    /// minimum and maximum as −1 and +1 (right for Box–Behnken and factorial tables; pass the
    /// factorial levels for a circumscribed central composite design).
    pub fn from_table(
        table: &RunTable,
        response: &str,
        factor_columns: Option<&[String]>,
        coding: Option<Vec<Factor>>,
    ) -> Result<Self> {
        let ycol = table.column(response)?;
        let names: Vec<String> = match factor_columns {
            Some(cols) => cols.to_vec(),
            None => table
                .columns
                .iter()
                .filter(|c| c.as_str() != response && !RunTable::is_index_column(c))
                .cloned()
                .collect(),
        };
        if names.iter().any(|n| n == response) {
            return Err(RsmError::Column {
                column: response.into(),
                reason: "cannot be both the response and a factor".into(),
            });
        }
        let cols: Vec<usize> = names.iter().map(|n| table.column(n)).collect::<Result<_>>()?;
        if cols.len() > MAX_FACTORS && factor_columns.is_none() {
            return Err(RsmError::FactorCount {
                design: "a response-surface fit",
                min: MIN_FACTORS,
                max: MAX_FACTORS,
                got: cols.len(),
            })
            .map_err(|e| RsmError::Model(format!("{e}; name the factor columns explicitly")));
        }
        let natural: Vec<Vec<f64>> = table.rows.iter().map(|r| cols.iter().map(|&c| r[c]).collect()).collect();
        let factors = match coding {
            Some(f) => {
                if f.len() != names.len() {
                    return Err(RsmError::Model(format!("{} codings given for {} factors", f.len(), names.len())));
                }
                f
            }
            None => names
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    let lo = natural.iter().map(|r| r[i]).fold(f64::INFINITY, f64::min);
                    let hi = natural.iter().map(|r| r[i]).fold(f64::NEG_INFINITY, f64::max);
                    if lo == hi {
                        return Err(RsmError::Factor {
                            factor: n.clone(),
                            reason: format!(
                                "has the single level {lo} in every run, so its effect cannot be estimated"
                            ),
                        });
                    }
                    Factor::new(n.clone(), lo, hi)
                })
                .collect::<Result<_>>()?,
        };
        let mut data = FitData::new(response, factors, &natural, table.values(ycol))?;
        if let Some(rc) = table.columns.iter().position(|c| c.eq_ignore_ascii_case("run")) {
            let labels: Vec<usize> = table
                .rows
                .iter()
                .map(|r| r[rc])
                .filter(|v| *v >= 0.0 && v.fract() == 0.0)
                .map(|v| v as usize)
                .collect();
            if labels.len() == data.y.len() {
                data.runs = labels;
            }
        }
        Ok(data)
    }

    /// Number of runs.
    pub fn n(&self) -> usize {
        self.y.len()
    }

    /// Number of factors.
    pub fn k(&self) -> usize {
        self.factors.len()
    }

    /// Groups of runs at identical factor settings (replicates), each with at least two runs.
    pub fn replicate_groups(&self) -> Vec<Vec<usize>> {
        let mut groups: Vec<Vec<usize>> = Vec::new();
        'runs: for i in 0..self.n() {
            for g in groups.iter_mut() {
                let j = g[0];
                if self.coded[i].iter().zip(&self.coded[j]).all(|(a, b)| (a - b).abs() < 1e-9) {
                    g.push(i);
                    continue 'runs;
                }
            }
            groups.push(vec![i]);
        }
        groups.retain(|g| g.len() > 1);
        groups
    }

    /// Pure-error sum of squares and degrees of freedom from the replicate groups.
    pub fn pure_error(&self) -> (f64, usize) {
        let mut ss = 0.0;
        let mut df = 0;
        for g in self.replicate_groups() {
            let mean = g.iter().map(|&i| self.y[i]).sum::<f64>() / g.len() as f64;
            ss += g.iter().map(|&i| (self.y[i] - mean).powi(2)).sum::<f64>();
            df += g.len() - 1;
        }
        (ss, df)
    }

    /// Model matrix for the given terms (intercept first when present).
    pub fn model_matrix(&self, terms: &[Term]) -> DMatrix<f64> {
        DMatrix::from_fn(self.n(), terms.len(), |r, c| terms[c].eval(&self.coded[r]))
    }

    /// Corrected total sum of squares Σ(y − ȳ)².
    pub fn sst(&self) -> f64 {
        let mean = self.mean();
        self.y.iter().map(|v| (v - mean).powi(2)).sum()
    }

    /// Mean response.
    pub fn mean(&self) -> f64 {
        self.y.iter().sum::<f64>() / self.n() as f64
    }
}

/// A model term the design cannot estimate, left out of the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AliasedTerm {
    /// The term left out.
    pub term: Term,
    /// The combination of estimated terms it equals in this design, for example `A³ = 1·A`.
    pub aliased_with: Vec<(Term, f64)>,
}

/// A fitted model.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The data it was fitted to.
    pub data: FitData,
    /// The model asked for.
    pub model: ModelKind,
    /// Estimated terms, intercept first.
    pub terms: Vec<Term>,
    /// Terms of the model the design cannot estimate.
    pub aliased: Vec<AliasedTerm>,
    /// Coefficients in coded units, one per term.
    pub beta: Vec<f64>,
    /// (XᵀX)⁻¹ in coded units.
    pub xtx_inv: DMatrix<f64>,
    /// Predicted value at each run.
    pub fitted: Vec<f64>,
    /// Leverage (hat diagonal) of each run.
    pub leverage: Vec<f64>,
    /// Residual sum of squares.
    pub sse: f64,
    /// Residual degrees of freedom, n − p.
    pub df_resid: usize,
}

impl Fit {
    /// Number of estimated coefficients including the intercept.
    pub fn p(&self) -> usize {
        self.terms.len()
    }

    /// Residual mean square (σ̂²).
    pub fn mse(&self) -> f64 {
        self.sse / self.df_resid as f64
    }

    /// Residuals y − ŷ.
    pub fn residuals(&self) -> Vec<f64> {
        self.data.y.iter().zip(&self.fitted).map(|(y, f)| y - f).collect()
    }

    /// Predicted mean response at a coded point.
    pub fn predict(&self, coded: &[f64]) -> f64 {
        self.terms.iter().zip(&self.beta).map(|(t, b)| b * t.eval(coded)).sum()
    }

    /// xᵀ(XᵀX)⁻¹x at a coded point: the variance of the predicted mean in units of σ².
    pub fn variance_factor(&self, coded: &[f64]) -> f64 {
        let x = DVector::from_iterator(self.p(), self.terms.iter().map(|t| t.eval(coded)));
        (x.transpose() * &self.xtx_inv * &x)[(0, 0)]
    }

    /// Predicted mean at a point given in natural units.
    pub fn predict_natural(&self, natural: &[f64]) -> f64 {
        let coded: Vec<f64> = natural.iter().zip(&self.data.factors).map(|(&v, f)| f.to_coded(v)).collect();
        self.predict(&coded)
    }
}

/// Fits `model` to `data`. Terms the design cannot estimate are left out and listed in
/// `Fit::aliased`; a main effect that cannot be estimated means the design is singular, which is an
/// error. Fewer runs than coefficients, or no degrees of freedom left for the residual, is an error.
pub fn fit(data: &FitData, model: &ModelKind) -> Result<Fit> {
    let k = data.k();
    let mut terms = vec![Term::intercept(k)];
    terms.extend(model.terms(k));
    if let Some(t) = terms.iter().find(|t| t.k() != k) {
        return Err(RsmError::Term {
            term: t.name(),
            reason: format!("is written for {} factors, the data have {k}", t.k()),
        });
    }
    let n = data.n();
    // The full cubic is never estimable from a response-surface design; as in Design-Expert, its
    // aliased terms are left out and named rather than refused. Every other model must have at
    // least as many runs as coefficients.
    if n < terms.len() && *model != ModelKind::Cubic {
        return Err(RsmError::Model(format!(
            "{n} runs are fewer than the {} coefficients of the {} model in {k} factors",
            terms.len(),
            model.label()
        )));
    }
    fit_terms(data, model.clone(), terms, true)
}

/// The fit behind [`fit`] and the sequential fit summary; `strict` makes an aliased main effect an
/// error and a saturated model (no residual degrees of freedom) an error.
pub(crate) fn fit_terms(data: &FitData, model: ModelKind, terms: Vec<Term>, strict: bool) -> Result<Fit> {
    let x = data.model_matrix(&terms);
    let screen = lsq::screen(&x);
    let aliased: Vec<AliasedTerm> = screen
        .aliased
        .iter()
        .map(|(j, combo)| AliasedTerm {
            term: terms[*j].clone(),
            aliased_with: combo.iter().map(|(i, c)| (terms[*i].clone(), *c)).collect(),
        })
        .collect();
    if strict && let Some(a) = aliased.iter().find(|a| a.term.order() <= 1) {
        let with: Vec<String> = a.aliased_with.iter().map(|(t, c)| format!("{c:.4}·{}", t.name())).collect();
        return Err(RsmError::Model(format!(
            "singular design: main effect {} ({}) cannot be separated from {}",
            a.term.name(),
            data.factors[a.term.powers().iter().position(|&p| p > 0).unwrap_or(0)].name,
            if with.is_empty() { "the other terms".to_string() } else { with.join(" + ") }
        )));
    }
    let kept_terms: Vec<Term> = screen.kept.iter().map(|&j| terms[j].clone()).collect();
    let xk = x.select_columns(&screen.kept);
    let y = DVector::from_column_slice(&data.y);
    let sol = lsq::solve(&xk, &y).ok_or_else(|| RsmError::Model("singular model matrix".into()))?;
    let n = data.n();
    let p = kept_terms.len();
    if strict && n <= p {
        return Err(RsmError::Model(format!(
            "no residual degrees of freedom: {n} runs for {p} estimable coefficients; add runs or reduce the model"
        )));
    }
    let fitted: Vec<f64> = sol.fitted.iter().copied().collect();
    let sse = data.y.iter().zip(&fitted).map(|(a, b)| (a - b).powi(2)).sum();
    Ok(Fit {
        data: data.clone(),
        model,
        terms: kept_terms,
        aliased,
        beta: sol.beta.iter().copied().collect(),
        xtx_inv: sol.xtx_inv,
        fitted,
        leverage: sol.leverage.iter().copied().collect(),
        sse,
        df_resid: n.saturating_sub(p),
    })
}
