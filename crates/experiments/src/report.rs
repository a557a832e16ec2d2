//! `REPORT.md`: our figures beside the paper's, each row marked where ours meets or
//! misses the paper's bar. Every number comes from the run that writes the file; the
//! verdicts and the sentences that interpret them are computed, not written by hand.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use super::{paper, paper_rule, Config, Results, E2_SEEDS, E3_SEEDS};
use cosim_master::Error;

fn mark(ok: bool) -> &'static str {
    if ok {
        "meets"
    } else {
        "**misses**"
    }
}

fn max_abs(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().map(f64::abs).fold(0.0, f64::max)
}

fn e1(s: &mut String, r: &Results) {
    let _ = writeln!(
        s,
        "## E1 (Table 2): base gains swept 0.05…0.95, signed tracking error [cm]\n"
    );
    let _ = writeln!(s, "A row meets when each of our six errors is no larger in magnitude than the largest of the paper's row.\n");
    let _ = writeln!(s, "| value | straight Kp | Ki | Kd | curve Kp | Ki | Kd | paper straight Kp / Ki / Kd | paper curve Kp / Ki / Kd | |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for (k, (v, e)) in r.e1.values.iter().zip(&r.e1.errors).enumerate() {
        let p = paper::TABLE2[k].1;
        let ok = max_abs(e.iter().copied()) <= max_abs(p);
        let _ = writeln!(
            s,
            "| {v:.2} | {:+.3} | {:+.3} | {:+.3} | {:+.3} | {:+.3} | {:+.3} | {:+.2} / {:+.2} / {:+.2} | {:+.2} / {:+.2} / {:+.2} | {} |",
            e[0], e[1], e[2], e[3], e[4], e[5], p[0], p[1], p[2], p[3], p[4], p[5], mark(ok)
        );
    }
    let spread = |c: usize| {
        let v: Vec<f64> = r.e1.errors.iter().map(|e| e[c].abs()).collect();
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let widest = (0..6).map(spread).fold(0.0, f64::max);
    let typical =
        r.e1.errors
            .iter()
            .flat_map(|e| e.iter())
            .map(|e| e.abs())
            .sum::<f64>()
            / (6 * r.e1.errors.len()).max(1) as f64;
    let negative =
        r.e1.errors
            .iter()
            .flat_map(|e| e.iter())
            .filter(|e| **e < 0.0)
            .count();
    let _ = writeln!(
        s,
        "\nAcross any one sweep |error| changes by at most {widest:.3} cm, against a typical |error| of {typical:.3} cm; \
         {negative} of {} cells are negative (the largest error on the other side of the route).",
        6 * r.e1.errors.len()
    );
    let base = (r.e1.errors[2][0], r.e1.errors[2][3]);
    let lookahead_effect =
        r.e1.lookahead
            .iter()
            .map(|(_, a, b)| {
                (a.abs() - base.0.abs())
                    .abs()
                    .max((b.abs() - base.1.abs()).abs())
            })
            .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "At the base gains, changing the guidance look-ahead from 0.6 m to {} (straight / curve): |error| moves by up to \
         {lookahead_effect:.3} cm (base: {:+.3} cm straight, {:+.3} cm curve){}",
        r.e1.lookahead.iter().map(|(l, a, b)| format!("{l} m gives {a:+.3} / {b:+.3} cm")).collect::<Vec<_>>().join(" and to "),
        base.0,
        base.1,
        if lookahead_effect > 2.0 * widest {
            format!(": more than twice what any base gain does ({widest:.3} cm), so the guidance, not the swept gain, sets our error.")
        } else {
            ".".to_string()
        }
    );
    let (bp, bi, bd) = r.e1.best;
    let (pp, pi, pd) = paper::BEST_GAINS;
    let paper_errors: Vec<[f64; 6]> = paper::TABLE2.iter().map(|r| r.1).collect();
    let (paper_best, _) = paper_rule(&paper_errors);
    let rule_on_paper = paper_best.map(|i| paper::TABLE2[i].0);
    let [mp, mi, md] = r.e1.best_margin;
    let agree = (bp, bi, bd) == (pp, pi, pd);
    let _ = writeln!(
        s,
        "\nSelection (smallest |straight| + |curve| per gain): ours Kp {bp:.2}, Ki {bi:.2}, Kd {bd:.2}, ahead of the runner-up \
         by {mp:.3} / {mi:.3} / {md:.3} cm. The paper chose {pp:.2} / {pi:.2} / {pd:.2}; the same rule applied to the paper's own \
         Table 2 picks {:.2} / {:.2} / {:.2}, so the paper's choice is not this rule's outcome either. For our plant the selection \
         **{}** the paper's choice.\n",
        rule_on_paper[0],
        rule_on_paper[1],
        rule_on_paper[2],
        if agree { "agrees with" } else { "does not agree with" }
    );
}

