//! E6 (ours, SPEC §7, issue 12): a robustness Monte Carlo. The paper claims robustness
//! through online tuning; a fixed PID tuned well on the nominal plant is the honest
//! baseline, and the plants a real robot is built as, or wears into, are the test.
//!
//! * Plants: `E6_PLANTS` (200) sampled uniformly from SplitMix64 seeded by the
//!   experiments' seed: track gauge 0.55 m ±10 %, sprocket diameter 0.17 m −5 %…0
//!   (wear), motor time constant 0.05…0.3 s, drive asymmetry ±10 % (`drive_asymmetry`:
//!   right drive gain minus left), top speed 1.5 m/s ±10 %. The controller keeps its
//!   declared `track_gauge` and `max_speed`: it is never told the sampled plant.
//! * Per plant, the 40 m straight from 30 cm / 0.2 rad off the route in both scenes under
//!   both interference kinds, terrain and sensor seed `seed + 1 + plant` (every plant its
//!   own disturbance), sensors at their declared noise; and one keypoints run by
//!   line-following alone (`stop_tolerance` 1000 m), its scene and interference taken in
//!   turn (plant i: the i mod 4-th of the four), so the 200 key-position runs cover the
//!   four conditions equally.
//! * Controllers: FNN-PID, the fixed PID at the base gains, and the best fixed PID of
//!   E3's grid at the shipped amplitude (tuned on the nominal plant, tuning seeds).
//! * Figures per run: peak true steering deviation after 25 s [°] and true cross-track
//!   RMS after 25 s [cm] (straight runs), the largest miss of the ten key positions [cm]
//!   (keypoints runs); per controller median, 95th percentile and worst. The verdict
//!   pairs runs (same plant, condition, seeds): FNN-PID ÷ best fixed of the p95, and the
//!   runs where FNN-PID is worse by more than 10 %.
//!
//! The run list is data ([`E6Run`], serde): `e6_runs.csv` has every run's plant,
//! condition, seed and controller, so a sweep on another engine can run the same list.

use serde::Serialize;

use super::baselines::{cross_track_rms, deviation_figures, straight_run, Controller, CASES};
use super::runner::run_all_map;
use super::{key_positions, plots, write_csv, Config, RunSpec, SETTLED_AFTER};
use crate::Error;
use robot_models::guidance::Route;
use robot_models::rng::SplitMix64;

pub const E6_PLANTS: usize = 200;
const LENGTH: f64 = 40.0;

/// One sampled plant: the robot parameters that differ from the nominal.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Plant {
    pub plant: usize,
    pub track_gauge: f64,
    pub sprocket_diameter: f64,
    pub motor_time_constant: f64,
    pub drive_asymmetry: f64,
    pub max_speed: f64,
}

/// One E6 simulation, as data: what a sweep on any engine needs to run it.
#[derive(Clone, Debug, Serialize)]
pub struct E6Run {
    pub plant: Plant,
    /// `straight` (steering and cross-track) or `keypoints` (line-following miss).
    pub route: &'static str,
    pub scene: &'static str,
    pub interference: &'static str,
    /// Terrain and sensors seed.
    pub seed: i32,
    pub controller: &'static str,
    pub fnn_enabled: bool,
    pub kp0: f64,
    pub ki0: f64,
    pub kd0: f64,
}

pub const CONTROLLERS: [&str; 3] = ["fnn_pid", "fixed_pid_base_gains", "fixed_pid_best_nominal"];

pub fn sample_plants(config: &Config, n: usize) -> Vec<Plant> {
    let mut rng = SplitMix64::new(0xE6 ^ (config.seed as u32 as u64) << 8);
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
    (0..n)
        .map(|plant| Plant {
            plant,
            track_gauge: 0.55 * u(0.9, 1.1),
            sprocket_diameter: 0.17 * u(0.95, 1.0),
            motor_time_constant: u(0.05, 0.3),
            drive_asymmetry: u(-0.1, 0.1),
            max_speed: 1.5 * u(0.9, 1.1),
        })
        .collect()
}

