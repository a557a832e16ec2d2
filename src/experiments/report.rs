//! `REPORT.md`: our figures beside the paper's, each row marked where ours meets or
//! misses the paper's bar. Every number comes from the run that writes the file; the
//! verdicts and the sentences that interpret them are computed, not written by hand.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use super::{paper, paper_rule, Config, Results, E2_SEEDS, E3_SEEDS};
use crate::Error;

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
    let _ = writeln!(s, "## E1 (Table 2): base gains swept 0.05…0.95, signed tracking error [cm]\n");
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
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let widest = (0..6).map(spread).fold(0.0, f64::max);
    let typical = r.e1.errors.iter().flat_map(|e| e.iter()).map(|e| e.abs()).sum::<f64>() / (6 * r.e1.errors.len()).max(1) as f64;
    let negative = r.e1.errors.iter().flat_map(|e| e.iter()).filter(|e| **e < 0.0).count();
    let _ = writeln!(
        s,
        "\nAcross any one sweep |error| changes by at most {widest:.3} cm, against a typical |error| of {typical:.3} cm; \
         {negative} of {} cells are negative (the largest error on the other side of the route).",
        6 * r.e1.errors.len()
    );
    let base = (r.e1.errors[2][0], r.e1.errors[2][3]);
    let lookahead_effect = r.e1.lookahead.iter().map(|(_, a, b)| (a.abs() - base.0.abs()).abs().max((b.abs() - base.1.abs()).abs())).fold(0.0, f64::max);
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
    let _ = writeln!(s, "## E2 (Table 3): robustness margin Δθ̂_z (eq. 22) [°], bar < {:.1}°\n", paper::TABLE3_LIMIT);
    let seeds = format!("seeds {}…{}", config.seed, config.seed + E2_SEEDS - 1);
    let _ = writeln!(s, "Ours on seed {}, with the range over {seeds} beside it; the verdict is on seed {}.\n", config.seed, config.seed);
    let _ = writeln!(s, "| distance [m] | single (ours) | {seeds} | single (paper) | | complex (ours) | {seeds} | complex (paper) | |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    let mut all = true;
    for (k, row) in r.e2.iter().enumerate() {
        let (_, ps, pc) = paper::TABLE3[k];
        let (ok_s, ok_c) = (row.single < paper::TABLE3_LIMIT, row.complex < paper::TABLE3_LIMIT);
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
    let worst = r.e2.iter().map(|row| row.single.max(row.complex)).fold(0.0, f64::max);
    let worst_any = r.e2.iter().map(|row| row.single_range.1.max(row.complex_range.1)).fold(0.0, f64::max);
    let over_any = r.e2.iter().map(|row| (row.single_range.1 >= paper::TABLE3_LIMIT) as usize + (row.complex_range.1 >= paper::TABLE3_LIMIT) as usize).sum::<usize>();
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
    let _ = writeln!(s, "The worst cell of seed {} ({d:.0} m, {scene} scene), run by run:\n", config.seed);
    let _ = writeln!(s, "| interference | Σ Δθ(t), t = 1…T [°] | mean Δθ [°] | RMS Δθ [°] | T [s] |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (name, sum, mean, rms, t) in stats {
        let _ = writeln!(s, "| {name} | {sum:+.3} | {mean:+.5} | {rms:.4} | {t} |");
    }
    let _ = writeln!(s, "\nEq. 22 compares the sums of the signed once-a-second errors of the three runs; the margin is the size of those differences.\n");
}

fn e3(s: &mut String, config: &Config, r: &Results) {
    let (paper_fixed, paper_fnn) = paper::FIG6_BAND_DEG;
    let paper_ratio = paper_fixed / paper_fnn;
    let _ = writeln!(s, "## E3 (Fig. 6): steering-angle deviation after settling [°]\n");
    let _ = writeln!(s, "Paper: fixed PID within ±{paper_fixed:.0}°, FNN-PID within ±{paper_fnn:.0}° ({paper_ratio:.0}× narrower).\n");
    let seeds = format!("seeds {}…{}", config.seed, config.seed + E3_SEEDS - 1);
    let _ = writeln!(
        s,
        "| interference | scene | FNN-PID peak / 95 % / RMS | fixed PID peak / 95 % / RMS | fixed ÷ FNN (peak) | {seeds} | FNN within ±{paper_fnn:.0}° | fixed ÷ FNN ≥ {paper_ratio:.0} on every seed |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for d in &r.e3 {
        let ratio = d.fixed[0] / d.fnn[0];
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} / {:.2} / {:.2} | {:.2} / {:.2} / {:.2} | {ratio:.2} | {:.2}…{:.2} | {} | {} |",
            d.interference,
            d.scene,
            d.fnn[0],
            d.fnn[1],
            d.fnn[2],
            d.fixed[0],
            d.fixed[1],
            d.fixed[2],
            d.ratio_range.0,
            d.ratio_range.1,
            mark(d.fnn[0] <= paper_fnn),
            mark(d.ratio_range.0 >= paper_ratio)
        );
    }
    let fixed_peak = r.e3.iter().map(|d| d.fixed[0]).fold(0.0, f64::max);
    let min_ratio = r.e3.iter().map(|d| d.ratio_range.0).fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        s,
        "\nOur fixed PID already stays within ±{fixed_peak:.2}° (the paper's: ±{paper_fixed:.0}°), so the FNN has less to win: \
         it narrows the band by at least {min_ratio:.2}× on every seed, {} the paper's {paper_ratio:.0}×.\n",
        if min_ratio >= paper_ratio { "meeting" } else { "short of" }
    );
}

