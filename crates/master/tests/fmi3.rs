//! FMI 3.0 import through the library itself (issue 20): the C test FMUs of
//! tests/c-fmus/fmi3, compiled here with `cc` and packed with the zip crate, run by
//! `Simulation` (the Python tests compare the same FMUs with fmpy through the CLI).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use cosim_master::fmu::{Fmu, VariableType};
use cosim_master::master::{simulate_to_table, Options};
use cosim_master::ssp::SystemSpec;

fn sources() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/c-fmus/fmi3")
}

/// `<dir>/<model>.fmu` built from slave3.c and the model, for this machine's platform.
fn build(model: &str, dir: &Path) -> PathBuf {
    let (folder, ext) = cosim_master::fmu::host_platform3().expect("an FMI 3.0 platform");
    let library = dir.join(format!("{model}.{ext}"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let src = sources();
    let done = Command::new(&cc)
        .args(["-std=c99", "-O2", "-fPIC", "-shared", "-fvisibility=hidden"])
        .args(["-ffp-contract=off", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(&src)
        .arg(src.join("slave3.c"))
        .arg(src.join(model).join("model.c"))
        .arg("-o")
        .arg(&library)
        .arg("-lm")
        .output()
        .expect("a C compiler (cc, or $CC)");
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let fmu = dir.join(format!("{model}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(&std::fs::read(src.join(model).join("modelDescription.xml")).unwrap())
        .unwrap();
    zip.start_file(format!("binaries/{folder}/{model}.{ext}"), options)
        .unwrap();
    zip.write_all(&std::fs::read(&library).unwrap()).unwrap();
    zip.finish().unwrap();
    fmu
}

fn run(fmu: &Path, stop: f64, columns: &[&str], params: &[&str]) -> cosim_master::master::Table {
    let mut spec = SystemSpec::load(fmu).unwrap();
    for p in params {
        spec.override_parameter(p).unwrap();
    }
    let stem = fmu.file_stem().unwrap().to_string_lossy().into_owned();
    let options = Options {
        stop_time: Some(stop),
        step_size: Some(0.01),
        columns: Some(columns.iter().map(|c| format!("{stem}.{c}")).collect()),
        ..Options::default()
    };
    simulate_to_table(&spec, &options, &Default::default()).unwrap()
}

#[test]
fn an_fmi3_description_is_read_with_its_exact_types() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&build("Feedthrough", dir.path())).unwrap();
    assert!(fmu.is_fmi3() && fmu.load_binary().is_ok());
    let t = |n: &str| {
        let v = fmu.variable(n).unwrap();
        (v.variable_type().unwrap(), v.fmi3_type.unwrap().name())
    };
    assert_eq!(t("u_f32"), (VariableType::Real, "Float32"));
    assert_eq!(t("u_u64"), (VariableType::Integer, "UInt64"));
    assert_eq!(t("u_enum"), (VariableType::Enumeration, "Enumeration"));
    assert_eq!(t("u_binary"), (VariableType::Binary, "Binary"));
    assert_eq!(cosim_master::fmu::validate(&fmu), Vec::<String>::new());
}

#[test]
fn the_ball_bounces_through_event_mode_and_ends_itself_at_its_last_impact() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("BouncingBall", dir.path());
    let table = run(&fmu, 3.0, &["h", "v", "bounces"], &[]);
    // The impacts in closed form, as the FMU solves them.
    let (g, e) = (9.81f64, 0.7f64);
    let (mut t, mut v, mut h) = (0.0f64, 0.0f64, 1.0f64);
    for _ in 0..3 {
        let tau = (v + (v * v + 2.0 * g * h).sqrt()) / g;
        t += tau;
        v = -e * (v - g * tau);
        h = 0.0;
    }
    let last = table.values.len() - 4;
    let end = table.values[last];
    assert!(
        (end - t).abs() < 1e-12,
        "ended at {end}, third impact at {t}"
    );
    assert_eq!(&table.values[last + 1..], &[0.0, 0.0, 3.0]);
    assert!(table.outcome.terminated_by.is_some());
    // Rows stay on the grid until the end: the events' early returns were completed.
    let times: Vec<f64> = table.values.chunks(4).map(|r| r[0]).collect();
    assert!(times[..times.len() - 1]
        .iter()
        .enumerate()
        .all(|(k, &t)| t == k as f64 * 0.01));
    // After the first bounce the ball rises: event mode applied v = -e·v.
    let after = table.values.chunks(4).find(|r| r[3] == 1.0).unwrap();
    assert!(after[2] > 0.0, "{after:?}");
}

#[test]
fn sized_integers_pass_through_and_refuse_what_they_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build("Feedthrough", dir.path());
    let table = run(
        &fmu,
        0.1,
        &["y_i8", "y_u16", "y_u32", "y_f32"],
        &[
            "u_i64=0",
            "u_i8=-128",
            "u_u16=65535",
            "u_u32=2147483647",
            "u_f32=0.1",
        ],
    );
    assert_eq!(
        &table.values[table.values.len() - 4..],
        &[-128.0, 65535.0, 2147483647.0, f64::from(0.1f32)]
    );
    let mut spec = SystemSpec::load(&fmu).unwrap();
    spec.override_parameter("u_i64=0").unwrap();
    spec.override_parameter("u_i8=200").unwrap();
    let options = Options {
        stop_time: Some(0.1),
        step_size: Some(0.1),
        ..Options::default()
    };
    let e = simulate_to_table(&spec, &options, &Default::default()).expect_err("200 is no Int8");
    assert!(
        e.to_string()
            .contains("200 does not fit u_i8, an FMI 3.0 Int8"),
        "{e}"
    );
}
