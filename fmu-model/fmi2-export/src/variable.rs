//! Variable declarations: the single source of a model's interface.
//!
//! A model lists its variables once as a `const` table of [`Variable`]s. The
//! modelDescription.xml, the value-reference dispatch of `fmi2Get*`/`fmi2Set*`, the start
//! values that `fmi2Reset` restores and the range checks all read this one table, so the
//! XML and the binary can never disagree.

/// Base type of a variable; value references are numbered per base type (FMI 2.0 §2.2.7),
/// so every type has its own dense range `0..n` in the instance's value store.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
    /// An enumeration, stored as an Integer (FMI 2.0 passes it through `fmi2*Integer`);
    /// the `&str` names the [`EnumType`] declared by the model.
    Enumeration(&'static str),
    /// An Integer whose values `1..=n` name the items of an [`EnumType`]: exported as an
    /// FMI Integer with `min` 1 and `max` n, not as an Enumeration, because libcosim and
    /// Ecos cannot set Enumeration variables at all and OMSimulator applies no
    /// `ssv:Enumeration` binding (issue 19). The item names travel in the variable's
    /// description and in a vendor annotation that our master reads, so
    /// `--param terrain.interference=continuous` still works there.
    Choice(&'static EnumType),
}

impl Kind {
    /// The value-store slot family this kind lives in.
    pub const fn store(self) -> Store {
        match self {
            Kind::Real => Store::Real,
            Kind::Integer | Kind::Enumeration(_) | Kind::Choice(_) => Store::Integer,
            Kind::Boolean => Store::Boolean,
            Kind::String => Store::String,
        }
    }
}

/// Which `fmi2Get*`/`fmi2Set*` family accesses a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Store {
    Real,
    Integer,
    Boolean,
    String,
}

impl Store {
    pub const fn name(self) -> &'static str {
        match self {
            Store::Real => "Real",
            Store::Integer => "Integer",
            Store::Boolean => "Boolean",
            Store::String => "String",
        }
    }
}

// The attribute values, shared with the master, which reads what this layer writes.
pub use fmi2_types::{Causality, Initial, Variability};

/// A start value; `None` for variables whose value the FMU calculates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

/// One scalar variable, as declared by a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    /// Value reference, unique within the variable's [`Store`].
    pub vr: u32,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Start,
    /// Unit name; must be one of [`crate::units::KNOWN_UNITS`].
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
    /// For a calculated output: the names of the parameters and inputs its value after
    /// initialization is computed from (ModelStructure/InitialUnknowns `dependencies`).
    /// Without a precise list an importer must assume every known, inputs included, and
    /// then sees an algebraic loop at initialization wherever two FMUs feed each other.
    pub initial_dependencies: Option<&'static [&'static str]>,
    /// For an output: the inputs whose values at the current communication point it
    /// follows (direct feedthrough, ModelStructure/Outputs `dependencies`); `None` for an
    /// output that changes only in a step. The model recomputes it in
    /// [`crate::Model::update_outputs`] when one of them is set.
    pub feedthrough: Option<&'static [&'static str]>,
}

impl Variable {
    /// Every field but the optional ones, for the named constructors below.
    #[allow(clippy::too_many_arguments)]
    const fn new(
        name: &'static str,
        vr: u32,
        kind: Kind,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        start: Start,
        description: &'static str,
    ) -> Self {
        Variable {
            name,
            vr,
            kind,
            causality,
            variability,
            initial,
            start,
            unit: None,
            min: None,
            max: None,
            description,
            initial_dependencies: None,
            feedthrough: None,
        }
    }

