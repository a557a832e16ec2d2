//! `tunnel_cosim._native`: the Python face of the master library. Everything a run does
//! (loading the system, the parameters' conversion and checks, the co-simulation, the
//! classification of errors) is the library's; this layer only converts values between
//! Python and Rust, releases the GIL while the master runs, and turns the library's
//! [`ErrorClass`] into the matching exception. The public API (the numpy structured array,
//! warnings, sweeps) is `python/tunnel_cosim/`. The `e6_*` functions hand E6's run list,
//! per-run figures and summary, the experiments' own code, to `tools/e6_sweep.py`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use cosim_master::master::{self, Algorithm, ColumnType};
use cosim_master::ssp::{ParameterValue, SystemSpec};
use cosim_master::{diagnostics, Error as MasterError, ErrorClass};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use paper_experiments as experiments;
use paper_experiments::baselines::Controller;
use paper_experiments::e6;
use paper_experiments::runner::{self, RunSpec};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

create_exception!(
    tunnel_cosim,
    Error,
    PyException,
    "Any failure of the master; the subclass says which kind."
);
create_exception!(tunnel_cosim, BrokenInput, Error, "An input is broken: archive, XML, binary, system file, parameter, connection (the CLI's exit code 3).");
create_exception!(tunnel_cosim, SimulationFailed, Error, "An FMU failed during the run: fmi2Error, fmi2Fatal, a refused instantiation (the CLI's exit code 4).");
create_exception!(
    tunnel_cosim,
    FileError,
    Error,
    "A file could not be read or written (the CLI's exit code 5)."
);
create_exception!(
    tunnel_cosim,
    Stopped,
    Error,
    "The run was stopped before its end: its timeout (the CLI's exit code 6)."
);

/// The exception of the library's classification, with the message the CLI prints.
fn to_py(e: MasterError) -> PyErr {
    let message = e.to_string();
    match e.class() {
        ErrorClass::BrokenInput => BrokenInput::new_err(message),
        ErrorClass::SimulationFailed => SimulationFailed::new_err(message),
        ErrorClass::FileError => FileError::new_err(message),
        ErrorClass::Stopped => Stopped::new_err(message),
    }
}

/// A Python value as the library's typed parameter value: bool, int (Integer when it fits
/// an i32, else its digits as text, which the library parses by the variable's type),
/// float, str (text: enumeration item names, Strings, or numbers written out). numpy
/// scalars convert like the Python types they stand for.
fn parameter_value(value: &Bound<'_, PyAny>) -> PyResult<ParameterValue> {
    let type_name = value.get_type().name()?.to_string();
    if value.is_instance_of::<PyBool>() || type_name == "bool" || type_name == "bool_" {
        return Ok(ParameterValue::Boolean(value.is_truthy()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(ParameterValue::Text(value.extract()?));
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(i32::try_from(i)
            .map(ParameterValue::Integer)
            .unwrap_or_else(|_| ParameterValue::Text(i.to_string())));
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(ParameterValue::Real(x));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "a parameter value must be bool, int, float or str, not {type_name}"
    )))
}

fn column_type(t: ColumnType) -> &'static str {
    match t {
        ColumnType::Real => "Real",
        ColumnType::Integer => "Integer",
        ColumnType::Boolean => "Boolean",
    }
}

/// Runs `work` on its own thread while this one, without the GIL, looks every 50 ms for
/// a signal Python wants handled (Ctrl-C): then the master is cancelled at its next step
/// (`Options::cancel`) and the KeyboardInterrupt raised once it stopped. Without this,
/// Python's handler could only run after the whole simulation.
fn run_interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> T + Send + 'static,
    cancel: &AtomicBool,
) -> PyResult<T> {
    let (sender, receiver) = std::sync::mpsc::channel();
    let worker = std::thread::Builder::new()
        .name("tunnel-cosim".into())
        .spawn(move || {
            let _ = sender.send(work());
        })
        .map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!(
                "cannot start the simulation thread: {e}"
            ))
        })?;
    let mut interrupted = None;
    let mut receiver = Some(receiver);
    loop {
        // The receiver goes into the GIL-free closure and back: it is Send, not Sync.
        let (back, received) = py.detach({
            let receiver = receiver.take().expect("put back each round");
            move || {
                let received = receiver.recv_timeout(std::time::Duration::from_millis(50));
                (receiver, received)
            }
        });
        receiver = Some(back);
        match received {
            Ok(result) => {
                let _ = worker.join();
                return match interrupted {
                    Some(e) => Err(e),
                    None => Ok(result),
                };
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if interrupted.is_none() {
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::SeqCst);
                        interrupted = Some(e);
                    }
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                let reason = match worker.join() {
                    Err(payload) => fmi2_types::panic_text(&*payload),
                    Ok(()) => String::new(),
                };
                return Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
                    "the master panicked: {reason}"
                )));
            }
        }
    }
}

