//! What E3 and E6 compare FNN-PID with, and how they measure it (issue 12): fixed PIDs
//! at given gains, the grid search that finds the best fixed PID on tuning seeds, and the
//! figures taken against the robot's truth rather than the controller's measurement.
//!
//! With the Sensors FMU between robot and controller, the controller's own
//! `heading_error` contains the heading noise it was given; the robot's steering error is
//! `wrap(θ_ref − θ_true)` (θ_ref is still the controller's, made from the measured
//! position: it is the heading the loop was asked to hold). The cross-track error is the
//! true position's distance from the route.
//!
//! The grid search scores a gain set by the mean over its tuning runs of the peak
//! steering deviation after settling, the figure Fig. 6 and the target are about;
//! a run that does not finish its route (an unstable gain set) scores infinity.

use robot_models::guidance::{wrap_angle, Route};
use serde::Serialize;

use super::runner::run_all_map;
use super::{Config, RunSpec, Trace};
use crate::metrics;
use cosim_master::Error;

/// One controller under test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Controller {
    /// FNN-PID with its declared parameters.
    Fnn,
    /// The same loops with the FNN off, at these base gains.
    Fixed { kp: f64, ki: f64, kd: f64 },
}

impl Controller {
    /// The fixed PID at the controller's declared base gains (Table 2's choice).
    pub fn base() -> Result<Controller, Error> {
        let d = crate::paper_system::controller_default;
        Ok(Controller::Fixed {
            kp: d("kp0")?,
            ki: d("ki0")?,
            kd: d("kd0")?,
        })
    }

    pub fn params(&self) -> Vec<String> {
        match *self {
            Controller::Fnn => vec!["controller.fnn_enabled=true".into()],
            Controller::Fixed { kp, ki, kd } => {
                vec![
                    "controller.fnn_enabled=false".into(),
                    format!("controller.kp0={kp}"),
                    format!("controller.ki0={ki}"),
                    format!("controller.kd0={kd}"),
                ]
            }
        }
    }

    pub fn gains(&self) -> Option<(f64, f64, f64)> {
        match *self {
            Controller::Fnn => None,
            Controller::Fixed { kp, ki, kd } => Some((kp, ki, kd)),
        }
    }
}

/// The straight-route case every steering comparison runs: 30 cm and 0.2 rad off the
/// route at the start (the settling test's offset), `length` metres, one terrain and
/// sensor seed; time for twice the route at cruise speed (a run ends a second after the
/// finish, so the margin costs nothing).
#[allow(clippy::too_many_arguments)]
pub fn straight_run(
    config: &Config,
    label: String,
    length: f64,
    controller: Controller,
    interference: &str,
    scene: &str,
    seed: i32,
    amplitude: f64,
) -> RunSpec {
    let mut params = controller.params();
    params.extend([
        format!("controller.straight_length={length}"),
        format!("terrain.interference={interference}"),
        format!("terrain.scene={scene}"),
        format!("terrain.amplitude={amplitude}"),
        format!("terrain.seed={seed}"),
        format!("sensors.seed={seed}"),
        "robot.y0=0.3".into(),
        "robot.theta0=0.2".into(),
    ]);
    RunSpec {
        label,
        scenario: config.scenarios.join("straight.ssp"),
        params: config.with_overrides(params),
        stop_time: 2.0 * length / 0.5 + 60.0,
        step: config.step,
        events: None,
    }
}

/// The robot's true steering error `wrap(θ_ref − θ)` [°] at the samples E3 measures
/// (after `settled_after` s, while driving).
pub fn true_steering_deviation(t: &Trace, settled_after: f64) -> Vec<f64> {
    let (reference, theta) = (t.column("controller.theta_ref"), t.column("robot.theta"));
    t.driving_after(settled_after)
        .iter()
        .map(|&k| wrap_angle(reference[k] - theta[k]).to_degrees())
        .collect()
}

/// Peak, 95 % band and RMS of the true steering deviation after settling [°].
pub fn deviation_figures(t: &Trace, settled_after: f64) -> [f64; 3] {
    let kept = true_steering_deviation(t, settled_after);
    let (peak, rms) = metrics::peak_and_rms(kept.iter().copied());
    [peak, metrics::band(kept.iter().copied(), 0.95), rms]
}

