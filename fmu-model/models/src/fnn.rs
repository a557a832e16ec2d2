//! The paper's six-layer fuzzy neural network (§2.2, eq. 5-18) that corrects the PID
//! gains online, and its gradient-descent learning.
//!
//! How each equation is read (the paper is loose; these are our choices):
//! * Eq. 5 (input layer): I = [e_l, ė_l, e_r, ė_r, e_θ, ė_θ]; pairs (ε_i, κ_i) are
//!   (e_l, ė_l), (e_r, ė_r), (e_θ, ė_θ). Each input has an initial universe [−E, E]
//!   (E1 for errors, E2 for rates, per pair: [`FnnConfig::universe`]).
//! * Eq. 11 (η): `η_i = 1/(|ε_i|(E1+E2)+u) + 1/(|κ_i|(E1+E2)+u)` is infinite at zero
//!   error; we clamp it to [`FnnConfig::eta_range`] = [0.5, 2] and use the same η for
//!   both inputs of the pair and the output (the paper's "take η1 = η2 = η3 = η4").
//! * Eq. 12-13 (α): `α(x) = (|x|/E)^η + χ`, clamped to [χ, 1 + χ], so α(0) = χ and α
//!   grows monotonically with |x|. The input is scaled into the contracted/expanded
//!   universe as `z = x/(α·E)`, saturated to [−1, 1].
//! * Eq. 14 (β): `β_i = (α(ε_i) + α(κ_i))/2 + χ`; the output universe scale is the mean of
//!   β_i over the three pairs, in [2χ, 1 + 2χ].
//! * Eq. 6 (membership): the printed `exp[−(O−c)/ζ²]²` is read as
//!   `exp(−((z − c)/σ)²)`; centres evenly spaced on [−1, 1] (2 terms per speed input, 5
//!   per steering input by default), σ = the spacing of the centres times 0.6 (2 terms:
//!   σ = 1.2).
//! * Eq. 7 (rules): one rule per combination of terms, firing strength the product of
//!   the six memberships (2⁴·5² = 400 rules by default).
//! * Eq. 15 (normalisation): φ_r = O³_r / Σ O³; if every strength underflows to 0 the
//!   rules share equally, so NaN never leaves the network.
//! * Eq. 16 (defuzzification): O⁵_k = Σ_r w_{k,r} φ_r for k ∈ {p, i, d}; weights start at
//!   0 (the network starts as the plain PID) and are kept in [−1, 1], so |O⁵| ≤ 1.
//! * Eq. 17-18 (output): ΔK_k = Ŷ_k·β·O⁵_k with `Ŷ_k = limit_k/(1 + 2χ)`, so
//!   |ΔK_k| ≤ limit_k by construction ("ΔK bounded").
//! * Learning: gradient descent with momentum on
//!   `J = ½((e_l/E_v)² + (e_r/E_v)² + λ(e_θ/E_θ)²)` (errors normalised by their universes so
//!   the three loops weigh alike). With the plant's known sign (more command, more
//!   output: ∂e/∂u = −1 per loop) and `∂u/∂K_k = s·x_k` (x_p = e and the loop's
//!   [`LoopSignals`] sensitivities x_i, x_d; s the loop's output scale), `∂J/∂w_{k,r} = −Σ_loops c·(e/E²)·s·x_k · Ŷ_k·β·φ_r`.
//!   With `effort_weight` ρ > 0, J also carries `½ρ·Σ_loops c·(Kd·x_d/E)²`, the derivative
//!   action of each loop in the units of its error: the part of the command that the
//!   measurement noise drives (x_d = τ·ė of a noisy error) and that the extra step of
//!   delay through the sensors destabilises; its gradient lowers Kd in proportion to
//!   how much derivative action the loops carry.
//!   [`Fnn::surrogate_cost`] is the J this gradient belongs to (the error after a unit-gain
//!   linearised plant responds to the change of command), so a finite-difference test can
//!   check it.

