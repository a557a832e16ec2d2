//! The paper system with its four models called directly in-process: no C ABI, no FMI
//! state machine, no master. It exists to measure what FMI coupling costs (BENCHMARKS.md,
//! issue 6 item 2), so it must compute exactly what the FMU run computes; a test holds
//! it to bit-identical rows against [`cosim_master::master::Simulation`] on the same `.ssp`.
//!
//! Everything generic happens once in [`DirectSystem::new`]: the components' models are
//! picked by the FMUs' model identifiers, the SSD's parameter bindings are applied by
//! variable name to the models' own declarations, and the connections become a flat list
//! of value copies. The stepping loop is then only those copies plus four `Model::step`
//! calls, in the master's fixed-step Jacobi order: every model steps from the outputs all
//! of them had at the communication point, and initial outputs reach the inputs before
//! the first step, settled as the master settles them in initialization mode (its
//! default, not `zero_initial_connectors`).

use fmi2_export::{Causality, Kind, Model, SilentHost, Store, Values, Variable};

use cosim_master::fmu::Fmu;
use cosim_master::master::Options;
use cosim_master::ssp::{ParameterValue, SystemSpec};
use cosim_master::Error;

/// Defines [`AnyModel`], one variant per model of the registry
/// ([`robot_models::shipped_models!`]).
macro_rules! any_model {
    ($($name:ident: $model:path => $package:literal, $lib:literal;)*) => {
        /// One of the workspace's models, by value, so calls are static and can inline (a
        /// box would add the indirection this loop exists to measure without).
        #[derive(Clone)]
        #[allow(clippy::large_enum_variant)]
        enum AnyModel {
            $($name($model),)*
        }

        impl AnyModel {
            fn for_identifier(identifier: &str) -> Option<AnyModel> {
                $(if identifier == <$model as Model>::INFO.identifier {
                    return Some(AnyModel::$name(<$model>::default()));
                })*
                None
            }
        }

        /// `$body` with `$m` bound to the model inside `$any`, whichever it is.
        macro_rules! each {
            ($any:expr, $m:ident => $body:expr) => {
                match $any {
                    $(AnyModel::$name($m) => $body,)*
                }
            };
        }
    };
}

robot_models::shipped_models!(any_model);

impl AnyModel {
    fn variables(&self) -> &'static [Variable] {
        fn of<M: Model>(_: &M) -> &'static [Variable] {
            M::VARIABLES
        }
        each!(self, m => of(m))
    }

    fn enumeration_value(&self, type_name: &str, item: &str) -> Option<i32> {
        fn of<M: Model>(_: &M, t: &str, item: &str) -> Option<i32> {
            M::ENUMERATIONS.iter().find(|e| e.name == t)?.value_of(item)
        }
        each!(self, m => of(m, type_name, item))
    }

    fn initialize(&mut self, values: &mut Values, host: &mut SilentHost) -> Result<(), String> {
        each!(self, m => m.initialize(values, host)).map_err(|e| e.0)
    }

    #[inline]
    fn step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        host: &mut SilentHost,
    ) -> Result<(), String> {
        each!(self, m => m.step(values, time, step, host)).map_err(|e| e.0)
    }
}

struct Unit {
    name: String,
    model: AnyModel,
    values: Values,
    host: SilentHost,
}

/// A connection as a copy between value stores: `to.inputs[to_vr] = from[from_vr]`, as the
/// master converts it (through f64, `x·factor + offset` for Reals).
#[derive(Clone, Copy)]
struct Link {
    from: usize,
    from_store: Store,
    from_vr: usize,
    to: usize,
    to_store: Store,
    to_vr: usize,
    factor: f64,
    offset: f64,
}

fn read(values: &Values, store: Store, vr: usize) -> f64 {
    match store {
        Store::Real => values.real[vr],
        Store::Integer => values.integer[vr] as f64,
        Store::Boolean => values.boolean[vr] as u8 as f64,
        Store::String => unreachable!("String connections are refused in new()"),
    }
}

/// The system ready to run; see the module doc.
pub struct DirectSystem {
    units: Vec<Unit>,
    links: Vec<Link>,
    columns: Vec<(usize, Store, usize)>,
    column_names: Vec<String>,
    start: f64,
    stop: f64,
    step: f64,
    /// The unpacked FMUs, for their `resources/` folders (the controller reads its route).
    _fmus: Vec<Fmu>,
}