/// One run of the master into memory. Returns `(names, types, values, warnings,
/// terminated_by)`: the column names (without `time`), their FMI types, a float64 array
/// of shape (rows, 1 + columns) with time first, the warning lines the run reported
/// (captured, not printed), and who ended the run early, if anyone. Ctrl-C interrupts it.
#[pyfunction]
#[pyo3(signature = (path, *, start_time=None, stop_time=None, step=None, algorithm=None, parameters=None, columns=None, output_interval=None, fmpy_compatible=false, log=false, timeout=None, max_steps=None, cache=true, end_after=None, isolation_host=None, isolate_together=false, call_timeout=None, scenario=None, step_control=false, tolerance=None, step_error=None, min_step=None, max_step=None, record_steps=false, sample_periods=None, loop_solver=None, loop_tolerance=None, loop_iterations=None, loop_relaxation=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn simulate<'py>(
    py: Python<'py>,
    path: PathBuf,
    start_time: Option<f64>,
    stop_time: Option<f64>,
    step: Option<f64>,
    algorithm: Option<String>,
    parameters: Option<Bound<'py, PyDict>>,
    columns: Option<Vec<String>>,
    output_interval: Option<f64>,
    fmpy_compatible: bool,
    log: bool,
    timeout: Option<f64>,
    max_steps: Option<u64>,
    cache: bool,
    end_after: Option<(String, f64)>,
    isolation_host: Option<PathBuf>,
    isolate_together: bool,
    call_timeout: Option<f64>,
    scenario: Option<PathBuf>,
    step_control: bool,
    tolerance: Option<f64>,
    step_error: Option<String>,
    min_step: Option<f64>,
    max_step: Option<f64>,
    record_steps: bool,
    sample_periods: Option<HashMap<String, f64>>,
    loop_solver: Option<String>,
    loop_tolerance: Option<f64>,
    loop_iterations: Option<usize>,
    loop_relaxation: Option<f64>,
) -> PyResult<(
    Vec<String>,
    Vec<&'static str>,
    Bound<'py, PyAny>,
    Vec<String>,
    Option<String>,
)> {
    let algorithm = match algorithm {
        None => None,
        Some(a) => Some(
            a.parse::<Algorithm>()
                .map_err(pyo3::exceptions::PyValueError::new_err)?,
        ),
    };
    let mut overrides = Vec::new();
    for (name, value) in parameters.iter().flat_map(|d| d.iter()) {
        let name: String = name.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "parameter names must be str: \"component.variable\"",
            )
        })?;
        let value = parameter_value(&value).map_err(|e| {
            pyo3::exceptions::PyTypeError::new_err(format!("parameter {name:?}: {}", e.value(py)))
        })?;
        overrides.push((name, value));
    }
    let value_error = pyo3::exceptions::PyValueError::new_err;
    let step_control = if step_control {
        let estimator = step_error
            .map(|e| e.parse())
            .transpose()
            .map_err(value_error)?;
        let mut sample_periods: Vec<(String, f64)> =
            sample_periods.unwrap_or_default().into_iter().collect();
        sample_periods.sort_by(|a, b| a.0.cmp(&b.0));
        Some(master::StepControlSettings {
            tolerance: tolerance.unwrap_or(master::StepControlSettings::DEFAULT_TOLERANCE),
            min_step,
            max_step,
            record_steps,
            estimator: estimator.unwrap_or_default(),
            sample_periods,
        })
    } else {
        let given = [
            ("tolerance", tolerance.is_some()),
            ("step_error", step_error.is_some()),
            ("min_step", min_step.is_some()),
            ("max_step", max_step.is_some()),
            ("record_steps", record_steps),
            ("sample_periods", sample_periods.is_some()),
        ];
        if let Some((name, _)) = given.iter().find(|(_, given)| *given) {
            return Err(value_error(format!("{name} needs step_control=True")));
        }
        None
    };
    let defaults = master::LoopOptions::default();
    let loops = master::LoopOptions {
        solver: match loop_solver {
            Some(s) => s.parse().map_err(value_error)?,
            None => defaults.solver,
        },
        tolerance: loop_tolerance.unwrap_or(defaults.tolerance),
        max_iterations: loop_iterations.unwrap_or(defaults.max_iterations),
        relaxation: loop_relaxation.unwrap_or(defaults.relaxation),
    };
    let cancel = Arc::new(AtomicBool::new(false));
    // The conversion the CLI shares (master::Settings); the host of an isolated FMU is
    // the tunnel-cosim executable the Python side found.
    let settings = master::Settings {
        start_time,
        stop_time,
        step,
        algorithm,
        output_interval,
        columns,
        fmpy_compatible,
        log,
        timeout,
        max_steps,
        isolate: isolation_host,
        isolate_together,
        call_timeout,
        end_after,
        step_control,
        loops,
        cancel: Some(cancel.clone()),
        ..master::Settings::default()
    };
    let mut options = settings
        .options(master::Spelling::Python)
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    let run = move || {
        diagnostics::capture(|| {
            let (mut spec, fmus) = if cache {
                master::SystemCache::global().load(&path)?
            } else {
                (SystemSpec::load(&path)?, Default::default())
            };
            for (name, value) in overrides {
                spec.set_parameter(&name, value)?;
            }
            if let Some(file) = &scenario {
                options.scenario = Some(Arc::new(master::Scenario::load(file)?));
            }
            let table = master::simulate_to_table(&spec, &options, &fmus);
            if matches!(&table, Err(e) if e.class() == ErrorClass::SimulationFailed) {
                master::SystemCache::global().forget(&path);
            }
            table
        })
    };
    let (result, warnings) = run_interruptible(py, run, &cancel)?;
    let table = result.map_err(to_py)?;
    let (rows, width) = (table.rows(), 1 + table.names.len());
    let values = PyArray1::from_vec(py, table.values).reshape([rows, width])?;
    let types = table.types.iter().map(|&t| column_type(t)).collect();
    Ok((
        table.names,
        types,
        values.into_any(),
        warnings,
        table.outcome.terminated_by,
    ))
}

