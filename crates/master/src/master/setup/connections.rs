//! The connections checked and resolved: known components and variables, output →
//! input, compatible types, the LinearTransformation and unit conversion, one source per
//! input.

use super::Components;
use crate::fmu::{Causality, ScalarVariable, VariableType};
use crate::master::parameters::{self, kind_of, no_component, system_error};
use crate::master::schedule::Edge;
use crate::master::signals::bank;
use crate::ssp::{ConnectionSpec, SystemSpec};
use crate::Error;

/// What a connection does to the number it carries: `input = output·factor + offset`
/// (its LinearTransformation, then the conversion between the two ends' units).
#[derive(Clone, Copy, Debug)]
pub(in crate::master) struct Conversion {
    pub(in crate::master) factor: f64,
    pub(in crate::master) offset: f64,
}

/// The system's connections, resolved, in the system's order.
pub(in crate::master) struct Wiring {
    /// Output → input, as the scheduler sees them.
    pub(in crate::master) edges: Vec<Edge>,
    /// `conversions[i]` is what `edges[i]` does to its value.
    pub(in crate::master) conversions: Vec<Conversion>,
}

/// Every connection of `spec` between `components`, checked and resolved.
pub(in crate::master) fn resolve(
    spec: &SystemSpec,
    components: &Components,
) -> Result<Wiring, Error> {
    let connections = orient(spec, components)?;
    let mut wiring = Wiring {
        edges: Vec::new(),
        conversions: Vec::new(),
    };
    for c in &connections {
        wiring.add(spec, components, c)?;
    }
    Ok(wiring)
}

/// `connection a.y → b.u`, as messages name a connection.
fn describe(c: &ConnectionSpec) -> String {
    format!(
        "connection {}.{} → {}.{}",
        c.from.0, c.from.1, c.to.0, c.to.1
    )
}

/// The connections with each end a known variable of a known component, turned so that
/// each runs from its output (SSP: start and end do not give the direction, the
/// causalities do).
fn orient(spec: &SystemSpec, components: &Components) -> Result<Vec<ConnectionSpec>, Error> {
    let fmus = &components.fmus;
    let mut connections = spec.connections.clone();
    for c in &mut connections {
        let what = describe(c);
        let component = |name: &str| {
            components
                .index(name)
                .ok_or_else(|| system_error(spec, format!("{what}: {}", no_component(spec, name))))
        };
        let (from, to) = (component(&c.from.0)?, component(&c.to.0)?);
        let variable = |u: usize, name: &str| {
            fmus[u]
                .variable(name)
                .ok_or_else(|| system_error(spec, format!("{what}: {}", fmus[u].no_variable(name))))
        };
        let (vf, vt) = (variable(from, &c.from.1)?, variable(to, &c.to.1)?);
        if vf.causality == Causality::Input && vt.causality == Causality::Output {
            std::mem::swap(&mut c.from, &mut c.to);
        }
    }
    Ok(connections)
}

impl Wiring {
    /// One oriented connection: output to input, of compatible types, not into an input
    /// already connected.
    fn add(
        &mut self,
        spec: &SystemSpec,
        components: &Components,
        c: &ConnectionSpec,
    ) -> Result<(), Error> {
        let what = describe(c);
        let fmus = &components.fmus;
        let (from, to) = (
            components.index(&c.from.0).expect("checked"),
            components.index(&c.to.0).expect("checked"),
        );
        let vf = fmus[from].variable(&c.from.1).expect("checked");
        let vt = fmus[to].variable(&c.to.1).expect("checked");
        check_end(spec, &what, "start", &c.from, vf, Causality::Output)?;
        check_end(spec, &what, "end", &c.to, vt, Causality::Input)?;
        let kind = check_types(spec, c, &what, vf, vt)?;
        let (factor, offset) = match (vf.unit(), vt.unit()) {
            (Some(uf), Some(ut)) if uf != ut && !c.suppress_unit_conversion => {
                let (a, b) = parameters::unit_conversion(&fmus[from], uf, &fmus[to], ut)
                    .map_err(|e| system_error(spec, format!("{what}: {e}")))?;
                // The connection's LinearTransformation first, then the unit conversion.
                (a * c.factor, a * c.offset + b)
            }
            _ => (c.factor, c.offset),
        };
        if (c.factor != 1.0 || c.offset != 0.0) && kind != VariableType::Real {
            return Err(system_error(
                spec,
                format!("{what}: a LinearTransformation needs Real variables"),
            ));
        }
        if self
            .edges
            .iter()
            .any(|e| e.to == to && e.to_input == c.to.1)
        {
            return Err(system_error(
                spec,
                format!("{what}: input {}.{} is already connected", c.to.0, c.to.1),
            ));
        }
        self.edges.push(Edge {
            from,
            from_output: c.from.1.clone(),
            to,
            to_input: c.to.1.clone(),
        });
        self.conversions.push(Conversion { factor, offset });
        Ok(())
    }
}

/// The `end` ("start" or "end") of connection `what`, `component.variable` `v`, is of
/// the causality it must be (`wanted`: an output or an input).
fn check_end(
    spec: &SystemSpec,
    what: &str,
    end: &str,
    (component, variable): &(String, String),
    v: &ScalarVariable,
    wanted: Causality,
) -> Result<(), Error> {
    if v.causality == wanted {
        return Ok(());
    }
    let role = if wanted == Causality::Output {
        "an output"
    } else {
        "an input"
    };
    Err(system_error(
        spec,
        format!(
            "{what}: the {end} {component}.{variable} is {:?}, not {role}",
            v.causality
        ),
    ))
}

/// The two ends' types joined as SSP 1.0 types them, FMI 3.0's among them: Float32 and
/// Float64 are Real, the sized integers Integer (values narrowed with a check, never
/// wrapped). The type of the start.
fn check_types(
    spec: &SystemSpec,
    c: &ConnectionSpec,
    what: &str,
    vf: &ScalarVariable,
    vt: &ScalarVariable,
) -> Result<VariableType, Error> {
    let (kf, kt) = (kind_of(spec, &c.from.0, vf)?, kind_of(spec, &c.to.0, vt)?);
    let compatible = kf == kt || (kf.is_integer_like() && kt.is_integer_like());
    let exact = |v: &ScalarVariable, k: VariableType| match v.fmi3_type {
        Some(t) if t.name() != k.name() => format!("{} (FMI 3.0 {})", k.name(), t.name()),
        _ => k.name().to_owned(),
    };
    if !compatible {
        return Err(system_error(
            spec,
            format!(
                "{what}: type mismatch, {} → {}: a connection joins Real to Real (FMI 3.0 Float64, Float32), Integer or Enumeration to Integer or Enumeration (FMI 3.0 Int8 to UInt64), Boolean to Boolean",
                exact(vf, kf),
                exact(vt, kt)
            ),
        ));
    }
    if bank(kf).is_none() {
        return Err(system_error(
            spec,
            format!("{what}: {} connections are not supported", kf.name()),
        ));
    }
    Ok(kf)
}
