//! E7 (ours, issue 22): does self-tuning help when the plant changes during a run? The
//! paper claims robustness through online tuning, and E6 held every plant fixed for its
//! whole run; an online tuner could beat every fixed tuning only on a plant that changes
//! while it runs. E7 changes it mid-run with the master's scenarios
//! ([`cosim_master::master::scenario`]).
//!
//! * Changes, each one scenario event (or two) at [`change_at`] of the route:
//!   `left_drive_loss` (the left drive keeps 70 % of its gain, `robot.drive_gain_left`
//!   0.7), `wet_section` (both tracks' slip doubled for 40 s, about 20 m at the 0.5 m/s
//!   cruise speed, `robot.slip_scale_left/right` 2), `payload` (the motor time constant
//!   tripled, 0.1 → 0.3 s) and `heading_bias` (a 1° step bias on the heading the
//!   sensors measure: a bias on `sensors.theta`, the true heading they read).
//! * Routes: the 60 m straight from 30 cm / 0.2 rad off the route (E3's start),
//!   continuous interference, single scene, the change at 30 s (after E3's 25 s of
//!   settling); the keypoints route by line-following alone (`stop_tolerance` 1000 m, as
//!   E6 runs it), continuous interference, complex scene, the change at 60 s. Terrain and
//!   sensor seeds `seed + 200 + k`, `k <` [`Config::e7_seeds`] ([`E7_SEEDS`] in the
//!   report), the same for every controller.
//! * Controllers: FNN-PID, the fixed PID at the base gains, the best fixed PID tuned on
//!   the nominal plant (E3's grid winner at the shipped amplitude), and the fixed PID at
//!   the FNN's average gains of the same route, change and seed (E3's way: the FNN-PID
//!   run first, its gains averaged while driving).
//! * Figures in the window of [`WINDOW`] s after the change, while driving (|v| > 0.2
//!   m/s, as E3): peak and RMS of the true steering deviation [°] and of the true
//!   cross-track error [cm]; on the keypoints route the largest miss [cm] of the key
//!   positions passed after the change. Every changed run has an unchanged twin (same
//!   route, seed and controller, so identical up to the change): the change's effect is
//!   the difference of their cross-track errors, and its peak in the window a figure;
//!   the recovery time [s] is the last time in the window the effect exceeds a fifth of
//!   that peak ([`WINDOW`] when it still does at the window's end, 0 when the peak is
//!   below 1 mm).
//! * Verdict paired by seed (same route, change, seed, so the same terrain and sensor
//!   noise), as E6 pairs by plant: per figure the median of FNN-PID ÷ each fixed PID and
//!   the runs where FNN-PID is worse, or better, by more than 10 %; the report's verdict
//!   is on the change's peak effect.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cosim_master::master::scenario::{Action, Event, Scenario};
use cosim_master::ssp::ParameterValue;
use cosim_master::Error;
use robot_models::guidance::{wrap_angle, Route};

use super::baselines::{average_gains, straight_run, Controller};
use super::runner::run_all_indexed;
use super::{key_positions, metrics, plots, write_csv, Config, RunSpec, Trace};

/// Seeds per route and change in the report ([`Config::e7_seeds`]).
pub const E7_SEEDS: usize = 10;
/// The window after a change that is measured [s].
pub const WINDOW: f64 = 40.0;
/// The window before it that sets the run's own level of error [s].
pub const BEFORE: f64 = 10.0;
const STRAIGHT_LENGTH: f64 = 60.0;
pub const ROUTES: [&str; 2] = ["straight", "keypoints"];
pub const CHANGES: [&str; 4] = ["left_drive_loss", "wet_section", "payload", "heading_bias"];
pub const CONTROLLERS: [&str; 4] = [
    "fnn_pid",
    "fixed_pid_base_gains",
    "fixed_pid_best_nominal",
    "fixed_pid_fnn_average_gains",
];
/// The keypoints route's waypoints, as the controller FMU ships them.
const KEYPOINTS_CSV: &str =
    include_str!("../../../fmu-model/models/resources/FnnPidController/keypoints.csv");

