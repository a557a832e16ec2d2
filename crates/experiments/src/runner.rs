//! Independent simulations of the shipped scenarios, run in parallel on every core
//! (rayon) with a progress bar on the terminal (indicatif hides it when stderr is not a
//! terminal), each kept in memory as a [`Trace`].

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use cosim_master::fmu::FmuCache;
use cosim_master::master::{EndAfter, Options, Simulation};
use cosim_master::ssp::SystemSpec;
use cosim_master::Error;

/// One simulation: a scenario file, its overrides and what to record.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Short name for messages and file names.
    pub label: String,
    pub scenario: PathBuf,
    /// `component.variable=value`, applied over the scenario's bindings.
    pub params: Vec<String>,
    pub stop_time: f64,
    pub step: f64,
    /// Events during the run (E7's mid-run changes), `None` for none.
    pub events: Option<std::sync::Arc<cosim_master::master::Scenario>>,
}

/// The signals every experiment reads.
pub const COLUMNS: &[&str] = &[
    "robot.x",
    "robot.y",
    "robot.theta",
    "robot.v",
    "controller.heading_error",
    "controller.cross_track_error",
    "controller.theta_ref",
    "controller.kp",
    "controller.ki",
    "controller.kd",
    "controller.progress",
    "controller.finished",
];

/// The recorded columns of one run, time first.
#[derive(Clone, Debug)]
pub struct Trace {
    pub label: String,
    pub time: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

impl Trace {
    /// A trace recorded elsewhere (the rows of a sweep's run): every one of [`COLUMNS`]
    /// must be there, each as long as `time`.
    pub fn new(
        label: String,
        time: Vec<f64>,
        columns: Vec<(String, Vec<f64>)>,
    ) -> Result<Trace, Error> {
        for name in COLUMNS {
            match columns.iter().find(|(n, _)| n == name) {
                None => return Err(Error::Invalid(format!("{label}: no column {name}"))),
                Some((_, v)) if v.len() != time.len() => {
                    return Err(Error::Invalid(format!(
                        "{label}: column {name} has {} values for {} times",
                        v.len(),
                        time.len()
                    )))
                }
                _ => {}
            }
        }
        Ok(Trace {
            label,
            time,
            columns,
        })
    }

    pub fn column(&self, name: &str) -> &[f64] {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
            .unwrap_or_else(|| panic!("{}: no column {name}", self.label))
    }

    /// Index of the first sample with `controller.finished`, or the last sample.
    pub fn end(&self) -> usize {
        self.column("controller.finished")
            .iter()
            .position(|&f| f != 0.0)
            .unwrap_or(self.time.len() - 1)
    }

    /// Index of the first sample at the end of the route (progress 1), before any homing
    /// on the final stop; the last sample when it never got there.
    pub fn route_end(&self) -> usize {
        self.column("controller.progress")
            .iter()
            .position(|&p| p >= 1.0)
            .unwrap_or(self.time.len() - 1)
    }

    pub fn finished(&self) -> bool {
        self.column("controller.finished").iter().any(|&f| f != 0.0)
    }

    /// Indices of the samples after `settled_after` seconds while the robot drives
    /// (|v| > 0.2 m/s) and before it finishes: disturbance rejection, not start-up or
    /// the stop at the end.
    pub fn driving_after(&self, settled_after: f64) -> Vec<usize> {
        let v = self.column("robot.v");
        (0..self.end())
            .filter(|&k| self.time[k] >= settled_after && v[k].abs() > 0.2)
            .collect()
    }
}

/// What the runs of one batch share: each scenario read once, each FMU opened once.
#[derive(Default)]
pub struct Shared {
    systems: std::sync::Mutex<std::collections::HashMap<PathBuf, SystemSpec>>,
    fmus: FmuCache,
}

impl Shared {
    fn system(&self, path: &std::path::Path) -> Result<SystemSpec, Error> {
        if let Some(s) = self.systems.lock().ok().and_then(|m| m.get(path).cloned()) {
            return Ok(s);
        }
        let s = SystemSpec::load(path)?;
        if let Ok(mut m) = self.systems.lock() {
            m.insert(path.to_owned(), s.clone());
        }
        Ok(s)
    }
}

/// How long a run goes on after the controller reports `finished` [s]: a finished robot
/// idles to the stop time, and nothing after the finish is measured (every metric ends
/// at [`Trace::end`]).
const IDLE_AFTER_FINISH: f64 = 1.0;

impl RunSpec {
    /// The master's options of this run: its stop time and step, the [`COLUMNS`], and
    /// its end a second after `controller.finished`. The runner's, and those a sweep of
    /// the same runs on another engine takes (the Python package's `_native.e6_specs`).
    pub fn options(&self) -> Options {
        Options {
            stop_time: Some(self.stop_time),
            step_size: Some(self.step),
            columns: Some(COLUMNS.iter().map(|c| c.to_string()).collect()),
            end_after: Some(EndAfter {
                column: "controller.finished".into(),
                seconds: IDLE_AFTER_FINISH,
            }),
            scenario: self.events.clone(),
            ..Options::default()
        }
    }

