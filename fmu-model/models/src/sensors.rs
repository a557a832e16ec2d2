//! Sensors: what the controller sees of the robot (docs/MODEL.md §2): the true pose and track
//! speeds with white Gaussian noise, a heading bias and a latency.
//!
//! `x_measured = x + position_noise·N(0,1)` (and y), `theta_measured = theta +
//! heading_bias + heading_noise·N(0,1)`, `v_s,measured = v_s·(1 + speed_noise·N(0,1))`,
//! one draw per signal per step from SplitMix64 seeded by `seed`, so a seed gives the same
//! measurement sequence on every platform. The speed noise is a fraction of the speed
//! because an encoder's error is a count error over the sampling window: a robot at rest
//! measures exactly 0.
//!
//! Timing. `latency` is the age of every measurement when it is delivered, a whole
//! number `d = round(latency/h)` of communication steps (h of the first step; a latency
//! that is not a whole number of steps is rounded with a warning, and a master's
//! shortened last step shifts the queue by one sample as any other step):
//! * `d = 0`: direct feedthrough. The outputs follow the inputs set at the current
//!   communication point (`y(t) = x(t) + noise(t)`; the outputs declare it in
//!   ModelStructure), so a master that honours the dependencies (ours) hands the
//!   controller the pose of the same point. A master that ignores them reads, after
//!   each step, the measurement of the inputs it set before the step: `d = 1`.
//! * `d ≥ 1`: sample and hold. The measurement delivered at `t + h` is that of the
//!   truth the master set at `t + h - d·h`; until the queue has filled the first sample
//!   is repeated. The outputs then do not in fact depend on the current inputs; the
//!   declaration is the same (the latency is a parameter, the structure is not), which
//!   only orders this FMU after the robot.
//!
//! One draw of noise per signal per step either way. With zero noise and bias every
//! output is its input `d` steps earlier bit for bit: an exact pass-through.
//!
//! Fault modes a scenario can switch on during a run (stuck output, dropout holding the
//! last value, bias step), all tunable and off by default, act on every delivery, after
//! noise and latency: [`crate::sensor_faults`].
//!
//! Defaults, a tunnel robot's (no GNSS underground; pose from LiDAR map matching fused
//! with odometry and a MEMS IMU, speeds from the track encoders). They are the jitter of
//! the fused estimate from one 10 ms sample to the next, not its absolute accuracy
//! against the mine's survey (centimetres, a slowly varying error the paper's route, a
//! map in the same frame, shares):
//! * `position_noise` 3 mm: 2D LiDAR scan matching against a map in a roadway resolves
//!   a few millimetres across the roadway (the walls are close; along a featureless
//!   straight it is worse, the odometry carries it); fused at 100 Hz the sample jitter
//!   stays at that level.
//! * `heading_noise` 0.002 rad (0.11°): an industrial MEMS gyro's angle random walk
//!   (~0.1-0.3 °/√h) is negligible over 10 ms; what remains is the scan matcher's
//!   heading jitter that the fusion passes, a tenth of a degree.
//! * `speed_noise` 1 %: quadrature counts of a sprocket encoder over a 10 ms window,
//!   plus the track's own speed ripple over the sprocket teeth.
//! * `heading_bias` 0: a calibrated IMU mount; users set one to test it.
//! * `latency` 0.01 s: one step at the default 10 ms, a 100 Hz estimator whose
//!   measurement is a step old when the controller gets it (and what every master gets,
//!   feedthrough or not, so the shipped systems give one answer everywhere); a real
//!   robot's speed loops read the encoders at the drive. `latency = 0` is the ideal
//!   sensor; more latency is a parameter to study, not a default: the paper's loops as
//!   tuned here (3 dB gain margin at the one-step delay, `tools/gain_margins.py`) lose
//!   most of their damping with 20 ms more on every signal (on the 150 m straight,
//!   amplitude 1, intermittent, seed 1, fixed PID at the base gains: peak steering
//!   deviation 5.4° against 1.5° without, the same noise-free sensors).

