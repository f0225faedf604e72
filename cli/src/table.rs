//! Reading and writing run tables as CSV files.

use anyhow::{Context, Result};
use rsm::data::RunTable;
use rsm::design::PointType;
use std::path::Path;

/// Point-type names of the `type` column of a run sheet written by `demcal design`.
const POINT_TYPES: [PointType; 4] = [PointType::Factorial, PointType::Edge, PointType::Axial, PointType::Center];

/// Reads a CSV run table with a header row; every cell must be a finite number, except the text
/// `type` column of a run sheet written by `demcal design` (factorial, edge, axial, center), which
/// is left out so that a sheet can be checked and, once responses are added, fitted as it was
/// written.
pub fn read_run_table(path: &Path) -> Result<RunTable> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_path(path)
        .with_context(|| format!("cannot open run table {}", path.display()))?;
    let header: Vec<String> = reader
        .headers()
        .with_context(|| format!("cannot read the header of {}", path.display()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: cannot read row {}", path.display(), i + 1))?;
        if record.iter().all(|c| c.trim().is_empty()) {
            continue; // a blank line at the end of a hand-edited file
        }
        rows.push(record.iter().map(str::to_string).collect());
    }
    let mut header = header;
    if let Some(type_col) = header.iter().position(|h| h == "type") {
        let is_sheet = rows
            .iter()
            .all(|r: &Vec<String>| r.get(type_col).is_some_and(|c| POINT_TYPES.iter().any(|t| t.as_str() == c)));
        if is_sheet {
            header.remove(type_col);
            for r in &mut rows {
                r.remove(type_col);
            }
        }
    }
    RunTable::from_text(header, rows).with_context(|| format!("in {}", path.display()))
}

/// Writes rows of already formatted cells as CSV to stdout or to a file.
pub fn write_csv(out: Option<&Path>, header: &[String], rows: &[Vec<String>]) -> Result<()> {
    let sink: Box<dyn std::io::Write> = match out {
        Some(p) => Box::new(std::fs::File::create(p).with_context(|| format!("cannot create {}", p.display()))?),
        None => Box::new(std::io::stdout().lock()),
    };
    let mut w = csv::Writer::from_writer(sink);
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    w.flush()?;
    Ok(())
}
