//! Checking a run table against the designs of this module.
//!
//! A run table that comes back from the simulations (or from a colleague's Design-Expert export) is
//! read as it is: each factor's distinct levels give its coding, the coded runs give the design, and
//! whatever does not fit is reported in plain words naming the row and the factor. The fit that
//! follows is only as good as the design, so this is worth doing before every fit.

use super::box_behnken::edge_pattern;
use super::central_composite::{axial_pattern, factorial_pattern};
use super::factorial::full_pattern;
use super::{CcdVariant, DesignKind, PointType, describe, fmt_code_abs, fmt_num, fmt_point};
use crate::data::RunTable;
use crate::error::{Result, RsmError};
use crate::factor::Factor;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Values of one factor closer than this fraction of the column's range are the same level: printed
/// decimals and unit conversions leave noise around 1e-15, a typo changes a digit.
const LEVEL_TOL: f64 = 1e-9;

/// Levels count as evenly spaced (and a CCD's axial levels as symmetric, its α as equal across
/// factors) within this many coded units: enough for natural values printed to four significant
/// digits, tight enough to flag a level typed 0.1 % of the range off.
const SPACING_TOL: f64 = 1e-3;

/// A factor with more distinct values than this is not searched for a design pattern: it is a
/// response or a random column, not a designed factor with a few values typed off the levels.
const MAX_LEVELS_SEARCHED: usize = 9;

/// Columns with more distinct values than this are taken for responses by [`guess_factor_columns`]:
/// a designed factor has 3 levels (5 in a circumscribed central composite design).
const MAX_FACTOR_LEVELS: usize = 5;

/// What a run table turned out to be.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignCheck {
    /// The design recognised, if any. A five-level central composite design is reported as
    /// circumscribed: an inscribed one has the same points, with ±1 at the axial levels instead.
    pub kind: Option<DesignKind>,
    /// One line: "Box–Behnken, 4 factors, 24 edge + 5 centre = 29 runs"; runs that are no point of
    /// the design are counted as "other".
    pub name: String,
    /// Recovered coding: `low` and `high` are the natural values coded −1 and +1 (the outer levels of
    /// a three-level factor, the inner ones of a five-level factor). A factor with a single level has
    /// `low == high`.
    pub factors: Vec<Factor>,
    /// The design levels of each factor in natural units, sorted; values off these levels are
    /// reported in `problems`. A factor that fits no pattern lists all its distinct values.
    pub levels: Vec<Vec<f64>>,
    /// Coded values per row. Values on the design levels get their exact codes (−1, 0, +1, ±α);
    /// values off them the linear code from `factors`.
    pub coded: Vec<Vec<f64>>,
    /// Rows with every factor at its centre level.
    pub center_points: usize,
    /// Everything that is wrong, in plain words naming the row and the factor.
    pub problems: Vec<String>,
    /// True only when a design is recognised and there are no problems.
    pub valid: bool,
}

/// Factor columns of a run table when the user names none: every column except index columns
/// (`run`, `std`, …), columns with more than five distinct values, which are responses, and the
/// `<name>_coded` copy of a factor `<name>` in a run sheet written by `demcal design`.
pub fn guess_factor_columns(table: &RunTable) -> Vec<String> {
    let coded_copy =
        |name: &str| name.strip_suffix(CODED_SUFFIX).is_some_and(|base| table.columns.iter().any(|c| c == base));
    table
        .columns
        .iter()
        .enumerate()
        .filter(|(c, name)| {
            !RunTable::is_index_column(name)
                && !coded_copy(name)
                && group_levels(&table.values(*c)).levels.len() <= MAX_FACTOR_LEVELS
        })
        .map(|(_, name)| name.clone())
        .collect()
}

/// Suffix of the coded columns of a `demcal design` run sheet.
const CODED_SUFFIX: &str = "_coded";

