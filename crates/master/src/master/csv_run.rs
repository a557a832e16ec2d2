//! A run into a CSV file: complete and renamed into place, or, when it was stopped
//! (`--timeout`, a signal), the rows it computed kept under a name no complete run has
//! ([`stopped_name`]), or nothing at all when it failed.

use std::path::Path;

use super::results::{check_output, stopped_name, CsvResults};
use super::{Options, Outcome, Simulation};
use crate::ssp::SystemSpec;
use crate::Error;

/// Where a run is, for a progress display: the time of the row just recorded and the
/// run's span.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub time: f64,
    pub start: f64,
    pub stop: f64,
}

/// Simulates `spec` into the CSV file `output`: complete, or, for a stopped run, its rows
/// in [`stopped_name`]`(output)` (the error says so), or not at all.
pub fn simulate_to_csv(
    spec: &SystemSpec,
    options: &Options,
    output: &Path,
) -> Result<Outcome, Error> {
    simulate_to_csv_reporting(spec, options, output, |_| {})
}

/// [`simulate_to_csv`], `progress` told of every recorded row.
pub fn simulate_to_csv_reporting(
    spec: &SystemSpec,
    options: &Options,
    output: &Path,
    mut progress: impl FnMut(Progress),
) -> Result<Outcome, Error> {
    let inputs: Vec<&Path> = std::iter::once(spec.file.as_path())
        .chain(spec.components.iter().map(|c| c.source.as_path()))
        .chain(options.scenario.iter().map(|s| s.file.as_path()))
        .collect();
    check_output(output, &inputs)?;
    let mut sim = Simulation::new(spec, options)?;
    let (start, stop) = sim.span();
    let mut csv = CsvResults::create_with_notes(output, sim.column_names(), sim.scenario_notes())?;
    let mut rows = 0usize;
    let outcome = sim.run(|time, values| {
        rows += 1;
        progress(Progress { time, start, stop });
        csv.row(time, values)
    });
    match outcome {
        Ok(outcome) => {
            // Every row was computed: the results are written whatever freeing the
            // instances does (an isolated FMU that crashes in fmi2FreeInstance), and the
            // error says they are complete.
            let freed = sim.finish();
            csv.finish()?;
            freed.map_err(|e| {
                e.noting(format!(
                    "every step succeeded and the complete results are in {}",
                    output.display()
                ))
            })?;
            Ok(outcome)
        }
        Err(Error::Stopped(why)) => {
            drop(sim);
            let stopped = stopped_name(output);
            let kept = csv.keep_stopped(&stopped)?;
            Err(Error::Stopped(if kept == stopped {
                format!(
                    "{why}; the {rows} rows computed are in {} (not a complete run; {} untouched)",
                    stopped.display(),
                    output.display()
                )
            } else {
                let device = if kept == Path::new(super::STDOUT) {
                    "standard output".to_string()
                } else {
                    kept.display().to_string()
                };
                format!("{why}; {device} got the {rows} rows computed (not a complete run)")
            }))
        }
        Err(e) => Err(e),
    }
}
