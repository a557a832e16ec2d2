//! An FMI 2.0 or 3.0 co-simulation FMU from anywhere: unpacked into a temporary folder
//! that lives as long as the `Fmu` or any instance of it, its modelDescription.xml parsed
//! (3.0 into the same shape, [`model_description3`]), the binary of the machine's
//! platform loaded on first use: FMI 2.0 `binaries/linux64/<modelIdentifier>.so`,
//! `win64/….dll`, `darwin64/….dylib` ([`host_platform`]), FMI 3.0
//! `binaries/x86_64-linux/…`, `x86_64-windows`, `x86_64-darwin`, `aarch64-darwin`,
//! `aarch64-linux` ([`host_platform3`]).

pub mod archive;
mod fmi3_type;
mod info;
pub mod model_description;
pub mod model_description3;
mod validate;

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use tempfile::TempDir;

pub use info::describe;
pub use model_description::{
    Causality, ModelDescription, ScalarVariable, Value, Variability, VariableType,
};
pub use model_description3::Fmi3Type;
pub use validate::{check_description, validate, validate_with};

use crate::fmi2::{Binary, InstantiateOptions};
use crate::instance::Instance;
use crate::Error;

/// The unpacked files: a temporary folder we own, or a folder the user unpacked.
#[derive(Debug)]
enum Files {
    /// An unpacked archive, and the files left packed: other platforms' binaries.
    Temporary(TempDir, Vec<PathBuf>),
    Borrowed(PathBuf),
}

impl Files {
    fn path(&self) -> &Path {
        match self {
            Files::Temporary(t, _) => t.path(),
            Files::Borrowed(p) => p,
        }
    }

    fn left_packed(&self) -> &[PathBuf] {
        match self {
            Files::Temporary(_, skipped) => skipped,
            Files::Borrowed(_) => &[],
        }
    }
}

/// What opening the FMU archive `source` unpacks, in bytes (this machine's binaries and
/// everything outside `binaries/`): its share of a run's unpack cap.
pub fn unpacked_size(source: &Path) -> Result<u64, Error> {
    archive::uncompressed_size_except(source, other_platforms_binary)
}

/// The model description of the FMU archive (or unpacked folder) `source`, read without
/// unpacking anything: `None` when it has none or it does not parse (opening the FMU
/// then says why). For what is decided before a run unpacks, and for advice.
pub fn peek_description(source: &Path) -> Result<Option<ModelDescription>, Error> {
    let xml = if source.is_dir() {
        std::fs::read_to_string(source.join("modelDescription.xml")).ok()
    } else {
        archive::read_entry(source, "modelDescription.xml", 16 << 20)?
    };
    Ok(xml.and_then(|xml| ModelDescription::parse(&xml).ok()))
}

/// Whether the FMU archive `source` says `canBeInstantiatedOnlyOncePerProcess`, from its
/// modelDescription.xml alone (for the unpacking cap, before anything is unpacked); an
/// archive whose description cannot be read says no here and fails when it is opened.
pub fn only_once_per_process(source: &Path) -> Result<bool, Error> {
    Ok(peek_description(source)?.is_some_and(|d| {
        d.co_simulation
            .is_some_and(|cs| cs.can_be_instantiated_only_once_per_process)
    }))
}

/// Whether `entry` (a path inside an FMU) is in the binaries folder of a platform other
/// than this machine's, which a run never loads and so is not unpacked.
fn other_platforms_binary(entry: &Path) -> bool {
    let mut parts = entry.components().map(|c| c.as_os_str());
    // The version is not known before the description is read: this machine's folder
    // of either standard is kept.
    let ours = |p: &std::ffi::OsStr| {
        host_platform().is_some_and(|(h, _)| p == h)
            || host_platform3().is_some_and(|(h, _)| p == h)
    };
    match (parts.next(), parts.next()) {
        (Some(top), Some(platform)) => top == "binaries" && !ours(platform),
        _ => false,
    }
}

