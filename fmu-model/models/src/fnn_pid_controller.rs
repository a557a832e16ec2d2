//! FnnPidController: route guidance, a steering PID and two track-speed PIDs whose gains
//! the six-layer FNN of [`crate::fnn`] corrects online (docs/MODEL.md §4; the paper's §2.2).
//!
//! One control update per communication step (dt = the step):
//! 1. Guidance ([`crate::guidance`]) gives the reference heading `θ_ref` (segment heading
//!    plus a look-ahead correction of the cross-track error with integral action, so a
//!    steady side slip leaves no lateral offset) and the reference speed `v_ref` (cruise,
//!    braking as `√(2·a·d)` towards the next stop, 0 while turning in place).
//! 2. FNN forward pass on `[e_l, ė_l, e_r, ė_r, e_θ, ė_θ]` (speed errors of the previous
//!    update, heading error of this one) gives ΔKp, ΔKi, ΔKd; the effective gains
//!    `K = max(0, K0 + ΔK)`, |ΔKp|, |ΔKi| ≤ K0·`gain_correction_scale`,
//!    |ΔKd| ≤ Kd0·`derivative_correction_scale` (see below), apply to all three loops.
//!    With `fnn_enabled = false`, ΔK = 0: the fixed-gain baseline of Fig. 6.
//! 3. Steering PID on `e_θ = wrap(θ_ref − θ)` gives the track speed difference Δv (plus
//!    the curvature feed-forward `κ·v_ref·L`, our reading of eq. 20-21's state-feedback
//!    term); `v_r,ref = v_ref + Δv/2`, `v_l,ref = v_ref − Δv/2`.
//! 4. Speed PIDs on `e_s = v_s,ref − v_s` add to the feed-forward `v_s,ref/max_speed`
//!    and give `u_left`, `u_right` in [−1, 1].
//! 5. The FNN learns from the three loops (gradient of J, see [`crate::fnn`]), with each
//!    loop's real sensitivities `∂u/∂K = s·x` of [`Pid::sensitivities`] (x_d = τ·ė
//!    includes the loop's time scale; the loops' raw ∫e and ė had the τ factors wrong
//!    by up to 10× in the speed loops).
//!
//! Loop scalings (the paper's gains are dimensionless): steering `s = 4 (m/s)/rad`,
//! `τ = 0.3 s`, |Δv| ≤ 0.8 m/s, derivative filter 50 ms; speed loops `s = 2 /(m/s)`,
//! `τ = 0.1 s`, |u| ≤ 1, derivative filter 20 ms.
//!
//! # How far the FNN may move the gains, and how fast
//!
//! With the Table 2 gains, interference reaches the heading mainly as track-speed
//! differences (one-sided load or slip) that the speed loops reject only partly, and the
//! steering loop then corrects. Raising Kp and Ki of the loops reduces the steering error
//! about in proportion; raising Kd does not help: Δv → yaw rate is a kinematic
//! integrator, so the derivative of the heading error feeds back yaw rate and acts like
//! added inertia, and its high-frequency gain against the coupling's one-step delay is
//! what limits stability. `tools/gain_margins.py` (the loops linearised at the 10 ms step
//! with the Jacobi delay) gives: Kd alone is stable up to 1.47·Kd0, Kp and Ki together up
//! to 4.16·K0 (the nonlinear closed loop agrees: it settles at 4·K0 and limit-cycles at
//! 5·K0). The bounds keep the headroom the base design itself has (its gain margin is
//! 1.41, 3 dB) on each axis:
//! * `gain_correction_scale` S = 2: |ΔKp| ≤ 2·Kp0, |ΔKi| ≤ 2·Ki0, so Kp, Ki ≤ 3·K0 =
//!   4.16/1.39·K0. The output universe (eq. 14, β = 2χ at small errors) makes the
//!   correction with every active weight at +1 equal to S/2·K0 at small errors: the
//!   learned operating point is 2·K0, rising towards 3·K0 only while the errors are large.
//! * `derivative_correction_scale` D = 0.7 with `effort_weight` ρ = 3 (issue 12). Without
//!   sensors D was 0.05 (Kd ≤ 1.47/1.4·Kd0). With the Sensors FMU in the loop the
//!   controller sees the robot one step later, and the base Kd is at its limit
//!   (`tools/gain_margins.py --sensor-delay 1`: Kd alone stable to 1.01·Kd0, the base
//!   gains' margin 1.01): the FNN, learning on tracking error alone, raised Kd to 1.04·Kd0
//!   and lost to every well-tuned fixed PID, whose grid optimum has Kd ≈ 0.3. The learning
//!   cost's derivative-action term ρ (see [`crate::fnn`]) makes the FNN lower Kd instead,
//!   and D = 0.7 gives it the room (Kd ≥ 0.3·Kd0 at full correction). Chosen on E3's
//!   tuning seeds 1001-1002 only (40 m, four cases, amplitude 1, mean peak steering
//!   deviation; the best fixed PID there: 1.170°): ρ = 0 (D = 0.05) 2.009°; ρ = 1, 3, 10
//!   at D = 0.05: 1.945°, 1.947°, 1.945° (Kd pinned at its bound); at D = 0.5: ρ = 1
//!   2.066°, ρ = 3 1.249°, ρ = 10 1.249°; ρ = 3 with D = 0.7: 1.204°, D = 0.9: 1.203°.
//!
//! Without sensors, at the joint corner (3·Kp0, 3·Ki0, 1.05·Kd0) the linearised loops
//! kept a common gain margin of 1.09; at the operating point 2·K0, 1.23.
//!
//! `learning_rate` = 5: the learning signal of Kp and Ki is ∝ e², so the weights only
//! move while there are errors. At 0.05 they moved by ~1 % over a whole run (ΔKp ≈ 0.003):
//! the FNN-PID was the fixed PID. At 5 the weights of the rules active while the robot
//! acquires the route from its start pose reach their bound before it has settled
//! (measured without interference, starting 30 cm and 0.2 rad off: Kp, Ki at their
//! operating point 3 s after the robot starts driving; at 1, Kp gets a third and Ki two
//! thirds of the way).
//! The adaptation cannot oscillate: for P and I the gradient has one sign.

