//! Stepping a [`Simulation`]: inputs gathered along the links, each component's
//! communication step (`fmi2DoStep`, or FMI 3.0's `fmi3DoStep` with its events and early
//! returns, [`crate::fmi3::Instance::communication_step`]) (started for all before any is waited for under Jacobi, so isolated FMUs
//! step at once), the statuses that end a run, and the rows handed to the recorder.

use super::signals::Bank;
use super::{Algorithm, Outcome, Simulation};
use crate::instance::Stepped;
use crate::Error;

impl Simulation {
    /// Copies the current outputs along the links into unit `u`'s inputs.
    pub(super) fn gather(&mut self, u: usize) {
        let real_links = std::mem::take(&mut self.units[u].real_links);
        for l in &real_links {
            let value = self.units[l.from].outputs.real[l.from_index];
            self.units[u].inputs.real[l.to_index] = value * l.factor + l.offset;
        }
        self.units[u].real_links = real_links;
        for k in 0..self.units[u].links.len() {
            let link = self.units[u].links[k];
            let value = self.units[link.from].outputs.get(link.from_slot);
            let inputs = &mut self.units[u].inputs;
            match link.to_slot {
                (Bank::Real, i) => inputs.real[i] = value * link.factor + link.offset,
                (Bank::Integer, i) => inputs.integer[i] = value as i32,
                (Bank::Boolean, i) => inputs.boolean[i] = value != 0.0,
            }
        }
    }

    pub(super) fn row(&self, values: &mut Vec<f64>) {
        values.clear();
        values.extend(
            self.columns
                .iter()
                .map(|&(u, slot)| self.units[u].outputs.get(slot)),
        );
    }

    /// Steps one unit (or, `started`, collects the step `start_step` began);
    /// `Ok(false)` when it ended the simulation (FMI 2.0 Discard + fmi2Terminated, FMI
    /// 3.0 terminateSimulation), then with its outputs fetched at the time it got to when
    /// it says one inside the step (fmi2LastSuccessfulTime, lastSuccessfulTime), so the
    /// result's last row is the FMU's last state (as fmpy and the FMU's own reference
    /// results have it); that time is kept for the row. The other components' outputs in
    /// that row are those the master holds then: with Jacobi every component stepped, so
    /// theirs at the end of the step; with Gauss-Seidel the components after `u` in the
    /// order were not stepped and still show the start.
    pub(super) fn step_unit(
        &mut self,
        u: usize,
        t: f64,
        h: f64,
        started: bool,
    ) -> Result<bool, Error> {
        let unit = &mut self.units[u];
        let stepped = if started {
            unit.instance.finish_step(t, h)?
        } else {
            unit.instance.step(t, h)?
        };
        match stepped {
            Stepped::Done => Ok(true),
            Stepped::Ended { at } => {
                if at.is_some() {
                    unit.outputs.fetch(&mut unit.instance)?;
                }
                self.ended_at = at;
                Ok(false)
            }
        }
    }

    /// Runs to the stop time (or to where [`super::Options::end_after`] ends it), handing
    /// each recorded row to `record(time, values)`.
    pub fn run(
        &mut self,
        mut record: impl FnMut(f64, &[f64]) -> Result<(), Error>,
    ) -> Result<Outcome, Error> {
        if self.controlled.is_some() {
            return self.run_controlled(record);
        }
        let span = self.stop - self.start;
        let ratio = span / self.step;
        let steps = if (ratio - ratio.round()).abs() <= 1e-9 * ratio.max(1.0) {
            ratio.round()
        } else {
            ratio.ceil()
        } as usize;
        let mut values = Vec::with_capacity(self.columns.len());
        self.row(&mut values);
        record(self.start, &values)?;
        let mut rows = 1;
        let mut outcome = Outcome {
            steps: 0,
            rows: 0,
            end_time: self.start,
            terminated_by: None,
            rejected: 0,
            tried: 0,
        };
        let started = std::time::Instant::now();
        // Options::end_after: when its column first read non-zero; `ends` says whether
        // the row just recorded is the run's last.
        let mut since = None;
        let end_after = self.end_after;
        let mut ends = |t: f64, values: &[f64]| {
            end_after.is_some_and(|(column, seconds)| {
                values[column] != 0.0 && *since.get_or_insert(t) + seconds <= t
            })
        };
        let steps = if ends(self.start, &values) { 0 } else { steps };
        for k in 0..steps {
            let t = self.start + k as f64 * self.step;
            self.check_stop(k, t, started)?;
            let t_next = if k + 1 == steps {
                self.stop
            } else {
                self.start + (k + 1) as f64 * self.step
            };
            let h = if k + 1 == steps && (t_next - t - self.step).abs() > 1e-9 * self.step {
                t_next - t
            } else {
                self.step
            };
            self.scenario_point(k, t)?;
            // With zero initial connectors the first Jacobi step sees the zeros the input
            // buffers start with.
            let zero = std::mem::take(&mut self.zero_first_step);
            let ended = self.fixed_step(t, h, zero)?;
            if ended.is_none() {
                self.settle(t_next)?;
            }
            if let Some(u) = ended {
                outcome.end_time = t;
                rows += self.report_end(u, &mut outcome, &mut values, &mut record)?;
                break;
            }
            outcome.steps = k + 1;
            outcome.end_time = t_next;
            if (k + 1) % self.record_every == 0 || k + 1 == steps {
                self.row(&mut values);
                record(t_next, &values)?;
                rows += 1;
                if ends(t_next, &values) {
                    break;
                }
            }
        }
        outcome.rows = rows;
        self.free_stepwise()?;
        self.terminate_all()?;
        Ok(outcome)
    }

