//! CSV results written beside their final name and renamed when complete, so a run that
//! fails leaves either no file or the previous complete one, never a partial file that
//! looks finished.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::Error;

pub struct CsvResults {
    target: PathBuf,
    writer: csv::Writer<BufWriter<NamedTempFile>>,
    field: String,
}

impl CsvResults {
    /// Starts `target` with a `time` column and `columns`.
    pub fn create(target: &Path, columns: &[String]) -> Result<CsvResults, Error> {
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let file_error = |source| Error::File { path: target.to_owned(), source };
        let partial = tempfile::Builder::new().prefix(&format!(".{name}.")).suffix(".partial").tempfile_in(dir).map_err(file_error)?;
        // tempfile creates 0600; a result file is for sharing, like any file the user writes.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(target).map(|m| m.permissions().mode() & 0o777).unwrap_or(0o644);
            std::fs::set_permissions(partial.path(), std::fs::Permissions::from_mode(mode)).map_err(file_error)?;
        }
        let mut writer = csv::Writer::from_writer(BufWriter::new(partial));
        writer.write_record(std::iter::once("time").chain(columns.iter().map(String::as_str))).map_err(csv_error)?;
        Ok(CsvResults { target: target.to_owned(), writer, field: String::with_capacity(32) })
    }

    /// One row; values print in Rust's shortest round-trip form (`Display`), so a reader
    /// gets the exact f64 back. Each value is formatted into one reused buffer, not a new
    /// String per value (34 allocations a row for the paper system).
    pub fn row(&mut self, time: f64, values: &[f64]) -> Result<(), Error> {
        use std::fmt::Write as _;
        for x in std::iter::once(&time).chain(values) {
            self.field.clear();
            write!(self.field, "{x}").expect("formatting into a String");
            self.writer.write_field(&self.field).map_err(csv_error)?;
        }
        self.writer.write_record(None::<&[u8]>).map_err(csv_error)
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> Result<PathBuf, Error> {
        let buffered = self.writer.into_inner().map_err(|e| Error::Io(std::io::Error::other(e.to_string())))?;
        let file_error = |source| Error::File { path: self.target.clone(), source };
        let mut file = buffered.into_inner().map_err(|e| file_error(e.into_error()))?;
        file.flush().map_err(file_error)?;
        file.as_file().sync_all().map_err(file_error)?;
        file.persist(&self.target).map_err(|e| file_error(e.error))?;
        Ok(self.target)
    }
}

fn csv_error(e: csv::Error) -> Error {
    Error::Io(std::io::Error::other(e.to_string()))
}
