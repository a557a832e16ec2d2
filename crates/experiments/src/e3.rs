//! E3 (Fig. 6) with baselines (issue 12): FNN-PID beside the fixed PID at the base gains,
//! (a) the fixed PID at the FNN's time-averaged gains of the same run and (b) the best
//! fixed PID of a grid, chosen on tuning seeds and scored on the E3 seeds, at two
//! terrain amplitudes declared here.
//!
//! Each case is the 150 m straight from 30 cm / 0.2 rad off the route, one interference
//! and scene, seeds `seed … seed + E3_SEEDS − 1` (terrain and sensors), the deviation the
//! true steering error after 25 s while driving ([`super::baselines`]). Figures are means
//! over the seeds; the ratio ranges are over the seeds.

use std::collections::HashMap;

use super::baselines::{
    average_gains, deviation_figures, straight_run, tune, Controller, Tuning, CASES,
};
use super::runner::run_all_map;
use super::{run_all, Config, Trace, E3_SEEDS, SETTLED_AFTER};
use cosim_master::Error;

/// The terrain amplitudes E3 runs at: the shipped one, and the one where the fixed PID
/// at the base gains shows the paper's ±4°. Issue 12 found 2.5 on the system without
/// sensors; with them (declared noise) we measured, 150 m straight, intermittent, single
/// scene, seeds 1-3: peaks 3.1 / 3.4 / 3.9° at 1.5 and 4.8 / 4.5 / 6.4° at 2.0, so 1.75.
/// The report states what E3 measures there. Chosen by the baseline's band alone, before
/// any comparison, never by how the controllers compare.
pub const AMPLITUDES: [f64; 2] = [1.0, 1.75];
/// E3's route length [m].
const LENGTH: f64 = 150.0;

/// One E3 case at one amplitude: peak / 95 % band / RMS [°], means over the seeds.
#[derive(Clone, Debug)]
pub struct SteeringDeviation {
    pub amplitude: f64,
    pub interference: &'static str,
    pub scene: &'static str,
    pub fnn: [f64; 3],
    /// The fixed PID at the base gains.
    pub fixed: [f64; 3],
    /// The fixed PID at the FNN's time-averaged gains of the same run.
    pub average: [f64; 3],
    /// Those gains, averaged over the seeds.
    pub average_gains: (f64, f64, f64),
    /// The best fixed PID of the grid at this amplitude.
    pub best: [f64; 3],
    /// Smallest and largest peak ratio fixed (base) ÷ FNN over the seeds.
    pub ratio_range: (f64, f64),
    /// Smallest and largest peak ratio FNN ÷ best fixed over the seeds.
    pub fnn_to_best_range: (f64, f64),
    /// Runs of this case (all four controllers) that did not reach the route's end.
    pub unfinished: usize,
}

#[derive(Clone, Debug)]
pub struct E3 {
    pub rows: Vec<SteeringDeviation>,
    pub tunings: Vec<Tuning>,
    /// Shipped amplitude, first case, first seed: FNN-PID and the fixed PID at the base
    /// gains, for Fig. 6 and Fig. 4.
    pub plot_fnn: Trace,
    pub plot_fixed: Trace,
}

fn mean3(v: &[[f64; 3]]) -> [f64; 3] {
    std::array::from_fn(|i| v.iter().map(|x| x[i]).sum::<f64>() / v.len().max(1) as f64)
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    })
}

