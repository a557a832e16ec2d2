//! `REPORT.md`: our figures beside the paper's, each row marked where ours meets or
//! misses the paper's bar. Every number comes from the run that writes the file; the
//! verdicts are computed, not written by hand.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use super::{paper, Config, Results};
use crate::Error;

fn mark(ok: bool) -> &'static str {
    if ok {
        "meets"
    } else {
        "**misses**"
    }
}

pub fn write(path: &Path, config: &Config, r: &Results) -> Result<PathBuf, Error> {
    let mut s = String::new();
    let _ = writeln!(s, "# Experiments E1-E5 against the paper\n");
    let _ = writeln!(
        s,
        "Written by `tunnel-cosim experiments` from simulations of `{}` through the SSP master \
         (fixed-step Jacobi, h = {} s, terrain seed {}). How each experiment reads the paper: the \
         module doc of `src/experiments/mod.rs`. Plots: `fig6_steering_deviation`, `fig4_kd_correction`, \
         `fig7_complex_trajectory`, `table4_key_positions` (PNG and SVG).\n",
        config.scenarios.display(),
        config.step,
        config.seed
    );

    // E1
    let _ = writeln!(s, "## E1 (Table 2): base gains swept 0.05…0.95, signed tracking error [cm]\n");
    let _ = writeln!(s, "| value | straight Kp | Ki | Kd | curve Kp | Ki | Kd | paper straight Kp / Ki / Kd | paper curve Kp / Ki / Kd |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for (k, (v, e)) in r.e1.values.iter().zip(&r.e1.errors).enumerate() {
        let p = paper::TABLE2[k].1;
        let _ = writeln!(
            s,
            "| {v:.2} | {:+.3} | {:+.3} | {:+.3} | {:+.3} | {:+.3} | {:+.3} | {:+.2} / {:+.2} / {:+.2} | {:+.2} / {:+.2} / {:+.2} |",
            e[0], e[1], e[2], e[3], e[4], e[5], p[0], p[1], p[2], p[3], p[4], p[5]
        );
    }
    let spread = |c: usize| {
        let v: Vec<f64> = r.e1.errors.iter().map(|e| e[c].abs()).collect();
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let widest = (0..6).map(spread).fold(0.0, f64::max);
    let flips = r.e1.errors.iter().flat_map(|e| e.iter()).filter(|e| **e < 0.0).count();
    let flips = if flips > 0 { format!(" ({flips} of {} cells are negative: there the largest error falls on the other side)", 6 * r.e1.errors.len()) } else { String::new() };
    let typical = r.e1.errors.iter().flat_map(|e| e.iter()).map(|e| e.abs()).sum::<f64>() / (6 * r.e1.errors.len()).max(1) as f64;
    let _ = writeln!(
        s,
        "\nAcross any one sweep |error| changes by at most {widest:.3} cm, against a typical |error| \
         of {typical:.3} cm{flips}: the swept base gain of the inner heading and speed loops moves the \
         tracking error little. The guidance sets it: at the base gains, the look-ahead changed from \
         0.6 m to {}.",
        r.e1
            .lookahead
            .iter()
            .map(|(l, straight, curve)| format!("{l} m gives {straight:+.3} cm straight and {curve:+.3} cm curve"))
            .collect::<Vec<_>>()
            .join(", to ")
    );
    let _ = writeln!(s, "(base: {:+.3} cm straight, {:+.3} cm curve).", r.e1.errors[2][0], r.e1.errors[2][3]);
    let (bp, bi, bd) = r.e1.best;
    let (pp, pi, pd) = paper::BEST_GAINS;
    let agree = (bp, bi, bd) == (pp, pi, pd);
    let _ = writeln!(
        s,
        "\nBest values by the paper's rule (smallest |straight| + |curve| error per gain): \
         Kp {bp:.2}, Ki {bi:.2}, Kd {bd:.2}; the paper chose {pp:.2} / {pi:.2} / {pd:.2}. \
         For our plant this **{}** the paper's choice{}.\n",
        if agree { "agrees with" } else { "does not agree with" },
        if agree {
            String::new()
        } else {
            [("Kp", bp, pp), ("Ki", bi, pi), ("Kd", bd, pd)]
                .iter()
                .filter(|(_, a, b)| a != b)
                .map(|(n, a, b)| format!(" ({n}: ours {a:.2}, paper {b:.2})"))
                .collect::<String>()
        }
    );

    // E2
    let _ = writeln!(s, "## E2 (Table 3): robustness margin Δθ̂_z (eq. 22) [°], bar < {:.1}°\n", paper::TABLE3_LIMIT);
    let _ = writeln!(s, "| distance [m] | single (ours) | single (paper) | | complex (ours) | complex (paper) | |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let mut all = true;
    for (k, (d, single, complex)) in r.e2.iter().enumerate() {
        let (_, ps, pc) = paper::TABLE3[k];
        let (ok_s, ok_c) = (*single < paper::TABLE3_LIMIT, *complex < paper::TABLE3_LIMIT);
        all &= ok_s && ok_c;
        let _ = writeln!(s, "| {d:.0} | {single:.2} | {ps:.2} | {} | {complex:.2} | {pc:.2} | {} |", mark(ok_s), mark(ok_c));
    }
    let worst = r.e2.iter().map(|(_, a, b)| a.max(*b)).fold(0.0, f64::max);
    let _ = writeln!(s, "\nWorst cell {worst:.2}° (paper: 1.85°): every cell below {:.1}°: **{}**.\n", paper::TABLE3_LIMIT, if all { "yes" } else { "no" });
    let (d, scene, stats) = &r.e2_worst;
    let _ = writeln!(s, "What makes the worst cell ({d:.0} m, {scene} scene): the three runs' steering-angle errors.\n");
    let _ = writeln!(s, "| interference | Σ Δθ(t), t = 1…T [°] | mean Δθ [°] | RMS Δθ [°] | T [s] |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (name, sum, mean, rms, t) in stats {
        let _ = writeln!(s, "| {name} | {sum:+.3} | {mean:+.5} | {rms:.4} | {t} |");
    }
    let _ = writeln!(
        s,
        "\nEq. 22 adds T once-a-second samples of a signed error. Where the mean is near zero and \
         the RMS is not, the sum behaves like a random walk and grows like √T · RMS, so long runs \
         score worse even when each second's error stays small.\n"
    );

    // E3
    let (paper_fixed, paper_fnn) = paper::FIG6_BAND_DEG;
    let _ = writeln!(s, "## E3 (Fig. 6): steering-angle deviation after settling [°]\n");
    let _ = writeln!(s, "Paper: fixed PID within ±{paper_fixed:.0}°, FNN-PID within ±{paper_fnn:.0}° ({:.0}× narrower).\n", paper_fixed / paper_fnn);
    let _ = writeln!(
        s,
        "| interference | scene | FNN-PID peak / 95 % / RMS | fixed PID peak / 95 % / RMS | fixed ÷ FNN (peak) | over seeds {}…{} | FNN within ±1° | fixed ≥ 2× wider |",
        config.seed,
        config.seed + super::E3_SEEDS - 1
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
            mark(d.ratio_range.0 >= 2.0)
        );
    }
    let _ = writeln!(s);

    // E4
    let (rms, max, finished) = r.e4;
    let _ = writeln!(s, "## E4 (Fig. 7): complex-scene trajectory on the curve route\n");
    let _ = writeln!(
        s,
        "Cross-track error while driving: RMS {rms:.2} cm, max {max:.2} cm; {}. The paper shows the \
         trajectory agreeing with the ideal one \"with no significant bias\", without a figure; see \
         `fig7_complex_trajectory.png`.\n",
        if finished { "the route was completed" } else { "**the route was not completed**" }
    );

    // E5
    let (lim_x, lim_y) = paper::TABLE4_MAX_CM;
    let _ = writeln!(s, "## E5 (Table 4): deviation at the key positions [cm]\n");
    let _ = writeln!(
        s,
        "Paper: maximum (Δx, Δy) = ({lim_x:.1}, {lim_y:.1}) cm (Δy = 0 read as below 0.05 cm, the \
         paper's last digit). Ours at the closest approach to each key position, complex scene, continuous interference.\n"
    );
    let _ = writeln!(s, "| # | key position [m] | ours closest [m] | Δx [cm] | Δy [cm] | distance [cm] | fixed PID distance [cm] | paper result [m] | |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for (k, (d, fixed)) in r.e5.iter().zip(&r.e5_fixed).enumerate() {
        let p = paper::TABLE4[k].1;
        let ok = (d.dx * 100.0).abs() <= lim_x && (d.dy * 100.0).abs() < 0.05;
        let _ = writeln!(
            s,
            "| {} | ({:.1}, {:.1}) | ({:.4}, {:.4}) | {:+.3} | {:+.3} | {:.3} | {:.3} | ({:.1}, {:.1}) | {} |",
            k + 1,
            d.key.0,
            d.key.1,
            d.closest.0,
            d.closest.1,
            d.dx * 100.0,
            d.dy * 100.0,
            d.distance * 100.0,
            fixed.distance * 100.0,
            p.0,
            p.1,
            mark(ok)
        );
    }
    let max_dx = r.e5.iter().map(|d| (d.dx * 100.0).abs()).fold(0.0, f64::max);
    let max_dy = r.e5.iter().map(|d| (d.dy * 100.0).abs()).fold(0.0, f64::max);
    let _ = writeln!(s, "\nOurs: maximum (|Δx|, |Δy|) = ({max_dx:.3}, {max_dy:.3}) cm against the paper's ({lim_x:.1}, {lim_y:.1}) cm.");

    let dir = path.parent().unwrap_or(Path::new("."));
    let file = tempfile::NamedTempFile::new_in(dir)?;
    std::fs::write(file.path(), s)?;
    file.persist(path).map_err(|e| Error::Io(e.error))?;
    Ok(path.to_owned())
}
