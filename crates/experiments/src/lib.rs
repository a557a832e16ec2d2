//! paper-experiments: the paper's system and its experiments, on top of the generic
//! master (`cosim-master`), which knows nothing of them. A user who wants only to run
//! FMUs takes the master; this crate is what reproduces the paper.
//!
//! The paper's experiments E1-E5 (its §3; docs/MODEL.md §7) and our E6 and E7, through our master on the shipped SSP
//! scenarios: every figure in `results/` comes from simulations run here, with the
//! metrics of [`crate::metrics`]. Beside them: [`paper_system`] (the four FMUs wired by
//! hand through the FMI layer, for the closed-loop tests) and [`direct`] (the same models
//! called in-process, the baseline of the FMI-overhead benchmark).
//!
//! Readings the paper leaves open, and ours:
//! - **E1** (Table 2): the FNN-PID with base gain K̃ swept over 0.05…0.95, one gain at
//!   a time (the others at 0.25 / 0.65 / 0.55), on the straight and the curve route,
//!   single scene under continuous interference (without interference every value tracks
//!   to a fraction of a millimetre and the sweep says nothing). The signed tracking error
//!   is the true cross-track error (the robot's pose against the route,
//!   [`metrics::true_cross_track`], not the controller's estimate from the noisy measured
//!   pose) of largest magnitude while driving after 5 s, with its sign (positive: left of
//!   the route). Best value per gain: the smallest |straight| + |curve|.
//! - **E2** (Table 3): straight routes of 15…150 m in both scenes, each run without,
//!   with intermittent and with continuous interference (same seed); Δθ is the signed
//!   steering-angle error `heading_error`, sampled once a second from the start until
//!   the shortest of the three runs reaches the end of the route (eq. 22 in [`crate::metrics::robustness_margin`]). The
//!   complex scene is the terrain's (cross-roads, slopes, higher slip, ICR expansion);
//!   curvature is E4's and E5's.
//! - **E3** (Fig. 6): 150 m straight from 30 cm / 0.2 rad off the route; FNN-PID, the
//!   fixed PID at the base gains, at the FNN's averaged gains and the best of a grid, at
//!   two declared terrain amplitudes; the deviation is the true steering error after 25 s
//!   while driving (module docs of `e3.rs` and `baselines.rs`).
//! - **E4** (Fig. 7): the curve scenario (a quarter arc of the controller's default
//!   `arc_radius`, 5 m, between two 5 m straights) in the complex scene with intermittent
//!   bursts; bias is the mean signed true cross-track error, curvature the arc's largest
//!   error.
//! - **E5** (Table 4): the keypoints scenario; the deviation is at the closest approach
//!   to each key position, with the controller as shipped (homing on each stop), with the
//!   fixed PID, and with homing off (`stop_tolerance` 1000 m: where line-following alone
//!   leaves the robot).
//! - **E6** (ours, issue 12): a robustness Monte Carlo over sampled plants with the
//!   sensors on, module doc of `e6.rs`.
//! - **E7** (ours, issue 22): the plant changes during the run (a weaker drive, a wet
//!   section, a payload, a heading bias), through the master's scenarios; figures in the
//!   window after each change, module doc of `e7.rs`.

pub mod baselines;
pub mod compare;
pub mod direct;
pub mod e3;
pub mod e6;
pub mod e7;
pub mod metrics;
mod paper;
pub mod paper_system;
pub mod plots;
mod report;
pub mod runner;

use std::path::{Path, PathBuf};

use crate::metrics::{KeyPositionDeviation, Series};
use cosim_master::Error;
pub use e3::SteeringDeviation;
pub use report::e6_tables;
use robot_models::guidance::Route;
pub use runner::{run_all, run_one, run_one_recording, RunSpec, Trace};

