//! [`Simulation::with_cache`](super::Simulation::with_cache) in named phases, each
//! checking what it is about before the next begins and handing on a named result, as
//! fmpy's `ssp/simulation.py` reads: [`check_unpacked_size`] (the run's archives against
//! the cap), [`open_components`] ([`Components`]: every FMU opened, its declared
//! connectors checked), [`connections::resolve`] ([`Wiring`]: output → input, types,
//! units), [`plan_schedule`] ([`Schedule`]: feedthrough, algebraic loops, the
//! Gauss-Seidel order), [`timing::choose`] ([`timing::Timing`]: span, algorithm, output
//! interval), [`instances::instantiate`], [`instances::ParameterTargets`] (the bound
//! values found), [`instances::attach_signals`], [`instances::choose_columns`]
//! ([`instances::Recording`]) and [`initialization`] (initialization mode, the settle
//! plan, initial values propagated). No FMU is instantiated before every check that
//! needs no instance has passed.

pub(super) mod connections;
pub(super) mod initialization;
pub(super) mod instances;
pub(super) mod timing;

use std::path::Path;
use std::sync::Arc;

use super::parameters::system_error;
use super::schedule::{self, Feedthrough};
use super::{LoopSolver, Options, MAX_UNPACKED_BYTES};
use crate::fmu::{Causality, Fmu, FmuCache, VariableType};
use crate::ssp::{ComponentSpec, SystemSpec};
use crate::Error;

use connections::Wiring;

/// The system's components with their FMUs opened, in the system's order.
pub(super) struct Components {
    pub(super) names: Vec<String>,
    pub(super) fmus: Vec<Arc<Fmu>>,
}

impl Components {
    /// The index of the component called `name`.
    pub(super) fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// What the run unpacks, before anything is: every archive is capped on its own, and a
/// system of several must not write several times that cap.
pub(super) fn check_unpacked_size(spec: &SystemSpec, options: &Options) -> Result<(), Error> {
    let limit = options.max_unpacked_bytes.unwrap_or(MAX_UNPACKED_BYTES);
    let mut sources: Vec<&Path> = spec
        .components
        .iter()
        .map(|c| c.source.as_path())
        .filter(|s| !s.is_dir())
        .collect();
    sources.sort();
    let mut unpacked = spec.unpacked_bytes;
    for (source, uses) in sources.chunk_by(|a, b| a == b).map(|c| (c[0], c.len())) {
        // A shareable FMU is unpacked once for all its components; one that can be
        // instantiated only once per process, once per component.
        let copies = if uses > 1 && crate::fmu::only_once_per_process(source)? {
            uses as u64
        } else {
            1
        };
        let size = crate::fmu::unpacked_size(source)?;
        unpacked = unpacked.saturating_add(size.saturating_mul(copies));
    }
    if unpacked > limit {
        return Err(system_error(spec, format!("the run would unpack {} MiB of archives, more than the limit of {} MiB (raise it with --max-unpacked-mib)", unpacked >> 20, limit >> 20)));
    }
    Ok(())
}

/// Every component's FMU, loaded and checked against the connectors the system declares
/// for it, before the first instance exists.
pub(super) fn open_components(spec: &SystemSpec, cache: &FmuCache) -> Result<Components, Error> {
    let mut fmus: Vec<Arc<Fmu>> = Vec::new();
    for c in &spec.components {
        let fmu = cache.open_as(&c.source, &c.label)?;
        check_connectors(spec, c, &fmu)?;
        fmus.push(fmu);
    }
    let names = spec.components.iter().map(|c| c.name.clone()).collect();
    Ok(Components { names, fmus })
}

/// A component's declared connectors: each a variable of its FMU, of the causality
/// (`inout`: input or output) and the type the system declares.
fn check_connectors(spec: &SystemSpec, c: &ComponentSpec, fmu: &Fmu) -> Result<(), Error> {
    for (connector, kind, declared) in &c.connectors {
        let v = fmu.variable(connector).ok_or_else(|| {
            system_error(
                spec,
                format!(
                    "connector {}.{connector}: {}",
                    c.name,
                    fmu.no_variable(connector)
                ),
            )
        })?;
        let expected = match v.causality {
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            _ => "",
        };
        if kind != expected
            && !(kind == "inout" && matches!(v.causality, Causality::Input | Causality::Output))
        {
            return Err(system_error(spec, format!("connector {}.{connector} is declared {kind} but the variable's causality is {:?}", c.name, v.causality)));
        }
        let actual = v.variable_type().map(VariableType::name);
        if let (Some(declared), Some(actual)) = (declared, actual) {
            if *declared != actual {
                return Err(system_error(spec, format!("connector {}.{connector} is declared {declared} but the variable is {actual}", c.name)));
            }
        }
    }
    Ok(())
}

/// What the connections imply for stepping.
pub(super) struct Schedule {
    /// Per component, the outputs each input feeds through to directly.
    pub(super) feedthrough: Feedthrough,
    /// The order Gauss-Seidel steps the components in.
    pub(super) order: Vec<usize>,
}

/// Direct feedthrough from each FMU's ModelStructure, the loop options checked, an
/// algebraic loop refused when the loop solver is off, and the Gauss-Seidel order.
pub(super) fn plan_schedule(
    spec: &SystemSpec,
    options: &Options,
    components: &Components,
    wiring: &Wiring,
) -> Result<Schedule, Error> {
    let feedthrough: Feedthrough = components
        .fmus
        .iter()
        .map(|f| schedule::feedthrough_by_input(f.description.direct_feedthrough()))
        .collect();
    options.loops.check().map_err(|e| system_error(spec, e))?;
    let refuse_loops = options.loops.solver == LoopSolver::Refuse;
    let names = &components.names;
    if let Some(cycle) =
        schedule::algebraic_loop(names, &wiring.edges, &feedthrough).filter(|_| refuse_loops)
    {
        return Err(system_error(
            spec,
            format!("algebraic loop (direct feedthrough all the way round): {cycle}; the loop solver is off (--loop-solver refuse)"),
        ));
    }
    let order = schedule::gauss_seidel_order(names.len(), &wiring.edges, &feedthrough);
    Ok(Schedule { feedthrough, order })
}
