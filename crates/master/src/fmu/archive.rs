//! Safe extraction of zip archives (`.fmu`, `.ssp`) into a temporary folder.
//!
//! An archive comes from someone else, so every entry is checked before a byte is
//! written: no absolute paths, no `..`, no symbolic links, and a cap on the total
//! uncompressed size that holds even when an entry's header lies about its size (the
//! copy reads at most the declared size plus one byte and refuses anything longer).

use std::collections::HashMap;
use std::fs;
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

use tempfile::TempDir;

use crate::Error;

/// Largest total uncompressed size we extract. Real FMUs are megabytes; a zip bomb is not.
pub const MAX_UNCOMPRESSED_BYTES: u64 = 2 << 30;

fn refuse(archive: &Path, reason: String) -> Error {
    Error::Archive {
        archive: archive.to_owned(),
        reason,
    }
}

/// The longest file or folder name an entry may have: 255 bytes is what Linux, macOS
/// and Windows allow for one name.
const MAX_NAME_BYTES: usize = 255;
/// The longest entry path accepted: far beyond any FMU's, and short enough that the
/// temporary folder's path plus this stays under every platform's path limit.
const MAX_ENTRY_BYTES: usize = 1024;

/// Why an entry name is too long to unpack, if it is: the archive is at fault (a file
/// system would refuse it with ENAMETOOLONG, which reads as a file error).
fn name_too_long(name: &str) -> Option<String> {
    if name.len() > MAX_ENTRY_BYTES {
        return Some(format!(
            "an entry name is {} bytes long, more than the {MAX_ENTRY_BYTES} accepted ({:?}...)",
            name.len(),
            name.chars().take(40).collect::<String>()
        ));
    }
    let longest = name.split(['/', '\\']).map(str::len).max().unwrap_or(0);
    (longest > MAX_NAME_BYTES).then(|| {
        format!(
            "entry {:?}... has a name of {longest} bytes, more than the {MAX_NAME_BYTES} a file system allows",
            name.chars().take(40).collect::<String>()
        )
    })
}

/// Whether an entry name stays inside the extraction folder.
fn entry_is_enclosed(name: &str) -> bool {
    if name.starts_with('/') || name.starts_with('\\') || name.contains('\0') {
        return false;
    }
    // A drive letter (`C:`) or a backslash path escapes on some tools; refuse both.
    if name.as_bytes().get(1) == Some(&b':') || name.contains('\\') {
        return false;
    }
    Path::new(name)
        .components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
}

/// What unpacking `archive` would write, from its central directory (nothing is
/// extracted; a lying size header is still caught while copying): for the cap on a
/// whole run, checked before the first archive is unpacked.
pub fn uncompressed_size(archive: &Path) -> Result<u64, Error> {
    uncompressed_size_except(archive, |_| false)
}

/// [`uncompressed_size`] without the entries `skip` names (those
/// [`extract_except`] leaves packed).
pub fn uncompressed_size_except(
    archive: &Path,
    skip: impl Fn(&Path) -> bool,
) -> Result<u64, Error> {
    let mut zip = zip::ZipArchive::new(crate::input::open(archive)?)
        .map_err(|e| refuse(archive, format!("not a zip archive: {e}")))?;
    let mut total: u64 = 0;
    for i in 0..zip.len() {
        let entry = zip
            .by_index_raw(i)
            .map_err(|e| refuse(archive, format!("entry {i}: {e}")))?;
        if entry.enclosed_name().is_some_and(|p| skip(&p)) {
            continue;
        }
        total = total.saturating_add(entry.size());
    }
    Ok(total)
}

/// The text of entry `name` of `archive` without extracting anything, `None` when there
/// is no such entry; an entry over `limit` bytes, or not UTF-8, is refused.
pub fn read_entry(archive: &Path, name: &str, limit: u64) -> Result<Option<String>, Error> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(crate::input::open(archive)?)
        .map_err(|e| refuse(archive, format!("not a zip archive: {e}")))?;
    let entry = match zip.by_name(name) {
        Ok(entry) => entry,
        Err(zip::result::ZipError::FileNotFound) => return Ok(None),
        Err(e) => return Err(refuse(archive, format!("entry {name}: {e}"))),
    };
    let mut text = String::new();
    entry
        .take(limit + 1)
        .read_to_string(&mut text)
        .map_err(|e| refuse(archive, format!("entry {name}: {e}")))?;
    if text.len() as u64 > limit {
        return Err(refuse(
            archive,
            format!("entry {name} is over {limit} bytes"),
        ));
    }
    Ok(Some(text))
}

/// Extracts `archive` into a new temporary folder; `prefix` names the folder for a reader
/// of /tmp. The folder is removed when the returned `TempDir` drops.
pub fn extract(archive: &Path, prefix: &str) -> Result<TempDir, Error> {
    extract_with_limit(archive, prefix, MAX_UNCOMPRESSED_BYTES)
}

pub fn extract_with_limit(archive: &Path, prefix: &str, limit: u64) -> Result<TempDir, Error> {
    extract_except(archive, prefix, limit, |_| false).map(|(dir, _)| dir)
}