/// Recovers the coding of `factor_columns` from their levels, recognises the design and lists its
/// problems.
///
/// Per factor: 3 distinct levels are low/centre/high (and must be evenly spaced); 5 symmetric levels
/// are a central composite design's −α, −1, 0, +1, +α (the inner pair is ±1); 2 levels are ±1. A
/// factor with other counts is searched for the 3 or 5 levels that hold most runs, and the values
/// off them are reported row by row. The coded runs are then matched against the Box–Behnken,
/// central composite (full and half fraction) and three-level factorial designs of the same factor
/// count; the closest is reported with its missing, extra and duplicated runs. A 3² factorial has
/// the points of the two-factor face-centred central composite design and is reported as one.
///
/// Errors, for unusable arguments only: no factor columns, a column named twice or not in the table.
pub fn check_design(table: &RunTable, factor_columns: &[String]) -> Result<DesignCheck> {
    if factor_columns.is_empty() {
        return Err(RsmError::invalid("factors", "name at least one factor column"));
    }
    let mut columns = Vec::with_capacity(factor_columns.len());
    for (i, name) in factor_columns.iter().enumerate() {
        if factor_columns[..i].contains(name) {
            return Err(RsmError::Column { column: name.clone(), reason: "is named twice among the factors".into() });
        }
        columns.push(table.column(name)?);
    }
    let k = columns.len();
    let values: Vec<Vec<f64>> = columns.iter().map(|&c| table.values(c)).collect();

    let rows = RowNumbers::of(table);
    let mut problems = Vec::new();
    let mut codings = Vec::with_capacity(k);
    for (name, vals) in factor_columns.iter().zip(&values) {
        codings.push(code_factor(name, vals, &mut problems)?);
    }

    // Rows with a value off its factor's levels drop out of the matching, so that a mistyped run is
    // reported once as off the levels and once as the design point it should have been.
    let n_rows = table.len();
    let symbols: Vec<Option<Vec<i8>>> =
        (0..n_rows).map(|row| codings.iter().map(|c| c.symbol(row)).collect()).collect();
    for (row, _) in symbols.iter().enumerate().filter(|(_, p)| p.is_none()) {
        for (coding, vals) in codings.iter().zip(&values) {
            // A factor that fits no pattern is reported once, as a whole, not in every row.
            if coding.symbol(row).is_none() && coding.shape != Shape::Unpatterned {
                problems.push(format!(
                    "row {}: factor {} = {} is off the levels {}",
                    rows.number(row),
                    coding.factor.name,
                    fmt_num(vals[row]),
                    coding.level_list()
                ));
            }
        }
    }
    let coded: Vec<Vec<f64>> =
        (0..n_rows).map(|row| codings.iter().zip(&values).map(|(c, v)| c.code_of_row(row, v[row])).collect()).collect();
    let center_points = symbols.iter().filter(|p| p.as_ref().is_some_and(|p| p.iter().all(|&s| s == 0))).count();
    let off_rows = symbols.iter().filter(|p| p.is_none()).count();

    let shapes: Vec<Shape> = codings.iter().map(|c| c.shape).collect();
    let candidates = if shapes.iter().all(|&s| s == Shape::Three) {
        three_level_candidates(k)
    } else if shapes.iter().all(|&s| s == Shape::Five) {
        five_level_candidates(k, &codings, &mut problems)
    } else {
        if !shapes.iter().any(|&s| s == Shape::Single || s == Shape::Unpatterned) {
            if shapes.iter().all(|&s| s == Shape::Two) {
                problems.push(
                    "every factor has two levels: a two-level design cannot fit a quadratic model \
                     (add centre and axial runs to make it a central composite design)"
                        .into(),
                );
            } else {
                let counts: Vec<String> =
                    codings.iter().map(|c| format!("{} {}", c.factor.name, c.levels.len())).collect();
                problems.push(format!(
                    "the factors have different numbers of levels ({}): a design has 3 levels on every \
                     factor, or 5 in a circumscribed central composite design",
                    counts.join(", ")
                ));
            }
        }
        Vec::new()
    };
    if candidates.is_empty() && (shapes.iter().all(|&s| s == Shape::Three) || shapes.iter().all(|&s| s == Shape::Five))
    {
        let factors = if k == 1 { "1 factor".to_string() } else { format!("{k} factors") };
        problems.push(format!(
            "{factors}: Box–Behnken designs have 3 to 7, central composite and three-level factorial \
             designs 2 to 7"
        ));
    }

    let mut observed: BTreeMap<Vec<i8>, Vec<usize>> = BTreeMap::new();
    for (row, point) in symbols.iter().enumerate() {
        if let Some(p) = point
            && p.iter().any(|&s| s != 0)
        {
            observed.entry(p.clone()).or_default().push(row);
        }
    }
    let mut best: Option<(Candidate, Match)> = None;
    for cand in candidates {
        let m = Match::of(&cand, &observed);
        if best.as_ref().is_none_or(|(_, b)| m.score() < b.score()) {
            best = Some((cand, m));
        }
    }

    let five_level = shapes.iter().all(|&s| s == Shape::Five);
    let (kind, name) = match best {
        Some((cand, m)) if m.matched_rows > m.score() => {
            let what = short_name(&cand.kind);
            for &row in &m.foreign_rows {
                let point = symbols[row].as_deref().unwrap_or_default();
                problems.push(format!(
                    "row {}: {} is not a point of {what}",
                    rows.number(row),
                    fmt_symbols(point, &codings)
                ));
            }
            for (t, point) in &cand.points {
                match observed.get(point) {
                    None => problems.push(format!(
                        "missing {} run {}: {}",
                        t.label(),
                        fmt_symbols(point, &codings),
                        fmt_natural(point, &codings)
                    )),
                    Some(same) if same.len() > 1 => {
                        let same: Vec<String> = same.iter().map(|&r| rows.number(r)).collect();
                        problems.push(format!(
                            "rows {} repeat the {} run {}",
                            same.join(", "),
                            t.label(),
                            fmt_symbols(point, &codings)
                        ));
                    }
                    Some(_) => {}
                }
            }
            if center_points == 0 {
                problems.push(
                    "no centre points: without one the quadratic terms can be aliased with the intercept \
                     and there is no pure error (Design-Expert adds 5 or 6)"
                        .into(),
                );
            }
            let mut counts = m.matched_by_type;
            counts.push((PointType::Center, center_points));
            let name = describe(Some(&cand.kind), k, &counts, m.foreign_rows.len() + off_rows, five_level);
            (Some(cand.kind), name)
        }
        closest => {
            if let Some((cand, m)) = closest {
                problems.push(format!(
                    "the runs match no design demcal knows: the closest, {}, would need {} more runs and has \
                     {} runs that are not its points",
                    short_name(&cand.kind),
                    m.missing,
                    m.foreign_rows.len()
                ));
            }
            if problems.is_empty() {
                problems.push("the runs match no design demcal knows".into());
            }
            (None, describe(None, k, &[], n_rows, false))
        }
    };

    let valid = kind.is_some() && problems.is_empty();
    Ok(DesignCheck {
        kind,
        name,
        levels: codings.iter().map(|c| c.levels.clone()).collect(),
        factors: codings.into_iter().map(|c| c.factor).collect(),
        coded,
        center_points,
        problems,
        valid,
    })
}

