//! `tunnel-cosim simulate` runs as a user watches them: a progress bar on a terminal
//! only, a run stopped by --timeout keeping its rows under a name no complete run has
//! (exit 6), `--output -` to standard output, `--columns` by bare names for one FMU.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    tunnel_cosim::workspace_root()
}

fn scenario(name: &str) -> String {
    let p = root().join(format!("scenarios/{name}.ssp"));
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

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_run_stopped_by_timeout_keeps_its_rows_as_stopped_and_exits_6() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("run.csv"), "previous complete result\n").unwrap();
    // 900 s at 1 ms: 900,000 steps, several seconds; stopped after half a second.
    let args = [
        "simulate",
        &scenario("keypoints"),
        "--step",
        "0.001",
        "--timeout",
        "0.5",
        "--output",
        "run.csv",
    ];
    let out = cosim(d, &args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(6), "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("run.csv")).unwrap(),
        "previous complete result\n",
        "a stopped run leaves the complete result alone"
    );
    let kept = std::fs::read_to_string(d.join("run.stopped.csv")).unwrap();
    let mut lines = kept.lines();
    let width = lines.next().unwrap().split(',').count();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 100, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == width), "every row complete");
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "time rises");
    assert!(rows.last().unwrap()[0] < 900.0, "stopped before the end");
    assert!(
        err.contains("stopped by --timeout 0.5 s")
            && err.contains(&format!("the {} rows computed are in run.stopped.csv (not a complete run; run.csv untouched)", rows.len())),
        "{err}"
    );
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "no temporary file left: {names:?}");
}

#[test]
fn output_dash_is_standard_output_and_one_fmu_takes_bare_column_names() {
    let dir = tempfile::tempdir().unwrap();
    let robot = root().join("dist/TrackedRobot.fmu");
    let robot = robot.to_str().unwrap();
    let args = [
        "simulate",
        robot,
        "--param",
        "u_left=0.5",
        "--columns",
        "x,TrackedRobot.v",
    ];
    let mut args = args.to_vec();
    args.extend(["--stop-time", "0.05", "--output", "-", "--quiet"]);
    let out = cosim(dir.path(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "time,TrackedRobot.x,TrackedRobot.v");
    assert_eq!(lines.len(), 7, "{text}");
    assert!(lines[6].starts_with("0.05,"), "{text}");
    assert_eq!(stderr(&out), "", "--quiet: no summary");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no file named -"
    );
}

#[test]
fn a_stopped_run_to_standard_output_says_where_its_rows_went() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "simulate",
        &scenario("keypoints"),
        "--step",
        "0.001",
        "--timeout",
        "0.3",
        "--output",
        "-",
    ];
    let out = cosim(dir.path(), &args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(6), "{err}");
    let rows = String::from_utf8_lossy(&out.stdout).lines().count() - 1;
    assert!(rows > 10, "{rows}");
    assert!(
        err.contains(&format!(
            "; standard output got the {rows} rows computed (not a complete run)"
        )),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no file");
}

/// A terminal gets the bar once a run has taken a second (through `script`, which gives
/// the run a pseudo-terminal); a pipe never does.
#[test]
fn the_progress_bar_shows_on_a_terminal_only() {
    let dir = tempfile::tempdir().unwrap();
    let binary = env!("CARGO_BIN_EXE_tunnel-cosim");
    let run = format!(
        "{binary} simulate {} --step 0.001 --stop-time 600 --output run.csv",
        scenario("keypoints")
    );
    let piped = cosim(dir.path(), &run.split(' ').skip(1).collect::<Vec<_>>());
    assert!(piped.status.success());
    assert!(!stderr(&piped).contains("of 600 s"), "{}", stderr(&piped));
    let Ok(on_terminal) = Command::new("script")
        .args(["-qec", &run, "/dev/null"])
        .current_dir(dir.path())
        .output()
    else {
        eprintln!("skipped: no `script` to run the CLI on a pseudo-terminal");
        return;
    };
    let shown = String::from_utf8_lossy(&on_terminal.stdout).into_owned();
    assert!(on_terminal.status.success(), "{shown}");
    assert!(
        shown.contains("] t = ") && shown.contains(" of 600 s"),
        "{shown}"
    );
    assert!(shown.contains("rows written to run.csv"), "{shown}");
}

/// Ctrl-C stops a run as --timeout does: the rows computed are kept, exit 6.
#[cfg(unix)]
#[test]
fn an_interrupted_run_keeps_its_rows_too() {
    let dir = tempfile::tempdir().unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .args(["simulate", &scenario("keypoints"), "--step", "0.001"])
        .args(["--output", "run.csv"])
        .current_dir(dir.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    // SAFETY: a signal to the child this test started and has not waited for yet.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(6), "{err}");
    assert!(
        err.contains("interrupted at t = ") && err.contains("run.stopped.csv"),
        "{err}"
    );
    assert!(!dir.path().join("run.csv").exists());
    let kept = std::fs::read_to_string(dir.path().join("run.stopped.csv")).unwrap();
    assert!(kept.lines().count() > 2, "{kept}");
}
