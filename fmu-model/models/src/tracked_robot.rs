//! TrackedRobot: the plant of docs/MODEL.md §3, the paper's eq. 1-3 with drive lag and terrain.
//!
//! * Drive: `T_m·dω_s/dt = ω_max,s·u_s − ω_s − ω_load,s`, with `ω_max = 2·v_max/D`,
//!   `ω_max,l = ω_max·(1 − a/2)·g_l`, `ω_max,r = ω_max·(1 + a/2)·g_r` (`drive_asymmetry` a,
//!   `drive_gain_left`/`_right` g) and the
//!   load speed drop `ω_load,s = ω_max·(load_s·tanh(ω_s/ω_ε) + grade_sensitivity·sin(slope))`:
//!   resistance opposes the sense of rotation (smoothly, so a robot at rest does not
//!   creep), gravity on a slope (positive uphill along the heading) slows both tracks.
//! * Parameters that wear, weather or a payload change are tunable, so a scenario can
//!   change them during a run: `drive_gain_left`/`_right`, `slip_scale_left`/`_right`
//!   (factors on the terrain's slip inputs), `motor_time_constant`, `drive_asymmetry` and
//!   `sprocket_diameter`. `ω_max` is fixed at initialization: a smaller `D` later (wear)
//!   leaves the motors' top speed and so lowers the tracks' top ground speed.
//! * Ground speed `v_s = (D/2)·ω_s·(1 − s_s·i_s)` (`s` the slip scale, the product held to
//!   [0, 1]); body `v = (v_l + v_r)/2`,
//!   `ω = (v_r − v_l)/(χ·L)`, lateral `v_y = v·tan α`.
//! * Pose `ẋ = v cosθ − v_y sinθ`, `ẏ = v sinθ + v_y cosθ`, `θ̇ = ω`.
//! * Integration (issue 15), `integrator`: by default Dormand-Prince 5(4) with error
//!   control ([`crate::dopri`]), each component's local error below
//!   `integration_tolerance` (absolute: m, rad, rad/s), taking the steps the dynamics
//!   need: on the keypoints route at 10 ms, 91,426 accepted and 316 rejected steps for
//!   90,000 communication steps, 7.1 evaluations of the ODE per communication step (the
//!   drive lag's time constant is 50-300 ms). `rk4` is the method of the plant before:
//!   classic RK4 in `ceil(h / max_substep)` equal substeps, 40 evaluations per 10 ms at
//!   the 1 ms default. `rk4` at 0.1 ms is the reference the default is held to, within
//!   1e-6 m and rad: over the keypoints route in the closed loop
//!   (`tests/plant_integrator.rs`) and over 300 s of random commands and terrain open
//!   loop (`tests/tracked_robot_physics.rs`). Either way the results do not depend on
//!   the master's step size beyond the integration error.
//!
//! Sign convention: θ counter-clockwise from +x, so a faster right track turns left
//! (ω > 0). The paper's eq. 2 writes `(ṽ − v̄)/L` with the opposite sign; with zero slip,
//! α = 0 and χ = 1 this model is exactly eq. 1-3 in the usual robotics convention.
//! Inputs outside their physical range (fmpy's SSP master sends 0 for every input on its
//! first step, also for `icr_expansion`) are clamped with one warning per input.

