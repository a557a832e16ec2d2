//! Systems of one's own through the CLI: an `.ssd` whose FMUs are beside it or in a
//! folder named with `--fmu`, `pack` into an `.ssp`, `info` on a system, and the README's
//! walk-through `.ssd` run as written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    tunnel_cosim::workspace_root()
}

fn cosim(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn the_shipped_ssd_runs_with_its_fmus_folder_named_and_packs_into_the_same_system() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ssd = root().join("scenarios/keypoints.ssd");
    let dist = root().join("dist");
    // Without --fmu: where it looked, and the fix.
    let out = cosim(d, &["simulate", path(&ssd), "--stop-time", "1"]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("FMU \"resources/FnnPidController.fmu\" not found (looked for ")
            && err.contains("scenarios/resources/FnnPidController.fmu, ")
            && err.contains("name its folder with --fmu DIR"),
        "{err}"
    );
    let short = ["--stop-time", "3", "--quiet", "--output"];
    let run = |system: &str, extra: &[&str], output: &str| {
        let mut args = vec!["simulate", system];
        args.extend(extra);
        args.extend(short);
        args.push(output);
        ok(&cosim(d, &args));
        std::fs::read(d.join(output)).unwrap()
    };
    let from_ssd = run(path(&ssd), &["--fmu", path(&dist)], "ssd.csv");
    let shipped = run(
        path(&root().join("scenarios/keypoints.ssp")),
        &[],
        "ssp.csv",
    );
    assert_eq!(
        from_ssd, shipped,
        "the .ssd beside dist/ runs as the shipped .ssp"
    );
    let err = ok(&cosim(
        d,
        &["pack", path(&ssd), "--fmu", path(&dist), "-o", "mine.ssp"],
    ));
    assert!(err.is_empty());
    let packed = run("mine.ssp", &[], "packed.csv");
    assert_eq!(packed, shipped, "the packed .ssp runs as the shipped one");
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(names.is_empty(), "no temporary file left: {names:?}");
}

#[test]
fn pack_refuses_sources_that_cannot_live_in_an_archive_and_its_own_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::copy(
        root().join("dist/TrackedRobot.fmu"),
        d.join("TrackedRobot.fmu"),
    )
    .unwrap();
    let ssd = r#"<?xml version="1.0"?><ssd:SystemStructureDescription version="1.0" name="up" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"><ssd:System name="up"><ssd:Elements><ssd:Component name="robot" source="../TrackedRobot.fmu"/></ssd:Elements></ssd:System></ssd:SystemStructureDescription>"#;
    std::fs::write(d.join("sub/up.ssd"), ssd).unwrap();
    let out = cosim(d, &["pack", "sub/up.ssd", "-o", "up.ssp"]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("is not a path inside an archive")
            && err.contains("resources/TrackedRobot.fmu"),
        "{err}"
    );
    std::fs::write(d.join("sub/up.ssd"), ssd.replace("../", "")).unwrap();
    std::fs::copy(d.join("TrackedRobot.fmu"), d.join("sub/TrackedRobot.fmu")).unwrap();
    let out = cosim(d, &["pack", "sub/up.ssd", "-o", "sub/TrackedRobot.fmu"]);
    assert_eq!(
        out.status.code(),
        Some(5),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    ok(&cosim(d, &["pack", "sub/up.ssd", "-o", "up.ssp"]));
    assert!(!d.join("up.ssp").is_dir() && d.join("up.ssp").is_file());
}

#[test]
fn info_on_a_system_lists_components_connectors_connections_and_bindings() {
    let dir = tempfile::tempdir().unwrap();
    let text = ok(&cosim(
        dir.path(),
        &["info", path(&root().join("scenarios/keypoints.ssp"))],
    ));
    assert!(text.starts_with("System \"keypoints\" ("), "{text}");
    assert!(
        text.contains("4 components, ") && text.contains(" parameter bindings"),
        "{text}"
    );
    assert!(
        text.contains("keypoints.ssp: resources/TrackedRobot.fmu"),
        "{text}"
    );
    assert!(text.contains("inputs: u_left, u_right"), "{text}");
    assert!(
        text.contains("  controller.u_left → robot.u_left\n"),
        "{text}"
    );
    assert!(text.contains("  terrain.seed = 7\n"), "{text}");
    assert!(
        text.contains("stop 900 s, step 0.01 s, algorithm jacobi"),
        "{text}"
    );
}

/// The `.ssd` of the README's "Systems of your own", run and packed as it says.
#[cfg(unix)]
#[test]
fn the_readme_walk_through_system_runs_as_written() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = &readme[readme.find("### Systems of your own").expect("the section")..];
    let start = section.find("```xml\n").unwrap() + "```xml\n".len();
    let ssd = &section[start..start + section[start..].find("```").unwrap()];
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("mine.ssd"), ssd).unwrap();
    std::os::unix::fs::symlink(root().join("dist"), d.join("dist")).unwrap();
    ok(&cosim(
        d,
        &[
            "simulate", "mine.ssd", "--fmu", "dist", "--output", "mine.csv", "-q",
        ],
    ));
    let result = tunnel_cosim::master::ResultFile::read(&d.join("mine.csv")).unwrap();
    assert_eq!(result.rows(), 2001, "20 s at the annotation's 10 ms");
    let x = result.column("robot.x").unwrap();
    assert!(
        x.last().unwrap() > &5.0,
        "the robot drove along the route: x = {:?}",
        x.last()
    );
    ok(&cosim(
        d,
        &["pack", "mine.ssd", "--fmu", "dist", "-o", "mine.ssp"],
    ));
    let text = ok(&cosim(d, &["info", "mine.ssp"]));
    assert!(text.contains("controller.fnn_enabled = false"), "{text}");
}