pub struct Fmu {
    /// The `.fmu` file (or folder) it was opened from.
    pub source: PathBuf,
    /// What messages call it: `source`, or for an FMU inside an `.ssp` the archive and
    /// the path inside (`scenarios/a.ssp: resources/x.fmu`, [`crate::error::inside`]).
    pub label: PathBuf,
    files: Arc<Files>,
    pub description: ModelDescription,
    binary: OnceLock<Arc<Binary>>,
    /// An FMI 3.0 FMU's binary.
    binary3: OnceLock<Arc<crate::fmi3::Binary>>,
    /// The binary as its isolated instances see it: one for all of them, so a fatal
    /// status of one stops calls to every other.
    isolated: OnceLock<Arc<Binary>>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("source", &self.source)
            .field("model", &self.description.model_name)
            .finish()
    }
}

impl Fmu {
    /// Opens an `.fmu` archive or an unpacked FMU folder and parses its model description.
    pub fn open(source: &Path) -> Result<Fmu, Error> {
        Fmu::open_as(source, source)
    }

    /// [`Fmu::open`], messages naming the FMU `label` (see [`Fmu::label`]).
    pub fn open_as(source: &Path, label: &Path) -> Result<Fmu, Error> {
        let mut fmu = Fmu::open_unlabelled(source)
            .map_err(|e| e.with_paths(|p| crate::error::shown_as(p, source, label)))?;
        fmu.label = label.to_owned();
        Ok(fmu)
    }

