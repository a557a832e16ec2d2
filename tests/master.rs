//! The SSP master on the packaged FMUs and scenarios of `dist/` and `scenarios/`: it
//! reproduces the in-process coupled run, and every broken input ends in an error that
//! names the problem and writes no result.

mod common;

use std::path::{Path, PathBuf};

use common::{robot_xml, zip_file};

use tunnel_cosim::fmu::{archive, Fmu};
use tunnel_cosim::master::{self, Algorithm, Options, Simulation};
use tunnel_cosim::paper_system::{self, Binaries, Scenario};
use tunnel_cosim::ssp::SystemSpec;
use tunnel_cosim::Error;

fn root() -> PathBuf {
    tunnel_cosim::workspace_root()
}

fn dist(model: &str) -> PathBuf {
    let p = root().join("dist").join(format!("{model}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run --release -p fmu-pack` first (tools/test does)",
        p.display()
    );
    p
}

fn scenario(name: &str) -> PathBuf {
    let p = root().join("scenarios").join(format!("{name}.ssp"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run --release -p fmu-pack` first",
        p.display()
    );
    p
}

/// Runs a system in memory: column names and rows (time first).
fn run(spec: &SystemSpec, options: &Options) -> Result<(Vec<String>, Vec<Vec<f64>>), Error> {
    let mut sim = Simulation::new(spec, options)?;
    let names = sim.column_names().to_vec();
    let mut rows = Vec::new();
    sim.run(|t, values| {
        rows.push(std::iter::once(t).chain(values.iter().copied()).collect());
        Ok(())
    })?;
    Ok((names, rows))
}

fn column(names: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        + 1;
    rows.iter().map(|r| r[i]).collect()
}

#[test]
fn master_closed_loop_equals_the_in_process_coupled_run() {
    let mut spec = SystemSpec::load(&scenario("straight")).unwrap();
    spec.override_parameter("robot.y0=0.3").unwrap();
    spec.override_parameter("robot.theta0=0.2").unwrap();
    let (names, rows) = run(
        &spec,
        &Options {
            stop_time: Some(30.0),
            ..Options::default()
        },
    )
    .unwrap();

    let target = root().join("target/release");
    let reference = paper_system::run(
        &Binaries::from_target(&target, &root()).unwrap(),
        &Scenario {
            route: "straight".into(),
            interference: 3,
            scene: 1,
            seed: 1,
            stop_time: 30.0,
            start: Some((0.0, 0.3, 0.2)),
            ..Scenario::default()
        },
    )
    .unwrap();
    assert!(
        reference.len() > 2000,
        "the reference run is long enough to say something"
    );
    let (x, y, heading, kd) = (
        column(&names, &rows, "robot.x"),
        column(&names, &rows, "robot.y"),
        column(&names, &rows, "controller.heading_error"),
        column(&names, &rows, "controller.kd"),
    );
    for (k, s) in reference.iter().enumerate() {
        assert_eq!(rows[k][0], s.t, "time of row {k}");
        assert_eq!(
            (x[k], y[k], heading[k], kd[k]),
            (s.x, s.y, s.heading_error, s.kd),
            "row {k} at t = {}",
            s.t
        );
    }
}

#[test]
fn gauss_seidel_and_jacobi_both_track_the_route() {
    let spec = SystemSpec::load(&scenario("curve")).unwrap();
    for algorithm in [Algorithm::Jacobi, Algorithm::GaussSeidel] {
        let (names, rows) = run(
            &spec,
            &Options {
                algorithm: Some(algorithm),
                ..Options::default()
            },
        )
        .unwrap();
        let finished = column(&names, &rows, "controller.finished");
        assert_eq!(
            *finished.last().unwrap(),
            1.0,
            "{algorithm:?}: the curve route finishes"
        );
        let (x, y) = (
            column(&names, &rows, "robot.x"),
            column(&names, &rows, "robot.y"),
        );
        let end = (x.last().unwrap() - 10.0).hypot(y.last().unwrap() - 10.0);
        assert!(end < 0.01, "{algorithm:?}: ends {end} m from (10, 10)");
    }
}

#[test]
fn parameters_from_the_command_line_win_over_the_system_file() {
    let mut spec = SystemSpec::load(&scenario("straight")).unwrap();
    spec.override_parameter("controller.fnn_enabled=false")
        .unwrap();
    spec.override_parameter("terrain.interference=none")
        .unwrap();
    let options = Options {
        stop_time: Some(5.0),
        columns: Some(vec!["controller.kd".into(), "terrain.slip_left".into()]),
        ..Options::default()
    };
    let (names, rows) = run(&spec, &options).unwrap();
    assert_eq!(names, ["controller.kd", "terrain.slip_left"]);
    assert!(rows.iter().all(|r| r[1] == 0.55), "fixed PID keeps Kd");
    assert!(
        rows.iter().all(|r| r[2] == rows[0][2]),
        "no interference: the scene's constant base slip"
    );
    let file_as_written = run(&SystemSpec::load(&scenario("straight")).unwrap(), &options)
        .unwrap()
        .1;
    assert!(
        file_as_written
            .iter()
            .any(|r| r[2] != file_as_written[0][2]),
        "the file's continuous interference varies the slip"
    );
    assert!(
        file_as_written.iter().any(|r| r[1] != 0.55),
        "the file's FNN corrects Kd"
    );

    for (bad, expected) in [
        (
            "terrain.interference=sometimes",
            "nor one of its choices (1 none, 2 intermittent, 3 continuous)",
        ),
        ("controller.fnn_enabled=maybe", "not a Boolean"),
        ("robot.x=1", "cannot be set"),
        ("robot.no_such=1", "has no variable \"no_such\""),
        (
            "controller.fnn_enable=true",
            "straight.ssp: resources/FnnPidController.fmu has no variable \"fnn_enable\" (did you mean \"fnn_enabled\"?)",
        ),
        (
            "robot.track_gauge=-1",
            "parameter robot.track_gauge = -1: below the variable's minimum (its range is [0.1, 5])",
        ),
    ] {
        let mut spec = SystemSpec::load(&scenario("straight")).unwrap();
        spec.override_parameter(bad).unwrap();
        let e = Simulation::new(&spec, &options)
            .err()
            .unwrap_or_else(|| panic!("{bad} accepted"));
        assert_eq!(e.class(), tunnel_cosim::ErrorClass::BrokenInput, "{bad}: {e}");
        let e = e.to_string();
        assert!(e.contains(expected), "{bad}: {e}");
        // Our unpacked folders, not the temporary folder as such: a checkout may live there.
        let temporary = std::env::temp_dir().join("tunnel-cosim-").display().to_string();
        assert!(!e.contains(&temporary), "{bad}: a temporary path in {e}");
    }
    let mut spec = SystemSpec::load(&scenario("straight")).unwrap();
    let e = spec
        .override_parameter("robt.x0=1")
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("no component \"robt\" (did you mean \"robot\"?)"),
        "{e}"
    );
}

#[test]
fn output_interval_and_csv_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let spec = SystemSpec::load(&scenario("straight")).unwrap();
    let outcome = master::simulate_to_csv(
        &spec,
        &Options {
            stop_time: Some(2.0),
            output_interval: Some(0.5),
            ..Options::default()
        },
        &out,
    )
    .unwrap();
    assert_eq!(
        (outcome.steps, outcome.rows, outcome.end_time),
        (200, 5, 2.0)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let times: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        times,
        ["0.0", "0.5", "1.0", "1.5", "2.0"],
        "shortest round-trip text (zmij)"
    );
    assert!(text.starts_with("time,controller.u_left,"));
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "only the result file: {leftovers:?}");
}

#[test]
fn end_after_ends_the_run_at_the_first_row_that_long_after_a_column_first_read_true() {
    let mut spec = SystemSpec::load(&scenario("straight")).unwrap();
    spec.override_parameter("controller.straight_length=10")
        .unwrap();
    let options = Options {
        stop_time: Some(60.0),
        columns: Some(vec!["robot.x".into(), "controller.finished".into()]),
        ..Options::default()
    };
    let (_, full) = run(&spec, &options).unwrap();
    let first = full
        .iter()
        .position(|r| r[2] != 0.0)
        .expect("the 10 m route finishes within 60 s");
    let last = full
        .iter()
        .position(|r| r[2] != 0.0 && full[first][0] + 1.5 <= r[0])
        .unwrap();
    assert!(
        last + 100 < full.len(),
        "the full run goes on long after: {last} of {} rows",
        full.len()
    );

    let ending = Options {
        end_after: Some(master::EndAfter {
            column: "controller.finished".into(),
            seconds: 1.5,
        }),
        ..options.clone()
    };
    let mut sim = Simulation::new(&spec, &ending).unwrap();
    let mut rows = Vec::new();
    let outcome = sim
        .run(|t, values| {
            rows.push(
                std::iter::once(t)
                    .chain(values.iter().copied())
                    .collect::<Vec<f64>>(),
            );
            Ok(())
        })
        .unwrap();
    assert_eq!(
        rows,
        full[..=last],
        "the rows of the full run up to that row"
    );
    assert_eq!(
        (
            outcome.steps,
            outcome.rows,
            outcome.end_time,
            outcome.terminated_by
        ),
        (last, last + 1, full[last][0], None)
    );
    sim.finish().unwrap();

    for (column, seconds, expected) in [
        ("robot.y", 1.0, "not a recorded column"),
        (
            "controller.finished",
            -1.0,
            "expected a number of seconds >= 0",
        ),
    ] {
        let bad = Options {
            end_after: Some(master::EndAfter {
                column: column.into(),
                seconds,
            }),
            ..options.clone()
        };
        let e = Simulation::new(&spec, &bad)
            .err()
            .unwrap_or_else(|| panic!("{column} {seconds} accepted"))
            .to_string();
        assert!(e.contains(expected), "{e}");
    }
}

#[test]
fn an_ssd_beside_its_fmus_runs_like_the_ssp() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("resources")).unwrap();
    for m in robot_models::registry::fmus().iter().map(|f| f.identifier) {
        std::fs::copy(dist(m), dir.path().join(format!("resources/{m}.fmu"))).unwrap();
    }
    std::fs::copy(
        root().join("scenarios/straight.ssd"),
        dir.path().join("straight.ssd"),
    )
    .unwrap();
    let options = Options {
        stop_time: Some(3.0),
        ..Options::default()
    };
    let from_ssd = run(
        &SystemSpec::load(&dir.path().join("straight.ssd")).unwrap(),
        &options,
    )
    .unwrap();
    let from_ssp = run(&SystemSpec::load(&scenario("straight")).unwrap(), &options).unwrap();
    assert_eq!(from_ssd, from_ssp);
}

#[test]
fn parameter_bindings_from_an_ssv_file_and_at_component_level() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("resources")).unwrap();
    std::fs::copy(
        dist("TrackedRobot"),
        dir.path().join("resources/TrackedRobot.fmu"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("resources/drive.ssv"),
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="drive" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters>
    <ssv:Parameter name="robot.u_left"><ssv:Real value="0.5"/></ssv:Parameter>
    <ssv:Parameter name="robot.u_right"><ssv:Real value="0.5"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#,
    )
    .unwrap();
    std::fs::write(
        dir.path().join("drive.ssd"),
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="drive" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="drive">
    <ssd:ParameterBindings><ssd:ParameterBinding source="resources/drive.ssv"/></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="robot" source="resources/TrackedRobot.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="pose">
          <ssv:Parameters><ssv:Parameter name="y0"><ssv:Real value="2.5"/></ssv:Parameter></ssv:Parameters>
        </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>"#,
    )
    .unwrap();
    let spec = SystemSpec::load(&dir.path().join("drive.ssd")).unwrap();
    assert_eq!(spec.stop_time, Some(2.0));
    let (names, rows) = run(
        &spec,
        &Options {
            step_size: Some(0.01),
            ..Options::default()
        },
    )
    .unwrap();
    let (x, y) = (
        column(&names, &rows, "robot.x"),
        column(&names, &rows, "robot.y"),
    );
    let expected = 0.75 * (2.0 - 0.1 * (1.0 - (-20.0f64).exp()));
    assert!(
        (x.last().unwrap() - expected).abs() < 1e-6,
        "the .ssv drive commands apply: x(2) = {}",
        x.last().unwrap()
    );
    assert!(
        y.iter().all(|&y| y == 2.5),
        "the component-level y0 applies"
    );
}

#[test]
fn a_single_fmu_is_a_system_of_one() {
    let mut spec = SystemSpec::load(&dist("TrackedRobot")).unwrap();
    spec.override_parameter("u_left=0.5").unwrap();
    spec.override_parameter("u_right=0.5").unwrap();
    let (names, rows) = run(
        &spec,
        &Options {
            stop_time: Some(2.0),
            step_size: Some(0.01),
            ..Options::default()
        },
    )
    .unwrap();
    // The component takes the file's name.
    let v = column(&names, &rows, "TrackedRobot.v");
    let x = column(&names, &rows, "TrackedRobot.x");
    // First-order lag to 0.75 m/s with T_m = 0.1 s: x(t) = v∞ (t − T (1 − e^{−t/T})).
    let expected = 0.75 * (2.0 - 0.1 * (1.0 - (-20.0f64).exp()));
    assert!((v.last().unwrap() - 0.75).abs() < 1e-6);
    assert!(
        (x.last().unwrap() - expected).abs() < 1e-6,
        "x(2) = {}, expected {expected}",
        x.last().unwrap()
    );
}

// ---- broken inputs ----------------------------------------------------------------

fn robot_so() -> Vec<u8> {
    std::fs::read(root().join("target/release/libtracked_robot_fmu.so")).unwrap()
}

fn open_error(path: &Path) -> String {
    let e = match Fmu::open(path) {
        Err(e) => e,
        Ok(fmu) => fmu.binary().err().expect("the FMU should be refused"),
    };
    e.to_string()
}

/// A system of the given FMU (robot) and our controller, with `connections`; simulating
/// it must fail with `expected` and write no result file.
fn assert_system_refused(
    robot_fmu: &Path,
    connections: &str,
    extra_connectors: &str,
    expected: &str,
) {
    let dir = tempfile::tempdir().unwrap();
    let ssd = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="broken" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="broken">
    <ssd:Elements>
      <ssd:Component name="controller" source="{}"><ssd:Connectors>{extra_connectors}</ssd:Connectors></ssd:Component>
      <ssd:Component name="robot" source="{}"/>
    </ssd:Elements>
    <ssd:Connections>{connections}</ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>"#,
        dist("FnnPidController").display(),
        robot_fmu.display()
    );
    let path = dir.path().join("broken.ssd");
    std::fs::write(&path, ssd).unwrap();
    let out = dir.path().join("out.csv");
    let result = SystemSpec::load(&path).and_then(|spec| {
        master::simulate_to_csv(
            &spec,
            &Options {
                step_size: Some(0.01),
                ..Options::default()
            },
            &out,
        )
    });
    let e = result
        .err()
        .unwrap_or_else(|| panic!("accepted; expected {expected:?}"))
        .to_string();
    assert!(e.contains(expected), "expected {expected:?} in: {e}");
    assert!(!out.exists(), "a refused system wrote {}", out.display());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "nothing but the .ssd in the folder"
    );
}

fn connection(from: &str, fc: &str, to: &str, tc: &str) -> String {
    format!(
        r#"<ssd:Connection startElement="{from}" startConnector="{fc}" endElement="{to}" endConnector="{tc}"/>"#
    )
}

#[test]
fn archive_entries_outside_the_folder_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let xml = robot_xml();
    for (entry, what) in [
        ("../escaped.txt", "outside the archive"),
        ("/tmp/tunnel-cosim-absolute.txt", "outside the archive"),
        ("resources/../../x", "outside the archive"),
    ] {
        let fmu = dir.path().join("evil.fmu");
        zip_file(
            &fmu,
            &[("modelDescription.xml", xml.as_bytes()), (entry, b"gotcha")],
        );
        let e = open_error(&fmu);
        assert!(e.contains(what) && e.contains(entry), "{entry}: {e}");
    }
    assert!(!dir.path().join("../escaped.txt").exists());
    assert!(!Path::new("/tmp/tunnel-cosim-absolute.txt").exists());
}

#[test]
fn absurd_uncompressed_size_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("big.fmu");
    zip_file(
        &fmu,
        &[
            ("modelDescription.xml", robot_xml().as_bytes()),
            ("resources/zeros", &vec![0u8; 1 << 20]),
        ],
    );
    let e = archive::extract_with_limit(&fmu, "test", 1 << 19)
        .unwrap_err()
        .to_string();
    assert!(e.contains("uncompressed size exceeds"), "{e}");
    assert!(archive::extract_with_limit(&fmu, "test", 1 << 21).is_ok());
}

#[test]
fn broken_fmus_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let xml = robot_xml();
    let so = robot_so();
    let libm = std::fs::read("/lib/x86_64-linux-gnu/libm.so.6").unwrap();
    // (what, archive entries, the error expected)
    type Case<'a> = (&'a str, Vec<(&'a str, &'a [u8])>, &'a str);
    let cases: Vec<Case> = vec![
        ("not-a-zip", vec![], "not a zip archive"),
        (
            "no-binary",
            vec![("modelDescription.xml", xml.as_bytes())],
            "binaries/linux64/TrackedRobot.so inside",
        ),
        (
            "missing-symbol",
            vec![
                ("modelDescription.xml", xml.as_bytes()),
                ("binaries/linux64/TrackedRobot.so", &libm),
            ],
            "does not export fmi2",
        ),
        (
            "broken-xml",
            vec![
                ("modelDescription.xml", &xml.as_bytes()[..xml.len() / 2]),
                ("binaries/linux64/TrackedRobot.so", &so),
            ],
            "modelDescription.xml",
        ),
        (
            "no-description",
            vec![("binaries/linux64/TrackedRobot.so", &so)],
            "modelDescription.xml",
        ),
    ];
    for (name, entries, expected) in cases {
        let fmu = dir.path().join(format!("{name}.fmu"));
        if entries.is_empty() {
            std::fs::write(&fmu, b"this is not a zip file").unwrap();
        } else {
            zip_file(&fmu, &entries);
        }
        let e = open_error(&fmu);
        assert!(
            e.contains(expected),
            "{name}: expected {expected:?} in: {e}"
        );
        // The same FMU inside a system: refused, nothing written.
        assert_system_refused(&fmu, "", "", expected);
    }
}

#[test]
fn a_wrong_guid_is_refused_by_the_fmu_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let xml = robot_xml();
    let start = xml.find("guid=\"").unwrap() + 6;
    let end = start + xml[start..].find('"').unwrap();
    let wrong = format!(
        "{}{{00000000-0000-0000-0000-000000000000}}{}",
        &xml[..start],
        &xml[end..]
    );
    let fmu = dir.path().join("wrong-guid.fmu");
    zip_file(
        &fmu,
        &[
            ("modelDescription.xml", wrong.as_bytes()),
            ("binaries/linux64/TrackedRobot.so", &robot_so()),
        ],
    );
    assert_system_refused(&fmu, "", "", "GUID");
}

#[test]
fn bad_connections_are_refused_by_name() {
    let robot = dist("TrackedRobot");
    let finished = r#"<ssd:Connector name="finished" kind="output"/>"#;
    assert_system_refused(
        &robot,
        &connection("robot", "no_such_output", "controller", "x"),
        "",
        "TrackedRobot.fmu has no variable \"no_such_output\"",
    );
    assert_system_refused(
        &robot,
        &connection("robot", "x", "controler", "x"),
        "",
        "no component \"controler\" (did you mean \"controller\"?)",
    );
    assert_system_refused(
        &robot,
        &connection("robot", "x", "nobody", "x"),
        "",
        "no component \"nobody\"",
    );
    assert_system_refused(
        &robot,
        &connection("controller", "finished", "robot", "u_left"),
        finished,
        "type mismatch, Boolean → Real",
    );
    assert_system_refused(
        &robot,
        &connection("robot", "u_left", "controller", "x"),
        "",
        "not an output",
    );
    assert_system_refused(
        &robot,
        &connection("robot", "x", "controller", "u_left"),
        "",
        "not an input",
    );
    let twice =
        connection("robot", "x", "controller", "x") + &connection("robot", "y", "controller", "x");
    assert_system_refused(&robot, &twice, "", "already connected");
    assert_system_refused(
        &robot,
        "",
        r#"<ssd:Connector name="x" kind="output"/>"#,
        "declared output",
    );
}

#[test]
fn a_system_file_naming_a_missing_fmu_is_refused() {
    assert_system_refused(
        Path::new("/nonexistent/Nope.fmu"),
        "",
        "",
        "FMU \"/nonexistent/Nope.fmu\" not found",
    );
}

#[test]
fn an_ssp_without_its_system_structure_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = dir.path().join("empty.ssp");
    zip_file(&ssp, &[("resources/readme.txt", b"no ssd here")]);
    let e = SystemSpec::load(&ssp).unwrap_err().to_string();
    assert!(e.contains("no SystemStructure.ssd"), "{e}");
}

/// An SSD over our TrackedRobot (as `robot`) and FnnPidController (as `controller`)
/// copied beside it, with `system_bindings`, `robot_bindings` (inner XML of the
/// ParameterBindings elements), `connections` and extra robot connectors.
fn write_system(
    dir: &Path,
    system_bindings: &str,
    robot_bindings: &str,
    robot_connectors: &str,
    connections: &str,
) -> PathBuf {
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    for m in ["TrackedRobot", "FnnPidController"] {
        std::fs::copy(dist(m), dir.join(format!("resources/{m}.fmu"))).unwrap();
    }
    let path = dir.join("system.ssd");
    std::fs::write(
        &path,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="system" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="system">
    <ssd:ParameterBindings>{system_bindings}</ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="robot" source="resources/TrackedRobot.fmu">
        <ssd:Connectors>{robot_connectors}</ssd:Connectors>
        <ssd:ParameterBindings>{robot_bindings}</ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="controller" source="resources/FnnPidController.fmu"/>
    </ssd:Elements>
    <ssd:Connections>{connections}</ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1"/>
</ssd:SystemStructureDescription>"#
        ),
    )
    .unwrap();
    path
}

fn inline(params: &[(&str, f64)]) -> String {
    let p: String = params
        .iter()
        .map(|(n, v)| {
            format!(r#"<ssv:Parameter name="{n}"><ssv:Real value="{v}"/></ssv:Parameter>"#)
        })
        .collect();
    format!(
        r#"<ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>{p}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>"#
    )
}

#[test]
fn binding_prefix_is_prepended_and_the_system_level_wins() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("resources")).unwrap();
    std::fs::write(
        dir.path().join("resources/pose.ssv"),
        r#"<ssv:ParameterSet version="1.0" name="pose" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"><ssv:Parameters>
             <ssv:Parameter name="x0"><ssv:Real value="4" unit="m"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#,
    )
    .unwrap();
    // The robot's own .ssv, bound at system level with prefix "robot.", sets x0 = 4; the
    // system level sets y0 = 3 over the component level's y0 = 1 (SSP: the system wins).
    let system = format!(
        r#"<ssd:ParameterBinding source="resources/pose.ssv" prefix="robot."/>{}"#,
        inline(&[("robot.y0", 3.0)])
    );
    let ssd = write_system(
        dir.path(),
        &system,
        &inline(&[("y0", 1.0), ("theta0", 0.5)]),
        "",
        "",
    );
    let (names, rows) = run(
        &SystemSpec::load(&ssd).unwrap(),
        &Options {
            step_size: Some(0.1),
            ..Options::default()
        },
    )
    .unwrap();
    let first = |c: &str| column(&names, &rows, c)[0];
    assert_eq!(
        (first("robot.x"), first("robot.y"), first("robot.theta")),
        (4.0, 3.0, 0.5)
    );
}

#[test]
fn a_connection_written_from_input_to_output_runs_the_right_way() {
    let dir = tempfile::tempdir().unwrap();
    let forwards = write_system(
        dir.path(),
        "",
        "",
        "",
        &connection("robot", "x", "controller", "x"),
    );
    let reversed_dir = tempfile::tempdir().unwrap();
    let reversed = write_system(
        reversed_dir.path(),
        "",
        "",
        "",
        &connection("controller", "x", "robot", "x"),
    );
    let options = Options {
        step_size: Some(0.1),
        ..Options::default()
    };
    assert_eq!(
        run(&SystemSpec::load(&forwards).unwrap(), &options).unwrap(),
        run(&SystemSpec::load(&reversed).unwrap(), &options).unwrap()
    );
}

#[test]
fn units_types_and_step_sizes_a_master_cannot_honour_are_refused() {
    let options = Options {
        step_size: Some(0.1),
        ..Options::default()
    };
    let refused = |system: PathBuf, options: &Options, expected: &str| {
        let e = SystemSpec::load(&system)
            .and_then(|s| Simulation::new(&s, options).map(|_| ()))
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "expected {expected:?} in: {e}");
    };
    let dir = tempfile::tempdir().unwrap();
    refused(
        write_system(
            dir.path(),
            "",
            "",
            "",
            &connection("robot", "x", "controller", "theta"),
        ),
        &options,
        "units m and rad measure different quantities",
    );
    let dir = tempfile::tempdir().unwrap();
    refused(
        write_system(
            dir.path(),
            "",
            "",
            r#"<ssd:Connector name="x" kind="output"><ssc:Integer/></ssd:Connector>"#,
            "",
        ),
        &options,
        "declared Integer but the variable is Real",
    );
    let dir = tempfile::tempdir().unwrap();
    let in_km = r#"<ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters><ssv:Parameter name="x0"><ssv:Real value="1" unit="km"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>"#;
    refused(
        write_system(dir.path(), "", in_km, "", ""),
        &options,
        "the value is in km, the variable in m",
    );

    // An FMU that cannot shorten its last step, asked for 0.25 s in 0.1 s steps.
    let dir = tempfile::tempdir().unwrap();
    let xml = robot_xml().replace(
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canHandleVariableCommunicationStepSize=\"false\"",
    );
    let fmu = dir.path().join("Fixed.fmu");
    zip_file(
        &fmu,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("binaries/linux64/TrackedRobot.so", &robot_so()),
        ],
    );
    let short = Options {
        step_size: Some(0.1),
        stop_time: Some(0.25),
        ..Options::default()
    };
    refused(fmu.clone(), &short, "cannot shorten its last step");
    assert!(
        Simulation::new(
            &SystemSpec::load(&fmu).unwrap(),
            &Options {
                stop_time: Some(0.3),
                ..short
            }
        )
        .is_ok(),
        "whole steps are fine"
    );
}

#[test]
fn a_model_identifier_that_names_a_path_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let xml = robot_xml().replace(
        "modelIdentifier=\"TrackedRobot\"",
        "modelIdentifier=\"../../evil\"",
    );
    let fmu = dir.path().join("evil.fmu");
    zip_file(&fmu, &[("modelDescription.xml", xml.as_bytes())]);
    let e = open_error(&fmu);
    assert!(e.contains("not a C identifier"), "{e}");
}

#[cfg(unix)]
#[test]
fn result_files_are_readable_by_others_like_any_written_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let spec = SystemSpec::load(&dist("Terrain")).unwrap();
    master::simulate_to_csv(
        &spec,
        &Options {
            stop_time: Some(0.1),
            ..Options::default()
        },
        &out,
    )
    .unwrap();
    assert_eq!(
        std::fs::metadata(&out).unwrap().permissions().mode() & 0o777,
        0o644
    );
}

/// Our controller with its `v_left` input declared in km/h, so a connection from the
/// robot's m/s output needs a unit conversion.
fn controller_in_km_per_h(dir: &Path) -> PathBuf {
    let xml =
        std::fs::read_to_string(root().join("modelDescription/FnnPidController.xml")).unwrap();
    let xml = xml.replacen("<UnitDefinitions>", r#"<UnitDefinitions><Unit name="km/h"><BaseUnit m="1" s="-1" factor="0.2777777777777778"/></Unit>"#, 1);
    let old =
        "causality=\"input\" variability=\"continuous\">\n      <Real unit=\"m/s\" start=\"0\"/>";
    let at = xml.find("name=\"v_left\"").unwrap();
    let (head, tail) = xml.split_at(at);
    assert!(tail.starts_with("name=\"v_left\"") && tail.contains(old));
    let xml = format!(
        "{head}{}",
        tail.replacen(old, &old.replace("m/s", "km/h"), 1)
    );
    let so = std::fs::read(root().join("target/release/libfnn_pid_controller_fmu.so")).unwrap();
    let fmu = dir.join("resources/FnnPidController.fmu");
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    zip_file(
        &fmu,
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("binaries/linux64/FnnPidController.so", &so),
        ],
    );
    fmu
}

#[test]
fn connections_convert_between_units_of_one_quantity() {
    for suppress in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let ssd = write_system(
            dir.path(),
            &inline(&[("robot.u_left", 0.5)]),
            "",
            "",
            &connection("robot", "v_left", "controller", "v_left"),
        );
        if suppress {
            let text = std::fs::read_to_string(&ssd).unwrap().replace(
                "endConnector=\"v_left\"/>",
                "endConnector=\"v_left\" suppressUnitConversion=\"true\"/>",
            );
            std::fs::write(&ssd, text).unwrap();
        }
        controller_in_km_per_h(dir.path()); // replaces the copy write_system made
        let options = Options {
            step_size: Some(0.01),
            algorithm: Some(Algorithm::GaussSeidel),
            columns: Some(vec!["robot.v_left".into(), "controller.v_left".into()]),
            ..Options::default()
        };
        let (_, rows) = run(&SystemSpec::load(&ssd).unwrap(), &options).unwrap();
        assert!(rows.last().unwrap()[1] > 0.7, "the robot drives");
        let scale = if suppress {
            1.0
        } else {
            1.0 / 0.2777777777777778
        };
        for r in &rows[1..] {
            assert!(
                (r[2] - r[1] * scale).abs() <= 1e-12 * r[2].abs().max(1.0),
                "m/s {} arrives as {} (suppress {suppress})",
                r[1],
                r[2]
            );
        }
    }
}

#[test]
fn a_system_is_checked_without_running_it() {
    assert!(master::check_system(&SystemSpec::load(&scenario("keypoints")).unwrap()).is_empty());
    let dir = tempfile::tempdir().unwrap();
    let bad = write_system(
        dir.path(),
        "",
        "",
        "",
        &connection("robot", "x", "controller", "theta"),
    );
    let problems = master::check_system(&SystemSpec::load(&bad).unwrap());
    assert!(
        problems.len() == 1 && problems[0].contains("units m and rad"),
        "{problems:?}"
    );
    // A component whose FMU has a broken description is reported by name.
    let dir = tempfile::tempdir().unwrap();
    let xml = robot_xml().replace(r#"<Unknown index="#, r#"<Unknown dependencies="x" index="#);
    write_system(dir.path(), "", "", "", "");
    zip_file(
        &dir.path().join("resources/TrackedRobot.fmu"),
        &[
            ("modelDescription.xml", xml.as_bytes()),
            ("binaries/linux64/TrackedRobot.so", &robot_so()),
        ],
    );
    let problems = master::check_system(&SystemSpec::load(&dir.path().join("system.ssd")).unwrap());
    assert!(
        !problems.is_empty() && problems.iter().all(|p| p.starts_with("component robot:")),
        "{problems:?}"
    );
}
