//! Terrain: the paper's interference conditions (none, intermittent, continuous) and its
//! two scenes (single, complex), as the slip, side slip, ICR expansion, load and slope the
//! plant takes as inputs (docs/MODEL.md §5).
//!
//! * Scene: `single` is a flat, clean floor (slip 0.02, χ = 1.05); `complex` has higher
//!   slip (0.05), χ = 1.2, rougher ground (load 0.03), a rolling slope
//!   `0.08·sin(2π·s/40 m)` along the distance travelled and a steady side slip on the
//!   cross-road bands every 25 m of travel.
//! * `continuous`: persistent coloured noise, a first-order Gauss-Markov process per
//!   channel, discretised exactly (`n ← n·e^(−h/τ) + σ·√(1 − e^(−2h/τ))·N(0,1)`) so its
//!   statistics do not depend on the communication step.
//! * `intermittent`: bursts arriving as a Poisson process (rate 0.25/s, checked with the
//!   exact probability `1 − e^(−rate·h)` each step), each 0.4–1.2 s long, of one kind:
//!   one-sided resistance, a slip spike on one track, or a side-slip kick.
//! * `amplitude` scales every interference term (not the scene's base values).
//!
//! The noise advances in `fmi2DoStep` from the inputs at the start of the step, so no
//! output depends directly on an input (ModelStructure: `dependencies=""`) and the
//! plant-terrain coupling has no algebraic loop. Randomness is SplitMix64 from `seed`.

use fmi2_export::{Host, Model, ModelError, ModelInfo, Values, Variable};
use serde::{Deserialize, Serialize};

use crate::rng::SplitMix64;

pub mod vr {
    // Real
    pub const X: u32 = 0;
    pub const Y: u32 = 1;
    pub const V: u32 = 2;
    pub const SLIP_LEFT: u32 = 3;
    pub const SLIP_RIGHT: u32 = 4;
    pub const SIDE_SLIP: u32 = 5;
    pub const ICR_EXPANSION: u32 = 6;
    pub const LOAD_LEFT: u32 = 7;
    pub const LOAD_RIGHT: u32 = 8;
    pub const SLOPE: u32 = 9;
    pub const AMPLITUDE: u32 = 10;
    // Integer (choices and seed)
    pub const INTERFERENCE: u32 = 0;
    pub const SCENE: u32 = 1;
    pub const SEED: u32 = 2;
}

fmi2_export::choice! {
    /// `interference`: the disturbance condition.
    pub enum Interference as INTERFERENCE {
        name: "Interference",
        description: "Disturbance condition of the paper's robustness tests",
        None = "none": "No interference",
        Intermittent = "intermittent": "Bursts: obstacles, one-sided resistance, slip spikes",
        Continuous = "continuous": "Persistent coloured noise on slip, side slip and load",
    }
}

fmi2_export::choice! {
    /// `scene`: the inspection scene.
    pub enum Scene as SCENE {
        name: "Scene",
        description: "Inspection scene of the paper's Table 3",
        Single = "single": "Simple, clean, repetitive roadway",
        Complex = "complex": "Curved, narrow, cross-roads, slopes, higher slip",
    }
}

fmi2_export::named_variables! {
    /// Terrain's variables by name (`fmi2_export::named`).
    pub struct Vars, VarsMut {
        real {
            x = vr::X,
            y = vr::Y,
            v = vr::V,
            slip_left = vr::SLIP_LEFT,
            slip_right = vr::SLIP_RIGHT,
            side_slip = vr::SIDE_SLIP,
            icr_expansion = vr::ICR_EXPANSION,
            load_left = vr::LOAD_LEFT,
            load_right = vr::LOAD_RIGHT,
            slope = vr::SLOPE,
            amplitude = vr::AMPLITUDE,
        }
        integer {
            seed = vr::SEED,
        }
        choice {
            interference: Interference = vr::INTERFERENCE,
            scene: Scene = vr::SCENE,
        }
    }
}

const VARIABLES: &[Variable] = &[
    Variable::input_real("x", vr::X, 0.0, "Robot position x").unit("m"),
    Variable::input_real("y", vr::Y, 0.0, "Robot position y").unit("m"),
    Variable::input_real("v", vr::V, 0.0, "Robot longitudinal speed").unit("m/s"),
    Variable::output_real(
        "slip_left",
        vr::SLIP_LEFT,
        "Longitudinal slip ratio of the left track",
    )
    .unit("1")
    .range(0.0, 1.0)
    .initial_dependencies(&["scene"]),
    Variable::output_real(
        "slip_right",
        vr::SLIP_RIGHT,
        "Longitudinal slip ratio of the right track",
    )
    .unit("1")
    .range(0.0, 1.0)
    .initial_dependencies(&["scene"]),
    Variable::output_real("side_slip", vr::SIDE_SLIP, "Side-slip angle")
        .unit("rad")
        .range(-0.5, 0.5)
        .initial_dependencies(&["scene"]),
    Variable::output_real(
        "icr_expansion",
        vr::ICR_EXPANSION,
        "ICR expansion factor chi",
    )
    .unit("1")
    .range(1.0, 5.0)
    .initial_dependencies(&["scene"]),
    Variable::output_real(
        "load_left",
        vr::LOAD_LEFT,
        "Rolling resistance of the left track",
    )
    .unit("1")
    .range(0.0, 1.0)
    .initial_dependencies(&["scene"]),
    Variable::output_real(
        "load_right",
        vr::LOAD_RIGHT,
        "Rolling resistance of the right track",
    )
    .unit("1")
    .range(0.0, 1.0)
    .initial_dependencies(&["scene"]),
    Variable::output_real(
        "slope",
        vr::SLOPE,
        "Ground slope along the heading, positive uphill",
    )
    .unit("rad")
    .range(-0.8, 0.8)
    .initial_dependencies(&["scene"]),
    Variable::parameter_real(
        "amplitude",
        vr::AMPLITUDE,
        1.0,
        "Scale of every interference term",
    )
    .unit("1")
    .range(0.0, 10.0),
    Variable::parameter_choice(
        "interference",
        vr::INTERFERENCE,
        &INTERFERENCE,
        1,
        "Disturbance condition",
    ),
    Variable::parameter_choice("scene", vr::SCENE, &SCENE, 1, "Inspection scene"),
    Variable::parameter_integer("seed", vr::SEED, 1, "Seed of the disturbance sequence"),
];

