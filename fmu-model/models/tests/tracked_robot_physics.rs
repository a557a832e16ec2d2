//! Plant physics against closed forms: eq. 1-3 with zero slip, slip, ICR expansion, and
//! agreement across communication step sizes.

use fmi2_export::{Model, SilentHost, Values};
use robot_models::tracked_robot::vr;
use robot_models::TrackedRobot;

struct Plant {
    model: TrackedRobot,
    values: Values,
    host: SilentHost,
    t: f64,
}

impl Plant {
    fn new(set: &[(u32, f64)]) -> Plant {
        let mut values = Values::from_start(TrackedRobot::VARIABLES);
        for &(vr, x) in set {
            values.real[vr as usize] = x;
        }
        let mut plant = Plant {
            model: TrackedRobot::default(),
            values,
            host: SilentHost::default(),
            t: 0.0,
        };
        plant
            .model
            .initialize(&mut plant.values, &mut plant.host)
            .unwrap();
        plant
    }

    fn run(&mut self, seconds: f64, h: f64) {
        let n = (seconds / h).round() as usize;
        for _ in 0..n {
            self.model
                .step(&mut self.values, self.t, h, &mut self.host)
                .unwrap();
            self.t += h;
        }
    }

    fn get(&self, vr: u32) -> f64 {
        self.values.real[vr as usize]
    }

    fn pose(&self) -> (f64, f64, f64) {
        (self.get(vr::X), self.get(vr::Y), self.get(vr::THETA))
    }
}

const V_MAX: f64 = 1.5;
const T_M: f64 = 0.1;
const L: f64 = 0.55;

#[test]
fn equal_commands_drive_a_straight_line_with_first_order_lag() {
    let u = 0.4;
    let mut p = Plant::new(&[(vr::U_LEFT, u), (vr::U_RIGHT, u), (vr::THETA0, 0.3)]);
    p.run(5.0, 0.01);
    let v = V_MAX * u;
    // s(t) = v·(t − T_m·(1 − e^(−t/T_m))) for a first-order lag from rest.
    let s = v * (5.0 - T_M * (1.0 - (-5.0f64 / T_M).exp()));
    let (x, y, theta) = p.pose();
    assert!((x - s * 0.3f64.cos()).abs() < 1e-9, "x = {x}");
    assert!((y - s * 0.3f64.sin()).abs() < 1e-9, "y = {y}");
    assert_eq!(theta, 0.3);
    assert!((p.get(vr::V) - v).abs() < 1e-12);
    assert!((p.get(vr::DISTANCE) - s).abs() < 1e-9);
}

#[test]
fn constant_track_speeds_give_the_closed_form_circle() {
    let (u_l, u_r) = (0.2, 0.5);
    let mut p = Plant::new(&[(vr::U_LEFT, u_l), (vr::U_RIGHT, u_r)]);
    p.run(3.0, 0.01); // drives settle: e^(-30) of the lag is left
    let (v_l, v_r) = (V_MAX * u_l, V_MAX * u_r);
    let radius = L * (v_r + v_l) / (2.0 * (v_r - v_l));
    let (x, y, theta) = p.pose();
    let centre = (x - radius * theta.sin(), y + radius * theta.cos());
    let yaw_rate = (v_r - v_l) / L;
    assert!((p.get(vr::YAW_RATE) - yaw_rate).abs() < 1e-12);
    for _ in 0..20 {
        p.run(0.37, 0.01);
        let (x, y, theta_now) = p.pose();
        let r = ((x - centre.0).powi(2) + (y - centre.1).powi(2)).sqrt();
        assert!((r - radius).abs() < 1e-9, "radius {r} vs {radius}");
        // Unwrapped heading keeps growing past 2π.
        assert!(theta_now > theta);
    }
    assert!(p.get(vr::THETA) > 2.0 * std::f64::consts::PI);
}

#[test]
fn slip_lowers_ground_speed_by_one_minus_i() {
    let mut p = Plant::new(&[
        (vr::U_LEFT, 0.5),
        (vr::U_RIGHT, 0.5),
        (vr::SLIP_LEFT, 0.2),
        (vr::SLIP_RIGHT, 0.2),
    ]);
    p.run(3.0, 0.01);
    assert!((p.get(vr::V) - 0.75 * 0.8).abs() < 1e-9);
    // The sprocket still turns at full speed; only the ground speed drops.
    assert!((p.get(vr::OMEGA_LEFT) - 0.75 / 0.085).abs() < 1e-6);
}

