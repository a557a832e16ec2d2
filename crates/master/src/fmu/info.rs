//! A readable summary of an FMU, laid out like `fmpy dump`: model information,
//! co-simulation capabilities, default experiment, then one line per variable.

use std::fmt::Write;

use super::Fmu;

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

pub fn describe(fmu: &Fmu) -> String {
    let md = &fmu.description;
    let mut s = String::new();
    let _ = writeln!(s, "Model Info\n");
    let _ = writeln!(s, "  FMI Version        {}", md.fmi_version);
    let _ = writeln!(s, "  Model Name         {}", md.model_name);
    let _ = writeln!(
        s,
        "  Description        {}",
        md.description.as_deref().unwrap_or("")
    );
    let _ = writeln!(s, "  GUID               {}", md.guid);
    let _ = writeln!(
        s,
        "  Generation Tool    {}",
        md.generation_tool.as_deref().unwrap_or("")
    );
    let _ = writeln!(
        s,
        "  Generation Date    {}",
        md.generation_date_and_time.as_deref().unwrap_or("")
    );
    if let Some(cs) = &md.co_simulation {
        let _ = writeln!(s, "\nCo-Simulation\n");
        let _ = writeln!(s, "  Model Identifier   {}", cs.model_identifier);
        let _ = writeln!(
            s,
            "  Variable step size {}",
            yes(cs.can_handle_variable_communication_step_size)
        );
        let _ = writeln!(s, "  Interpolate inputs {}", yes(cs.can_interpolate_inputs));
        let _ = writeln!(s, "  Output derivatives {}", cs.max_output_derivative_order);
        let _ = writeln!(
            s,
            "  Get/set FMU state  {}",
            yes(cs.can_get_and_set_fmu_state)
        );
        let _ = writeln!(
            s,
            "  Serialize state    {}",
            yes(cs.can_serialize_fmu_state)
        );
        let _ = writeln!(
            s,
            "  One per process    {}",
            yes(cs.can_be_instantiated_only_once_per_process)
        );
        if fmu.is_fmi3() {
            let _ = writeln!(s, "  Event mode         {}", yes(cs.has_event_mode));
            let _ = writeln!(
                s,
                "  Early return       {}",
                yes(cs.might_return_early_from_do_step)
            );
        }
        let here = fmu.binary_path().ok().filter(|p| p.is_file()).is_some();
        let platforms = fmu.platforms();
        let _ = writeln!(
            s,
            "  Platforms          {}{}",
            if platforms.is_empty() {
                "none".to_owned()
            } else {
                platforms.join(", ")
            },
            if here { "" } else { " (none for this machine)" }
        );
    }
    if let Some(d) = &md.default_experiment {
        let show = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(s, "\nDefault Experiment\n");
        let _ = writeln!(s, "  Start Time         {}", show(d.start_time));
        let _ = writeln!(s, "  Stop Time          {}", show(d.stop_time));
        let _ = writeln!(s, "  Step Size          {}", show(d.step_size));
    }
    let vars = md.variables();
    let _ = writeln!(s, "\nVariables ({})\n", vars.len());
    let _ = writeln!(
        s,
        "{:<24} {:<12} {:<11} {:>5} {:<12} {:>14} {:<6} Description",
        "Name", "Causality", "Variability", "VR", "Type", "Start", "Unit"
    );
    for v in vars {
        let kind = match v.fmi3_type {
            Some(t) => t.name(),
            None => v.variable_type().map(|k| k.name()).unwrap_or("?"),
        };
        let start = v
            .start()
            .map(|x| x.to_string())
            .or_else(|| v.wide_start.clone())
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{:<24} {:<12} {:<11} {:>5} {:<12} {:>14} {:<6} {}",
            v.name,
            format!("{:?}", v.causality).to_lowercase(),
            format!("{:?}", v.variability).to_lowercase(),
            v.value_reference,
            v.declared_type().unwrap_or(kind),
            start,
            v.unit().unwrap_or(""),
            v.description.as_deref().unwrap_or("")
        );
    }
    s
}