/// The run list: per plant the four straight runs of each controller, then its keypoints
/// run of each controller.
pub fn runs(config: &Config, plants: &[Plant], best: Controller) -> Result<Vec<E6Run>, Error> {
    let controllers = [Controller::Fnn, Controller::base()?, best];
    let mut list = Vec::new();
    let mut push = |plant: &Plant, route, (interference, scene): (&'static str, &'static str)| {
        for (name, c) in CONTROLLERS.iter().zip(controllers) {
            let (kp0, ki0, kd0) = c.gains().unwrap_or((f64::NAN, f64::NAN, f64::NAN));
            list.push(E6Run { plant: *plant, route, scene, interference, seed: config.seed + 1 + plant.plant as i32, controller: name, fnn_enabled: c == Controller::Fnn, kp0, ki0, kd0 });
        }
    };
    for p in plants {
        for case in CASES {
            push(p, "straight", case);
        }
        push(p, "keypoints", CASES[p.plant % CASES.len()]);
    }
    Ok(list)
}

impl E6Run {
    fn controller(&self) -> Controller {
        if self.fnn_enabled {
            Controller::Fnn
        } else {
            Controller::Fixed { kp: self.kp0, ki: self.ki0, kd: self.kd0 }
        }
    }

    pub fn spec(&self, config: &Config) -> RunSpec {
        let label = format!("E6 plant {} {} {} {} {}", self.plant.plant, self.route, self.scene, self.interference, self.controller);
        let mut spec = match self.route {
            "straight" => straight_run(config, label, LENGTH, self.controller(), self.interference, self.scene, self.seed, 1.0),
            _ => {
                let mut params = self.controller().params();
                params.extend([
                    "controller.stop_tolerance=1000".to_string(),
                    format!("terrain.interference={}", self.interference),
                    format!("terrain.scene={}", self.scene),
                    format!("terrain.seed={}", self.seed),
                    format!("sensors.seed={}", self.seed),
                ]);
                RunSpec { label, scenario: config.scenarios.join("keypoints.ssp"), params, stop_time: 900.0, step: config.step }
            }
        };
        let p = &self.plant;
        spec.params.extend([
            format!("robot.track_gauge={}", p.track_gauge),
            format!("robot.sprocket_diameter={}", p.sprocket_diameter),
            format!("robot.motor_time_constant={}", p.motor_time_constant),
            format!("robot.drive_asymmetry={}", p.drive_asymmetry),
            format!("robot.max_speed={}", p.max_speed),
        ]);
        spec
    }
}

/// Median, 95th percentile and worst of one figure for one controller.
#[derive(Clone, Copy, Debug, Default)]
pub struct Distribution {
    pub median: f64,
    pub p95: f64,
    pub worst: f64,
}

/// The `q`-quantile by linear interpolation between order statistics.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (i, frac) = (pos.floor() as usize, pos - pos.floor());
    sorted[i] + (sorted[(i + 1).min(sorted.len() - 1)] - sorted[i]) * frac
}

fn distribution(values: &[f64]) -> Distribution {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Distribution { median: quantile(&v, 0.5), p95: quantile(&v, 0.95), worst: *v.last().unwrap_or(&f64::NAN) }
}

/// One figure of E6: the values per controller (paired: same index, same run) and their
/// distributions.
#[derive(Clone, Debug)]
pub struct Figure {
    pub name: &'static str,
    pub unit: &'static str,
    pub values: [Vec<f64>; 3],
    pub distributions: [Distribution; 3],
    /// FNN-PID ÷ best fixed of the p95; runs where FNN-PID is worse than the best fixed
    /// by more than 10 %, and the largest ratio of any run.
    pub p95_ratio: f64,
    pub worse_by_10_percent: usize,
    pub worst_ratio: f64,
}

impl Figure {
    fn new(name: &'static str, unit: &'static str, values: [Vec<f64>; 3]) -> Figure {
        let distributions = std::array::from_fn(|i| distribution(&values[i]));
        let ratios: Vec<f64> = values[0].iter().zip(&values[2]).map(|(f, b)| f / b).collect();
        Figure {
            name,
            unit,
            p95_ratio: distributions[0].p95 / distributions[2].p95,
            worse_by_10_percent: ratios.iter().filter(|r| **r > 1.1).count(),
            worst_ratio: ratios.iter().copied().fold(0.0, f64::max),
            distributions,
            values,
        }
    }
}