fn e4(s: &mut String, r: &Results) {
    let t = &r.e4;
    let _ = writeln!(s, "## E4 (Fig. 7): complex-scene trajectory on the curve route\n");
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
    let _ = writeln!(s, "## E5 (Table 4): deviation at the key positions [cm]\n");
    let _ = writeln!(
        s,
        "Paper: maximum (Δx, Δy) = ({lim_x:.1}, {lim_y:.1}) cm (Δy = 0 read as below 0.05 cm, the paper's last digit; the paper's \
         own Table 4 rows differ by up to 0.3 in x and 0.2 in y, and its positions are read as metres). Ours at the closest \
         approach to each key position, complex scene, continuous interference, seed {}. As shipped, the controller homes on \
         every key position (it is a stop) to within its `stop_tolerance`, 0.5 mm, so the verdict measures the stop, not the \
         line-following: key 1 is the start, and the fixed PID homes as well. The \"no homing\" columns show where \
         line-following alone leaves the robot.\n",
        config.seed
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
    let max_of = |v: &[crate::metrics::KeyPositionDeviation]| (max_abs(v.iter().map(|d| d.dx * 100.0)), max_abs(v.iter().map(|d| d.dy * 100.0)));
    let (ours, line) = (max_of(&r.e5), max_of(&r.e5_line));
    let _ = writeln!(
        s,
        "\nOurs: maximum (|Δx|, |Δy|) = ({:.3}, {:.3}) cm as shipped, ({:.3}, {:.3}) cm by line-following alone, against the paper's ({lim_x:.1}, {lim_y:.1}) cm.",
        ours.0, ours.1, line.0, line.1
    );
}

pub fn write(path: &Path, config: &Config, r: &Results) -> Result<PathBuf, Error> {
    let mut s = String::new();
    let _ = writeln!(s, "# Experiments E1-E5 against the paper\n");
    let _ = writeln!(
        s,
        "Written by `tunnel-cosim experiments` from simulations of `{}` through the SSP master (fixed-step Jacobi, h = {} s). \
         Terrain seeds: E1, E4 and E5 seed {}; E2 seeds {}…{}; E3 seeds {}…{}. How each experiment reads the paper: the module \
         doc of `src/experiments/mod.rs`. Plots: `fig6_steering_deviation`, `fig4_kd_correction`, `fig7_complex_trajectory`, \
         `table4_key_positions` (PNG and SVG).\n",
        config.scenarios.display(),
        config.step,
        config.seed,
        config.seed,
        config.seed + E2_SEEDS - 1,
        config.seed,
        config.seed + E3_SEEDS - 1
    );
    e1(&mut s, r);
    e2(&mut s, config, r);
    e3(&mut s, config, r);
    e4(&mut s, r);
    e5(&mut s, config, r);

    super::write_file(path, s.as_bytes())
}
