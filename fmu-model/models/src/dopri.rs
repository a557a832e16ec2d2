//! Dormand-Prince 5(4) with error control, for the plant's small state (issue 15).
//!
//! Hand-written rather than taken from `ode_solvers` or similar: those store every step's
//! output in growing vectors and take dynamically checked vector types, where the plant
//! needs one allocation-free call per communication step on a fixed-size state (its whole
//! budget is a few hundred nanoseconds): nalgebra's `SVector<f64, N>`, on the stack. The
//! method is the textbook one (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.4 and
//! II.5): local extrapolation (the 5th-order solution is propagated), FSAL (the last
//! stage of an accepted step is the first of the next), the error of the embedded
//! 4th-order solution measured in the max norm against an absolute tolerance, and the
//! usual step-size controller (safety 0.9, factor within [0.2, 5]).
//!
//! The sums run over the stages in order from 0, as the array loops before nalgebra did,
//! so the results are the same to the bit (the plant's bit-identity tests hold them).

use nalgebra::SVector;

const A2: [f64; 1] = [1.0 / 5.0];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// The 5th-order weights (also the 7th stage's row: FSAL); the 2nd weight is 0.
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// 5th- minus 4th-order weights, stages 1..7 (the 2nd is 0).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Largest number of attempted steps in one [`integrate`] call before it gives up.
pub const MAX_ATTEMPTS: usize = 100_000;

/// What one [`integrate`] call did, for the caller's next call and its diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The step size the controller proposes after the last accepted step (from that
    /// step, which may have been cut to land on the interval's end): the next interval's
    /// first try.
    pub next_step: f64,
    pub accepted: usize,
    pub rejected: usize,
}

/// `Σ_j c_j·k_j` over the first `c.len()` stages, in stage order.
#[inline(always)]
fn combination<const N: usize>(c: &[f64], k: &[SVector<f64, N>; 7]) -> SVector<f64, N> {
    let mut sum = SVector::zeros();
    for (k_j, &c_j) in k.iter().zip(c) {
        sum += k_j * c_j;
    }
    sum
}

/// The stage argument `y + h·Σ_j a_j·k_j`.
#[inline(always)]
fn stage<const N: usize>(
    y: &SVector<f64, N>,
    h: f64,
    a: &[f64],
    k: &[SVector<f64, N>; 7],
) -> SVector<f64, N> {
    y + combination(a, k) * h
}