/// When the change comes on `route` [s].
pub fn change_at(route: &str) -> f64 {
    if route == "straight" {
        30.0
    } else {
        60.0
    }
}

/// What each change is, for the report.
pub fn describe(change: &str) -> &'static str {
    match change {
        "left_drive_loss" => "the left drive keeps 70 % of its gain",
        "wet_section" => "both tracks' slip doubled for 40 s (about 20 m)",
        "payload" => "the motor time constant tripled (0.1 → 0.3 s)",
        _ => "a 1° bias on the measured heading",
    }
}

/// The scenario of one change on one route.
pub fn scenario(change: &str, route: &str) -> Scenario {
    let at = change_at(route);
    let set = |component: &str, variable: &str, value: f64, duration: Option<f64>| Event {
        time: at,
        component: component.into(),
        variable: variable.into(),
        action: Action::Override(ParameterValue::Real(value)),
        duration,
    };
    let events = match change {
        "left_drive_loss" => vec![set("robot", "drive_gain_left", 0.7, None)],
        "wet_section" => vec![
            set("robot", "slip_scale_left", 2.0, Some(40.0)),
            set("robot", "slip_scale_right", 2.0, Some(40.0)),
        ],
        "payload" => vec![set("robot", "motor_time_constant", 0.3, None)],
        _ => vec![Event {
            time: at,
            component: "sensors".into(),
            variable: "theta".into(),
            action: Action::Bias(1f64.to_radians()),
            duration: None,
        }],
    };
    Scenario {
        file: PathBuf::from(format!("E7 {change} on {route}")),
        description: Some(describe(change).into()),
        events,
        end: None,
    }
}

/// One run of E7: a change on a route, or the unchanged twin of the same route, seed and
/// controller (`change` "nominal").
#[derive(Clone, Debug)]
pub struct E7Run {
    pub route: &'static str,
    pub change: &'static str,
    pub seed: i32,
    /// Index into [`CONTROLLERS`].
    pub controller: usize,
    /// The fixed PID at the FNN's average gains: the change of the FNN-PID run they are
    /// from (the same for its unchanged twin).
    pub gains_of: Option<&'static str>,
}

impl E7Run {
    fn spec(&self, config: &Config, controller: Controller) -> RunSpec {
        let label = format!(
            "E7 {} {} seed {} {}",
            self.route, self.change, self.seed, CONTROLLERS[self.controller]
        );
        let mut spec = match self.route {
            "straight" => straight_run(
                config,
                label,
                STRAIGHT_LENGTH,
                controller,
                "continuous",
                "single",
                self.seed,
                1.0,
            ),
            _ => {
                let mut params = controller.params();
                params.extend([
                    "controller.stop_tolerance=1000".to_string(),
                    "terrain.interference=continuous".into(),
                    "terrain.scene=complex".into(),
                    format!("terrain.seed={}", self.seed),
                    format!("sensors.seed={}", self.seed),
                ]);
                RunSpec {
                    label,
                    scenario: config.scenarios.join("keypoints.ssp"),
                    params: config.with_overrides(params),
                    stop_time: 900.0,
                    step: config.step,
                    events: None,
                }
            }
        };
        if self.change != NOMINAL {
            spec.events = Some(Arc::new(scenario(self.change, self.route)));
        }
        spec
    }

    /// Whether `other` is this changed run's unchanged twin.
    fn twin(&self, other: &E7Run) -> bool {
        other.change == NOMINAL
            && (other.route, other.seed, other.controller)
                == (self.route, self.seed, self.controller)
            && (self.controller != 3 || other.gains_of == Some(self.change))
    }
}

/// The change of an unchanged twin.
pub const NOMINAL: &str = "nominal";

