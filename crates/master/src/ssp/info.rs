//! `tunnel-cosim info` on a system: its components and where their FMUs are, the
//! connectors each declares, the connections and the parameter bindings, as read from
//! the system file (no FMU is opened).

use std::fmt::Write;

use super::{ParameterValue, SystemSpec};

fn value(v: &ParameterValue) -> String {
    match v {
        ParameterValue::String(s) => format!("{s:?}"),
        other => other.text(),
    }
}

/// The system's description, one screen for a small system.
pub fn describe(spec: &SystemSpec) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "System {:?} ({}): {} components, {} connections, {} parameter bindings",
        spec.name,
        spec.file.display(),
        spec.components.len(),
        spec.connections.len(),
        spec.parameters.len()
    );
    let time = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t} s"));
    let _ = writeln!(
        s,
        "Default experiment: start {}, stop {}, step {}, algorithm {}",
        time(spec.start_time),
        time(spec.stop_time),
        time(spec.step_size),
        spec.algorithm.as_deref().unwrap_or("-")
    );
    let _ = writeln!(s, "\nComponents:");
    for c in &spec.components {
        let _ = writeln!(s, "  {:<14} {}", c.name, c.label.display());
        for kind in [
            "input",
            "output",
            "parameter",
            "calculatedParameter",
            "inout",
        ] {
            let names: Vec<&str> = c
                .connectors
                .iter()
                .filter(|(_, k, _)| k == kind)
                .map(|(n, ..)| n.as_str())
                .collect();
            if !names.is_empty() {
                let _ = writeln!(s, "  {:<14}   {kind}s: {}", "", names.join(", "));
            }
        }
    }
    let _ = writeln!(s, "\nConnections:");
    for c in &spec.connections {
        let transform = if (c.factor, c.offset) == (1.0, 0.0) {
            String::new()
        } else {
            format!("  (× {} + {})", c.factor, c.offset)
        };
        let _ = writeln!(
            s,
            "  {}.{} → {}.{}{transform}",
            c.from.0, c.from.1, c.to.0, c.to.1
        );
    }
    let _ = writeln!(s, "\nParameter bindings (later ones win):");
    for p in &spec.parameters {
        let unit = p
            .unit
            .as_deref()
            .map(|u| format!(" {u}"))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "  {}.{} = {}{unit}",
            p.component,
            p.variable,
            value(&p.value)
        );
    }
    for (source, _) in &spec.parameter_files {
        let _ = writeln!(s, "  (from {source})");
    }
    s
}