use fmi2_export::{Host, Model, ModelError, ModelInfo, Values, Variable};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// Real value references, grouped as declared.
pub mod vr {
    pub const U_LEFT: u32 = 0;
    pub const U_RIGHT: u32 = 1;
    pub const SLIP_LEFT: u32 = 2;
    pub const SLIP_RIGHT: u32 = 3;
    pub const SIDE_SLIP: u32 = 4;
    pub const ICR_EXPANSION: u32 = 5;
    pub const LOAD_LEFT: u32 = 6;
    pub const LOAD_RIGHT: u32 = 7;
    pub const SLOPE: u32 = 8;
    pub const X: u32 = 9;
    pub const Y: u32 = 10;
    pub const THETA: u32 = 11;
    pub const V_LEFT: u32 = 12;
    pub const V_RIGHT: u32 = 13;
    pub const V: u32 = 14;
    pub const YAW_RATE: u32 = 15;
    pub const OMEGA_LEFT: u32 = 16;
    pub const OMEGA_RIGHT: u32 = 17;
    pub const DISTANCE: u32 = 18;
    pub const TRACK_GAUGE: u32 = 19;
    pub const SPROCKET_DIAMETER: u32 = 20;
    pub const MAX_SPEED: u32 = 21;
    pub const MOTOR_TIME_CONSTANT: u32 = 22;
    pub const X0: u32 = 23;
    pub const Y0: u32 = 24;
    pub const THETA0: u32 = 25;
    pub const MAX_SUBSTEP: u32 = 26;
    pub const GRADE_SENSITIVITY: u32 = 27;
    pub const DRIVE_ASYMMETRY: u32 = 28;
    pub const INTEGRATION_TOLERANCE: u32 = 29;
    pub const DRIVE_GAIN_LEFT: u32 = 30;
    pub const DRIVE_GAIN_RIGHT: u32 = 31;
    pub const SLIP_SCALE_LEFT: u32 = 32;
    pub const SLIP_SCALE_RIGHT: u32 = 33;
    // Integer (choice)
    pub const INTEGRATOR: u32 = 0;
}

fmi2_export::choice! {
    /// `integrator`: how a communication step is integrated.
    pub enum Integrator as INTEGRATOR {
        name: "Integrator",
        description: "How the plant integrates its ODE over a communication step",
        DormandPrince = "dormand_prince": "Dormand-Prince 5(4), error-controlled (integration_tolerance)",
        Rk4 = "rk4": "Classic RK4 in equal substeps of at most max_substep",
    }
}

fmi2_export::named_variables! {
    /// TrackedRobot's variables by name (`fmi2_export::named`).
    pub struct Vars, VarsMut {
        real {
            u_left = vr::U_LEFT,
            u_right = vr::U_RIGHT,
            slip_left = vr::SLIP_LEFT,
            slip_right = vr::SLIP_RIGHT,
            side_slip = vr::SIDE_SLIP,
            icr_expansion = vr::ICR_EXPANSION,
            load_left = vr::LOAD_LEFT,
            load_right = vr::LOAD_RIGHT,
            slope = vr::SLOPE,
            x = vr::X,
            y = vr::Y,
            theta = vr::THETA,
            v_left = vr::V_LEFT,
            v_right = vr::V_RIGHT,
            v = vr::V,
            yaw_rate = vr::YAW_RATE,
            omega_left = vr::OMEGA_LEFT,
            omega_right = vr::OMEGA_RIGHT,
            distance = vr::DISTANCE,
            track_gauge = vr::TRACK_GAUGE,
            sprocket_diameter = vr::SPROCKET_DIAMETER,
            max_speed = vr::MAX_SPEED,
            motor_time_constant = vr::MOTOR_TIME_CONSTANT,
            x0 = vr::X0,
            y0 = vr::Y0,
            theta0 = vr::THETA0,
            max_substep = vr::MAX_SUBSTEP,
            grade_sensitivity = vr::GRADE_SENSITIVITY,
            drive_asymmetry = vr::DRIVE_ASYMMETRY,
            integration_tolerance = vr::INTEGRATION_TOLERANCE,
            drive_gain_left = vr::DRIVE_GAIN_LEFT,
            drive_gain_right = vr::DRIVE_GAIN_RIGHT,
            slip_scale_left = vr::SLIP_SCALE_LEFT,
            slip_scale_right = vr::SLIP_SCALE_RIGHT,
        }
        choice {
            integrator: Integrator = vr::INTEGRATOR,
        }
    }
}

/// `integration_tolerance`'s default: the largest local error per step, absolute. Measured
/// against RK4 at 0.1 ms: 1e-7 gives at most 3.9e-9 rad (closed loop, keypoints) and
/// 3.9e-8 m (open loop), 250x and 25x inside the 1e-6 the plant is held to; 1e-8 gives
/// 3.2e-9 and 1.3e-9 for 30 % more evaluations (9.3 a step instead of 7.1); 1e-6 is
/// already 3.9e-6 rad off on keypoints.
pub const DEFAULT_TOLERANCE: f64 = 1e-7;

