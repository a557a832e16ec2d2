//! The FNN layer by layer on hand-computed cases, its learning gradient against central
//! finite differences, and its bounds.

use robot_models::fnn::{Fnn, FnnConfig, LoopSignals, Weights};

fn small() -> Fnn<2> {
    // Two terms on e_l, one on every other input: two rules, easy to compute by hand.
    Fnn::with_rules(FnnConfig {
        terms: [2, 1, 1, 1, 1, 1],
        ..FnnConfig::default()
    })
}

#[test]
fn layers_match_a_hand_computed_case() {
    let mut fnn = small();
    assert_eq!(fnn.rules(), 2);
    fnn.weights.column_mut(0).copy_from_slice(&[0.2, -0.4]);
    let c = fnn.forward(&[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]);
    // η clamps to 2 (eq. 11 is huge at zero rate); α(e) = (0.1/0.2)² + 0.5 = 0.75.
    let alpha = 0.75;
    let z: f64 = 0.1 / (alpha * 0.2);
    let (mu_neg, mu_pos) = (
        (-((z + 1.0) / 1.2).powi(2)).exp(),
        (-((z - 1.0) / 1.2).powi(2)).exp(),
    );
    let (phi_neg, phi_pos) = (mu_neg / (mu_neg + mu_pos), mu_pos / (mu_neg + mu_pos));
    assert!((fnn.phi[0] - phi_neg).abs() < 1e-15 && (fnn.phi[1] - phi_pos).abs() < 1e-15);
    // β: pair 0 (0.75 + 0.5)/2 + 0.5, pairs 1 and 2 at rest 0.5 + 0.5; mean of the three.
    let beta = ((0.75 + 0.5) / 2.0 + 0.5 + 2.0) / 3.0;
    assert!((c.beta - beta).abs() < 1e-15);
    let y_p = 0.25 / 2.0; // limit / (1 + 2χ)
    let expected = y_p * beta * (0.2 * phi_neg - 0.4 * phi_pos);
    assert!(
        (c.delta[0] - expected).abs() < 1e-15,
        "{} vs {expected}",
        c.delta[0]
    );
    assert_eq!(c.delta[1], 0.0);
}

#[test]
fn default_network_has_400_rules_whose_strengths_sum_to_one() {
    let mut fnn = Fnn::new(FnnConfig::default());
    assert_eq!(fnn.rules(), 400);
    for inputs in [
        [0.0; 6],
        [0.05, -0.3, 0.1, 1.0, -0.2, 0.4],
        [1e3, -1e3, 5.0, -5.0, 3.0, -3.0],
    ] {
        fnn.forward(&inputs);
        let sum: f64 = fnn.phi.iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    }
}

#[test]
fn alpha_starts_at_chi_and_grows_with_the_error() {
    let fnn = Fnn::new(FnnConfig::default());
    assert_eq!(fnn.alpha(0.0, 0.2, 1.0), fnn.config.chi);
    let mut last = fnn.config.chi;
    for k in 1..20 {
        let a = fnn.alpha(0.01 * k as f64, 0.2, 1.3);
        assert!(a > last, "alpha({}) = {a}", 0.01 * k as f64);
        last = a;
    }
    assert!(fnn.alpha(1e9, 0.2, 1.3) <= 1.0 + fnn.config.chi);
}

#[test]
fn corrections_stay_bounded_and_finite_for_extreme_inputs() {
    let mut fnn = Fnn::new(FnnConfig::default());
    fnn.weights.fill(1.0);
    for inputs in [
        [f64::NAN; 6],
        [f64::INFINITY, -f64::INFINITY, 1e300, -1e300, 1e-300, 0.0],
        [1e9; 6],
    ] {
        let c = fnn.forward(&inputs);
        for k in 0..3 {
            assert!(
                c.delta[k].is_finite() && c.delta[k].abs() <= fnn.config.limit[k] + 1e-15,
                "{:?}",
                c.delta
            );
        }
        let nan_loop = LoopSignals {
            error: f64::NAN,
            integral: 0.0,
            derivative: 0.0,
            scale: 1.0,
            universe: 0.2,
            weight: 1.0,
        };
        fnn.learn(&[nan_loop; 3]);
        assert!(fnn.weights.iter().all(|w| w.is_finite()));
    }
}

#[test]
fn learning_gradient_matches_central_finite_differences() {
    // The tracking cost alone, and with the derivative-action term.
    for config in [
        FnnConfig::default(),
        FnnConfig {
            effort_weight: 2.0,
            ..FnnConfig::default()
        },
    ] {
        gradient_matches_finite_differences(config);
    }
}