    fn open_unlabelled(source: &Path) -> Result<Fmu, Error> {
        if !source.exists() {
            return Err(Error::Missing(source.to_owned()));
        }
        let files = if source.is_dir() {
            Files::Borrowed(source.to_owned())
        } else {
            let stem = source
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "fmu".into());
            let (dir, skipped) = archive::extract_except(
                source,
                &format!("tunnel-cosim-{stem}"),
                archive::MAX_UNCOMPRESSED_BYTES,
                other_platforms_binary,
            )?;
            Files::Temporary(dir, skipped)
        };
        let xml_path = files.path().join("modelDescription.xml");
        let xml = crate::input::read_xml(&xml_path).map_err(|e| match e {
            // A missing description is a broken FMU; inside an unpacked archive the
            // temporary path would mean nothing to the user.
            Error::File { reason, .. }
                if !source.is_dir() || reason.kind() == std::io::ErrorKind::NotFound =>
            {
                Error::Xml {
                    file: source.join("modelDescription.xml"),
                    at: None,
                    reason: reason.to_string(),
                }
            }
            e => e,
        })?;
        let description = ModelDescription::parse(&xml)
            .map_err(|problem| problem.in_file(source.join("modelDescription.xml")))?;
        if description.fmi_version != "2.0" && description.fmi_version != "3.0" {
            return Err(Error::Unsupported(format!(
                "{}: fmiVersion {:?}; only FMI 2.0 and 3.0 are supported",
                source.display(),
                description.fmi_version
            )));
        }
        let Some(cs) = &description.co_simulation else {
            return Err(Error::Unsupported(format!(
                "{}: the FMU offers no CoSimulation interface",
                source.display()
            )));
        };
        // The identifier names the binary's file: it must not name a path.
        if cs.model_identifier.is_empty()
            || !cs
                .model_identifier
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(Error::Xml {
                file: source.join("modelDescription.xml"),
                at: None,
                reason: format!(
                    "modelIdentifier {:?} is not a C identifier",
                    cs.model_identifier
                ),
            });
        }
        Ok(Fmu {
            source: source.to_owned(),
            label: source.to_owned(),
            files: Arc::new(files),
            description,
            binary: OnceLock::new(),
            binary3: OnceLock::new(),
            isolated: OnceLock::new(),
        })
    }

    pub fn model_identifier(&self) -> &str {
        &self
            .description
            .co_simulation
            .as_ref()
            .expect("checked in open")
            .model_identifier
    }

    /// The unpacked folder.
    pub fn root(&self) -> &Path {
        self.files.path()
    }

    /// Whether the FMU is an FMI 3.0 one.
    pub fn is_fmi3(&self) -> bool {
        self.description.fmi_version.starts_with('3')
    }

    /// Where this machine's binary is, whether or not the FMU has it.
    pub fn binary_path(&self) -> Result<PathBuf, Error> {
        let (platform, standard) = if self.is_fmi3() {
            (host_platform3(), "FMI 3.0")
        } else {
            (host_platform(), "FMI 2.0")
        };
        let (folder, extension) = platform.ok_or_else(|| {
            Error::Unsupported(format!(
                "{standard} names no platform folder for {} {}",
                std::env::consts::OS,
                std::env::consts::ARCH
            ))
        })?;
        Ok(self
            .root()
            .join("binaries")
            .join(folder)
            .join(format!("{}.{extension}", self.model_identifier())))
    }

    /// The platform folders under `binaries/` holding a file named after the model
    /// identifier, sorted: what the FMU offers when this machine's binary is missing.
    pub fn platforms(&self) -> Vec<String> {
        let stem = format!("{}.", self.model_identifier());
        let mut found: Vec<String> = std::fs::read_dir(self.root().join("binaries"))
            .into_iter()
            .flatten()
            .flatten()
            .filter(|dir| {
                std::fs::read_dir(dir.path())
                    .into_iter()
                    .flatten()
                    .flatten()
                    .any(|f| f.file_name().to_string_lossy().starts_with(&stem))
            })
            .map(|dir| dir.file_name().to_string_lossy().into_owned())
            .collect();
        // Those left packed: binaries/<platform>/<file>.
        found.extend(self.files.left_packed().iter().filter_map(|p| {
            let parts: Vec<_> = p
                .components()
                .map(|c| c.as_os_str().to_string_lossy())
                .collect();
            (parts.len() == 3 && parts[2].starts_with(&stem)).then(|| parts[1].to_string())
        }));
        found.sort();
        found.dedup();
        found
    }

    /// `resources/` as FMI 3.0's `resourcePath`: an absolute path with a trailing
    /// separator (§2.3.1).
    pub fn resource_path(&self) -> String {
        let mut path = self.root().join("resources").display().to_string();
        path.push(std::path::MAIN_SEPARATOR);
        path
    }

    /// `file://` URI of `resources/`, as FMI 2.0 §2.1.8 asks for `fmuResourceLocation`:
    /// `file:///tmp/x/resources` here, `file:///C:/Users/x/resources` on Windows.
    pub fn resource_uri(&self) -> String {
        file_uri(&self.root().join("resources"))
    }

    /// Loads the binary (once) and resolves every function of its standard.
    pub fn load_binary(&self) -> Result<(), Error> {
        if self.is_fmi3() {
            self.binary3().map(drop)
        } else {
            self.binary().map(drop)
        }
    }

    /// An FMI 3.0 FMU's binary, loaded once with every function the master calls.
    pub fn binary3(&self) -> Result<Arc<crate::fmi3::Binary>, Error> {
        if let Some(b) = self.binary3.get() {
            return Ok(b.clone());
        }
        let path = self.binary_path()?;
        if !path.is_file() {
            return Err(self.missing_binary(&path));
        }
        let loaded = Arc::new(crate::fmi3::Binary::load(&path).map_err(|e| self.named_inside(e))?);
        Ok(self.binary3.get_or_init(|| loaded).clone())
    }

    /// Loads the binary (once) and resolves every FMI 2.0 function.
    pub fn binary(&self) -> Result<Arc<Binary>, Error> {
        if let Some(b) = self.binary.get() {
            return Ok(b.clone());
        }
        if self.is_fmi3() {
            return Err(Error::Unsupported(format!(
                "{} is an FMI 3.0 FMU: its binary is loaded by Fmu::binary3",
                self.label.display()
            )));
        }
        let path = self.binary_path()?;
        if !path.is_file() {
            return Err(self.missing_binary(&path));
        }
        let loaded = Arc::new(Binary::load(&path).map_err(|e| match e {
            Error::LoadBinary { binary, reason } if reason.contains("undefined symbol: _Py") => Error::LoadBinary {
                binary,
                reason: format!("{reason} (a PythonFMU binary expects libpython in the process: start the master with LD_PRELOAD=libpython3.X.so)"),
            },
            other => other,
        }).map_err(|e| self.named_inside(e))?);
        Ok(self.binary.get_or_init(|| loaded).clone())
    }

    pub(crate) fn missing_binary(&self, path: &Path) -> Error {
        Error::MissingBinary {
            binary: path.strip_prefix(self.root()).unwrap_or(path).to_owned(),
            fmu: self.label.clone(),
            offered: self.platforms(),
        }
    }

    /// `e` with the files of the unpacked folder named inside the FMU's [`Fmu::label`].
    fn named_inside(&self, e: Error) -> Error {
        let root = self.root().to_owned();
        e.with_paths(|p| match p.strip_prefix(&root) {
            Ok(entry) => crate::error::inside(&self.label, entry),
            Err(_) => p.to_owned(),
        })
    }

    /// A new co-simulation instance. It keeps the unpacked folder alive, so resources
    /// stay readable even when this `Fmu` is dropped first. An FMI 3.0 FMU that declares
    /// `hasEventMode` is instantiated with `eventModeUsed`; every FMI 3.0 one with
    /// `earlyReturnAllowed` (the master completes a step returned early).
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, Error> {
        if self.is_fmi3() {
            let cs = self.description.co_simulation.as_ref();
            let options = crate::fmi3::InstantiateOptions {
                resource_path: Some(self.resource_path()),
                logging_on,
                echo: logging_on,
                silent: false,
                event_mode_used: cs.is_some_and(|cs| cs.has_event_mode),
                early_return_allowed: true,
            };
            let mut instance = crate::fmi3::Instance::instantiate(
                self.binary3()?,
                name,
                &self.description.guid,
                crate::fmi3::variables_of(&self.description),
                &options,
            )?;
            instance.keep_alive(self.files.clone());
            return Ok(Instance::V3(instance));
        }
        let options = InstantiateOptions {
            resource_uri: Some(self.resource_uri()),
            logging_on,
            echo: logging_on,
            ..InstantiateOptions::default()
        };
        let mut instance = crate::fmi2::Instance::instantiate(
            self.binary()?,
            name,
            &self.description.guid,
            &options,
        )?;
        instance.keep_alive(self.files.clone());
        Ok(Instance::V2(instance))
    }

    /// A new instance in a host process of its own ([`crate::fmi2::isolated`]): the
    /// library is never loaded into this process. FMI 2.0 only: the host's protocol
    /// carries FMI 2.0 calls, and an FMI 3.0 FMU is refused rather than run in-process.
    pub fn instantiate_isolated(
        &self,
        name: &str,
        logging_on: bool,
        isolation: &crate::fmi2::isolated::Isolation,
    ) -> Result<Instance, Error> {
        if self.is_fmi3() {
            return Err(Error::Unsupported(format!(
                "{} is an FMI 3.0 FMU, and --isolate runs FMI 2.0 FMUs only (the fmu-host protocol carries FMI 2.0 calls): run it without --isolate, as another user or in a container if it is not trusted",
                self.label.display()
            )));
        }
        let binary = match self.isolated.get() {
            Some(b) => b.clone(),
            None => {
                let path = self.binary_path()?;
                if !path.is_file() {
                    return Err(self.missing_binary(&path));
                }
                let loaded = Arc::new(crate::fmi2::isolated::binary(&path, isolation)?);
                self.isolated.get_or_init(|| loaded).clone()
            }
        };
        let options = InstantiateOptions {
            resource_uri: Some(self.resource_uri()),
            logging_on,
            echo: logging_on,
            ..InstantiateOptions::default()
        };
        let mut instance =
            crate::fmi2::Instance::instantiate(binary, name, &self.description.guid, &options)?;
        instance.keep_alive(self.files.clone());
        Ok(Instance::V2(instance))
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.description.variable(name)
    }

    /// `x.fmu has no variable "name" (did you mean "other"?)`: the message for a name
    /// that [`Fmu::variable`] does not know.
    pub fn no_variable(&self, name: &str) -> String {
        format!(
            "{} has no variable {name:?}{}",
            self.label.display(),
            crate::suggest::did_you_mean(
                name,
                self.description.variables().iter().map(|v| v.name.as_str())
            )
        )
    }
}