    /// A fixed Real parameter (set before initialization only).
    pub const fn parameter_real(
        name: &'static str,
        vr: u32,
        start: f64,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::Real,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Start::Real(start),
            description,
        )
    }

    pub const fn parameter_integer(
        name: &'static str,
        vr: u32,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::Integer,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Start::Integer(start),
            description,
        )
    }

    pub const fn parameter_boolean(
        name: &'static str,
        vr: u32,
        start: bool,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::Boolean,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Start::Boolean(start),
            description,
        )
    }

    pub const fn parameter_string(
        name: &'static str,
        vr: u32,
        start: &'static str,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::String,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Start::String(start),
            description,
        )
    }

    /// A fixed Integer parameter choosing one of `choices` (see [`Kind::Choice`]); `start`
    /// is the 1-based item index.
    pub const fn parameter_choice(
        name: &'static str,
        vr: u32,
        choices: &'static EnumType,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::Choice(choices),
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Start::Integer(start),
            description,
        )
        .range(1.0, choices.items.len() as f64)
    }

    /// A fixed enumeration parameter; `start` is the 1-based item index.
    pub const fn parameter_enumeration(
        name: &'static str,
        vr: u32,
        type_name: &'static str,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::Enumeration(type_name),
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Start::Integer(start),
            description,
        )
    }

    pub const fn input_real(
        name: &'static str,
        vr: u32,
        start: f64,
        description: &'static str,
    ) -> Self {
        Self::new(
            name,
            vr,
            Kind::Real,
            Causality::Input,
            Variability::Continuous,
            None,
            Start::Real(start),
            description,
        )
    }

    /// A continuous Real output, computed by the model at initialization and each step.
    pub const fn output_real(name: &'static str, vr: u32, description: &'static str) -> Self {
        Self::new(
            name,
            vr,
            Kind::Real,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            Start::None,
            description,
        )
    }

    pub const fn output_boolean(name: &'static str, vr: u32, description: &'static str) -> Self {
        Self::new(
            name,
            vr,
            Kind::Boolean,
            Causality::Output,
            Variability::Discrete,
            Some(Initial::Calculated),
            Start::None,
            description,
        )
    }

    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }

    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    pub const fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    pub const fn range(self, min: f64, max: f64) -> Self {
        self.min(min).max(max)
    }

    /// The knowns (parameters, inputs) this output's initial value is computed from; `&[]`
    /// when it starts at a constant.
    pub const fn initial_dependencies(mut self, names: &'static [&'static str]) -> Self {
        self.initial_dependencies = Some(names);
        self
    }

    /// The inputs this output follows at the current communication point (direct
    /// feedthrough).
    pub const fn feedthrough(mut self, inputs: &'static [&'static str]) -> Self {
        self.feedthrough = Some(inputs);
        self
    }

    /// A parameter the importer may change between steps.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// May the importer set this variable in the given phase? (FMI 2.0 §4.2.4 and the
    /// causality/variability table: inputs and tunable parameters after initialization,
    /// everything but constants and calculated values before.)
    pub fn settable(&self, initialized: bool) -> bool {
        match (self.causality, self.variability) {
            (_, Variability::Constant) => false,
            (Causality::Input, _) => true,
            (Causality::Parameter, Variability::Tunable) => true,
            (Causality::Parameter, _) => !initialized,
            _ => false,
        }
    }
}

/// An enumeration type (TypeDefinitions/SimpleType), or the items of a [`Kind::Choice`];
/// item `k` (1-based) has value `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    /// (name, description) of each item.
    pub items: &'static [(&'static str, &'static str)],
}

impl EnumType {
    /// Item value of `name`, 1-based.
    pub fn value_of(&self, name: &str) -> Option<i32> {
        self.items
            .iter()
            .position(|(n, _)| *n == name)
            .map(|i| i as i32 + 1)
    }

    /// `1 none, 2 intermittent, 3 continuous`: the values and names, for descriptions and
    /// messages.
    pub fn listing(&self) -> String {
        let items: Vec<String> = (1..)
            .zip(self.items)
            .map(|(k, (name, _))| format!("{k} {name}"))
            .collect();
        items.join(", ")
    }

    pub fn name_of(&self, value: i32) -> Option<&'static str> {
        usize::try_from(value - 1)
            .ok()
            .and_then(|i| self.items.get(i))
            .map(|(n, _)| *n)
    }
}

