//! Packaging: from the model declarations and the release cdylibs to `.fmu` archives.
//!
//! The modelDescription.xml comes from the same `Model` type the binary exports, so the
//! archive's interface and GUID match the binary by construction.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use fmi2_export::Model;
use robot_models::registry::{self, ModelVisitor, ShippedFmu};
use zip::write::SimpleFileOptions;

pub mod inspect;
pub mod platforms;
pub mod variables_doc;

pub use platforms::{platforms, Platform};

/// One FMU of the workspace: its entry in [`robot_models::registry`] and what fmu-pack
/// needs of its model type.
pub struct FmuSpec {
    pub identifier: &'static str,
    /// Cargo package that builds the cdylib.
    pub package: &'static str,
    /// The crate's library name, which names its binary on every target
    /// (`target/release/lib<name>.so` on this host, where the tests load it).
    pub lib_name: &'static str,
    pub model_description: fn() -> String,
    /// The FMI 3.0 modelDescription.xml of the same model (`dist/fmi3/<Model>.fmu`).
    pub model_description3: fn() -> String,
    pub documentation: fn() -> String,
    pub check: fn() -> Result<(), String>,
}

/// The [`FmuSpec`] of each registered model.
struct Specs;

impl ModelVisitor for Specs {
    type Output = FmuSpec;
    fn apply<M: Model>(&mut self, fmu: &ShippedFmu) -> FmuSpec {
        FmuSpec {
            identifier: fmu.identifier,
            package: fmu.package,
            lib_name: fmu.lib_name,
            model_description: fmi2_export::model_description::<M>,
            model_description3: fmi2_export::model_description3::<M>,
            documentation: fmi2_export::variable_table::<M>,
            check: || {
                fmi2_export::check_declarations(M::VARIABLES, M::ENUMERATIONS)?;
                fmi2_export::check_fmi3::<M>()
            },
        }
    }
}

/// Every FMU we ship: the registry's ([`robot_models::registry`]), in its order.
pub fn fmus() -> Vec<FmuSpec> {
    registry::every_fmu(&mut Specs)
}

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root exists")
}

/// Where the shipped resources of an FMU live in the source tree.
pub fn resource_source(identifier: &str) -> PathBuf {
    workspace_root()
        .join("fmu-model/models/resources")
        .join(identifier)
}

fn add_tree(zip: &mut zip::ZipWriter<fs::File>, dir: &Path, prefix: &str) -> Result<()> {
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut entries: Vec<_> = fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        if path.is_dir() {
            zip.add_directory(format!("{prefix}{name}/"), options)?;
            add_tree(zip, &path, &format!("{prefix}{name}/"))?;
        } else {
            zip.start_file(format!("{prefix}{name}"), options)?;
            zip.write_all(&fs::read(&path)?)?;
        }
    }
    Ok(())
}

fn documentation_html(spec: &FmuSpec) -> String {
    let table = (spec.documentation)();
    let escaped = table
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title></head>\n<body><h1>{0}</h1><pre>\n{escaped}</pre></body></html>\n", spec.identifier)
}

/// Writes `out_dir/<identifier>.fmu`, the FMI 2.0 archive, with one binary per platform,
/// each `(platform, built library)` checked by [`inspect::check`] first: a binary that is
/// not what its folder promises is refused rather than shipped. The archive is written
/// beside its final name and renamed, so a failure never leaves a partial FMU.
pub fn package(
    spec: &FmuSpec,
    binaries: &[(&Platform, PathBuf)],
    out_dir: &Path,
) -> Result<PathBuf> {
    let folders: Vec<(&str, String, &Path)> = binaries
        .iter()
        .map(|(p, lib)| (p.folder, p.binary_name(spec.identifier), lib.as_path()))
        .collect();
    write_fmu(spec, (spec.model_description)(), &folders, out_dir)
}

