//! The `tunnel-cosim` executable as a user meets it when something is wrong: one test per
//! exit code class of the README (1 validate found problems, 2 usage, 3 a broken input,
//! 4 the simulation failed, 5 a file error; 6, a stopped run, is in `tests/cli_runs.rs`),
//! each message naming the file the user gave, where in it, and the fix, never a
//! temporary path, and an FMU's error printed once.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    tunnel_cosim::workspace_root()
}

/// Runs the CLI in `dir`: exit code, stderr.
fn cosim(dir: &Path, args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tunnel-cosim"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A folder with the shipped FMUs and `straight.ssd` naming them by the path the
/// scenario writes (`resources/X.fmu`): they are found by file name beside it.
fn system_folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for m in robot_models::registry::fmus().iter().map(|f| f.identifier) {
        let fmu = root().join(format!("dist/{m}.fmu"));
        assert!(fmu.is_file(), "run `cargo run --release -p fmu-pack` first");
        std::fs::copy(fmu, dir.path().join(format!("{m}.fmu"))).unwrap();
    }
    std::fs::copy(
        root().join("scenarios/straight.ssd"),
        dir.path().join("straight.ssd"),
    )
    .unwrap();
    dir
}

/// `straight.ssd` of `dir` with `from` replaced by `to` (the first time it occurs, or
/// the `nth` time, counted from 0), written as `name`; the 1-based line of the change.
fn edited(dir: &Path, name: &str, from: &str, to: &str, nth: usize) -> usize {
    let text = std::fs::read_to_string(dir.join("straight.ssd")).unwrap();
    let (at, _) = text
        .match_indices(from)
        .nth(nth)
        .unwrap_or_else(|| panic!("{from:?} not in straight.ssd"));
    let edited = format!("{}{to}{}", &text[..at], &text[at + from.len()..]);
    std::fs::write(dir.join(name), edited).unwrap();
    text[..at].matches('\n').count() + 1
}

fn assert_no_temporary_path(message: &str) {
    let temporary = std::env::temp_dir().display().to_string();
    assert!(
        !message.contains(&format!("{temporary}/tunnel-cosim"))
            && !message.contains(".tunnel-cosim-check")
            && !message.contains(".partial"),
        "a temporary path in: {message}"
    );
}

#[test]
fn usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err) = cosim(dir.path(), &["simulate"]);
    assert_eq!(code, 2, "{err}");
    let (code, err) = cosim(
        dir.path(),
        &["simulate", "x.ssp", "--algorithm", "gauss-sidel"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("gauss-seidel"), "clap names the values: {err}");
    let (code, err) = cosim(dir.path(), &["simulate", "x.ssp", "--fmu", "dist"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--fmu names folders of an .ssd's FMUs; x.ssp is no .ssd"),
        "{err}"
    );
}

#[test]
fn validate_exits_1_when_it_finds_problems() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("NoBinary.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    std::io::Write::write_all(
        &mut zip,
        std::fs::read(root().join("modelDescription/TrackedRobot.xml"))
            .unwrap()
            .as_slice(),
    )
    .unwrap();
    zip.finish().unwrap();
    let (code, err) = cosim(dir.path(), &["validate", "NoBinary.fmu"]);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn broken_system_files_exit_3_with_the_line_column_and_closest_name() {
    let dir = system_folder();
    let d = dir.path();
    let (code, err) = cosim(d, &["simulate", "straight.ssd", "--stop-time", "0.1"]);
    assert_eq!(code, 0, "FMUs beside the .ssd by file name: {err}");

    // A misspelled element between two good ones (serde said "duplicate field").
    let line = edited(d, "element.ssd", "<ssd:Connection ", "<ssd:Conection ", 1);
    let (code, err) = cosim(d, &["simulate", "element.ssd"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains(&format!("element.ssd:{line}:7: <Connections> has no element <Conection> (did you mean \"Connection\"?)")),
        "{err}"
    );
    // A misspelled attribute (read as a connection to the system's own connectors).
    let line = edited(d, "attribute.ssd", "startElement=", "startElemnt=", 0);
    let (code, err) = cosim(d, &["simulate", "attribute.ssd"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains(&format!("attribute.ssd:{line}:"))
            && err.contains(
                "<Connection> has no attribute \"startElemnt\" (did you mean \"startElement\"?)"
            ),
        "{err}"
    );
    // A value of the wrong type: the element and where it is.
    let line = edited(d, "value.ssd", "stopTime=\"60\"", "stopTime=\"sixty\"", 0);
    let (code, err) = cosim(d, &["simulate", "value.ssd"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains(&format!("value.ssd:{line}:")) && err.contains("<DefaultExperiment>"),
        "{err}"
    );
    // Unknown components, connectors.
    edited(
        d,
        "component.ssd",
        "endElement=\"robot\"",
        "endElement=\"robt\"",
        0,
    );
    let (code, err) = cosim(d, &["simulate", "component.ssd"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("no component \"robt\" (did you mean \"robot\"?)"),
        "{err}"
    );
    edited(
        d,
        "connector.ssd",
        "<ssd:Connector name=\"u_left\"",
        "<ssd:Connector name=\"u_lef\"",
        0,
    );
    let (code, err) = cosim(d, &["simulate", "connector.ssd"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("has no variable \"u_lef\" (did you mean \"u_left\"?)"),
        "{err}"
    );
}

#[test]
fn broken_parameters_exit_3_naming_the_file_inside_the_archive() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = root().join("scenarios/keypoints.ssp");
    let ssp = ssp.to_str().unwrap();
    let short = ["--stop-time", "0.1", "--output", "out.csv"];
    let run = |param: &str| {
        let mut args = vec!["simulate", ssp, "--param", param];
        args.extend(short);
        cosim(dir.path(), &args)
    };
    let (code, err) = run("controller.fnn_enable=true");
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("keypoints.ssp: resources/FnnPidController.fmu has no variable \"fnn_enable\" (did you mean \"fnn_enabled\"?)"),
        "{err}"
    );
    assert_no_temporary_path(&err);
    let (code, err) = run("controler.fnn_enabled=true");
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("(did you mean \"controller\"?)"), "{err}");
    let (code, err) = run("robot.track_gauge=-1");
    assert_eq!(
        code, 3,
        "an out-of-range parameter is the input's fault: {err}"
    );
    assert!(
        err.contains("track_gauge = -1: below the variable's minimum"),
        "{err}"
    );
    // A file a parameter names that is not there: the FMU refuses its initialization.
    let (code, err) = run("controller.route=no_such_route.csv");
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("no_such_route.csv"), "{err}");
    assert_eq!(err.lines().count(), 1, "said once: {err}");
    let mut args = vec!["simulate", ssp, "--columns", "robot.x,robot.yy"];
    args.extend(short);
    let (code, err) = cosim(dir.path(), &args);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("has no variable \"yy\" (did you mean \"y\"?)"),
        "{err}"
    );
    assert!(!dir.path().join("out.csv").exists());
}

#[test]
fn an_fmu_failing_in_a_step_exits_4_and_its_error_is_printed_once() {
    let dir = system_folder();
    let d = dir.path();
    // x · 1e308 overflows once the robot passes x = 1.8 m: the terrain refuses inf.
    let connection = r#"<ssd:Connection startElement="robot" startConnector="x" endElement="terrain" endConnector="x"/>"#;
    edited(
        d,
        "overflow.ssd",
        connection,
        &connection.replace(
            "/>",
            "><ssc:LinearTransformation factor=\"1e308\"/></ssd:Connection>",
        ),
        0,
    );
    let (code, err) = cosim(d, &["simulate", "overflow.ssd", "--stop-time", "30"]);
    assert_eq!(code, 4, "{err}");
    assert!(
        err.contains("terrain: fmi2SetReal returned fmi2Error"),
        "{err}"
    );
    assert_eq!(
        err.matches("is not a finite number").count(),
        1,
        "printed once: {err}"
    );
    assert!(!d.join("overflow_out.csv").exists());
}

#[test]
fn an_unwritable_result_exits_5_naming_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = root().join("scenarios/straight.ssp");
    let (code, err) = cosim(
        dir.path(),
        &[
            "simulate",
            ssp.to_str().unwrap(),
            "--stop-time",
            "0.1",
            "--output",
            "nowhere/run.csv",
        ],
    );
    assert_eq!(code, 5, "{err}");
    assert!(
        err.contains("nowhere/run.csv: folder nowhere does not exist"),
        "{err}"
    );
    assert_no_temporary_path(&err);
}

