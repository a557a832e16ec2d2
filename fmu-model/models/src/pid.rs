//! The PID of eq. 19, `u = s·((Kp+ΔKp)e + (Ki+ΔKi)∫e dt + (Kd+ΔKd)de/dt)`, discrete at
//! the communication step, with output limits and anti-windup by conditional
//! integration (the integral stops growing while the output saturates in the direction
//! the error pushes).
//!
//! The paper's gains are dimensionless numbers; each loop gives them units with an
//! output scale `s` and a time scale `τ`: `u = s·(Kp e + (Ki/τ)∫e dt + Kd·τ·de/dt)`.
//! The derivative is filtered (first order, `derivative_filter` seconds): an unfiltered
//! difference quotient at 10 ms steps turns the derivative path into a limit cycle.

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
    pub integral: f64,
    pub previous_error: Option<f64>,
    /// de/dt of the last update.
    pub derivative: f64,
}

impl Pid {
    pub fn new(scale: f64, time_scale: f64, limit: f64, derivative_filter: f64) -> Pid {
        Pid { scale, time_scale, limit, derivative_filter, ..Pid::default() }
    }

    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.previous_error = None;
        self.derivative = 0.0;
    }

    /// One update with error `e` over `dt`; `error_difference` maps (e, e_prev) to the
    /// change of the error (a wrapped difference for angles).
    pub fn update(&mut self, e: f64, dt: f64, gains: Gains, error_difference: impl Fn(f64, f64) -> f64) -> f64 {
        let raw = self.previous_error.map_or(0.0, |p| error_difference(e, p) / dt);
        self.derivative += (raw - self.derivative) * dt / (self.derivative_filter + dt);
        self.previous_error = Some(e);
        let tau = self.time_scale;
        let unclamped = |integral: f64| self.scale * (gains.kp * e + gains.ki / tau * integral + gains.kd * tau * self.derivative);
        let candidate = self.integral + e * dt;
        let u = unclamped(candidate);
        // Conditional integration: keep the new integral unless it drives a saturated output further.
        if u.abs() <= self.limit || u.signum() != e.signum() {
            self.integral = candidate;
        }
        unclamped(self.integral).clamp(-self.limit, self.limit)
    }
}