use serde::{Deserialize, Serialize};

pub mod reference;

/// Per loop (left, right, steering): the signals the learning rule needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopSignals {
    /// Error e and the sensitivities of the loop's output to its integral and derivative
    /// gains, `∂u/∂K_i = s·integral`, `∂u/∂K_d = s·derivative` (for a positional PID
    /// `u = s·(K_p e + K_i ∫e + K_d ė)` these are ∫e and ė; the controller's PIDs give
    /// theirs with [`crate::pid::Pid::sensitivities`]).
    pub error: f64,
    pub integral: f64,
    pub derivative: f64,
    /// Output scale s.
    pub scale: f64,
    /// Universe of the error, for normalising J.
    pub universe: f64,
    /// Weight of the loop in J (1 for speed loops, λ for steering).
    pub weight: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FnnConfig {
    /// Membership terms per input, in input order.
    pub terms: [usize; 6],
    /// Initial universe half-widths (E) per input: e_l, ė_l, e_r, ė_r, e_θ, ė_θ.
    pub universe: [f64; 6],
    /// χ of eq. 12-14.
    pub chi: f64,
    /// Clamp of η (eq. 11).
    pub eta_range: (f64, f64),
    /// |ΔK_p|, |ΔK_i|, |ΔK_d| bounds.
    pub limit: [f64; 3],
    pub learning_rate: f64,
    pub momentum: f64,
    /// ρ of the derivative-action term of J (see the module doc); 0 leaves J the
    /// tracking cost alone.
    pub effort_weight: f64,
    /// The base Kd the correction ΔKd adds to, for that term.
    pub base_kd: f64,
}

impl Default for FnnConfig {
    fn default() -> Self {
        FnnConfig {
            terms: [2, 2, 2, 2, 5, 5],
            universe: [0.2, 2.0, 0.2, 2.0, 0.2, 1.0],
            chi: 0.5,
            eta_range: (0.5, 2.0),
            limit: [0.25, 0.65, 0.55],
            learning_rate: 0.05,
            momentum: 0.5,
            effort_weight: 0.0,
            base_kd: 0.55,
        }
    }
}

/// The network's state: weights and momentum, plus scratch buffers reused every step so
/// a control step allocates nothing.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Fnn {
    pub config: FnnConfig,
    /// Centres per input (flattened, `offsets[i]..offsets[i+1]`).
    centres: Vec<f64>,
    sigmas: [f64; 6],
    offsets: [usize; 7],
    /// w[k][r], k ∈ {p, i, d}.
    pub weights: [Vec<f64>; 3],
    velocity: [Vec<f64>; 3],
    /// Normalised firing strengths of the last forward pass.
    pub phi: Vec<f64>,
    memberships: Vec<f64>,
    /// β of the last forward pass.
    pub beta: f64,
    /// Σ_r w_{d,r}·φ_r of the last forward pass (its ΔKd before scaling), kept for the
    /// learning step's Kd: recomputing it there was a second 400-long chain of dependent
    /// additions, most of `learn`'s time. Same sum, same order, same bits.
    derivative_sum: f64,
}

/// Result of a forward pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    pub delta: [f64; 3],
    pub beta: f64,
}

impl Fnn {
    pub fn new(config: FnnConfig) -> Fnn {
        let mut offsets = [0usize; 7];
        let mut centres = Vec::new();
        let mut sigmas = [1.0; 6];
        for (i, &n) in config.terms.iter().enumerate() {
            let n = n.max(1);
            let spacing = if n > 1 { 2.0 / (n - 1) as f64 } else { 2.0 };
            sigmas[i] = 0.6 * spacing;
            for j in 0..n {
                centres.push(if n > 1 {
                    -1.0 + spacing * j as f64
                } else {
                    0.0
                });
            }
            offsets[i + 1] = centres.len();
        }
        let rules: usize = config.terms.iter().map(|&n| n.max(1)).product();
        Fnn {
            config,
            memberships: vec![0.0; centres.len()],
            centres,
            sigmas,
            offsets,
            weights: [vec![0.0; rules], vec![0.0; rules], vec![0.0; rules]],
            velocity: [vec![0.0; rules], vec![0.0; rules], vec![0.0; rules]],
            phi: vec![0.0; rules],
            beta: 0.0,
            derivative_sum: 0.0,
        }
    }

