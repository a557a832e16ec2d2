//! Reading a `SystemStructure.ssd` (and the `.ssv` files it binds) into a [`SystemSpec`]:
//! names checked against SSP 1.0's ([`super::schema`]), component and parameter sources
//! resolved, and every message naming a file as the user knows it, never by the
//! temporary folder an `.ssp` was unpacked into.

use std::path::{Component as PathComponent, Path, PathBuf};

use super::MASTER_ANNOTATION;
use super::{
    schema, xml, BoundAt, ComponentSpec, ConnectionSpec, Parameter, ParameterValue, SystemSpec,
};
use crate::Error;

/// Where a system file's sources are and how messages name them.
pub(super) struct Origin<'a> {
    /// The folder relative sources resolve against: the `.ssd`'s, or the unpacked `.ssp`.
    pub base: &'a Path,
    /// The `.ssp` as the user named it, when `base` is its unpacked copy: sources may not
    /// leave it, and its files are named inside it (`a.ssp: resources/x.fmu`).
    pub archive: Option<&'a Path>,
    /// Folders where an `.ssd`'s FMUs are looked for by file name when they are not
    /// where the source says (`--fmu DIR`).
    pub fmu_folders: &'a [PathBuf],
}

impl Origin<'_> {
    /// What messages call `path`, a file of the system.
    pub fn label(&self, path: &Path) -> PathBuf {
        match (self.archive, path.strip_prefix(self.base)) {
            (Some(archive), Ok(entry)) => crate::error::inside(archive, entry),
            _ => path.to_owned(),
        }
    }

    fn error(&self, file: &Path, reason: impl Into<String>) -> Error {
        Error::System {
            system: self.label(file).display().to_string(),
            reason: reason.into(),
        }
    }

    /// Reads an XML file of the system: its names checked against SSP's, then parsed,
    /// both with the line and column of what is wrong.
    fn parse<T: serde::de::DeserializeOwned>(
        &self,
        file: &Path,
        roots: &[&'static str],
    ) -> Result<T, Error> {
        let text = crate::input::read_xml(file).map_err(|e| self.relabel(e))?;
        crate::xml::check_names(&text, roots, schema::RULES)
            .and_then(|()| crate::xml::from_str(&text))
            .map_err(|problem| problem.in_file(self.label(file)))
    }

    fn relabel(&self, e: Error) -> Error {
        e.with_paths(|p| self.label(p))
    }

    /// Resolves a component or `.ssv` source (`what` names it in messages): as written,
    /// relative to the system file; for an `.ssd`'s FMU also by its file name beside
    /// the `.ssd` and in each of [`Origin::fmu_folders`]. Inside an archive a source may
    /// not leave it.
    fn resolve(&self, file: &Path, source: &str, what: &str, fmu: bool) -> Result<PathBuf, Error> {
        let relative = source.strip_prefix("file:").unwrap_or(source);
        if relative.contains("://") {
            return Err(self.error(
                file,
                format!("{what} {source:?}: only relative file paths are supported"),
            ));
        }
        let p = Path::new(relative);
        if self.archive.is_some()
            && (p.is_absolute()
                || p.components()
                    .any(|c| matches!(c, PathComponent::ParentDir)))
        {
            return Err(self.error(
                file,
                format!("{what} {source:?} points outside the archive"),
            ));
        }
        let mut candidates = vec![self.base.join(p)];
        if let (None, true, Some(name)) = (self.archive, fmu, p.file_name()) {
            candidates.push(self.base.join(name));
            candidates.extend(self.fmu_folders.iter().map(|f| f.join(name)));
        }
        candidates.dedup();
        if let Some(found) = candidates.iter().find(|c| c.exists()) {
            return Ok(found.clone());
        }
        let looked: Vec<String> = candidates
            .iter()
            .map(|c| self.label(c).display().to_string())
            .collect();
        let hint = if self.archive.is_none() && fmu {
            "; put the FMU there or name its folder with --fmu DIR"
        } else {
            ""
        };
        Err(self.error(
            file,
            format!(
                "{what} {source:?} not found (looked for {}){hint}",
                looked.join(", ")
            ),
        ))
    }
}