fn gradient_matches_finite_differences(config: FnnConfig) {
    let mut fnn = Fnn::new(config);
    fnn.weights = Weights::from_fn(|r, k| 0.4 * ((r * 7 + k * 13) as f64 * 0.37).sin());
    fnn.forward(&[0.04, -0.5, -0.03, 0.7, 0.1, -0.2]);
    let loops = [
        LoopSignals {
            error: 0.04,
            integral: 0.01,
            derivative: -0.5,
            scale: 2.0,
            universe: 0.2,
            weight: 1.0,
        },
        LoopSignals {
            error: -0.03,
            integral: 0.02,
            derivative: 0.7,
            scale: 2.0,
            universe: 0.2,
            weight: 1.0,
        },
        LoopSignals {
            error: 0.1,
            integral: -0.05,
            derivative: -0.2,
            scale: 4.0,
            universe: 0.2,
            weight: 1.5,
        },
    ];
    let gradient = fnn.gradient(&loops);
    let h = 1e-4;
    let mut checked = 0;
    // Rules whose firing strength is ~1e-18 have gradients below what a difference of
    // two O(1e-2) costs can resolve in f64; check every rule that matters.
    let largest = gradient.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    for k in 0..3 {
        for r in (0..fnn.rules()).filter(|&r| gradient[(r, k)].abs() > 1e-4 * largest) {
            let mut plus = fnn.weights;
            let mut minus = fnn.weights;
            plus[(r, k)] += h;
            minus[(r, k)] -= h;
            let numeric = (fnn.surrogate_cost(&plus, &loops) - fnn.surrogate_cost(&minus, &loops))
                / (2.0 * h);
            let analytic = gradient[(r, k)];
            let relative = (numeric - analytic).abs() / analytic.abs().max(1e-300);
            assert!(
                relative < 1e-6,
                "w[{k}][{r}]: analytic {analytic:e}, numeric {numeric:e}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} weights checked");
}

#[test]
fn a_learning_step_lowers_the_cost_it_descends() {
    let mut fnn = Fnn::new(FnnConfig {
        learning_rate: 0.5,
        momentum: 0.0,
        ..FnnConfig::default()
    });
    fnn.forward(&[0.05, 0.0, 0.05, 0.0, 0.1, 0.0]);
    let l = LoopSignals {
        error: 0.05,
        integral: 0.02,
        derivative: 0.1,
        scale: 2.0,
        universe: 0.2,
        weight: 1.0,
    };
    let loops = [
        l,
        l,
        LoopSignals {
            error: 0.1,
            scale: 4.0,
            ..l
        },
    ];
    let before = fnn.weights;
    let cost_before = fnn.surrogate_cost(&before, &loops);
    fnn.learn(&loops);
    let after = fnn.weights;
    // surrogate_cost measures relative to the current weights; restore them for the check.
    fnn.weights = before;
    assert!(fnn.surrogate_cost(&after, &loops) < cost_before);
}

/// The level-by-level product of `Fnn::forward` is the per-rule loop of eq. 7 bit for
/// bit: same strengths, same normalised φ, same corrections, over a learning run whose
/// inputs sweep the universes (small, large, saturating and non-finite values).
#[test]
fn fast_forward_pass_is_bit_identical_to_the_per_rule_loop() {
    fast_matches_the_per_rule_loop::<400>([2, 2, 2, 2, 5, 5]);
    fast_matches_the_per_rule_loop::<120>([3, 1, 2, 4, 1, 5]);
    fast_matches_the_per_rule_loop::<1>([1; 6]);
}

fn fast_matches_the_per_rule_loop<const R: usize>(terms: [usize; 6]) {
    use robot_models::fnn::reference;
    use robot_models::rng::SplitMix64;
    let config = FnnConfig {
        terms,
        learning_rate: 5.0,
        effort_weight: 3.0,
        ..FnnConfig::default()
    };
    let (mut fast, mut slow) = (
        Fnn::<R>::with_rules(config.clone()),
        Fnn::<R>::with_rules(config.clone()),
    );
    let mut rng = SplitMix64::new(7);
    for step in 0..3000 {
        let spread = [0.01, 0.3, 1.0, 5.0][step % 4];
        let mut x: [f64; 6] = std::array::from_fn(|i| config.universe[i] * spread * rng.normal());
        if step % 500 == 7 {
            x[step % 6] = f64::NAN;
        }
        let (a, b) = (fast.forward(&x), reference::forward(&mut slow, &x));
        let bits = |c: robot_models::fnn::Correction| c.delta.map(f64::to_bits);
        assert_eq!(bits(a), bits(b), "step {step}, terms {terms:?}");
        assert_eq!(a.beta.to_bits(), b.beta.to_bits());
        assert!(
            fast.phi
                .iter()
                .zip(slow.phi.iter())
                .all(|(p, q)| p.to_bits() == q.to_bits()),
            "phi differs at step {step}"
        );
        let loops = std::array::from_fn(|l| LoopSignals {
            error: x[2 * l],
            integral: x[2 * l],
            derivative: 0.1 * x[2 * l + 1],
            scale: 2.0,
            universe: config.universe[2 * l],
            weight: 1.0,
        });
        fast.learn(&loops);
        slow.learn(&loops);
    }
    assert!(
        fast.weights.column(0).iter().any(|&w| w != 0.0),
        "the run learned something"
    );
    assert_eq!(fast.weights, slow.weights);
}
