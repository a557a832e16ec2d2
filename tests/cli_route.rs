//! Your own tunnel (issue 25, item 1): a route file with five key positions runs from any
//! folder with one command, starts on its first point and prints the miss at each key
//! position; a run that starts far off its route says so; `simulate` with only
//! `controller.route_file` set warns in the same words.

use std::path::Path;
use std::process::{Command, Output};

const ROUTE: &str = "# a tunnel of our own: x, y in metres, key 1 = inspection stop\n\
                     x,y,key\n0,0,1\n6,0,0\n12,0,1\n12,6,1\n4,6,1\n4,12,1\n";

fn tunnel_cosim(folder: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .current_dir(folder)
        .args(args)
        .output()
        .unwrap()
}

/// The table's rows: (key position, miss in cm).
fn misses(stdout: &str) -> Vec<(String, f64)> {
    stdout
        .lines()
        .skip_while(|l| !l.contains("miss [cm]"))
        .skip(1)
        .take_while(|l| !l.starts_with("while driving"))
        .map(|l| {
            let fields: Vec<&str> = l.split_whitespace().collect();
            (
                fields[1..3].join(" "),
                fields.last().unwrap().parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_route_file_runs_from_any_folder_and_prints_the_misses() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tunnel.csv"), ROUTE).unwrap();
    let out = tunnel_cosim(dir.path(), &["route", "tunnel.csv"]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("FNN-PID: finished after"), "{stdout}");
    let rows = misses(&stdout);
    let keys: Vec<&str> = rows.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "(0.0, 0.0)",
            "(12.0, 0.0)",
            "(12.0, 6.0)",
            "(4.0, 6.0)",
            "(4.0, 12.0)"
        ],
        "the five marked key positions, not the pass-through (6, 0): {stdout}"
    );
    for (key, miss) in &rows {
        assert!(*miss < 2.0, "{key} missed by {miss} cm: {stdout}");
    }
    assert!(
        !stderr.contains("starts"),
        "a route run starts on the route: {stderr}"
    );
}

#[test]
fn starting_far_off_the_route_warns() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tunnel.csv"), ROUTE).unwrap();
    let out = tunnel_cosim(
        dir.path(),
        &[
            "route",
            "tunnel.csv",
            "--param",
            "robot.x0=3",
            "--param",
            "robot.y0=4",
            "--stop-time",
            "5",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("the robot starts 5.00 m from its route's first point (0, 0)"),
        "{stderr}"
    );
    // The same words from a plain simulate of the shipped system with only the file set.
    let scenario = tunnel_cosim::workspace_root().join("scenarios/keypoints.ssp");
    let out = tunnel_cosim(
        dir.path(),
        &[
            "simulate",
            scenario.to_str().unwrap(),
            "--param",
            "controller.route_file=tunnel.csv",
            "--stop-time",
            "1",
            "--output",
            "run.csv",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("the robot starts 42.56 m from its route's first point (0, 0)"),
        "{stderr}"
    );
}

#[test]
fn a_broken_route_file_is_a_broken_input_and_a_missing_one_a_file_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.csv"), "0,0\n1,x\n").unwrap();
    let out = tunnel_cosim(dir.path(), &["route", "bad.csv"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.csv: line 2"));
    let out = tunnel_cosim(dir.path(), &["route", "missing.csv"]);
    assert_eq!(out.status.code(), Some(5));
    // A missing system is named before any "the same run" line suggests a run.
    std::fs::write(dir.path().join("good.csv"), "x,y\n0,0\n5,0\n").unwrap();
    let out = tunnel_cosim(
        dir.path(),
        &["route", "good.csv", "--system", "missing.ssp"],
    );
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.ssp does not exist"));
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}