/// Channels of the disturbance: slip left/right, side slip, load left/right.
const CHANNELS: usize = 5;
/// Gauss-Markov (σ, τ [s]) per channel for continuous interference.
const NOISE: [(f64, f64); CHANNELS] = [
    (0.03, 0.8),
    (0.03, 0.8),
    (0.012, 1.5),
    (0.04, 1.0),
    (0.04, 1.0),
];
const BURST_RATE: f64 = 0.25;

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
struct Burst {
    remaining: f64,
    /// Added to each channel while the burst lasts.
    offset: [f64; CHANNELS],
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Terrain {
    rng: SplitMix64,
    noise: [f64; CHANNELS],
    burst: Burst,
    travelled: f64,
    last_xy: Option<(f64, f64)>,
}

impl Terrain {
    fn write_outputs(&self, mut out: VarsMut) {
        let amplitude = out.get().amplitude();
        let complex = out.get().scene() == Scene::Complex;
        let (base_slip, chi, base_load) = if complex {
            (0.05, 1.2, 0.03)
        } else {
            (0.02, 1.05, 0.0)
        };
        let disturbance: [f64; CHANNELS] =
            std::array::from_fn(|i| amplitude * (self.noise[i] + self.burst.offset[i]));
        let (slope, cross_road_slip) = if complex {
            let s = self.travelled;
            let band = (s % 25.0) > 20.0;
            (
                0.08 * libm::sin(2.0 * std::f64::consts::PI * s / 40.0),
                if band { 0.015 } else { 0.0 },
            )
        } else {
            (0.0, 0.0)
        };
        *out.slip_left() = (base_slip + disturbance[0]).clamp(0.0, 0.6);
        *out.slip_right() = (base_slip + disturbance[1]).clamp(0.0, 0.6);
        *out.side_slip() = (cross_road_slip + disturbance[2]).clamp(-0.3, 0.3);
        *out.icr_expansion() = chi;
        *out.load_left() = (base_load + disturbance[3]).clamp(0.0, 0.6);
        *out.load_right() = (base_load + disturbance[4]).clamp(0.0, 0.6);
        *out.slope() = slope;
    }

    fn start_burst(&mut self) {
        let duration = 0.4 + 0.8 * self.rng.uniform();
        let side = if self.rng.uniform() < 0.5 { 0 } else { 1 };
        let strength = 0.5 + 0.5 * self.rng.uniform();
        let mut offset = [0.0; CHANNELS];
        match (self.rng.uniform() * 3.0) as u32 {
            0 => offset[3 + side] = 0.25 * strength, // one-sided resistance (obstacle)
            1 => offset[side] = 0.25 * strength,     // slip spike on one track
            _ => offset[2] = 0.04 * strength * if side == 0 { 1.0 } else { -1.0 }, // side-slip kick
        }
        self.burst = Burst {
            remaining: duration,
            offset,
        };
    }
}

impl Model for Terrain {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Terrain",
        description: "Roadway terrain and interference for the tracked robot: slip, side slip, ICR expansion, load and slope",
        start_time: 0.0,
        stop_time: 10.0,
        step_size: 0.01,
    };
    const VARIABLES: &'static [Variable] = VARIABLES;

    fn initialize(&mut self, values: &mut Values, _host: &mut dyn Host) -> Result<(), ModelError> {
        let seed = Vars(values).seed() as u32 as u64;
        *self = Terrain {
            rng: SplitMix64::new(seed ^ 0x5EED_0000_0000),
            ..Terrain::default()
        };
        self.write_outputs(VarsMut(values));
        Ok(())
    }

    fn step(
        &mut self,
        values: &mut Values,
        _time: f64,
        step: f64,
        _host: &mut dyn Host,
    ) -> Result<(), ModelError> {
        let v = Vars(values);
        let (x, y) = (v.x(), v.y());
        if let Some((x0, y0)) = self.last_xy {
            self.travelled += libm::hypot(x - x0, y - y0);
        }
        self.last_xy = Some((x, y));
        match v.interference() {
            Interference::None => {}
            Interference::Continuous => {
                for (n, &(sigma, tau)) in self.noise.iter_mut().zip(&NOISE) {
                    let a = libm::exp(-step / tau);
                    *n = *n * a + sigma * (1.0 - a * a).sqrt() * self.rng.normal();
                }
            }
            Interference::Intermittent => {
                self.burst.remaining -= step;
                if self.burst.remaining <= 0.0 {
                    self.burst = Burst::default();
                    if self.rng.uniform() < 1.0 - libm::exp(-BURST_RATE * step) {
                        self.start_burst();
                    }
                }
            }
        }
        self.write_outputs(VarsMut(values));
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
