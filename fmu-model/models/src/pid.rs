//! The PID of eq. 19, `u = s·((Kp+ΔKp)e + (Ki+ΔKi)∫e dt + (Kd+ΔKd)de/dt)`, discrete at
//! the communication step, with output limits and anti-windup by conditional
//! integration (the integral stops growing while the output saturates in the direction
//! the error pushes).
//!
//! The paper's gains are dimensionless numbers; each loop gives them units with an
//! output scale `s` and a time scale `τ`: `u = s·(Kp e + (Ki/τ)∫e dt + Kd·τ·de/dt)`.
//! The derivative is filtered (first order, `derivative_filter` seconds): an unfiltered
//! difference quotient at 10 ms steps turns the derivative path into a limit cycle.
//!
//! Bumpless integral: the state is the integral *term* `∫(Ki(t)/τ)·e dt`, integrated with
//! the gain of each step, as in the incremental form of eq. 20 (the increment
//! `K̃i·Δ(t)`), not `Ki(t)·∫e dt`. With gains that the FNN changes every step, the
//! positional product rescales the whole stored integral at once: in a speed loop the
//! integral holds the slip and load compensation, so a change of Ki would kick the drive
//! command although the error did not change. With the integrated term a gain change
//! only changes how fast the integral moves from now on; for constant gains both forms
//! are the same controller.
//!
//! [`Pid::sensitivities`] gives what the FNN's learning needs: how the output responds to
//! a change of each gain.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Pid {
    pub scale: f64,
    pub time_scale: f64,
    pub limit: f64,
    pub derivative_filter: f64,
    /// The integral term `∫(Ki/τ)·e dt` (bumpless, see the module doc).
    pub integral: f64,
    pub previous_error: Option<f64>,
    /// de/dt of the last update.
    pub derivative: f64,
}

impl Pid {
    pub fn new(scale: f64, time_scale: f64, limit: f64, derivative_filter: f64) -> Pid {
        Pid {
            scale,
            time_scale,
            limit,
            derivative_filter,
            ..Pid::default()
        }
    }

    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.previous_error = None;
        self.derivative = 0.0;
    }

    /// One update with error `e` over `dt`; `error_difference` maps (e, e_prev) to the
    /// change of the error (a wrapped difference for angles).
    pub fn update(
        &mut self,
        e: f64,
        dt: f64,
        gains: Gains,
        error_difference: impl Fn(f64, f64) -> f64,
    ) -> f64 {
        let raw = self
            .previous_error
            .map_or(0.0, |p| error_difference(e, p) / dt);
        self.derivative += (raw - self.derivative) * dt / (self.derivative_filter + dt);
        self.previous_error = Some(e);
        let tau = self.time_scale;
        let unclamped = |integral: f64| {
            self.scale * (gains.kp * e + integral + gains.kd * tau * self.derivative)
        };
        let candidate = self.integral + gains.ki / tau * e * dt;
        let u = unclamped(candidate);
        // Conditional integration: keep the new integral unless it drives a saturated output further.
        if u.abs() <= self.limit || u.signum() != e.signum() {
            self.integral = candidate;
        }
        unclamped(self.integral).clamp(-self.limit, self.limit)
    }

    /// `x_k` with `∂u/∂K_k = s·x_k` for the error `e` of the last update:
    /// * proportional: `x_p = e` (exact, the term has no memory);
    /// * derivative: `x_d = τ·ė` (exact);
    /// * integral: with the bumpless integral a change of Ki moves the output only as the
    ///   error is integrated from now on: `∂u/∂Ki = s·e·h/τ` after a horizon `h`. The
    ///   one-step horizon `h = dt` would make Ki learn `τ/dt` times slower than Kp for the
    ///   same error although its effect builds up over the loop's integral time; we take
    ///   that time, `h = τ`, so `x_i = e`.
    pub fn sensitivities(&self, e: f64) -> [f64; 3] {
        [e, e, self.time_scale * self.derivative]
    }
}
