//! `tunnel-cosim keypoints`: the keypoints system through the master with FNN-PID and
//! with the fixed PID, each key position's closest approach, and why a run finishes late
//! (the table of [`crate::route::print_key_positions`]). The shipped scenarios are found
//! from any folder ([`shipped_scenarios`]).

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use tunnel_cosim::experiments::{run_one_recording, RunSpec};

use crate::route::{print_key_positions, DRIVE};

/// The folder of the shipped `.ssp` files, from any working folder: `scenarios/` here,
/// else the repository's that the running executable was built in
/// (`<repository>/target/release/tunnel-cosim`), else the one this build's sources are in.
pub fn shipped_scenarios() -> Result<PathBuf> {
    let mut candidates = vec![PathBuf::from("scenarios")];
    if let Ok(exe) = std::env::current_exe() {
        if let Some(repository) = exe.ancestors().nth(3) {
            candidates.push(repository.join("scenarios"));
        }
    }
    candidates.push(tunnel_cosim::workspace_root().join("scenarios"));
    match candidates.iter().find(|c| c.join("keypoints.ssp").is_file()) {
        Some(found) => Ok(found.clone()),
        None => bail!(
            "no scenarios/keypoints.ssp in {}: build the FMUs and scenarios first with `cargo run --release -p fmu-pack` (tools/run does), or name a system with --system",
            candidates.iter().map(|c| c.display().to_string()).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The main job's figures for `system` (default the shipped keypoints scenario).
pub fn keypoints(system: Option<&Path>) -> Result<()> {
    let scenario = match system {
        Some(s) => s.to_owned(),
        None => shipped_scenarios()?.join("keypoints.ssp"),
    };
    let text = std::fs::read_to_string(
        tunnel_cosim::workspace_root()
            .join("fmu-model/models/resources/FnnPidController/keypoints.csv"),
    )?;
    let keys = robot_models::guidance::Route::parse_csv(&text)
        .map_err(anyhow::Error::msg)?
        .key_positions();
    for fnn_enabled in [true, false] {
        let spec = RunSpec {
            label: "keypoints".into(),
            scenario: scenario.clone(),
            params: vec![format!("controller.fnn_enabled={fnn_enabled}")],
            stop_time: 900.0,
            step: 0.01,
            events: None,
        };
        let trace = run_one_recording(&spec, &DRIVE)?;
        let controller = if fnn_enabled { "FNN-PID" } else { "fixed PID" };
        let title = format!("{} through the master, {controller}", scenario.display());
        print_key_positions(&title, &trace, &keys)?;
    }
    Ok(())
}