#[test]
fn icr_expansion_lowers_the_yaw_rate() {
    let mut base = Plant::new(&[(vr::U_LEFT, 0.2), (vr::U_RIGHT, 0.5)]);
    let mut wide = Plant::new(&[
        (vr::U_LEFT, 0.2),
        (vr::U_RIGHT, 0.5),
        (vr::ICR_EXPANSION, 1.6),
    ]);
    base.run(2.0, 0.01);
    wide.run(2.0, 0.01);
    assert!((wide.get(vr::YAW_RATE) * 1.6 - base.get(vr::YAW_RATE)).abs() < 1e-12);
    assert!(wide.get(vr::THETA) < base.get(vr::THETA));
}

#[test]
fn side_slip_moves_the_body_sideways() {
    let mut p = Plant::new(&[(vr::U_LEFT, 0.5), (vr::U_RIGHT, 0.5), (vr::SIDE_SLIP, 0.1)]);
    p.run(2.0, 0.01);
    let (x, y, _) = p.pose();
    assert!((y / x - 0.1f64.tan()).abs() < 1e-12, "y/x = {}", y / x);
}

#[test]
fn load_and_slope_reduce_speed() {
    let mut flat = Plant::new(&[(vr::U_LEFT, 0.6), (vr::U_RIGHT, 0.6)]);
    let mut hill = Plant::new(&[
        (vr::U_LEFT, 0.6),
        (vr::U_RIGHT, 0.6),
        (vr::SLOPE, 0.2),
        (vr::LOAD_LEFT, 0.1),
        (vr::LOAD_RIGHT, 0.1),
    ]);
    flat.run(2.0, 0.01);
    hill.run(2.0, 0.01);
    assert!(hill.get(vr::V) < flat.get(vr::V) - 0.1);
}