/// Physical range each terrain/drive input is clamped to: (vr, name, min, max).
const INPUT_RANGES: [(u32, &str, f64, f64); 9] = [
    (vr::U_LEFT, "u_left", -1.0, 1.0),
    (vr::U_RIGHT, "u_right", -1.0, 1.0),
    (vr::SLIP_LEFT, "slip_left", 0.0, 1.0),
    (vr::SLIP_RIGHT, "slip_right", 0.0, 1.0),
    (vr::SIDE_SLIP, "side_slip", -0.5, 0.5),
    (vr::ICR_EXPANSION, "icr_expansion", 1.0, 5.0),
    (vr::LOAD_LEFT, "load_left", 0.0, 1.0),
    (vr::LOAD_RIGHT, "load_right", 0.0, 1.0),
    (vr::SLOPE, "slope", -0.8, 0.8),
];

const fn input(i: usize, start: f64, unit: &'static str, description: &'static str) -> Variable {
    let (vr, name, min, max) = INPUT_RANGES[i];
    Variable::input_real(name, vr, start, description)
        .unit(unit)
        .range(min, max)
}

const VARIABLES: &[Variable] = &[
    input(0, 0.0, "1", "Left drive command, fraction of full speed (clamped to [-1, 1])"),
    input(1, 0.0, "1", "Right drive command, fraction of full speed (clamped to [-1, 1])"),
    input(2, 0.0, "1", "Longitudinal slip ratio of the left track"),
    input(3, 0.0, "1", "Longitudinal slip ratio of the right track"),
    input(4, 0.0, "rad", "Side-slip angle alpha: lateral velocity is v*tan(alpha)"),
    input(5, 1.0, "1", "ICR expansion factor chi >= 1: yaw rate is (v_right - v_left)/(chi*L)"),
    input(6, 0.0, "1", "Rolling resistance of the left track, as a fraction of top sprocket speed lost"),
    input(7, 0.0, "1", "Rolling resistance of the right track, as a fraction of top sprocket speed lost"),
    input(8, 0.0, "rad", "Ground slope along the heading, positive uphill"),
    Variable::output_real("x", vr::X, "Position x of the body centre").unit("m").initial_dependencies(&["x0"]),
    Variable::output_real("y", vr::Y, "Position y of the body centre").unit("m").initial_dependencies(&["y0"]),
    Variable::output_real("theta", vr::THETA, "Heading, counter-clockwise from +x, unwrapped").unit("rad").initial_dependencies(&["theta0"]),
    Variable::output_real("v_left", vr::V_LEFT, "Ground speed of the left track").unit("m/s").initial_dependencies(&[]),
    Variable::output_real("v_right", vr::V_RIGHT, "Ground speed of the right track").unit("m/s").initial_dependencies(&[]),
    Variable::output_real("v", vr::V, "Longitudinal body speed").unit("m/s").initial_dependencies(&[]),
    Variable::output_real("yaw_rate", vr::YAW_RATE, "Yaw rate, counter-clockwise positive").unit("rad/s").initial_dependencies(&[]),
    Variable::output_real("omega_left", vr::OMEGA_LEFT, "Left sprocket angular speed").unit("rad/s").initial_dependencies(&[]),
    Variable::output_real("omega_right", vr::OMEGA_RIGHT, "Right sprocket angular speed").unit("rad/s").initial_dependencies(&[]),
    Variable::output_real("distance", vr::DISTANCE, "Path length travelled by the body centre").unit("m").initial_dependencies(&[]),
    Variable::parameter_real("track_gauge", vr::TRACK_GAUGE, 0.55, "Distance L between the track centres").unit("m").range(0.1, 5.0),
    Variable::parameter_real("sprocket_diameter", vr::SPROCKET_DIAMETER, 0.17, "Diameter D of the track drive wheel; changed during the run (wear), the motors keep their top speed, so the tracks' top ground speed scales with D").unit("m").range(0.01, 2.0).tunable(),
    Variable::parameter_real("max_speed", vr::MAX_SPEED, 1.5, "Track speed at full command (Table 1: 1.5 m/s)").unit("m/s").range(0.01, 20.0),
    Variable::parameter_real("motor_time_constant", vr::MOTOR_TIME_CONSTANT, 0.1, "First-order lag T_m of each drive (a payload makes it longer)").unit("s").range(1e-4, 10.0).tunable(),
    Variable::parameter_real("x0", vr::X0, 0.0, "Initial position x").unit("m"),
    Variable::parameter_real("y0", vr::Y0, 0.0, "Initial position y").unit("m"),
    Variable::parameter_real("theta0", vr::THETA0, 0.0, "Initial heading").unit("rad"),
    Variable::parameter_real("max_substep", vr::MAX_SUBSTEP, 1e-3, "Largest internal substep of integrator = rk4").unit("s").range(1e-6, 1.0),
    Variable::parameter_real("grade_sensitivity", vr::GRADE_SENSITIVITY, 1.0, "Fraction of top sprocket speed lost per unit sin(slope)").unit("1").range(0.0, 10.0),
    Variable::parameter_real("drive_asymmetry", vr::DRIVE_ASYMMETRY, 0.0, "Right drive gain minus left drive gain, relative: the right track's top speed is (1 + a/2) and the left's (1 - a/2) of max_speed").unit("1").range(-0.5, 0.5).tunable(),
    Variable::parameter_real("integration_tolerance", vr::INTEGRATION_TOLERANCE, DEFAULT_TOLERANCE, "Largest local error per internal step of integrator = dormand_prince, absolute in each state's unit (m, rad, rad/s)").unit("1").range(1e-14, 1e-2),
    Variable::parameter_real("drive_gain_left", vr::DRIVE_GAIN_LEFT, 1.0, "Gain of the left drive: its top sprocket speed is this fraction of the rated one (a weak motor, a worn gearbox)").unit("1").range(0.0, 2.0).tunable(),
    Variable::parameter_real("drive_gain_right", vr::DRIVE_GAIN_RIGHT, 1.0, "Gain of the right drive: its top sprocket speed is this fraction of the rated one").unit("1").range(0.0, 2.0).tunable(),
    Variable::parameter_real("slip_scale_left", vr::SLIP_SCALE_LEFT, 1.0, "Factor on the left track's slip input (a wet floor: 2 doubles it); the product is held to [0, 1]").unit("1").range(0.0, 10.0).tunable(),
    Variable::parameter_real("slip_scale_right", vr::SLIP_SCALE_RIGHT, 1.0, "Factor on the right track's slip input; the product is held to [0, 1]").unit("1").range(0.0, 10.0).tunable(),
    Variable::parameter_choice("integrator", vr::INTEGRATOR, &INTEGRATOR, 1, "How the ODE is integrated over a communication step"),
];