/// Checks a declaration table for the mistakes the XML schema or the dispatch would trip
/// over: duplicate names, value references that are not dense per store, start values of
/// the wrong type, start values outside [min, max], and unknown enumeration types.
pub fn check_declarations(vars: &[Variable], enums: &[EnumType]) -> Result<(), String> {
    let mut seen = std::collections::HashSet::new();
    for v in vars {
        if !seen.insert(v.name) {
            return Err(format!("variable {} declared twice", v.name));
        }
        let type_ok = matches!(
            (v.kind.store(), v.start),
            (_, Start::None)
                | (Store::Real, Start::Real(_))
                | (Store::Integer, Start::Integer(_))
                | (Store::Boolean, Start::Boolean(_))
                | (Store::String, Start::String(_))
        );
        if !type_ok {
            return Err(format!(
                "variable {}: start value of the wrong type",
                v.name
            ));
        }
        if v.causality == Causality::Independent {
            return Err(format!(
                "variable {}: causality independent is the layer's own (FMI 3.0's time)",
                v.name
            ));
        }
        let needs_start = v.causality == Causality::Input || v.initial == Some(Initial::Exact);
        if needs_start == matches!(v.start, Start::None) {
            return Err(format!(
                "variable {}: start value required exactly when initial=exact or input",
                v.name
            ));
        }
        if let Start::Real(s) = v.start {
            if v.min.is_some_and(|m| s < m) || v.max.is_some_and(|m| s > m) {
                return Err(format!("variable {}: start {s} outside [min, max]", v.name));
            }
        }
        let items = match v.kind {
            Kind::Enumeration(t) => match enums.iter().find(|e| e.name == t) {
                Some(e) => Some(e),
                None => return Err(format!("variable {}: unknown enumeration type {t}", v.name)),
            },
            Kind::Choice(e) => Some(e),
            _ => None,
        };
        if let (Some(e), Start::Integer(s)) = (items, v.start) {
            if e.name_of(s).is_none() {
                return Err(format!(
                    "variable {}: start {s} is no item of {}",
                    v.name, e.name
                ));
            }
        }
        let calculated_output =
            v.causality == Causality::Output && v.initial == Some(Initial::Calculated);
        match (calculated_output, v.initial_dependencies) {
            (true, None) => return Err(format!("output {}: declare its initial_dependencies (the parameters and inputs it is initialized from)", v.name)),
            (false, Some(_)) => return Err(format!("variable {}: initial_dependencies belong to calculated outputs only", v.name)),
            (true, Some(names)) => {
                for name in names {
                    let known = vars.iter().find(|k| k.name == *name);
                    if !known.is_some_and(|k| matches!(k.causality, Causality::Parameter | Causality::Input)) {
                        return Err(format!("output {}: initial dependency {name} is no parameter or input of this model", v.name));
                    }
                }
            }
            (false, None) => {}
        }
        if let Some(inputs) = v.feedthrough {
            if v.causality != Causality::Output {
                return Err(format!(
                    "variable {}: feedthrough belongs to outputs only",
                    v.name
                ));
            }
            for name in inputs {
                if !vars
                    .iter()
                    .any(|k| k.name == *name && k.causality == Causality::Input)
                {
                    return Err(format!(
                        "output {}: feedthrough input {name} is no input of this model",
                        v.name
                    ));
                }
            }
        }
        if let Some(u) = v.unit {
            if crate::units::lookup(u).is_none() {
                return Err(format!("variable {}: unit {u} has no definition", v.name));
            }
        }
    }
    for store in [Store::Real, Store::Integer, Store::Boolean, Store::String] {
        let mut vrs: Vec<u32> = vars
            .iter()
            .filter(|v| v.kind.store() == store)
            .map(|v| v.vr)
            .collect();
        vrs.sort_unstable();
        if vrs.len() >= crate::vr3::STRIDE as usize {
            return Err(format!(
                "{} {} variables: FMI 3.0 value references (crate::vr3) allow fewer than {}",
                vrs.len(),
                store.name(),
                crate::vr3::STRIDE
            ));
        }
        if vrs.iter().enumerate().any(|(i, &vr)| vr != i as u32) {
            return Err(format!(
                "{} value references must be 0..n without gaps or repeats: {vrs:?}",
                store.name()
            ));
        }
    }
    Ok(())
}