use fmi2_export::named::Choice;
use fmi2_export::{Host, Model, ModelError, ModelInfo, Values, Variable};
use serde::{Deserialize, Serialize};

use crate::fnn::{Correction, Fnn, FnnConfig, LoopSignals};
use crate::guidance::{wrap_angle, Route};
use crate::pid::{Gains, Pid};

pub mod vr {
    // Real
    pub const X: u32 = 0;
    pub const Y: u32 = 1;
    pub const THETA: u32 = 2;
    pub const V_LEFT: u32 = 3;
    pub const V_RIGHT: u32 = 4;
    pub const U_LEFT: u32 = 5;
    pub const U_RIGHT: u32 = 6;
    pub const KP: u32 = 7;
    pub const KI: u32 = 8;
    pub const KD: u32 = 9;
    pub const HEADING_ERROR: u32 = 10;
    pub const SPEED_ERROR_LEFT: u32 = 11;
    pub const SPEED_ERROR_RIGHT: u32 = 12;
    pub const THETA_REF: u32 = 13;
    pub const V_REF: u32 = 14;
    pub const CROSS_TRACK_ERROR: u32 = 15;
    pub const PROGRESS: u32 = 16;
    pub const DELTA_KP: u32 = 17;
    pub const DELTA_KI: u32 = 18;
    pub const DELTA_KD: u32 = 19;
    pub const KP0: u32 = 20;
    pub const KI0: u32 = 21;
    pub const KD0: u32 = 22;
    pub const LEARNING_RATE: u32 = 23;
    pub const CRUISE_SPEED: u32 = 24;
    pub const STRAIGHT_LENGTH: u32 = 25;
    pub const ARC_RADIUS: u32 = 26;
    pub const CORNER_THRESHOLD: u32 = 27;
    pub const MAX_SPEED: u32 = 28;
    pub const TRACK_GAUGE: u32 = 29;
    pub const MOMENTUM: u32 = 30;
    pub const STEERING_WEIGHT: u32 = 31;
    pub const LOOKAHEAD: u32 = 32;
    pub const GAIN_CORRECTION_SCALE: u32 = 33;
    pub const DERIVATIVE_CORRECTION_SCALE: u32 = 34;
    pub const STOP_TOLERANCE: u32 = 35;
    pub const POSITION_ACCURACY: u32 = 36;
    pub const HEADING_ACCURACY: u32 = 37;
    pub const EFFORT_WEIGHT: u32 = 38;
    // Boolean
    pub const FNN_ENABLED: u32 = 0;
    pub const FINISHED: u32 = 1;
    // Integer (choice)
    pub const ROUTE: u32 = 0;
    // String
    pub const ROUTE_FILE: u32 = 0;
}

fmi2_export::choice! {
    /// `route`: the built-in routes; a `route_file` that is not empty wins over them.
    pub enum BuiltInRoute as ROUTES {
        name: "Route",
        description: "Built-in route",
        Straight = "straight": "A straight line from the origin along +x, straight_length long",
        Curve = "curve": "A quarter circle of arc_radius from the origin, turning left",
        Keypoints = "keypoints": "Through the 10 key positions of the paper's Table 4, read as metres",
    }
}