#[derive(Clone, Debug)]
pub struct E6 {
    pub plants: usize,
    pub runs: Vec<E6Run>,
    pub best: Controller,
    /// Peak steering deviation, cross-track RMS, key-position miss.
    pub figures: [Figure; 3],
    /// Runs that did not finish their route, per controller.
    pub unfinished: [usize; 3],
}

pub fn run(config: &Config, best: Controller) -> Result<E6, Error> {
    let plants = sample_plants(config, config.e6_plants);
    let list = runs(config, &plants, best)?;
    let specs: Vec<RunSpec> = list.iter().map(|r| r.spec(config)).collect();
    let straight = Route::straight(LENGTH).map_err(Error::Invalid)?;
    let measured = run_all_map(&specs, config.threads, "E6", |t| {
        let finished = t.finished();
        if t.label.contains(" keypoints ") {
            let worst = key_positions(&t).iter().map(|d| d.distance * 100.0).fold(0.0, f64::max);
            (finished, [f64::NAN, f64::NAN, worst])
        } else {
            (finished, [deviation_figures(&t, SETTLED_AFTER)[0], cross_track_rms(&t, &straight, SETTLED_AFTER), f64::NAN])
        }
    })?;
    let mut values: [[Vec<f64>; 3]; 3] = Default::default();
    let mut unfinished = [0; 3];
    for (run, (finished, figures)) in list.iter().zip(&measured) {
        let c = CONTROLLERS.iter().position(|n| *n == run.controller).expect("a known controller");
        unfinished[c] += usize::from(!finished);
        // An unfinished run counts as infinitely bad, not as missing.
        let penalise = |x: f64| if *finished { x } else { f64::INFINITY };
        if run.route == "straight" {
            values[0][c].push(penalise(figures[0]));
            values[1][c].push(penalise(figures[1]));
        } else {
            values[2][c].push(penalise(figures[2]));
        }
    }
    let [peak, rms, miss] = values;
    let figures = [
        Figure::new("peak steering deviation after settling", "°", peak),
        Figure::new("cross-track RMS after settling", "cm", rms),
        Figure::new("largest key-position miss, line-following alone", "cm", miss),
    ];
    Ok(E6 { plants: plants.len(), runs: list, best, figures, unfinished })
}

/// `e6_runs.csv` (the run list), `e6_distributions.csv` and the box plots.
pub fn write(config: &Config, e6: &E6) -> Result<Vec<std::path::PathBuf>, Error> {
    let out = |name: &str| config.results.join(name);
    let mut files = Vec::new();
    let header = [
        "plant", "track_gauge", "sprocket_diameter", "motor_time_constant", "drive_asymmetry", "max_speed", "route", "scene", "interference", "seed", "controller", "fnn_enabled", "kp0", "ki0", "kd0",
    ];
    let rows: Vec<Vec<String>> = e6
        .runs
        .iter()
        .map(|r| {
            let p = &r.plant;
            let mut row: Vec<String> = [p.plant as f64, p.track_gauge, p.sprocket_diameter, p.motor_time_constant, p.drive_asymmetry, p.max_speed].iter().map(|x| x.to_string()).collect();
            row.extend([r.route.to_string(), r.scene.to_string(), r.interference.to_string(), r.seed.to_string(), r.controller.to_string(), r.fnn_enabled.to_string()]);
            row.extend([r.kp0, r.ki0, r.kd0].iter().map(|x| x.to_string()));
            row
        })
        .collect();
    files.push(write_csv(&out("e6_runs.csv"), &header, &rows)?);
    let rows: Vec<Vec<String>> = e6
        .figures
        .iter()
        .flat_map(|f| {
            CONTROLLERS.iter().zip(&f.distributions).map(|(c, d)| vec![f.name.to_string(), f.unit.to_string(), c.to_string(), format!("{:.4}", d.median), format!("{:.4}", d.p95), format!("{:.4}", d.worst)])
        })
        .collect();
    files.push(write_csv(&out("e6_distributions.csv"), &["figure", "unit", "controller", "median", "p95", "worst"], &rows)?);
    files.extend(plots::box_plots(&out("e6_robustness"), &format!("E6: {} sampled plants, sensors on", e6.plants), &CONTROLLERS, &e6.figures.iter().map(|f| (format!("{} [{}]", f.name, f.unit), &f.values)).collect::<Vec<_>>())?);
    Ok(files)
}