/// One run's figures in the window after its change (NaN where not the route's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowFigures {
    pub finished: bool,
    pub peak_deg: f64,
    pub rms_deg: f64,
    pub peak_cm: f64,
    pub rms_cm: f64,
    /// Largest |cross-track error − the unchanged twin's| in the window [cm].
    pub effect_cm: f64,
    pub recovery_s: f64,
    pub miss_cm: f64,
}

pub const FIGURES: [(&str, &str); 7] = [
    ("peak steering deviation", "°"),
    ("RMS steering deviation", "°"),
    ("peak cross-track error", "cm"),
    ("RMS cross-track error", "cm"),
    ("peak effect of the change on the cross-track error", "cm"),
    ("recovery time", "s"),
    ("largest key miss after the change", "cm"),
];

impl WindowFigures {
    pub fn values(&self) -> [f64; 7] {
        [
            self.peak_deg,
            self.rms_deg,
            self.peak_cm,
            self.rms_cm,
            self.effect_cm,
            self.recovery_s,
            self.miss_cm,
        ]
    }
}

fn route_of(route: &str) -> Result<Route, Error> {
    match route {
        "straight" => Route::straight(STRAIGHT_LENGTH),
        _ => Route::parse_csv(KEYPOINTS_CSV),
    }
    .map_err(Error::Invalid)
}

/// What one run leaves: its figures in the window (the effect and the recovery come
/// from its twin), the FNN's average gains (FNN-PID runs) and its true cross-track error
/// [cm] from [`BEFORE`] s before the change to [`WINDOW`] s after, one value a step.
#[derive(Clone, Debug)]
pub struct Measured {
    pub figures: WindowFigures,
    /// The run's gains averaged while driving (used of FNN-PID runs).
    pub average: Controller,
    pub around: Vec<f64>,
}

/// The figures of one run of `route` in the window after its change, and its error
/// around the change.
pub fn measure(route: &str, t: &Trace) -> Result<Measured, Error> {
    let at = change_at(route);
    let path = route_of(route)?;
    let (x, y) = (t.column("robot.x"), t.column("robot.y"));
    let cte = |k: usize| metrics::true_cross_track(&path, x[k], y[k]) * 100.0;
    let (reference, theta) = (t.column("controller.theta_ref"), t.column("robot.theta"));
    let window: Vec<usize> = t
        .driving_after(at)
        .into_iter()
        .filter(|&k| t.time[k] < at + WINDOW)
        .collect();
    let (peak_deg, rms_deg) = metrics::peak_and_rms(
        window
            .iter()
            .map(|&k| wrap_angle(reference[k] - theta[k]).to_degrees()),
    );
    let (peak_cm, rms_cm) = metrics::peak_and_rms(window.iter().map(|&k| cte(k)));
    let miss_cm = if route == "keypoints" {
        key_positions(t)
            .iter()
            .filter(|d| d.time >= at)
            .map(|d| d.distance * 100.0)
            .fold(0.0, f64::max)
    } else {
        f64::NAN
    };
    let around = (0..t.time.len())
        .filter(|&k| (at - BEFORE..at + WINDOW).contains(&t.time[k]))
        .map(cte)
        .collect();
    Ok(Measured {
        figures: WindowFigures {
            finished: t.finished(),
            peak_deg,
            rms_deg,
            peak_cm,
            rms_cm,
            effect_cm: f64::NAN,
            recovery_s: f64::NAN,
            miss_cm,
        },
        average: average_gains(t),
        around,
    })
}

