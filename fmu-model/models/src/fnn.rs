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
//!
//! In matrix form (nalgebra, fixed sizes, no heap): the normalised strengths `φ ∈ R^R`, the
//! weights `W ∈ R^{R×3}` (row r the rule, column k the output p, i, d, so each output's
//! weights are contiguous), eq. 16 is `O⁵ = Wᵀφ`, eq. 17-18 `ΔK = (Ŷ·β) ∘ O⁵`, the
//! gradient the outer product `∂J/∂W = φ·fᵀ` with `f_k` the part common to every rule of
//! output k ([`Fnn::gradient`]), and the learning step `V ← μ·V − η·φ·fᵀ`,
//! `W ← clamp(W + V, −1, 1)` ([`Fnn::learn`]). Every sum runs over the rules in order, one
//! multiply-add each, as before nalgebra: the bits are the same (`tests/fnn.rs` and the
//! closed-loop results hold them). The loops of every control step (`Σ O³`, `Wᵀφ`, the
//! learning step) run over the matrices' slices, not through nalgebra's element iterator
//! or its gemv/ger: those forms gave the same bits in 1.5x (forward) and 1.7x (learning)
//! the instructions of the loops before nalgebra; these in 0.96x (see each).

use nalgebra::{SMatrix, SVector, Vector3};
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

/// Inputs of layer 1 (eq. 5): e_l, ė_l, e_r, ė_r, e_θ, ė_θ.
pub const INPUTS: usize = 6;
/// Rules of the paper's network ([`FnnConfig::default`]'s terms): 2⁴·5² = 400.
pub const RULES: usize = 400;
/// The most membership terms one input may have.
pub const MAX_TERMS: usize = 8;

/// Per-rule weights `W`: row r the rule, column k ∈ {p, i, d} the output.
pub type Weights<const R: usize> = SMatrix<f64, R, 3>;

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

/// The network's state: weights and momentum, and what the last forward pass computed;
/// `R` rules (the product of [`FnnConfig::terms`]), all of fixed size, so a control step
/// allocates nothing.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Fnn<const R: usize = RULES> {
    pub config: FnnConfig,
    /// Membership terms per input, `config.terms` at least 1.
    terms: [usize; INPUTS],
    /// Centres `c_ij` of each input's terms (the first `terms[i]`).
    centres: [[f64; MAX_TERMS]; INPUTS],
    sigmas: [f64; INPUTS],
    /// `W`, k ∈ {p, i, d} by rule.
    pub weights: Weights<R>,
    velocity: Weights<R>,
    /// Normalised firing strengths `φ` of the last forward pass (layer 4).
    pub phi: SVector<f64, R>,
    /// Layer 2 of the last forward pass: `O²_ij`, the first `terms[i]` of each input.
    memberships: [[f64; MAX_TERMS]; INPUTS],
    /// β of the last forward pass.
    pub beta: f64,
    /// Σ_r w_{d,r}·φ_r of the last forward pass (its ΔKd before scaling), kept for the
    /// learning step's Kd: recomputing it there was a second 400-long chain of dependent
    /// additions, most of `learn`'s time. Same sum, same order, same bits.
    derivative_sum: f64,
}

impl Default for Fnn {
    fn default() -> Self {
        Fnn::new(FnnConfig::default())
    }
}

/// Result of a forward pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Correction {
    pub delta: [f64; 3],
    pub beta: f64,
}

impl Fnn {
    /// The paper's network: [`RULES`] rules (`config.terms` must have that many).
    pub fn new(config: FnnConfig) -> Fnn {
        Fnn::with_rules(config)
    }
}