/// A broken `.ssv` inside an `.ssp` is named by the archive and its path inside, with the
/// line and column, never the folder the archive was unpacked into.
#[test]
fn a_broken_parameter_file_inside_an_archive_is_named_inside_it() {
    let dir = system_folder();
    let d = dir.path();
    let ssv = "<?xml version=\"1.0\"?>\n<ssv:ParameterSet version=\"1.0\" name=\"p\" xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\">\n  <ssv:Parameters>\n    <ssv:Parameter name=\"terrain.seed\"><ssv:Integr value=\"3\"/></ssv:Parameter>\n  </ssv:Parameters>\n</ssv:ParameterSet>\n";
    std::fs::write(d.join("p.ssv"), ssv).unwrap();
    edited(
        d,
        "bound.ssd",
        "<ssd:ParameterBindings>",
        "<ssd:ParameterBindings><ssd:ParameterBinding source=\"p.ssv\"/>",
        0,
    );
    let (code, err) = cosim(d, &["simulate", "bound.ssd"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("p.ssv:4:40: <Parameter> has no element <Integr> (did you mean \"Integer\"?)"),
        "{err}"
    );
    // Packed, the file is named inside the archive.
    std::fs::write(d.join("p.ssv"), ssv.replace("Integr", "Integer")).unwrap();
    let (code, err) = cosim(d, &["pack", "bound.ssd", "-o", "bound.ssp"]);
    assert_eq!(code, 0, "{err}");
    let mut archive =
        zip::ZipArchive::new(std::fs::File::open(d.join("bound.ssp")).unwrap()).unwrap();
    let names: Vec<String> = archive
        .file_names()
        .map(|n| n.unwrap().into_owned())
        .collect();
    let mut out = zip::ZipWriter::new(std::fs::File::create(d.join("broken.ssp")).unwrap());
    for name in names {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut archive.by_name(&name).unwrap(), &mut bytes).unwrap();
        if name == "p.ssv" {
            bytes = ssv.as_bytes().to_vec();
        }
        out.start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut out, &bytes).unwrap();
    }
    out.finish().unwrap();
    let (code, err) = cosim(d, &["simulate", "broken.ssp"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("broken.ssp: p.ssv:4:40: <Parameter> has no element <Integr>"),
        "{err}"
    );
    assert_no_temporary_path(&err);
}
