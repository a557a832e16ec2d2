//! CSV results written beside their final name and renamed when complete, so a run that
//! fails leaves either no file or the previous complete one, never a partial file that
//! looks finished.
//!
//! The text is made on a writer thread (issue 15): the stepping thread only copies each
//! row's f64s into a block, and full blocks travel to the writer, which formats them
//! (`zmij`, shortest round trip) and writes them while the simulation goes on. Formatting
//! 38 values costs about as much as a third of a keypoints step; on a machine with a
//! free core it no longer adds to the run's wall time (its CPU time stays spent, which
//! `tools/bench` reports beside the wall time). A write error reaches the run at the
//! next block it hands over, at most [`QUEUED_BLOCKS`] blocks after the failing one.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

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

impl Sink {
    /// Starts the kernel writing `length` bytes from `offset` to the disk now, without
    /// waiting (Linux `sync_file_range`), so the fsync before the rename finds little
    /// left to write; without it a result of tens of MB written in a fraction of a second
    /// sits in the page cache until that fsync. Advisory: an error here is not one, the
    /// fsync reports real ones.
    fn start_writeback(&self, offset: u64, length: usize) {
        #[cfg(target_os = "linux")]
        if let Sink::Replace(f) = self {
            use std::os::fd::AsRawFd;
            // SAFETY: sync_file_range takes a descriptor (open: the file is borrowed for
            // the call) and plain integers, and reads or writes no memory of ours; a bad
            // range only fails, and the result is a hint either way.
            unsafe {
                libc::sync_file_range(
                    f.as_file().as_raw_fd(),
                    offset as i64,
                    length as i64,
                    libc::SYNC_FILE_RANGE_WRITE,
                )
            };
        }
        #[cfg(not(target_os = "linux"))]
        let _ = (offset, length);
    }
}

/// Values per block handed to the writer thread (512 KiB: about 1,700 rows of the
/// paper's system), and how many blocks may wait for it before the run waits too.
const BLOCK_VALUES: usize = 1 << 16;
pub const QUEUED_BLOCKS: usize = 2;

/// The writer thread's ends: full blocks go, emptied blocks come back for reuse.
struct Writer {
    blocks: SyncSender<Vec<f64>>,
    spare: Receiver<Vec<f64>>,
    thread: JoinHandle<std::io::Result<Sink>>,
}

pub struct CsvResults {
    /// The file the rows end up in: `--output` with its symbolic links followed, so a
    /// link is written through, not replaced.
    target: PathBuf,
    /// `time` plus the columns: the values of one row.
    width: usize,
    /// Rows not yet handed to the writer, `width` values each, up to `block_values`.
    block: Vec<f64>,
    block_values: usize,
    /// `None` once finished.
    writer: Option<Writer>,
}

/// The writer thread: formats every block's rows and writes them, until the run hangs
/// up (or a write fails, which ends it with the error).
fn write_blocks(
    mut sink: Sink,
    mut written: u64,
    width: usize,
    blocks: Receiver<Vec<f64>>,
    spare: std::sync::mpsc::Sender<Vec<f64>>,
) -> std::io::Result<Sink> {
    let mut numbers = zmij::Buffer::new();
    let mut text = Vec::new();
    for mut block in blocks {
        for row in block.chunks_exact(width) {
            text.extend_from_slice(numbers.format(row[0]).as_bytes());
            for &x in &row[1..] {
                text.push(b',');
                text.extend_from_slice(numbers.format(x).as_bytes());
            }
            text.push(b'\n');
        }
        sink.write_all(&text)?;
        sink.start_writeback(written, text.len());
        written += text.len() as u64;
        text.clear();
        block.clear();
        let _ = spare.send(block);
    }
    Ok(sink)
}