impl DirectSystem {
    /// Builds and initializes the models of `spec`; `options` may override start, stop and
    /// step as for the master. Only Jacobi, only the models of `robot_models::registry`,
    /// only a stop time that is a whole number of steps.
    pub fn new(spec: &SystemSpec, options: &Options) -> Result<DirectSystem, Error> {
        let fail = |reason: String| Error::System {
            system: spec.file.display().to_string(),
            reason,
        };
        let mut units = Vec::new();
        let mut fmus = Vec::new();
        for c in &spec.components {
            let fmu = Fmu::open(&c.source)?;
            let model = AnyModel::for_identifier(fmu.model_identifier()).ok_or_else(|| {
                fail(format!(
                    "{}: model {} is not one of this workspace's models",
                    c.name,
                    fmu.model_identifier()
                ))
            })?;
            let values = Values::from_start(model.variables());
            let host = SilentHost {
                resources: Some(fmu.root().join("resources")),
                warnings: Vec::new(),
            };
            units.push(Unit {
                name: c.name.clone(),
                model,
                values,
                host,
            });
            fmus.push(fmu);
        }
        let unit_of = |units: &[Unit], name: &str| {
            units
                .iter()
                .position(|u| u.name == name)
                .ok_or_else(|| fail(format!("no component {name:?}")))
        };
        let variable = |units: &[Unit], u: usize, name: &str| {
            units[u]
                .model
                .variables()
                .iter()
                .find(|v| v.name == name)
                .copied()
                .ok_or_else(|| fail(format!("{}.{name}: no such variable", units[u].name)))
        };

        for p in &spec.parameters {
            let u = unit_of(&units, &p.component)?;
            let v = variable(&units, u, &p.variable)?;
            let model = units[u].model.clone();
            let what = format!("parameter {}.{}", p.component, p.variable);
            let bad = || {
                fail(format!(
                    "{what}: {:?} does not fit a {:?} variable",
                    p.value, v.kind
                ))
            };
            let values = &mut units[u].values;
            let i = v.vr as usize;
            match (v.kind, &p.value) {
                (Kind::Real, ParameterValue::Real(x)) => values.real[i] = *x,
                (Kind::Real, ParameterValue::Integer(n)) => values.real[i] = *n as f64,
                (Kind::Real, ParameterValue::Text(t)) => {
                    values.real[i] = t.trim().parse().map_err(|_| bad())?
                }
                (Kind::Choice(e), ParameterValue::Enumeration(t) | ParameterValue::Text(t)) => {
                    values.integer[i] = e
                        .value_of(t.trim())
                        .or_else(|| t.trim().parse().ok())
                        .ok_or_else(bad)?
                }
                (
                    Kind::Integer | Kind::Enumeration(_) | Kind::Choice(_),
                    ParameterValue::Integer(n),
                ) => values.integer[i] = *n,
                (Kind::Integer, ParameterValue::Text(t)) => {
                    values.integer[i] = t.trim().parse().map_err(|_| bad())?
                }
                (
                    Kind::Enumeration(t),
                    ParameterValue::Enumeration(item) | ParameterValue::Text(item),
                ) => values.integer[i] = model.enumeration_value(t, item).ok_or_else(bad)?,
                (Kind::Boolean, ParameterValue::Boolean(b)) => values.boolean[i] = *b,
                (Kind::Boolean, ParameterValue::Text(t)) => {
                    values.boolean[i] = matches!(t.trim(), "true" | "1")
                }
                (Kind::String, ParameterValue::String(s) | ParameterValue::Text(s)) => {
                    values.string[i] = s.clone()
                }
                _ => return Err(bad()),
            }
        }

        let mut links = Vec::new();
        for c in &spec.connections {
            let (from, to) = (unit_of(&units, &c.from.0)?, unit_of(&units, &c.to.0)?);
            let (vf, vt) = (
                variable(&units, from, &c.from.1)?,
                variable(&units, to, &c.to.1)?,
            );
            if vf.causality != Causality::Output
                || vt.causality != Causality::Input
                || vf.kind.store() == Store::String
            {
                return Err(fail(format!(
                    "connection {}.{} → {}.{}: not an output to an input of a non-String type",
                    c.from.0, c.from.1, c.to.0, c.to.1
                )));
            }
            links.push(Link {
                from,
                from_store: vf.kind.store(),
                from_vr: vf.vr as usize,
                to,
                to_store: vt.kind.store(),
                to_vr: vt.vr as usize,
                factor: c.factor,
                offset: c.offset,
            });
        }

        let mut columns = Vec::new();
        let mut column_names = Vec::new();
        for (u, unit) in units.iter().enumerate() {
            for v in unit
                .model
                .variables()
                .iter()
                .filter(|v| v.causality == Causality::Output && v.kind.store() != Store::String)
            {
                columns.push((u, v.kind.store(), v.vr as usize));
                column_names.push(format!("{}.{}", unit.name, v.name));
            }
        }

        let start = options.start_time.or(spec.start_time).unwrap_or(0.0);
        let stop = options
            .stop_time
            .or(spec.stop_time)
            .ok_or_else(|| fail("no stop time".into()))?;
        let step = options
            .step_size
            .or(spec.step_size)
            .ok_or_else(|| fail("no step size".into()))?;
        let ratio = (stop - start) / step;
        if !(step > 0.0) || (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) {
            return Err(fail(format!("the direct loop needs a stop time that is a whole number of steps ({start} to {stop} by {step})")));
        }
        if let Some(a) = options
            .algorithm
            .map(|a| format!("{a:?}"))
            .or(spec.algorithm.clone())
        {
            if !a.eq_ignore_ascii_case("jacobi") {
                return Err(fail(format!(
                    "the direct loop couples with Jacobi only, not {a}"
                )));
            }
        }

        let mut system = DirectSystem {
            units,
            links,
            columns,
            column_names,
            start,
            stop,
            step,
            _fmus: fmus,
        };
        // Initial values as the master propagates them in initialization mode: each
        // pass initializes every model from the inputs the last pass coupled, so as many
        // passes as models settle the longest chain, and one more leaves every model
        // initialized from settled inputs.
        for _ in 0..=system.units.len() {
            for unit in &mut system.units {
                let name = unit.name.clone();
                unit.model
                    .initialize(&mut unit.values, &mut unit.host)
                    .map_err(|e| fail(format!("{name}: initialization failed: {e}")))?;
            }
            system.couple();
        }
        Ok(system)
    }

