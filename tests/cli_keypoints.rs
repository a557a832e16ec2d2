//! `tunnel-cosim keypoints` from any folder, its table saying why a run took long, the
//! help naming E1-E6, and `closed-loop` writing what `simulate` writes (`time`, the same
//! numbers).

use std::path::Path;
use std::process::{Command, Output};

fn cosim(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn stdout(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn keypoints_runs_from_any_folder_and_says_why_a_run_took_long() {
    let elsewhere = tempfile::tempdir().unwrap();
    let text = stdout(&cosim(elsewhere.path(), &["keypoints"]));
    let runs: Vec<&str> = text
        .split("\n\n")
        .filter(|s| !s.trim().is_empty())
        .collect();
    assert_eq!(runs.len(), 2, "{text}");
    for run in &runs {
        assert!(run.contains(": finished after "), "{run}");
        assert!(
            run.contains("   at [s]  near [s]  saturated [s]  miss [cm]"),
            "{run}"
        );
        assert_eq!(
            run.lines()
                .filter(|l| l.trim_start().starts_with(char::is_numeric))
                .count(),
            10,
            "{run}"
        );
    }
    // The time near each key and with a saturated drive adds up to why a run is slow:
    // the line is there exactly when some key held the robot longer than a minute.
    for run in &runs {
        let longest = run
            .lines()
            .filter(|l| l.trim_start().starts_with(char::is_numeric))
            .filter_map(|l| l.split_whitespace().nth_back(2)?.parse::<f64>().ok())
            .fold(0.0, f64::max);
        assert_eq!(run.contains("\nwhy it took "), longest > 60.0, "{run}");
    }
    assert!(
        runs[1].contains("fixed PID") && runs[1].contains("with a saturated drive (|u| >= 0.999)"),
        "{}",
        runs[1]
    );
    // Another system, named: a copy of the shipped one.
    let copy = elsewhere.path().join("copy.ssp");
    std::fs::copy(
        tunnel_cosim::workspace_root().join("scenarios/keypoints.ssp"),
        &copy,
    )
    .unwrap();
    let other = stdout(&cosim(
        elsewhere.path(),
        &["keypoints", "--system", "copy.ssp"],
    ));
    assert_eq!(
        other.replace("copy.ssp", "X"),
        text.replace(
            &tunnel_cosim::workspace_root()
                .join("scenarios/keypoints.ssp")
                .display()
                .to_string(),
            "X"
        )
    );
}

#[test]
fn the_help_names_e1_to_e7() {
    let dir = tempfile::tempdir().unwrap();
    let help = stdout(&cosim(dir.path(), &["--help"]));
    assert!(help.contains("E1-E5, our E6"), "{help}");
    assert!(help.contains(" and E7 "), "{help}");
    assert!(!help.contains("E1-E5 through"), "{help}");
}

#[test]
fn closed_loop_writes_time_and_the_numbers_as_simulate_does() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout(&cosim(dir.path(), &["closed-loop", "--stop-time", "0.05"]));
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,x,y,theta,v,u_left,u_right,heading_error,cross_track_error,kp,ki,kd,progress,finished"
    );
    let first = lines.next().unwrap();
    assert!(first.starts_with("0.0,0.0,0.0,0.0,0.0,"), "{first}");
    assert!(
        first.ends_with(",0.0"),
        "finished as simulate writes a Boolean: {first}"
    );
    assert_eq!(lines.count(), 5);
    // Into a file, the same text.
    stdout(&cosim(
        dir.path(),
        &["closed-loop", "--stop-time", "0.05", "--output", "c.csv"],
    ));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("c.csv")).unwrap(),
        text
    );
}
