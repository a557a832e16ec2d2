//! A result CSV read back (ours, or any with a header row of names and rows of numbers,
//! such as fmpy's): for `tunnel-cosim summary` and `plot`. Values parse as written
//! (`0.1`, `1e-7`, `NaN`, `inf`), so a result of ours comes back bit for bit.

use std::path::Path;

use crate::Error;

/// The columns of a result file, the first one (`time` in ours) included.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultFile {
    pub names: Vec<String>,
    /// One vector per name, each as long as the file has rows.
    pub columns: Vec<Vec<f64>>,
}

fn broken(path: &Path, reason: String) -> Error {
    Error::Invalid(format!("{}: {reason}", path.display()))
}

impl ResultFile {
    pub fn read(path: &Path) -> Result<ResultFile, Error> {
        let file = crate::input::open(path)?;
        // `#` lines are comments: a run with a scenario says what it did in them.
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_reader(std::io::BufReader::new(file));
        let names: Vec<String> = reader
            .headers()
            .map_err(|e| broken(path, e.to_string()))?
            .iter()
            .map(str::to_owned)
            .collect();
        if names.is_empty() {
            return Err(broken(path, "no header row of column names".into()));
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (k, record) in reader.records().enumerate() {
            let record = record.map_err(|e| broken(path, e.to_string()))?;
            for (c, field) in record.iter().enumerate() {
                let value = field.trim().parse::<f64>().map_err(|_| {
                    broken(
                        path,
                        format!(
                            "row {}, column {:?}: {field:?} is not a number",
                            k + 1,
                            names[c]
                        ),
                    )
                })?;
                columns[c].push(value);
            }
        }
        Ok(ResultFile { names, columns })
    }

    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The column called `name`, or an error with the closest name.
    pub fn column(&self, name: &str) -> Result<&[f64], Error> {
        match self.names.iter().position(|n| n == name) {
            Some(k) => Ok(&self.columns[k]),
            None => Err(Error::Invalid(format!(
                "no column {name:?}{}",
                crate::suggest::did_you_mean(name, self.names.iter().map(String::as_str))
            ))),
        }
    }
}

/// A column's last value and extremes (NaN ignored; `None` when it has no number).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnSummary {
    pub last: f64,
    pub min: f64,
    pub max: f64,
}

pub fn summarize(values: &[f64]) -> Option<ColumnSummary> {
    let last = *values.last()?;
    let numbers = values.iter().copied().filter(|x| !x.is_nan());
    let min = numbers.clone().fold(f64::INFINITY, f64::min);
    let max = numbers.fold(f64::NEG_INFINITY, f64::max);
    Some(ColumnSummary { last, min, max })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_result_reads_back_exactly_and_summarizes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        let mut csv =
            super::super::CsvResults::create(&path, &["a.x".into(), "a.y".into()]).unwrap();
        for (t, x, y) in [(0.0, 0.1, f64::NAN), (0.5, -2.0, 3.0), (1.0, 1e-7, 1.0)] {
            csv.row(t, &[x, y]).unwrap();
        }
        csv.finish().unwrap();
        let r = ResultFile::read(&path).unwrap();
        assert_eq!(r.names, ["time", "a.x", "a.y"]);
        assert_eq!(r.rows(), 3);
        assert_eq!(r.column("a.x").unwrap(), [0.1, -2.0, 1e-7]);
        let s = summarize(r.column("a.y").unwrap()).unwrap();
        assert_eq!((s.last, s.min, s.max), (1.0, 1.0, 3.0));
        assert!(r
            .column("a.z")
            .unwrap_err()
            .to_string()
            .ends_with("(did you mean \"a.x\"?)"));
        std::fs::write(&path, "time,a\n0,1\n1,oops\n").unwrap();
        let e = ResultFile::read(&path).unwrap_err().to_string();
        assert!(
            e.ends_with("row 2, column \"a\": \"oops\" is not a number"),
            "{e}"
        );
    }
}
