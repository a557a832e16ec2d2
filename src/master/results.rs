//! CSV results written beside their final name and renamed when complete, so a run that
//! fails leaves either no file or the previous complete one, never a partial file that
//! looks finished.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::Error;

/// Where the rows go: a temporary file renamed over the result when complete, or, for a
/// character device such as `/dev/null` or a terminal, the device itself (renaming over
/// a device node would replace it with a regular file).
enum Sink {
    Replace(NamedTempFile),
    Device(File),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::Replace(f) => f.write(buf),
            Sink::Device(f) => f.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::Replace(f) => f.flush(),
            Sink::Device(f) => f.flush(),
        }
    }
}

pub struct CsvResults {
    /// The file the rows end up in: `--output` with its symbolic links followed, so a
    /// link is written through, not replaced.
    target: PathBuf,
    writer: csv::Writer<BufWriter<Sink>>,
    field: String,
}

/// Where a result file named `requested` really goes, refused when it cannot be one:
/// a directory, a FIFO (opening it would block until a reader comes), a socket or a
/// block device. `None` for a character device, which is written directly.
fn resolve_target(requested: &Path) -> Result<Option<PathBuf>, Error> {
    let file_error = |source| Error::File { path: requested.to_owned(), reason: source };
    let refuse = |what: &str| file_error(std::io::Error::other(format!("is {what}, not a file a result can be written to")));
    match std::fs::metadata(requested) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // A dangling symbolic link: write where it points.
            match std::fs::read_link(requested) {
                Ok(link) => Ok(Some(requested.parent().unwrap_or(Path::new(".")).join(link))),
                Err(_) => Ok(Some(requested.to_owned())),
            }
        }
        Err(e) => Err(file_error(e)),
        Ok(m) if m.is_file() => Ok(Some(std::fs::canonicalize(requested).map_err(file_error)?)),
        Ok(m) if m.is_dir() => Err(refuse("a directory")),
        Ok(m) => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::FileTypeExt;
                let kind = m.file_type();
                if kind.is_char_device() {
                    return Ok(None);
                }
                Err(refuse(if kind.is_fifo() { "a FIFO" } else if kind.is_socket() { "a socket" } else { "a block device" }))
            }
            #[cfg(not(unix))]
            {
                let _ = m;
                Err(refuse("no regular file"))
            }
        }
    }
}

/// Checks before a run that `output` can take its result: not a directory, FIFO,
/// socket or block device, not one of the run's `inputs` (an `--output` naming the FMU
/// would overwrite it), and in a folder where a file can be created.
pub fn check_output(output: &Path, inputs: &[&Path]) -> Result<(), Error> {
    let Some(resolved) = resolve_target(output)? else { return Ok(()) };
    let file_error = |source| Error::File { path: output.to_owned(), reason: source };
    for input in inputs {
        if std::fs::canonicalize(input).is_ok_and(|i| i == resolved) {
            return Err(file_error(std::io::Error::other(format!("is an input of this run ({}); refusing to overwrite it", input.display()))));
        }
    }
    let dir = match resolved.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    tempfile::Builder::new().prefix(".tunnel-cosim-check.").tempfile_in(dir).map(drop).map_err(file_error)
}

impl CsvResults {
    /// Starts `target` with a `time` column and `columns`. Everything that can make the
    /// file unwritable is found here, before a simulation runs.
    pub fn create(target: &Path, columns: &[String]) -> Result<CsvResults, Error> {
        let file_error = |source| Error::File { path: target.to_owned(), reason: source };
        let (resolved, sink) = match resolve_target(target)? {
            None => (target.to_owned(), Sink::Device(std::fs::OpenOptions::new().write(true).open(target).map_err(file_error)?)),
            Some(resolved) => {
                let dir = match resolved.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
                let name = resolved.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let partial = tempfile::Builder::new().prefix(&format!(".{name}.")).suffix(".partial").tempfile_in(dir).map_err(file_error)?;
                // tempfile creates 0600; a result file is for sharing, like any file the user writes.
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    let mode = std::fs::metadata(&resolved).map(|m| m.permissions().mode() & 0o777).unwrap_or(0o644);
                    std::fs::set_permissions(partial.path(), std::fs::Permissions::from_mode(mode)).map_err(file_error)?;
                }
                (resolved, Sink::Replace(partial))
            }
        };
        let mut writer = csv::Writer::from_writer(BufWriter::new(sink));
        writer.write_record(std::iter::once("time").chain(columns.iter().map(String::as_str))).map_err(|e| csv_error(e, target))?;
        Ok(CsvResults { target: resolved, writer, field: String::with_capacity(32) })
    }

    /// One row; values print in Rust's shortest round-trip form (`Display`), so a reader
    /// gets the exact f64 back. Each value is formatted into one reused buffer, not a new
    /// String per value (34 allocations a row for the paper system).
    pub fn row(&mut self, time: f64, values: &[f64]) -> Result<(), Error> {
        use std::fmt::Write as _;
        for x in std::iter::once(&time).chain(values) {
            self.field.clear();
            write!(self.field, "{x}").expect("formatting into a String");
            self.writer.write_field(&self.field).map_err(|e| csv_error(e, &self.target))?;
        }
        self.writer.write_record(None::<&[u8]>).map_err(|e| csv_error(e, &self.target))
    }

    /// Flushes and renames the file into place.
    pub fn finish(self) -> Result<PathBuf, Error> {
        let target = self.target;
        let file_error = |source| Error::File { path: target.clone(), reason: source };
        let buffered = self.writer.into_inner().map_err(|e| file_error(std::io::Error::other(e.to_string())))?;
        match buffered.into_inner().map_err(|e| file_error(e.into_error()))? {
            Sink::Device(mut device) => device.flush().map_err(file_error)?,
            Sink::Replace(mut file) => {
                file.flush().map_err(file_error)?;
                file.as_file().sync_all().map_err(file_error)?;
                file.persist(&target).map_err(|e| file_error(e.error))?;
            }
        }
        Ok(target)
    }
}

fn csv_error(e: csv::Error, target: &Path) -> Error {
    let source = match e.into_kind() {
        csv::ErrorKind::Io(io) => io,
        other => std::io::Error::other(format!("{other:?}")),
    };
    Error::File { path: target.to_owned(), reason: source }
}
