//! Fault modes of the Sensors FMU (issue 22), for scenarios that switch them on during a
//! run: every parameter here is tunable, and all are off by default.
//!
//! * `fault_signal` picks the measured output(s) a fault acts on: `all` (the default), or
//!   one of `x`, `y`, `theta`, `v_left`, `v_right`.
//! * `fault_stuck`: the output sticks at the value it had when the fault came on, until
//!   the fault goes off.
//! * `fault_dropout`: the probability per communication step that a sample is lost; a
//!   lost sample leaves the output at the last value delivered (1: the sensor is gone,
//!   the output holds). The losses are drawn from a SplitMix64 stream of their own
//!   (seeded from `seed`), so the measurement noise's sequence is the same with or
//!   without dropouts.
//! * `fault_bias`: added to the output (a bias step when a scenario sets it), in the
//!   signal's unit.
//!
//! The faults act on what the sensor delivers, after its noise and latency: a stuck or
//! dropped output holds the last value the controller saw. With every fault off the
//! outputs are the measurements bit for bit (no arithmetic is done on them).

use fmi2_export::Variable;
use serde::{Deserialize, Serialize};

use crate::rng::SplitMix64;
use crate::sensors::Vars;

pub mod vr {
    // Real
    pub const FAULT_BIAS: u32 = 15;
    pub const FAULT_DROPOUT: u32 = 16;
    // Integer (choice)
    pub const FAULT_SIGNAL: u32 = 1;
    // Boolean
    pub const FAULT_STUCK: u32 = 0;
}

fmi2_export::choice! {
    /// `fault_signal`: the measured output(s) the faults act on.
    pub enum FaultSignal as FAULT_SIGNAL {
        name: "FaultSignal",
        description: "The measured output a sensor fault acts on",
        All = "all": "Every measured output",
        X = "x": "x_measured",
        Y = "y": "y_measured",
        Theta = "theta": "theta_measured",
        VLeft = "v_left": "v_left_measured",
        VRight = "v_right": "v_right_measured",
    }
}

impl FaultSignal {
    /// Does a fault on this signal act on the `output`-th measured output (x, y, theta,
    /// v_left, v_right)?
    pub fn acts_on(self, output: usize) -> bool {
        use FaultSignal::*;
        matches!(
            (self, output),
            (All, _) | (X, 0) | (Y, 1) | (Theta, 2) | (VLeft, 3) | (VRight, 4)
        )
    }
}

/// The fault parameters, declared after the Sensors' own.
pub const VARIABLES: [Variable; 4] = [
    Variable::parameter_choice("fault_signal", vr::FAULT_SIGNAL, &FAULT_SIGNAL, 1, "The measured output(s) the faults act on").tunable(),
    Variable::parameter_boolean("fault_stuck", vr::FAULT_STUCK, false, "Fault: the output sticks at its value when this comes on").tunable(),
    Variable::parameter_real("fault_dropout", vr::FAULT_DROPOUT, 0.0, "Fault: probability per step that a sample is lost, the output holding the last value delivered").unit("1").range(0.0, 1.0).tunable(),
    Variable::parameter_real("fault_bias", vr::FAULT_BIAS, 0.0, "Fault: added to the output, in its unit (a bias step when set during a run)").range(-100.0, 100.0).tunable(),
];

/// The five measured outputs of one step, in output order.
pub type Sample = [f64; 5];

/// What the faults remember between steps.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Faults {
    rng: SplitMix64,
    /// The outputs delivered before the current step.
    held: Sample,
    /// The samples lost in the current step.
    dropped: [bool; 5],
}

impl Faults {
    /// The faults of a sensor seeded `seed`, its outputs starting at `first`.
    pub fn new(seed: u64, first: Sample) -> Faults {
        Faults {
            rng: SplitMix64::new(seed ^ 0xFA17_0000_0000),
            held: first,
            dropped: [false; 5],
        }
    }

    /// At the start of a step: `last` is what the sensor delivered last (what a stuck or
    /// dropped output keeps), and the losses of this step are drawn (only while a dropout
    /// is set, for the signals it acts on).
    pub fn begin_step(&mut self, v: Vars, last: Sample) {
        self.held = last;
        let (p, signal) = (v.fault_dropout(), v.fault_signal());
        for (i, dropped) in self.dropped.iter_mut().enumerate() {
            *dropped = p > 0.0 && signal.acts_on(i) && self.rng.uniform() < p;
        }
    }

