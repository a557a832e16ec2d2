//! Our FMUs under the clocks of other masters (issue 10): fmpy's `t += h`, OMSimulator's
//! `t += h` ending with a sliver step onto the stop time, and the exact `k·h`, coupled
//! through the C ABI as `paper_system::run` does. Every call must return OK and the runs
//! must agree; a point really off the instance's time is still refused.

mod common;

use common::*;
use tunnel_cosim::fmi2::binding::{ERROR, OK};
use tunnel_cosim::paper_system::{run, Binaries, Clock, Sample, Scenario};

fn binaries() -> Binaries {
    let root = tunnel_cosim::workspace_root();
    Binaries::from_target(&root.join("target/release"), &root)
        .expect("FMU binaries: run `cargo run --release -p fmu-pack` first (tools/test does)")
}

fn largest_difference(a: &[Sample], b: &[Sample]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(a, b)| {
            [
                a.x - b.x,
                a.y - b.y,
                a.theta - b.theta,
                a.v - b.v,
                a.u_left - b.u_left,
                a.u_right - b.u_right,
                a.heading_error - b.heading_error,
                a.kp - b.kp,
                a.ki - b.ki,
                a.kd - b.kd,
            ]
        })
        .fold(0.0, |m, d| m.max(d.abs()))
}

#[test]
fn every_clock_runs_to_the_stop_time_with_the_same_results() {
    let b = binaries();
    // A 500 m straight is still being driven at 900 s (0.5 m/s), so no run ends early
    // and the sliver step of the last one is really taken.
    for (stop_time, step) in [
        (10.0, 0.01),
        (60.0, 0.01),
        (900.0, 0.01),
        (10.0, 0.001),
        (60.0, 0.001),
        (900.0, 0.001),
    ] {
        let scenario = |clock| Scenario {
            interference: 3,
            stop_time,
            step,
            clock,
            controller_parameters: vec![("straight_length".into(), 500.0)],
            ..Scenario::default()
        };
        let exact = run(&b, &scenario(Clock::Exact))
            .unwrap_or_else(|e| panic!("k·h, {stop_time} s at {step}: {e}"));
        let fmpy = run(&b, &scenario(Clock::Accumulating))
            .unwrap_or_else(|e| panic!("t += h, {stop_time} s at {step}: {e}"));
        let oms = run(&b, &scenario(Clock::AccumulatingToStop))
            .unwrap_or_else(|e| panic!("t += h + sliver, {stop_time} s at {step}: {e}"));
        let n = (stop_time / step).round() as usize;
        assert_eq!(exact.len(), n + 1);
        assert_eq!(fmpy.len(), n + 1);
        assert!(
            !exact.last().unwrap().finished,
            "the route must still be driven at {stop_time} s"
        );
        // The accumulated clock falls short of the stop time by rounding: OMSimulator's
        // pattern then takes one more, tiny step and lands exactly on it.
        let last = oms.last().unwrap();
        assert_eq!(
            last.t, stop_time,
            "OMSimulator's pattern ends on the stop time"
        );
        assert!(
            oms.len() == n + 1 || oms.len() == n + 2,
            "{} points",
            oms.len()
        );
        if (stop_time, step) == (10.0, 0.01) {
            assert_eq!(
                oms.len(),
                n + 2,
                "OMSimulator's sliver: doStep(9.999999999999831, 1.7e-13)"
            );
        }
        let d_fmpy = largest_difference(&exact, &fmpy);
        let d_oms = largest_difference(&exact, &oms[..n + 1]);
        let d_end = largest_difference(&exact[n..], &oms[oms.len() - 1..]);
        assert!(d_fmpy <= 1e-12 && d_oms <= 1e-12 && d_end <= 1e-12, "{stop_time} s at {step}: fmpy {d_fmpy:e}, OMSimulator {d_oms:e}, at the stop {d_end:e}");
    }
}

#[test]
fn a_point_off_by_more_than_a_millionth_of_the_previous_step_is_refused() {
    let b = robot_binary();
    for (off, expected) in [
        (0.9e-8, OK),
        (-0.9e-8, OK),
        (1.1e-8, ERROR),
        (-1.1e-8, ERROR),
    ] {
        let mut inst = robot(&b, "r");
        assert_eq!(inst.setup_experiment(0.0, None), OK);
        assert_eq!(inst.enter_initialization_mode(), OK);
        assert_eq!(inst.exit_initialization_mode(), OK);
        for k in 0..100 {
            assert_eq!(inst.do_step(k as f64 * 0.01, 0.01), OK);
        }
        // A sliver step after a 10 ms step is measured against the previous step, not
        // its own 1e-13 s.
        let status = inst.do_step(1.0 + off, 1e-13);
        assert_eq!(status, expected, "offset {off:e}: {:?}", inst.messages());
        if expected == OK {
            assert_eq!(
                inst.do_step(1.0 + off + 1e-13, 0.01),
                OK,
                "re-anchored on the master's point: {:?}",
                inst.messages()
            );
        } else {
            let message = inst.messages().last().unwrap().message.clone();
            assert!(
                message.contains("does not match the instance's time"),
                "{message}"
            );
        }
    }
}