fn e2(s: &mut String, config: &Config, r: &Results) {
    let _ = writeln!(
        s,
        "## E2 (Table 3): robustness margin Δθ̂_z (eq. 22) [°], bar < {:.1}°\n",
        paper::TABLE3_LIMIT
    );
    let seeds = format!("seeds {}…{}", config.seed, config.seed + E2_SEEDS - 1);
    let _ = writeln!(
        s,
        "Ours on seed {}, with the range over {seeds} beside it; the verdict is on seed {}.\n",
        config.seed, config.seed
    );
    let _ = writeln!(s, "| distance [m] | single (ours) | {seeds} | single (paper) | | complex (ours) | {seeds} | complex (paper) | |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    let mut all = true;
    for (k, row) in r.e2.iter().enumerate() {
        let (_, ps, pc) = paper::TABLE3[k];
        let (ok_s, ok_c) = (
            row.single < paper::TABLE3_LIMIT,
            row.complex < paper::TABLE3_LIMIT,
        );
        all &= ok_s && ok_c;
        let _ = writeln!(
            s,
            "| {:.0} | {:.2} | {:.2}…{:.2} | {ps:.2} | {} | {:.2} | {:.2}…{:.2} | {pc:.2} | {} |",
            row.distance,
            row.single,
            row.single_range.0,
            row.single_range.1,
            mark(ok_s),
            row.complex,
            row.complex_range.0,
            row.complex_range.1,
            mark(ok_c)
        );
    }
    let worst =
        r.e2.iter()
            .map(|row| row.single.max(row.complex))
            .fold(0.0, f64::max);
    let worst_any =
        r.e2.iter()
            .map(|row| row.single_range.1.max(row.complex_range.1))
            .fold(0.0, f64::max);
    let over_any =
        r.e2.iter()
            .map(|row| {
                (row.single_range.1 >= paper::TABLE3_LIMIT) as usize
                    + (row.complex_range.1 >= paper::TABLE3_LIMIT) as usize
            })
            .sum::<usize>();
    let complex_lower = r.e2.iter().filter(|row| row.complex < row.single).count();
    let _ = writeln!(
        s,
        "\nWorst cell {worst:.2}° (paper: 1.85°): every cell below {:.1}°: **{}**. Over {seeds} the worst is {worst_any:.2}°, \
         and {over_any} of {} cells reach the bar on some seed. The complex scene scores below the single one at {complex_lower} \
         of {} distances (the paper's complex scene is worse at every distance).\n",
        paper::TABLE3_LIMIT,
        if all { "yes" } else { "no" },
        2 * r.e2.len(),
        r.e2.len()
    );
    let (d, scene, stats) = &r.e2_worst;
    let _ = writeln!(
        s,
        "The worst cell of seed {} ({d:.0} m, {scene} scene), run by run:\n",
        config.seed
    );
    let _ = writeln!(
        s,
        "| interference | Σ Δθ(t), t = 1…T [°] | mean Δθ [°] | RMS Δθ [°] | T [s] |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (name, sum, mean, rms, t) in stats {
        let _ = writeln!(s, "| {name} | {sum:+.3} | {mean:+.5} | {rms:.4} | {t} |");
    }
    let _ = writeln!(s, "\nEq. 22 compares the sums of the signed once-a-second errors of the three runs; the margin is the size of those differences.\n");
}

fn gains(c: &super::baselines::Controller) -> String {
    c.gains().map_or("FNN".into(), |(p, i, d)| {
        format!("{p:.2} / {i:.2} / {d:.2}")
    })
}

fn e3(s: &mut String, config: &Config, r: &Results) {
    let (paper_fixed, paper_fnn) = paper::FIG6_BAND_DEG;
    let paper_ratio = paper_fixed / paper_fnn;
    let _ = writeln!(
        s,
        "## E3 (Fig. 6): steering-angle deviation after settling, with baselines [°]\n"
    );
    let _ = writeln!(
        s,
        "Paper: fixed PID within ±{paper_fixed:.0}°, FNN-PID within ±{paper_fnn:.0}° ({paper_ratio:.0}× narrower). Ours: the robot's true steering \
         error wrap(θ_ref − θ) after 25 s while driving, sensors as shipped, 150 m straight from 30 cm / 0.2 rad off the route; \
         each cell peak / 95 % band / RMS, the mean over seeds {}…{}. Baselines: the fixed PID at the base gains, (a) at the \
         gains the FNN averaged in the same run, (b) the best of a {}-point grid (Kp {:?}, Ki {:?}, Kd {:?}) chosen by the mean \
         peak over tuning seeds {}…{} (40 m runs, every case below, same amplitude), never a scoring seed.\n",
        config.seed,
        config.seed + E3_SEEDS - 1,
        r.e3_tunings.first().map_or(0, |t| t.grid_size),
        super::baselines::GRID_KP,
        super::baselines::GRID_KI,
        super::baselines::GRID_KD,
        r.e3_tunings.first().map_or(0, |t| t.seeds.0),
        r.e3_tunings.first().map_or(0, |t| t.seeds.1),
    );
    for t in &r.e3_tunings {
        let _ = writeln!(
            s,
            "- amplitude {}: best of the grid Kp / Ki / Kd = {} (tuning mean peak {:.2}°; the base gains {:.2}°)",
            t.amplitude,
            gains(&t.best),
            t.best_score,
            t.base_score
        );
    }
    for a in super::e3::AMPLITUDES {
        let rows: Vec<_> = r.e3.iter().filter(|d| d.amplitude == a).collect();
        let _ = writeln!(s, "\n### terrain amplitude {a}\n");
        let _ = writeln!(
            s,
            "| interference | scene | FNN-PID | fixed, base gains | fixed, FNN's average gains (Kp / Ki / Kd) | best fixed of the grid | FNN ÷ best fixed (peak, per seed) | FNN within ±{paper_fnn:.0}° | base ÷ FNN ≥ {paper_ratio:.0} on every seed |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        let cell = |v: [f64; 3]| format!("{:.2} / {:.2} / {:.2}", v[0], v[1], v[2]);
        for d in &rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} ({:.2} / {:.2} / {:.3}) | {} | {:.2}…{:.2} | {} | {} |",
                d.interference,
                d.scene,
                cell(d.fnn),
                cell(d.fixed),
                cell(d.average),
                d.average_gains.0,
                d.average_gains.1,
                d.average_gains.2,
                cell(d.best),
                d.fnn_to_best_range.0,
                d.fnn_to_best_range.1,
                mark(d.fnn[0] <= paper_fnn),
                mark(d.ratio_range.0 >= paper_ratio)
            );
        }
        let fixed_peak = rows.iter().map(|d| d.fixed[0]).fold(0.0, f64::max);
        let unfinished: usize = rows.iter().map(|d| d.unfinished).sum();
        let _ = writeln!(
            s,
            "\nAt amplitude {a} the fixed PID at the base gains peaks at up to {fixed_peak:.2}° (mean over seeds, worst case), against the paper's ±{paper_fixed:.0}°. \
             Runs that did not reach the route's end in twice the cruise time (measured up to then): {unfinished}."
        );
    }
    let _ = writeln!(s);
}