    pub fn rules(&self) -> usize {
        self.phi.len()
    }

    /// η of eq. 11 for one input pair, clamped.
    pub fn eta(&self, pair: usize, error: f64, rate: f64) -> f64 {
        let (e1, e2) = (
            self.config.universe[2 * pair],
            self.config.universe[2 * pair + 1],
        );
        const U: f64 = 1e-9;
        let eta = 1.0 / (error.abs() * (e1 + e2) + U) + 1.0 / (rate.abs() * (e1 + e2) + U);
        eta.clamp(self.config.eta_range.0, self.config.eta_range.1)
    }

    /// α of eq. 12-13, clamped to [χ, 1 + χ].
    pub fn alpha(&self, x: f64, universe: f64, eta: f64) -> f64 {
        let chi = self.config.chi;
        let a = libm::pow(x.abs() / universe, eta) + chi;
        if a.is_nan() {
            1.0 + chi
        } else {
            a.clamp(chi, 1.0 + chi)
        }
    }

    /// Gaussian membership (eq. 6).
    pub fn membership(z: f64, centre: f64, sigma: f64) -> f64 {
        let d = (z - centre) / sigma;
        libm::exp(-d * d)
    }

    /// Layer 1 (eq. 11-14): β and the inputs scaled into their contracted/expanded
    /// universes; layer 2 (eq. 6): the memberships of every term.
    fn fuzzify(&mut self, inputs: &[f64; 6]) {
        let inputs: [f64; 6] = std::array::from_fn(|i| {
            if inputs[i].is_finite() {
                inputs[i]
            } else {
                0.0
            }
        });
        let chi = self.config.chi;
        let mut beta_sum = 0.0;
        let mut z = [0.0; 6];
        for pair in 0..3 {
            let (e, r) = (inputs[2 * pair], inputs[2 * pair + 1]);
            let eta = self.eta(pair, e, r);
            let a_e = self.alpha(e, self.config.universe[2 * pair], eta);
            let a_r = self.alpha(r, self.config.universe[2 * pair + 1], eta);
            beta_sum += 0.5 * (a_e + a_r) + chi;
            z[2 * pair] = (e / (a_e * self.config.universe[2 * pair])).clamp(-1.0, 1.0);
            z[2 * pair + 1] = (r / (a_r * self.config.universe[2 * pair + 1])).clamp(-1.0, 1.0);
        }
        self.beta = beta_sum / 3.0;
        for (i, &zi) in z.iter().enumerate() {
            for j in self.offsets[i]..self.offsets[i + 1] {
                self.memberships[j] = Self::membership(zi, self.centres[j], self.sigmas[i]);
            }
        }
    }

