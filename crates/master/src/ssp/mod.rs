//! Systems of FMUs as SSP 1.0 describes them (the format fmpy and OMSimulator read): an
//! `.ssp` archive with `SystemStructure.ssd` at its root, an `.ssd` file whose component
//! sources resolve beside it, or a single `.fmu` as a system of one.
//!
//! What we read: components (FMUs), their connectors, connections (with
//! LinearTransformation), parameter bindings inline and from `.ssv` files at system and
//! component level, the DefaultExperiment, and our step-size annotation. Nested systems,
//! signal dictionaries and parameter mappings are refused with a message, never ignored.

pub mod portability;
pub mod xml;

use std::path::{Component as PathComponent, Path, PathBuf};
use std::sync::Arc;

use tempfile::TempDir;

use crate::fmu::archive;
use crate::Error;

/// `type` of the SSD annotation that carries our master settings.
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

#[derive(Clone, Debug)]
pub struct Parameter {
    pub component: String,
    pub variable: String,
    pub value: ParameterValue,
    /// The unit an `.ssv` Real value is written in, checked against the variable's.
    pub unit: Option<String>,
    /// Where the value was bound, for [`portability`]'s advice.
    pub origin: Origin,
}

/// Where a parameter value comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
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
    pub source: PathBuf,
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
}

impl SystemSpec {
    /// Reads an `.ssp`, an `.ssd` or a lone `.fmu`.
    pub fn load(path: &Path) -> Result<SystemSpec, Error> {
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
                let mut spec = read_ssd(&ssd, dir.path(), true)?;
                spec.file = path.to_owned();
                spec._files = Some(Arc::new(dir));
                spec.unpacked_bytes = unpacked_bytes;
                Ok(spec)
            }
            Some("ssd") => read_ssd(path, path.parent().unwrap_or(Path::new(".")), false),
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
        }
    }

    /// The unpacked `.ssp`, for whoever must keep its files (unpacked FMU folders,
    /// resources) alive longer than the spec.
    pub fn files(&self) -> Option<Arc<TempDir>> {
        self._files.clone()
    }

    fn error(&self, reason: impl Into<String>) -> Error {
        Error::System {
            system: self.file.display().to_string(),
            reason: reason.into(),
        }
    }
}

fn system_error(file: &Path, reason: impl Into<String>) -> Error {
    Error::System {
        system: file.display().to_string(),
        reason: reason.into(),
    }
}

/// Resolves a component or `.ssv` source (`what` names it in messages). Inside an
/// archive a source may not leave it.
fn resolve_source(
    file: &Path,
    base: &Path,
    source: &str,
    inside_archive: bool,
    what: &str,
) -> Result<PathBuf, Error> {
    let relative = source.strip_prefix("file:").unwrap_or(source);
    if relative.contains("://") {
        return Err(system_error(
            file,
            format!("{what} {source:?}: only relative file paths are supported"),
        ));
    }
    let p = Path::new(relative);
    if inside_archive
        && (p.is_absolute()
            || p.components()
                .any(|c| matches!(c, PathComponent::ParentDir)))
    {
        return Err(system_error(
            file,
            format!("{what} {source:?} points outside the archive"),
        ));
    }
    let resolved = if p.is_absolute() {
        p.to_owned()
    } else {
        base.join(p)
    };
    if !resolved.exists() {
        return Err(system_error(
            file,
            format!(
                "{what} {source:?} not found (looked for {})",
                resolved.display()
            ),
        ));
    }
    Ok(resolved)
}

fn parameter_value(file: &Path, p: &xml::Parameter) -> Result<ParameterValue, Error> {
    let values = [
        p.real.as_ref().map(|v| ParameterValue::Real(v.value)),
        p.integer.as_ref().map(|v| ParameterValue::Integer(v.value)),
        p.boolean.as_ref().map(|v| ParameterValue::Boolean(v.value)),
        p.string
            .as_ref()
            .map(|v| ParameterValue::String(v.value.clone())),
        p.enumeration
            .as_ref()
            .map(|v| ParameterValue::Enumeration(v.value.clone())),
    ];
    let mut present = values.into_iter().flatten();
    match (present.next(), present.next()) {
        (Some(v), None) => Ok(v),
        _ => Err(system_error(
            file,
            format!(
                "parameter {:?} needs exactly one of Real, Integer, Boolean, String, Enumeration",
                p.name
            ),
        )),
    }
}

