//! Systems of FMUs as SSP 1.0 describes them (the format fmpy and OMSimulator read): an
//! `.ssp` archive with `SystemStructure.ssd` at its root, an `.ssd` file whose component
//! sources resolve beside it, or a single `.fmu` as a system of one.
//!
//! What we read: components (FMUs), their connectors, connections (with
//! LinearTransformation), parameter bindings inline and from `.ssv` files at system and
//! component level, the DefaultExperiment, and our step-size annotation. Nested systems,
//! signal dictionaries and parameter mappings are refused with a message, never ignored.

mod info;
mod pack;
pub mod portability;
mod read;
mod schema;
pub mod xml;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use tempfile::TempDir;

use crate::fmu::archive;
use crate::Error;

/// `type` of the SSD annotation that carries our master settings.
pub use info::describe;
pub use pack::pack;

pub const MASTER_ANNOTATION: &str = "org.tunnel-cosim.master";

/// A parameter value as a system file writes it; converted to the variable's own type
/// when it is applied.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
    /// An enumeration item by name (SSV writes names, not numbers).
    Enumeration(String),
    /// Text from the command line, parsed by the variable's type.
    Text(String),
}

impl ParameterValue {
    /// The value as a user writes it (`-1`, `true`, `continuous`).
    pub fn text(&self) -> String {
        match self {
            ParameterValue::Real(x) => x.to_string(),
            ParameterValue::Integer(n) => n.to_string(),
            ParameterValue::Boolean(b) => b.to_string(),
            ParameterValue::String(t)
            | ParameterValue::Enumeration(t)
            | ParameterValue::Text(t) => t.clone(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Parameter {
    pub component: String,
    pub variable: String,
    pub value: ParameterValue,
    /// The unit an `.ssv` Real value is written in, checked against the variable's.
    pub unit: Option<String>,
    /// Where the value was bound, for [`portability`]'s advice.
    pub bound_at: BoundAt,
}

/// Where a parameter value comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum BoundAt {
    /// A system-level ParameterBinding (`component.variable`).
    System,
    /// A ParameterBinding of the component, in the parameter set of that name.
    Component { set: Option<String> },
    /// `--param`, or a program's override.
    Override,
}

#[derive(Clone, Debug)]
pub struct ComponentSpec {
    pub name: String,
    /// The FMU's file (or folder) as found.
    pub source: PathBuf,
    /// What messages call it: `source`, or the `.ssp` and the path inside it.
    pub label: PathBuf,
    /// The `source` attribute as the system file writes it (`resources/x.fmu`).
    pub written_source: String,
    /// Declared connectors `(name, kind, type element)`, checked against the FMU.
    pub connectors: Vec<(String, String, Option<&'static str>)>,
}

#[derive(Clone, Debug)]
pub struct ConnectionSpec {
    pub from: (String, String),
    pub to: (String, String),
    pub factor: f64,
    pub offset: f64,
    /// Copy the number as it is, whatever the two ends' units.
    pub suppress_unit_conversion: bool,
}

/// A system ready to instantiate: where its FMUs are, how they connect, which
/// parameters to set.
#[derive(Clone, Debug)]
pub struct SystemSpec {
    pub name: String,
    /// The file it was read from, for messages.
    pub file: PathBuf,
    pub components: Vec<ComponentSpec>,
    pub connections: Vec<ConnectionSpec>,
    pub parameters: Vec<Parameter>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub algorithm: Option<String>,
    /// `type` of every DefaultExperiment annotation (libcosim reads its step size from
    /// one of them).
    pub experiment_annotations: Vec<String>,
    /// The unpacked `.ssp`, alive as long as the spec.
    _files: Option<Arc<TempDir>>,
    /// What unpacking the `.ssp` wrote (0 for an `.ssd` or an `.fmu`): part of the run's
    /// cap on unpacked bytes.
    pub unpacked_bytes: u64,
    /// The `.ssv` files the system binds, `(source as written, file as found)`: what
    /// [`pack`] puts into an archive beside the FMUs.
    pub parameter_files: Vec<(String, PathBuf)>,
}

impl SystemSpec {
    /// Reads an `.ssp`, an `.ssd` or a lone `.fmu`.
    pub fn load(path: &Path) -> Result<SystemSpec, Error> {
        SystemSpec::load_with_fmu_folders(path, &[])
    }

    /// [`SystemSpec::load`], an `.ssd`'s FMUs also looked for by file name in
    /// `fmu_folders` when they are not where its `source` says (nor beside the `.ssd`).
    pub fn load_with_fmu_folders(
        path: &Path,
        fmu_folders: &[PathBuf],
    ) -> Result<SystemSpec, Error> {
        if !path.exists() {
            return Err(Error::Missing(path.to_owned()));
        }
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("ssp") => {
                let unpacked_bytes = archive::uncompressed_size(path)?;
                let dir = archive::extract(path, "tunnel-cosim-ssp")?;
                let ssd = dir.path().join("SystemStructure.ssd");
                if !ssd.is_file() {
                    return Err(Error::Archive {
                        archive: path.to_owned(),
                        reason: "no SystemStructure.ssd at the archive root".into(),
                    });
                }
                let origin = read::Origin {
                    base: dir.path(),
                    archive: Some(path),
                    fmu_folders: &[],
                };
                let mut spec = read::read_ssd(&origin, &ssd)?;
                spec.file = path.to_owned();
                spec._files = Some(Arc::new(dir));
                spec.unpacked_bytes = unpacked_bytes;
                Ok(spec)
            }
            Some("ssd") => {
                let origin = read::Origin {
                    base: path.parent().unwrap_or(Path::new(".")),
                    archive: None,
                    fmu_folders,
                };
                read::read_ssd(&origin, path)
            }
            Some("fmu") => Ok(SystemSpec::single_fmu(path)),
            _ if path.is_dir() && path.join("modelDescription.xml").is_file() => {
                Ok(SystemSpec::single_fmu(path))
            }
            _ => Err(Error::Unsupported(format!(
                "{}: expected an .ssp, .ssd or .fmu",
                path.display()
            ))),
        }
    }

    fn single_fmu(path: &Path) -> SystemSpec {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "fmu".into());
        SystemSpec {
            name: name.clone(),
            file: path.to_owned(),
            components: vec![ComponentSpec {
                name,
                source: path.to_owned(),
                label: path.to_owned(),
                written_source: path.display().to_string(),
                connectors: Vec::new(),
            }],
            connections: Vec::new(),
            parameters: Vec::new(),
            start_time: None,
            stop_time: None,
            step_size: None,
            algorithm: None,
            experiment_annotations: Vec::new(),
            _files: None,
            unpacked_bytes: 0,
            parameter_files: Vec::new(),
        }
    }

    /// The unpacked `.ssp`, for whoever must keep its files (unpacked FMU folders,
    /// resources) alive longer than the spec.
    pub fn files(&self) -> Option<Arc<TempDir>> {
        self._files.clone()
    }

    /// `component.variable` split; a system of one also takes the bare `variable` (a
    /// structured name such as `body.mass` then stays whole). `None` without a dot.
    pub fn component_and_variable<'a>(&'a self, path: &'a str) -> Option<(&'a str, &'a str)> {
        match self.components.as_slice() {
            [only] => Some((
                only.name.as_str(),
                path.strip_prefix(only.name.as_str())
                    .and_then(|rest| rest.strip_prefix('.'))
                    .unwrap_or(path),
            )),
            _ => path.split_once('.'),
        }
    }

    /// ` (did you mean "robot"?)` for a component name that is not the system's.
    pub fn did_you_mean_component(&self, name: &str) -> String {
        crate::suggest::did_you_mean(name, self.components.iter().map(|c| c.name.as_str()))
    }

    fn error(&self, reason: impl Into<String>) -> Error {
        Error::System {
            system: self.file.display().to_string(),
            reason: reason.into(),
        }
    }
}

impl SystemSpec {
    /// Adds a `component.variable=value` override (from the command line); it wins over
    /// the system file's bindings. The value is text, parsed by the variable's type when
    /// it is applied.
    pub fn override_parameter(&mut self, assignment: &str) -> Result<(), Error> {
        let what = format!("--param {assignment:?}");
        let (path, value) = assignment
            .split_once('=')
            .ok_or_else(|| self.error(format!("{what}: expected component.variable=value")))?;
        self.set_override(
            path,
            ParameterValue::Text(value.to_owned()),
            &what,
            "component.variable=value",
        )
    }