use std::collections::VecDeque;

use fmi2_export::{Host, Model, ModelError, ModelInfo, Values, Variable};
use serde::{Deserialize, Serialize};

use crate::rng::SplitMix64;
use crate::sensor_faults::{self as faults, FaultSignal, Faults};

pub mod vr {
    // Real
    pub const X: u32 = 0;
    pub const Y: u32 = 1;
    pub const THETA: u32 = 2;
    pub const V_LEFT: u32 = 3;
    pub const V_RIGHT: u32 = 4;
    pub const X_MEASURED: u32 = 5;
    pub const Y_MEASURED: u32 = 6;
    pub const THETA_MEASURED: u32 = 7;
    pub const V_LEFT_MEASURED: u32 = 8;
    pub const V_RIGHT_MEASURED: u32 = 9;
    pub const POSITION_NOISE: u32 = 10;
    pub const HEADING_NOISE: u32 = 11;
    pub const SPEED_NOISE: u32 = 12;
    pub const HEADING_BIAS: u32 = 13;
    pub const LATENCY: u32 = 14;
    // Integer
    pub const SEED: u32 = 0;
}

fmi2_export::named_variables! {
    /// Sensors' variables by name (`fmi2_export::named`), its faults' included.
    pub struct Vars, VarsMut {
        real {
            x = vr::X,
            y = vr::Y,
            theta = vr::THETA,
            v_left = vr::V_LEFT,
            v_right = vr::V_RIGHT,
            x_measured = vr::X_MEASURED,
            y_measured = vr::Y_MEASURED,
            theta_measured = vr::THETA_MEASURED,
            v_left_measured = vr::V_LEFT_MEASURED,
            v_right_measured = vr::V_RIGHT_MEASURED,
            position_noise = vr::POSITION_NOISE,
            heading_noise = vr::HEADING_NOISE,
            speed_noise = vr::SPEED_NOISE,
            heading_bias = vr::HEADING_BIAS,
            latency = vr::LATENCY,
            fault_bias = faults::vr::FAULT_BIAS,
            fault_dropout = faults::vr::FAULT_DROPOUT,
        }
        integer {
            seed = vr::SEED,
        }
        choice {
            fault_signal: FaultSignal = faults::vr::FAULT_SIGNAL,
        }
        boolean {
            fault_stuck = faults::vr::FAULT_STUCK,
        }
    }
}

/// The measured outputs, in [`Sample`] order.
pub(crate) fn measured(v: Vars) -> Sample {
    [
        v.x_measured(),
        v.y_measured(),
        v.theta_measured(),
        v.v_left_measured(),
        v.v_right_measured(),
    ]
}

/// Sets the truth inputs (tests).
#[cfg(test)]
pub(crate) fn set_truth(v: &mut VarsMut, s: &Sample) {
    [*v.x(), *v.y(), *v.theta(), *v.v_left(), *v.v_right()] = *s;
}