/// The FMI 2.0 platform folder (§2.1.13) of the machine this master runs on, and the
/// extension of its shared libraries; `None` where the standard names no folder. macOS on
/// Apple Silicon says darwin64 too: FMI 2.0 has no arm64 folder, and fmpy and the
/// universal binaries of exporters use darwin64 for both.
pub fn host_platform() -> Option<(&'static str, &'static str)> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some(("linux64", "so")),
        ("linux", "x86") => Some(("linux32", "so")),
        ("windows", "x86_64") => Some(("win64", "dll")),
        ("windows", "x86") => Some(("win32", "dll")),
        ("macos", "x86_64" | "aarch64") => Some(("darwin64", "dylib")),
        _ => None,
    }
}

/// The FMI 3.0 platform tuple (§2.5.1.1, `<arch>-<sys>`) of this machine, and its shared
/// libraries' extension; `None` where the standard names none.
pub fn host_platform3() -> Option<(&'static str, &'static str)> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some(("x86_64-linux", "so")),
        ("linux", "aarch64") => Some(("aarch64-linux", "so")),
        ("linux", "x86") => Some(("x86-linux", "so")),
        ("windows", "x86_64") => Some(("x86_64-windows", "dll")),
        ("windows", "x86") => Some(("x86-windows", "dll")),
        ("macos", "x86_64") => Some(("x86_64-darwin", "dylib")),
        ("macos", "aarch64") => Some(("aarch64-darwin", "dylib")),
        _ => None,
    }
}