fmi2_export::named_variables! {
    /// FnnPidController's variables by name (`fmi2_export::named`).
    pub struct Vars, VarsMut {
        real {
            x = vr::X,
            y = vr::Y,
            theta = vr::THETA,
            v_left = vr::V_LEFT,
            v_right = vr::V_RIGHT,
            u_left = vr::U_LEFT,
            u_right = vr::U_RIGHT,
            kp = vr::KP,
            ki = vr::KI,
            kd = vr::KD,
            heading_error = vr::HEADING_ERROR,
            speed_error_left = vr::SPEED_ERROR_LEFT,
            speed_error_right = vr::SPEED_ERROR_RIGHT,
            theta_ref = vr::THETA_REF,
            v_ref = vr::V_REF,
            cross_track_error = vr::CROSS_TRACK_ERROR,
            progress = vr::PROGRESS,
            delta_kp = vr::DELTA_KP,
            delta_ki = vr::DELTA_KI,
            delta_kd = vr::DELTA_KD,
            kp0 = vr::KP0,
            ki0 = vr::KI0,
            kd0 = vr::KD0,
            learning_rate = vr::LEARNING_RATE,
            cruise_speed = vr::CRUISE_SPEED,
            straight_length = vr::STRAIGHT_LENGTH,
            arc_radius = vr::ARC_RADIUS,
            corner_threshold = vr::CORNER_THRESHOLD,
            max_speed = vr::MAX_SPEED,
            track_gauge = vr::TRACK_GAUGE,
            momentum = vr::MOMENTUM,
            steering_weight = vr::STEERING_WEIGHT,
            lookahead = vr::LOOKAHEAD,
            gain_correction_scale = vr::GAIN_CORRECTION_SCALE,
            derivative_correction_scale = vr::DERIVATIVE_CORRECTION_SCALE,
            stop_tolerance = vr::STOP_TOLERANCE,
            position_accuracy = vr::POSITION_ACCURACY,
            heading_accuracy = vr::HEADING_ACCURACY,
            effort_weight = vr::EFFORT_WEIGHT,
        }
        choice {
            route: BuiltInRoute = vr::ROUTE,
        }
        boolean {
            fnn_enabled = vr::FNN_ENABLED,
            finished = vr::FINISHED,
        }
        string {
            route_file = vr::ROUTE_FILE,
        }
    }
}