/// Where a result file named `requested` really goes, refused when it cannot be one:
/// a directory, a FIFO (opening it would block until a reader comes), a socket or a
/// block device. `None` for a character device, which is written directly.
fn resolve_target(requested: &Path) -> Result<Option<PathBuf>, Error> {
    if requested == Path::new(STDOUT) {
        return Ok(None);
    }
    let file_error = |source| Error::File {
        path: requested.to_owned(),
        reason: source,
    };
    let refuse = |what: &str| {
        file_error(std::io::Error::other(format!(
            "is {what}, not a file a result can be written to"
        )))
    };
    match std::fs::metadata(requested) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // A dangling symbolic link: write where it points.
            match std::fs::read_link(requested) {
                Ok(link) => Ok(Some(
                    requested.parent().unwrap_or(Path::new(".")).join(link),
                )),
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
                Err(refuse(if kind.is_fifo() {
                    "a FIFO"
                } else if kind.is_socket() {
                    "a socket"
                } else {
                    "a block device"
                }))
            }
            #[cfg(not(unix))]
            {
                let _ = m;
                Err(refuse("no regular file"))
            }
        }
    }
}

/// The result name that means standard output (`--output -`): written into as it
/// comes, like a device.
pub const STDOUT: &str = "-";

/// This process's standard output as a file of its own (a duplicate of descriptor 1).
fn stdout() -> std::io::Result<File> {
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        Ok(File::from(std::io::stdout().as_fd().try_clone_to_owned()?))
    }
    #[cfg(windows)]
    {
        use std::os::windows::io::AsHandle;
        Ok(File::from(
            std::io::stdout().as_handle().try_clone_to_owned()?,
        ))
    }
}

/// Where the rows of a stopped run go: `run.csv` → `run.stopped.csv` (`.stopped` before
/// the extension, or appended to a name without one), beside the result's name, so that
/// neither the name nor a glob for `*.csv` files of complete runs' names can take it for
/// one, and the previous complete result stays.
pub fn stopped_name(output: &Path) -> PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match output.extension() {
        Some(ext) => format!("{stem}.stopped.{}", ext.to_string_lossy()),
        None => format!("{stem}.stopped"),
    };
    output.with_file_name(name)
}