/// A `file://` URI of an absolute path, percent-encoded; a Windows path's backslashes
/// become slashes and its drive letter keeps its colon.
fn file_uri(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let text = text.strip_prefix("//?/").unwrap_or(&text);
    let encoded: String = text
        .bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' | b':' => {
                (b as char).to_string()
            }
            _ => format!("%{b:02X}"),
        })
        .collect();
    if encoded.starts_with('/') {
        format!("file://{encoded}")
    } else {
        format!("file:///{encoded}")
    }
}

/// FMUs opened once and shared by every system that names the same file: a sweep of
/// hundreds of runs then unpacks and loads each binary once instead of per run. Only for
/// FMUs whose instances are independent (`canBeInstantiatedOnlyOncePerProcess="false"`);
/// others are opened afresh each time.
#[derive(Default)]
pub struct FmuCache {
    fmus: std::sync::Mutex<std::collections::HashMap<PathBuf, Arc<Fmu>>>,
}

impl FmuCache {
    pub fn open(&self, source: &Path) -> Result<Arc<Fmu>, Error> {
        self.open_as(source, source)
    }

    /// [`FmuCache::open`], messages naming the FMU `label` ([`Fmu::open_as`]).
    pub fn open_as(&self, source: &Path, label: &Path) -> Result<Arc<Fmu>, Error> {
        if let Some(f) = self.fmus.lock().ok().and_then(|m| m.get(source).cloned()) {
            return Ok(f);
        }
        let fmu = Arc::new(Fmu::open_as(source, label)?);
        fmu.load_binary()?;
        let shareable = fmu
            .description
            .co_simulation
            .as_ref()
            .is_some_and(|cs| !cs.can_be_instantiated_only_once_per_process);
        if shareable {
            if let Ok(mut m) = self.fmus.lock() {
                m.insert(source.to_owned(), fmu.clone());
            }
        }
        Ok(fmu)
    }
}