/// RMS of the true cross-track error on a straight route along +x from the origin [cm],
/// after settling while driving.
pub fn cross_track_rms(t: &Trace, route: &Route, settled_after: f64) -> f64 {
    let (x, y) = (t.column("robot.x"), t.column("robot.y"));
    metrics::peak_and_rms(
        t.driving_after(settled_after)
            .iter()
            .map(|&k| route.project(0, x[k], y[k]).cross_track * 100.0),
    )
    .1
}

/// The FNN's gains averaged over the run while the robot drives: the fixed PID that
/// the online tuning amounts to on average.
pub fn average_gains(t: &Trace) -> Controller {
    let kept = t.driving_after(0.0);
    let mean = |c: &str| {
        let v = t.column(c);
        kept.iter().map(|&k| v[k]).sum::<f64>() / kept.len().max(1) as f64
    };
    Controller::Fixed {
        kp: mean("controller.kp"),
        ki: mean("controller.ki"),
        kd: mean("controller.kd"),
    }
}

/// The grid the best fixed PID is chosen from: Kp and Ki from the base gains to 4× them
/// (without sensors the linearised loops' joint stability limit was 4.16×,
/// `tools/gain_margins.py`), Kd from the base value down: the sensors' step of delay
/// leaves the base Kd at its limit (`tools/gain_margins.py --sensor-delay 1`: Kd alone
/// stable to 1.01×), so no larger Kd can be the best.
pub const GRID_KP: [f64; 4] = [0.25, 0.5, 0.75, 1.0];
pub const GRID_KI: [f64; 4] = [0.65, 1.3, 1.95, 2.6];
pub const GRID_KD: [f64; 3] = [0.15, 0.3, 0.55];
/// Tuning seeds are `TUNING_SEED_OFFSET + k`, never a scoring seed.
pub const TUNING_SEED_OFFSET: i32 = 1000;
pub const TUNING_SEEDS: i32 = 2;
/// Tuning runs are shorter than E3's 150 m: the grid is large, the ranking is stable.
pub const TUNING_LENGTH: f64 = 40.0;
pub const CASES: [(&str, &str); 4] = [
    ("continuous", "single"),
    ("continuous", "complex"),
    ("intermittent", "single"),
    ("intermittent", "complex"),
];

/// The outcome of a grid search at one terrain amplitude.
#[derive(Clone, Debug)]
pub struct Tuning {
    pub amplitude: f64,
    pub best: Controller,
    /// Mean peak deviation over the tuning runs [°]: the best, and the base gains'.
    pub best_score: f64,
    pub base_score: f64,
    pub seeds: (i32, i32),
    pub grid_size: usize,
}

pub fn grid() -> Vec<Controller> {
    let mut g = Vec::new();
    for kp in GRID_KP {
        for ki in GRID_KI {
            for kd in GRID_KD {
                g.push(Controller::Fixed { kp, ki, kd });
            }
        }
    }
    g
}

/// Grid search on the tuning seeds, nominal plant, sensors as shipped, every E3 case.
pub fn tune(config: &Config, amplitude: f64, settled_after: f64) -> Result<Tuning, Error> {
    let grid = grid();
    let seeds: Vec<i32> = (0..TUNING_SEEDS)
        .map(|k| config.seed + TUNING_SEED_OFFSET + k)
        .collect();
    let mut specs = Vec::new();
    for c in &grid {
        for (interference, scene) in CASES {
            for &seed in &seeds {
                specs.push(straight_run(
                    config,
                    format!("tuning a={amplitude} {c:?} {interference} {scene} seed {seed}"),
                    TUNING_LENGTH,
                    *c,
                    interference,
                    scene,
                    seed,
                    amplitude,
                ));
            }
        }
    }
    // A run that does not finish scores infinity, and so does its gain set.
    let peaks = run_all_map(&specs, config.threads, &format!("grid {amplitude}"), |t| {
        if t.finished() {
            deviation_figures(&t, settled_after)[0]
        } else {
            f64::INFINITY
        }
    })?;
    let per = CASES.len() * seeds.len();
    let scores: Vec<f64> = peaks
        .chunks(per)
        .map(|p| p.iter().sum::<f64>() / p.len() as f64)
        .map(|s| if s.is_nan() { f64::INFINITY } else { s })
        .collect();
    let (i, best_score) = scores
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a non-empty grid");
    let base = Controller::base()?;
    let base_score = grid
        .iter()
        .position(|c| *c == base)
        .map(|j| scores[j])
        .unwrap_or(f64::NAN);
    Ok(Tuning {
        amplitude,
        best: grid[i],
        best_score,
        base_score,
        seeds: (seeds[0], *seeds.last().unwrap()),
        grid_size: grid.len(),
    })
}
