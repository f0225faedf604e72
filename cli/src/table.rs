//! Reading and writing run tables as CSV files.

use anyhow::{Context, Result};
use rsm::data::RunTable;
use std::path::Path;

/// Reads a CSV run table with a header row; every cell must be a finite number.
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