    /// Layers 1-6: from the six inputs to the gain corrections.
    ///
    /// Layer 3 is the tensor product of the six membership vectors (rule r enumerates
    /// term combinations, input 0 slowest). It is built level by level from the fastest
    /// input inside `phi` itself (products over inputs 5, then 4-5, ..., then 0-5: 775
    /// multiplications for the default 400 rules instead of 2400, and no division or
    /// remainder per rule). Every rule's product is still formed in the order
    /// `((1·m₅)·m₄)·…·m₀`, and the sums run in rule order, so the result is bit for bit
    /// that of the plain per-rule loop ([`reference::forward`], which a test holds it to).
    pub fn forward(&mut self, inputs: &[f64; 6]) -> Correction {
        self.fuzzify(inputs);
        // Layer 3. `size` is the length of the finished level (inputs i+1..5).
        let mut size = 1;
        self.phi[0] = 1.0;
        for i in (0..6).rev() {
            let m = &self.memberships[self.offsets[i]..self.offsets[i + 1]];
            // Higher terms first: they write above `size`, term 0 then rewrites in place.
            for j in (1..m.len()).rev() {
                let (lower, upper) = self.phi.split_at_mut(j * size);
                upper[..size]
                    .iter_mut()
                    .zip(&lower[..size])
                    .for_each(|(t, &p)| *t = p * m[j]);
            }
            self.phi[..size].iter_mut().for_each(|p| *p *= m[0]);
            size *= m.len();
        }
        debug_assert_eq!(size, self.phi.len());
        let total: f64 = self.phi.iter().fold(0.0, |t, &p| t + p);
        self.normalise_and_defuzzify(total)
    }

    /// Layers 4-6 from the firing strengths in `phi` and their sum.
    fn normalise_and_defuzzify(&mut self, total: f64) -> Correction {
        let n_rules = self.phi.len();
        if total > 0.0 && total.is_finite() {
            let inv = 1.0 / total;
            self.phi.iter_mut().for_each(|p| *p *= inv);
        } else {
            let share = 1.0 / n_rules as f64;
            self.phi.iter_mut().for_each(|p| *p = share);
        }
        // The three sums in one pass (independent chains, each in rule order from -0.0 as
        // `Iterator::sum` does, so the bits match the per-output sums).
        let mut o5 = [-0.0f64; 3];
        let [w0, w1, w2] = &self.weights;
        for (((p, a), b), c) in self.phi.iter().zip(w0).zip(w1).zip(w2) {
            o5[0] += a * p;
            o5[1] += b * p;
            o5[2] += c * p;
        }
        self.derivative_sum = o5[2];
        let delta = std::array::from_fn(|k| self.output_gain(k) * self.beta * o5[k]);
        Correction {
            delta,
            beta: self.beta,
        }
    }

    /// Ŷ_k of eq. 17.
    pub fn output_gain(&self, k: usize) -> f64 {
        self.config.limit[k] / (1.0 + 2.0 * self.config.chi)
    }

    /// ∂J/∂w_{k,r} = factor_k·φ_r: the part common to every rule of output k.
    fn gradient_factor(&self, k: usize, loops: &[LoopSignals; 3]) -> f64 {
        let mut sensitivity: f64 = loops
            .iter()
            .map(|l| {
                -l.weight * l.error / (l.universe * l.universe)
                    * l.scale
                    * [l.error, l.integral, l.derivative][k]
            })
            .sum();
        if k == 2 && self.config.effort_weight != 0.0 {
            // derivative_gain(&self.weights[2]) of the last forward pass, from its sum.
            let kd = self.kd_of_sum(self.derivative_sum);
            sensitivity += loops
                .iter()
                .map(|l| {
                    self.config.effort_weight * l.weight * kd * l.derivative * l.derivative
                        / (l.universe * l.universe)
                })
                .sum::<f64>();
        }
        sensitivity * self.output_gain(k) * self.beta
    }

    /// Kd = base + ΔKd for derivative weights `w` and the last forward pass's φ and β.
    fn derivative_gain(&self, w: &[f64]) -> f64 {
        self.kd_of_sum(w.iter().zip(&self.phi).map(|(w, p)| w * p).sum::<f64>())
    }

    /// Kd from the rule sum Σ w_{d,r}·φ_r and the last forward pass's β.
    fn kd_of_sum(&self, sum: f64) -> f64 {
        self.config.base_kd + self.output_gain(2) * self.beta * sum
    }