const VARIABLES: &[Variable] = &[
    Variable::input_real("x", vr::X, 0.0, "True position x of the robot").unit("m"),
    Variable::input_real("y", vr::Y, 0.0, "True position y of the robot").unit("m"),
    Variable::input_real("theta", vr::THETA, 0.0, "True heading of the robot").unit("rad"),
    Variable::input_real(
        "v_left",
        vr::V_LEFT,
        0.0,
        "True ground speed of the left track",
    )
    .unit("m/s"),
    Variable::input_real(
        "v_right",
        vr::V_RIGHT,
        0.0,
        "True ground speed of the right track",
    )
    .unit("m/s"),
    Variable::output_real("x_measured", vr::X_MEASURED, "Measured position x")
        .unit("m")
        .feedthrough(&["x"])
        .initial_dependencies(&["x", "position_noise", "seed", "fault_signal", "fault_bias"]),
    Variable::output_real("y_measured", vr::Y_MEASURED, "Measured position y")
        .unit("m")
        .feedthrough(&["y"])
        .initial_dependencies(&["y", "position_noise", "seed", "fault_signal", "fault_bias"]),
    Variable::output_real("theta_measured", vr::THETA_MEASURED, "Measured heading")
        .unit("rad")
        .feedthrough(&["theta"])
        .initial_dependencies(&["theta", "heading_noise", "heading_bias", "seed", "fault_signal", "fault_bias"]),
    Variable::output_real(
        "v_left_measured",
        vr::V_LEFT_MEASURED,
        "Measured ground speed of the left track",
    )
    .unit("m/s")
    .feedthrough(&["v_left"])
        .initial_dependencies(&["v_left", "speed_noise", "seed", "fault_signal", "fault_bias"]),
    Variable::output_real(
        "v_right_measured",
        vr::V_RIGHT_MEASURED,
        "Measured ground speed of the right track",
    )
    .unit("m/s")
    .feedthrough(&["v_right"])
        .initial_dependencies(&["v_right", "speed_noise", "seed", "fault_signal", "fault_bias"]),
    Variable::parameter_real(
        "position_noise",
        vr::POSITION_NOISE,
        DEFAULT_POSITION_NOISE,
        "Standard deviation of the x and y measurement noise",
    )
    .unit("m")
    .range(0.0, 10.0),
    Variable::parameter_real(
        "heading_noise",
        vr::HEADING_NOISE,
        DEFAULT_HEADING_NOISE,
        "Standard deviation of the heading measurement noise",
    )
    .unit("rad")
    .range(0.0, 1.0),
    Variable::parameter_real(
        "speed_noise",
        vr::SPEED_NOISE,
        0.01,
        "Standard deviation of the track speed noise, as a fraction of the speed",
    )
    .unit("1")
    .range(0.0, 1.0),
    Variable::parameter_real(
        "heading_bias",
        vr::HEADING_BIAS,
        0.0,
        "Constant error added to the measured heading",
    )
    .unit("rad")
    .range(-1.0, 1.0),
    Variable::parameter_real(
        "latency",
        vr::LATENCY,
        DEFAULT_LATENCY,
        "Age of every measurement when delivered, a whole number of steps; 0 passes the current inputs through (direct feedthrough)",
    )
    .unit("s")
    .range(0.0, 10.0),
    Variable::parameter_integer("seed", vr::SEED, 1, "Seed of the measurement noise"),
    faults::VARIABLES[0],
    faults::VARIABLES[1],
    faults::VARIABLES[2],
    faults::VARIABLES[3],
];

/// Default σ of the position and heading measurement; the controller's declared
/// `position_accuracy` and `heading_accuracy` (what it assumes of its sensors) are these.
pub const DEFAULT_POSITION_NOISE: f64 = 0.003;
pub const DEFAULT_HEADING_NOISE: f64 = 0.002;
/// The longest delay line, in steps: the largest latency (10 s) at 10 µs steps, 40 MB
/// of samples. A smaller first step would ask for more (found by fuzz/fmi_sensors: a step
/// of 1e-300 overflowed the buffer's capacity, and one of 1e-9 would have asked for 40 GB,
/// an allocation failure that aborts the importer's process).
const MAX_DELAY_STEPS: f64 = 1e6;

/// Default `latency`: one step at the default 10 ms.
pub const DEFAULT_LATENCY: f64 = 0.01;

/// The five measured signals of one sample, in output order.
type Sample = [f64; 5];

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Sensors {
    rng: SplitMix64,
    /// Measurements not yet delivered, oldest first; `None` until the first step fixes
    /// the latency in steps.
    queue: Option<VecDeque<Sample>>,
    /// The latency in whole steps, `d` (valid once `queue` is set).
    delay_steps: usize,
    /// The noise of the current communication point, standard normal, one per signal:
    /// what [`Model::update_outputs`] adds to the inputs with zero latency.
    noise: Sample,
    /// Stuck outputs, dropouts and bias steps ([`crate::sensor_faults`]): every delivery
    /// goes through them.
    faults: Faults,
}

