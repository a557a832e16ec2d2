//! An `.ssp` made from an `.ssd` and its FMUs (`tunnel-cosim pack`): the `.ssd` unchanged
//! as `SystemStructure.ssd`, every FMU and `.ssv` it names at the path its `source`
//! attribute gives, so the archive reads as the `.ssd` did. Written beside its name and
//! renamed when complete, then read back as a check.

use std::io::Write;
use std::path::{Component as PathComponent, Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

use super::SystemSpec;
use crate::Error;

/// What [`pack`] wrote: the archive and its entries beside `SystemStructure.ssd`.
#[derive(Debug)]
pub struct Packed {
    pub archive: PathBuf,
    pub entries: Vec<String>,
}

/// A source as an entry name: relative, inside the archive, with `/` separators.
fn entry_name(system: &Path, what: &str, source: &str) -> Result<String, Error> {
    let relative = source.strip_prefix("file:").unwrap_or(source);
    let path = Path::new(relative);
    let inside = !path.is_absolute()
        && path
            .components()
            .all(|c| matches!(c, PathComponent::Normal(_) | PathComponent::CurDir));
    if !inside {
        return Err(Error::System {
            system: system.display().to_string(),
            reason: format!("{what} source {source:?} is not a path inside an archive: write it relative to the .ssd, without '..' (e.g. resources/{})", path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()),
        });
    }
    Ok(path
        .components()
        .filter_map(|c| match c {
            PathComponent::Normal(n) => Some(n.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect::<Vec<_>>()
        .join("/"))
}

/// Packs the `.ssd` at `ssd` (its FMUs found as [`SystemSpec::load_with_fmu_folders`]
/// finds them) into the `.ssp` `output`.
pub fn pack(ssd: &Path, fmu_folders: &[PathBuf], output: &Path) -> Result<Packed, Error> {
    if !ssd
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd"))
    {
        return Err(Error::Unsupported(format!(
            "{}: pack takes an .ssd",
            ssd.display()
        )));
    }
    let spec = SystemSpec::load_with_fmu_folders(ssd, fmu_folders)?;
    let mut files: Vec<(String, PathBuf, CompressionMethod)> = Vec::new();
    for c in &spec.components {
        let what = format!("component {:?}:", c.name);
        // FMUs are zip archives already: stored, not deflated again.
        files.push((
            entry_name(ssd, &what, &c.written_source)?,
            c.source.clone(),
            CompressionMethod::Stored,
        ));
    }
    for (source, path) in &spec.parameter_files {
        files.push((
            entry_name(ssd, "parameter file", source)?,
            path.clone(),
            CompressionMethod::Deflated,
        ));
    }
    files.sort_by(|a, b| a.0.cmp(&b.0));
    files.dedup_by(|a, b| a.0 == b.0);
    if files.iter().any(|(_, path, _)| path.is_dir()) {
        return Err(Error::Unsupported(format!(
            "{}: an FMU given as a folder cannot be packed; pack the .fmu archive",
            ssd.display()
        )));
    }
    let file_error = |reason| Error::File {
        path: output.to_owned(),
        reason,
    };
    let same = |a: &Path| std::fs::canonicalize(a).ok() == std::fs::canonicalize(output).ok();
    if output.exists() && (same(ssd) || files.iter().any(|(_, path, _)| same(path))) {
        return Err(file_error(std::io::Error::other(
            "is an input of the system; refusing to overwrite it",
        )));
    }
    let folder = match output.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let partial = tempfile::Builder::new()
        .prefix(".tunnel-cosim-pack.")
        .suffix(".ssp")
        .tempfile_in(folder)
        .map_err(file_error)?;
    let mut zip = zip::ZipWriter::new(partial.as_file());
    let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    let zip_error = |e: zip::result::ZipError| file_error(std::io::Error::other(e.to_string()));
    zip.start_file("SystemStructure.ssd", deflated)
        .map_err(zip_error)?;
    zip.write_all(crate::input::read_xml(ssd)?.as_bytes())
        .map_err(file_error)?;
    for (entry, path, method) in &files {
        zip.start_file(entry.as_str(), deflated.compression_method(*method))
            .map_err(zip_error)?;
        std::io::copy(&mut crate::input::open(path)?, &mut zip).map_err(file_error)?;
    }
    zip.finish().map_err(zip_error)?;
    partial.as_file().sync_all().map_err(file_error)?;
    // The archive must read as the .ssd did, before it takes its name.
    SystemSpec::load(partial.path())?;
    partial.persist(output).map_err(|e| file_error(e.error))?;
    Ok(Packed {
        archive: output.to_owned(),
        entries: files.into_iter().map(|(entry, ..)| entry).collect(),
    })
}