fn e6(s: &mut String, r: &Results) {
    let e = &r.e6;
    let _ = writeln!(
        s,
        "## E6 (ours): robustness over {} sampled plants, sensors on\n",
        e.plants
    );
    let _ = writeln!(
        s,
        "Plants: track gauge ±10 %, sprocket diameter −5 %…0, motor time constant 0.05…0.3 s, drive asymmetry ±10 %, top speed \
         ±10 %; each on the 40 m straight in both scenes under both interference kinds ({} runs per controller) and once on the \
         keypoints route by line-following alone ({} runs per controller). The controller is never told the plant. Best fixed \
         PID: E3's grid winner at the shipped amplitude, {} (tuned on the nominal plant). How: module doc of `crates/experiments/src/e6.rs`; \
         the run list is `e6_runs.csv`, each run's figures `e6_figures.csv`, box plots `e6_robustness.png`/`.svg` (box: quartiles, whiskers: 5th-95th percentile, \
         cross: worst). Runs that did not finish their route (counted as infinitely bad): {} FNN-PID, {} fixed at the base gains, \
         {} best fixed.\n",
        e.figures[0].values[0].len(),
        e.figures[2].values[0].len(),
        gains(&e.best),
        e.unfinished[0],
        e.unfinished[1],
        e.unfinished[2]
    );
    s.push_str(&e6_tables(e));
    let _ = writeln!(s);
}

