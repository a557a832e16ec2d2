//! The forward pass as the plain per-rule loop of eq. 7 (each rule's strength the product
//! of its six memberships, found by division and remainder of the rule index): the
//! readable definition that [`Fnn::forward`]'s level-by-level product must reproduce bit
//! for bit. Kept for that test and for the benchmark's before/after figure.

use super::{Correction, Fnn, INPUTS};

/// Layers 1-6 exactly as [`Fnn::forward`] defines them, one rule at a time.
pub fn forward<const R: usize>(fnn: &mut Fnn<R>, inputs: &[f64; 6]) -> Correction {
    fnn.fuzzify(inputs);
    let mut total = 0.0;
    let n_rules = fnn.phi.len();
    for r in 0..n_rules {
        let mut strength = 1.0;
        let mut rest = r;
        for i in (0..INPUTS).rev() {
            let n = fnn.terms[i];
            strength *= fnn.memberships[i][rest % n];
            rest /= n;
        }
        fnn.phi[r] = strength;
        total += strength;
    }
    if total > 0.0 && total.is_finite() {
        let inv = 1.0 / total;
        fnn.phi.iter_mut().for_each(|p| *p *= inv);
    } else {
        let share = 1.0 / n_rules as f64;
        fnn.phi.iter_mut().for_each(|p| *p = share);
    }
    let mut delta = [0.0; 3];
    for (k, d) in delta.iter_mut().enumerate() {
        let o5: f64 = fnn
            .weights
            .column(k)
            .iter()
            .zip(fnn.phi.iter())
            .map(|(w, p)| w * p)
            .sum();
        *d = fnn.output_gain(k) * fnn.beta * o5;
        if k == 2 {
            fnn.derivative_sum = o5;
        }
    }
    Correction {
        delta,
        beta: fnn.beta,
    }
}