/// Row numbers for messages: the data row from 1, and the table's own run number where it has one
/// that differs ("row 6 (run 7)" once a run has been deleted), so the user finds the run either way.
#[derive(Debug)]
struct RowNumbers {
    /// Name and values of the run-number column, if the table has one of whole numbers.
    run_column: Option<(String, Vec<f64>)>,
}

impl RowNumbers {
    /// Index columns that number runs, in order of preference (`std` numbers the standard order,
    /// not the rows, so it is not used).
    const RUN_COLUMNS: [&'static str; 7] = ["run", "run_order", "no", "no.", "#", "id", "order"];

    fn of(table: &RunTable) -> RowNumbers {
        let run_column = Self::RUN_COLUMNS.iter().find_map(|want| {
            let c = table.columns.iter().position(|c| c.eq_ignore_ascii_case(want))?;
            let values = table.values(c);
            values.iter().all(|v| v.fract() == 0.0).then(|| (table.columns[c].clone(), values))
        });
        RowNumbers { run_column }
    }

    fn number(&self, row: usize) -> String {
        match &self.run_column {
            Some((name, runs)) if runs[row] != (row + 1) as f64 => {
                format!("{} ({name} {})", row + 1, fmt_num(runs[row]))
            }
            _ => (row + 1).to_string(),
        }
    }
}

/// Distinct values of a column, grouped within [`LEVEL_TOL`] of the range.
#[derive(Debug)]
struct Groups {
    /// Value of each group, ascending: the median of its members, so that a level typed the same
    /// way in every row keeps exactly the typed value (a mean of 0.35s is not always 0.35).
    levels: Vec<f64>,
    /// Number of rows in each group.
    counts: Vec<usize>,
    /// Group of each row.
    of_row: Vec<usize>,
}

fn group_levels(values: &[f64]) -> Groups {
    let (min, max) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let tol = LEVEL_TOL * (max - min);
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut members: Vec<Vec<f64>> = Vec::new();
    let mut of_row = vec![0; values.len()];
    for &row in &order {
        let v = values[row];
        // Compared with the group's first value, so a run of tiny steps cannot chain into one level.
        match members.last_mut() {
            Some(group) if v - group[0] <= tol => group.push(v),
            _ => members.push(vec![v]),
        }
        of_row[row] = members.len() - 1;
    }
    Groups {
        levels: members.iter().map(|g| g[(g.len() - 1) / 2]).collect(),
        counts: members.iter().map(Vec::len).collect(),
        of_row,
    }
}

/// How a factor's levels are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    /// One level: the factor does not vary.
    Single,
    /// Two levels, coded ±1.
    Two,
    /// Three evenly spaced levels, −1, 0, +1.
    Three,
    /// Five symmetric levels, −α, −1, 0, +1, +α.
    Five,
    /// No pattern of 3 or 5 levels holds most of the runs.
    Unpatterned,
}

/// The recovered coding of one factor.
#[derive(Debug)]
struct Coding {
    shape: Shape,
    factor: Factor,
    /// Design levels in natural units, ascending.
    levels: Vec<f64>,
    /// Symbol (−2…2, ±2 standing for ±α) and exact code of each design level.
    symbols: Vec<(i8, f64)>,
    /// Index into `levels` of each group of values; `None` for a group off the design levels.
    level_of_group: Vec<Option<usize>>,
    groups: Groups,
    /// α of a five-level factor.
    alpha: Option<f64>,
}

impl Coding {
    fn symbol(&self, row: usize) -> Option<i8> {
        self.level_of_group[self.groups.of_row[row]].map(|l| self.symbols[l].0)
    }

    fn level_index(&self, symbol: i8) -> Option<usize> {
        self.symbols.iter().position(|&(s, _)| s == symbol)
    }

    fn code(&self, symbol: i8) -> f64 {
        self.level_index(symbol).map_or(f64::NAN, |l| self.symbols[l].1)
    }

    fn natural(&self, symbol: i8) -> f64 {
        self.level_index(symbol).map_or(f64::NAN, |l| self.levels[l])
    }

    fn code_of_row(&self, row: usize, value: f64) -> f64 {
        match self.symbol(row) {
            Some(s) => self.code(s),
            None if self.factor.high > self.factor.low => self.factor.to_coded(value),
            None => 0.0,
        }
    }

    fn level_list(&self) -> String {
        list(&self.levels)
    }
}

fn list(values: &[f64]) -> String {
    values.iter().map(|&v| fmt_num(v)).collect::<Vec<_>>().join(", ")
}

fn even3(lo: f64, mid: f64, hi: f64) -> bool {
    ((mid - lo) - (hi - mid)).abs() <= SPACING_TOL * (hi - lo) / 2.0
}

fn symmetric5(m: [f64; 5]) -> bool {
    let half = (m[3] - m[1]) / 2.0;
    even3(m[1], m[2], m[3]) && ((m[2] - m[0]) - (m[4] - m[2])).abs() <= SPACING_TOL * half
}