/// The folder a result file is written in (its temporary twin goes there too, so the
/// rename stays on one file system).
fn folder_of(file: &Path) -> &Path {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Checks before a run that `output` can take its result: not a directory, FIFO,
/// socket or block device, not one of the run's `inputs` (an `--output` naming the FMU
/// would overwrite it), and in a folder where a file can be created.
pub fn check_output(output: &Path, inputs: &[&Path]) -> Result<(), Error> {
    let Some(resolved) = resolve_target(output)? else {
        return Ok(());
    };
    let file_error = |source| Error::File {
        path: output.to_owned(),
        reason: source,
    };
    for input in inputs {
        if std::fs::canonicalize(input).is_ok_and(|i| i == resolved) {
            return Err(file_error(std::io::Error::other(format!(
                "is an input of this run ({}); refusing to overwrite it",
                input.display()
            ))));
        }
    }
    temporary_beside(&resolved, ".tunnel-cosim-check.", "", output).map(drop)
}

/// A temporary file in the folder of `resolved`; an error names the file the user asked
/// for (`requested`) and the folder, not the temporary name tempfile's message has.
fn temporary_beside(
    resolved: &Path,
    prefix: &str,
    suffix: &str,
    requested: &Path,
) -> Result<NamedTempFile, Error> {
    let folder = folder_of(resolved);
    tempfile::Builder::new()
        .prefix(prefix)
        .suffix(suffix)
        .tempfile_in(folder)
        .map_err(|e| {
            let why = match e.kind() {
                std::io::ErrorKind::NotFound => {
                    format!("folder {} does not exist", folder.display())
                }
                kind => format!("cannot create a file in {}: {kind}", folder.display()),
            };
            Error::File {
                path: requested.to_owned(),
                reason: std::io::Error::new(e.kind(), why),
            }
        })
}

impl CsvResults {
    /// Starts `target` with a `time` column and `columns`. Everything that can make the
    /// file unwritable is found here, before a simulation runs.
    pub fn create(target: &Path, columns: &[String]) -> Result<CsvResults, Error> {
        CsvResults::create_with_notes(target, columns, &[])
    }

    /// [`CsvResults::create`], the file opened with `notes` as comment lines (`# ` and
    /// the note) before the header: what a run's scenario did, so the file tells it.
    pub fn create_with_notes(
        target: &Path,
        columns: &[String],
        notes: &[String],
    ) -> Result<CsvResults, Error> {
        let file_error = |source| Error::File {
            path: target.to_owned(),
            reason: source,
        };
        let (resolved, mut sink) = match resolve_target(target)? {
            None if target == Path::new(STDOUT) => (
                target.to_owned(),
                Sink::Device(stdout().map_err(file_error)?),
            ),
            None => (
                target.to_owned(),
                Sink::Device(
                    std::fs::OpenOptions::new()
                        .write(true)
                        .open(target)
                        .map_err(file_error)?,
                ),
            ),
            Some(resolved) => {
                let name = resolved
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let partial =
                    temporary_beside(&resolved, &format!(".{name}."), ".partial", target)?;
                // tempfile creates 0600; a result file is for sharing, like any file the user writes.
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    let mode = std::fs::metadata(&resolved)
                        .map(|m| m.permissions().mode() & 0o777)
                        .unwrap_or(0o644);
                    std::fs::set_permissions(partial.path(), std::fs::Permissions::from_mode(mode))
                        .map_err(file_error)?;
                }
                (resolved, Sink::Replace(partial))
            }
        };
        // The header through the csv crate, which quotes a name that needs it; numbers
        // never do, so rows are written directly.
        let mut header = csv::Writer::from_writer(Vec::new());
        header
            .write_record(std::iter::once("time").chain(columns.iter().map(String::as_str)))
            .map_err(|e| csv_error(e, target))?;
        let mut header = header
            .into_inner()
            .map_err(|e| file_error(std::io::Error::other(e.to_string())))?;
        let comments: String = notes
            .iter()
            .map(|n| format!("# {}\n", n.replace(['\n', '\r'], " ")))
            .collect();
        header.splice(0..0, comments.into_bytes());
        sink.write_all(&header).map_err(file_error)?;
        let width = columns.len() + 1;
        let block_values = (BLOCK_VALUES / width).max(1) * width;
        let (blocks, to_write) = sync_channel(QUEUED_BLOCKS);
        let (give_back, spare) = channel();
        let written = header.len() as u64;
        let thread = std::thread::Builder::new()
            .name("csv writer".into())
            .spawn(move || write_blocks(sink, written, width, to_write, give_back))
            .map_err(file_error)?;
        Ok(CsvResults {
            target: resolved,
            width,
            block_values,
            block: Vec::with_capacity(block_values),
            writer: Some(Writer {
                blocks,
                spare,
                thread,
            }),
        })
    }

    /// One row (`values` as wide as the columns); values print in their shortest
    /// round-trip form (`0.1`, `1e-7`, `1e+16`, `-0.0`, `NaN`, `inf`), so a reader gets
    /// the exact f64 back.
    pub fn row(&mut self, time: f64, values: &[f64]) -> Result<(), Error> {
        assert_eq!(
            values.len() + 1,
            self.width,
            "a CSV row must have a value for every column"
        );
        self.block.push(time);
        self.block.extend_from_slice(values);
        if self.block.len() + self.width > self.block_values {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Sends the block to the writer and starts a new one; a writer that has stopped
    /// returns its write error.
    fn hand_over(&mut self) -> Result<(), Error> {
        let Some(writer) = &self.writer else {
            return Err(self.stopped());
        };
        let next = writer
            .spare
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(self.block_values));
        let block = std::mem::replace(&mut self.block, next);
        if writer.blocks.send(block).is_ok() {
            return Ok(());
        }
        // The writer stopped: it failed. Its error, or (it cannot end otherwise) a note.
        match self.join() {
            Err(e) => Err(e),
            Ok(_) => Err(self.file_error(std::io::Error::other("the CSV writer stopped early"))),
        }
    }

    fn file_error(&self, reason: std::io::Error) -> Error {
        Error::File {
            path: self.target.clone(),
            reason,
        }
    }

    /// The error of a call after the writer has stopped (it reported why once).
    fn stopped(&self) -> Error {
        self.file_error(std::io::Error::other(
            "the CSV writer stopped after an earlier error",
        ))
    }

    /// Ends the writer thread after it wrote what it was given; its sink, or its error.
    fn join(&mut self) -> Result<Sink, Error> {
        let Some(writer) = self.writer.take() else {
            return Err(self.stopped());
        };
        drop(writer.blocks);
        let written = writer
            .thread
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the CSV writer thread panicked")));
        written.map_err(|reason| self.file_error(reason))
    }

    /// Writes what is left, flushes and renames the file into place.
    pub fn finish(self) -> Result<PathBuf, Error> {
        let target = self.target.clone();
        self.finish_as(&target)
    }

    /// For a run that was stopped: writes the rows it computed and renames the file to
    /// `stopped` ([`stopped_name`]) instead of the result's name, which keeps the previous
    /// complete result. A device (`/dev/null`, a terminal) got the rows as they came.
    pub fn keep_stopped(self, stopped: &Path) -> Result<PathBuf, Error> {
        self.finish_as(stopped)
    }

    fn finish_as(mut self, name: &Path) -> Result<PathBuf, Error> {
        if !self.block.is_empty() {
            self.hand_over()?;
        }
        let sink = self.join()?;
        let file_error = |reason| self.file_error(reason);
        match sink {
            Sink::Device(mut device) => {
                device.flush().map_err(file_error)?;
                Ok(self.target.clone())
            }
            Sink::Replace(mut file) => {
                file.flush().map_err(file_error)?;
                file.as_file().sync_all().map_err(file_error)?;
                file.persist(name).map_err(|e| file_error(e.error))?;
                Ok(name.to_owned())
            }
        }
    }
}

impl Drop for CsvResults {
    /// A run that failed: the writer is stopped and waited for, so its temporary file is
    /// gone (deleted with the sink) when the caller goes on or the process exits.
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = self.join();
        }
    }
}