const VARIABLES: &[Variable] = &[
    Variable::input_real("x", vr::X, 0.0, "Measured position x").unit("m"),
    Variable::input_real("y", vr::Y, 0.0, "Measured position y").unit("m"),
    Variable::input_real("theta", vr::THETA, 0.0, "Measured heading (any unwrapping)").unit("rad"),
    Variable::input_real("v_left", vr::V_LEFT, 0.0, "Measured ground speed of the left track").unit("m/s"),
    Variable::input_real("v_right", vr::V_RIGHT, 0.0, "Measured ground speed of the right track").unit("m/s"),
    Variable::output_real("u_left", vr::U_LEFT, "Left drive command").unit("1").range(-1.0, 1.0).initial_dependencies(&[]),
    Variable::output_real("u_right", vr::U_RIGHT, "Right drive command").unit("1").range(-1.0, 1.0).initial_dependencies(&[]),
    Variable::output_real("kp", vr::KP, "Effective proportional gain Kp + dKp").unit("1").initial_dependencies(&["kp0"]),
    Variable::output_real("ki", vr::KI, "Effective integral gain Ki + dKi").unit("1").initial_dependencies(&["ki0"]),
    Variable::output_real("kd", vr::KD, "Effective derivative gain Kd + dKd").unit("1").initial_dependencies(&["kd0"]),
    Variable::output_real("heading_error", vr::HEADING_ERROR, "Steering-angle error wrap(theta_ref - theta)").unit("rad").initial_dependencies(&[]),
    Variable::output_real("speed_error_left", vr::SPEED_ERROR_LEFT, "Left track speed error").unit("m/s").initial_dependencies(&[]),
    Variable::output_real("speed_error_right", vr::SPEED_ERROR_RIGHT, "Right track speed error").unit("m/s").initial_dependencies(&[]),
    Variable::output_real("theta_ref", vr::THETA_REF, "Reference heading").unit("rad").initial_dependencies(&["route", "route_file", "straight_length", "arc_radius"]),
    Variable::output_real("v_ref", vr::V_REF, "Reference body speed").unit("m/s").initial_dependencies(&[]),
    Variable::output_real("cross_track_error", vr::CROSS_TRACK_ERROR, "Signed distance from the route, positive left").unit("m").initial_dependencies(&["route", "route_file", "straight_length", "arc_radius", "x", "y"]),
    Variable::output_real("progress", vr::PROGRESS, "Fraction of the route length completed").unit("1").initial_dependencies(&[]),
    Variable::output_real("delta_kp", vr::DELTA_KP, "FNN correction of Kp").unit("1").initial_dependencies(&[]),
    Variable::output_real("delta_ki", vr::DELTA_KI, "FNN correction of Ki").unit("1").initial_dependencies(&[]),
    Variable::output_real("delta_kd", vr::DELTA_KD, "FNN correction of Kd").unit("1").initial_dependencies(&[]),
    Variable::parameter_real("kp0", vr::KP0, 0.25, "Base proportional gain (Table 2)").unit("1").range(0.0, 10.0),
    Variable::parameter_real("ki0", vr::KI0, 0.65, "Base integral gain (Table 2)").unit("1").range(0.0, 10.0),
    Variable::parameter_real("kd0", vr::KD0, 0.55, "Base derivative gain (Table 2)").unit("1").range(0.0, 10.0),
    Variable::parameter_real("learning_rate", vr::LEARNING_RATE, 5.0, "FNN learning rate").unit("1").range(0.0, 100.0),
    Variable::parameter_real("cruise_speed", vr::CRUISE_SPEED, 0.5, "Reference speed on the route").unit("m/s").range(0.01, 1.5),
    Variable::parameter_real("straight_length", vr::STRAIGHT_LENGTH, 30.0, "Length of the built-in straight route").unit("m").range(0.1, 10000.0),
    Variable::parameter_real("arc_radius", vr::ARC_RADIUS, 5.0, "Radius of the built-in curve route").unit("m").range(0.5, 1000.0),
    Variable::parameter_real("corner_threshold", vr::CORNER_THRESHOLD, 0.35, "Corners sharper than this are taken by stopping and turning in place").unit("rad").range(0.0, 3.2),
    Variable::parameter_real("max_speed", vr::MAX_SPEED, 1.5, "Track speed at full command (speed feed-forward)").unit("m/s").range(0.01, 20.0),
    Variable::parameter_real("track_gauge", vr::TRACK_GAUGE, 0.55, "Track gauge L (curvature feed-forward)").unit("m").range(0.1, 5.0),
    Variable::parameter_real("momentum", vr::MOMENTUM, 0.5, "Momentum of the FNN weight update").unit("1").range(0.0, 0.99),
    Variable::parameter_real("steering_weight", vr::STEERING_WEIGHT, 1.0, "Weight lambda of the heading error in the learning cost").unit("1").range(0.0, 100.0),
    Variable::parameter_real("lookahead", vr::LOOKAHEAD, 0.6, "Look-ahead distance of the cross-track correction").unit("m").range(0.05, 10.0),
    Variable::parameter_real("gain_correction_scale", vr::GAIN_CORRECTION_SCALE, 2.0, "Bound of |dKp| and |dKi| as a multiple of the base gain").unit("1").range(0.0, 10.0),
    Variable::parameter_real("derivative_correction_scale", vr::DERIVATIVE_CORRECTION_SCALE, 0.7, "Bound of |dKd| as a multiple of the base Kd").unit("1").range(0.0, 10.0),
    Variable::parameter_real("stop_tolerance", vr::STOP_TOLERANCE, 0.0005, "A stop missed by more than this is homed on (turn to face it, creep onto it); a large value leaves stops where line-following ends").unit("m").range(0.0001, 1000.0),
    Variable::parameter_real("position_accuracy", vr::POSITION_ACCURACY, crate::sensors::DEFAULT_POSITION_NOISE, "Standard deviation of the measured x and y (the sensors' datasheet): stops are accepted within 3 of it").unit("m").range(0.0, 10.0),
    Variable::parameter_real("heading_accuracy", vr::HEADING_ACCURACY, crate::sensors::DEFAULT_HEADING_NOISE, "Standard deviation of the measured heading (the sensors' datasheet): a turn in place ends within 3 of it").unit("rad").range(0.0, 1.0),
    Variable::parameter_real("effort_weight", vr::EFFORT_WEIGHT, 3.0, "Weight rho of the loops' derivative action in the FNN's learning cost").unit("1").range(0.0, 100.0),
    Variable::parameter_boolean("fnn_enabled", vr::FNN_ENABLED, true, "FNN gain tuning on; off gives the fixed-gain PID"),
    Variable::output_boolean("finished", vr::FINISHED, "The robot reached the end of the route").initial_dependencies(&[]),
    Variable::parameter_choice("route", vr::ROUTE, &ROUTES, 1, "Built-in route, when route_file is empty"),
    Variable::parameter_string("route_file", vr::ROUTE_FILE, "", "A CSV file of x,y waypoints to follow instead of the built-in route (a relative path is tried as given, then in the FMU's resources folder); empty: the built-in route"),
];