/// Drops every system `simulate(cache=True)` kept loaded, and their unpacked files in the
/// temporary folder: the package calls it at interpreter exit, sweeps on each Dask worker
/// when it closes.
#[pyfunction]
fn clear_cache() {
    master::SystemCache::global().clear();
}

/// What the process's end must remove: [`clear_cache`], and the unpacked folders of FMUs
/// that returned fmi2Fatal (their libraries stay loaded; only a process about to end may
/// remove their files, as the CLI does before it exits). Registered with `atexit`, and
/// called by a sweep's worker plugin when its worker closes.
#[pyfunction]
fn at_exit() {
    master::SystemCache::global().clear();
    cosim_master::fmi2::instance::remove_folders_of_fatal_fmus();
}

/// The experiments' rayon runner (`runner::run_all`) on `runs` (each a list of
/// `component.variable=value`) of one scenario; returns its wall time in seconds. Only
/// for the benchmark that sets Dask sweeps against it (tools/bench_sweep.py).
#[pyfunction]
#[pyo3(signature = (path, runs, *, stop_time, step=0.01, threads=0))]
fn rayon_sweep(
    py: Python<'_>,
    path: PathBuf,
    runs: Vec<Vec<String>>,
    stop_time: f64,
    step: f64,
    threads: usize,
) -> PyResult<f64> {
    let specs: Vec<RunSpec> = runs
        .into_iter()
        .enumerate()
        .map(|(k, params)| RunSpec {
            label: format!("run {k}"),
            scenario: path.clone(),
            params,
            stop_time,
            step,
            events: None,
        })
        .collect();
    py.detach(move || {
        let started = std::time::Instant::now();
        runner::run_all(&specs, threads, "bench").map(|_| started.elapsed().as_secs_f64())
    })
    .map_err(to_py)
}