/// Extracts `archive` like [`extract_with_limit`] (every entry checked), except the files
/// and folders `skip` names by their path inside the archive; returns the skipped files'
/// paths beside the folder.
/// An FMU's binaries for other platforms are most of its bytes (a universal macOS
/// library alone is two), and a run loads only its own: unpacking them took a setup of
/// the paper's four FMUs from 7 to 170 ms.
pub fn extract_except(
    archive: &Path,
    prefix: &str,
    limit: u64,
    skip: impl Fn(&Path) -> bool,
) -> Result<(TempDir, Vec<PathBuf>), Error> {
    let file = crate::input::open(archive)?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| refuse(archive, format!("not a zip archive: {e}")))?;
    // The zip crate keeps the last of entries that share a name; which one a tool
    // unpacks then differs from tool to tool.
    if zip.has_duplicate_names() {
        return Err(refuse(
            archive,
            "two entries name the same file (duplicate names in the central directory)".into(),
        ));
    }

    // Check every entry first, so a bad archive writes nothing at all: where it points,
    // what it is, that no two entries name one path and that no file stands where
    // another entry needs a folder.
    let mut total: u64 = 0;
    let mut files: HashMap<PathBuf, String> = HashMap::new();
    let mut folders: HashMap<PathBuf, String> = HashMap::new();
    for i in 0..zip.len() {
        let entry = zip
            .by_index_raw(i)
            .map_err(|e| refuse(archive, format!("entry {i}: {e}")))?;
        let name = entry
            .name()
            .map_err(|e| refuse(archive, format!("entry {i} has an unreadable name: {e}")))?
            .into_owned();
        if let Some(reason) = name_too_long(&name) {
            return Err(refuse(archive, reason));
        }
        if !entry_is_enclosed(&name) || entry.enclosed_name().is_none() {
            return Err(refuse(
                archive,
                format!("entry {name:?} points outside the archive (absolute path or `..`)"),
            ));
        }
        if entry.is_symlink() {
            return Err(refuse(
                archive,
                format!("entry {name:?} is a symbolic link"),
            ));
        }
        let path: PathBuf = entry
            .enclosed_name()
            .expect("checked above")
            .components()
            .filter(|c| matches!(c, Component::Normal(_)))
            .collect();
        if path.as_os_str().is_empty() {
            if entry.is_dir() {
                continue; // "./" names the root, which exists.
            }
            return Err(refuse(
                archive,
                format!("entry {name:?} names no file (empty or `.`)"),
            ));
        }
        let seen = if entry.is_dir() {
            folders.insert(path.clone(), name.clone())
        } else {
            files.insert(path.clone(), name.clone())
        };
        if let Some(first) = seen.filter(|_| !entry.is_dir()) {
            return Err(refuse(
                archive,
                format!("entries {first:?} and {name:?} name the same file"),
            ));
        }
        for ancestor in path
            .ancestors()
            .skip(1)
            .filter(|a| !a.as_os_str().is_empty())
        {
            folders
                .entry(ancestor.to_owned())
                .or_insert_with(|| name.clone());
        }
        if !skip(&path) {
            total = total.saturating_add(entry.size());
        }
        if total > limit {
            return Err(refuse(
                archive,
                format!("uncompressed size exceeds {limit} bytes"),
            ));
        }
    }
    let mut conflicts: Vec<(&String, &String)> = files
        .iter()
        .filter_map(|(path, name)| folders.get(path).map(|other| (name, other)))
        .collect();
    conflicts.sort();
    if let Some((file, other)) = conflicts.first() {
        return Err(refuse(
            archive,
            format!("entry {file:?} is a file where entry {other:?} needs a folder"),
        ));
    }

    let dir = tempfile::Builder::new()
        .prefix(&format!("{prefix}-"))
        .tempdir()?;
    let mut skipped = Vec::new();
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| refuse(archive, format!("entry {i}: {e}")))?;
        let relative = entry.enclosed_name().expect("checked above");
        if skip(&relative) {
            if !entry.is_dir() {
                skipped.push(relative);
            }
            continue;
        }
        let target = dir.path().join(&relative);
        let writing = |e: io::Error| Error::File {
            path: archive.join(&relative),
            reason: e,
        };
        if entry.is_dir() {
            fs::create_dir_all(&target).map_err(writing)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(writing)?;
        }
        let declared = entry.size();
        let mut out = fs::File::create(&target).map_err(writing)?;
        let copied = io::copy(&mut (&mut entry).take(declared + 1), &mut out)
            .map_err(|e| refuse(archive, format!("entry {:?}: {e}", relative.display())))?;
        if copied > declared {
            return Err(refuse(
                archive,
                format!(
                    "entry {:?} is larger than its header says",
                    relative.display()
                ),
            ));
        }
        #[cfg(unix)]
        if let Some(mode) = entry.unix_mode() {
            use std::os::unix::fs::PermissionsExt;
            fs::set_permissions(&target, fs::Permissions::from_mode(mode & 0o755 | 0o600))?;
        }
    }
    Ok((dir, skipped))
}

#[cfg(test)]
mod tests {
    use super::{entry_is_enclosed, name_too_long};

    #[test]
    fn names_too_long_for_a_file_system_are_the_archives_fault() {
        assert!(name_too_long("resources/keypoints.csv").is_none());
        assert!(name_too_long(&format!("a/{}", "b".repeat(255))).is_none());
        let one = name_too_long(&format!("a/{}/c", "b".repeat(256))).unwrap();
        assert!(one.contains("name of 256 bytes"), "{one}");
        let path = name_too_long(&"d/".repeat(2500)).unwrap();
        assert!(path.contains("5000 bytes long"), "{path}");
    }

    #[test]
    fn enclosed_names() {
        for ok in [
            "modelDescription.xml",
            "binaries/linux64/a.so",
            "./resources/x.csv",
            "a..b/c",
        ] {
            assert!(entry_is_enclosed(ok), "{ok}");
        }
        for bad in [
            "/etc/passwd",
            "../x",
            "a/../../x",
            "resources/../../x",
            "C:/x",
            "a\\..\\x",
            "\\x",
        ] {
            assert!(!entry_is_enclosed(bad), "{bad}");
        }
    }
}
