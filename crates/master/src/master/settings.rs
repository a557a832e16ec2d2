//! The one conversion of a run's options as a user gives them, to the CLI's `simulate`
//! (its flags) or to the Python binding's `simulate` (its keywords), into [`Options`]:
//! seconds into durations, MiB into bytes, the isolation's host and call timeout, step
//! control's defaults. Each front-end reads its own syntax (clap, Python values) into
//! [`Settings`], and its messages name the options as its user writes them
//! ([`Spelling`]).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use super::{Algorithm, EndAfter, Estimator, LoopOptions, Options, StepControl};
use crate::fmi2::isolated::Isolation;

/// A run's options in the units a user writes them; `None` takes the system's own value
/// (or the master's default), as [`Options`] does.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    /// [s]
    pub start_time: Option<f64>,
    /// [s]
    pub stop_time: Option<f64>,
    /// The communication step [s] (the first one under step control).
    pub step: Option<f64>,
    pub algorithm: Option<Algorithm>,
    /// Record every this many seconds.
    pub output_interval: Option<f64>,
    /// The `component.variable` columns to record.
    pub columns: Option<Vec<String>>,
    /// Start every connection at 0, as fmpy's `simulate_ssp` does.
    pub fmpy_compatible: bool,
    /// The FMUs' debug logging on, every message they log reported.
    pub log: bool,
    /// Wall-clock limit of the run [s].
    pub timeout: Option<f64>,
    /// Largest number of communication steps.
    pub max_steps: Option<u64>,
    /// Largest total the run's archives may unpack to [MiB].
    pub max_unpacked_mib: Option<u64>,
    /// Run every FMU instance in a host process of its own: the executable that serves
    /// `fmu-host` (`None`: in this process).
    pub isolate: Option<PathBuf>,
    /// With `isolate`: the system's instances share one host process, apart from the
    /// master but not from each other (`--isolate=together`), which costs far fewer
    /// process hand-overs a step.
    pub isolate_together: bool,
    /// With `isolate`: kill a host whose call takes longer than this [s].
    pub call_timeout: Option<f64>,
    /// `(column, seconds)`: [`Options::end_after`].
    pub end_after: Option<(String, f64)>,
    /// A variable communication step; `None`: fixed.
    pub step_control: Option<StepControlSettings>,
    pub loops: LoopOptions,
    /// Set from elsewhere (a signal handler, Python's Ctrl-C) to stop the run.
    pub cancel: Option<Arc<AtomicBool>>,
}

/// [`StepControl`] as a user gives it: the step bounds may be left to their defaults.
#[derive(Clone, Debug)]
pub struct StepControlSettings {
    /// [`StepControlSettings::DEFAULT_TOLERANCE`] unless given.
    pub tolerance: f64,
    /// Smallest step [s]; default a thousandth of the first step.
    pub min_step: Option<f64>,
    /// Largest step [s]; default no bound but the output points.
    pub max_step: Option<f64>,
    pub record_steps: bool,
    pub estimator: Estimator,
    /// `(component, period [s])`: [`StepControl::sample_periods`].
    pub sample_periods: Vec<(String, f64)>,
}

impl StepControlSettings {
    /// The tolerance when the user gives none, in both front-ends.
    pub const DEFAULT_TOLERANCE: f64 = 1e-3;
}

/// How a front-end writes an option's name in its messages: the CLI's `--call-timeout`,
/// Python's `call_timeout`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spelling {
    Cli,
    Python,
}

impl Spelling {
    /// `setting` (a [`Settings`] field's name) as this front-end names it.
    pub fn name(self, setting: &str) -> String {
        match self {
            Spelling::Cli => format!("--{}", setting.replace('_', "-")),
            Spelling::Python => setting.to_owned(),
        }
    }

    /// A number of seconds as a duration; an error naming the option for a negative,
    /// NaN or too large value.
    pub fn duration(self, setting: &str, seconds: Option<f64>) -> Result<Option<Duration>, String> {
        seconds
            .map(|s| {
                Duration::try_from_secs_f64(s).map_err(|_| {
                    let name = self.name(setting);
                    format!("{name} {s}: expected a number of seconds >= 0")
                })
            })
            .transpose()
    }
}

/// The first step a step-control default is a fraction of, when the user gave none (the
/// system's own step is not known before the system is read).
const ASSUMED_FIRST_STEP: f64 = 0.01;