/// The change's effect: the difference of the error around the change from the twin's
/// [cm] (equal before the change: the same seeds), its peak in the window, and the
/// recovery time: the last time in the window the difference exceeds a fifth of that
/// peak ([`WINDOW`] when it still does at the window's end; 0 when the peak is below
/// 1 mm, nothing to recover from).
pub fn effect(changed: &[f64], twin: &[f64], step: f64) -> (Vec<f64>, f64, f64) {
    let difference: Vec<f64> = changed.iter().zip(twin).map(|(a, b)| a - b).collect();
    let first = (BEFORE / step).round() as usize;
    let after = difference.get(first..).unwrap_or(&[]);
    let peak = after.iter().map(|d| d.abs()).fold(0.0, f64::max);
    let recovery = if peak < 0.1 {
        0.0
    } else {
        match after.iter().rposition(|d| d.abs() > 0.2 * peak) {
            Some(k) if k + 1 == after.len() => WINDOW,
            Some(k) => (k + 1) as f64 * step,
            None => 0.0,
        }
    };
    (difference, peak, recovery)
}

/// One route and change: the figures of every seed per controller (`[controller][seed]`),
/// FNN-PID's first trace and the others of its seed for the plot.
#[derive(Clone, Debug)]
pub struct Case {
    pub route: &'static str,
    pub change: &'static str,
    pub figures: [Vec<WindowFigures>; 4],
    /// The FNN's average gains per seed (the fourth controller's).
    pub average_gains: Vec<(f64, f64, f64)>,
    /// First seed, every controller: the effect of the change on the cross-track error
    /// [cm] against the time since the change, from −[`BEFORE`] to [`WINDOW`].
    pub plot: [Vec<(f64, f64)>; 4],
}

#[derive(Clone, Debug)]
pub struct E7 {
    pub seeds: Vec<i32>,
    pub best: Controller,
    pub cases: Vec<Case>,
}

fn run_phase(
    config: &Config,
    list: &[(E7Run, Controller)],
    title: &str,
) -> Result<Vec<Measured>, Error> {
    let specs: Vec<RunSpec> = list.iter().map(|(r, c)| r.spec(config, *c)).collect();
    run_all_indexed(&specs, config.threads, title, |k, t| {
        measure(list[k].0.route, &t)
    })?
    .into_iter()
    .collect()
}

/// Runs E7: FNN-PID, the base and the best fixed PID on every change and unchanged, then
/// the fixed PID at each changed FNN-PID run's average gains, changed and unchanged.
pub fn run(config: &Config, best: Controller) -> Result<E7, Error> {
    if config.e7_seeds == 0 {
        return Err(Error::Invalid("E7 needs at least one seed".into()));
    }
    let seeds: Vec<i32> = (0..config.e7_seeds as i32)
        .map(|k| config.seed + 200 + k)
        .collect();
    let first = [Controller::Fnn, Controller::base()?, best];
    let mut phase1 = Vec::new();
    for route in ROUTES {
        for change in std::iter::once(NOMINAL).chain(CHANGES) {
            for &seed in &seeds {
                for (controller, &c) in first.iter().enumerate() {
                    let run = E7Run {
                        route,
                        change,
                        seed,
                        controller,
                        gains_of: None,
                    };
                    phase1.push((run, c));
                }
            }
        }
    }
    let measured1 = run_phase(config, &phase1, "E7")?;
    let mut phase2 = Vec::new();
    for ((r, _), m) in phase1.iter().zip(&measured1) {
        if r.controller != 0 || r.change == NOMINAL {
            continue;
        }
        let average = m.average;
        for change in [r.change, NOMINAL] {
            let run = E7Run {
                change,
                controller: 3,
                gains_of: Some(r.change),
                ..r.clone()
            };
            phase2.push((run, average));
        }
    }
    let measured2 = run_phase(config, &phase2, "E7 avg")?;
    let all: Vec<(&(E7Run, Controller), &Measured)> = phase1
        .iter()
        .zip(&measured1)
        .chain(phase2.iter().zip(&measured2))
        .collect();
    let mut cases = Vec::new();
    for route in ROUTES {
        for change in CHANGES {
            let mut figures: [Vec<WindowFigures>; 4] = Default::default();
            let mut plot: [Vec<(f64, f64)>; 4] = Default::default();
            let mut average = Vec::new();
            for ((r, c), m) in all
                .iter()
                .filter(|((r, _), _)| r.route == route && r.change == change)
            {
                let (_, twin) = all
                    .iter()
                    .find(|((t, _), _)| r.twin(t))
                    .expect("every changed run has its twin");
                let (difference, peak, recovery) = effect(&m.around, &twin.around, config.step);
                let mut f = m.figures;
                f.effect_cm = peak;
                f.recovery_s = recovery;
                figures[r.controller].push(f);
                if r.seed == seeds[0] {
                    plot[r.controller] = difference
                        .iter()
                        .enumerate()
                        .map(|(k, &d)| (k as f64 * config.step - BEFORE, d))
                        .collect();
                }
                if r.controller == 3 {
                    average.push(c.gains().expect("a fixed PID"));
                }
            }
            cases.push(Case {
                route,
                change,
                figures,
                average_gains: average,
                plot,
            });
        }
    }
    Ok(E7 { seeds, best, cases })
}

