//! Opening the files a run reads: archives, system descriptions, parameter sets, model
//! descriptions. They come from anyone, so a name may point at something that is no
//! file: a FIFO blocks the first read until a writer comes, `/dev/zero` never ends. Only
//! regular files are opened (links followed), and text is read up to a cap.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use crate::Error;

/// Largest XML document read: real SSDs, parameter sets and model descriptions are
/// kilobytes to tens of megabytes (a Modelica model of 100,000 variables).
pub const MAX_XML_BYTES: u64 = 256 << 20;

/// Refuses `path` unless it is a regular file (exit 3: a broken input); a file that
/// exists but cannot be read is a file error (exit 5).
pub fn require_regular(path: &Path) -> Result<(), Error> {
    let metadata = std::fs::metadata(path).map_err(|reason| Error::File {
        path: path.to_owned(),
        reason,
    })?;
    if metadata.is_file() {
        return Ok(());
    }
    let kind = if metadata.is_dir() {
        "a directory"
    } else {
        file_kind(&metadata)
    };
    Err(Error::Invalid(format!(
        "{}: is {kind}, not a regular file",
        path.display()
    )))
}

#[cfg(unix)]
fn file_kind(m: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = m.file_type();
    if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "no regular file"
    }
}

#[cfg(not(unix))]
fn file_kind(_: &std::fs::Metadata) -> &'static str {
    "no regular file"
}

/// Opens a regular file for reading.
pub fn open(path: &Path) -> Result<File, Error> {
    require_regular(path)?;
    File::open(path).map_err(|reason| Error::File {
        path: path.to_owned(),
        reason,
    })
}

/// Reads a regular text file of at most [`MAX_XML_BYTES`].
pub fn read_xml(path: &Path) -> Result<String, Error> {
    let mut bytes = Vec::new();
    open(path)?
        .take(MAX_XML_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|reason| Error::File {
            path: path.to_owned(),
            reason,
        })?;
    if bytes.len() as u64 > MAX_XML_BYTES {
        return Err(Error::Invalid(format!(
            "{}: larger than {} MiB; refusing to read it",
            path.display(),
            MAX_XML_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|e| Error::Xml {
        file: path.to_owned(),
        at: None,
        reason: format!("not UTF-8: {e}"),
    })
}
