//! The stage files the experiment's stages write (atomically) and read back: the CSV tables, by
//! column and setting.

use std::path::Path;

use super::super::error::ExperimentError;
use crate::store::write_atomic;

/// Writes `out/name` atomically.
pub fn write(out: &Path, name: &str, text: &str) -> Result<(), ExperimentError> {
    let path = out.join(name);
    Ok(write_atomic(&path, text.as_bytes())?)
}

/// A CSV file of ours read back: header and rows of cells (by the one CSV reader, `input::csv`).
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), ExperimentError> {
    let damaged = |e: &dyn std::fmt::Display| {
        ExperimentError::Stage(format!(
            "{}: {e} (damaged, or from another version): rerun without --resume",
            path.display()
        ))
    };
    let text = crate::input::read_input_text(path, crate::input::MAX_CSV_BYTES, "stage file")
        .map_err(|e| ExperimentError::Io(e.to_string()))?;
    let mut csv = crate::input::csv::Csv::new(&text).map_err(|e| damaged(&e))?;
    let mut rows = Vec::new();
    csv.rows::<crate::input::csv::CsvError>(|_, r| {
        rows.push(r.iter().map(str::to_string).collect());
        Ok(())
    })
    .map_err(|e| damaged(&e))?;
    Ok((csv.header, rows))
}

/// One column of a CSV read back, as numbers (empty cells are NaN).
pub fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Result<Vec<f64>, ExperimentError> {
    let i = position(header, name)?;
    Ok(rows.iter().map(|r| r.get(i).and_then(|c| c.parse().ok()).unwrap_or(f64::NAN)).collect())
}

/// One text column of a CSV read back.
pub fn text_column(
    header: &[String],
    rows: &[Vec<String>],
    name: &str,
) -> Result<Vec<String>, ExperimentError> {
    let i = position(header, name)?;
    Ok(rows.iter().map(|r| r.get(i).cloned().unwrap_or_default()).collect())
}

/// The rows of a stage file in one setting (its `visible` column).
pub fn of_setting(
    h: &[String],
    rows: &[Vec<String>],
    visible: bool,
) -> Result<Vec<Vec<String>>, ExperimentError> {
    let v = text_column(h, rows, "visible")?;
    Ok(rows.iter().zip(v).filter(|(_, v)| *v == visible.to_string()).map(|(r, _)| r.clone()).collect())
}

/// Where column `name` is; a stage file without it is damaged or foreign.
fn position(header: &[String], name: &str) -> Result<usize, ExperimentError> {
    header.iter().position(|h| h == name).ok_or_else(|| {
        ExperimentError::Stage(format!(
            "a stage file has no column {name} (damaged, or from another version): rerun without --resume"
        ))
    })
}