/// Parameters and held inputs of one communication step.
struct Drive {
    half_d: f64,
    omega_max: f64,
    /// Sprocket speed at full command per track, `ω_max·(1 ∓ a/2)`: two drives of one
    /// type differ (motor constants, gearbox losses, controller calibration), by a few
    /// percent; the speed loops see it as a steady one-sided disturbance.
    omega_drive: [f64; 2],
    time_constant: f64,
    u: [f64; 2],
    slip: [f64; 2],
    load: [f64; 2],
    tan_alpha: f64,
    /// `√(1 + tan²α)`: the path speed `hypot(v, v·tanα)` is `|v|` times it, one
    /// multiplication per evaluation instead of a `hypot`.
    sec_alpha: f64,
    /// Held for the whole communication step, so computed once per step instead of in
    /// each of the 4 RK4 evaluations of each substep (same expressions, same bits):
    /// `χ·L`, the smoothing speed `ω_ε = 0.02·ω_max` and `grade_sensitivity·sin(slope)`.
    chi_gauge: f64,
    omega_eps: f64,
    grade: f64,
}

/// State vector `q`: x, y, θ, ω_l, ω_r, distance.
type State = SVector<f64, 6>;

impl Drive {
    /// The drive of the step from the values set now; `omega_max` the motors' rated top
    /// sprocket speed, fixed at initialization (`2·max_speed/D` with the `D` then).
    fn from_values(v: Vars, omega_max: f64, host: &mut dyn Host) -> Drive {
        // In INPUT_RANGES' order (the test `each_input_is_clamped_to_its_own_range`).
        let inputs = [
            v.u_left(),
            v.u_right(),
            v.slip_left(),
            v.slip_right(),
            v.side_slip(),
            v.icr_expansion(),
            v.load_left(),
            v.load_right(),
            v.slope(),
        ];
        let mut held = [0.0; 9];
        for ((slot, x), &(_, name, min, max)) in held.iter_mut().zip(inputs).zip(&INPUT_RANGES) {
            *slot = x.clamp(min, max);
            if *slot != x {
                host.warn_once(name, &|| format!("input {name} = {x} is outside [{min}, {max}]; clamped (further clamps not reported)"));
            }
        }
        let [u_l, u_r, slip_l, slip_r, alpha, chi, load_l, load_r, slope] = held;
        let tan_alpha = libm::tan(alpha);
        let asymmetry = v.drive_asymmetry();
        Drive {
            half_d: v.sprocket_diameter() / 2.0,
            omega_max,
            omega_drive: [
                omega_max * (1.0 - 0.5 * asymmetry) * v.drive_gain_left(),
                omega_max * (1.0 + 0.5 * asymmetry) * v.drive_gain_right(),
            ],
            time_constant: v.motor_time_constant(),
            u: [u_l, u_r],
            slip: [
                (slip_l * v.slip_scale_left()).clamp(0.0, 1.0),
                (slip_r * v.slip_scale_right()).clamp(0.0, 1.0),
            ],
            load: [load_l, load_r],
            tan_alpha,
            sec_alpha: (1.0 + tan_alpha * tan_alpha).sqrt(),
            chi_gauge: chi * v.track_gauge(),
            omega_eps: 0.02 * omega_max,
            grade: v.grade_sensitivity() * libm::sin(slope),
        }
    }