#[derive(Clone, Debug)]
pub struct Config {
    /// Folder with `straight.ssp`, `curve.ssp`, `keypoints.ssp`.
    pub scenarios: PathBuf,
    pub results: PathBuf,
    /// 0: every core.
    pub threads: usize,
    pub step: f64,
    pub seed: i32,
    /// E6's number of sampled plants ([`e6::E6_PLANTS`] for the report).
    pub e6_plants: usize,
    /// E7's seeds per route and change ([`e7::E7_SEEDS`] for the report).
    pub e7_seeds: usize,
    /// `component.variable=value` set in every run after the run's own (a variant of the
    /// whole study, such as `sensors.latency=0`); empty for the shipped systems.
    pub overrides: Vec<String>,
}

impl Config {
    /// A run's own parameters followed by [`Config::overrides`].
    pub fn with_overrides(&self, mut params: Vec<String>) -> Vec<String> {
        params.extend(self.overrides.iter().cloned());
        params
    }
}

/// E1: one gain's sweep on one route.
#[derive(Clone, Debug)]
pub struct GainSweep {
    pub values: Vec<f64>,
    /// [value][straight Kp, Ki, Kd, curve Kp, Ki, Kd] signed error [cm].
    pub errors: Vec<[f64; 6]>,
    pub best: (f64, f64, f64),
    /// Per gain, how much worse the runner-up value scores than the best [cm].
    pub best_margin: [f64; 3],
    /// The same error at the base gains with the guidance look-ahead changed:
    /// (look-ahead [m], straight, curve [cm]), to show what sets the error.
    pub lookahead: Vec<(f64, f64, f64)>,
}

#[derive(Clone, Debug)]
pub struct Results {
    pub e1: GainSweep,
    pub e2: Vec<E2Row>,
    pub e2_worst: E2Worst,
    /// Per amplitude and case: peak, 95 % band, RMS [°] of each controller.
    pub e3: Vec<SteeringDeviation>,
    /// The best fixed PID of the grid, per amplitude.
    pub e3_tunings: Vec<baselines::Tuning>,
    pub e6: e6::E6,
    pub e7: e7::E7,
    pub e4: Trajectory,
    /// FNN-PID as shipped (homing on each key position).
    pub e5: Vec<KeyPositionDeviation>,
    pub e5_fixed: Vec<KeyPositionDeviation>,
    /// FNN-PID without homing (`stop_tolerance` 1000 m): where line-following alone ends.
    pub e5_line: Vec<KeyPositionDeviation>,
    pub files: Vec<PathBuf>,
}

/// E4's figures of the trajectory against the ideal route [cm], while driving.
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub rms: f64,
    pub max: f64,
    /// Mean signed cross-track error: a bias to one side.
    pub mean: f64,
    /// Largest |error| where the route is the arc (the curvature).
    pub max_on_arc: f64,
    pub arc_radius: f64,
    pub finished: bool,
}

/// E3's settling time from its 30 cm / 0.2 rad start offset [s].
pub const SETTLED_AFTER: f64 = 25.0;
const SWEEP: [f64; 10] = [0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95];
const GAINS: [&str; 3] = ["kp0", "ki0", "kd0"];
/// Look-aheads [m] around the default 0.6 m for E1's check of what sets the error.
const LOOKAHEAD_CHECK: [f64; 2] = [0.3, 1.2];

fn spec(
    config: &Config,
    label: String,
    scenario: &str,
    params: Vec<String>,
    stop_time: f64,
) -> RunSpec {
    RunSpec {
        label,
        scenario: config.scenarios.join(format!("{scenario}.ssp")),
        params: config.with_overrides(params),
        stop_time,
        step: config.step,
        events: None,
    }
}

/// The terrain's and the sensors' seed of a run.
fn seed(config: &Config) -> String {
    format!("terrain.seed={}", config.seed)
}

fn sensors_seed(config: &Config) -> String {
    format!("sensors.seed={}", config.seed)
}