impl Settings {
    /// The master's [`Options`] (without a scenario, which each front-end loads where its
    /// messages go: [`Options::scenario`]); an error naming the offending option, in
    /// `spelling`, for a value the master cannot take.
    pub fn options(self, spelling: Spelling) -> Result<Options, String> {
        let isolation = match self.isolate {
            Some(host) => Some(Isolation {
                host,
                call_timeout: spelling.duration("call_timeout", self.call_timeout)?,
                together: self.isolate_together,
            }),
            None if self.call_timeout.is_some() || self.isolate_together => {
                let option = match self.isolate_together {
                    true => "isolate_together",
                    false => "call_timeout",
                };
                let (option, isolate) = (spelling.name(option), spelling.name("isolate"));
                return Err(format!("{option} needs {isolate}"));
            }
            None => None,
        };
        let step = self.step;
        Ok(Options {
            start_time: self.start_time,
            stop_time: self.stop_time,
            step_size: step,
            algorithm: self.algorithm,
            output_interval: self.output_interval,
            columns: self.columns,
            zero_initial_connectors: self.fmpy_compatible,
            logging_on: self.log,
            max_steps: self.max_steps,
            timeout: spelling.duration("timeout", self.timeout)?,
            cancel: self.cancel,
            max_unpacked_bytes: self.max_unpacked_mib.map(|mib| mib.saturating_mul(1 << 20)),
            isolation,
            end_after: self
                .end_after
                .map(|(column, seconds)| EndAfter { column, seconds }),
            scenario: None,
            loops: self.loops,
            step_control: self.step_control.map(|s| StepControl {
                tolerance: s.tolerance,
                min_step: s
                    .min_step
                    .unwrap_or(step.unwrap_or(ASSUMED_FIRST_STEP) * 1e-3),
                max_step: s.max_step.unwrap_or(f64::MAX),
                record_steps: s.record_steps,
                estimator: s.estimator,
                sample_periods: s.sample_periods,
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_option_as_each_front_end_writes_it() {
        let bad = |spelling| {
            let settings = Settings {
                timeout: Some(-1.0),
                ..Settings::default()
            };
            settings.options(spelling).expect_err("a negative timeout")
        };
        assert_eq!(
            bad(Spelling::Cli),
            "--timeout -1: expected a number of seconds >= 0"
        );
        assert_eq!(
            bad(Spelling::Python),
            "timeout -1: expected a number of seconds >= 0"
        );
        let orphan = Settings {
            call_timeout: Some(1.0),
            ..Settings::default()
        };
        let e = orphan.options(Spelling::Python).expect_err("no isolation");
        assert_eq!(e, "call_timeout needs isolate");
        let nan = Spelling::Cli.duration("call_timeout", Some(f64::NAN));
        assert_eq!(
            nan.expect_err("NaN").split(':').next(),
            Some("--call-timeout NaN")
        );
    }

    #[test]
    fn units_and_defaults() {
        let settings = Settings {
            step: Some(0.02),
            timeout: Some(1.5),
            max_unpacked_mib: Some(3),
            isolate: Some(PathBuf::from("/bin/host")),
            call_timeout: Some(0.25),
            end_after: Some(("controller.finished".into(), 1.0)),
            step_control: Some(StepControlSettings {
                tolerance: 1e-4,
                min_step: None,
                max_step: None,
                record_steps: false,
                estimator: Estimator::default(),
                sample_periods: Vec::new(),
            }),
            ..Settings::default()
        };
        let o = settings.options(Spelling::Cli).unwrap();
        assert_eq!(o.timeout, Some(Duration::from_millis(1500)));
        assert_eq!(o.max_unpacked_bytes, Some(3 << 20));
        let isolation = o.isolation.expect("isolated");
        assert_eq!(isolation.call_timeout, Some(Duration::from_millis(250)));
        assert_eq!(isolation.host, PathBuf::from("/bin/host"));
        assert_eq!(o.end_after.map(|e| e.seconds), Some(1.0));
        let control = o.step_control.expect("step control");
        assert_eq!((control.min_step, control.max_step), (0.02e-3, f64::MAX));
        let plain = Settings::default().options(Spelling::Python).unwrap();
        assert!(
            plain.isolation.is_none() && plain.timeout.is_none() && plain.step_control.is_none()
        );
    }
}
