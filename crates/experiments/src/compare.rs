//! The whole study run twice, as shipped and as a variant (every run with the same
//! parameters changed, such as `sensors.latency=0`: the sensors' direct feedthrough of
//! issue 21), and the report's section that sets their headline figures side by side.
//! The variant writes its own CSVs, plots and REPORT.md into a folder of its own.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::{e3, Config, Results};

/// The folder the variant's results go to: `results/variant_<overrides>`, each `=`
/// and `,` a `_`.
pub fn variant_folder(config: &Config, overrides: &[String]) -> PathBuf {
    let name: String = overrides
        .join(",")
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    config.results.join(format!("variant_{name}"))
}

/// One row of the comparison: the figure, its value as shipped and in the variant.
fn row(s: &mut String, figure: &str, shipped: String, variant: String) {
    let _ = writeln!(s, "| {figure} | {shipped} | {variant} |");
}

fn mean(values: impl IntoIterator<Item = f64>) -> f64 {
    let (sum, n) = values
        .into_iter()
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

/// The section "E1-E7 with `overrides`": every headline figure of both studies.
pub fn section(overrides: &[String], folder: &str, shipped: &Results, variant: &Results) -> String {
    let mut s = String::new();
    let what = overrides.join(", ");
    let _ = writeln!(s, "## The study again with `{what}` in every run\n");
    let _ = writeln!(
        s,
        "Every experiment run a second time with `{what}` set in every run (its full report, CSVs and plots: `{folder}/`). \
         The figures below are computed the same way from both studies; nothing else differs.\n"
    );
    let _ = writeln!(s, "| figure | as shipped | with `{what}` |");
    let _ = writeln!(s, "|---|---|---|");
    let best = |r: &Results| {
        let (p, i, d) = r.e1.best;
        format!("{p:.2} / {i:.2} / {d:.2}")
    };
    row(
        &mut s,
        "E1 best base gains Kp / Ki / Kd",
        best(shipped),
        best(variant),
    );
    let e1_mean = |r: &Results| {
        let v = mean(r.e1.errors.iter().flat_map(|e| e.iter().map(|x| x.abs())));
        format!("{v:.3}")
    };
    row(
        &mut s,
        "E1 mean \\|tracking error\\| over the sweep [cm]",
        e1_mean(shipped),
        e1_mean(variant),
    );
    let e2_worst = |r: &Results| {
        let worst =
            r.e2.iter()
                .map(|row| row.single.max(row.complex))
                .fold(f64::NAN, f64::max);
        format!("{worst:.3}")
    };
    row(
        &mut s,
        "E2 largest robustness margin [°]",
        e2_worst(shipped),
        e2_worst(variant),
    );
    for a in e3::AMPLITUDES {
        let e3_row = |r: &Results| {
            let c: Vec<&e3::SteeringDeviation> = r.e3.iter().filter(|d| d.amplitude == a).collect();
            let wins = c.iter().filter(|d| d.fnn[0] < d.best[0]).count();
            format!(
                "{:.3} / {:.3} / {:.3}, lower in {wins} of {}",
                mean(c.iter().map(|d| d.fnn[0])),
                mean(c.iter().map(|d| d.fixed[0])),
                mean(c.iter().map(|d| d.best[0])),
                c.len()
            )
        };
        row(
            &mut s,
            &format!("E3 amplitude {a}: mean peak steering deviation FNN-PID / base fixed / best fixed [°]"),
            e3_row(shipped),
            e3_row(variant),
        );
    }
    let e4 = |r: &Results| format!("{:.3} / {:.3}", r.e4.rms, r.e4.max);
    row(
        &mut s,
        "E4 cross-track RMS / max [cm]",
        e4(shipped),
        e4(variant),
    );
    let e5 = |r: &Results| {
        let cm =
            |k: &[super::metrics::KeyPositionDeviation]| mean(k.iter().map(|d| d.distance * 100.0));
        format!(
            "{:.2} / {:.2} / {:.2}",
            cm(&r.e5),
            cm(&r.e5_fixed),
            cm(&r.e5_line)
        )
    };
    row(
        &mut s,
        "E5 mean key-position miss FNN-PID / fixed / FNN-PID without homing [cm]",
        e5(shipped),
        e5(variant),
    );
    for k in 0..shipped.e6.figures.len() {
        let e6 = |r: &Results| {
            let f = &r.e6.figures[k];
            format!(
                "{:.3} / {:.3}, ratio {:.2}, worse by > 10 % in {} of {}",
                f.distributions[0].p95,
                f.distributions[2].p95,
                f.p95_ratio,
                f.worse_by_10_percent,
                f.values[0].len()
            )
        };
        let f = &shipped.e6.figures[k];
        row(
            &mut s,
            &format!("E6 {} [{}]: p95 FNN-PID / best fixed", f.name, f.unit),
            e6(shipped),
            e6(variant),
        );
    }
    let e7_row = |r: &Results| {
        let (better, worse, pairs) = super::report::e7_totals(&r.e7, 2, 4);
        format!("better in {better}, worse in {worse} of {pairs}")
    };
    row(
        &mut s,
        "E7 FNN-PID against the best fixed PID, change's peak effect (> 10 %)",
        e7_row(shipped),
        e7_row(variant),
    );
    let _ = writeln!(s);
    s
}