    fn track_speeds(&self, s: &State) -> [f64; 2] {
        [
            self.half_d * s[3] * (1.0 - self.slip[0]),
            self.half_d * s[4] * (1.0 - self.slip[1]),
        ]
    }

    fn derivative(&self, s: &State) -> State {
        let [v_l, v_r] = self.track_speeds(s);
        let v = 0.5 * (v_l + v_r);
        let yaw_rate = (v_r - v_l) / self.chi_gauge;
        let v_y = v * self.tan_alpha;
        let (sin, cos) = libm::sincos(s[2]);
        let motor = |k: usize, omega: f64| {
            // No load, no `tanh` (the single scene's clean floor): 0·tanh(·) is ±0, and
            // adding ±0 to the grade term changes nothing.
            let resistance = if self.load[k] == 0.0 {
                0.0
            } else {
                self.load[k] * libm::tanh(omega / self.omega_eps)
            };
            let drop = self.omega_max * (resistance + self.grade);
            (self.omega_drive[k] * self.u[k] - omega - drop) / self.time_constant
        };
        State::new(
            v * cos - v_y * sin,
            v * sin + v_y * cos,
            yaw_rate,
            motor(0, s[3]),
            motor(1, s[4]),
            v.abs() * self.sec_alpha,
        )
    }

    /// One classic RK4 step `q + dt/6·(k₁ + 2k₂ + 2k₃ + k₄)`, each component's operations
    /// in the order of the array loop before nalgebra (same bits).
    fn rk4(&self, q: &State, dt: f64) -> State {
        let k1 = self.derivative(q);
        let k2 = self.derivative(&(q + k1 * (dt / 2.0)));
        let k3 = self.derivative(&(q + k2 * (dt / 2.0)));
        let k4 = self.derivative(&(q + k3 * dt));
        q + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
    }
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TrackedRobot {
    state: State,
    /// The motors' rated top sprocket speed `2·max_speed/D` [rad/s], from the diameter
    /// at initialization: a diameter changed later (wear) changes the ground speed.
    omega_max: f64,
    /// Dormand-Prince's proposed first step for the next communication step (0: none
    /// yet, the whole step is tried first).
    next_step: f64,
}

impl TrackedRobot {
    fn write_outputs(&self, drive: &Drive, mut out: VarsMut) {
        let s = &self.state;
        let [v_l, v_r] = drive.track_speeds(s);
        *out.x() = s[0];
        *out.y() = s[1];
        *out.theta() = s[2];
        *out.omega_left() = s[3];
        *out.omega_right() = s[4];
        *out.distance() = s[5];
        *out.v_left() = v_l;
        *out.v_right() = v_r;
        *out.v() = 0.5 * (v_l + v_r);
        *out.yaw_rate() = (v_r - v_l) / drive.chi_gauge;
    }
}

impl Model for TrackedRobot {
    const INFO: ModelInfo = ModelInfo {
        identifier: "TrackedRobot",
        description: "Tracked tunnel-inspection robot: differential-drive kinematics (paper eq. 1-3) with drive lag, slip, side slip, ICR expansion and terrain load",
        start_time: 0.0,
        stop_time: 10.0,
        step_size: 0.01,
    };
    const VARIABLES: &'static [Variable] = VARIABLES;