impl<const R: usize> Fnn<R> {
    /// A network of `R` rules, the weights at 0. Panics unless the product of
    /// `config.terms` (each at least 1) is `R` and no input has more than [`MAX_TERMS`].
    pub fn with_rules(config: FnnConfig) -> Self {
        let terms = config.terms.map(|n| n.max(1));
        assert!(
            terms.iter().all(|&n| n <= MAX_TERMS),
            "at most {MAX_TERMS} terms per input: {terms:?}"
        );
        assert_eq!(
            terms.iter().product::<usize>(),
            R,
            "terms {terms:?} make another number of rules than the network's {R}"
        );
        let mut centres = [[0.0; MAX_TERMS]; INPUTS];
        let mut sigmas = [1.0; INPUTS];
        for (i, &n) in terms.iter().enumerate() {
            let spacing = if n > 1 { 2.0 / (n - 1) as f64 } else { 2.0 };
            sigmas[i] = 0.6 * spacing;
            for (j, c) in centres[i][..n].iter_mut().enumerate() {
                *c = if n > 1 {
                    -1.0 + spacing * j as f64
                } else {
                    0.0
                };
            }
        }
        Fnn {
            config,
            terms,
            centres,
            sigmas,
            weights: Weights::zeros(),
            velocity: Weights::zeros(),
            phi: SVector::zeros(),
            memberships: [[0.0; MAX_TERMS]; INPUTS],
            beta: 0.0,
            derivative_sum: 0.0,
        }
    }

