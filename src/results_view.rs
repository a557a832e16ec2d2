//! `tunnel-cosim summary` and `plot`: a result CSV at a glance, without Python.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use tunnel_cosim::master::{summarize, ResultFile};

/// A number in a column of the summary: plain where that reads well, else with an
/// exponent; always 14 wide.
fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-3..1e7).contains(&a) || !x.is_finite() {
        format!("{x:>14.6}")
    } else {
        format!("{x:>14.6e}")
    }
}

/// One screen about a result: rows, time span, and each column's final value and
/// extremes (`columns` only, when given).
pub fn summary(path: &Path, columns: Option<&[String]>) -> Result<String> {
    let result = ResultFile::read(path)?;
    let time = result.columns[0].as_slice();
    let mut s = String::new();
    match (time.first(), time.last()) {
        (Some(first), Some(last)) => writeln!(
            s,
            "{}: {} rows, {} from {first} to {last}",
            path.display(),
            result.rows(),
            result.names[0]
        )?,
        _ => writeln!(s, "{}: no rows", path.display())?,
    }
    let width = result
        .names
        .iter()
        .map(String::len)
        .max()
        .unwrap_or(6)
        .max(6);
    writeln!(
        s,
        "{:<width$} {:>14} {:>14} {:>14}",
        "column", "final", "min", "max"
    )?;
    let chosen: Vec<&str> = match columns {
        Some(c) => c.iter().map(String::as_str).collect(),
        None => result.names[1..].iter().map(String::as_str).collect(),
    };
    for name in chosen {
        if let Some(v) = summarize(result.column(name)?) {
            writeln!(
                s,
                "{name:<width$} {} {} {}",
                number(v.last),
                number(v.min),
                number(v.max)
            )?;
        }
    }
    Ok(s)
}

/// Results with more columns than this need `--columns` to be plotted.
const MOST_LINES_UNASKED: usize = 6;

/// Plots `columns` of a result over its first column (or `x`) into `output` (PNG or SVG;
/// default `<result stem>.png`); the file written.
pub fn plot(
    path: &Path,
    columns: Option<&[String]>,
    x: Option<&str>,
    output: Option<PathBuf>,
) -> Result<PathBuf> {
    let result = ResultFile::read(path)?;
    let names: Vec<&str> = match columns {
        Some(c) => c.iter().map(String::as_str).collect(),
        None if result.names.len() - 1 <= MOST_LINES_UNASKED => {
            result.names[1..].iter().map(String::as_str).collect()
        }
        None => bail!(
            "{} has {} columns: choose some with --columns (e.g. --columns {})",
            path.display(),
            result.names.len() - 1,
            result.names[1..]
                .iter()
                .take(2)
                .cloned()
                .collect::<Vec<_>>()
                .join(",")
        ),
    };
    let x_name = x.unwrap_or(&result.names[0]);
    let x_values = result.column(x_name)?;
    let lines = names
        .iter()
        .map(|n| Ok((*n, result.column(n)?)))
        .collect::<Result<Vec<_>, tunnel_cosim::Error>>()?;
    let output = output.unwrap_or_else(|| path.with_extension("png"));
    let title = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    tunnel_cosim::experiments::plots::columns(&output, &title, (x_name, x_values), &lines)?;
    Ok(output)
}