/// E6's run list: the runs of the first `plants` plants (all with `None`) of an
/// `e6_runs.csv`, each as what a sweep needs to run it exactly as the rayon runner does:
/// a dict of `run`, `route`, `label`, `scenario`, `parameters` (`{"component.variable":
/// text}`, converted by the master as the CLI's `--param` is), `stop_time`, `step`,
/// `columns` and `end_after` (`(column, seconds)`). `E6Run::spec` and `RunSpec::options`
/// make them; nothing here decides anything.
#[pyfunction]
#[pyo3(signature = (runs_csv, *, scenarios, step=0.01, plants=None))]
fn e6_specs<'py>(
    py: Python<'py>,
    runs_csv: PathBuf,
    scenarios: PathBuf,
    step: f64,
    plants: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let list = e6::first_plants(e6::read_runs(&runs_csv).map_err(to_py)?, plants);
    let config = experiments::Config {
        scenarios,
        results: PathBuf::new(),
        threads: 0,
        step,
        seed: 0,
        e6_plants: 0,
        e7_seeds: 0,
        overrides: Vec::new(),
    };
    list.iter()
        .map(|run| {
            let spec = run.spec(&config);
            let options = spec.options();
            let d = PyDict::new(py);
            d.set_item("run", run.run)?;
            d.set_item("route", run.route)?;
            d.set_item("label", &spec.label)?;
            d.set_item("scenario", &spec.scenario)?;
            let parameters = PyDict::new(py);
            for (name, value) in spec.parameters().map_err(to_py)? {
                parameters.set_item(name, value)?;
            }
            d.set_item("parameters", parameters)?;
            d.set_item("stop_time", options.stop_time)?;
            d.set_item("step", options.step_size)?;
            d.set_item("columns", options.columns)?;
            d.set_item(
                "end_after",
                options.end_after.map(|e| (e.column, e.seconds)),
            )?;
            Ok(d)
        })
        .collect()
}

/// One E6 run's figures (`e6::measure`) from its result, the structured array
/// `tunnel_cosim.simulate` returns with at least `time` and the experiments' columns:
/// `(finished, peak_deg, rms_cm, miss_cm)`, NaN where a figure is not the route's.
#[pyfunction]
fn e6_figures(route: &str, result: &Bound<'_, PyAny>) -> PyResult<(bool, f64, f64, f64)> {
    let column = |name: &str| -> PyResult<Vec<f64>> {
        // Booleans and Integers as the f64 values the master recorded them as.
        let values = result
            .get_item(name)?
            .call_method1("astype", ("float64",))?;
        let values: PyReadonlyArray1<'_, f64> = values.extract()?;
        Ok(values.as_array().to_vec())
    };
    let time = column("time")?;
    let columns = runner::COLUMNS
        .iter()
        .map(|c| Ok((c.to_string(), column(c)?)))
        .collect::<PyResult<Vec<_>>>()?;
    let trace = runner::Trace::new(format!("E6 {route} run"), time, columns).map_err(to_py)?;
    let f = e6::measure(route, &trace).map_err(to_py)?;
    Ok((f.finished, f.peak_deg, f.rms_cm, f.miss_cm))
}

/// What [`e6_report`] and [`e6_rayon`] return: the summary tables (`e6_tables`), the
/// number of plants, the unfinished runs per controller and the files written.
fn e6_outcome<'py>(
    py: Python<'py>,
    e: &e6::E6,
    files: Vec<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("summary", experiments::e6_tables(e))?;
    d.set_item("plants", e.plants)?;
    d.set_item("unfinished", e.unfinished.to_vec())?;
    d.set_item("files", files)?;
    Ok(d)
}