    pub fn column_names(&self) -> &[String] {
        &self.column_names
    }

    /// Copies every connected output into its input (all reads see the outputs of the
    /// same communication point, since only inputs are written).
    #[inline]
    fn couple(&mut self) {
        for l in &self.links {
            let x = read(&self.units[l.from].values, l.from_store, l.from_vr);
            let to = &mut self.units[l.to].values;
            match l.to_store {
                Store::Real => to.real[l.to_vr] = x * l.factor + l.offset,
                Store::Integer => to.integer[l.to_vr] = x as i32,
                Store::Boolean => to.boolean[l.to_vr] = x != 0.0,
                Store::String => unreachable!(),
            }
        }
    }

    fn row(&self, out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            self.columns
                .iter()
                .map(|&(u, store, vr)| read(&self.units[u].values, store, vr)),
        );
    }

    /// Runs to the stop time; `record(time, outputs)` gets the initial row and one row
    /// per step, as the master's default recording does. Returns the number of steps.
    pub fn run(&mut self, mut record: impl FnMut(f64, &[f64])) -> Result<usize, Error> {
        let steps = ((self.stop - self.start) / self.step).round() as usize;
        let mut row = Vec::with_capacity(self.columns.len());
        self.row(&mut row);
        record(self.start, &row);
        for k in 0..steps {
            let t = self.start + k as f64 * self.step;
            self.step_all(t)?;
            self.row(&mut row);
            record(self.start + (k + 1) as f64 * self.step, &row);
        }
        Ok(steps)
    }

    /// One communication step, from `start + k·h`: what [`DirectSystem::run`] does per
    /// step, for callers that look at the models' values in between (the per-step
    /// benchmark records each model's inputs this way).
    pub fn step_once(&mut self, k: usize) -> Result<(), Error> {
        self.step_all(self.start + k as f64 * self.step)
    }

    /// The value store of component `u` (in the system file's order).
    pub fn values(&self, u: usize) -> &Values {
        &self.units[u].values
    }

    /// The declarations of component `u`'s model.
    pub fn variables(&self, u: usize) -> &'static [Variable] {
        self.units[u].model.variables()
    }

    #[inline]
    fn step_all(&mut self, t: f64) -> Result<(), Error> {
        let h = self.step;
        for unit in &mut self.units {
            unit.model
                .step(&mut unit.values, t, h, &mut unit.host)
                .map_err(|e| Error::Invalid(format!("{}: step from t = {t}: {e}", unit.name)))?;
        }
        self.couple();
        Ok(())
    }
}