fn parameter_value(
    origin: &Origin,
    file: &Path,
    p: &xml::Parameter,
) -> Result<ParameterValue, Error> {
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
        _ => Err(origin.error(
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
    origin: &Origin,
    file: &Path,
    bindings: &Option<xml::ParameterBindings>,
    component: Option<&str>,
    files: &mut Vec<(String, PathBuf)>,
) -> Result<Vec<Parameter>, Error> {
    let mut out = Vec::new();
    for b in bindings.iter().flat_map(|b| &b.bindings) {
        if b.parameter_mapping.is_some() {
            return Err(origin.error(file, "ParameterMapping is not supported"));
        }
        if b.source_base.as_deref().is_some_and(|base| base != "SSD") {
            return Err(origin.error(file, "ParameterBinding sourceBase=\"component\" is not supported (sources resolve against the SSD)"));
        }
        let from_file;
        let set = match (&b.source, &b.parameter_values) {
            (Some(source), None) => {
                let path = origin.resolve(file, source, "parameter file", false)?;
                from_file = origin.parse::<xml::ParameterSet>(&path, schema::SSV_ROOTS)?;
                files.push((source.clone(), path));
                &from_file
            }
            (None, Some(values)) => &values.parameter_set,
            (None, None) => continue,
            (Some(_), Some(_)) => {
                return Err(origin.error(
                    file,
                    "a ParameterBinding has both a source and inline ParameterValues",
                ))
            }
        };
        for p in &set.parameters.parameters {
            let at = (component, set.name.as_deref());
            out.push(parameter(origin, file, p, b.prefix.as_deref(), at)?);
        }
    }
    Ok(out)
}

fn parameter(
    origin: &Origin,
    file: &Path,
    p: &xml::Parameter,
    prefix: Option<&str>,
    (component, set): (Option<&str>, Option<&str>),
) -> Result<Parameter, Error> {
    let bound_at = match component {
        Some(_) => BoundAt::Component {
            set: set.map(str::to_owned),
        },
        None => BoundAt::System,
    };
    // SSP: the binding's prefix is prepended to every name of its parameter source.
    let name = format!("{}{}", prefix.unwrap_or(""), p.name);
    let (component, variable) = match component {
        Some(c) => (c.to_owned(), name.to_owned()),
        None => match name.split_once('.') {
            Some((c, v)) => (c.to_owned(), v.to_owned()),
            None => {
                return Err(origin.error(
                    file,
                    format!(
                        "system-level parameter {:?} must be named component.variable",
                        p.name
                    ),
                ))
            }
        },
    };
    Ok(Parameter {
        component,
        variable,
        value: parameter_value(origin, file, p)?,
        unit: p.real.as_ref().and_then(|r| r.unit.clone()),
        bound_at,
    })
}

/// The components, their component-level parameters appended to `parameters`.
fn components(
    origin: &Origin,
    file: &Path,
    system: &xml::System,
    parameters: &mut Vec<Parameter>,
    files: &mut Vec<(String, PathBuf)>,
) -> Result<Vec<ComponentSpec>, Error> {
    let mut components: Vec<ComponentSpec> = Vec::new();
    for element in system.elements.iter().flat_map(|e| &e.elements) {
        let c = match element {
            xml::Element::Component(c) => c,
            xml::Element::System(s) => {
                return Err(
                    origin.error(file, format!("nested system {:?} is not supported", s.name))
                )
            }
            xml::Element::SignalDictionaryReference(_) => {
                return Err(origin.error(file, "signal dictionaries are not supported"))
            }
        };
        if let Some(kind) = c
            .kind
            .as_deref()
            .filter(|k| *k != "application/x-fmu-sharedlibrary")
        {
            return Err(origin.error(
                file,
                format!(
                    "component {:?} has type {kind:?}; only FMUs are supported",
                    c.name
                ),
            ));
        }
        if components.iter().any(|x| x.name == c.name) {
            return Err(origin.error(file, format!("component name {:?} is used twice", c.name)));
        }
        let what = format!("component {:?}: FMU", c.name);
        let source = origin.resolve(file, &c.source, &what, true)?;
        let connectors = c
            .connectors
            .iter()
            .flat_map(|c| &c.connectors)
            .map(|k| (k.name.clone(), k.kind.clone(), k.declared_type()))
            .collect();
        parameters.extend(bindings(
            origin,
            file,
            &c.parameter_bindings,
            Some(&c.name),
            files,
        )?);
        components.push(ComponentSpec {
            name: c.name.clone(),
            label: origin.label(&source),
            written_source: c.source.clone(),
            source,
            connectors,
        });
    }
    if components.is_empty() {
        return Err(origin.error(file, "the system has no components"));
    }
    Ok(components)
}

fn connections(
    origin: &Origin,
    file: &Path,
    system: &xml::System,
) -> Result<Vec<ConnectionSpec>, Error> {
    let mut connections = Vec::new();
    for c in system.connections.iter().flat_map(|c| &c.connections) {
        let (Some(from), Some(to)) = (&c.start_element, &c.end_element) else {
            return Err(origin.error(file, format!("connection {:?} → {:?} has no startElement or endElement: it touches the system's own connectors, which are not supported", c.start_connector, c.end_connector)));
        };
        if c.boolean_mapping.is_some()
            || c.integer_mapping.is_some()
            || c.enumeration_mapping.is_some()
        {
            return Err(origin.error(
                file,
                format!(
                    "connection {from}.{} → {to}.{}: mapping transformations are not supported",
                    c.start_connector, c.end_connector
                ),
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
    Ok(connections)
}

/// Reads the SSD `file` of a system whose sources are where `origin` says.
pub(super) fn read_ssd(origin: &Origin, file: &Path) -> Result<SystemSpec, Error> {
    let ssd: xml::SystemStructureDescription = origin.parse(file, schema::SSD_ROOTS)?;
    if !ssd.version.starts_with("1.") {
        return Err(origin.error(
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
        return Err(origin.error(
            file,
            "connectors of the top-level system are not supported: connect the components directly",
        ));
    }
    // Component-level bindings first: SSP gives the system level precedence, and the
    // master applies parameters in order, the last one winning.
    let mut parameters = Vec::new();
    let mut parameter_files = Vec::new();
    let components = components(origin, file, system, &mut parameters, &mut parameter_files)?;
    parameters.extend(bindings(
        origin,
        file,
        &system.parameter_bindings,
        None,
        &mut parameter_files,
    )?);
    let experiment = ssd.default_experiment.as_ref();
    let master = experiment
        .and_then(|e| e.annotations.as_ref())
        .into_iter()
        .flat_map(|a| &a.annotations)
        .filter(|a| a.kind == MASTER_ANNOTATION)
        .find_map(|a| a.fixed_step_master.as_ref());
    Ok(SystemSpec {
        name: ssd.name.clone(),
        file: origin.label(file),
        components,
        connections: connections(origin, file, system)?,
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
        parameter_files,
    })
}
