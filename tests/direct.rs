//! The in-process direct loop (`tunnel_cosim::direct`), the baseline of the FMI-overhead
//! benchmark, computes exactly what the master computes through the FMUs: same rows, bit
//! for bit, on the paper's keypoints system. Otherwise the benchmark would compare two
//! different computations.

use tunnel_cosim::direct::DirectSystem;
use tunnel_cosim::master::{Options, Simulation};
use tunnel_cosim::ssp::SystemSpec;

fn keypoints() -> SystemSpec {
    let p = tunnel_cosim::workspace_root().join("scenarios/keypoints.ssp");
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run --release -p fmu-pack` first (tools/test does)",
        p.display()
    );
    SystemSpec::load(&p).unwrap()
}

fn rows_of_master(spec: &SystemSpec, options: &Options) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut sim = Simulation::new(spec, options).unwrap();
    let names = sim.column_names().to_vec();
    let mut rows = Vec::new();
    sim.run(|t, v| {
        rows.push(std::iter::once(t).chain(v.iter().copied()).collect());
        Ok(())
    })
    .unwrap();
    (names, rows)
}

fn rows_of_direct(spec: &SystemSpec, options: &Options) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut direct = DirectSystem::new(spec, options).unwrap();
    let names = direct.column_names().to_vec();
    let mut rows = Vec::new();
    direct
        .run(|t, v| rows.push(std::iter::once(t).chain(v.iter().copied()).collect()))
        .unwrap();
    (names, rows)
}

fn assert_identical(options: Options, expected_rows: usize) {
    let spec = keypoints();
    let (names, master) = rows_of_master(&spec, &options);
    let (direct_names, direct) = rows_of_direct(&spec, &options);
    assert_eq!(names, direct_names);
    assert_eq!(master.len(), expected_rows);
    assert_eq!(master.len(), direct.len());
    for (k, (a, b)) in master.iter().zip(&direct).enumerate() {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            let column = if i == 0 { "time" } else { &names[i - 1] };
            assert!(
                x.to_bits() == y.to_bits(),
                "row {k}, {column}: master {x:e}, direct {y:e}"
            );
        }
    }
    // The run did something: the robot moved along the route.
    let progress = names
        .iter()
        .position(|n| n == "controller.progress")
        .unwrap()
        + 1;
    assert!(
        master.last().unwrap()[progress] > 0.05,
        "progress {}",
        master.last().unwrap()[progress]
    );
}

#[test]
fn direct_loop_is_bit_identical_to_the_master_on_keypoints_at_10_ms() {
    // The whole route (its DefaultExperiment, 900 s): corners, turns in place, the finish.
    assert_identical(
        Options {
            step_size: Some(0.01),
            ..Options::default()
        },
        90_001,
    );
}

#[test]
fn direct_loop_is_bit_identical_to_the_master_on_keypoints_at_1_ms() {
    assert_identical(
        Options {
            step_size: Some(0.001),
            stop_time: Some(60.0),
            ..Options::default()
        },
        60_001,
    );
}
