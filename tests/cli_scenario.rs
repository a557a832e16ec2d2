//! `tunnel-cosim simulate keypoints.ssp --scenario faults.yaml` (issue 22): each event
//! takes effect at its communication point, seen in the affected variable before and
//! after (a tunable parameter, a connected input biased and overridden, a ramp between
//! grid points), the result's header lists the events, and broken scenarios are refused
//! with exit 3 and the reason.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn keypoints() -> String {
    let p = tunnel_cosim::workspace_root().join("scenarios/keypoints.ssp");
    assert!(p.is_file(), "run `cargo run --release -p fmu-pack` first");
    p.display().to_string()
}

fn cosim(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

const FAULTS: &str = "\
description: faults on the keypoints route
defaults: {model: robot}
events:
  - {time: 2, variable: drive_gain_left, action: override, value: 0.7}
  - {time: 3, variable: slip_left, action: bias, value: 0.1, duration: 1}
  - {time: 4.005, variable: motor_time_constant, action: ramp, value: 0.3, duration: 1}
  - {time: 5, variable: u_left, action: override, value: 0.2, duration: 0.5}
  - {time: 6, variable: motor_time_constant, action: reset}
  - {time: 9, variable: drive_gain_right, action: override, value: 0.5}
";

const COLUMNS: &str = "robot.drive_gain_left,robot.motor_time_constant,robot.slip_left,terrain.slip_left,robot.u_left,controller.u_left,robot.drive_gain_right";

/// The header comments, the column names and the rows of a result.
fn read(path: &Path) -> (Vec<String>, Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let comments = text
        .lines()
        .filter_map(|l| l.strip_prefix("# "))
        .map(str::to_owned)
        .collect();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let names = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (comments, names, rows)
}

fn run_faults(dir: &Path) -> (Output, PathBuf) {
    std::fs::write(dir.join("faults.yaml"), FAULTS).unwrap();
    let out = cosim(
        dir,
        &[
            "simulate",
            &keypoints(),
            "--scenario",
            "faults.yaml",
            "--stop-time",
            "8",
            "--columns",
            COLUMNS,
            "--output",
            "run.csv",
            "--quiet",
        ],
    );
    (out, dir.join("run.csv"))
}

#[test]
fn each_event_takes_effect_at_its_communication_point() {
    let dir = tempfile::tempdir().unwrap();
    let (out, csv) = run_faults(dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let (comments, names, rows) = read(&csv);
    let col = |name: &str| names.iter().position(|n| n == name).unwrap();
    // The row at time t holds what the FMUs held after the step that ended at t: a change
    // at communication point p shows from the row of p + h on.
    let at = |t: f64| {
        rows.iter()
            .find(|r| (r[0] - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no row at {t}"))
    };
    let value = |t: f64, name: &str| at(t)[col(name)];

    // A tunable parameter: 1 until the step from t = 2, then 0.7.
    assert_eq!(value(2.0, "robot.drive_gain_left"), 1.0);
    assert_eq!(value(2.01, "robot.drive_gain_left"), 0.7);
    assert_eq!(value(8.0, "robot.drive_gain_left"), 0.7);

    // A connected input biased for 1 s: the robot's slip input is the terrain's output of
    // the row before (Jacobi: each hop a step), plus 0.1 from the step at t = 3 to the one
    // at t = 4, released bit for bit after.
    let previous = |t: f64| value(t - 0.01, "terrain.slip_left");
    for (t, bias) in [
        (2.5, 0.0),
        (3.0, 0.0),
        (3.01, 0.1),
        (3.5, 0.1),
        (4.0, 0.1),
        (4.01, 0.0),
        (6.0, 0.0),
    ] {
        let slip = value(t, "robot.slip_left");
        if bias == 0.0 {
            assert_eq!(slip, previous(t), "slip at {t}");
        } else {
            assert!(
                (slip - previous(t) - bias).abs() < 1e-15,
                "slip at {t}: {slip} vs {}",
                previous(t)
            );
        }
    }

    // A ramp asked for between two points (4.005) starts at the next one, 4.01, and goes
    // from 0.1 to 0.3 over 1 s; the reset at 6 gives the FMU's own 0.1 back.
    assert_eq!(value(4.01, "robot.motor_time_constant"), 0.1);
    for t in [4.02, 4.51, 5.0, 5.01] {
        let expected = 0.1 + 0.2 * ((t - 0.01 - 4.01) / 1.0);
        let got = value(t, "robot.motor_time_constant");
        assert!(
            (got - expected).abs() < 1e-9,
            "ramp at {t}: {got}, expected {expected}"
        );
    }
    assert!((value(5.5, "robot.motor_time_constant") - 0.3).abs() < 1e-15);
    assert!((value(6.0, "robot.motor_time_constant") - 0.3).abs() < 1e-15);
    assert_eq!(value(6.01, "robot.motor_time_constant"), 0.1);

    // A connected input overridden for 0.5 s: the controller's command replaced by 0.2,
    // then the connection again.
    assert_eq!(value(5.0, "robot.u_left"), value(4.99, "controller.u_left"));
    for t in [5.01, 5.25, 5.5] {
        assert_eq!(value(t, "robot.u_left"), 0.2, "u_left at {t}");
    }
    assert_eq!(value(5.51, "robot.u_left"), value(5.5, "controller.u_left"));
    assert_ne!(value(5.51, "robot.u_left"), 0.2);

    // After the stop time: never applied, said so.
    assert_eq!(value(8.0, "robot.drive_gain_right"), 1.0);

    // The header says what the scenario did; stderr says what did not apply as written.
    assert!(
        comments[0].contains("faults.yaml: faults on the keypoints route"),
        "{comments:?}"
    );
    assert_eq!(comments.len(), 7, "{comments:?}");
    assert!(
        comments[1].starts_with("event 1 at t = 2 s: robot.drive_gain_left override 0.7"),
        "{comments:?}"
    );
    assert!(
        comments[2].contains("robot.slip_left bias 0.1 for 1 s"),
        "{comments:?}"
    );
    assert!(
        comments[3].contains("between communication points: applied at the next one, t = 4.01 s"),
        "{comments:?}"
    );
    assert!(comments[6].contains("never applied"), "{comments:?}");
    assert!(err.contains("applied at the next one, t = 4.01 s"), "{err}");
    assert!(
        err.contains("event 6 at t = 9 s") && err.contains("never applied"),
        "{err}"
    );
}

#[test]
fn the_result_with_a_scenario_reads_back_in_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = run_faults(dir.path());
    assert!(out.status.success());
    let summary = cosim(dir.path(), &["summary", "run.csv"]);
    assert!(
        summary.status.success(),
        "{}",
        String::from_utf8_lossy(&summary.stderr)
    );
    assert!(String::from_utf8_lossy(&summary.stdout).contains("robot.drive_gain_left"));
}

#[test]
fn broken_scenarios_are_refused_with_exit_3_and_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        ("events: [{time: 1, model: robt, variable: x0, action: reset}]", "did you mean \"robot\""),
        ("events: [{time: 1, model: robot, variable: drive_gain_lft, action: reset}]", "drive_gain_left"),
        ("events: [{time: 1, model: robot, variable: track_gauge, action: override, value: 0.6}]", "fixed parameter cannot change"),
        ("events: [{time: 1, model: robot, variable: x, action: override, value: 0.6}]", "not an input or a tunable parameter"),
        ("events: [{time: 1, model: robot, variable: drive_gain_left, action: override, value: 5}]", "above the variable's maximum"),
        ("events: [{time: 1, model: robot, variable: drive_gain_left, action: overide, value: 1}]", "did you mean \"override\""),
    ];
    for (text, expected) in cases {
        std::fs::write(d.join("bad.yaml"), text).unwrap();
        let out = cosim(
            d,
            &[
                "simulate",
                &keypoints(),
                "--scenario",
                "bad.yaml",
                "--stop-time",
                "1",
                "--output",
                "run.csv",
            ],
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{text}: {err}");
        assert!(err.contains(expected), "{text}: {err}");
        assert!(err.contains("bad.yaml"), "{text}: {err}");
        assert!(
            !d.join("run.csv").exists(),
            "{text}: no result of a refused run"
        );
    }
    let out = cosim(
        d,
        &[
            "simulate",
            &keypoints(),
            "--scenario",
            "missing.yaml",
            "--stop-time",
            "1",
            "--output",
            "run.csv",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(5), "{err}");
    assert!(err.contains("missing.yaml"), "{err}");
    // The scenario is an input of the run: --output naming it is refused.
    std::fs::write(d.join("ok.yaml"), "events: []").unwrap();
    let out = cosim(
        d,
        &[
            "simulate",
            &keypoints(),
            "--scenario",
            "ok.yaml",
            "--stop-time",
            "1",
            "--output",
            "ok.yaml",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(5),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("ok.yaml")).unwrap(),
        "events: []"
    );
}

/// The done-when: `simulate keypoints.ssp --scenario faults.yaml` (the shipped
/// one) applies each event at its time, plant and sensor faults alike.
#[test]
fn the_shipped_faults_scenario_applies_each_event_at_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let faults = tunnel_cosim::workspace_root().join("scenarios/faults.yaml");
    let columns = "robot.drive_gain_left,robot.slip_scale_left,robot.slip_scale_right,robot.motor_time_constant,sensors.fault_signal,sensors.fault_bias,sensors.fault_stuck,sensors.fault_dropout,sensors.theta,sensors.theta_measured,sensors.x,sensors.x_measured";
    let out = cosim(
        dir.path(),
        &[
            "simulate",
            &keypoints(),
            "--scenario",
            &faults.display().to_string(),
            "--stop-time",
            "170",
            "--columns",
            columns,
            "--output",
            "run.csv",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (comments, names, rows) = read(&dir.path().join("run.csv"));
    assert_eq!(comments.len(), 1 + 8, "{comments:?}");
    let col = |name: &str| names.iter().position(|n| n == name).unwrap();
    let row = |t: f64| {
        rows.iter()
            .position(|r| (r[0] - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no row at {t}"))
    };
    let value = |t: f64, name: &str| rows[row(t)][col(name)];
    // Before and after each event's communication point (a change at t shows from the
    // row of t + h on).
    for (t, name, before, after) in [
        (20.0, "robot.drive_gain_left", 1.0, 0.7),
        (40.0, "robot.slip_scale_left", 1.0, 2.0),
        (40.0, "robot.slip_scale_right", 1.0, 2.0),
        (80.0, "robot.slip_scale_left", 2.0, 1.0),
        (90.0, "sensors.fault_signal", 1.0, 4.0),
        (90.0, "sensors.fault_bias", 0.0, 0.0174533),
        (120.0, "sensors.fault_stuck", 0.0, 1.0),
        (122.0, "sensors.fault_stuck", 1.0, 0.0),
        (150.0, "sensors.fault_dropout", 0.0, 0.2),
        (160.0, "sensors.fault_dropout", 0.2, 0.0),
    ] {
        assert_eq!(value(t, name), before, "{name} before {t}");
        assert_eq!(value(t + 0.01, name), after, "{name} after {t}");
    }
    assert_eq!(value(60.01, "robot.motor_time_constant"), 0.1);
    assert!((value(65.01, "robot.motor_time_constant") - 0.2).abs() < 1e-9);
    assert!((value(75.0, "robot.motor_time_constant") - 0.3).abs() < 1e-15);
    // The sensor faults in what the controller sees: the heading bias from the step at
    // 90 s (a row's measurement is of the input that row shows, plus noise of 0.002 rad
    // σ), the heading stuck from 120 to 122 s, x never faulted.
    let error = |t: f64| value(t, "sensors.theta_measured") - value(t, "sensors.theta");
    let mean = |from: f64, to: f64| {
        let ks: Vec<usize> = (row(from)..row(to)).collect();
        ks.iter().map(|&k| error(rows[k][0])).sum::<f64>() / ks.len() as f64
    };
    assert!(mean(80.0, 90.0).abs() < 0.002, "{}", mean(80.0, 90.0));
    assert!(
        (mean(95.0, 115.0) - 0.0174533).abs() < 0.002,
        "{}",
        mean(95.0, 115.0)
    );
    let stuck = value(120.01, "sensors.theta_measured");
    assert_eq!(
        stuck,
        value(120.0, "sensors.theta_measured"),
        "stuck at its value when the fault came on"
    );
    assert!((row(120.01)..=row(122.0)).all(|k| rows[k][col("sensors.theta_measured")] == stuck));
    assert_ne!(value(122.01, "sensors.theta_measured"), stuck);
    // The dropout: about a fifth of the heading samples repeat the one before, none before.
    let repeats = |from: f64, to: f64| {
        (row(from)..row(to))
            .filter(|&k| {
                rows[k][col("sensors.theta_measured")] == rows[k - 1][col("sensors.theta_measured")]
            })
            .count()
    };
    assert_eq!(repeats(140.0, 150.0), 0);
    let lost = repeats(150.02, 160.0);
    assert!(
        (100..=300).contains(&lost),
        "{lost} of 998 heading samples lost at p = 0.2"
    );
    assert_eq!(
        (row(150.0)..row(160.0))
            .filter(
                |&k| rows[k][col("sensors.x_measured")] == rows[k - 1][col("sensors.x_measured")]
            )
            .count(),
        0,
        "x is not faulted"
    );
}

/// A change of a direct-feedthrough component's input reaches its consumers at the
/// event's own point: with `latency` 0 the Sensors feed the heading straight through, and
/// a bias on their `theta` input is in the controller's heading input from the step at
/// 2 s on (the outputs are settled again after the event), not a step later.
#[test]
fn an_event_on_a_feedthrough_input_reaches_the_consumer_at_its_point() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bias.yaml"),
        "events: [{time: 2, model: sensors, variable: theta, action: bias, value: 0.5}]",
    )
    .unwrap();
    let out = cosim(
        dir.path(),
        &[
            "simulate",
            &keypoints(),
            "--scenario",
            "bias.yaml",
            "--param",
            "sensors.latency=0",
            "--param",
            "sensors.heading_noise=0",
            "--stop-time",
            "3",
            "--columns",
            "robot.theta,controller.theta",
            "--output",
            "run.csv",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (_, names, rows) = read(&dir.path().join("run.csv"));
    let (robot, controller) = (
        names.iter().position(|n| n == "robot.theta").unwrap(),
        names.iter().position(|n| n == "controller.theta").unwrap(),
    );
    let row = |t: f64| rows.iter().position(|r| (r[0] - t).abs() < 1e-9).unwrap();
    // The row at t holds the controller's input of the step from t − h, the robot's
    // heading at t − h passed straight through, plus the bias from the step at 2 s.
    for t in [1.5, 2.0, 2.01, 2.5, 3.0] {
        let (k, bias) = (row(t), if t > 2.0 { 0.5 } else { 0.0 });
        let expected = rows[k - 1][robot] + bias;
        assert_eq!(rows[k][controller], expected, "t = {t}");
    }
}

#[test]
fn under_step_control_events_land_on_their_points() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("faults.yaml"), FAULTS).unwrap();
    let keypoints = keypoints();
    let run = |name: &str, extra: &[&str]| {
        let mut args = vec![
            "simulate",
            keypoints.as_str(),
            "--scenario",
            "faults.yaml",
            "--stop-time",
            "10",
            "--algorithm",
            "jacobi",
            "--columns",
            COLUMNS,
            "--output",
            name,
            "--quiet",
        ];
        args.extend(extra);
        let out = cosim(dir.path(), &args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        read(&dir.path().join(name))
    };
    let (_, names, fixed) = run("fixed.csv", &[]);
    // Every step held at the fixed step: the fixed-step run, bit for bit.
    let held_at_step = ["--step-control", "--tolerance", "1e9", "--max-step", "0.01"];
    let (_, _, held) = run("held.csv", &held_at_step);
    assert_eq!(held, fixed);
    // A controlled step lands on each event's point: the drive gain is 1 in the row at
    // t = 2 s (the event applies before the step from there) and 0.7 in the next.
    let controlled = [
        "--step-control",
        "--tolerance",
        "1e-2",
        "--min-step",
        "1e-3",
        "--record-steps",
    ];
    let (comments, _, rows) = run("controlled.csv", &controlled);
    assert!(comments.iter().any(|c| c.contains("event 1 at t = 2 s")));
    let gain = names
        .iter()
        .position(|n| n == "robot.drive_gain_left")
        .unwrap();
    let at = rows
        .iter()
        .position(|r| r[0] == 2.0)
        .expect("a row at t = 2 s");
    assert!(
        rows[at + 1][0] < 2.01,
        "a step after the event shorter than the grid's"
    );
    assert_eq!((rows[at][gain], rows[at + 1][gain]), (1.0, 0.7));
    assert!(rows.iter().any(|r| r[0] == 9.0), "the last event's point");
}