/// E6's two tables: each figure's median, p95 and worst per controller, and the verdict
/// of FNN-PID against the best fixed PID. The report's, and what `tools/e6_sweep.py`
/// prints for a sweep of the same runs.
pub fn e6_tables(e: &super::e6::E6) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| figure | controller | median | p95 | worst |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for f in &e.figures {
        for (c, d) in super::e6::CONTROLLERS.iter().zip(&f.distributions) {
            let _ = writeln!(
                s,
                "| {} [{}] | {c} | {:.3} | {:.3} | {:.3} |",
                f.name, f.unit, d.median, d.p95, d.worst
            );
        }
    }
    let _ = writeln!(s, "\nVerdict, FNN-PID against the best nominal-tuned fixed PID, runs paired (same plant, condition, seeds). Issue 12's target: p95 ratio ≤ 0.67 and no run worse by more than 10 %.\n");
    let _ = writeln!(s, "| figure | FNN p95 ÷ best fixed p95 | ≤ 0.67 | runs where FNN is worse by > 10 % | largest FNN ÷ best of a run | none worse by > 10 % |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for f in &e.figures {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {} | {} of {} | {:.2} | {} |",
            f.name,
            f.p95_ratio,
            mark(f.p95_ratio <= 0.67),
            f.worse_by_10_percent,
            f.values[0].len(),
            f.worst_ratio,
            mark(f.worse_by_10_percent == 0)
        );
    }
    s
}