/// The evenly spaced triple of levels holding most rows.
fn best_three(g: &Groups) -> Option<(Vec<usize>, usize)> {
    let n = g.levels.len();
    let mut best: Option<(Vec<usize>, usize)> = None;
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                if even3(g.levels[a], g.levels[b], g.levels[c]) {
                    let rows = g.counts[a] + g.counts[b] + g.counts[c];
                    if best.as_ref().is_none_or(|(_, r)| rows > *r) {
                        best = Some((vec![a, b, c], rows));
                    }
                }
            }
        }
    }
    best
}

/// The symmetric five levels holding most rows.
fn best_five(g: &Groups) -> Option<(Vec<usize>, usize)> {
    let n = g.levels.len();
    let mut best: Option<(Vec<usize>, usize)> = None;
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                for d in c + 1..n {
                    for e in d + 1..n {
                        let idx = [a, b, c, d, e];
                        if symmetric5(idx.map(|i| g.levels[i])) {
                            let rows = idx.iter().map(|&i| g.counts[i]).sum();
                            if best.as_ref().is_none_or(|(_, r)| rows > *r) {
                                best = Some((idx.to_vec(), rows));
                            }
                        }
                    }
                }
            }
        }
    }
    best
}

/// Recovers one factor's coding from its values; problems of the factor as a whole go to `problems`.
fn code_factor(name: &str, values: &[f64], problems: &mut Vec<String>) -> Result<Coding> {
    let groups = group_levels(values);
    let m = groups.levels.clone();
    let n = m.len();
    let chosen: Option<Vec<usize>> = match n {
        1 => Some(vec![0]),
        2 => Some(vec![0, 1]),
        3 => Some(vec![0, 1, 2]),
        5 if symmetric5([m[0], m[1], m[2], m[3], m[4]]) => Some((0..5).collect()),
        _ if n <= MAX_LEVELS_SEARCHED => {
            let pick = match (best_three(&groups), best_five(&groups)) {
                (Some(t), Some(f)) if f.1 > t.1 => Some(f),
                (Some(t), _) => Some(t),
                (None, f) => f,
            };
            // A pattern must hold most of the runs; otherwise it is a coincidence in a noisy column.
            pick.filter(|(_, rows)| 2 * rows > values.len()).map(|(idx, _)| idx)
        }
        _ => None,
    };
    let Some(idx) = chosen else {
        let shown: Vec<f64> = m.iter().copied().take(6).collect();
        let more = if n > shown.len() { ", …" } else { "" };
        problems.push(format!(
            "factor {name} has {n} levels ({}{more}): a designed factor has 3, or 5 in a central composite design",
            list(&shown)
        ));
        return Ok(Coding {
            shape: Shape::Unpatterned,
            factor: Factor::new(name, m[0], m[n - 1])?,
            levels: m,
            symbols: Vec::new(),
            level_of_group: vec![None; n],
            groups,
            alpha: None,
        });
    };
    let lv: Vec<f64> = idx.iter().map(|&i| m[i]).collect();
    let (shape, factor, symbols, alpha) = match lv.len() {
        1 => {
            problems.push(format!(
                "factor {name} has a single level, {}, in all {} rows: it does not vary",
                fmt_num(lv[0]),
                values.len()
            ));
            // Not a valid Factor (low == high); the check is invalid anyway and codes every row 0.
            let f = Factor { name: name.to_string(), low: lv[0], high: lv[0] };
            (Shape::Single, f, vec![(0, 0.0)], None)
        }
        2 => (Shape::Two, Factor::new(name, lv[0], lv[1])?, vec![(-1, -1.0), (1, 1.0)], None),
        3 => {
            if !even3(lv[0], lv[1], lv[2]) {
                problems.push(format!(
                    "factor {name}: the levels {} are not evenly spaced (coded 0 would be {})",
                    list(&lv),
                    fmt_num(0.5 * (lv[0] + lv[2]))
                ));
            }
            (Shape::Three, Factor::new(name, lv[0], lv[2])?, vec![(-1, -1.0), (0, 0.0), (1, 1.0)], None)
        }
        _ => {
            let alpha = (lv[4] - lv[0]) / (lv[3] - lv[1]);
            let symbols = vec![(-2, -alpha), (-1, -1.0), (0, 0.0), (1, 1.0), (2, alpha)];
            (Shape::Five, Factor::new(name, lv[1], lv[3])?, symbols, Some(alpha))
        }
    };
    let mut level_of_group = vec![None; n];
    for (l, &g) in idx.iter().enumerate() {
        level_of_group[g] = Some(l);
    }
    Ok(Coding { shape, factor, levels: lv, symbols, level_of_group, groups, alpha })
}

/// A design the runs may be, as symbol points (±2 for ±α) in standard order, centre excluded.
#[derive(Debug)]
struct Candidate {
    kind: DesignKind,
    points: Vec<(PointType, Vec<i8>)>,
}

fn three_level_candidates(k: usize) -> Vec<Candidate> {
    let mut out = Vec::new();
    if (3..=7).contains(&k) {
        let points = edge_pattern(k).into_iter().map(|p| (PointType::Edge, p)).collect();
        out.push(Candidate { kind: DesignKind::BoxBehnken, points });
    }
    if (2..=7).contains(&k) {
        let halves: &[Option<i8>] = if k >= 5 { &[None, Some(1), Some(-1)] } else { &[None] };
        for &half in halves {
            // Face-centred: the axial symbols ±2 sit at ±1.
            let axial = axial_pattern(k).into_iter().map(|p| p.into_iter().map(|s| s / 2).collect());
            out.push(Candidate {
                kind: DesignKind::CentralComposite {
                    variant: CcdVariant::FaceCentred,
                    alpha: 1.0,
                    half_fraction: half.is_some(),
                },
                points: ccd_points(factorial_pattern(k, half), axial.collect()),
            });
        }
        let points = full_pattern(k)
            .into_iter()
            .filter(|p| p.iter().any(|&s| s != 0))
            .map(|p| (PointType::Factorial, p))
            .collect();
        out.push(Candidate { kind: DesignKind::Factorial3, points });
    }
    out
}