    /// One fixed step from `t` of `h` under the system's algorithm (`zero`: the first
    /// Jacobi step of zero initial connectors, which keeps the zeros the input buffers
    /// start with). `Some(u)` when unit `u` ended the simulation.
    fn fixed_step(&mut self, t: f64, h: f64, zero: bool) -> Result<Option<usize>, Error> {
        match self.algorithm {
            Algorithm::Jacobi => {
                if !zero {
                    for u in 0..self.units.len() {
                        self.gather(u);
                    }
                }
                self.save_stepwise()?;
                let ended = self.jacobi_step(t, h, None)?;
                if ended.is_none() {
                    self.solve_stepwise(t, h)?;
                }
                Ok(ended)
            }
            Algorithm::GaussSeidel => {
                for k in 0..self.order.len() {
                    let u = self.order[k];
                    self.gather(u);
                    let unit = &mut self.units[u];
                    unit.inputs.push(&mut unit.instance)?;
                    if !self.step_unit(u, t, h, false)? {
                        return Ok(Some(u));
                    }
                    let unit = &mut self.units[u];
                    unit.outputs.fetch(&mut unit.instance)?;
                }
                Ok(None)
            }
        }
    }

    /// Ends the run at once when it was interrupted or its `--timeout` passed (checked
    /// every 16th step `k`).
    pub(super) fn check_stop(
        &self,
        k: usize,
        t: f64,
        started: std::time::Instant,
    ) -> Result<(), Error> {
        if self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Err(Error::Stopped(format!(
                "{}: interrupted at t = {t} s of {} s",
                self.name, self.stop
            )));
        }
        if let Some(limit) = self.timeout {
            if k.is_multiple_of(16) && started.elapsed() > limit {
                return Err(Error::Stopped(format!(
                    "{}: stopped by --timeout {} s at t = {t} s of {} s",
                    self.name,
                    limit.as_secs_f64(),
                    self.stop
                )));
            }
        }
        Ok(())
    }

    /// Unit `u` ended the simulation inside the step from `outcome.end_time`: the row at
    /// the time it got to (when it said one), and the report. The rows recorded.
    pub(super) fn report_end(
        &mut self,
        u: usize,
        outcome: &mut Outcome,
        values: &mut Vec<f64>,
        record: &mut impl FnMut(f64, &[f64]) -> Result<(), Error>,
    ) -> Result<usize, Error> {
        let (mut rows, from) = (0, outcome.end_time);
        if let Some(last) = self.ended_at.take() {
            self.row(values);
            record(last, values)?;
            rows += 1;
            outcome.end_time = last;
        }
        let name = &self.units[u].name;
        let name = crate::terminal::escape_controls(name, false);
        let how = match &self.units[u].instance {
            crate::instance::Instance::V2(_) => "fmi2Discard with fmi2Terminated",
            crate::instance::Instance::V3(_) => "fmi3 terminateSimulation",
        };
        crate::diagnostics::report(format!(
            "[{name}] ended the simulation: {how} at t = {} (in the step from t = {from})",
            outcome.end_time
        ));
        outcome.terminated_by = Some(format!("{name} at t = {}", outcome.end_time));
        Ok(rows)
    }

    /// The run is complete: a component that fails to terminate is reported, and the
    /// others still terminate. A Fatal is not a failed clean-up but an FMU in an
    /// undefined state: it fails the run (and no further call reaches that FMU).
    pub(super) fn terminate_all(&mut self) -> Result<(), Error> {
        let mut fatal = None;
        for unit in &mut self.units {
            unit.instance.mark_log();
            match unit.instance.terminate() {
                Err(e) if unit.instance.is_fatal() => fatal = fatal.or(Some(e)),
                Err(e) => crate::diagnostics::report(format!(
                    "warning: {}",
                    crate::terminal::escape_controls(&e.to_string(), false)
                )),
                Ok(_) => {}
            }
        }
        match fatal {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