impl Sensors {
    /// Measures the inputs with the next draws of noise.
    fn measure(&mut self, values: &Values) -> Sample {
        // Draw every number even when its σ is zero, so one signal's noise never changes
        // another's sequence.
        self.noise = std::array::from_fn(|_| self.rng.normal());
        Self::measure_with(&self.noise, values)
    }

    /// Does the measurement follow the current inputs? (zero latency; before the first
    /// step, whose size fixes the latency in steps, a latency of exactly 0)
    fn feeds_through(&self, values: &Values) -> bool {
        match &self.queue {
            Some(_) => self.delay_steps == 0,
            None => Vars(values).latency() == 0.0,
        }
    }

    /// The inputs measured with the standard normal draws `n`.
    fn measure_with(n: &Sample, values: &Values) -> Sample {
        let v = Vars(values);
        let (position, heading, speed) = (v.position_noise(), v.heading_noise(), v.speed_noise());
        let bias = v.heading_bias();
        // A zero error is not added at all: `-0.0 + 0.0` would turn into `+0.0`.
        let plus = |x: f64, error: f64| if error == 0.0 { x } else { x + error };
        [
            plus(v.x(), position * n[0]),
            plus(v.y(), position * n[1]),
            plus(v.theta(), bias + heading * n[2]),
            plus(v.v_left(), v.v_left() * speed * n[3]),
            plus(v.v_right(), v.v_right() * speed * n[4]),
        ]
    }

    /// Delivers `sample`, through the faults.
    fn write(&self, sample: &Sample, values: &mut Values) {
        let delivered = self.faults.apply(Vars(values), sample);
        let mut out = VarsMut(values);
        [
            *out.x_measured(),
            *out.y_measured(),
            *out.theta_measured(),
            *out.v_left_measured(),
            *out.v_right_measured(),
        ] = delivered;
    }
}