/// The signed true cross-track error of largest magnitude while driving after 5 s [cm].
fn signed_tracking_error(t: &Trace, route: &Route) -> f64 {
    let (x, y) = (t.column("robot.x"), t.column("robot.y"));
    t.driving_after(5.0)
        .iter()
        .map(|&k| metrics::true_cross_track(route, x[k], y[k]))
        .fold(
            0.0,
            |worst: f64, v| if v.abs() > worst.abs() { v } else { worst },
        )
        * 100.0
}

/// The ideal routes of the straight and the curve scenario (the controller's defaults,
/// which the scenarios do not override).
fn ideal_routes() -> Result<[Route; 2], Error> {
    let d = crate::paper_system::controller_default;
    Ok([
        Route::straight(d("straight_length")?).map_err(Error::Invalid)?,
        Route::curve(d("arc_radius")?).map_err(Error::Invalid)?,
    ])
}

/// Public for the sweep-scaling benchmark (benches/cosim), which times E1 and E2 alone.
/// E1's runs: the three sweeps on both routes, then the look-ahead check.
pub fn e1_specs(config: &Config) -> Vec<RunSpec> {
    let mut specs = Vec::new();
    for route in ["straight", "curve"] {
        for gain in GAINS {
            for value in SWEEP {
                let params = vec![
                    format!("controller.{gain}={value}"),
                    "terrain.interference=continuous".into(),
                    "terrain.scene=single".into(),
                    seed(config),
                    sensors_seed(config),
                ];
                specs.push(spec(
                    config,
                    format!("E1 {route} {gain}={value}"),
                    route,
                    params,
                    150.0,
                ));
            }
        }
    }
    for lookahead in LOOKAHEAD_CHECK {
        for route in ["straight", "curve"] {
            let params = vec![
                format!("controller.lookahead={lookahead}"),
                "terrain.interference=continuous".into(),
                "terrain.scene=single".into(),
                seed(config),
                sensors_seed(config),
            ];
            specs.push(spec(
                config,
                format!("E1 {route} lookahead={lookahead}"),
                route,
                params,
                150.0,
            ));
        }
    }
    specs
}

pub fn e1(config: &Config) -> Result<GainSweep, Error> {
    let specs = e1_specs(config);
    let traces = run_all(&specs, config.threads, "E1")?;
    let (sweep, checks) = traces.split_at(60);
    if let Some(t) = checks.iter().find(|t| !t.finished()) {
        return Err(Error::Invalid(format!("{} did not finish", t.label)));
    }
    let routes = ideal_routes()?;
    let lookahead = LOOKAHEAD_CHECK
        .iter()
        .zip(checks.chunks(2))
        .map(|(&l, pair)| {
            (
                l,
                signed_tracking_error(&pair[0], &routes[0]),
                signed_tracking_error(&pair[1], &routes[1]),
            )
        })
        .collect();
    let mut errors = vec![[0.0; 6]; SWEEP.len()];
    for (i, t) in sweep.iter().enumerate() {
        let (route, rest) = (i / 30, i % 30);
        let (gain, value) = (rest / 10, rest % 10);
        if !t.finished() {
            return Err(Error::Invalid(format!("{} did not finish", t.label)));
        }
        errors[value][route * 3 + gain] = signed_tracking_error(t, &routes[route]);
    }
    let (best, best_margin) = paper_rule(&errors);
    Ok(GainSweep {
        values: SWEEP.to_vec(),
        best: (SWEEP[best[0]], SWEEP[best[1]], SWEEP[best[2]]),
        best_margin,
        errors,
        lookahead,
    })
}

/// Table 2's selection: per gain, the value with the smallest |straight| + |curve| error,
/// and how much worse the runner-up scores. `errors[value]` = straight Kp, Ki, Kd, curve
/// Kp, Ki, Kd.
pub fn paper_rule(errors: &[[f64; 6]]) -> ([usize; 3], [f64; 3]) {
    let mut best = [0; 3];
    let mut margin = [0.0; 3];
    for g in 0..3 {
        let mut scores: Vec<(f64, usize)> = errors
            .iter()
            .enumerate()
            .map(|(v, e)| (e[g].abs() + e[3 + g].abs(), v))
            .collect();
        scores.sort_by(|a, b| a.0.total_cmp(&b.0));
        best[g] = scores[0].1;
        margin[g] = scores.get(1).map_or(0.0, |s| s.0 - scores[0].0);
    }
    (best, margin)
}