    /// Adds an override of `component.variable` (a system of one also takes the bare
    /// `variable`) with a typed value, as a program (the Python package) has it; it wins
    /// over the system file's bindings, and is converted and checked exactly as a bound or
    /// command-line value is when the system is instantiated.
    pub fn set_parameter(&mut self, name: &str, value: ParameterValue) -> Result<(), Error> {
        self.set_override(
            name,
            value,
            &format!("parameter {name:?}"),
            "component.variable",
        )
    }

    /// The one place that resolves an override's name; `what` and `expected` word its
    /// messages for the caller's syntax.
    fn set_override(
        &mut self,
        path: &str,
        value: ParameterValue,
        what: &str,
        expected: &str,
    ) -> Result<(), Error> {
        let (component, variable) = self
            .component_and_variable(path)
            .ok_or_else(|| self.error(format!("{what}: expected {expected}")))?;
        let (component, variable) = (component.to_owned(), variable.to_owned());
        if !self.components.iter().any(|c| c.name == component) {
            return Err(self.error(format!(
                "{what}: no component {component:?}{}",
                self.did_you_mean_component(&component)
            )));
        }
        self.parameters
            .retain(|p| !(p.component == component && p.variable == variable));
        self.parameters.push(Parameter {
            component,
            variable,
            value,
            unit: None,
            bound_at: BoundAt::Override,
        });
        Ok(())
    }
}
