//! Issue 15: the plant's integrator against a reference. The reference is the plant as it
//! was before (classic RK4), at a tenth of its old substep (0.1 ms); the shipped plant
//! must stay within 1e-6 m and 1e-6 rad of it over the whole keypoints route (900 s at
//! 10 ms, the closed loop with sensors, terrain and the FNN-PID controller), in every
//! recorded pose sample. The closed loop matters: the controller sees the plant's error
//! through the sensors and may amplify it.

use tunnel_cosim::direct::DirectSystem;
use tunnel_cosim::master::Options;
use tunnel_cosim::ssp::SystemSpec;

const POSE: [&str; 3] = ["robot.x", "robot.y", "robot.theta"];

fn keypoints(params: &[&str]) -> Vec<Vec<f64>> {
    let p = tunnel_cosim::workspace_root().join("scenarios/keypoints.ssp");
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run --release -p fmu-pack` first (tools/test does)",
        p.display()
    );
    let mut spec = SystemSpec::load(&p).unwrap();
    for a in params {
        spec.override_parameter(a).unwrap();
    }
    let options = Options {
        step_size: Some(0.01),
        ..Options::default()
    };
    let mut direct = DirectSystem::new(&spec, &options).unwrap();
    let names = direct.column_names();
    let pose = POSE.map(|c| {
        names
            .iter()
            .position(|n| n == c)
            .unwrap_or_else(|| panic!("{c} is recorded"))
    });
    let mut rows = Vec::new();
    direct
        .run(|_, v| rows.push(pose.iter().map(|&i| v[i]).collect()))
        .unwrap();
    rows
}

/// Largest |difference| per pose column, and the row where it occurs.
fn largest_differences(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<(f64, usize)> {
    assert_eq!(a.len(), b.len());
    (0..POSE.len())
        .map(|i| {
            a.iter()
                .zip(b)
                .enumerate()
                .map(|(k, (p, q))| ((p[i] - q[i]).abs(), k))
                .fold((0.0, 0), |m, d| if d.0 > m.0 { d } else { m })
        })
        .collect()
}

#[test]
fn shipped_plant_is_within_1e_6_of_rk4_at_a_tenth_of_a_millisecond_over_keypoints() {
    let reference = keypoints(&["robot.integrator=rk4", "robot.max_substep=1e-4"]);
    let shipped = keypoints(&[]);
    // The plant before issue 15 (RK4 at 1 ms), for the report; that it differs from the
    // reference shows the reference run did take the other integrator.
    let before = keypoints(&["robot.integrator=rk4"]);
    for (name, (d, k)) in POSE.iter().zip(largest_differences(&reference, &before)) {
        eprintln!(
            "{name}: largest |rk4 at 1 ms - reference| {d:.3e} at t = {} s",
            k as f64 * 0.01
        );
        assert!(d > 0.0, "{name}: rk4 at 1 ms and at 0.1 ms agree to the bit: was the reference run integrated by rk4?");
    }
    assert_eq!(reference.len(), 90_001);
    let distance = reference.last().unwrap();
    assert!(
        distance[0].abs() + distance[1].abs() > 10.0,
        "the robot moved: {distance:?}"
    );
    for (name, (d, k)) in POSE.iter().zip(largest_differences(&reference, &shipped)) {
        eprintln!(
            "{name}: largest |shipped - reference| {d:.3e} at t = {} s",
            k as f64 * 0.01
        );
        assert!(
            d <= 1e-6,
            "{name} differs from the reference by {d:e} at t = {} s",
            k as f64 * 0.01
        );
    }
}