/// Writes `out_dir/<identifier>.fmu`, the FMI 3.0 archive (fmu-pack passes `dist/fmi3`):
/// `(FMI 3.0 folder, binary file name, built library)` each, checked as for 2.0.
pub fn package3(
    spec: &FmuSpec,
    binaries: &[(&str, String, PathBuf)],
    out_dir: &Path,
) -> Result<PathBuf> {
    let folders: Vec<(&str, String, &Path)> = binaries
        .iter()
        .map(|(folder, name, lib)| (*folder, name.clone(), lib.as_path()))
        .collect();
    write_fmu(spec, (spec.model_description3)(), &folders, out_dir)
}

fn write_fmu(
    spec: &FmuSpec,
    model_description: String,
    binaries: &[(&str, String, &Path)],
    out_dir: &Path,
) -> Result<PathBuf> {
    (spec.check)().map_err(|e| anyhow::anyhow!("{}: {e}", spec.identifier))?;
    let mut contents = Vec::new();
    for (folder, name, library) in binaries {
        let bytes = fs::read(library).with_context(|| {
            format!(
                "{} ({folder}): build it first, or run without --no-build",
                library.display(),
            )
        })?;
        inspect::check(folder, &bytes)
            .map_err(|e| anyhow::anyhow!("{} for {folder}: {e}", library.display()))?;
        contents.push((*folder, name, bytes));
    }
    if !contents
        .iter()
        .any(|(folder, _, _)| platforms::required(folder))
    {
        bail!("{}: no binary for a required platform", spec.identifier);
    }
    fs::create_dir_all(out_dir)?;
    let target = out_dir.join(format!("{}.fmu", spec.identifier));
    let partial = out_dir.join(format!(".{}.fmu.partial", spec.identifier));
    let file =
        fs::File::create(&partial).with_context(|| format!("creating {}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options)?;
    zip.write_all(model_description.as_bytes())?;
    zip.add_directory("binaries/", options)?;
    for (folder, name, bytes) in &contents {
        zip.add_directory(format!("binaries/{folder}/"), options)?;
        zip.start_file(
            format!("binaries/{folder}/{name}"),
            options.unix_permissions(0o755),
        )?;
        zip.write_all(bytes)?;
    }
    zip.add_directory("documentation/", options)?;
    zip.start_file("documentation/index.html", options)?;
    zip.write_all(documentation_html(spec).as_bytes())?;
    zip.start_file("documentation/variables.md", options)?;
    zip.write_all((spec.documentation)().as_bytes())?;
    zip.add_directory("resources/", options)?;
    let resources = resource_source(spec.identifier);
    if resources.is_dir() {
        add_tree(&mut zip, &resources, "resources/")?;
    }
    zip.finish()?;
    fs::rename(&partial, &target)?;
    Ok(target)
}

/// Writes the committed copies `modelDescription/<identifier>.xml` (FMI 2.0) and
/// `modelDescription/fmi3/<identifier>.xml` (FMI 3.0).
pub fn write_model_description(spec: &FmuSpec, dir: &Path) -> Result<PathBuf> {
    fs::create_dir_all(dir.join("fmi3"))?;
    let path = dir.join(format!("{}.xml", spec.identifier));
    fs::write(&path, (spec.model_description)())?;
    let path3 = dir.join("fmi3").join(format!("{}.xml", spec.identifier));
    fs::write(&path3, (spec.model_description3)())?;
    Ok(path)
}

/// Packs `scenarios/<name>.ssd` into `scenarios/<name>.ssp` (SSP 1.0: the SSD as
/// `SystemStructure.ssd`, each FMU it names at its source path, `resources/<Model>.fmu`,
/// taken from `fmu_dir`), with the master's `pack` (`tunnel-cosim pack`), which writes
/// each archive beside its name, reads it back and renames it.
pub fn package_scenarios(scenario_dir: &Path, fmu_dir: &Path) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let mut ssds: Vec<PathBuf> = fs::read_dir(scenario_dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ssd"))
        .collect();
    ssds.sort();
    for ssd in ssds {
        let target = ssd.with_extension("ssp");
        cosim_master::ssp::pack(&ssd, &[fmu_dir.to_owned()], &target)
            .with_context(|| format!("packing {}", ssd.display()))?;
        written.push(target);
    }
    Ok(written)
}