fn csv_error(e: csv::Error, target: &Path) -> Error {
    let source = match e.into_kind() {
        csv::ErrorKind::Io(io) => io,
        other => std::io::Error::other(format!("{other:?}")),
    };
    Error::File {
        path: target.to_owned(),
        reason: source,
    }
}

#[cfg(test)]
mod tests {
    use super::CsvResults;
    use robot_models::rng::SplitMix64;

    /// Every finite f64 comes back bit for bit: random bit patterns across all exponents,
    /// subnormals, ±0, the extremes and values near powers of ten.
    #[test]
    fn every_finite_value_reads_back_exactly() {
        let mut rng = SplitMix64::new(2026);
        let mut values: Vec<f64> = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            5e-324,
            -5e-324,
            0.1,
            1e23,
            9007199254740993.0,
        ];
        values.extend(
            (0..200_000)
                .map(|_| f64::from_bits(rng.next_u64()))
                .filter(|x| x.is_finite()),
        );
        values.extend((0..20_000).map(|_| f64::from_bits(rng.next_u64() & 0x000f_ffff_ffff_ffff))); // subnormals
        values.extend(
            (0..20_000)
                .map(|_| f64::from_bits(rng.next_u64() | 0x8000_0000_0000_0000) / 1e300)
                .filter(|x| x.is_finite()),
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("values.csv");
        let columns: Vec<String> = (0..7).map(|i| format!("c.v{i}")).collect();
        let mut csv = CsvResults::create(&path, &columns).unwrap();
        for (k, chunk) in values.chunks(7).enumerate() {
            let mut row = chunk.to_vec();
            row.resize(7, 0.0);
            csv.row(k as f64, &row).unwrap();
        }
        csv.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "time,c.v0,c.v1,c.v2,c.v3,c.v4,c.v5,c.v6"
        );
        let back: Vec<f64> = lines
            .flat_map(|l| {
                l.split(',')
                    .skip(1)
                    .map(|x| x.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect();
        for (i, (a, b)) in values.iter().zip(&back).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "value {i}: wrote {a:e}, read {b:e}"
            );
        }
        assert!(back.len() >= values.len());
    }
}