fn five_level_candidates(k: usize, codings: &[Coding], problems: &mut Vec<String>) -> Vec<Candidate> {
    let alphas: Vec<f64> = codings.iter().filter_map(|c| c.alpha).collect();
    let mean = alphas.iter().sum::<f64>() / alphas.len() as f64;
    if alphas.iter().any(|a| (a - mean).abs() > SPACING_TOL * mean) {
        let each: Vec<String> = codings
            .iter()
            .map(|c| format!("{} for {}", fmt_code_abs(c.alpha.unwrap_or(f64::NAN)), c.factor.name))
            .collect();
        problems.push(format!(
            "the axial levels are not at the same coded distance in every factor (α = {}): a central \
             composite design uses one α",
            each.join(", ")
        ));
    }
    if !(2..=7).contains(&k) {
        return Vec::new();
    }
    let halves: &[Option<i8>] = if k >= 5 { &[None, Some(1), Some(-1)] } else { &[None] };
    halves
        .iter()
        .map(|&half| Candidate {
            kind: DesignKind::CentralComposite {
                variant: CcdVariant::Circumscribed,
                alpha: mean,
                half_fraction: half.is_some(),
            },
            points: ccd_points(factorial_pattern(k, half), axial_pattern(k)),
        })
        .collect()
}

fn ccd_points(factorial: Vec<Vec<i8>>, axial: Vec<Vec<i8>>) -> Vec<(PointType, Vec<i8>)> {
    let f = factorial.into_iter().map(|p| (PointType::Factorial, p));
    f.chain(axial.into_iter().map(|p| (PointType::Axial, p))).collect()
}

/// How the observed non-centre runs match a candidate.
#[derive(Debug)]
struct Match {
    /// Rows on a point of the candidate, duplicates included.
    matched_rows: usize,
    /// Those rows by point type.
    matched_by_type: Vec<(PointType, usize)>,
    /// Points of the candidate no row is on.
    missing: usize,
    /// Rows on no point of the candidate.
    foreign_rows: Vec<usize>,
}

impl Match {
    fn of(cand: &Candidate, observed: &BTreeMap<Vec<i8>, Vec<usize>>) -> Match {
        let expected: BTreeMap<&Vec<i8>, PointType> = cand.points.iter().map(|(t, p)| (p, *t)).collect();
        let mut matched_by_type: Vec<(PointType, usize)> = Vec::new();
        let mut matched_rows = 0;
        let mut foreign_rows = Vec::new();
        for (point, rows) in observed {
            match expected.get(point) {
                Some(&t) => {
                    matched_rows += rows.len();
                    match matched_by_type.iter_mut().find(|(u, _)| *u == t) {
                        Some((_, n)) => *n += rows.len(),
                        None => matched_by_type.push((t, rows.len())),
                    }
                }
                None => foreign_rows.extend(rows),
            }
        }
        foreign_rows.sort_unstable();
        let missing = cand.points.iter().filter(|(_, p)| !observed.contains_key(p)).count();
        Match { matched_rows, matched_by_type, missing, foreign_rows }
    }

    /// Runs to add plus runs to remove to make the table the candidate design.
    fn score(&self) -> usize {
        self.missing + self.foreign_rows.len()
    }
}

fn short_name(kind: &DesignKind) -> &'static str {
    match kind {
        DesignKind::BoxBehnken => "a Box–Behnken design",
        DesignKind::CentralComposite { .. } => "a central composite design",
        DesignKind::Factorial3 => "a three-level factorial",
    }
}

fn fmt_symbols(point: &[i8], codings: &[Coding]) -> String {
    let coded: Vec<f64> = point.iter().zip(codings).map(|(&s, c)| c.code(s)).collect();
    fmt_point(&coded)
}

