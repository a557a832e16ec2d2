//! Looking at a result without Python: `tunnel-cosim summary` and `plot` on a run of
//! `simulate`.

use std::path::Path;
use std::process::{Command, Output};

fn cosim(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// A 2 s run of the robot alone, driving a curve: `run.csv` in `dir`.
fn robot_run(dir: &Path) {
    let robot = tunnel_cosim::workspace_root().join("dist/TrackedRobot.fmu");
    let out = cosim(
        dir,
        &[
            "simulate",
            robot.to_str().unwrap(),
            "--param",
            "u_left=0.5",
            "--param",
            "u_right=0.8",
            "--stop-time",
            "2",
            "--output",
            "run.csv",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn summary_gives_rows_span_and_each_columns_final_and_extremes() {
    let dir = tempfile::tempdir().unwrap();
    robot_run(dir.path());
    let out = cosim(
        dir.path(),
        &[
            "summary",
            "run.csv",
            "--columns",
            "TrackedRobot.x,TrackedRobot.v",
        ],
    );
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "run.csv: 201 rows, time from 0 to 2", "{text}");
    assert_eq!(lines.len(), 4, "{text}");
    // The figures are the file's: its last row, and the extremes of the column.
    let file = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let header: Vec<&str> = file.lines().next().unwrap().split(',').collect();
    let v = header.iter().position(|h| *h == "TrackedRobot.v").unwrap();
    let speeds: Vec<f64> = file
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(v).unwrap().parse().unwrap())
        .collect();
    let figures: Vec<f64> = lines[3]
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    let max = speeds.iter().cloned().fold(f64::MIN, f64::max);
    let expected = [*speeds.last().unwrap(), 0.0, max];
    for (shown, exact) in figures.iter().zip(expected) {
        assert!(
            (shown - exact).abs() <= 5e-7 * exact.abs().max(1.0),
            "{text}"
        );
    }
    assert!(lines[3].starts_with("TrackedRobot.v "), "{text}");
    let out = cosim(
        dir.path(),
        &["summary", "run.csv", "--columns", "TrackedRobot.vv"],
    );
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("no column \"TrackedRobot.vv\" (did you mean \"TrackedRobot.v\"?)"));
}

#[test]
fn plot_writes_png_and_svg_of_the_columns_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    robot_run(d);
    let out = cosim(
        d,
        &[
            "plot",
            "run.csv",
            "--columns",
            "TrackedRobot.x,TrackedRobot.y",
            "--output",
            "xy.svg",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(d.join("xy.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("TrackedRobot.y"),
        "{}",
        &svg[..200.min(svg.len())]
    );
    let out = cosim(
        d,
        &[
            "plot",
            "run.csv",
            "--x",
            "TrackedRobot.x",
            "--columns",
            "TrackedRobot.y",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(d.join("run.png")).unwrap();
    assert_eq!(
        &png[..8],
        b"\x89PNG\r\n\x1a\n",
        "the default picture is <result>.png"
    );
    // Ten columns: too many to plot unasked.
    let out = cosim(d, &["plot", "run.csv"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("choose some with --columns"));
    let out = cosim(
        d,
        &[
            "plot",
            "run.csv",
            "--columns",
            "TrackedRobot.x",
            "--output",
            "x.jpg",
        ],
    );
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("must end in .png or .svg"));
}
