//! E6 (ours, docs/MODEL.md §7, issue 12): a robustness Monte Carlo. The paper claims robustness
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
//! condition, seed and controller, so a sweep on another engine can run the same list
//! ([`read_runs`] reads it back, [`E6Run::spec`] makes each run's [`RunSpec`]); each
//! run's figures are [`measure`] of its trace, and `e6_figures.csv` has them per run.
//! `tools/e6_sweep.py` runs the list as Dask sweeps through the Python package, with
//! these functions on both ends, and gets the same figures as [`run`].

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::baselines::{cross_track_rms, deviation_figures, straight_run, Controller, CASES};
use super::runner::run_all_indexed;
use super::{key_positions, plots, write_csv, Config, RunSpec, Trace, SETTLED_AFTER};
use cosim_master::Error;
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
    /// Where the run stands in the whole list (a subset keeps its runs' numbers).
    pub run: usize,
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
pub const ROUTES: [&str; 2] = ["straight", "keypoints"];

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
            list.push(E6Run {
                run: list.len(),
                plant: *plant,
                route,
                scene,
                interference,
                seed: config.seed + 1 + plant.plant as i32,
                controller: name,
                fnn_enabled: c == Controller::Fnn,
                kp0,
                ki0,
                kd0,
            });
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
    pub fn controller(&self) -> Controller {
        if self.fnn_enabled {
            Controller::Fnn
        } else {
            Controller::Fixed {
                kp: self.kp0,
                ki: self.ki0,
                kd: self.kd0,
            }
        }
    }

    pub fn spec(&self, config: &Config) -> RunSpec {
        let label = format!(
            "E6 plant {} {} {} {} {}",
            self.plant.plant, self.route, self.scene, self.interference, self.controller
        );
        let mut spec = match self.route {
            "straight" => straight_run(
                config,
                label,
                LENGTH,
                self.controller(),
                self.interference,
                self.scene,
                self.seed,
                1.0,
            ),
            _ => {
                let mut params = self.controller().params();
                params.extend([
                    "controller.stop_tolerance=1000".to_string(),
                    format!("terrain.interference={}", self.interference),
                    format!("terrain.scene={}", self.scene),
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
    Distribution {
        median: quantile(&v, 0.5),
        p95: quantile(&v, 0.95),
        worst: *v.last().unwrap_or(&f64::NAN),
    }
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
        let ratios: Vec<f64> = values[0]
            .iter()
            .zip(&values[2])
            .map(|(f, b)| f / b)
            .collect();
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
    /// Each run's figures, `measured[k]` of `runs[k]`.
    pub measured: Vec<RunFigures>,
    pub best: Controller,
    /// Peak steering deviation, cross-track RMS, key-position miss.
    pub figures: [Figure; 3],
    /// Runs that did not finish their route, per controller.
    pub unfinished: [usize; 3],
}

/// One run's figures: whether it finished its route, and the peak true steering
/// deviation after settling [°] and true cross-track RMS after settling [cm] (straight
/// runs), or the largest miss of the ten key positions [cm] (keypoints runs); NaN where a
/// figure is not the route's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunFigures {
    pub finished: bool,
    pub peak_deg: f64,
    pub rms_cm: f64,
    pub miss_cm: f64,
}

/// The figures of one run of `route` (`straight` or `keypoints`) from its trace: the
/// rayon runner's and a sweep's worker's, one function.
pub fn measure(route: &str, t: &Trace) -> Result<RunFigures, Error> {
    let finished = t.finished();
    match route {
        "keypoints" => {
            let miss_cm = key_positions(t)
                .iter()
                .map(|d| d.distance * 100.0)
                .fold(0.0, f64::max);
            Ok(RunFigures {
                finished,
                peak_deg: f64::NAN,
                rms_cm: f64::NAN,
                miss_cm,
            })
        }
        "straight" => {
            let straight = Route::straight(LENGTH).map_err(Error::Invalid)?;
            Ok(RunFigures {
                finished,
                peak_deg: deviation_figures(t, SETTLED_AFTER)[0],
                rms_cm: cross_track_rms(t, &straight, SETTLED_AFTER),
                miss_cm: f64::NAN,
            })
        }
        other => Err(Error::Invalid(format!(
            "{}: E6 has no route {other:?} ({})",
            t.label,
            ROUTES.join(", ")
        ))),
    }
}

/// E6 on the experiments' seed and plants: the run list of [`runs`] through [`run_list`].
pub fn run(config: &Config, best: Controller) -> Result<E6, Error> {
    let plants = sample_plants(config, config.e6_plants);
    run_list(config, runs(config, &plants, best)?)
}

/// Runs a run list (all of [`runs`], or the runs of some plants) with the rayon runner and
/// assembles its figures.
pub fn run_list(config: &Config, list: Vec<E6Run>) -> Result<E6, Error> {
    let specs: Vec<RunSpec> = list.iter().map(|r| r.spec(config)).collect();
    let measured = run_all_indexed(&specs, config.threads, "E6", |k, t| {
        measure(list[k].route, &t)
    })?
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;
    assemble(list, measured)
}

/// The runs of the first `plants` plants of `list` (all with `None`), in list order.
pub fn first_plants(list: Vec<E6Run>, plants: Option<usize>) -> Vec<E6Run> {
    let Some(n) = plants else { return list };
    let mut kept: Vec<usize> = Vec::new();
    list.into_iter()
        .filter(|r| {
            if !kept.contains(&r.plant.plant) && kept.len() < n {
                kept.push(r.plant.plant);
            }
            kept.contains(&r.plant.plant)
        })
        .collect()
}

/// E6's figures, distributions and verdict from each run's [`RunFigures`] (`measured[k]`
/// of `list[k]`), however they were run. The controllers' runs must pair up: the same
/// plants, conditions and seeds in the same order for each.
pub fn assemble(list: Vec<E6Run>, measured: Vec<RunFigures>) -> Result<E6, Error> {
    if list.len() != measured.len() {
        return Err(Error::Invalid(format!(
            "E6: {} runs but figures of {}",
            list.len(),
            measured.len()
        )));
    }
    let best = list
        .iter()
        .find(|r| r.controller == CONTROLLERS[2])
        .map(E6Run::controller)
        .ok_or_else(|| Error::Invalid(format!("E6: the run list has no {} run", CONTROLLERS[2])))?;
    let mut values: [[Vec<f64>; 3]; 3] = Default::default();
    let mut unfinished = [0; 3];
    // Per controller, each run's plant, route, scene, interference and seed.
    type Condition = (usize, &'static str, &'static str, &'static str, i32);
    let mut conditions: [Vec<Condition>; 3] = Default::default();
    for (run, m) in list.iter().zip(&measured) {
        let c = CONTROLLERS
            .iter()
            .position(|n| *n == run.controller)
            .expect("a known controller");
        conditions[c].push((
            run.plant.plant,
            run.route,
            run.scene,
            run.interference,
            run.seed,
        ));
        unfinished[c] += usize::from(!m.finished);
        // An unfinished run counts as infinitely bad, not as missing.
        let penalise = |x: f64| if m.finished { x } else { f64::INFINITY };
        if run.route == "straight" {
            values[0][c].push(penalise(m.peak_deg));
            values[1][c].push(penalise(m.rms_cm));
        } else {
            values[2][c].push(penalise(m.miss_cm));
        }
    }
    if conditions[1] != conditions[0] || conditions[2] != conditions[0] {
        return Err(Error::Invalid("E6: the controllers' runs do not pair up (the same plants, conditions and seeds in the same order for each)".into()));
    }
    let mut plants: Vec<usize> = list.iter().map(|r| r.plant.plant).collect();
    plants.sort_unstable();
    plants.dedup();
    let [peak, rms, miss] = values;
    let figures = [
        Figure::new("peak steering deviation after settling", "°", peak),
        Figure::new("cross-track RMS after settling", "cm", rms),
        Figure::new(
            "largest key-position miss, line-following alone",
            "cm",
            miss,
        ),
    ];
    Ok(E6 {
        plants: plants.len(),
        runs: list,
        measured,
        best,
        figures,
        unfinished,
    })
}

const RUNS_HEADER: [&str; 16] = [
    "run",
    "plant",
    "track_gauge",
    "sprocket_diameter",
    "motor_time_constant",
    "drive_asymmetry",
    "max_speed",
    "route",
    "scene",
    "interference",
    "seed",
    "controller",
    "fnn_enabled",
    "kp0",
    "ki0",
    "kd0",
];

/// Writes the run list as `e6_runs.csv`; every number as Rust prints it, the shortest text
/// that reads back to the same bits.
pub fn write_runs(path: &Path, list: &[E6Run]) -> Result<PathBuf, Error> {
    let rows: Vec<Vec<String>> = list
        .iter()
        .map(|r| {
            let p = &r.plant;
            let mut row = vec![r.run.to_string(), p.plant.to_string()];
            row.extend(
                [
                    p.track_gauge,
                    p.sprocket_diameter,
                    p.motor_time_constant,
                    p.drive_asymmetry,
                    p.max_speed,
                ]
                .iter()
                .map(|x| x.to_string()),
            );
            row.extend([
                r.route.to_string(),
                r.scene.to_string(),
                r.interference.to_string(),
                r.seed.to_string(),
                r.controller.to_string(),
                r.fnn_enabled.to_string(),
            ]);
            row.extend([r.kp0, r.ki0, r.kd0].iter().map(|x| x.to_string()));
            row
        })
        .collect();
    write_csv(path, &RUNS_HEADER, &rows)
}

/// Reads a run list [`write_runs`] wrote: the same runs, bit for bit. Names outside E6's
/// routes, scenes, interferences and controllers, and a controller whose `fnn_enabled`
/// says otherwise, are refused with their line.
pub fn read_runs(path: &Path) -> Result<Vec<E6Run>, Error> {
    let file = std::fs::File::open(path).map_err(|reason| Error::File {
        path: path.to_owned(),
        reason,
    })?;
    let mut reader = csv::Reader::from_reader(file);
    let bad = |line: u64, what: String| {
        Error::Invalid(format!("{}: line {line}: {what}", path.display()))
    };
    let header = reader.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    if header.iter().ne(RUNS_HEADER) {
        return Err(bad(
            1,
            format!("expected the columns {}", RUNS_HEADER.join(",")),
        ));
    }
    let known = |value: &str, names: &[&'static str], line: u64, what: &str| {
        names.iter().copied().find(|n| *n == value).ok_or_else(|| {
            bad(
                line,
                format!("{what} {value:?} is none of {}", names.join(", ")),
            )
        })
    };
    let (interferences, scenes): (Vec<&'static str>, Vec<&'static str>) =
        CASES.iter().copied().unzip();
    let mut list = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k as u64 + 2;
        let record = record.map_err(|e| bad(line, e.to_string()))?;
        let field = |i: usize| record.get(i).unwrap_or("");
        let number = |i: usize| {
            field(i)
                .parse::<f64>()
                .map_err(|e| bad(line, format!("{} {:?}: {e}", RUNS_HEADER[i], field(i))))
        };
        let integer = |i: usize| {
            field(i)
                .parse::<i64>()
                .map_err(|e| bad(line, format!("{} {:?}: {e}", RUNS_HEADER[i], field(i))))
        };
        let run = E6Run {
            run: integer(0)?
                .try_into()
                .map_err(|_| bad(line, "a negative run".into()))?,
            plant: Plant {
                plant: integer(1)?
                    .try_into()
                    .map_err(|_| bad(line, "a negative plant".into()))?,
                track_gauge: number(2)?,
                sprocket_diameter: number(3)?,
                motor_time_constant: number(4)?,
                drive_asymmetry: number(5)?,
                max_speed: number(6)?,
            },
            route: known(field(7), &ROUTES, line, "route")?,
            scene: known(field(8), &scenes, line, "scene")?,
            interference: known(field(9), &interferences, line, "interference")?,
            seed: integer(10)?
                .try_into()
                .map_err(|_| bad(line, format!("seed {} is no i32", field(10))))?,
            controller: known(field(11), &CONTROLLERS, line, "controller")?,
            fnn_enabled: field(12)
                .parse()
                .map_err(|e| bad(line, format!("fnn_enabled {:?}: {e}", field(12))))?,
            kp0: number(13)?,
            ki0: number(14)?,
            kd0: number(15)?,
        };
        if run.fnn_enabled != (run.controller == CONTROLLERS[0]) {
            return Err(bad(
                line,
                format!(
                    "controller {} with fnn_enabled {}",
                    run.controller, run.fnn_enabled
                ),
            ));
        }
        list.push(run);
    }
    Ok(list)
}

/// `e6_runs.csv` (the run list) and [`write_figures`].
pub fn write(config: &Config, e6: &E6) -> Result<Vec<PathBuf>, Error> {
    let mut files = vec![write_runs(&config.results.join("e6_runs.csv"), &e6.runs)?];
    files.extend(write_figures(&config.results, e6)?);
    Ok(files)
}

/// `e6_figures.csv` (every run's figures, numbers in full: the shortest text of the same
/// bits), `e6_distributions.csv` and the box plots, into `dir`.
pub fn write_figures(dir: &Path, e6: &E6) -> Result<Vec<PathBuf>, Error> {
    let out = |name: &str| dir.join(name);
    let mut files = Vec::new();
    let rows: Vec<Vec<String>> = e6
        .runs
        .iter()
        .zip(&e6.measured)
        .map(|(r, m)| {
            let mut row = vec![
                r.run.to_string(),
                r.plant.plant.to_string(),
                r.route.to_string(),
                r.scene.to_string(),
                r.interference.to_string(),
                r.seed.to_string(),
                r.controller.to_string(),
                m.finished.to_string(),
            ];
            row.extend(
                [m.peak_deg, m.rms_cm, m.miss_cm]
                    .iter()
                    .map(|x| x.to_string()),
            );
            row
        })
        .collect();
    files.push(write_csv(
        &out("e6_figures.csv"),
        &[
            "run",
            "plant",
            "route",
            "scene",
            "interference",
            "seed",
            "controller",
            "finished",
            "peak_steering_deg",
            "cross_track_rms_cm",
            "key_position_miss_cm",
        ],
        &rows,
    )?);
    let rows: Vec<Vec<String>> = e6
        .figures
        .iter()
        .flat_map(|f| {
            CONTROLLERS.iter().zip(&f.distributions).map(|(c, d)| {
                vec![
                    f.name.to_string(),
                    f.unit.to_string(),
                    c.to_string(),
                    format!("{:.4}", d.median),
                    format!("{:.4}", d.p95),
                    format!("{:.4}", d.worst),
                ]
            })
        })
        .collect();
    files.push(write_csv(
        &out("e6_distributions.csv"),
        &["figure", "unit", "controller", "median", "p95", "worst"],
        &rows,
    )?);
    files.extend(plots::box_plots(
        &out("e6_robustness"),
        &format!("E6: {} sampled plants, sensors on", e6.plants),
        &CONTROLLERS,
        &e6.figures
            .iter()
            .map(|f| (format!("{} [{}]", f.name, f.unit), &f.values))
            .collect::<Vec<_>>(),
    )?);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> Config {
        Config {
            scenarios: PathBuf::from("scenarios"),
            results: PathBuf::new(),
            threads: 1,
            step: 0.01,
            seed: 7,
            e6_plants: 3,
            e7_seeds: 0,
            overrides: Vec::new(),
        }
    }

    fn list() -> Vec<E6Run> {
        runs(
            &config(),
            &sample_plants(&config(), 3),
            Controller::Fixed {
                kp: 0.5,
                ki: 1.3,
                kd: 0.3,
            },
        )
        .unwrap()
    }

    #[test]
    fn the_run_list_reads_back_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e6_runs.csv");
        let list = list();
        assert_eq!(list.len(), 3 * 5 * 3);
        write_runs(&path, &list).unwrap();
        let back = read_runs(&path).unwrap();
        // Debug prints every f64 exactly (NaN as NaN), so equal text is equal bits.
        assert_eq!(format!("{back:?}"), format!("{list:?}"));
        let specs = |l: &[E6Run]| {
            l.iter()
                .map(|r| format!("{:?}", r.spec(&config())))
                .collect::<Vec<_>>()
        };
        assert_eq!(specs(&back), specs(&list));
    }

    #[test]
    fn a_variant_of_the_study_reaches_every_run() {
        let variant = Config {
            overrides: vec!["sensors.latency=0".into()],
            ..config()
        };
        let mut specs: Vec<RunSpec> = list().iter().map(|r| r.spec(&variant)).collect();
        specs.extend(crate::e1_specs(&variant));
        specs.extend(crate::e2_specs(&variant));
        assert!(specs.iter().any(|s| s.scenario.ends_with("keypoints.ssp")));
        assert!(specs.iter().any(|s| s.scenario.ends_with("curve.ssp")));
        for s in &specs {
            assert!(
                s.params.contains(&"sensors.latency=0".to_string()),
                "{}",
                s.label
            );
        }
        let shipped = list()[0].spec(&config());
        assert!(!shipped
            .params
            .iter()
            .any(|p| p.starts_with("sensors.latency")));
        let folder = crate::compare::variant_folder(&variant, &variant.overrides);
        assert_eq!(folder, PathBuf::from("variant_sensors.latency_0"));
    }

    #[test]
    fn a_run_list_with_unknown_names_or_a_contradiction_is_refused_by_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e6_runs.csv");
        write_runs(&path, &list()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        for (from, to, expected) in [
            (
                ",fnn_pid,true,",
                ",fnn_pid,false,",
                "line 2: controller fnn_pid with fnn_enabled false",
            ),
            (
                ",straight,single,",
                ",curve,single,",
                "line 2: route \"curve\"",
            ),
            ("0.5,1.3,0.3", "0.5,x,0.3", "ki0 \"x\""),
        ] {
            std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
            let e = read_runs(&path).unwrap_err().to_string();
            assert!(e.contains(expected), "{e}");
        }
    }

    #[test]
    fn first_plants_keeps_whole_plants_in_order() {
        let subset = first_plants(list(), Some(2));
        assert_eq!(subset.len(), 2 * 15);
        assert!(subset
            .iter()
            .enumerate()
            .all(|(k, r)| r.run == k && r.plant.plant == k / 15));
        assert_eq!(first_plants(list(), None).len(), 45);
    }

    #[test]
    fn assemble_pairs_the_controllers_runs_and_refuses_lists_that_do_not_pair() {
        let list = list();
        let measured: Vec<RunFigures> = list
            .iter()
            .map(|r| RunFigures {
                finished: r.run != 4,
                peak_deg: r.run as f64,
                rms_cm: 1.0,
                miss_cm: 2.0,
            })
            .collect();
        let e = assemble(list.clone(), measured.clone()).unwrap();
        assert_eq!(
            (e.plants, e.unfinished, e.best),
            (
                3,
                [0, 1, 0],
                Controller::Fixed {
                    kp: 0.5,
                    ki: 1.3,
                    kd: 0.3
                }
            )
        );
        // Run 3 is plant 0's second straight run of FNN-PID; run 5 that of the best fixed.
        assert_eq!(
            (e.figures[0].values[0][1], e.figures[0].values[2][1]),
            (3.0, 5.0)
        );
        assert_eq!(
            e.figures[0].values[1][1],
            f64::INFINITY,
            "an unfinished run counts as infinitely bad"
        );
        let mut swapped = list;
        swapped.swap(0, 3);
        let err = assemble(swapped, measured).unwrap_err().to_string();
        assert!(err.contains("do not pair up"), "{err}");
    }
}
