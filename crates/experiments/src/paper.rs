//! The paper's own figures (§3), for the report to set ours beside. Table 4's "key point
//! location" and "trajectory control results" are read as metres, like our route.

/// Table 2: signed error [cm] per swept value, straight (Kp, Ki, Kd) then curve (Kp, Ki, Kd).
pub const TABLE2: [(f64, [f64; 6]); 10] = [
    (0.05, [-0.48, 0.42, 0.31, 0.39, 0.33, 0.29]),
    (0.15, [0.52, -0.46, 0.36, 0.41, -0.35, -0.31]),
    (0.25, [0.55, -0.49, -0.38, 0.33, 0.39, -0.35]),
    (0.35, [-0.45, 0.52, 0.29, -0.34, -0.41, 0.39]),
    (0.45, [0.47, 0.51, -0.36, -0.47, 0.35, 0.28]),
    (0.55, [0.61, 0.48, -0.41, 0.45, 0.37, -0.41]),
    (0.65, [-0.53, -0.39, -0.39, 0.54, -0.26, -0.35]),
    (0.75, [0.51, -0.44, 0.44, -0.46, -0.28, 0.38]),
    (0.85, [0.49, 0.46, 0.49, -0.51, -0.31, 0.37]),
    (0.95, [-0.55, 0.53, -0.52, 0.48, 0.29, -0.43]),
];

/// The paper's choice from Table 2.
pub const BEST_GAINS: (f64, f64, f64) = (0.25, 0.65, 0.55);

/// Table 3: robustness margin Δθ̂_z [°] per inspection distance [m]: (single, complex).
pub const TABLE3: [(f64, f64, f64); 10] = [
    (15.0, 0.65, 0.95),
    (30.0, 0.80, 1.30),
    (45.0, 0.55, 1.55),
    (60.0, 0.40, 1.40),
    (75.0, 0.80, 1.67),
    (90.0, 1.50, 1.85),
    (105.0, 0.50, 1.2),
    (120.0, 0.96, 1.56),
    (135.0, 1.25, 1.70),
    (150.0, 1.03, 1.69),
];

/// The bar of Table 3: every cell below this [°].
pub const TABLE3_LIMIT: f64 = 1.9;

/// Table 4: key point location and the paper's trajectory control result.
pub const TABLE4: [((f64, f64), (f64, f64)); 10] = [
    ((2.3, 42.5), (2.5, 42.5)),
    ((2.5, 30.0), (2.5, 30.0)),
    ((4.2, 20.0), (4.2, 20.0)),
    ((7.6, 20.0), (7.5, 20.0)),
    ((10.6, 18.6), (10.5, 18.6)),
    ((10.0, 40.3), (10.0, 40.3)),
    ((12.2, 30.6), (12.2, 30.5)),
    ((11.7, 6.5), (12.0, 6.5)),
    ((17.7, 19.8), (17.7, 20.0)),
    ((17.7, 44.3), (17.7, 44.3)),
];

/// The paper's stated maximum deviation at the key positions, (Δx, Δy) [cm].
pub const TABLE4_MAX_CM: (f64, f64) = (0.3, 0.0);

/// Fig. 6: the steering-angle deviation band [°] before (fixed PID) and after (FNN-PID).
pub const FIG6_BAND_DEG: (f64, f64) = (4.0, 1.0);
