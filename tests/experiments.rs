//! The experiments pipeline end to end on the packaged scenarios: every file the report
//! promises is written, with the rows each table needs, and the report carries every
//! section with a verdict per row. (The figures themselves are the report's business;
//! the metrics have their own known-answer tests in `crates/experiments/src/metrics.rs`.)

use tunnel_cosim::experiments::{run, Config};

#[test]
fn experiments_write_every_table_plot_and_the_report() {
    let root = tunnel_cosim::workspace_root();
    let results = tempfile::tempdir().unwrap();
    let config = Config {
        scenarios: root.join("scenarios"),
        results: results.path().to_owned(),
        threads: 0,
        step: 0.01,
        seed: 1,
        e6_plants: 4,
        e7_seeds: 2,
        overrides: Vec::new(),
    };
    let r = run(&config)
        .expect("E1-E5 run (needs `cargo run --release -p fmu-pack` first; tools/test does)");

    let lines = |name: &str| {
        std::fs::read_to_string(results.path().join(name))
            .unwrap()
            .lines()
            .count()
    };
    assert_eq!(lines("e1_gain_sweep.csv"), 11, "header + 10 swept values");
    assert_eq!(
        lines("e2_robustness_margin.csv"),
        11,
        "header + 10 distances"
    );
    assert_eq!(
        lines("e3_steering_deviation.csv"),
        33,
        "header + 2 amplitudes x 2 interferences x 2 scenes x 4 controllers"
    );
    assert_eq!(lines("e4_complex_trajectory.csv"), 2);
    assert_eq!(
        lines("e5_key_positions.csv"),
        11,
        "header + 10 key positions"
    );
    assert_eq!(
        lines("e6_runs.csv"),
        1 + 4 * 5 * 3,
        "header + 4 plants x (4 straight + 1 keypoints) x 3 controllers"
    );
    assert_eq!(
        lines("e6_distributions.csv"),
        1 + 3 * 3,
        "header + 3 figures x 3 controllers"
    );
    assert_eq!(
        lines("e6_figures.csv"),
        1 + 4 * 5 * 3,
        "header + a row per run"
    );
    assert_eq!(
        lines("e7_runs.csv"),
        1 + 2 * 4 * 4 * 2,
        "header + 2 routes x 4 changes x 4 controllers x 2 seeds"
    );
    assert_eq!(lines("e7_summary.csv"), 1 + 2 * 4 * 4);
    for stem in [
        "fig6_steering_deviation",
        "fig4_kd_correction",
        "fig7_complex_trajectory",
        "table4_key_positions",
        "e6_robustness",
        "e7_changes",
    ] {
        let png = std::fs::read(results.path().join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png is a PNG");
        let svg = std::fs::read_to_string(results.path().join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("polyline"),
            "{stem}.svg has its lines"
        );
    }
    let report = std::fs::read_to_string(results.path().join("REPORT.md")).unwrap();
    for section in [
        "## Summary",
        "## E1 (Table 2)",
        "## E2 (Table 3)",
        "## E3 (Fig. 6)",
        "## E4 (Fig. 7)",
        "## E5 (Table 4)",
        "## E6",
        "## E7",
        "- Verdict against the best fixed PID tuned on the nominal plant",
        "- E7, plant changed during the run",
    ] {
        assert!(report.contains(section), "REPORT.md lacks {section}");
    }
    // Every row of Tables 2, 3 (two scenes) and 4, and of the Fig. 6 band, carries verdicts.
    let section = |from: &str, to: &str| {
        report[report.find(from).unwrap()..report.find(to).unwrap()].to_string()
    };
    let verdicts =
        |text: &str| text.matches("| meets |").count() + text.matches("| **misses** |").count();
    assert_eq!(verdicts(&section("## E1", "## E2")), 10, "Table 2");
    assert_eq!(verdicts(&section("## E2", "## E3")), 20, "Table 3");
    assert_eq!(verdicts(&section("## E5", "Ours: maximum")), 10, "Table 4");
    let e3 = section("## E3", "## E4");
    assert_eq!(
        e3.lines()
            .filter(|l| l.starts_with("| continuous") || l.starts_with("| intermittent"))
            .count(),
        8,
        "4 cases at each of 2 amplitudes"
    );
    // E6's verdict table has a row per figure, and each controller ran every run of the list.
    let e6 = &report[report.find("## E6").unwrap()..];
    assert_eq!(
        e6.matches("| meets |").count() + e6.matches("| **misses** |").count(),
        6,
        "2 verdicts per figure"
    );
    assert!(r
        .e6
        .figures
        .iter()
        .all(|f| f.values.iter().all(|v| v.len() == f.values[0].len())));
    // Each E3 pair ran the two controllers on the same seed: the fixed PID keeps its gains
    // and the FNN-PID's differ, so the two rows cannot be the same run twice.
    assert!(r.e3.iter().all(|d| d.fnn != d.fixed));
    // E7: a changed run and its unchanged twin are the same run up to the change (the
    // plotted effect is exactly 0 before it), and a 1° heading bias moves every
    // controller's robot by millimetres.
    for case in &r.e7.cases {
        for series in &case.plot {
            assert!(
                series.iter().any(|&(t, _)| t > 0.0),
                "{} {}",
                case.route,
                case.change
            );
            assert!(series
                .iter()
                .filter(|&&(t, _)| t < 0.0)
                .all(|&(_, d)| d == 0.0));
        }
    }
    let bias = r.e7.cases.iter().filter(|c| c.change == "heading_bias");
    assert!(bias
        .flat_map(|c| c.figures.iter().flatten())
        .all(|f| f.effect_cm > 0.1));
    assert!(r.files.iter().all(|f| f.starts_with(results.path())));
}
