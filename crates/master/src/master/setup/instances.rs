//! The instances and what they exchange: instantiated and set up, their parameters
//! bound, the signals each connection and each recorded column moves.

use super::timing::Span;
use super::{Components, Wiring};
use crate::fmu::Causality;
use crate::master::parameters::{self, kind_of, no_component, system_error};
use crate::master::schedule::Feedthrough;
use crate::master::signals::{bank, Bank, Link, RealLink, Signals};
use crate::master::{EndAfter, Options, Unit};
use crate::ssp::{Parameter, SystemSpec};
use crate::Error;

/// Every component instantiated (in a host process of its own under
/// [`Options::isolation`], or all in one host process when it says `together`) and set up for the span, with its FMU's DefaultExperiment
/// tolerance (for FMUs with an internal solver).
pub(in crate::master) fn instantiate(
    options: &Options,
    components: &Components,
    span: Span,
) -> Result<Vec<Unit>, Error> {
    match &options.isolation {
        Some(isolation) if isolation.together => {
            crate::fmi2::isolated::together(|| instantiate_each(options, components, span))
        }
        _ => instantiate_each(options, components, span),
    }
}

fn instantiate_each(
    options: &Options,
    components: &Components,
    span: Span,
) -> Result<Vec<Unit>, Error> {
    let mut units = Vec::with_capacity(components.fmus.len());
    for (name, fmu) in components.names.iter().zip(&components.fmus) {
        let mut instance = match &options.isolation {
            Some(isolation) => fmu.instantiate_isolated(name, options.logging_on, isolation)?,
            None => fmu.instantiate(name, options.logging_on)?,
        };
        let tolerance = fmu.description.default_experiment.and_then(|d| d.tolerance);
        instance
            .setup(tolerance, span.start, span.stop)
            .map_err(Error::refused_input)?;
        units.push(Unit {
            name: name.clone(),
            fmu: fmu.clone(),
            instance,
            outputs: Signals::default(),
            inputs: Signals::default(),
            real_links: Vec::new(),
            feeds_through: Vec::new(),
            links: Vec::new(),
        });
    }
    Ok(units)
}

/// When a bound value is set (FMI 2.0 §4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::master) enum SetWhen {
    /// Parameters and start values (variables with initial exact or approx): once
    /// instantiated.
    Instantiated,
    /// Inputs: only from initialization mode on.
    InInitializationMode,
}

/// A bound value and the unit whose variable it sets.
pub(in crate::master) struct ParameterTarget<'a> {
    unit: usize,
    parameter: &'a Parameter,
    when: SetWhen,
}

/// The system's parameters and start values, each found in its component.
pub(in crate::master) struct ParameterTargets<'a>(Vec<ParameterTarget<'a>>);

impl<'a> ParameterTargets<'a> {
    /// Each of `spec`'s parameters found, or the first that names no component or
    /// variable.
    pub(in crate::master) fn resolve(
        spec: &'a SystemSpec,
        components: &Components,
        units: &[Unit],
    ) -> Result<Self, Error> {
        let targets = spec
            .parameters
            .iter()
            .map(|p| {
                let what = format!("parameter {}.{}", p.component, p.variable);
                let u = components.index(&p.component).ok_or_else(|| {
                    system_error(
                        spec,
                        format!("{what}: {}", no_component(spec, &p.component)),
                    )
                })?;
                let v = units[u].fmu.variable(&p.variable).ok_or_else(|| {
                    system_error(
                        spec,
                        format!("{what}: {}", units[u].fmu.no_variable(&p.variable)),
                    )
                })?;
                let when = if v.causality == Causality::Input {
                    SetWhen::InInitializationMode
                } else {
                    SetWhen::Instantiated
                };
                Ok(ParameterTarget {
                    unit: u,
                    parameter: p,
                    when,
                })
            })
            .collect::<Result<_, Error>>()?;
        Ok(ParameterTargets(targets))
    }

    /// Sets, in the system's order, the values to be set `when`.
    pub(in crate::master) fn apply(
        &self,
        spec: &SystemSpec,
        units: &mut [Unit],
        when: SetWhen,
    ) -> Result<(), Error> {
        for t in self.0.iter().filter(|t| t.when == when) {
            parameters::apply(spec, &mut units[t.unit], t.parameter)?;
        }
        Ok(())
    }
}