/// Δθ(t) of eq. 22 over the inspection: from the start to the end of the route.
fn heading_series(t: &Trace) -> (Vec<f64>, Vec<f64>) {
    let end = t.route_end() + 1;
    (
        t.time[..end].to_vec(),
        t.column("controller.heading_error")[..end].to_vec(),
    )
}

/// E2's table: per distance, the margin of the reported seed and the range over
/// [`E2_SEEDS`] seeds, single then complex [°].
#[derive(Clone, Debug)]
pub struct E2Row {
    pub distance: f64,
    pub single: f64,
    pub complex: f64,
    pub single_range: (f64, f64),
    pub complex_range: (f64, f64),
}

/// The worst cell of the reported seed: (distance, scene, per interference (name, Σ [°],
/// mean [°], RMS [°], T [s])).
pub type E2Worst = (f64, &'static str, Vec<(&'static str, f64, f64, f64, usize)>);

/// Seeds per E2 cell: a margin on the bar from one seed says little.
pub const E2_SEEDS: i32 = 3;

/// Public for the sweep-scaling benchmark, as [`e1`].
/// E2's inspection distances [m].
const E2_DISTANCES: [f64; 10] = [
    15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 105.0, 120.0, 135.0, 150.0,
];

/// E2's runs: per seed, distance and scene, the three interference conditions.
pub fn e2_specs(config: &Config) -> Vec<RunSpec> {
    let distances = E2_DISTANCES;
    let mut specs = Vec::new();
    for k in 0..E2_SEEDS {
        for &d in &distances {
            for scene in ["single", "complex"] {
                for interference in ["none", "intermittent", "continuous"] {
                    let params = vec![
                        format!("controller.straight_length={d}"),
                        format!("terrain.scene={scene}"),
                        format!("terrain.interference={interference}"),
                        format!("terrain.seed={}", config.seed + k),
                        format!("sensors.seed={}", config.seed + k),
                    ];
                    specs.push(spec(
                        config,
                        format!("E2 {d} m {scene} {interference} seed {}", config.seed + k),
                        "straight",
                        params,
                        d / 0.5 + 60.0,
                    ));
                }
            }
        }
    }
    specs
}

pub fn e2(config: &Config) -> Result<(Vec<E2Row>, E2Worst), Error> {
    let distances = E2_DISTANCES;
    let specs = e2_specs(config);
    let traces = run_all(&specs, config.threads, "E2")?;
    if let Some(t) = traces.iter().find(|t| !t.finished()) {
        return Err(Error::Invalid(format!("{} did not finish", t.label)));
    }
    // margins[seed][distance][scene]
    let mut margins = vec![vec![[0.0; 2]; distances.len()]; E2_SEEDS as usize];
    let mut worst: (f64, E2Worst) = (0.0, (0.0, "single", Vec::new()));
    for (n, runs) in traces.chunks(3).enumerate() {
        let (k, i, scene) = (n / (2 * distances.len()), (n / 2) % distances.len(), n % 2);
        let series: Vec<(Vec<f64>, Vec<f64>)> = runs.iter().map(heading_series).collect();
        let s = |j: usize| Series::new(&series[j].0, &series[j].1);
        let margin = metrics::robustness_margin(s(0), s(1), s(2));
        margins[k][i][scene] = margin;
        if k == 0 && margin > worst.0 {
            let seconds = (0..3).map(|j| s(j).whole_seconds()).min().unwrap_or(0);
            let stats = ["none", "intermittent", "continuous"]
                .iter()
                .enumerate()
                .map(|(j, name)| {
                    let deg: Vec<f64> = series[j].1.iter().map(|v| v.to_degrees()).collect();
                    let mean = deg.iter().sum::<f64>() / deg.len().max(1) as f64;
                    let sum = s(j)
                        .each_second(seconds)
                        .iter()
                        .map(|v| v.to_degrees())
                        .sum::<f64>();
                    (
                        *name,
                        sum,
                        mean,
                        metrics::peak_and_rms(deg.iter().copied()).1,
                        seconds,
                    )
                })
                .collect();
            worst = (margin, (distances[i], ["single", "complex"][scene], stats));
        }
    }
    let range = |i: usize, scene: usize| {
        let v = margins.iter().map(|m| m[i][scene]);
        (
            v.clone().fold(f64::INFINITY, f64::min),
            v.fold(0.0, f64::max),
        )
    };
    let rows = distances
        .iter()
        .enumerate()
        .map(|(i, &distance)| E2Row {
            distance,
            single: margins[0][i][0],
            complex: margins[0][i][1],
            single_range: range(i, 0),
            complex_range: range(i, 1),
        })
        .collect();
    Ok((rows, worst.1))
}

