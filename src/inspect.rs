//! `tunnel-cosim info` and `validate`: an FMU or a system (.ssp, .ssd) described or
//! checked, without running it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use tunnel_cosim::fmu;
use tunnel_cosim::master;
use tunnel_cosim::ssp::SystemSpec;
use tunnel_cosim::terminal::escape_controls;

/// Whether `path` names a system file (.ssp, .ssd) rather than an FMU.
fn is_system(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

/// `info`: the FMU's model information, capabilities and variables, or the system's
/// components, connectors, connections and bindings, on stdout.
pub fn info(path: &Path, fmu_folders: &[PathBuf]) -> Result<ExitCode> {
    let text = if is_system(path) {
        tunnel_cosim::ssp::describe(&SystemSpec::load_with_fmu_folders(path, fmu_folders)?)
    } else {
        fmu::describe(&fmu::Fmu::open(path)?)
    };
    write!(std::io::stdout(), "{}", escape_controls(&text, true))?;
    Ok(ExitCode::SUCCESS)
}

/// `validate`: every problem of the FMU or system on stdout (a system's portability
/// warnings first); exit code 1 when there is one.
pub fn validate(path: &Path, fmu_folders: &[PathBuf], isolate: bool) -> Result<ExitCode> {
    let isolation = match isolate {
        true => Some(tunnel_cosim::fmi2::isolated::Isolation::new(None)?),
        false => None,
    };
    let problems = if is_system(path) {
        let spec = SystemSpec::load_with_fmu_folders(path, fmu_folders)?;
        for w in master::portability_warnings(&spec) {
            outln!("{}: warning: {w}", path.display());
        }
        master::check_system_with(&spec, isolation.as_ref())
    } else {
        fmu::validate_with(&fmu::Fmu::open(path)?, isolation.as_ref())
    };
    if problems.is_empty() {
        outln!("{}: no problems found", path.display());
        Ok(ExitCode::SUCCESS)
    } else {
        for p in &problems {
            outln!("{}: {p}", path.display());
        }
        Ok(ExitCode::from(1))
    }
}