    /// What the sensor delivers of `sample` with the faults now set; the same for every
    /// call within a step (a sensor without latency delivers again when its inputs are
    /// set, `update_outputs`).
    pub fn apply(&self, v: Vars, sample: &Sample) -> Sample {
        let (stuck, bias, signal) = (v.fault_stuck(), v.fault_bias(), v.fault_signal());
        std::array::from_fn(|i| {
            if !signal.acts_on(i) {
                sample[i]
            } else if stuck || self.dropped[i] {
                self.held[i]
            } else if bias != 0.0 {
                sample[i] + bias
            } else {
                sample[i]
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{FaultSignal, Sample};
    use crate::sensors::{Vars, VarsMut};
    use crate::Sensors;
    use fmi2_export::{Model, SilentHost, Values};

    const VARIABLES: &[fmi2_export::Variable] = <Sensors as Model>::VARIABLES;

    /// Noise-free sensors stepped over a ramp of truth; `fault(k, values)` sets the
    /// faults before step `k`. Returns the delivered samples.
    fn run(fault: impl Fn(usize, &mut VarsMut)) -> Vec<Sample> {
        let mut values = Values::from_start(VARIABLES);
        noise_free(&mut VarsMut(&mut values));
        let mut host = SilentHost::default();
        let mut s = Sensors::default();
        s.initialize(&mut values, &mut host).unwrap();
        (0..100)
            .map(|k| {
                let t = k as f64;
                let mut v = VarsMut(&mut values);
                crate::sensors::set_truth(&mut v, &[t, 2.0 * t, 0.1 * t, 1.0 + t, -1.0 - t]);
                fault(k, &mut v);
                s.step(&mut values, t * 0.01, 0.01, &mut host).unwrap();
                crate::sensors::measured(Vars(&values))
            })
            .collect()
    }

    fn noise_free(v: &mut VarsMut) {
        *v.position_noise() = 0.0;
        *v.heading_noise() = 0.0;
        *v.speed_noise() = 0.0;
    }

    #[test]
    fn faults_off_deliver_the_measurement_bit_for_bit() {
        let plain = run(|_, _| {});
        for (k, m) in plain.iter().enumerate() {
            let t = k as f64;
            assert_eq!(*m, [t, 2.0 * t, 0.1 * t, 1.0 + t, -1.0 - t]);
        }
    }

    #[test]
    fn a_stuck_output_holds_its_value_from_when_the_fault_came_on_until_it_goes_off() {
        let out = run(|k, v| {
            *v.fault_stuck() = (40..60).contains(&k);
            v.fault_signal().set(FaultSignal::Theta);
        });
        for (k, m) in out.iter().enumerate() {
            let theta = if (40..60).contains(&k) {
                0.1 * 39.0
            } else {
                0.1 * k as f64
            };
            assert_eq!(m[2], theta, "step {k}");
            assert_eq!(m[0], k as f64, "x is not faulted");
        }
    }

    #[test]
    fn a_dropout_holds_the_last_value_and_leaves_the_noise_alone() {
        let out = run(|k, v| {
            *v.fault_dropout() = if k >= 50 { 0.5 } else { 0.0 };
        });
        let lost = (50..100).filter(|&k| out[k][0] == out[k - 1][0]).count();
        assert!(
            (15..=35).contains(&lost),
            "{lost} of 50 samples lost at p = 0.5"
        );
        for k in 50..100 {
            for (i, &x) in out[k].iter().enumerate() {
                let truth = [
                    k as f64,
                    2.0 * k as f64,
                    0.1 * k as f64,
                    1.0 + k as f64,
                    -1.0 - k as f64,
                ][i];
                assert!(
                    x == truth || x == out[k - 1][i],
                    "step {k}, signal {i}: a value or the last one"
                );
            }
        }
        let total = run(|k, v| *v.fault_dropout() = if k >= 10 { 1.0 } else { 0.0 });
        assert!(
            total[10..].iter().all(|m| *m == total[9]),
            "p = 1: the sensor is gone, every output holds"
        );
        // The measurement noise's own sequence is untouched by the dropout's draws.
        let noisy = |dropout: f64| {
            let mut values = Values::from_start(VARIABLES);
            *VarsMut(&mut values).fault_dropout() = dropout;
            let mut host = SilentHost::default();
            let mut s = Sensors::default();
            s.initialize(&mut values, &mut host).unwrap();
            (0..50)
                .map(|k| {
                    s.step(&mut values, k as f64 * 0.01, 0.01, &mut host)
                        .unwrap();
                    Vars(&values).y_measured()
                })
                .collect::<Vec<f64>>()
        };
        let (clean, dropped) = (noisy(0.0), noisy(0.3));
        assert!((1..50).all(|k| dropped[k] == clean[k] || dropped[k] == dropped[k - 1]));
    }

    #[test]
    fn a_bias_step_is_added_to_the_chosen_output_from_its_step_on() {
        let out = run(|k, v| {
            *v.fault_bias() = if k >= 30 { 0.25 } else { 0.0 };
            v.fault_signal().set(FaultSignal::VLeft);
        });
        assert_eq!(out[29][3], 30.0);
        assert_eq!(out[30][3], 31.25);
        assert_eq!(out[30][4], -31.0, "v_right is not faulted");
    }

    #[test]
    fn with_feedthrough_a_stuck_output_stays_when_the_inputs_are_set_again() {
        let mut values = Values::from_start(VARIABLES);
        noise_free(&mut VarsMut(&mut values));
        *VarsMut(&mut values).latency() = 0.0;
        let mut host = SilentHost::default();
        let mut s = Sensors::default();
        s.initialize(&mut values, &mut host).unwrap();
        let x = |k: usize, values: &mut Values, s: &mut Sensors| {
            *VarsMut(values).x() = k as f64;
            s.update_outputs(values).unwrap();
            Vars(values).x_measured()
        };
        assert_eq!(
            x(1, &mut values, &mut s),
            1.0,
            "zero latency: the current input"
        );
        s.step(&mut values, 0.0, 0.01, &mut host).unwrap();
        assert_eq!(x(2, &mut values, &mut s), 2.0);
        *VarsMut(&mut values).fault_stuck() = true;
        s.step(&mut values, 0.01, 0.01, &mut host).unwrap();
        assert_eq!(
            x(3, &mut values, &mut s),
            2.0,
            "stuck at what was delivered before"
        );
        assert_eq!(x(4, &mut values, &mut s), 2.0);
        *VarsMut(&mut values).fault_stuck() = false;
        s.step(&mut values, 0.02, 0.01, &mut host).unwrap();
        assert_eq!(x(5, &mut values, &mut s), 5.0);
    }
}
