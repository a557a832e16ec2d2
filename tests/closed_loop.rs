//! Controller + plant + sensors + terrain coupled through the C ABI of the four FMU
//! binaries (`paper_system::run`, fixed-step Jacobi at 10 ms). Tests of the control law
//! itself run with exact sensors (`Sensing::exact`: the truth, one step late); the others
//! with the sensors' declared noise, as shipped. How FNN-PID compares with fixed PIDs is
//! measured by E3 and E6 (`tunnel-cosim experiments`), not asserted here.

use tunnel_cosim::paper_system::{run, Binaries, Sample, Scenario, Sensing};

fn binaries() -> Binaries {
    let root = tunnel_cosim::workspace_root();
    Binaries::from_target(&root.join("target/release"), &root)
        .expect("FMU binaries: run `cargo run --release -p fmu-pack` first (tools/test does)")
}

fn closest(samples: &[Sample], x: f64, y: f64) -> f64 {
    samples
        .iter()
        .map(|s| (s.x - x).hypot(s.y - y))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn straight_route_settles_below_one_centimetre_cross_track() {
    // Start 30 cm off the route and 0.2 rad off its heading; it settles within 20 s.
    let s = Scenario {
        route: "straight".into(),
        start: Some((0.0, 0.3, 0.2)),
        stop_time: 120.0,
        sensing: Sensing::exact(),
        ..Scenario::default()
    };
    let samples = run(&binaries(), &s).unwrap();
    let last = samples.last().unwrap();
    assert!(last.finished, "not finished after {} s", last.t);
    let worst = samples
        .iter()
        .filter(|s| s.t > 25.0)
        .map(|s| s.cross_track_error.abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "cross-track error after settling {worst} m");
    assert!(
        (last.x - 30.0).abs() < 0.01 && last.y.abs() < 0.01,
        "end ({}, {})",
        last.x,
        last.y
    );
}

#[test]
fn keypoints_route_passes_every_key_position_within_one_centimetre() {
    let b = binaries();
    let text = std::fs::read_to_string(b.controller_resources.join("keypoints.csv")).unwrap();
    let keypoints = robot_models::guidance::Route::parse_csv(&text).unwrap();
    assert_eq!(keypoints.points.len(), 10);
    let s = Scenario {
        route: "keypoints".into(),
        stop_time: 900.0,
        ..Scenario::default()
    };
    let samples = run(&b, &s).unwrap();
    assert!(samples.last().unwrap().finished);
    for (k, &(x, y)) in keypoints.points.iter().enumerate() {
        let miss = closest(&samples, x, y);
        assert!(
            miss < 0.01,
            "key position {} ({x}, {y}) missed by {miss} m",
            k + 1
        );
    }
}

#[test]
fn curve_route_completes() {
    let s = Scenario {
        route: "curve".into(),
        stop_time: 200.0,
        ..Scenario::default()
    };
    let samples = run(&binaries(), &s).unwrap();
    let last = samples.last().unwrap();
    assert!(last.finished && last.progress == 1.0);
    // The built-in curve ends at (5 + R, R + 5) with R = 5 m.
    assert!(
        (last.x - 10.0).hypot(last.y - 10.0) < 0.01,
        "end ({}, {})",
        last.x,
        last.y
    );
    let worst = samples
        .iter()
        .filter(|s| s.v > 0.2)
        .map(|s| s.cross_track_error.abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.05, "cross-track error on the curve {worst} m");
}

#[test]
fn same_seed_gives_bit_identical_runs() {
    let b = binaries();
    for interference in [2, 3] {
        let s = Scenario {
            interference,
            scene: 2,
            seed: 11,
            stop_time: 20.0,
            ..Scenario::default()
        };
        let first = run(&b, &s).unwrap();
        assert_eq!(first, run(&b, &s).unwrap());
        let other = run(
            &b,
            &Scenario {
                seed: 12,
                ..s.clone()
            },
        )
        .unwrap();
        assert_ne!(first, other, "the seed changes the disturbance");
    }
}

#[test]
fn fixed_pid_baseline_runs_the_same_loops_without_gain_changes() {
    let s = Scenario {
        interference: 3,
        fnn_enabled: false,
        stop_time: 10.0,
        ..Scenario::default()
    };
    let samples = run(&binaries(), &s).unwrap();
    assert!(samples
        .iter()
        .all(|s| (s.kp, s.ki, s.kd) == (0.25, 0.65, 0.55)));
    let tuned = run(
        &binaries(),
        &Scenario {
            fnn_enabled: true,
            ..s
        },
    )
    .unwrap();
    assert!(tuned.iter().any(|s| s.kd != 0.55), "the FNN corrects Kd");
}