/// E6 from figures measured elsewhere: `figures` a list of `(run, finished, peak_deg,
/// rms_cm, miss_cm)`, one per run of the first `plants` plants of `runs_csv`, in any
/// order. Assembles them (`e6::assemble`: distributions, verdict), writes `e6_figures.csv`,
/// `e6_distributions.csv` and the box plots into `results` (`e6::write_figures`), and
/// returns the summary.
#[pyfunction]
#[pyo3(signature = (runs_csv, figures, results, *, plants=None))]
fn e6_report<'py>(
    py: Python<'py>,
    runs_csv: PathBuf,
    figures: Vec<(usize, bool, f64, f64, f64)>,
    results: PathBuf,
    plants: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let list = e6::first_plants(e6::read_runs(&runs_csv).map_err(to_py)?, plants);
    let mut by_run: std::collections::HashMap<usize, e6::RunFigures> =
        std::collections::HashMap::new();
    for (run, finished, peak_deg, rms_cm, miss_cm) in figures {
        if by_run
            .insert(
                run,
                e6::RunFigures {
                    finished,
                    peak_deg,
                    rms_cm,
                    miss_cm,
                },
            )
            .is_some()
        {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "figures of run {run} given twice"
            )));
        }
    }
    let measured = list
        .iter()
        .map(|r| {
            by_run.remove(&r.run).ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!("no figures of run {}", r.run))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    if let Some(run) = by_run.keys().min() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "figures of run {run}, which is not in the run list"
        )));
    }
    let e = e6::assemble(list, measured).map_err(to_py)?;
    std::fs::create_dir_all(&results).map_err(|e| {
        to_py(MasterError::File {
            path: results.clone(),
            reason: e,
        })
    })?;
    let files = e6::write_figures(&results, &e).map_err(to_py)?;
    e6_outcome(py, &e, files)
}

/// E6 on the built-in rayon runner, as `tunnel-cosim experiments` runs it (`e6::run_list`),
/// on the runs of the first `plants` plants of `runs_csv`; writes what [`e6_report`]
/// writes and returns the same summary.
#[pyfunction]
#[pyo3(signature = (runs_csv, results, *, scenarios, step=0.01, plants=None, threads=0))]
fn e6_rayon<'py>(
    py: Python<'py>,
    runs_csv: PathBuf,
    results: PathBuf,
    scenarios: PathBuf,
    step: f64,
    plants: Option<usize>,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let list = e6::first_plants(e6::read_runs(&runs_csv).map_err(to_py)?, plants);
    let config = experiments::Config {
        scenarios,
        results: results.clone(),
        threads,
        step,
        seed: 0,
        e6_plants: 0,
        e7_seeds: 0,
        overrides: Vec::new(),
    };
    let (e, files) = py
        .detach(move || -> Result<_, MasterError> {
            let e = e6::run_list(&config, list)?;
            std::fs::create_dir_all(&results).map_err(|reason| MasterError::File {
                path: results.clone(),
                reason,
            })?;
            let files = e6::write_figures(&results, &e)?;
            Ok((e, files))
        })
        .map_err(to_py)?;
    e6_outcome(py, &e, files)
}

/// Writes E6's run list as `tunnel-cosim experiments --seed SEED --plants PLANTS` would
/// (`e6::sample_plants`, `e6::runs`), with `best` (Kp, Ki, Kd) as the best fixed PID
/// instead of E3's grid search; returns the number of runs.
#[pyfunction]
#[pyo3(signature = (path, *, seed, plants, best))]
fn e6_new_runs(path: PathBuf, seed: i32, plants: usize, best: (f64, f64, f64)) -> PyResult<usize> {
    let config = experiments::Config {
        scenarios: PathBuf::new(),
        results: PathBuf::new(),
        threads: 0,
        step: 0.01,
        seed,
        e6_plants: plants,
        e7_seeds: 0,
        overrides: Vec::new(),
    };
    let (kp, ki, kd) = best;
    let list = e6::runs(
        &config,
        &e6::sample_plants(&config, plants),
        Controller::Fixed { kp, ki, kd },
    )
    .map_err(to_py)?;
    e6::write_runs(&path, &list).map_err(to_py)?;
    Ok(list.len())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("BrokenInput", py.get_type::<BrokenInput>())?;
    m.add("SimulationFailed", py.get_type::<SimulationFailed>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("Stopped", py.get_type::<Stopped>())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(clear_cache, m)?)?;
    m.add_function(wrap_pyfunction!(at_exit, m)?)?;
    m.add_function(wrap_pyfunction!(rayon_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(e6_specs, m)?)?;
    m.add_function(wrap_pyfunction!(e6_figures, m)?)?;
    m.add_function(wrap_pyfunction!(e6_report, m)?)?;
    m.add_function(wrap_pyfunction!(e6_rayon, m)?)?;
    m.add_function(wrap_pyfunction!(e6_new_runs, m)?)?;
    m.add("E6_PLANTS", e6::E6_PLANTS)?;
    Ok(())
}