    /// ∂J/∂w for the last forward pass (see the module doc): call after [`Fnn::forward`],
    /// with the weights that pass used (as [`Fnn::learn`] does).
    pub fn gradient(&self, loops: &[LoopSignals; 3]) -> [Vec<f64>; 3] {
        let mut g = [
            vec![0.0; self.phi.len()],
            vec![0.0; self.phi.len()],
            vec![0.0; self.phi.len()],
        ];
        for (k, gk) in g.iter_mut().enumerate() {
            let factor = self.gradient_factor(k, loops);
            for (gr, p) in gk.iter_mut().zip(&self.phi) {
                *gr = factor * p;
            }
        }
        g
    }

    /// The cost whose gradient [`Fnn::gradient`] is: each loop's error after a unit-gain
    /// plant answers the command change `Δu = s·Σ_k (ΔK_k(w) − ΔK_k(w₀))·x_k`, with the
    /// normalised firing strengths of the last forward pass held fixed.
    pub fn surrogate_cost(&self, weights: &[Vec<f64>; 3], loops: &[LoopSignals; 3]) -> f64 {
        let mut cost = 0.0;
        for l in loops {
            let x = [l.error, l.integral, l.derivative];
            let mut du = 0.0;
            for k in 0..3 {
                let dw: f64 = weights[k]
                    .iter()
                    .zip(&self.weights[k])
                    .zip(&self.phi)
                    .map(|((w, w0), p)| (w - w0) * p)
                    .sum();
                du += l.scale * self.output_gain(k) * self.beta * dw * x[k];
            }
            let e_next = l.error - du;
            cost += 0.5 * l.weight * (e_next / l.universe).powi(2);
            cost += 0.5
                * self.config.effort_weight
                * l.weight
                * (self.derivative_gain(&weights[2]) * l.derivative / l.universe).powi(2);
        }
        cost
    }

    /// One gradient step with momentum; weights stay in [−1, 1] and finite.
    pub fn learn(&mut self, loops: &[LoopSignals; 3]) {
        if loops.iter().any(|l| {
            ![l.error, l.integral, l.derivative]
                .iter()
                .all(|x| x.is_finite())
        }) {
            return;
        }
        let (rate, momentum) = (self.config.learning_rate, self.config.momentum);
        for k in 0..3 {
            let factor = self.gradient_factor(k, loops);
            for ((w, v), p) in self.weights[k]
                .iter_mut()
                .zip(self.velocity[k].iter_mut())
                .zip(&self.phi)
            {
                *v = momentum * *v - rate * factor * p;
                *w = (*w + *v).clamp(-1.0, 1.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The learning step's Kd from the forward pass's sum is, bit for bit, the Kd
    /// recomputed from the weights, over a learning run with the derivative term on.
    #[test]
    fn cached_derivative_gain_equals_the_recomputed_one() {
        let config = FnnConfig {
            learning_rate: 5.0,
            effort_weight: 3.0,
            ..FnnConfig::default()
        };
        let mut fnn = Fnn::new(config.clone());
        let mut rng = crate::rng::SplitMix64::new(11);
        let mut nonzero = 0;
        for step in 0..2000 {
            let spread = [0.01, 0.3, 1.0, 5.0][step % 4];
            let x: [f64; 6] = std::array::from_fn(|i| config.universe[i] * spread * rng.normal());
            fnn.forward(&x);
            let cached = fnn.kd_of_sum(fnn.derivative_sum);
            assert_eq!(
                cached.to_bits(),
                fnn.derivative_gain(&fnn.weights[2]).to_bits(),
                "step {step}"
            );
            nonzero += (fnn.derivative_sum != 0.0) as usize;
            let loops = std::array::from_fn(|l| LoopSignals {
                error: x[2 * l],
                integral: x[2 * l],
                derivative: 0.1 * x[2 * l + 1],
                scale: 2.0,
                universe: config.universe[2 * l],
                weight: 1.0,
            });
            fnn.learn(&loops);
        }
        assert!(nonzero > 1000, "the derivative weights learned: {nonzero}");
    }
}