    /// `params` as (`component.variable`, value) pairs, split where the master's
    /// `override_parameter` splits them.
    pub fn parameters(&self) -> Result<Vec<(String, String)>, Error> {
        self.params
            .iter()
            .map(|p| {
                p.split_once('=')
                    .map(|(n, v)| (n.to_string(), v.to_string()))
                    .ok_or_else(|| {
                        Error::Invalid(format!(
                            "{}: parameter {p:?} is not component.variable=value",
                            self.label
                        ))
                    })
            })
            .collect()
    }
}

pub fn run_one(spec: &RunSpec) -> Result<Trace, Error> {
    run_shared(spec, &Shared::default(), &[])
}

/// [`run_one`], recording `extra` columns beside the [`COLUMNS`] (`tunnel-cosim
/// keypoints` reads the drive commands too).
pub fn run_one_recording(spec: &RunSpec, extra: &[&str]) -> Result<Trace, Error> {
    run_shared(spec, &Shared::default(), extra)
}

fn run_shared(spec: &RunSpec, shared: &Shared, extra: &[&str]) -> Result<Trace, Error> {
    let mut system = shared.system(&spec.scenario)?;
    for p in &spec.params {
        system.override_parameter(p)?;
    }
    let names: Vec<String> = COLUMNS.iter().chain(extra).map(|c| c.to_string()).collect();
    let options = Options {
        columns: Some(names.clone()),
        ..spec.options()
    };
    let mut sim = Simulation::with_cache(&system, &options, &shared.fmus)?;
    let mut time = Vec::new();
    let mut columns: Vec<(String, Vec<f64>)> = names.into_iter().map(|c| (c, Vec::new())).collect();
    sim.run(|t, values| {
        time.push(t);
        for (c, v) in columns.iter_mut().zip(values) {
            c.1.push(*v);
        }
        Ok(())
    })?;
    sim.finish()?;
    Ok(Trace {
        label: spec.label.clone(),
        time,
        columns,
    })
}

/// Runs every spec, in parallel, in order of the input. `threads` = 0 uses every core.
pub fn run_all(specs: &[RunSpec], threads: usize, title: &str) -> Result<Vec<Trace>, Error> {
    run_all_map(specs, threads, title, |t| t)
}

/// As [`run_all`], keeping only `measure(trace)` of each run: large sweeps hold their
/// figures, not every trace.
pub fn run_all_map<T: Send>(
    specs: &[RunSpec],
    threads: usize,
    title: &str,
    measure: impl Fn(Trace) -> T + Sync,
) -> Result<Vec<T>, Error> {
    run_all_indexed(specs, threads, title, |_, t| measure(t))
}

/// As [`run_all_map`], `measure(k, trace)` told which spec `k` the trace is of.
pub fn run_all_indexed<T: Send>(
    specs: &[RunSpec],
    threads: usize,
    title: &str,
    measure: impl Fn(usize, Trace) -> T + Sync,
) -> Result<Vec<T>, Error> {
    let bar = ProgressBar::with_draw_target(Some(specs.len() as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{prefix:>5} [{bar:30}] {pos}/{len} runs {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(title.to_owned());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("thread pool: {e}")))?;
    let shared = Shared::default();
    let results = pool.install(|| {
        specs
            .par_iter()
            .enumerate()
            .map(|(k, s)| {
                let trace = run_shared(s, &shared, &[])
                    .map_err(|e| Error::Invalid(format!("run {}: {e}", s.label)));
                bar.inc(1);
                trace.map(|t| measure(k, t))
            })
            .collect::<Result<Vec<_>, _>>()
    });
    bar.finish_and_clear();
    results
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(time: &[f64], v: &[f64], finished: &[f64]) -> Trace {
        let n = time.len();
        let mut columns: Vec<(String, Vec<f64>)> = COLUMNS
            .iter()
            .map(|c| (c.to_string(), vec![0.0; n]))
            .collect();
        for (name, values) in &mut columns {
            match name.as_str() {
                "robot.v" => *values = v.to_vec(),
                "controller.finished" => *values = finished.to_vec(),
                "controller.progress" => *values = finished.to_vec(),
                _ => {}
            }
        }
        Trace {
            label: "test".into(),
            time: time.to_vec(),
            columns,
        }
    }

    #[test]
    fn driving_after_keeps_the_settled_samples_while_driving_before_the_finish() {
        let time = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let v = [0.0, 0.5, 0.5, 0.1, -0.5, 0.5, 0.5];
        let finished = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0];
        let t = trace(&time, &v, &finished);
        // t ≥ 2 s, |v| > 0.2 m/s, before the first finished sample (index 5).
        assert_eq!(t.driving_after(2.0), vec![2, 4]);
        assert_eq!((t.end(), t.route_end(), t.finished()), (5, 5, true));
        let never = trace(&time, &v, &[0.0; 7]);
        assert_eq!((never.end(), never.finished()), (6, false));
    }
}