    fn initialize(&mut self, values: &mut Values, host: &mut dyn Host) -> Result<(), ModelError> {
        let v = Vars(values);
        self.state = State::new(v.x0(), v.y0(), v.theta0(), 0.0, 0.0, 0.0);
        self.next_step = 0.0;
        self.omega_max = 2.0 * v.max_speed() / v.sprocket_diameter();
        let drive = Drive::from_values(v, self.omega_max, host);
        self.write_outputs(&drive, VarsMut(values));
        Ok(())
    }

    fn step(
        &mut self,
        values: &mut Values,
        _time: f64,
        step: f64,
        host: &mut dyn Host,
    ) -> Result<(), ModelError> {
        let v = Vars(values);
        let drive = Drive::from_values(v, self.omega_max, host);
        if v.integrator() == Integrator::Rk4 {
            let max_substep = v.max_substep();
            let substeps = (step / max_substep).ceil().max(1.0);
            if substeps > 1e7 {
                return Err(format!(
                    "step {step} s needs {substeps} substeps of at most {max_substep} s; refusing"
                )
                .into());
            }
            let dt = step / substeps;
            for _ in 0..substeps as u64 {
                self.state = drive.rk4(&self.state, dt);
            }
        } else {
            let tolerance = v.integration_tolerance();
            let first = if self.next_step > 0.0 {
                self.next_step
            } else {
                step
            };
            let outcome = crate::dopri::integrate(
                |s| drive.derivative(s),
                &mut self.state,
                step,
                first,
                tolerance,
            )
            .map_err(|e| format!("integrating over {step} s: {e}"))?;
            self.next_step = outcome.next_step;
        }
        if self.state.iter().any(|x| !x.is_finite()) {
            return Err(format!("the state became non-finite: {:?}", self.state.as_slice()).into());
        }
        self.write_outputs(&drive, VarsMut(values));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::SilentHost;

    #[test]
    fn the_named_variables_are_the_declared_ones() {
        fmi2_export::named::check(VARIABLES, Vars::NAMED).unwrap();
    }

    /// The inputs are read by name in INPUT_RANGES' order: each one out of range is
    /// clamped to its own row's range and reported under its own name.
    #[test]
    fn each_input_is_clamped_to_its_own_range() {
        for &(vr, name, min, max) in &INPUT_RANGES {
            let mut values = Values::from_start(VARIABLES);
            *fmi2_export::named::real_mut(&mut values, vr) = max + 1.0;
            let mut host = SilentHost::default();
            let drive = Drive::from_values(Vars(&values), 1.0, &mut host);
            assert_eq!(host.warnings.len(), 1, "{name}: {:?}", host.warnings);
            assert!(
                host.warnings[0].starts_with(&format!("input {name} = {}", max + 1.0)),
                "{name}: {:?}",
                host.warnings
            );
            let held = match name {
                "u_left" => drive.u[0],
                "u_right" => drive.u[1],
                "slip_left" => drive.slip[0],
                "slip_right" => drive.slip[1],
                "side_slip" => libm::atan(drive.tan_alpha),
                "icr_expansion" => drive.chi_gauge / Vars(&values).track_gauge(),
                "load_left" => drive.load[0],
                "load_right" => drive.load[1],
                "slope" => libm::asin(drive.grade),
                other => panic!("{other} has no range"),
            };
            assert!(
                (held - max).abs() < 1e-12,
                "{name}: {held} (max {max}, min {min})"
            );
        }
    }
}