fn fmt_natural(point: &[i8], codings: &[Coding]) -> String {
    let parts: Vec<String> =
        point.iter().zip(codings).map(|(&s, c)| format!("{} = {}", c.factor.name, fmt_num(c.natural(s)))).collect();
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::super::{Design, box_behnken, central_composite, factorial3};
    use super::*;
    use proptest::prelude::*;

    /// Reads a CSV fixture of the shared test data (plain comma-separated numbers, one header row).
    fn fixture(name: &str) -> RunTable {
        let path = format!("{}/../tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<String>>();
        let header = split(lines.next().expect("header"));
        RunTable::from_text(header, lines.map(split).collect()).unwrap()
    }

    fn table3() -> (RunTable, Vec<String>) {
        let t = fixture("table3_repose_bbd.csv");
        let factors = t.columns[1..5].to_vec();
        (t, factors)
    }

    /// The natural values of a design in run order, as a run table would hold them.
    fn table_of(d: &Design) -> RunTable {
        RunTable {
            columns: d.factors.iter().map(|f| f.name.clone()).collect(),
            rows: d.in_run_order().iter().map(|p| p.natural.clone()).collect(),
        }
    }

    fn names(d: &Design) -> Vec<String> {
        d.factors.iter().map(|f| f.name.clone()).collect()
    }

    fn factors(k: usize) -> Vec<Factor> {
        // Ranges of the paper's Table 1 and 2, so that natural values are realistic decimals.
        let ranges = [(0.1, 0.3), (0.32, 1.0), (0.01, 0.3), (0.1, 0.5), (0.1, 0.6), (0.02, 0.4), (0.2, 0.7)];
        (0..k).map(|i| Factor::new(format!("x{}", i + 1), ranges[i].0, ranges[i].1).unwrap()).collect()
    }

    fn assert_levels(check: &DesignCheck, want: &[[f64; 3]]) {
        for (j, w) in want.iter().enumerate() {
            assert_eq!(check.levels[j].len(), 3, "factor {j}");
            for (got, w) in check.levels[j].iter().zip(w) {
                // The fixture holds the values as printed; they parse to the same doubles.
                assert_eq!(got, w, "factor {j}");
            }
            assert_eq!((check.factors[j].low, check.factors[j].high), (w[0], w[2]));
        }
    }

    #[test]
    fn paper_table3_is_a_valid_four_factor_box_behnken_with_the_table1_levels() {
        let (t, f) = table3();
        let c = check_design(&t, &f).unwrap();
        assert!(c.valid, "{:?}", c.problems);
        assert_eq!(c.kind, Some(DesignKind::BoxBehnken));
        assert_eq!(c.name, "Box–Behnken, 4 factors, 24 edge + 5 centre = 29 runs");
        assert_eq!(c.center_points, 5);
        assert_levels(&c, &[[0.1, 0.2, 0.3], [0.32, 0.66, 1.0], [0.01, 0.155, 0.3], [0.1, 0.3, 0.5]]);
        // Run 1 of Table 3 is (0.3, 1, 0.155, 0.3) = (+1, +1, 0, 0).
        assert_eq!(c.coded[0], vec![1.0, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn paper_table4_is_a_valid_three_factor_box_behnken_with_the_table2_levels() {
        let t = fixture("table4_slide_bbd.csv");
        let c = check_design(&t, &t.columns[1..4]).unwrap();
        assert!(c.valid, "{:?}", c.problems);
        assert_eq!(c.name, "Box–Behnken, 3 factors, 12 edge + 5 centre = 17 runs");
        assert_levels(&c, &[[0.1, 0.35, 0.6], [0.02, 0.21, 0.4], [0.1, 0.3, 0.5]]);
    }

    #[test]
    fn factor_columns_are_guessed_without_index_and_response_columns() {
        let (t, f) = table3();
        assert_eq!(guess_factor_columns(&t), f);
        let t4 = fixture("table4_slide_bbd.csv");
        assert_eq!(guess_factor_columns(&t4), t4.columns[1..4].to_vec());
    }

    #[test]
    fn coded_copies_in_a_run_sheet_are_not_taken_for_factors() {
        let d = box_behnken(factors(3), None).unwrap();
        let mut t = table_of(&d);
        t.columns.push("x1_coded".into());
        for (row, p) in t.rows.iter_mut().zip(d.in_run_order()) {
            row.push(p.coded[0]);
        }
        assert_eq!(guess_factor_columns(&t), ["x1", "x2", "x3"]);
    }

    #[test]
    fn deleted_run_is_reported_as_a_missing_edge_run_with_its_natural_values() {
        let (mut t, f) = table3();
        t.rows.remove(3); // run 4: (0.2, 0.32, 0.01, 0.3) = (0, -1, -1, 0)
        let c = check_design(&t, &f).unwrap();
        assert!(!c.valid);
        assert_eq!(c.kind, Some(DesignKind::BoxBehnken));
        assert_eq!(c.name, "Box–Behnken, 4 factors, 23 edge + 5 centre = 28 runs");
        assert_eq!(
            c.problems,
            vec![
                "missing edge run (0, -1, -1, 0): surface_energy_J_m2 = 0.2, soil_soil_static_friction = 0.32, \
                 soil_soil_rolling_friction = 0.01, soil_soil_restitution = 0.3"
            ]
        );
    }

    #[test]
    fn run_moved_off_the_levels_is_reported_by_row_and_factor() {
        let (mut t, f) = table3();
        t.rows[6][2] = 0.5; // run 7: (0.3, 0.32, 0.155, 0.3), static friction moved to 0.5
        let c = check_design(&t, &f).unwrap();
        assert!(!c.valid);
        assert_eq!(c.kind, Some(DesignKind::BoxBehnken));
        assert_eq!(c.levels[1], vec![0.32, 0.66, 1.0]);
        assert_eq!(
            c.problems,
            vec![
                "row 7: factor soil_soil_static_friction = 0.5 is off the levels 0.32, 0.66, 1".to_string(),
                "missing edge run (+1, -1, 0, 0): surface_energy_J_m2 = 0.3, soil_soil_static_friction = 0.32, \
                 soil_soil_rolling_friction = 0.155, soil_soil_restitution = 0.3"
                    .to_string(),
            ]
        );
        assert_eq!(c.name, "Box–Behnken, 4 factors, 23 edge + 5 centre + 1 other = 29 runs");
        // The off-level value keeps its linear code: (0.5 - 0.66) / 0.34.
        assert!((c.coded[6][1] - (0.5 - 0.66) / 0.34).abs() < 1e-12);
    }

    #[test]
    fn rows_are_also_named_by_run_number_once_a_run_is_deleted() {
        let (mut t, f) = table3();
        t.rows.remove(3);
        t.rows[5][2] = 0.5; // run 7, now data row 6
        let c = check_design(&t, &f).unwrap();
        assert_eq!(
            c.problems[0],
            "row 6 (run 7): factor soil_soil_static_friction = 0.5 is off the levels 0.32, 0.66, 1"
        );
    }

    #[test]
    fn duplicated_edge_run_is_reported_with_both_rows() {
        let (mut t, f) = table3();
        let first = t.rows[0].clone();
        t.rows[1][1..5].copy_from_slice(&first[1..5]); // factors only; the run column stays 2
        let c = check_design(&t, &f).unwrap();
        assert!(!c.valid);
        assert!(c.problems.contains(&"rows 1, 2 repeat the edge run (+1, +1, 0, 0)".to_string()), "{:?}", c.problems);
        assert!(c.problems.iter().any(|p| p.starts_with("missing edge run (-1, 0, +1, 0)")), "{:?}", c.problems);
    }

    #[test]
    fn run_on_the_levels_but_not_a_design_point_is_reported() {
        let (mut t, f) = table3();
        t.rows[0][1..5].copy_from_slice(&[0.3, 1.0, 0.3, 0.3]); // (+1, +1, +1, 0): three factors at ±1
        let c = check_design(&t, &f).unwrap();
        assert_eq!(c.kind, Some(DesignKind::BoxBehnken));
        assert_eq!(c.problems[0], "row 1: (+1, +1, +1, 0) is not a point of a Box–Behnken design");
    }

    #[test]
    fn factor_with_a_single_level_is_reported() {
        let (mut t, f) = table3();
        for row in &mut t.rows {
            row[4] = 0.3;
        }
        let c = check_design(&t, &f).unwrap();
        assert!(!c.valid && c.kind.is_none());
        assert_eq!(
            c.problems[0],
            "factor soil_soil_restitution has a single level, 0.3, in all 29 rows: it does not vary"
        );
        assert!(c.name.starts_with("Unknown design"), "{}", c.name);
    }

    #[test]
    fn unevenly_spaced_levels_are_reported() {
        let (mut t, f) = table3();
        for row in &mut t.rows {
            if row[2] == 0.66 {
                row[2] = 0.6;
            }
        }
        let c = check_design(&t, &f).unwrap();
        assert!(!c.valid);
        assert_eq!(
            c.problems,
            vec![
                "factor soil_soil_static_friction: the levels 0.32, 0.6, 1 are not evenly spaced (coded 0 would be 0.66)"
            ]
        );
    }

    #[test]
    fn box_behnken_without_centre_points_is_reported() {
        let d = box_behnken(factors(3), Some(0)).unwrap();
        let c = check_design(&table_of(&d), &names(&d)).unwrap();
        assert_eq!(c.kind, Some(DesignKind::BoxBehnken));
        assert!(!c.valid);
        assert!(c.problems[0].starts_with("no centre points"), "{:?}", c.problems);
    }

    #[test]
    fn response_column_taken_as_a_factor_is_reported_as_having_too_many_levels() {
        let (t, mut f) = table3();
        f[3] = "repose_angle_deg".into();
        let c = check_design(&t, &f).unwrap();
        assert!(!c.valid && c.kind.is_none());
        assert!(c.problems[0].starts_with("factor repose_angle_deg has 26 levels (34.46, 35.18,"), "{:?}", c.problems);
    }

    #[test]
    fn unusable_arguments_are_errors() {
        let (t, f) = table3();
        assert!(check_design(&t, &[]).is_err());
        let e = check_design(&t, &[f[0].clone(), f[0].clone()]).unwrap_err();
        assert!(e.to_string().contains("named twice"), "{e}");
        let e = check_design(&t, &["nope".to_string()]).unwrap_err();
        assert!(e.to_string().starts_with("column nope: not found"), "{e}");
    }

    /// The kind the checker should report for a generated design (see [`DesignCheck::kind`]).
    fn expected_kind(d: &Design) -> DesignKind {
        match d.kind {
            DesignKind::CentralComposite { variant: CcdVariant::Inscribed, alpha, half_fraction } => {
                DesignKind::CentralComposite { variant: CcdVariant::Circumscribed, alpha, half_fraction }
            }
            DesignKind::Factorial3 if d.factors.len() == 2 => {
                DesignKind::CentralComposite { variant: CcdVariant::FaceCentred, alpha: 1.0, half_fraction: false }
            }
            ref other => other.clone(),
        }
    }

    fn assert_recognised(d: &Design) {
        let c = check_design(&table_of(d), &names(d)).unwrap();
        assert!(c.valid, "{}: {:?}", d.name(), c.problems);
        assert_eq!(c.center_points, d.center_points(), "{}", d.name());
        match (c.kind.as_ref().unwrap(), expected_kind(d)) {
            (
                DesignKind::CentralComposite { variant: v, alpha: a, half_fraction: h },
                DesignKind::CentralComposite { variant: w, alpha: b, half_fraction: g },
            ) => {
                assert_eq!((*v, *h), (w, g), "{}", d.name());
                // α is recovered from natural values: exact to rounding.
                assert!((a - b).abs() < 1e-9, "{}: α {a} against {b}", d.name());
            }
            (got, want) => assert_eq!(*got, want, "{}", d.name()),
        }
        if !matches!(d.kind, DesignKind::CentralComposite { variant: CcdVariant::Inscribed, .. }) {
            for (got, want) in c.factors.iter().zip(&d.factors) {
                assert!((got.low - want.low).abs() < 1e-12 && (got.high - want.high).abs() < 1e-12, "{}", d.name());
            }
        }
    }

    fn all_designs() -> Vec<Design> {
        let mut out = Vec::new();
        for k in 3..=7 {
            out.push(box_behnken(factors(k), None).unwrap());
        }
        for k in 2..=7 {
            for variant in [CcdVariant::Circumscribed, CcdVariant::FaceCentred, CcdVariant::Inscribed] {
                out.push(central_composite(factors(k), variant, None, false, None).unwrap());
                if k >= 5 {
                    out.push(central_composite(factors(k), variant, None, true, None).unwrap());
                }
            }
            out.push(factorial3(factors(k), Some(2)).unwrap());
        }
        out.push(central_composite(factors(3), CcdVariant::Circumscribed, Some(1.3), false, Some(3)).unwrap());
        out
    }

    #[test]
    fn checker_recognises_every_generated_design_in_standard_order() {
        for d in all_designs() {
            assert_recognised(&d);
        }
    }

    #[test]
    fn checker_names_a_generated_design_as_the_design_names_itself() {
        for d in all_designs() {
            let c = check_design(&table_of(&d), &names(&d)).unwrap();
            let want = d
                .name()
                .replace("(circumscribed", "(circumscribed or inscribed")
                .replace("(inscribed", "(circumscribed or inscribed");
            if d.factors.len() > 2 || d.kind != DesignKind::Factorial3 {
                assert_eq!(c.name, want);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        #[test]
        fn checker_recognises_generated_designs_in_any_run_order(seed in any::<u64>(), which in any::<prop::sample::Index>()) {
            let mut designs = all_designs();
            let mut d = designs.swap_remove(which.index(designs.len()));
            d.randomize(seed);
            assert_recognised(&d);
        }
    }

    #[test]
    fn inscribed_design_is_recovered_with_its_factorial_levels_as_plus_minus_one() {
        let d = central_composite(factors(3), CcdVariant::Inscribed, None, false, None).unwrap();
        let c = check_design(&table_of(&d), &names(&d)).unwrap();
        let alpha = 8f64.powf(0.25);
        assert!((c.factors[0].low - (0.2 - 0.1 / alpha)).abs() < 1e-12);
        assert!((c.levels[0][0] - 0.1).abs() < 1e-15 && (c.levels[0][4] - 0.3).abs() < 1e-15);
    }

    #[test]
    fn rotatable_design_printed_to_four_significant_digits_is_still_recognised() {
        let d = central_composite(factors(4), CcdVariant::Circumscribed, None, false, None).unwrap();
        let mut t = table_of(&d);
        for row in &mut t.rows {
            for v in row.iter_mut() {
                *v = format!("{v:.3e}").parse().unwrap();
            }
        }
        let c = check_design(&t, &names(&d)).unwrap();
        assert!(c.valid, "{:?}", c.problems);
        assert!(c.name.contains("rotatable α = 2"), "{}", c.name);
    }

    #[test]
    fn unequal_axial_distances_are_reported() {
        let d = central_composite(factors(3), CcdVariant::Circumscribed, None, false, None).unwrap();
        let mut t = table_of(&d);
        for row in &mut t.rows {
            // Move x1's axial levels from 0.2 ± 0.168 to 0.2 ± 0.15.
            if (row[0] - 0.2).abs() > 0.11 {
                row[0] = 0.2 + 0.15 * (row[0] - 0.2).signum();
            }
        }
        let c = check_design(&t, &names(&d)).unwrap();
        assert!(!c.valid);
        assert!(
            c.problems[0].starts_with(
                "the axial levels are not at the same coded distance in every factor (α = 1.5 for x1, 1.682 for x2"
            ),
            "{:?}",
            c.problems
        );
    }

    #[test]
    fn two_level_factorial_with_centre_points_is_a_face_centred_design_missing_its_axial_runs() {
        let d = central_composite(factors(3), CcdVariant::FaceCentred, None, false, None).unwrap();
        let mut t = table_of(&d);
        t.rows.retain(|r| {
            let off_centre = r.iter().zip(&d.factors).filter(|(v, f)| (**v - f.center()).abs() > 1e-12).count();
            off_centre != 1
        });
        let c = check_design(&t, &names(&d)).unwrap();
        assert!(matches!(c.kind, Some(DesignKind::CentralComposite { variant: CcdVariant::FaceCentred, .. })));
        assert_eq!(c.problems.len(), 6);
        assert!(
            c.problems[0].starts_with("missing axial run (-1, 0, 0): x1 = 0.1, x2 = 0.66, x3 = 0.155"),
            "{:?}",
            c.problems
        );
    }

    #[test]
    fn table_matching_no_design_is_rejected() {
        // Three factors on three levels, but only the centre and four arbitrary runs.
        let f = factors(3);
        let pick = [[-1.0, -1.0, -1.0], [1.0, 0.0, 1.0], [0.0, 1.0, -1.0], [0.0, 0.0, 0.0]];
        let t = RunTable {
            columns: f.iter().map(|f| f.name.clone()).collect(),
            rows: pick.iter().map(|p| p.iter().zip(&f).map(|(&c, f)| f.to_natural(c)).collect()).collect(),
        };
        let c = check_design(&t, &t.columns).unwrap();
        assert!(!c.valid && c.kind.is_none());
        assert!(c.problems[0].starts_with("the runs match no design demcal knows"), "{:?}", c.problems);
        assert_eq!(c.name, "Unknown design, 3 factors, 4 runs");
    }
}