/// Collects the parameters of a ParameterBindings element. At system level names are
/// `component.variable`; at component level they are the variable's name.
fn bindings(
    file: &Path,
    base: &Path,
    inside_archive: bool,
    bindings: &Option<xml::ParameterBindings>,
    component: Option<&str>,
) -> Result<Vec<Parameter>, Error> {
    let mut out = Vec::new();
    for b in bindings.iter().flat_map(|b| &b.bindings) {
        if b.parameter_mapping.is_some() {
            return Err(system_error(file, "ParameterMapping is not supported"));
        }
        if b.source_base.as_deref().is_some_and(|base| base != "SSD") {
            return Err(system_error(file, "ParameterBinding sourceBase=\"component\" is not supported (sources resolve against the SSD)"));
        }
        let from_file;
        let set = match (&b.source, &b.parameter_values) {
            (Some(source), None) => {
                let path = resolve_source(file, base, source, inside_archive, "parameter file")?;
                let text = crate::input::read_xml(&path)?;
                from_file = quick_xml::de::from_str::<xml::ParameterSet>(&text).map_err(|e| {
                    Error::Xml {
                        file: path,
                        reason: e.to_string(),
                    }
                })?;
                &from_file
            }
            (None, Some(values)) => &values.parameter_set,
            (None, None) => continue,
            (Some(_), Some(_)) => {
                return Err(system_error(
                    file,
                    "a ParameterBinding has both a source and inline ParameterValues",
                ))
            }
        };
        let origin = match component {
            Some(_) => Origin::Component {
                set: set.name.clone(),
            },
            None => Origin::System,
        };
        collect(
            file,
            &set.parameters.parameters,
            b.prefix.as_deref(),
            component,
            origin,
            &mut out,
        )?;
    }
    Ok(out)
}

fn collect(
    file: &Path,
    params: &[xml::Parameter],
    prefix: Option<&str>,
    component: Option<&str>,
    origin: Origin,
    out: &mut Vec<Parameter>,
) -> Result<(), Error> {
    for p in params {
        // SSP: the binding's prefix is prepended to every name of its parameter source.
        let name = format!("{}{}", prefix.unwrap_or(""), p.name);
        let (component, variable) = match component {
            Some(c) => (c.to_owned(), name.to_owned()),
            None => match name.split_once('.') {
                Some((c, v)) => (c.to_owned(), v.to_owned()),
                None => {
                    return Err(system_error(
                        file,
                        format!(
                            "system-level parameter {:?} must be named component.variable",
                            p.name
                        ),
                    ))
                }
            },
        };
        let unit = p.real.as_ref().and_then(|r| r.unit.clone());
        out.push(Parameter {
            component,
            variable,
            value: parameter_value(file, p)?,
            unit,
            origin: origin.clone(),
        });
    }
    Ok(())
}