/// Seeds per E3 case: one run proves nothing about a ratio of two peaks.
pub const E3_SEEDS: i32 = 5;

/// E4's figures; the arc is where the robot's progress lies between the lead-in and the
/// lead-out straights of the curve route.
fn trajectory_figures(t: &Trace, route: &Route, arc_radius: f64) -> Trajectory {
    let (x, y, progress) = (
        t.column("robot.x"),
        t.column("robot.y"),
        t.column("controller.progress"),
    );
    let ct: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(&x, &y)| metrics::true_cross_track(route, x, y))
        .collect();
    let kept = t.driving_after(0.0);
    let (max, rms) = metrics::peak_and_rms(kept.iter().map(|&k| ct[k] * 100.0));
    let mean = kept.iter().map(|&k| ct[k] * 100.0).sum::<f64>() / kept.len().max(1) as f64;
    let (length, lead) = (route.length(), route.cumulative[1]);
    let on_arc = |k: usize| (lead..=length - lead).contains(&(progress[k] * length));
    let max_on_arc = kept
        .iter()
        .filter(|&&k| on_arc(k))
        .map(|&k| (ct[k] * 100.0).abs())
        .fold(0.0, f64::max);
    Trajectory {
        rms,
        max,
        mean,
        max_on_arc,
        arc_radius,
        finished: t.finished(),
    }
}

pub(crate) fn key_positions(t: &Trace) -> Vec<KeyPositionDeviation> {
    let (x, y) = (t.column("robot.x"), t.column("robot.y"));
    paper::TABLE4
        .iter()
        .filter_map(|&(key, _)| metrics::key_position_deviation(&t.time, x, y, key))
        .collect()
}

fn write_csv(path: &Path, header: &[&str], rows: &[Vec<String>]) -> Result<PathBuf, Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| Error::Io(std::io::Error::other(e.to_string()));
    w.write_record(header).map_err(io)?;
    for r in rows {
        w.write_record(r).map_err(io)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::Io(std::io::Error::other(e.to_string())))?;
    write_file(path, &bytes)
}

/// Writes `path` beside its name and renames it into place: never a partial file.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<PathBuf, Error> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let file = tempfile::NamedTempFile::new_in(dir)?;
    std::fs::write(file.path(), bytes)?;
    file.persist(path).map_err(|e| Error::Io(e.error))?;
    Ok(path.to_owned())
}

fn f(x: f64) -> String {
    format!("{x:.4}")
}

/// Runs E1-E7 and writes their CSVs, plots and `REPORT.md` into `config.results`.
pub fn run(config: &Config) -> Result<Results, Error> {
    let mut results = study(config)?;
    let report = report::write(&config.results.join("REPORT.md"), config, &results, None)?;
    results.files.push(report);
    Ok(results)
}