/// The signals every unit moves: what is connected, and what is recorded: every output
/// when `record_every_output` (no columns chosen), else only the chosen columns (added by
/// [`choose_columns`]). An output nobody reads is not fetched: each get is a call into
/// the FMU every step.
pub(in crate::master) fn attach_signals(
    components: &Components,
    units: &mut [Unit],
    wiring: &Wiring,
    feedthrough: &Feedthrough,
    record_every_output: bool,
) {
    if record_every_output {
        for unit in units.iter_mut() {
            for v in unit
                .fmu
                .description
                .variables()
                .iter()
                .filter(|v| v.causality == Causality::Output)
            {
                if let Some(b) = v.variable_type().and_then(bank) {
                    unit.outputs.slot(&v.name, v.value_reference, b);
                }
            }
        }
    }
    for (edge, conversion) in wiring.edges.iter().zip(&wiring.conversions) {
        let (from, to) = (edge.from, edge.to);
        let (factor, offset) = (conversion.factor, conversion.offset);
        let vf = components.fmus[from]
            .variable(&edge.from_output)
            .expect("checked");
        let vt = components.fmus[to]
            .variable(&edge.to_input)
            .expect("checked");
        let from_slot = units[from].outputs.slot(
            &vf.name,
            vf.value_reference,
            bank(vf.variable_type().unwrap()).unwrap(),
        );
        let to_slot = units[to].inputs.slot(
            &vt.name,
            vt.value_reference,
            bank(vt.variable_type().unwrap()).unwrap(),
        );
        let unit = &mut units[to];
        match (from_slot, to_slot) {
            ((Bank::Real, from_index), (Bank::Real, to_index)) => {
                let input = &edge.to_input;
                let through = feedthrough[to].get(input).is_some_and(|o| !o.is_empty());
                unit.feeds_through.push(through);
                unit.real_links.push(RealLink {
                    from,
                    from_index,
                    to_index,
                    factor,
                    offset,
                })
            }
            _ => unit.links.push(Link {
                from,
                from_slot,
                to_slot,
                factor,
                offset,
            }),
        }
    }
}

/// The recorded columns: which unit's slot each reads, and its name.
pub(in crate::master) struct Recording {
    pub(in crate::master) columns: Vec<(usize, (Bank, usize))>,
    pub(in crate::master) column_names: Vec<String>,
    /// [`Options::end_after`]: the index of its column in `columns`, and its seconds.
    pub(in crate::master) end_after: Option<(usize, f64)>,
}

/// The columns: every output of every unit in the order of its model description, or
/// [`Options::columns`] (each a variable the units then fetch), and
/// [`Options::end_after`] found among them.
pub(in crate::master) fn choose_columns(
    spec: &SystemSpec,
    options: &Options,
    components: &Components,
    units: &mut [Unit],
) -> Result<Recording, Error> {
    let mut recording = Recording {
        columns: Vec::new(),
        column_names: Vec::new(),
        end_after: None,
    };
    match &options.columns {
        None => {
            for (u, unit) in units.iter().enumerate() {
                for v in unit.fmu.description.variables() {
                    if let Some(&slot) = unit.outputs.slots.get(&v.name) {
                        recording.columns.push((u, slot));
                        recording
                            .column_names
                            .push(format!("{}.{}", unit.name, v.name));
                    }
                }
            }
        }
        Some(selected) => {
            for column in selected {
                recording.add_column(spec, components, units, column)?;
            }
        }
    }
    if let Some(end) = &options.end_after {
        recording.end_after = Some(find_end_after(spec, end, &recording.column_names)?);
    }
    Ok(recording)
}

impl Recording {
    /// The chosen column `component.variable` (a single component's variable needs no
    /// component), added to its unit's outputs.
    fn add_column(
        &mut self,
        spec: &SystemSpec,
        components: &Components,
        units: &mut [Unit],
        column: &str,
    ) -> Result<(), Error> {
        let (c, var) = spec.component_and_variable(column).ok_or_else(|| {
            system_error(
                spec,
                format!("column {column:?}: expected component.variable"),
            )
        })?;
        let u = components.index(c).ok_or_else(|| {
            system_error(
                spec,
                format!("column {column:?}: {}", no_component(spec, c)),
            )
        })?;
        let v = components.fmus[u].variable(var).ok_or_else(|| {
            system_error(
                spec,
                format!("column {column:?}: {}", components.fmus[u].no_variable(var)),
            )
        })?;
        let b = kind_of(spec, c, v).ok().and_then(bank).ok_or_else(|| {
            system_error(
                spec,
                format!("column {column:?}: String and Binary variables cannot be recorded"),
            )
        })?;
        let slot = units[u].outputs.slot(&v.name, v.value_reference, b);
        self.columns.push((u, slot));
        self.column_names.push(format!("{c}.{var}"));
        Ok(())
    }
}

/// [`EndAfter`]'s column among the recorded ones, and its seconds checked.
fn find_end_after(
    spec: &SystemSpec,
    EndAfter { column, seconds }: &EndAfter,
    column_names: &[String],
) -> Result<(usize, f64), Error> {
    let index = column_names
        .iter()
        .position(|n| n == column)
        .ok_or_else(|| {
            system_error(spec, format!("end after {column:?}: not a recorded column"))
        })?;
    if !(seconds.is_finite() && *seconds >= 0.0) {
        return Err(system_error(
            spec,
            format!("end after {column:?}: {seconds} s, expected a number of seconds >= 0"),
        ));
    }
    Ok((index, *seconds))
}