    pub fn rules(&self) -> usize {
        R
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
            let n = self.terms[i];
            for (o, &c) in self.memberships[i][..n]
                .iter_mut()
                .zip(&self.centres[i][..n])
            {
                *o = Self::membership(zi, c, self.sigmas[i]);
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
        // Layer 3 (eq. 7). `size` is the length of the finished level (inputs i+1..5).
        let mut size = 1;
        let phi = self.phi.as_mut_slice();
        phi[0] = 1.0;
        for i in (0..INPUTS).rev() {
            let m = &self.memberships[i][..self.terms[i]];
            // Higher terms first: they write above `size`, term 0 then rewrites in place.
            for j in (1..m.len()).rev() {
                let (lower, upper) = phi.split_at_mut(j * size);
                upper[..size]
                    .iter_mut()
                    .zip(&lower[..size])
                    .for_each(|(t, &p)| *t = p * m[j]);
            }
            phi[..size].iter_mut().for_each(|p| *p *= m[0]);
            size *= m.len();
        }
        debug_assert_eq!(size, R);
        // Σ O³ from 0 in rule order, over the slice: nalgebra's `sum` folds the same way
        // but through its element iterator, which walks rows and columns with strides and
        // does not vectorise (with it and the slices below, a forward pass took 2.1x the
        // instructions of the loops before nalgebra).
        let total = self.phi.as_slice().iter().fold(0.0, |t, &p| t + p);
        self.normalise_and_defuzzify(total)
    }

    /// Layers 4-6 from the firing strengths in `phi` and their sum.
    fn normalise_and_defuzzify(&mut self, total: f64) -> Correction {
        // Layer 4 (eq. 15): φ = O³ / Σ O³.
        if total > 0.0 && total.is_finite() {
            self.phi *= 1.0 / total;
        } else {
            self.phi.fill(1.0 / R as f64);
        }
        // Layer 5 (eq. 16): O⁵ = Wᵀφ, O⁵_k = Σ_r w_{r,k}·φ_r, the three sums in one pass
        // over the rules (independent chains, each in rule order from -0.0 as
        // `Iterator::sum` starts). Not `self.weights.tr_mul(&self.phi)`: nalgebra's dot
        // products sum in eight interleaved chains, other bits. Not `W·φ` with W stored
        // 3×R either (gemv: the same sums in the same order): with it (and `phi.sum()`,
        // measured together) the forward pass took 1.5x the instructions (callgrind of
        // the per-step bench, 1.53 G against 1.02 G before nalgebra).
        let [w_p, w_i, w_d] = self.columns();
        let mut o5 = Vector3::repeat(-0.0);
        for (((p, a), b), c) in self.phi.as_slice().iter().zip(w_p).zip(w_i).zip(w_d) {
            o5[0] += a * p;
            o5[1] += b * p;
            o5[2] += c * p;
        }
        self.derivative_sum = o5[2];
        // Layer 6 (eq. 17-18): ΔK = (Ŷ·β) ∘ O⁵.
        let delta = (self.output_gains() * self.beta).component_mul(&o5);
        Correction {
            delta: delta.into(),
            beta: self.beta,
        }
    }

    /// The weights of p, i and d: W's columns, contiguous (column-major).
    fn columns(&self) -> [&[f64]; 3] {
        let (p, rest) = self.weights.as_slice().split_at(R);
        let (i, d) = rest.split_at(R);
        [p, i, d]
    }

    /// Ŷ_k of eq. 17.
    pub fn output_gain(&self, k: usize) -> f64 {
        self.config.limit[k] / (1.0 + 2.0 * self.config.chi)
    }

    /// Ŷ of eq. 17 for p, i, d.
    fn output_gains(&self) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.output_gain(k))
    }

    /// ∂J/∂w_{k,r} = f_k·φ_r: the part `f_k` common to every rule of output k.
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

    /// `f` of ∂J/∂W = φ·fᵀ, for p, i, d.
    fn gradient_factors(&self, loops: &[LoopSignals; 3]) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.gradient_factor(k, loops))
    }

    /// Kd = base + ΔKd for the weights `w` and the last forward pass's φ and β.
    fn derivative_gain(&self, w: &Weights<R>) -> f64 {
        // Σ_r w_{r,d}·φ_r in rule order from -0.0, as the forward pass sums it.
        let sum = w
            .column(2)
            .iter()
            .zip(self.phi.iter())
            .fold(-0.0, |s, (w, p)| s + w * p);
        self.kd_of_sum(sum)
    }

    /// Kd from the rule sum Σ w_{d,r}·φ_r and the last forward pass's β.
    fn kd_of_sum(&self, sum: f64) -> f64 {
        self.config.base_kd + self.output_gain(2) * self.beta * sum
    }

    /// ∂J/∂W = φ·fᵀ for the last forward pass (see the module doc): call after
    /// [`Fnn::forward`], with the weights that pass used (as [`Fnn::learn`] does).
    pub fn gradient(&self, loops: &[LoopSignals; 3]) -> Weights<R> {
        self.phi * self.gradient_factors(loops).transpose()
    }

    /// The cost whose gradient [`Fnn::gradient`] is: each loop's error after a unit-gain
    /// plant answers the command change `Δu = s·Σ_k (ΔK_k(w) − ΔK_k(w₀))·x_k`, with the
    /// normalised firing strengths of the last forward pass held fixed.
    pub fn surrogate_cost(&self, weights: &Weights<R>, loops: &[LoopSignals; 3]) -> f64 {
        // ΔO⁵ = (W − W₀)ᵀφ.
        let dw: Vector3<f64> = (weights - self.weights).tr_mul(&self.phi);
        let mut cost = 0.0;
        for l in loops {
            let x = [l.error, l.integral, l.derivative];
            let mut du = 0.0;
            for k in 0..3 {
                du += l.scale * self.output_gain(k) * self.beta * dw[k] * x[k];
            }
            let e_next = l.error - du;
            cost += 0.5 * l.weight * (e_next / l.universe).powi(2);
            cost += 0.5
                * self.config.effort_weight
                * l.weight
                * (self.derivative_gain(weights) * l.derivative / l.universe).powi(2);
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
        // η·f, so that each rule's step is (η·f_k)·φ_r as the loops before nalgebra had it.
        let rate_factors = self.gradient_factors(loops) * rate;
        // V ← μ·V − φ·(η·f)ᵀ and W ← clamp(W + V, −1, 1), column by column (output k):
        // v_{r,k} ← μ·v_{r,k} − (η·f_k)·φ_r. Over the columns' slices, one pass each, not
        // as `velocity *= momentum; velocity.ger(-1.0, &phi, &rate_factors, 1.0)` (the
        // outer product; ger's own β = μ would skip μ·V at μ = 0 and flip the sign of
        // zero velocities) and a clamping `zip_apply`: the same bits, in 1.7x the
        // instructions (callgrind of the per-step bench, W stored 3×R: 1.96 G against
        // 1.18 G before nalgebra; this loop 1.15 G).
        let weights = self.weights.as_mut_slice().chunks_exact_mut(R);
        let velocity = self.velocity.as_mut_slice().chunks_exact_mut(R);
        for ((w_k, v_k), f_k) in weights.zip(velocity).zip(rate_factors.iter()) {
            for ((w, v), p) in w_k.iter_mut().zip(v_k).zip(self.phi.as_slice()) {
                *v = momentum * *v - f_k * p;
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
                fnn.derivative_gain(&fnn.weights).to_bits(),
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