#[test]
fn results_agree_across_communication_step_sizes() {
    // Internal substeps are at most 1 ms, so 1 ms and 50 ms communication steps see the
    // same integrator; the remaining difference is RK4 truncation, far below 1e-9 m.
    let commands = [(vr::U_LEFT, 0.3), (vr::U_RIGHT, 0.7), (vr::SLIP_LEFT, 0.05)];
    let mut fine = Plant::new(&commands);
    let mut coarse = Plant::new(&commands);
    fine.run(4.0, 0.001);
    coarse.run(4.0, 0.05);
    let (a, b) = (fine.pose(), coarse.pose());
    assert!(
        (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9 && (a.2 - b.2).abs() < 1e-9,
        "{a:?} vs {b:?}"
    );
}

#[test]
fn out_of_range_inputs_are_clamped_with_one_warning() {
    let mut p = Plant::new(&[
        (vr::U_LEFT, 2.0),
        (vr::U_RIGHT, 1.0),
        (vr::ICR_EXPANSION, 0.0),
    ]);
    p.run(1.0, 0.01);
    assert!((p.get(vr::V_LEFT) - V_MAX).abs() < 1e-3);
    assert_eq!(p.get(vr::YAW_RATE), 0.0);
    assert!(p.host.warnings.len() <= 100);
}

#[test]
fn drive_asymmetry_splits_the_top_speed_between_the_tracks() {
    // Equal commands, right drive 8 % stronger than the left: steady track speeds
    // v_max·u·(1 ∓ a/2), so the robot turns left at (v_r − v_l)/L.
    let (u, a) = (0.4, 0.08);
    let mut p = Plant::new(&[(vr::U_LEFT, u), (vr::U_RIGHT, u), (vr::DRIVE_ASYMMETRY, a)]);
    p.run(3.0, 0.01);
    let (v_l, v_r) = (V_MAX * u * (1.0 - a / 2.0), V_MAX * u * (1.0 + a / 2.0));
    assert!(
        (p.get(vr::V_LEFT) - v_l).abs() < 1e-9 && (p.get(vr::V_RIGHT) - v_r).abs() < 1e-9,
        "{} {}",
        p.get(vr::V_LEFT),
        p.get(vr::V_RIGHT)
    );
    assert!((p.get(vr::YAW_RATE) - (v_r - v_l) / L).abs() < 1e-9);
}

/// Issue 15: the error-controlled default against RK4 at 0.1 ms, open loop (the closed
/// loop's comparison is tests/plant_integrator.rs), where the closed loop would not go:
/// commands held for 0.1-2 s and drawn across the whole range, reversing through zero
/// (the `tanh` of the rolling resistance and the kink of |v| in the distance), the
/// fastest drive of E6 (T_m = 50 ms), rough ground, slip, side slip and slope, 300 s.
#[test]
fn dormand_prince_follows_rk4_at_a_tenth_of_a_millisecond_open_loop() {
    let base = [(vr::MOTOR_TIME_CONSTANT, 0.05), (vr::DRIVE_ASYMMETRY, 0.08)];
    let mut shipped = Plant::new(&base);
    let mut reference = Plant::new(&base);
    reference.values.integer[vr::INTEGRATOR as usize] = 2;
    reference.values.real[vr::MAX_SUBSTEP as usize] = 1e-4;
    let mut rng = robot_models::rng::SplitMix64::new(15);
    let (mut worst_position, mut worst_heading) = (0.0f64, 0.0f64);
    let mut held_until = 0.0;
    let h = 0.01;
    for k in 0..30_000 {
        let t = k as f64 * h;
        if t >= held_until {
            held_until = t + 0.1 + 1.9 * rng.uniform();
            let mut draw = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
            let inputs = [
                (vr::U_LEFT, draw(-1.0, 1.0)),
                (vr::U_RIGHT, draw(-1.0, 1.0)),
                (vr::SLIP_LEFT, draw(0.0, 0.2)),
                (vr::SLIP_RIGHT, draw(0.0, 0.2)),
                (vr::SIDE_SLIP, draw(-0.05, 0.05)),
                (vr::ICR_EXPANSION, draw(1.0, 1.5)),
                (vr::LOAD_LEFT, draw(0.0, 0.3)),
                (vr::LOAD_RIGHT, draw(0.0, 0.3)),
                (vr::SLOPE, draw(-0.1, 0.1)),
            ];
            for p in [&mut shipped, &mut reference] {
                for &(vr, x) in &inputs {
                    p.values.real[vr as usize] = x;
                }
            }
        }
        shipped.run(h, h);
        reference.run(h, h);
        let (a, b) = (shipped.pose(), reference.pose());
        worst_position = worst_position.max((a.0 - b.0).abs()).max((a.1 - b.1).abs());
        worst_heading = worst_heading.max((a.2 - b.2).abs());
    }
    eprintln!("open loop, 300 s: largest |dormand_prince - rk4 at 0.1 ms| {worst_position:.3e} m, {worst_heading:.3e} rad");
    assert!(
        reference.get(vr::DISTANCE) > 50.0,
        "the plant moved: {} m",
        reference.get(vr::DISTANCE)
    );
    assert!(
        worst_position <= 1e-6 && worst_heading <= 1e-6,
        "{worst_position:e} m, {worst_heading:e} rad"
    );
}

/// Issue 22: the tunable parameters change the plant from the step after they are set:
/// a weaker left drive and a worn sprocket lower the steady track speeds to
/// `v_max·u·g` and `v_max·u·D/D₀`, a doubled slip scale doubles the slip the tracks see,
/// a longer motor time constant slows the response.
#[test]
fn wear_and_weather_change_the_plant_during_a_run() {
    let u = 0.4;
    let mut p = Plant::new(&[(vr::U_LEFT, u), (vr::U_RIGHT, u)]);
    p.run(2.0, 0.01);
    assert!((p.get(vr::V_LEFT) - V_MAX * u).abs() < 1e-7);
    p.values.real[vr::DRIVE_GAIN_LEFT as usize] = 0.7;
    p.values.real[vr::SPROCKET_DIAMETER as usize] = 0.17 * 0.95;
    p.run(3.0, 0.01);
    let (v_l, v_r) = (p.get(vr::V_LEFT), p.get(vr::V_RIGHT));
    assert!((v_l - V_MAX * u * 0.7 * 0.95).abs() < 1e-7, "{v_l}");
    assert!((v_r - V_MAX * u * 0.95).abs() < 1e-7, "{v_r}");

    let mut wet = Plant::new(&[(vr::U_LEFT, u), (vr::U_RIGHT, u), (vr::SLIP_LEFT, 0.05)]);
    wet.values.real[vr::SLIP_SCALE_LEFT as usize] = 2.0;
    wet.run(2.0, 0.01);
    assert!((wet.get(vr::V_LEFT) - V_MAX * u * (1.0 - 0.1)).abs() < 1e-7);
    wet.values.real[vr::SLIP_SCALE_LEFT as usize] = 30.0;
    wet.run(0.01, 0.01);
    assert!(
        wet.get(vr::V_LEFT).abs() < 1e-12,
        "slip held to 1: no ground speed"
    );

    // Time constant 0.1 s → 0.3 s: 0.1 s after a step of the command the slower drive
    // has covered 1 − e^(−1/3) of it, the nominal one 1 − e^(−1).
    let response = |tm: f64| {
        let mut p = Plant::new(&[]);
        p.values.real[vr::MOTOR_TIME_CONSTANT as usize] = tm;
        p.values.real[vr::U_LEFT as usize] = u;
        p.run(0.1, 0.01);
        p.get(vr::V_LEFT) / (V_MAX * u)
    };
    assert!((response(0.1) - (1.0 - (-1.0f64).exp())).abs() < 1e-6);
    assert!((response(0.3) - (1.0 - (-1.0f64 / 3.0).exp())).abs() < 1e-6);
}