const BRAKE_DECELERATION: f64 = 0.5; // m/s²
/// A first measured position farther than this from the route's first point draws a
/// warning (issue 25: a custom route on a system whose robot starts elsewhere).
const START_OFF_ROUTE: f64 = 1.0; // m
const CREEP_SPEED: f64 = 0.02; // m/s
const ARRIVE_TOLERANCE: f64 = 0.002; // m
const TURN_TOLERANCE: f64 = 0.002; // rad
const TURN_RATE_TOLERANCE: f64 = 0.02; // rad/s
const CROSS_TRACK_INTEGRAL_GAIN: f64 = 0.3; // 1/s
const CROSS_TRACK_INTEGRAL_LIMIT: f64 = 0.3; // m·s
const APPROACH_ALIGNMENT: f64 = 0.05; // rad
const APPROACH_TIME_CONSTANT: f64 = 0.5; // s

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Mode {
    #[default]
    Start,
    Drive(usize),
    /// Homing on the stop at the end of segment `.0` (see [`FnnPidController::approach`]);
    /// `.1` is `Some(forwards)` once aligned with the stop and creeping to it.
    Approach(usize, Option<bool>),
    Turn(usize),
    Finished,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct FnnPidController {
    route: Route,
    mode: Mode,
    steering: Pid,
    speed: [Pid; 2],
    fnn: Fnn,
    cross_track_integral: f64,
    speed_errors: [f64; 2],
    speed_error_rates: [f64; 2],
    correction: Correction,
}

/// What guidance asks of the loops for one update ([`FnnPidController::guide`]).
struct Guidance {
    /// Reference heading θ_ref [rad].
    theta_ref: f64,
    /// Reference body speed v_ref [m/s].
    v_ref: f64,
    /// Signed distance from the route, positive left [m].
    cross_track: f64,
    /// Curvature of the bend being driven through, for the feed-forward [1/m]; 0 at a
    /// stop (a corner taken by turning in place).
    curvature: f64,
    /// Fraction of the route's length done.
    progress: f64,
}

/// When a turn in place is done ([`FnnPidController::turn_tolerances`]).
struct TurnTolerances {
    /// Largest |e_θ| [rad].
    heading: f64,
    /// Largest |ė_θ| of the steering loop's filtered derivative [rad/s].
    rate: f64,
}

/// The reference while homing on a stop ([`FnnPidController::approach`]).
struct Approach {
    theta_ref: f64,
    v_ref: f64,
    /// `Some(forwards)` once aligned with the stop and creeping to it.
    creeping: Option<bool>,
}

/// What one update computed, written to the outputs.
struct Report {
    u: [f64; 2],
    gains: Gains,
    heading_error: f64,
    theta_ref: f64,
    v_ref: f64,
    cross_track: f64,
    progress: f64,
}

impl FnnPidController {
    fn stop_distance(&self, segment: usize, along: f64, threshold: f64) -> f64 {
        let mut k = segment;
        while !self.route.stops_after(k, threshold) {
            k += 1;
        }
        self.route.cumulative[k + 1] - self.route.cumulative[segment] - along
    }

    /// After a stop (a corner taken in place, or the route's end): turn in place next, or
    /// finish.
    fn arrive(&mut self, seg: usize, x: f64, y: f64, host: &mut dyn Host) {
        if seg + 1 == self.route.segments() {
            self.mode = Mode::Finished;
            host.event(&|| format!("route finished at ({x:.4}, {y:.4})"));
        } else {
            self.mode = Mode::Turn(seg + 1);
            self.steering.reset();
            self.cross_track_integral = 0.0;
            host.event(&|| {
                format!(
                    "corner at waypoint {} reached at ({x:.4}, {y:.4}); turning in place",
                    seg + 2
                )
            });
        }
    }

    /// How far from a stop the robot may end and count as on it: `stop_tolerance`, or
    /// three standard deviations of the measured position when that is larger. A miss
    /// smaller than the measurement's own noise cannot be seen, and homing on it would
    /// chase the noise: turning in place towards a point a few millimetres to the side
    /// means a turn of tens of degrees whose direction is mostly the noise of that sample.
    fn stop_tolerance(v: Vars) -> f64 {
        v.stop_tolerance().max(3.0 * v.position_accuracy())
    }

    /// When a turn in place is done: |e_θ| below `TURN_TOLERANCE` or 3σ of the measured
    /// heading, and the steering loop's filtered ė_θ below `TURN_RATE_TOLERANCE` or 3σ of
    /// what white heading noise alone puts into it. With 2 mrad of heading noise a
    /// 2 mrad band is left by a third of the samples, and the filtered difference quotient
    /// of the noise alone (σ·(a/dt)·√(1 + a/(2 − a)), a = dt/(T_f + dt), ≈ 0.035 rad/s at
    /// 10 ms) is above the 0.02 rad/s bar most of the time: the robot would turn forever.
    fn turn_tolerances(&self, v: Vars, dt: f64) -> TurnTolerances {
        let sigma = v.heading_accuracy();
        let a = dt / (self.steering.derivative_filter + dt);
        let rate_noise = sigma * a / dt * (1.0 + a / (2.0 - a)).sqrt();
        TurnTolerances {
            heading: TURN_TOLERANCE.max(3.0 * sigma),
            rate: TURN_RATE_TOLERANCE.max(3.0 * rate_noise),
        }
    }

    /// Homing on a stop the line-following left off to the side: a stop is where the
    /// robot inspects (Table 4's key positions), and line-following under side slip ends
    /// a segment with the route's lateral error, millimetres to a centimetre. A tracked
    /// robot can turn in place, so it turns to face the stop (forwards or backwards,
    /// whichever is the smaller turn), then creeps to it at `d/τ` (at most the creep
    /// speed); the direction is fixed once aligned.
    fn approach(stop: (f64, f64), x: f64, y: f64, theta: f64, creeping: Option<bool>) -> Approach {
        let (dx, dy) = (stop.0 - x, stop.1 - y);
        let bearing = libm::atan2(dy, dx);
        let forwards =
            creeping.unwrap_or(wrap_angle(bearing - theta).abs() <= std::f64::consts::FRAC_PI_2);
        let theta_ref = if forwards {
            bearing
        } else {
            wrap_angle(bearing + std::f64::consts::PI)
        };
        let creeping = creeping
            .or((wrap_angle(theta_ref - theta).abs() < APPROACH_ALIGNMENT).then_some(forwards));
        let speed = (libm::hypot(dx, dy) / APPROACH_TIME_CONSTANT).min(CREEP_SPEED);
        let v_ref = match creeping {
            None => 0.0,
            Some(true) => speed,
            Some(false) => -speed,
        };
        Approach {
            theta_ref,
            v_ref,
            creeping,
        }
    }

    /// Guidance: where the robot is on its route (the mode's transitions), and the
    /// references that follow.
    fn guide(&mut self, v: Vars, dt: f64, host: &mut dyn Host) -> Guidance {
        let (x, y, theta) = (v.x(), v.y(), v.theta());
        let threshold = v.corner_threshold();
        let cruise = v.cruise_speed();
        let lookahead = v.lookahead();
        let last = self.route.segments() - 1;
        if self.mode == Mode::Start {
            self.mode = Mode::Turn(0);
            let (x0, y0) = self.route.points[0];
            let off = libm::hypot(x - x0, y - y0);
            if off > START_OFF_ROUTE {
                host.warn_once("start off route", &|| {
                    format!(
                        "the robot starts {off:.2} m from its route's first point ({x0}, {y0}): \
                         it drives there first; to start on the route, set the robot's x0, y0 \
                         (and theta0 along the first segment), as `tunnel-cosim route` does"
                    )
                });
            }
        }
        loop {
            match self.mode {
                Mode::Drive(seg) => {
                    let p = self.route.project(seg, x, y);
                    if p.along < p.length - ARRIVE_TOLERANCE {
                        break;
                    }
                    let stop = self.route.stops_after(seg, threshold);
                    let (vx, vy) = self.route.points[seg + 1];
                    if !stop {
                        self.mode = Mode::Drive(seg + 1);
                    } else if libm::hypot(vx - x, vy - y) > Self::stop_tolerance(v) {
                        self.mode = Mode::Approach(seg, None);
                        self.steering.reset();
                        host.event(&|| format!("stop at waypoint {} missed by {:.1} mm at ({x:.4}, {y:.4}); homing on it", seg + 2, 1e3 * libm::hypot(vx - x, vy - y)));
                    } else {
                        self.arrive(seg, x, y, host);
                    }
                }
                Mode::Approach(seg, creeping) => {
                    let (vx, vy) = self.route.points[seg + 1];
                    let (dx, dy) = (vx - x, vy - y);
                    // Done when within tolerance, or when the stop falls behind the
                    // direction of travel while creeping (it passed as close as it could).
                    let ahead = dx * libm::cos(theta) + dy * libm::sin(theta);
                    let behind = match creeping {
                        Some(true) => ahead <= 0.0,
                        Some(false) => ahead >= 0.0,
                        None => false,
                    };
                    if libm::hypot(dx, dy) <= Self::stop_tolerance(v) || behind {
                        self.arrive(seg, x, y, host);
                        continue;
                    }
                    break;
                }
                Mode::Turn(seg) => {
                    let error = wrap_angle(self.route.heading(seg) - theta);
                    let tolerances = self.turn_tolerances(v, dt);
                    if error.abs() < tolerances.heading
                        && self.steering.derivative.abs() < tolerances.rate
                    {
                        self.mode = Mode::Drive(seg);
                        self.steering.reset();
                        continue;
                    }
                    break;
                }
                Mode::Start | Mode::Finished => break,
            }
        }
        match self.mode {
            Mode::Drive(seg) => {
                let p = self.route.project(seg, x, y);
                self.cross_track_integral = (self.cross_track_integral + p.cross_track * dt)
                    .clamp(-CROSS_TRACK_INTEGRAL_LIMIT, CROSS_TRACK_INTEGRAL_LIMIT);
                let correction = -libm::atan(
                    (p.cross_track + CROSS_TRACK_INTEGRAL_GAIN * self.cross_track_integral)
                        / lookahead,
                );
                let d = self.stop_distance(seg, p.along, threshold);
                let v_ref = if d > ARRIVE_TOLERANCE {
                    (2.0 * BRAKE_DECELERATION * d)
                        .sqrt()
                        .clamp(CREEP_SPEED, cruise)
                } else {
                    0.0
                };
                let curvature = if self.route.stops_after(seg, threshold) {
                    0.0
                } else {
                    self.route.corner(seg) / p.length
                };
                let progress = (self.route.cumulative[seg] + p.along.clamp(0.0, p.length))
                    / self.route.length();
                Guidance {
                    theta_ref: p.heading + correction,
                    v_ref,
                    cross_track: p.cross_track,
                    curvature,
                    progress,
                }
            }
            Mode::Approach(seg, creeping) => {
                let approach = Self::approach(self.route.points[seg + 1], x, y, theta, creeping);
                self.mode = Mode::Approach(seg, approach.creeping);
                Guidance {
                    theta_ref: approach.theta_ref,
                    v_ref: approach.v_ref,
                    cross_track: self.route.project(seg, x, y).cross_track,
                    curvature: 0.0,
                    progress: self.route.cumulative[seg + 1] / self.route.length(),
                }
            }
            Mode::Turn(seg) => Guidance {
                theta_ref: self.route.heading(seg),
                v_ref: 0.0,
                cross_track: self.route.project(seg, x, y).cross_track,
                curvature: 0.0,
                progress: self.route.cumulative[seg] / self.route.length(),
            },
            Mode::Start | Mode::Finished => Guidance {
                theta_ref: self.route.heading(last),
                v_ref: 0.0,
                cross_track: self.route.project(last, x, y).cross_track,
                curvature: 0.0,
                progress: 1.0,
            },
        }
    }

    fn update(&mut self, v: Vars, dt: f64, host: &mut dyn Host) -> Report {
        let (theta, v_meas) = (v.theta(), [v.v_left(), v.v_right()]);
        let Guidance {
            theta_ref,
            v_ref,
            cross_track,
            curvature,
            progress,
        } = self.guide(v, dt, host);
        let heading_error = wrap_angle(theta_ref - theta);
        let heading_rate = self
            .steering
            .previous_error
            .map_or(0.0, |p| wrap_angle(heading_error - p) / dt);

        let fnn_enabled = v.fnn_enabled();
        let base = Gains {
            kp: v.kp0(),
            ki: v.ki0(),
            kd: v.kd0(),
        };
        self.correction = if fnn_enabled {
            let inputs = [
                self.speed_errors[0],
                self.speed_error_rates[0],
                self.speed_errors[1],
                self.speed_error_rates[1],
                heading_error,
                heading_rate,
            ];
            self.fnn.forward(&inputs)
        } else {
            Correction::default()
        };
        let d = self.correction.delta;
        let gains = Gains {
            kp: (base.kp + d[0]).max(0.0),
            ki: (base.ki + d[1]).max(0.0),
            kd: (base.kd + d[2]).max(0.0),
        };

        let steering_active = matches!(
            self.mode,
            Mode::Drive(_) | Mode::Approach(..) | Mode::Turn(_)
        );
        let gauge = v.track_gauge();
        let delta_v = if steering_active {
            let feed_forward = curvature * v_ref * gauge;
            (self
                .steering
                .update(heading_error, dt, gains, |e, p| wrap_angle(e - p))
                + feed_forward)
                .clamp(-self.steering.limit, self.steering.limit)
        } else {
            self.steering.reset();
            0.0
        };
        let references = [v_ref - 0.5 * delta_v, v_ref + 0.5 * delta_v];
        let max_speed = v.max_speed();
        let mut u = [0.0; 2];
        for s in 0..2 {
            let e = references[s] - v_meas[s];
            let feedback = self.speed[s].update(e, dt, gains, |e, p| e - p);
            u[s] = (references[s] / max_speed + feedback).clamp(-1.0, 1.0);
            self.speed_errors[s] = e;
            self.speed_error_rates[s] = self.speed[s].derivative;
        }

        if fnn_enabled {
            let universe = self.fnn.config.universe;
            let signal = |pid: &Pid, e: f64, universe: f64, weight: f64| {
                let [_, integral, derivative] = pid.sensitivities(e);
                LoopSignals {
                    error: e,
                    integral,
                    derivative,
                    scale: pid.scale,
                    universe,
                    weight,
                }
            };
            let loops = [
                signal(&self.speed[0], self.speed_errors[0], universe[0], 1.0),
                signal(&self.speed[1], self.speed_errors[1], universe[2], 1.0),
                signal(
                    &self.steering,
                    if steering_active { heading_error } else { 0.0 },
                    universe[4],
                    v.steering_weight(),
                ),
            ];
            self.fnn.learn(&loops);
        }
        Report {
            u,
            gains,
            heading_error,
            theta_ref,
            v_ref,
            cross_track,
            progress,
        }
    }

    fn write(&self, report: &Report, mut out: VarsMut) {
        *out.u_left() = report.u[0];
        *out.u_right() = report.u[1];
        *out.kp() = report.gains.kp;
        *out.ki() = report.gains.ki;
        *out.kd() = report.gains.kd;
        *out.heading_error() = report.heading_error;
        *out.speed_error_left() = self.speed_errors[0];
        *out.speed_error_right() = self.speed_errors[1];
        *out.theta_ref() = report.theta_ref;
        *out.v_ref() = report.v_ref;
        *out.cross_track_error() = report.cross_track;
        *out.progress() = report.progress;
        *out.delta_kp() = self.correction.delta[0];
        *out.delta_ki() = self.correction.delta[1];
        *out.delta_kd() = self.correction.delta[2];
        *out.finished() = self.mode == Mode::Finished;
    }
}

impl Model for FnnPidController {
    const INFO: ModelInfo = ModelInfo {
        identifier: "FnnPidController",
        description: "Route guidance and PID track/steering control with gains tuned online by a six-layer fuzzy neural network",
        start_time: 0.0,
        stop_time: 60.0,
        step_size: 0.01,
    };
    const VARIABLES: &'static [Variable] = VARIABLES;
    const EVENTS: &'static str =
        "the route it follows (waypoints, length), each corner reached or a stop missed (then homed on), the end of the route";

    fn initialize(&mut self, values: &mut Values, host: &mut dyn Host) -> Result<(), ModelError> {
        let v = Vars(values);
        let file = v.route_file();
        let route = if file.is_empty() {
            Route::built_in(
                v.route().name(),
                v.straight_length(),
                v.arc_radius(),
                host.resource_dir(),
            )?
        } else {
            Route::from_file(file, host.resource_dir())?
        };
        let base = [v.kp0(), v.ki0(), v.kd0()];
        let scale = v.gain_correction_scale();
        let d_scale = v.derivative_correction_scale();
        let config = FnnConfig {
            limit: [base[0] * scale, base[1] * scale, base[2] * d_scale],
            learning_rate: v.learning_rate(),
            momentum: v.momentum(),
            effort_weight: v.effort_weight(),
            base_kd: base[2],
            ..FnnConfig::default()
        };
        *self = FnnPidController {
            route,
            mode: Mode::Start,
            steering: Pid::new(4.0, 0.3, 0.8, 0.05),
            speed: [Pid::new(2.0, 0.1, 1.0, 0.02), Pid::new(2.0, 0.1, 1.0, 0.02)],
            fnn: Fnn::new(config),
            ..FnnPidController::default()
        };
        host.event(&|| {
            format!(
                "route with {} waypoints, {:.2} m",
                self.route.points.len(),
                self.route.length()
            )
        });
        let report = Report {
            u: [0.0; 2],
            gains: Gains {
                kp: base[0],
                ki: base[1],
                kd: base[2],
            },
            heading_error: 0.0,
            theta_ref: self.route.heading(0),
            v_ref: 0.0,
            cross_track: self.route.project(0, v.x(), v.y()).cross_track,
            progress: 0.0,
        };
        self.write(&report, VarsMut(values));
        Ok(())
    }

    fn step(
        &mut self,
        values: &mut Values,
        _time: f64,
        step: f64,
        host: &mut dyn Host,
    ) -> Result<(), ModelError> {
        let report = self.update(Vars(values), step, host);
        self.write(&report, VarsMut(values));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_named_variables_are_the_declared_ones() {
        fmi2_export::named::check(VARIABLES, Vars::NAMED).unwrap();
    }
}