/// Integrates the autonomous `dy/dt = f(y)` from `y` over `length` (> 0), starting with
/// a step of at most `first_step`, keeping every component's estimated local error below
/// `tolerance` (absolute, in the state's own units). Errors when the step size underflows
/// or more than [`MAX_ATTEMPTS`] steps are needed (the state is then left as it was).
pub fn integrate<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    y: &mut SVector<f64, N>,
    length: f64,
    first_step: f64,
    tolerance: f64,
) -> Result<Outcome, String> {
    let mut k = [SVector::<f64, N>::zeros(); 7];
    k[0] = f(y);
    let mut state = *y;
    let mut done = 0.0;
    let mut h = first_step.min(length);
    let mut outcome = Outcome {
        next_step: h,
        accepted: 0,
        rejected: 0,
    };
    while outcome.accepted + outcome.rejected < MAX_ATTEMPTS {
        let remaining = length - done;
        // The last step lands on the end exactly, and a step that would leave a sliver
        // of under 1 % takes the sliver along.
        let last = h >= remaining * 0.99;
        let step = if last { remaining } else { h };
        k[1] = f(&stage(&state, step, &A2, &k));
        k[2] = f(&stage(&state, step, &A3, &k));
        k[3] = f(&stage(&state, step, &A4, &k));
        k[4] = f(&stage(&state, step, &A5, &k));
        k[5] = f(&stage(&state, step, &A6, &k));
        let next = stage(&state, step, &B, &k);
        k[6] = f(&next);
        // The error estimate `‖h·Σ_j e_j·k_j‖∞`, the largest component error; a NaN one
        // (f64::max would drop it, as nalgebra's `amax` does) and a non-finite result
        // count as infinite.
        let finite = next.iter().all(|x| x.is_finite());
        let error = (combination(&E, &k) * step)
            .iter()
            .map(|e| e.abs())
            .fold(if finite { 0.0 } else { f64::INFINITY }, |m, e| {
                m.max(if e.is_nan() { f64::INFINITY } else { e })
            });
        let ratio = error / tolerance;
        // Step-size factor 0.9·ratio^(-1/5), kept within [0.2, 5]; a non-finite estimate
        // (NaN stages of a step too large) is a rejection by the largest factor.
        let factor = if ratio == 0.0 {
            5.0
        } else if ratio.is_finite() {
            (0.9 * libm::pow(ratio, -0.2)).clamp(0.2, 5.0)
        } else {
            0.2
        };
        if ratio <= 1.0 {
            state = next;
            k[0] = k[6];
            done += step;
            outcome.accepted += 1;
            h = step * factor;
            if last {
                outcome.next_step = h;
                *y = state;
                return Ok(outcome);
            }
        } else {
            outcome.rejected += 1;
            h = step * factor.min(1.0);
            if !(h > length * 1e-14) {
                return Err(format!(
                    "the step size fell to {h} s (error estimate {error}, tolerance {tolerance})"
                ));
            }
        }
    }
    Err(format!("{MAX_ATTEMPTS} steps were not enough to integrate over {length} s with the tolerance {tolerance}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    #[test]
    fn exponential_decay_to_the_tolerance() {
        let mut y = Vector2::new(1.0, 0.0);
        let out = integrate(|y| Vector2::new(-2.0 * y[0], y[0]), &mut y, 3.0, 1.0, 1e-10).unwrap();
        assert!((y[0] - (-6.0f64).exp()).abs() < 1e-9, "{y:?}");
        assert!((y[1] - (1.0 - (-6.0f64).exp()) / 2.0).abs() < 1e-9, "{y:?}");
        assert!(out.accepted > 5 && out.rejected < out.accepted, "{out:?}");
    }

    #[test]
    fn both_solutions_are_exact_for_a_quartic() {
        // y' = 4 t^3 as a system (t' = 1): the 4th-order solution is exact too, so the
        // error estimate is (round-off) zero and one step does the whole interval.
        let mut y = Vector2::zeros();
        let out = integrate(
            |y| Vector2::new(1.0, 4.0 * y[0].powi(3)),
            &mut y,
            1.0,
            1.0,
            1e-12,
        )
        .unwrap();
        assert_eq!((out.accepted, out.rejected), (1, 0));
        assert!((y[1] - 1.0).abs() < 1e-14, "{y:?}");
        // One degree more: the 5th-order result stays exact, the estimate sees the 4th's
        // error and takes smaller steps.
        let mut y = Vector2::zeros();
        let out = integrate(
            |y| Vector2::new(1.0, 5.0 * y[0].powi(4)),
            &mut y,
            1.0,
            1.0,
            1e-12,
        )
        .unwrap();
        assert!(out.accepted > 1, "{out:?}");
        assert!((y[1] - 1.0).abs() < 1e-13, "{y:?}");
    }

    #[test]
    fn a_kink_costs_rejected_steps_not_accuracy() {
        // d|x|: x' = -1 through zero, z' = |x|; z(2) = 1.
        let mut y = Vector2::new(1.0, 0.0);
        let out = integrate(|y| Vector2::new(-1.0, y[0].abs()), &mut y, 2.0, 2.0, 1e-12).unwrap();
        assert!((y[1] - 1.0).abs() < 1e-9, "{y:?}");
        assert!(out.rejected > 0, "{out:?}");
    }

    #[test]
    fn a_nan_derivative_is_an_error_and_the_state_stays() {
        let mut y = Vector2::new(1.0, 2.0);
        let before = y;
        let err = integrate(
            |y| Vector2::new(if y[0] > 1.05 { f64::NAN } else { 1.0 }, 0.0),
            &mut y,
            1.0,
            1.0,
            1e-9,
        );
        assert!(err.is_err(), "{err:?}");
        assert_eq!(y, before);
    }

    #[test]
    fn a_blow_up_is_an_error() {
        let mut y = Vector1::new(1.0);
        let before = y;
        assert!(integrate(|y| Vector1::new(y[0] * y[0]), &mut y, 2.0, 0.1, 1e-9).is_err());
        assert_eq!(y, before);
    }
}