impl Model for Sensors {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Sensors",
        description: "Pose and track-speed sensors of the tracked robot: white noise, heading bias and latency on the true values",
        start_time: 0.0,
        stop_time: 10.0,
        step_size: 0.01,
    };
    const VARIABLES: &'static [Variable] = VARIABLES;

    fn initialize(&mut self, values: &mut Values, _host: &mut dyn Host) -> Result<(), ModelError> {
        let seed = Vars(values).seed() as u32 as u64;
        *self = Sensors {
            rng: SplitMix64::new(seed ^ 0x5E45_0000_0000),
            queue: None,
            delay_steps: 0,
            noise: [0.0; 5],
            faults: Faults::default(),
        };
        // The initial outputs are the start values of the inputs, measured with the first
        // draws, which a sample-and-hold sensor's first step measures again (its first
        // delivered sample is that of t0).
        let mut first = self.clone();
        let sample = first.measure(values);
        self.noise = first.noise;
        self.faults = Faults::new(seed, sample);
        self.write(&sample, values);
        Ok(())
    }

    fn update_outputs(&mut self, values: &mut Values) -> Result<(), ModelError> {
        if self.feeds_through(values) {
            let sample = Self::measure_with(&self.noise, values);
            self.write(&sample, values);
        }
        Ok(())
    }

    fn step(
        &mut self,
        values: &mut Values,
        _time: f64,
        step: f64,
        host: &mut dyn Host,
    ) -> Result<(), ModelError> {
        self.faults.begin_step(Vars(values), measured(Vars(values)));
        if self.queue.is_none() {
            let latency = Vars(values).latency();
            let steps = (latency / step).round();
            if (latency / step - steps).abs() > 1e-6 {
                host.warn_once("latency", &|| format!("latency {latency} s is not a whole number of {step} s steps; delayed by {steps} steps"));
            }
            if !(steps <= MAX_DELAY_STEPS) {
                return Err(ModelError(format!("latency {latency} s at a first step of {step} s is {steps:.0} steps of delay; at most {MAX_DELAY_STEPS:.0} are held: use a larger step or a smaller latency")));
            }
            if steps == 0.0 {
                // The first draws measured t0 at initialization; t0 + h has its own.
                self.measure(values);
            }
            // Held samples before the first one measured: d - 1 (the first is repeated
            // until the queue has filled).
            let held = (steps as usize).saturating_sub(1);
            let sample = self.clone().measure(values);
            self.queue = Some(VecDeque::from(vec![sample; held]));
            self.delay_steps = steps as usize;
        }
        let sample = self.measure(values);
        if self.delay_steps == 0 {
            // The noise just drawn is that of t + h; the master sets the inputs of t + h
            // next and reads update_outputs' measurement of them (a master that does not
            // reads this one, of the inputs before the step).
            self.write(&sample, values);
            return Ok(());
        }
        let queue = self.queue.as_mut().expect("set above");
        queue.push_back(sample);
        let delivered = queue
            .pop_front()
            .expect("the queue holds the sample just pushed");
        self.write(&delivered, values);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_export::SilentHost;

    fn sensors(set_up: impl FnOnce(&mut VarsMut)) -> (Sensors, Values, SilentHost) {
        let mut values = Values::from_start(VARIABLES);
        set_up(&mut VarsMut(&mut values));
        let mut host = SilentHost::default();
        let mut s = Sensors::default();
        s.initialize(&mut values, &mut host).unwrap();
        (s, values, host)
    }

    fn truth(k: usize) -> Sample {
        let t = k as f64 * 0.01;
        [
            0.5 * t + 1e-17,
            -0.0 * t,
            -2.0 * t + 0.1,
            0.3 + t.cos() / 3.0,
            -0.7 * t - 1e-3,
        ]
    }

    fn set(values: &mut Values, s: &Sample) {
        set_truth(&mut VarsMut(values), s);
    }

    fn measured(values: &Values) -> Sample {
        super::measured(Vars(values))
    }

    /// No noise, no bias, `latency` seconds.
    fn exact(latency: f64) -> impl FnOnce(&mut VarsMut) {
        move |v| {
            *v.position_noise() = 0.0;
            *v.heading_noise() = 0.0;
            *v.speed_noise() = 0.0;
            *v.latency() = latency;
        }
    }

    #[test]
    fn a_delay_line_longer_than_the_cap_is_refused_not_allocated() {
        for step in [1e-300, 1e-9, 1e-6] {
            let (mut s, mut values, mut host) = sensors(exact(10.0));
            set(&mut values, &truth(0));
            let e = s
                .step(&mut values, 0.0, step, &mut host)
                .expect_err("a delay of over a million steps");
            assert!(e.0.contains("at most 1000000 are held"), "{}", e.0);
        }
        // At the cap it runs.
        let (mut s, mut values, mut host) = sensors(exact(10.0));
        set(&mut values, &truth(0));
        s.step(&mut values, 0.0, 1e-5, &mut host).unwrap();
    }

    #[test]
    fn one_step_of_latency_delivers_the_inputs_of_the_step_before_bit_for_bit() {
        let (mut s, mut values, mut host) = sensors(exact(0.01));
        for k in 0..200 {
            set(&mut values, &truth(k));
            s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                .unwrap();
            // The inputs of t + h change nothing: the sample is of t.
            set(&mut values, &truth(k + 1));
            s.update_outputs(&mut values).unwrap();
            let (m, t) = (measured(&values), truth(k));
            assert!(
                m.iter().zip(&t).all(|(a, b)| a.to_bits() == b.to_bits()),
                "step {k}: {m:?} vs {t:?}"
            );
        }
    }

    #[test]
    fn zero_latency_follows_the_inputs_of_the_current_point_bit_for_bit() {
        let (mut s, mut values, mut host) = sensors(exact(0.0));
        set(&mut values, &truth(0));
        s.initialize(&mut values, &mut host).unwrap();
        assert_eq!(measured(&values), truth(0));
        for k in 0..200 {
            s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                .unwrap();
            set(&mut values, &truth(k + 1));
            s.update_outputs(&mut values).unwrap();
            let (m, t) = (measured(&values), truth(k + 1));
            assert!(
                m.iter().zip(&t).all(|(a, b)| a.to_bits() == b.to_bits()),
                "step {k}: {m:?} vs {t:?}"
            );
        }
    }

    #[test]
    fn zero_latency_noise_is_drawn_per_step_not_per_read() {
        let (mut s, mut values, mut host) = sensors(|v| *v.latency() = 0.0);
        let mut seen = Vec::new();
        for k in 0..3 {
            s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                .unwrap();
            // A master solving a loop sets the inputs many times at one point: the same
            // inputs measure the same, whatever came between.
            set(&mut values, &truth(7));
            s.update_outputs(&mut values).unwrap();
            let first = measured(&values);
            set(&mut values, &truth(9));
            s.update_outputs(&mut values).unwrap();
            set(&mut values, &truth(7));
            s.update_outputs(&mut values).unwrap();
            assert_eq!(measured(&values), first);
            seen.push(first);
        }
        assert!(seen[0] != seen[1] && seen[1] != seen[2], "{seen:?}");
    }

    #[test]
    fn latency_delays_by_whole_steps_and_repeats_the_first_sample_until_filled() {
        let (mut s, mut values, mut host) = sensors(exact(0.03));
        for k in 0..50 {
            set(&mut values, &truth(k));
            s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                .unwrap();
            // Delivered at t_(k+1): the truth of t_(k+1) - 3 h.
            assert_eq!(
                measured(&values),
                truth((k + 1).saturating_sub(3)),
                "step {k}"
            );
        }
        assert!(host.warnings.is_empty());
        let (mut s, mut values, mut host) = sensors(exact(0.025));
        s.step(&mut values, 0.0, 0.01, &mut host).unwrap();
        assert_eq!(
            host.warnings.len(),
            1,
            "a latency between steps is reported"
        );
    }

    #[test]
    fn noise_has_the_declared_spread_and_the_bias_its_offset() {
        let (mut s, mut values, mut host) = sensors(|v| {
            *v.latency() = 0.0;
            *v.heading_bias() = 0.01;
        });
        let n = 20_000;
        let mut err = vec![[0.0; 5]; n];
        for (k, e) in err.iter_mut().enumerate() {
            let t = truth(k);
            set(&mut values, &t);
            s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                .unwrap();
            let m = measured(&values);
            *e = [
                m[0] - t[0],
                m[1] - t[1],
                m[2] - t[2],
                m[3] / t[3] - 1.0,
                m[4] / t[4] - 1.0,
            ];
        }
        let stats = |i: usize| {
            let mean = err.iter().map(|e| e[i]).sum::<f64>() / n as f64;
            let sd = (err.iter().map(|e| (e[i] - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
            (mean, sd)
        };
        // Declared defaults: 3 mm, 0.002 rad, 1 %; 2 % is 3 standard errors of σ at n = 20 000.
        for (i, sigma, offset) in [
            (0, 0.003, 0.0),
            (1, 0.003, 0.0),
            (2, 0.002, 0.01),
            (3, 0.01, 0.0),
        ] {
            let (mean, sd) = stats(i);
            assert!(
                (sd / sigma - 1.0).abs() < 0.02,
                "signal {i}: σ {sd} vs {sigma}"
            );
            assert!(
                (mean - offset).abs() < 4.0 * sigma / (n as f64).sqrt(),
                "signal {i}: mean {mean} vs {offset}"
            );
        }
    }

    #[test]
    fn a_seed_gives_one_sequence_and_another_seed_another() {
        let run = |seed: i32| {
            let (mut s, mut values, mut host) = sensors(|v| *v.seed() = seed);
            s.initialize(&mut values, &mut host).unwrap();
            (0..100)
                .map(|k| {
                    set(&mut values, &truth(k));
                    s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                        .unwrap();
                    measured(&values)
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(4), run(4));
        assert_ne!(run(4), run(5));
    }

    #[test]
    fn the_named_variables_are_the_declared_ones() {
        fmi2_export::named::check(VARIABLES, Vars::NAMED).unwrap();
    }
}