/// Median of the finite values (NaN when none).
pub fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    super::e6::quantile(&v, 0.5)
}

/// FNN-PID against fixed controller `other` on figure `figure`, paired by seed: the
/// median ratio FNN ÷ other, the runs where FNN-PID is worse by more than 10 %, better by
/// more than 10 %, and the pairs compared (a pair where both are 0, a recovery of none,
/// counts as equal).
pub fn paired(case: &Case, other: usize, figure: usize) -> (f64, usize, usize, usize) {
    let pairs: Vec<(f64, f64)> = case.figures[0]
        .iter()
        .zip(&case.figures[other])
        .map(|(a, b)| (a.values()[figure], b.values()[figure]))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let ratio = |(a, b): (f64, f64)| {
        if a == b {
            1.0
        } else {
            a / b
        }
    };
    let worse = pairs.iter().filter(|&&p| ratio(p) > 1.1).count();
    let better = pairs.iter().filter(|&&p| ratio(p) < 1.0 / 1.1).count();
    (
        median(pairs.iter().map(|&p| ratio(p))),
        worse,
        better,
        pairs.len(),
    )
}

/// Writes `e7_runs.csv` (every run's figures), `e7_summary.csv` (medians) and the plot of
/// the cross-track error around each change, `e7_changes.png`/`.svg`.
pub fn write(config: &Config, e: &E7) -> Result<Vec<PathBuf>, Error> {
    let dir = &config.results;
    let mut files = Vec::new();
    let header = [
        "route",
        "change",
        "seed",
        "controller",
        "finished",
        "peak_deg",
        "rms_deg",
        "peak_cm",
        "rms_cm",
        "effect_cm",
        "recovery_s",
        "miss_cm",
    ];
    let mut rows = Vec::new();
    for case in &e.cases {
        for (c, figures) in case.figures.iter().enumerate() {
            for (f, seed) in figures.iter().zip(&e.seeds) {
                let mut row = vec![
                    case.route.to_string(),
                    case.change.to_string(),
                    seed.to_string(),
                    CONTROLLERS[c].to_string(),
                    f.finished.to_string(),
                ];
                row.extend(f.values().iter().map(|x| format!("{x:.4}")));
                rows.push(row);
            }
        }
    }
    files.push(write_csv(&dir.join("e7_runs.csv"), &header, &rows)?);
    let mut rows = Vec::new();
    for case in &e.cases {
        for (c, figures) in case.figures.iter().enumerate() {
            let mut row = vec![
                case.route.to_string(),
                case.change.to_string(),
                CONTROLLERS[c].to_string(),
                figures.iter().filter(|f| f.finished).count().to_string(),
            ];
            row.extend(
                (0..7).map(|i| format!("{:.4}", median(figures.iter().map(|f| f.values()[i])))),
            );
            rows.push(row);
        }
    }
    let mut summary_header = vec!["route", "change", "controller", "finished"];
    summary_header.extend(&header[5..]);
    files.push(write_csv(
        &dir.join("e7_summary.csv"),
        &summary_header,
        &rows,
    )?);
    files.extend(plot(&dir.join("e7_changes"), e)?);
    Ok(files)
}