fn read_ssd(file: &Path, base: &Path, inside_archive: bool) -> Result<SystemSpec, Error> {
    let text = crate::input::read_xml(file)?;
    let ssd: xml::SystemStructureDescription =
        quick_xml::de::from_str(&text).map_err(|e| Error::Xml {
            file: file.to_owned(),
            reason: e.to_string(),
        })?;
    if !ssd.version.starts_with("1.") {
        return Err(system_error(
            file,
            format!("SSD version {:?}; SSP 1.x is supported", ssd.version),
        ));
    }
    let system = &ssd.system;
    if system
        .connectors
        .as_ref()
        .is_some_and(|c| !c.connectors.is_empty())
    {
        return Err(system_error(
            file,
            "connectors of the top-level system are not supported: connect the components directly",
        ));
    }
    // Component-level bindings first: SSP gives the system level precedence, and the
    // master applies parameters in order, the last one winning.
    let mut parameters = Vec::new();
    let mut components = Vec::new();
    for element in system.elements.iter().flat_map(|e| &e.elements) {
        match element {
            xml::Element::Component(c) => {
                if let Some(kind) = &c.kind {
                    if kind != "application/x-fmu-sharedlibrary" {
                        return Err(system_error(
                            file,
                            format!(
                                "component {:?} has type {kind:?}; only FMUs are supported",
                                c.name
                            ),
                        ));
                    }
                }
                if components.iter().any(|x: &ComponentSpec| x.name == c.name) {
                    return Err(system_error(
                        file,
                        format!("component name {:?} is used twice", c.name),
                    ));
                }
                let source = resolve_source(
                    file,
                    base,
                    &c.source,
                    inside_archive,
                    &format!("component {:?}: FMU", c.name),
                )?;
                let connectors = c
                    .connectors
                    .iter()
                    .flat_map(|c| &c.connectors)
                    .map(|k| (k.name.clone(), k.kind.clone(), k.declared_type()))
                    .collect();
                parameters.extend(bindings(
                    file,
                    base,
                    inside_archive,
                    &c.parameter_bindings,
                    Some(&c.name),
                )?);
                components.push(ComponentSpec {
                    name: c.name.clone(),
                    source,
                    connectors,
                });
            }
            xml::Element::System(s) => {
                return Err(system_error(
                    file,
                    format!("nested system {:?} is not supported", s.name),
                ))
            }
            xml::Element::SignalDictionaryReference(_) => {
                return Err(system_error(file, "signal dictionaries are not supported"))
            }
        }
    }
    if components.is_empty() {
        return Err(system_error(file, "the system has no components"));
    }
    parameters.extend(bindings(
        file,
        base,
        inside_archive,
        &system.parameter_bindings,
        None,
    )?);
    let mut connections = Vec::new();
    for c in system.connections.iter().flat_map(|c| &c.connections) {
        let (Some(from), Some(to)) = (&c.start_element, &c.end_element) else {
            return Err(system_error(file, format!("connection {:?} → {:?} touches the system's own connectors, which are not supported", c.start_connector, c.end_connector)));
        };
        let what = format!(
            "connection {from}.{} → {to}.{}",
            c.start_connector, c.end_connector
        );
        if c.boolean_mapping.is_some()
            || c.integer_mapping.is_some()
            || c.enumeration_mapping.is_some()
        {
            return Err(system_error(
                file,
                format!("{what}: mapping transformations are not supported"),
            ));
        }
        let t = c.linear_transformation.as_ref();
        connections.push(ConnectionSpec {
            from: (from.clone(), c.start_connector.clone()),
            to: (to.clone(), c.end_connector.clone()),
            factor: t.and_then(|t| t.factor).unwrap_or(1.0),
            offset: t.and_then(|t| t.offset).unwrap_or(0.0),
            suppress_unit_conversion: c.suppress_unit_conversion,
        });
    }
    let experiment = ssd.default_experiment.as_ref();
    let master = experiment
        .and_then(|e| e.annotations.as_ref())
        .into_iter()
        .flat_map(|a| &a.annotations)
        .filter(|a| a.kind == MASTER_ANNOTATION)
        .find_map(|a| a.fixed_step_master.as_ref());
    Ok(SystemSpec {
        name: ssd.name.clone(),
        file: file.to_owned(),
        components,
        connections,
        parameters,
        start_time: experiment.and_then(|e| e.start_time),
        stop_time: experiment.and_then(|e| e.stop_time),
        step_size: master.and_then(|m| m.step_size),
        algorithm: master.and_then(|m| m.algorithm.clone()),
        experiment_annotations: experiment
            .and_then(|e| e.annotations.as_ref())
            .into_iter()
            .flat_map(|a| &a.annotations)
            .map(|a| a.kind.clone())
            .collect(),
        _files: None,
        unpacked_bytes: 0,
    })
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
        let single = (self.components.len() == 1).then(|| self.components[0].name.clone());
        let (component, variable) = if let Some(name) = single {
            // A system of one: `variable` or `component.variable`; a structured name such
            // as `body.mass` stays whole.
            let variable = path.strip_prefix(&format!("{name}.")).unwrap_or(path);
            (name, variable.to_owned())
        } else {
            let (c, v) = path
                .split_once('.')
                .ok_or_else(|| self.error(format!("{what}: expected {expected}")))?;
            (c.to_owned(), v.to_owned())
        };
        if !self.components.iter().any(|c| c.name == component) {
            return Err(self.error(format!("{what}: no component {component:?}")));
        }
        self.parameters
            .retain(|p| !(p.component == component && p.variable == variable));
        self.parameters.push(Parameter {
            component,
            variable,
            value,
            unit: None,
            origin: Origin::Override,
        });
        Ok(())
    }
}
