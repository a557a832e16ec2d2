//! Parameters and start values from the system file and the command line: which
//! variables may be set, and the conversion of a bound value into the variable's type.

use crate::fmu::model_description::Initial;
use crate::fmu::{Causality, Fmu, ScalarVariable, Variability, VariableType};
use crate::ssp::{Parameter, ParameterValue, SystemSpec};
use crate::Error;

pub(super) fn system_error(spec: &SystemSpec, reason: impl Into<String>) -> Error {
    Error::System {
        system: spec.file.display().to_string(),
        reason: reason.into(),
    }
}

/// `no component "robt" (did you mean "robot"?)`.
pub(super) fn no_component(spec: &SystemSpec, name: &str) -> String {
    format!("no component {name:?}{}", spec.did_you_mean_component(name))
}

pub(super) fn kind_of(
    spec: &SystemSpec,
    component: &str,
    v: &ScalarVariable,
) -> Result<VariableType, Error> {
    v.variable_type()
        .ok_or_else(|| system_error(spec, format!("{component}.{} has no type element", v.name)))
}

/// Converts a bound value into the variable's type, or says why it cannot.
pub(super) fn convert(
    fmu: &Fmu,
    v: &ScalarVariable,
    kind: VariableType,
    value: &ParameterValue,
) -> Result<crate::fmu::Value, String> {
    use crate::fmu::Value as V;
    use ParameterValue as P;
    let enum_item = |name: &str| -> Result<i32, String> {
        let declared = v.declared_type().unwrap_or("");
        let items = fmu
            .description
            .simple_type(declared)
            .and_then(|t| t.enumeration.as_ref())
            .map(|e| e.items.as_slice())
            .unwrap_or(&[]);
        if let Some(item) = items.iter().find(|i| i.name == name) {
            return Ok(item.value);
        }
        name.trim().parse::<i32>().map_err(|_| {
            format!(
                "{name:?} is not an item of {declared} ({})",
                items
                    .iter()
                    .map(|i| i.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
    };
    let parse_bool = |t: &str| match t.trim() {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        other => Err(format!("{other:?} is not a Boolean (true, false, 1, 0)")),
    };
    match (kind, value) {
        (VariableType::Real, P::Real(x)) => Ok(V::Real(*x)),
        (VariableType::Real, P::Integer(i)) => Ok(V::Real(*i as f64)),
        (VariableType::Real, P::Text(t)) => t
            .trim()
            .parse::<f64>()
            .map(V::Real)
            .map_err(|_| format!("{t:?} is not a Real")),
        (VariableType::Integer, P::Integer(i)) => Ok(V::Integer(*i)),
        (VariableType::Integer, P::Text(t) | P::Enumeration(t)) => {
            integer_or_choice(fmu, v, t).map(V::Integer)
        }
        (VariableType::Enumeration, P::Integer(i)) => Ok(V::Integer(*i)),
        (VariableType::Enumeration, P::Enumeration(t) | P::Text(t)) => enum_item(t).map(V::Integer),
        (VariableType::Boolean, P::Boolean(b)) => Ok(V::Boolean(*b)),
        (VariableType::Boolean, P::Text(t)) => parse_bool(t).map(V::Boolean),
        (VariableType::String, P::String(s) | P::Text(s)) => Ok(V::String(s.clone())),
        (VariableType::Binary, P::Text(t) | P::String(t)) => {
            crate::fmu::model_description3::hex_bytes(t)
                .map(V::Binary)
                .ok_or_else(|| format!("{t:?} is not a Binary (hexadecimal digits, two per byte)"))
        }
        (kind, value) => Err(format!(
            "the variable is {} but the binding gives {value:?}",
            kind.name()
        )),
    }
}

/// An Integer from its digits, or from the name of one of its choices (our FMUs'
/// selectors, such as `interference`, name their values in a vendor annotation).
fn integer_or_choice(fmu: &Fmu, v: &ScalarVariable, text: &str) -> Result<i32, String> {
    let choices = fmu.description.choices(&v.name);
    if let Some(value) = choices
        .iter()
        .find(|c| c.name == text.trim())
        .and_then(|c| c.value)
    {
        return Ok(value);
    }
    text.trim().parse::<i32>().map_err(|_| {
        if choices.is_empty() {
            format!("{text:?} is not an Integer")
        } else {
            let named: Vec<String> = choices
                .iter()
                .map(|c| format!("{} {}", c.value.unwrap_or_default(), c.name))
                .collect();
            format!(
                "{text:?} is not an Integer nor one of its choices ({})",
                named.join(", ")
            )
        }
    })
}

pub(super) fn settable(v: &ScalarVariable) -> bool {
    v.variability != Variability::Constant
        && (v.causality == Causality::Input
            || matches!(
                v.effective_initial(),
                Some(Initial::Exact | Initial::Approx)
            ))
}

/// Sets one bound value on its component, checked and converted.
pub(super) fn apply(spec: &SystemSpec, unit: &mut super::Unit, p: &Parameter) -> Result<(), Error> {
    let what = format!("parameter {}.{}", p.component, p.variable);
    let v = unit
        .fmu
        .variable(&p.variable)
        .ok_or_else(|| {
            system_error(
                spec,
                format!("{what}: {}", unit.fmu.no_variable(&p.variable)),
            )
        })?
        .clone();
    if !settable(&v) {
        return Err(system_error(
            spec,
            format!(
                "{what}: a {:?} {:?} variable cannot be set",
                v.variability, v.causality
            ),
        ));
    }
    if let (Some(given), Some(own)) = (&p.unit, v.unit()) {
        if given != own {
            return Err(system_error(spec, format!("{what}: the value is in {given}, the variable in {own}, and unit conversion is not supported")));
        }
    }
    let kind = kind_of(spec, &p.component, &v)?;
    let value = convert(&unit.fmu, &v, kind, &p.value)
        .map_err(|e| system_error(spec, format!("{what}: {e}")))?;
    if let Some(range) = outside_range(&v, &value) {
        return Err(system_error(
            spec,
            format!("{what} = {}: {range}", p.value.text()),
        ));
    }
    let vr = [v.value_reference];
    let inst = &mut unit.instance;
    let set = match value {
        crate::fmu::Value::Real(x) => inst.set_real(&vr, &[x]),
        crate::fmu::Value::Integer(n) => inst.set_integer(&vr, &[n]),
        crate::fmu::Value::Boolean(b) => inst.set_boolean(&vr, &[b]),
        crate::fmu::Value::String(s) => inst.set_string(vr[0], &s),
        crate::fmu::Value::Binary(b) => inst.set_binary(vr[0], &b),
    };
    set.map_err(Error::refused_input)
}

/// Why `value` is outside the variable's declared `[min, max]`, if it is.
pub(super) fn outside_range(v: &ScalarVariable, value: &crate::fmu::Value) -> Option<String> {
    let (x, min, max) = match (value, &v.real, &v.integer) {
        (crate::fmu::Value::Real(x), Some(r), _) => (*x, r.min, r.max),
        (crate::fmu::Value::Integer(n), _, Some(i)) => {
            (*n as f64, i.min.map(f64::from), i.max.map(f64::from))
        }
        _ => return None,
    };
    let range = format!(
        "[{}, {}]",
        min.map_or("-inf".into(), |m| m.to_string()),
        max.map_or("inf".into(), |m| m.to_string())
    );
    if min.is_some_and(|m| x < m) {
        Some(format!(
            "below the variable's minimum (its range is {range})"
        ))
    } else if max.is_some_and(|m| x > m) {
        Some(format!(
            "above the variable's maximum (its range is {range})"
        ))
    } else {
        None
    }
}

/// `(a, b)` with `value_to = a·value_from + b` between two units of the same physical
/// dimension, from each FMU's UnitDefinitions (FMI 2.0 §2.2.2: `value_SI = factor·value +
/// offset`). Units of different dimension, or undefined ones, have no conversion.
pub(super) fn unit_conversion(
    from: &Fmu,
    from_unit: &str,
    to: &Fmu,
    to_unit: &str,
) -> Result<(f64, f64), String> {
    let base = |fmu: &Fmu, name: &str| {
        let unit = fmu
            .description
            .unit_definitions
            .units
            .iter()
            .find(|u| u.name == name)
            .ok_or_else(|| format!("unit {name:?} is not defined in {}", fmu.label.display()))?;
        let b = unit.base_unit.clone().unwrap_or_default();
        Ok::<_, String>((
            [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad],
            b.factor.unwrap_or(1.0),
            b.offset.unwrap_or(0.0),
        ))
    };
    let (dim_from, f1, o1) = base(from, from_unit)?;
    let (dim_to, f2, o2) = base(to, to_unit)?;
    if dim_from != dim_to {
        return Err(format!("units {from_unit} and {to_unit} measure different quantities (SI exponents {dim_from:?} and {dim_to:?})"));
    }
    Ok((f1 / f2, (o1 - o2) / f2))
}