fn plot(stem: &Path, e: &E7) -> Result<Vec<PathBuf>, Error> {
    let panels: Vec<plots::Panel> = e
        .cases
        .iter()
        .map(|case| plots::Panel {
            title: format!(
                "{}: {} at {} s",
                case.route,
                case.change,
                change_at(case.route)
            ),
            lines: CONTROLLERS
                .iter()
                .zip(&case.plot)
                .map(|(c, p)| (c.replace("fixed_pid_", "fixed "), p.clone()))
                .collect(),
        })
        .collect();
    plots::panels(
        stem,
        &format!(
            "E7: effect of each change on the true cross-track error (changed run − unchanged twin) [cm] against the time since the change [s], seed {}",
            e.seeds[0]
        ),
        (2, 4),
        &panels,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_change_is_a_scenario_at_its_route_time() {
        for route in ROUTES {
            for change in CHANGES {
                let s = scenario(change, route);
                assert!(!s.events.is_empty());
                assert!(s.events.iter().all(|e| e.time == change_at(route)));
            }
        }
        let wet = scenario("wet_section", "straight");
        assert_eq!(wet.events.len(), 2);
        assert!(wet.events.iter().all(|e| e.duration == Some(40.0)));
        assert!(
            matches!(scenario("heading_bias", "keypoints").events[0].action, Action::Bias(b) if (b - 0.017453292519943295).abs() < 1e-18)
        );
    }

    fn case(fnn: &[f64], other: &[f64]) -> Case {
        let f = |x: f64| WindowFigures {
            finished: true,
            peak_deg: x,
            rms_deg: x,
            peak_cm: x,
            rms_cm: x,
            effect_cm: x,
            recovery_s: x,
            miss_cm: f64::NAN,
        };
        Case {
            route: "straight",
            change: "payload",
            figures: [
                fnn.iter().map(|&x| f(x)).collect(),
                other.iter().map(|&x| f(x)).collect(),
                vec![],
                vec![],
            ],
            average_gains: vec![],
            plot: Default::default(),
        }
    }

    #[test]
    fn the_effect_is_the_difference_from_the_twin_and_recovery_its_settling() {
        let step = 0.5;
        let before = (BEFORE / step) as usize;
        let twin = vec![1.0; before + 8];
        // Equal before the change; after it 0, 2, 4, 1, 0.5, 0.3, 0.2, 0 cm more.
        let mut changed = twin.clone();
        for (k, d) in [0.0, 2.0, 4.0, 1.0, 0.5, 0.3, 0.2, 0.0].iter().enumerate() {
            changed[before + k] += d;
        }
        let (difference, peak, recovery) = effect(&changed, &twin, step);
        assert_eq!(difference.len(), twin.len());
        assert_eq!(peak, 4.0);
        // The last sample above 0.8 cm is the fourth (1.0): recovered at 4 · 0.5 s.
        assert_eq!(recovery, 2.0);
        let (_, _, never) = effect(&[vec![1.0; before], vec![3.0; 8]].concat(), &twin, step);
        assert_eq!(never, WINDOW);
        let (_, tiny, none) = effect(&twin, &twin, step);
        assert_eq!((tiny, none), (0.0, 0.0));
    }

    #[test]
    fn the_verdict_pairs_by_seed() {
        // Ratios 0.5, 1.0 (both zero), 1.05, 2.0: one better, one worse, median 1.025.
        let c = case(&[1.0, 0.0, 1.05, 4.0], &[2.0, 0.0, 1.0, 2.0]);
        let (ratio, worse, better, n) = paired(&c, 1, 2);
        assert_eq!((worse, better, n), (1, 1, 4));
        assert!((ratio - 1.025).abs() < 1e-12, "{ratio}");
        // Key misses are NaN on the straight: nothing to pair.
        assert_eq!(paired(&c, 1, 6).3, 0);
    }
}