pub fn run(config: &Config) -> Result<E3, Error> {
    let tunings = AMPLITUDES
        .iter()
        .map(|&a| tune(config, a, SETTLED_AFTER))
        .collect::<Result<Vec<_>, _>>()?;
    let base = Controller::base()?;
    // Phase 1: FNN-PID, base gains, best of the grid; every amplitude, case and seed.
    let mut specs = Vec::new();
    let mut keys = Vec::new();
    for (a, tuning) in AMPLITUDES.iter().zip(&tunings) {
        for (c, (interference, scene)) in CASES.iter().enumerate() {
            for k in 0..E3_SEEDS {
                let seed = config.seed + k;
                for (j, controller) in [Controller::Fnn, base, tuning.best].into_iter().enumerate()
                {
                    specs.push(straight_run(
                        config,
                        format!("E3 a={a} {interference} {scene} {controller:?} seed {seed}"),
                        LENGTH,
                        controller,
                        interference,
                        scene,
                        seed,
                        *a,
                    ));
                    keys.push((a.to_bits(), c, k as usize, j));
                }
            }
        }
    }
    let plot_index = |j: usize| {
        keys.iter()
            .position(|&key| key == (AMPLITUDES[0].to_bits(), 0, 0, j))
            .expect("the plotted runs")
    };
    let (plot_fnn, plot_fixed) = {
        let traces = run_all(
            &[specs[plot_index(0)].clone(), specs[plot_index(1)].clone()],
            config.threads,
            "Fig6",
        )?;
        let mut it = traces.into_iter();
        (it.next().expect("two"), it.next().expect("two"))
    };
    // A run that does not finish in time is measured up to its stop time and counted.
    let figures = run_all_map(&specs, config.threads, "E3", |t| {
        (
            deviation_figures(&t, SETTLED_AFTER),
            average_gains(&t),
            t.finished(),
        )
    })?;
    let mut unfinished: HashMap<(u64, usize), usize> = HashMap::new();
    // (seed, case, amplitude, controller) → (figures, controller).
    type Figures = ([f64; 3], Controller);
    let mut by_key: HashMap<(u64, usize, usize, usize), Figures> = HashMap::new();
    for (key, (d, g, finished)) in keys.iter().zip(figures) {
        *unfinished.entry((key.0, key.1)).or_default() += usize::from(!finished);
        by_key.insert(*key, (d, g));
    }
    // Phase 2: the fixed PID at the gains each FNN run averaged.
    let mut average_specs = Vec::new();
    for a in AMPLITUDES {
        for (c, (interference, scene)) in CASES.iter().enumerate() {
            for k in 0..E3_SEEDS {
                let gains = by_key[&(a.to_bits(), c, k as usize, 0)].1;
                let seed = config.seed + k;
                average_specs.push(straight_run(
                    config,
                    format!("E3 a={a} {interference} {scene} average {gains:?} seed {seed}"),
                    LENGTH,
                    gains,
                    interference,
                    scene,
                    seed,
                    a,
                ));
            }
        }
    }
    let average = run_all_map(&average_specs, config.threads, "E3avg", |t| {
        (deviation_figures(&t, SETTLED_AFTER), t.finished())
    })?;
    let mut keys_avg = Vec::new();
    for a in AMPLITUDES {
        for c in 0..CASES.len() {
            keys_avg.extend(std::iter::repeat_n((a.to_bits(), c), E3_SEEDS as usize));
        }
    }
    for (key, (_, finished)) in keys_avg.iter().zip(&average) {
        *unfinished.entry(*key).or_default() += usize::from(!finished);
    }
    let average: Vec<[f64; 3]> = average.into_iter().map(|(d, _)| d).collect();

    let mut rows = Vec::new();
    let mut next_average = average.chunks(E3_SEEDS as usize);
    for a in AMPLITUDES {
        for (c, &(interference, scene)) in CASES.iter().enumerate() {
            let of = |j: usize| {
                (0..E3_SEEDS as usize)
                    .map(|k| by_key[&(a.to_bits(), c, k, j)].0)
                    .collect::<Vec<_>>()
            };
            let (fnn, fixed, best) = (of(0), of(1), of(2));
            let avg = next_average.next().expect("one chunk per case");
            let gains: Vec<(f64, f64, f64)> = (0..E3_SEEDS as usize)
                .filter_map(|k| by_key[&(a.to_bits(), c, k, 0)].1.gains())
                .collect();
            let n = gains.len().max(1) as f64;
            rows.push(SteeringDeviation {
                amplitude: a,
                interference,
                scene,
                fnn: mean3(&fnn),
                fixed: mean3(&fixed),
                average: mean3(avg),
                average_gains: (
                    gains.iter().map(|g| g.0).sum::<f64>() / n,
                    gains.iter().map(|g| g.1).sum::<f64>() / n,
                    gains.iter().map(|g| g.2).sum::<f64>() / n,
                ),
                best: mean3(&best),
                ratio_range: range(fixed.iter().zip(&fnn).map(|(x, f)| x[0] / f[0])),
                fnn_to_best_range: range(fnn.iter().zip(&best).map(|(f, b)| f[0] / b[0])),
                unfinished: unfinished.get(&(a.to_bits(), c)).copied().unwrap_or(0),
            });
        }
    }
    Ok(E3 {
        rows,
        tunings,
        plot_fnn,
        plot_fixed,
    })
}