/// The summary at the top: where FNN-PID beats the best fixed PID, where not, by how much.
fn summary(s: &mut String, r: &Results) {
    let _ = writeln!(s, "## Summary: FNN-PID against the best fixed PID\n");
    for a in super::e3::AMPLITUDES {
        let rows: Vec<_> = r.e3.iter().filter(|d| d.amplitude == a).collect();
        let wins: Vec<String> = rows
            .iter()
            .filter(|d| d.fnn[0] < d.best[0])
            .map(|d| {
                format!(
                    "{} {} ({:.2}° vs {:.2}°)",
                    d.interference, d.scene, d.fnn[0], d.best[0]
                )
            })
            .collect();
        let losses: Vec<String> = rows
            .iter()
            .filter(|d| d.fnn[0] >= d.best[0])
            .map(|d| {
                format!(
                    "{} {} ({:.2}° vs {:.2}°)",
                    d.interference, d.scene, d.fnn[0], d.best[0]
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "- E3, amplitude {a}, mean peak steering deviation: FNN-PID lower than the best fixed PID in {} of {} cases{}{}.",
            wins.len(),
            rows.len(),
            if wins.is_empty() { String::new() } else { format!(": {}", wins.join(", ")) },
            if losses.is_empty() { String::new() } else { format!("; not lower in {}", losses.join(", ")) }
        );
    }
    for f in &r.e6.figures {
        let (fnn, best) = (f.distributions[0], f.distributions[2]);
        let _ = writeln!(
            s,
            "- E6, {} [{}]: FNN-PID median {:.3} / p95 {:.3} / worst {:.3} against the best fixed PID's {:.3} / {:.3} / {:.3}: p95 ratio {:.2} ({}), worse by more than 10 % in {} of {} runs.",
            f.name,
            f.unit,
            fnn.median,
            fnn.p95,
            fnn.worst,
            best.median,
            best.p95,
            best.worst,
            f.p95_ratio,
            if (f.p95_ratio - 1.0).abs() < 0.01 {
                "equal to the best fixed's within 1 %"
            } else if f.p95_ratio < 1.0 {
                "better than the best fixed"
            } else {
                "worse than the best fixed"
            },
            f.worse_by_10_percent,
            f.values[0].len()
        );
    }
    let target = r.e6.figures[0].p95_ratio <= 0.67 && r.e6.figures[0].worse_by_10_percent == 0;
    let _ = writeln!(
        s,
        "- Issue 12's target (E6 peak steering deviation: FNN-PID p95 ≤ 0.67× the best fixed PID's, no plant worse by more than 10 %): **{}**.",
        if target { "reached" } else { "not reached" }
    );
    let (better, worse, pairs) = e7_totals(&r.e7, 2, 4);
    let _ = writeln!(
        s,
        "- E7, plant changed during the run, the change's peak effect on the cross-track error in the {} s after it: FNN-PID better than the best fixed PID by more than 10 % in {better} of {pairs} paired runs, worse in {worse}: **{}**.\n",
        super::e7::WINDOW,
        e7_sentence(better, worse, pairs)
    );
}

fn e4(s: &mut String, r: &Results) {
    let t = &r.e4;
    let _ = writeln!(
        s,
        "## E4 (Fig. 7): complex-scene trajectory on the curve route\n"
    );
    let _ = writeln!(
        s,
        "Cross-track error while driving: RMS {:.2} cm, max {:.2} cm, mean (bias) {:+.3} cm; on the {:.0} m-radius arc at most {:.2} cm; {}. \
         The paper shows the trajectory against the ideal one in Fig. 7 and finds \"no significant trajectory bias\"; ours is \
         `fig7_complex_trajectory.png`.\n",
        t.rms,
        t.max,
        t.mean,
        t.arc_radius,
        t.max_on_arc,
        if t.finished { "the route was completed" } else { "**the route was not completed**" }
    );
}

fn e5(s: &mut String, config: &Config, r: &Results) {
    let (lim_x, lim_y) = paper::TABLE4_MAX_CM;
    let declared = |name: &str| crate::paper_system::controller_default(name).unwrap_or(f64::NAN);
    let tolerance = (declared("stop_tolerance"), declared("position_accuracy"));
    let _ = writeln!(s, "## E5 (Table 4): deviation at the key positions [cm]\n");
    let _ = writeln!(
        s,
        "Paper: maximum (Δx, Δy) = ({lim_x:.1}, {lim_y:.1}) cm (Δy = 0 read as below 0.05 cm, the paper's last digit; the paper's \
         own Table 4 rows differ by up to 0.3 in x and 0.2 in y, and its positions are read as metres). Ours at the closest \
         approach to each key position (the robot's truth), complex scene, continuous interference, seed {}, sensors as shipped. \
         As shipped, the controller homes on every key position (it is a stop) when its measured miss exceeds the stop \
         tolerance, max(`stop_tolerance` {:.1} mm, 3 × `position_accuracy` {:.1} mm) = {:.1} mm: a miss inside the measurement \
         noise is not chased (homing on 0.5 mm under this noise never got past key 3). So the verdict measures the stop and \
         the noise, not the line-following: key 1 is the start, and the fixed PID homes as well. The \"no homing\" columns \
         show where line-following alone leaves the robot.\n",
        config.seed,
        tolerance.0 * 1e3,
        tolerance.1 * 1e3,
        tolerance.0.max(3.0 * tolerance.1) * 1e3
    );
    let _ = writeln!(s, "| # | key position [m] | ours closest [m] | Δx [cm] | Δy [cm] | distance [cm] | fixed PID distance [cm] | no homing Δx / Δy [cm] | paper result [m] | |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for k in 0..r.e5.len() {
        let (d, fixed, line, p) = (&r.e5[k], &r.e5_fixed[k], &r.e5_line[k], paper::TABLE4[k].1);
        let ok = (d.dx * 100.0).abs() <= lim_x && (d.dy * 100.0).abs() < 0.05;
        let _ = writeln!(
            s,
            "| {} | ({:.1}, {:.1}) | ({:.4}, {:.4}) | {:+.3} | {:+.3} | {:.3} | {:.3} | {:+.3} / {:+.3} | ({:.1}, {:.1}) | {} |",
            k + 1,
            d.key.0,
            d.key.1,
            d.closest.0,
            d.closest.1,
            d.dx * 100.0,
            d.dy * 100.0,
            d.distance * 100.0,
            fixed.distance * 100.0,
            line.dx * 100.0,
            line.dy * 100.0,
            p.0,
            p.1,
            mark(ok)
        );
    }
    let max_of = |v: &[crate::metrics::KeyPositionDeviation]| {
        (
            max_abs(v.iter().map(|d| d.dx * 100.0)),
            max_abs(v.iter().map(|d| d.dy * 100.0)),
        )
    };
    let (ours, line) = (max_of(&r.e5), max_of(&r.e5_line));
    let _ = writeln!(
        s,
        "\nOurs: maximum (|Δx|, |Δy|) = ({:.3}, {:.3}) cm as shipped, ({:.3}, {:.3}) cm by line-following alone, against the paper's ({lim_x:.1}, {lim_y:.1}) cm.",
        ours.0, ours.1, line.0, line.1
    );
}

/// REPORT.md of `r`; `compared`, a section set beside the summary (the study run again
/// as a variant, [`super::compare`]).
pub fn write(
    path: &Path,
    config: &Config,
    r: &Results,
    compared: Option<&str>,
) -> Result<PathBuf, Error> {
    let mut s = String::new();
    let _ = writeln!(s, "# Experiments E1-E7 against the paper\n");
    let _ = writeln!(
        s,
        "Written by `tunnel-cosim experiments` from simulations of `{}` through the SSP master (fixed-step Jacobi, h = {} s). \
         Every system has the Sensors FMU between robot and controller at its declared noise (docs/MODEL.md §2; `fmu-model/models/src/sensors.rs`); \
         terrain and sensor seeds: E1, E4 and E5 seed {}; E2 seeds {}…{}; E3 seeds {}…{}; E6 one per plant; E7 seeds {}…{}. How each experiment reads the paper: the module \
         doc of `crates/experiments/src/lib.rs`. Plots: `fig6_steering_deviation`, `fig4_kd_correction`, `fig7_complex_trajectory`, \
         `table4_key_positions`, `e6_robustness`, `e7_changes` (PNG and SVG).\n",
        config.scenarios.display(),
        config.step,
        config.seed,
        config.seed,
        config.seed + E2_SEEDS - 1,
        config.seed,
        config.seed + E3_SEEDS - 1,
        r.e7.seeds.first().copied().unwrap_or_default(),
        r.e7.seeds.last().copied().unwrap_or_default()
    );
    if !config.overrides.is_empty() {
        let _ = writeln!(
            s,
            "**A variant of the study**: every run with `{}` set after its own parameters.\n",
            config.overrides.join(", ")
        );
    }
    summary(&mut s, r);
    if let Some(section) = compared {
        s.push_str(section);
    }
    e1(&mut s, r);
    e2(&mut s, config, r);
    e3(&mut s, config, r);
    e4(&mut s, r);
    e5(&mut s, config, r);
    e6(&mut s, r);
    e7(&mut s, r);

    super::write_file(path, s.as_bytes())
}

/// E7's verdict over every route, change and seed: FNN-PID against `other` on figure
/// `figure`, the pairs it is better or worse in by more than 10 %, and all pairs.
pub(crate) fn e7_totals(e: &super::e7::E7, other: usize, figure: usize) -> (usize, usize, usize) {
    e.cases.iter().fold((0, 0, 0), |(b, w, n), case| {
        let (_, worse, better, pairs) = super::e7::paired(case, other, figure);
        (b + better, w + worse, n + pairs)
    })
}

/// The plain sentence of a verdict: better, worse or neither, by the counts.
fn e7_sentence(better: usize, worse: usize, pairs: usize) -> &'static str {
    if better > 2 * worse && 2 * better >= pairs {
        "FNN-PID does better"
    } else if worse > 2 * better && 2 * worse >= pairs {
        "FNN-PID does worse"
    } else if better > worse {
        "no consistent difference, FNN-PID better somewhat more often"
    } else if worse > better {
        "no consistent difference, FNN-PID worse somewhat more often"
    } else {
        "no difference"
    }
}

fn e7(s: &mut String, r: &Results) {
    use super::e7::{self, CHANGES, CONTROLLERS, FIGURES, ROUTES};
    let e = &r.e7;
    let _ = writeln!(s, "## E7 (ours): the plant changes during the run\n");
    let changes: Vec<String> = CHANGES
        .iter()
        .map(|c| format!("`{c}` ({})", e7::describe(c)))
        .collect();
    let _ = writeln!(
        s,
        "Changes, each a scenario event of the master (`--scenario`'s): {}; at {} s on the 60 m straight (continuous interference, single \
         scene, from 30 cm / 0.2 rad off the route) and at {} s on the keypoints route by line-following alone (continuous, complex). \
         Seeds {}…{}, the same terrain and sensor noise for every controller. Controllers: FNN-PID, the fixed PID at the base gains, \
         the best fixed PID tuned on the nominal plant ({}, E3's grid winner at the shipped amplitude) and the fixed PID at the FNN's \
         average gains of the same route, change and seed. Figures in the {} s after the change while driving. Every changed run has an unchanged twin (same route, seed, controller; \
         identical up to the change): the change's effect is the difference of their true cross-track errors, its peak in the window \
         a figure, and the recovery time the last time in the window the effect exceeds a fifth of that peak ({} s when it still does \
         at the window's end, 0 below 1 mm; the plot starts {} s before the change). Every run's figures: `e7_runs.csv`; \
         medians: `e7_summary.csv`; the effect around each change, seed {}: `e7_changes.png`/`.svg`. How: module doc of `crates/experiments/src/e7.rs`.\n",
        changes.join(", "),
        e7::change_at("straight"),
        e7::change_at("keypoints"),
        e.seeds.first().copied().unwrap_or_default(),
        e.seeds.last().copied().unwrap_or_default(),
        gains(&e.best),
        e7::WINDOW,
        e7::WINDOW,
        e7::BEFORE,
        e.seeds.first().copied().unwrap_or_default()
    );
    for route in ROUTES {
        let _ = writeln!(s, "Medians over the seeds, {route}:\n");
        let figures = if route == "keypoints" { 7 } else { 6 };
        let mut header = "| change | controller | finished |".to_string();
        for (name, unit) in &FIGURES[..figures] {
            let _ = write!(header, " {name} [{unit}] |");
        }
        let _ = writeln!(s, "{header}");
        let _ = writeln!(s, "|---|---|---|{}", "---|".repeat(figures));
        for case in e.cases.iter().filter(|c| c.route == route) {
            for (c, runs) in case.figures.iter().enumerate() {
                let mut row = format!(
                    "| {} | {} | {}/{} |",
                    case.change,
                    CONTROLLERS[c],
                    runs.iter().filter(|f| f.finished).count(),
                    runs.len()
                );
                for i in 0..figures {
                    let _ = write!(
                        row,
                        " {:.3} |",
                        e7::median(runs.iter().map(|f| f.values()[i]))
                    );
                }
                let _ = writeln!(s, "{row}");
            }
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "Paired by seed, FNN-PID ÷ each fixed PID: median ratio, and in how many of the seeds FNN-PID is worse / better by more than 10 %.\n"
    );
    let _ = writeln!(
        s,
        "| route | change | figure | ÷ base gains | ÷ best nominal | ÷ FNN's average gains |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for case in &e.cases {
        for figure in [0, 2, 3, 4, 5, 6] {
            if figure == 6 && case.route != "keypoints" {
                continue;
            }
            let mut row = format!(
                "| {} | {} | {} |",
                case.route, case.change, FIGURES[figure].0
            );
            for other in 1..4 {
                let (ratio, worse, better, n) = e7::paired(case, other, figure);
                let _ = write!(row, " {ratio:.2} (worse {worse}, better {better} of {n}) |");
            }
            let _ = writeln!(s, "{row}");
        }
    }
    let _ = writeln!(s);
    for (other, name) in [
        (2, "the best fixed PID tuned on the nominal plant"),
        (1, "the fixed PID at the base gains"),
        (3, "the fixed PID at the FNN's average gains"),
    ] {
        let (better, worse, pairs) = e7_totals(e, other, 4);
        let (rb, rw, rn) = e7_totals(e, other, 3);
        let _ = writeln!(
            s,
            "- Verdict against {name}, the change's peak effect on the cross-track error: FNN-PID better by more than 10 % in {better} of {pairs} paired runs, worse in {worse}: **{}**. RMS cross-track error after the change: better in {rb}, worse in {rw} of {rn}: {}.",
            e7_sentence(better, worse, pairs),
            e7_sentence(rb, rw, rn)
        );
    }
    let largest = |c: usize| {
        e.cases
            .iter()
            .map(|case| e7::median(case.figures[c].iter().map(|f| f.effect_cm)))
            .fold(0.0, f64::max)
    };
    let (fnn, base, best) = (largest(0), largest(1), largest(2));
    let _ = writeln!(
        s,
        "- Size of the effects: the largest median peak effect of a change on the cross-track error is {fnn:.2} cm with FNN-PID, {best:.2} cm with the best fixed PID and {base:.2} cm at the base gains; {}.",
        if fnn.max(best).max(base) < 1.0 {
            "every controller keeps the robot within a centimetre of its unchanged run, so whatever the online tuning does, it has millimetres to win"
        } else {
            "a change moves the robot by a centimetre or more off its unchanged run"
        }
    );
    let _ = writeln!(s);
}