/// [`run`], then the whole study again with `overrides` set in every run as well
/// ([`compare::variant_folder`] gets its files and REPORT.md); the first REPORT.md has a
/// section comparing the two. Both results, as shipped first.
pub fn run_with_variant(
    config: &Config,
    overrides: &[String],
) -> Result<(Results, Results), Error> {
    let mut shipped = study(config)?;
    let folder = compare::variant_folder(config, overrides);
    let variant_config = Config {
        results: folder.clone(),
        overrides: config.with_overrides(overrides.to_vec()),
        ..config.clone()
    };
    let variant = run(&variant_config)?;
    let shown = folder.strip_prefix(&config.results).unwrap_or(&folder);
    let section = compare::section(overrides, &shown.display().to_string(), &shipped, &variant);
    let report = report::write(
        &config.results.join("REPORT.md"),
        config,
        &shipped,
        Some(&section),
    )?;
    shipped.files.push(report);
    Ok((shipped, variant))
}

/// Every experiment of the study: its CSVs and plots written, the report not yet.
fn study(config: &Config) -> Result<Results, Error> {
    std::fs::create_dir_all(&config.results)?;
    let out = |name: &str| config.results.join(name);
    let mut files = Vec::new();

    let e1 = e1(config)?;
    let rows: Vec<Vec<String>> = e1
        .values
        .iter()
        .zip(&e1.errors)
        .map(|(v, e)| {
            std::iter::once(f(*v))
                .chain(e.iter().map(|x| f(*x)))
                .collect()
        })
        .collect();
    files.push(write_csv(
        &out("e1_gain_sweep.csv"),
        &[
            "value",
            "straight_kp_cm",
            "straight_ki_cm",
            "straight_kd_cm",
            "curve_kp_cm",
            "curve_ki_cm",
            "curve_kd_cm",
        ],
        &rows,
    )?);

    let (e2, e2_worst) = e2(config)?;
    let rows: Vec<Vec<String>> = e2
        .iter()
        .map(|r| {
            vec![
                f(r.distance),
                f(r.single),
                f(r.complex),
                f(r.single_range.0),
                f(r.single_range.1),
                f(r.complex_range.0),
                f(r.complex_range.1),
            ]
        })
        .collect();
    files.push(write_csv(
        &out("e2_robustness_margin.csv"),
        &[
            "distance_m",
            "single_deg",
            "complex_deg",
            "single_min_over_seeds",
            "single_max_over_seeds",
            "complex_min_over_seeds",
            "complex_max_over_seeds",
        ],
        &rows,
    )?);

    let e3 = e3::run(config)?;
    let rows: Vec<Vec<String>> = e3
        .rows
        .iter()
        .flat_map(|d| {
            [
                ("fnn_pid", d.fnn),
                ("fixed_pid_base_gains", d.fixed),
                ("fixed_pid_fnn_average_gains", d.average),
                ("fixed_pid_best_of_grid", d.best),
            ]
            .map(|(c, v)| {
                vec![
                    f(d.amplitude),
                    d.interference.to_string(),
                    d.scene.to_string(),
                    c.to_string(),
                    f(v[0]),
                    f(v[1]),
                    f(v[2]),
                ]
            })
        })
        .collect();
    files.push(write_csv(
        &out("e3_steering_deviation.csv"),
        &[
            "amplitude",
            "interference",
            "scene",
            "controller",
            "peak_deg",
            "band95_deg",
            "rms_deg",
        ],
        &rows,
    )?);
    files.extend(plots::steering_deviation(
        &out("fig6_steering_deviation"),
        &e3.plot_fnn,
        &e3.plot_fixed,
        SETTLED_AFTER,
    )?);
    files.extend(plots::kd_correction(
        &out("fig4_kd_correction"),
        &e3.plot_fnn,
    )?);

    let best_nominal = e3
        .tunings
        .first()
        .map(|t| t.best)
        .ok_or_else(|| Error::Invalid("no E3 tuning".into()))?;
    let e6 = e6::run(config, best_nominal)?;
    files.extend(e6::write(config, &e6)?);
    let e7 = e7::run(config, best_nominal)?;
    files.extend(e7::write(config, &e7)?);

    let e45 = run_all(
        &[
            spec(
                config,
                "E4 curve complex intermittent".into(),
                "curve",
                vec![seed(config), sensors_seed(config)],
                150.0,
            ),
            spec(
                config,
                "E5 keypoints fnn".into(),
                "keypoints",
                vec![seed(config), sensors_seed(config)],
                900.0,
            ),
            spec(
                config,
                "E5 keypoints fixed".into(),
                "keypoints",
                vec![
                    seed(config),
                    sensors_seed(config),
                    "controller.fnn_enabled=false".into(),
                ],
                900.0,
            ),
            spec(
                config,
                "E5 keypoints fnn, no homing".into(),
                "keypoints",
                vec![
                    seed(config),
                    sensors_seed(config),
                    "controller.stop_tolerance=1000".into(),
                ],
                900.0,
            ),
        ],
        config.threads,
        "E4E5",
    )?;
    let curve = &e45[0];
    let arc_radius = crate::paper_system::controller_default("arc_radius")?;
    let ideal = Route::curve(arc_radius).map_err(Error::Invalid)?;
    let e4 = trajectory_figures(curve, &ideal, arc_radius);
    files.push(write_csv(
        &out("e4_complex_trajectory.csv"),
        &[
            "rms_cross_track_cm",
            "max_cross_track_cm",
            "mean_cross_track_cm",
            "max_on_arc_cm",
            "arc_radius_m",
            "finished",
        ],
        &[vec![
            f(e4.rms),
            f(e4.max),
            f(e4.mean),
            f(e4.max_on_arc),
            f(e4.arc_radius),
            e4.finished.to_string(),
        ]],
    )?);
    files.extend(plots::trajectory(
        &out("fig7_complex_trajectory"),
        "E4 (Fig. 7): curve route, complex scene, intermittent interference",
        &ideal.points,
        curve,
        &[],
    )?);

    let (e5, e5_fixed, e5_line) = (
        key_positions(&e45[1]),
        key_positions(&e45[2]),
        key_positions(&e45[3]),
    );
    let rows: Vec<Vec<String>> = (0..e5.len())
        .map(|k| {
            let (d, x, l, paper) = (&e5[k], &e5_fixed[k], &e5_line[k], paper::TABLE4[k].1);
            vec![
                (k + 1).to_string(),
                f(d.key.0),
                f(d.key.1),
                f(d.closest.0),
                f(d.closest.1),
                f(d.dx * 100.0),
                f(d.dy * 100.0),
                f(d.distance * 100.0),
                f(x.distance * 100.0),
                f(l.dx * 100.0),
                f(l.dy * 100.0),
                f(l.distance * 100.0),
                f(paper.0),
                f(paper.1),
            ]
        })
        .collect();
    files.push(write_csv(
        &out("e5_key_positions.csv"),
        &[
            "key",
            "key_x_m",
            "key_y_m",
            "x_m",
            "y_m",
            "dx_cm",
            "dy_cm",
            "distance_cm",
            "fixed_pid_distance_cm",
            "no_homing_dx_cm",
            "no_homing_dy_cm",
            "no_homing_distance_cm",
            "paper_x_m",
            "paper_y_m",
        ],
        &rows,
    )?);
    let keys: Vec<(f64, f64)> = paper::TABLE4.iter().map(|k| k.0).collect();
    files.extend(plots::trajectory(
        &out("table4_key_positions"),
        "E5 (Table 4): keypoints route, complex scene, continuous interference",
        &keys,
        &e45[1],
        &keys,
    )?);

    Ok(Results {
        e1,
        e2,
        e2_worst,
        e3: e3.rows,
        e3_tunings: e3.tunings,
        e6,
        e7,
        e4,
        e5,
        e5_fixed,
        e5_line,
        files,
    })
}
