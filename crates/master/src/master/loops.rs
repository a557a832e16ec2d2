//! Direct feedthrough at communication points: after the step, components whose outputs
//! follow their inputs get the inputs of the new point and are read again, upstream
//! first ([`super::schedule::settle_groups`]); components that feed each other through
//! (an algebraic loop) are solved together by iteration on the loop's inputs.
//!
//! The unknowns of a loop are its Real connections from one of its components into an
//! input of another that some output follows directly. `G(u)`: set those inputs to `u`
//! (every other input from the current outputs), read the loop's outputs, and map them
//! along the same connections. The loop is solved when `|G(u) − u| ≤ tol·(1 + |u|)` (max
//! norm), by Newton's method on `G(u) − u` with a finite-difference Jacobian (the
//! default, which solves a linear loop in one step and a loop that fixed-point iteration
//! cannot solve), or by fixed-point iteration `u ← u + ω·(G(u) − u)`. FMI 2.0 §4.2.1 and
//! 3.0 allow inputs to be set any number of times at one communication point.
//!
//! An FMU that declares feedthrough but computes its outputs only in its step (its
//! outputs do not follow inputs set at a point: the first solve finds that out) cannot
//! be solved at a point. When every component of such a loop can get and set its state
//! and the run is fixed-step Jacobi, the loop is solved on the step instead: `G(u)` is
//! then "roll the loop's components back to the step's start, set the loop's inputs to
//! `u` (the others as gathered at the start), step, read the outputs", the same
//! iteration on it, so the inputs held over each step equal the outputs at its end (an
//! implicit coupling of the loop; its initial point stays the initialization's sweep).
//! Without rollback, or under Gauss-Seidel or step control, such a loop is refused,
//! naming the loop and the FMU.

use nalgebra::{DMatrix, DVector};

use super::schedule::SettleGroup;
use super::{Algorithm, Simulation};
use crate::instance::{Instance, SavedState};
use crate::Error;

/// How algebraic loops are solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LoopSolver {
    /// Newton's method with a finite-difference Jacobian.
    #[default]
    Newton,
    /// `u ← u + ω·(G(u) − u)`, ω = [`LoopOptions::relaxation`].
    FixedPoint,
    /// No loops: a system with one is refused, as before loops were solved.
    Refuse,
}

impl std::str::FromStr for LoopSolver {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace(['-', '_'], "").as_str() {
            "newton" => Ok(LoopSolver::Newton),
            "fixedpoint" => Ok(LoopSolver::FixedPoint),
            "refuse" | "off" | "none" => Ok(LoopSolver::Refuse),
            _ => Err(format!(
                "unknown loop solver {s:?}: newton, fixed-point or refuse{}",
                crate::suggest::did_you_mean(s, ["newton", "fixed-point", "refuse"])
            )),
        }
    }
}

/// [`super::Options::loops`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopOptions {
    pub solver: LoopSolver,
    /// Converged when `|G(u) − u| ≤ tolerance·(1 + |u|)`, max norms.
    pub tolerance: f64,
    /// Iterations (Newton steps or fixed-point updates) per communication point.
    pub max_iterations: usize,
    /// ω of the fixed-point iteration, in (0, 1].
    pub relaxation: f64,
}

impl Default for LoopOptions {
    fn default() -> Self {
        LoopOptions {
            solver: LoopSolver::Newton,
            // The error in u is about the residual over |1 − the loop's gain|: a tolerance
            // two digits below what a user checks (1e-10) keeps loop gains of up to 100
            // inside it, and Newton's method reaches it in a step or two.
            tolerance: 1e-12,
            max_iterations: 50,
            relaxation: 1.0,
        }
    }
}

impl LoopOptions {
    pub(super) fn check(&self) -> Result<(), String> {
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(format!(
                "loop tolerance {} must be a number > 0",
                self.tolerance
            ));
        }
        if self.max_iterations == 0 {
            return Err("loop iterations must be at least 1".into());
        }
        if !(self.relaxation > 0.0 && self.relaxation <= 1.0) {
            return Err(format!(
                "loop relaxation {} must lie in (0, 1]",
                self.relaxation
            ));
        }
        Ok(())
    }
}

/// A loop's unknown: the Real link `real_links[link]` of unit `unit`.
#[derive(Clone, Copy, Debug)]
struct Unknown {
    unit: usize,
    link: usize,
}

/// A [`SettleGroup`] as the run uses it.
pub(super) enum Settle {
    Unit(usize),
    /// [`SettleGroup::Chain`]: its components and the most passes it takes (one per
    /// link into them, plus one to see nothing change).
    Chain(Vec<usize>, usize),
    Loop(Loop),
}

pub(super) struct Loop {
    units: Vec<usize>,
    cycle: String,
    unknowns: Vec<Unknown>,
    /// The first solve checks that every component answers its inputs at the point.
    checked: bool,
    /// Solved on the step (the module doc): the states of `units` at the step's start.
    stepwise: Option<Vec<SavedState>>,
}

/// Where a loop's `G(u)` is evaluated: at the communication point `t`, or on the step from
/// `t` of `h` (rolled back to its start first).
#[derive(Clone, Copy)]
enum At {
    Point { t: f64 },
    Step { t: f64, h: f64 },
}

/// The run's [`Settle`] plan from the groups; `Err` names a loop with no Real connection
/// to iterate on.
pub(super) fn plan(sim: &Simulation, groups: Vec<SettleGroup>) -> Result<Vec<Settle>, String> {
    groups
        .into_iter()
        .map(|g| match g {
            SettleGroup::Unit(u) => Ok(Settle::Unit(u)),
            SettleGroup::Chain(units) => {
                let links: usize = units
                    .iter()
                    .map(|&u| sim.units[u].real_links.len() + sim.units[u].links.len())
                    .sum();
                Ok(Settle::Chain(units, links + 1))
            }
            SettleGroup::Loop { units, cycle } => {
                let mut unknowns = Vec::new();
                for &u in &units {
                    let through = &sim.units[u].feeds_through;
                    for (link, l) in sim.units[u].real_links.iter().enumerate() {
                        if units.contains(&l.from) && through[link] {
                            unknowns.push(Unknown { unit: u, link });
                        }
                    }
                }
                if unknowns.is_empty() {
                    return Err(format!("algebraic loop {cycle}: it closes through Integer or Boolean connections only, which cannot be iterated on; break it with a component that does not feed through"));
                }
                Ok(Settle::Loop(Loop {
                    units,
                    cycle,
                    unknowns,
                    checked: false,
                    stepwise: None,
                }))
            }
        })
        .collect()
}

fn max_norm(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

impl Simulation {
    /// The communication point `t`: every [`Settle`] group in order.
    pub(super) fn settle(&mut self, t: f64) -> Result<(), Error> {
        let mut plan = std::mem::take(&mut self.settle);
        let result = plan.iter_mut().try_for_each(|group| match group {
            Settle::Unit(u) => self.refresh(*u),
            Settle::Chain(units, passes) => {
                for _ in 0..*passes {
                    let before = self.outputs_snapshot();
                    for &u in units.iter() {
                        self.refresh(u)?;
                    }
                    if before == self.outputs_snapshot() {
                        break;
                    }
                }
                Ok(())
            }
            Settle::Loop(lp) => self.solve(lp, t),
        });
        self.settle = plan;
        result
    }

    /// Before a Jacobi step: the state of every component of a loop solved on the step.
    pub(super) fn save_stepwise(&mut self) -> Result<(), Error> {
        self.each_stepwise_state(Instance::save_state)
    }

    /// `f(instance, its saved state)` for each component of each loop solved on the step.
    fn each_stepwise_state(
        &mut self,
        mut f: impl FnMut(&mut Instance, &mut SavedState) -> Result<(), Error>,
    ) -> Result<(), Error> {
        for group in &mut self.settle {
            if let Settle::Loop(Loop {
                units,
                stepwise: Some(states),
                ..
            }) = group
            {
                for (&u, state) in units.iter().zip(states.iter_mut()) {
                    f(&mut self.units[u].instance, state)?;
                }
            }
        }
        Ok(())
    }

    /// After the Jacobi step from `t` of `h`: each loop solved on the step, iterated
    /// until the inputs its components held over the step equal their outputs at its end.
    pub(super) fn solve_stepwise(&mut self, t: f64, h: f64) -> Result<(), Error> {
        let mut plan = std::mem::take(&mut self.settle);
        let result = plan.iter_mut().try_for_each(|group| match group {
            Settle::Loop(lp) if lp.stepwise.is_some() => {
                let u = self.held_unknowns(lp);
                self.iterate(lp, At::Step { t, h }, u)
            }
            _ => Ok(()),
        });
        self.settle = plan;
        result
    }

    /// Frees the states [`Self::save_stepwise`] kept.
    pub(super) fn free_stepwise(&mut self) -> Result<(), Error> {
        self.each_stepwise_state(Instance::free_state)
    }

    /// What the loop's unknown links carry: their sources' current outputs, converted.
    fn carried(&self, lp: &Loop) -> DVector<f64> {
        DVector::from_iterator(
            lp.unknowns.len(),
            lp.unknowns.iter().map(|k| {
                let l = self.units[k.unit].real_links[k.link];
                self.units[l.from].outputs.real[l.from_index] * l.factor + l.offset
            }),
        )
    }

    /// The loop's unknown inputs as its components hold them.
    fn held_unknowns(&self, lp: &Loop) -> DVector<f64> {
        DVector::from_iterator(
            lp.unknowns.len(),
            lp.unknowns.iter().map(|k| {
                let to_index = self.units[k.unit].real_links[k.link].to_index;
                self.units[k.unit].inputs.real[to_index]
            }),
        )
    }

    /// Unit `u`'s inputs from the current outputs, and its outputs read again.
    fn refresh(&mut self, u: usize) -> Result<(), Error> {
        self.gather(u);
        let unit = &mut self.units[u];
        unit.inputs.push(&mut unit.instance)?;
        unit.outputs.fetch(&mut unit.instance)
    }

    /// Solves only the loops (initialization sweeps the other components itself).
    pub(super) fn solve_loops(&mut self, t: f64) -> Result<(), Error> {
        let mut plan = std::mem::take(&mut self.settle);
        let result = plan.iter_mut().try_for_each(|group| match group {
            Settle::Unit(_) | Settle::Chain(..) => Ok(()),
            Settle::Loop(lp) => self.solve(lp, t),
        });
        self.settle = plan;
        result
    }

    /// Components that are part of a loop, which initialization's sweep leaves to
    /// [`Self::solve_loops`].
    pub(super) fn in_loop(&self, u: usize) -> bool {
        self.settle
            .iter()
            .any(|g| matches!(g, Settle::Loop(lp) if lp.units.contains(&u)))
    }

    /// `G(u)`: the loop's unknown inputs set to `u`, its outputs read, mapped along the
    /// unknowns' links. At a point every other input comes from the current outputs; on
    /// a step the components are rolled back to its start and stepped again, every other
    /// input as gathered at the start (still in their input buffers).
    fn evaluate(&mut self, lp: &Loop, u: &DVector<f64>, at: At) -> Result<DVector<f64>, Error> {
        match at {
            At::Point { .. } => lp.units.iter().for_each(|&v| self.gather(v)),
            At::Step { .. } => {
                let states = lp.stepwise.as_ref().expect("a loop solved on the step");
                for (&v, state) in lp.units.iter().zip(states) {
                    self.units[v].instance.restore_state(state)?;
                }
            }
        }
        for (k, x) in lp.unknowns.iter().zip(u.iter()) {
            let to_index = self.units[k.unit].real_links[k.link].to_index;
            self.units[k.unit].inputs.real[to_index] = *x;
        }
        for &v in &lp.units {
            let unit = &mut self.units[v];
            unit.inputs.push(&mut unit.instance)?;
            if let At::Step { t, h } = at {
                if !self.step_unit(v, t, h, false)? {
                    let name = crate::terminal::escape_controls(&self.units[v].name, false);
                    return Err(Error::Loop(format!("algebraic loop {}: {name} ended the simulation inside the step from t = {t} s, while the loop was iterated on it", lp.cycle)));
                }
            }
            let unit = &mut self.units[v];
            unit.outputs.fetch(&mut unit.instance)?;
        }
        Ok(self.carried(lp))
    }

    fn solve(&mut self, lp: &mut Loop, t: f64) -> Result<(), Error> {
        if lp.stepwise.is_some() {
            return Ok(());
        }
        // The start: what the links carry now (the last point's solution).
        let u = self.carried(lp);
        if !lp.checked {
            // A system that cannot be solved is a broken input, not a failed run.
            let cycle = lp.cycle.clone();
            let invalid = move |e| match e {
                Error::Loop(m) => Error::Invalid(format!("algebraic loop {cycle}: {m}")),
                e => e,
            };
            let silent = self.check_answers(lp, &u, t).map_err(&invalid)?;
            lp.checked = true;
            if let Some(v) = silent {
                return self.solve_on_steps(lp, v).map_err(invalid);
            }
        }
        self.iterate(lp, At::Point { t }, u)
    }

    /// Unit `v` of the loop does not answer its inputs at a point: the loop is solved on
    /// the step where it can be (the module doc), else refused naming `v`.
    fn solve_on_steps(&mut self, lp: &mut Loop, v: usize) -> Result<(), Error> {
        let cannot_roll_back = lp.units.iter().copied().find(|&w| {
            !self.units[w]
                .fmu
                .description
                .co_simulation
                .as_ref()
                .is_some_and(|cs| cs.can_get_and_set_fmu_state)
        });
        let name = |w: usize| crate::terminal::escape_controls(&self.units[w].name, false);
        let why = match cannot_roll_back {
            _ if self.algorithm != Algorithm::Jacobi => Some(
                "the loop can be solved on the step only under the jacobi algorithm".to_owned(),
            ),
            _ if self.controlled.is_some() => Some("not under step-size control".to_owned()),
            Some(w) => Some(format!(
                "{} cannot get and set its state to be stepped again",
                name(w)
            )),
            None => None,
        };
        match why {
            Some(why) => Err(Error::Loop(format!(
                "{} declares direct feedthrough (ModelStructure/Outputs) but its outputs do not follow inputs set at a communication point (it computes them in its step, or its gain is zero), so the loop cannot be solved there, nor on the step ({why}); break the loop, or run with --loop-solver refuse to have such systems refused up front",
                name(v)
            ))),
            None => {
                lp.stepwise = Some(lp.units.iter().map(|_| SavedState::default()).collect());
                Ok(())
            }
        }
    }

    /// The iteration on `G(u) − u` from `u`, at `at`.
    fn iterate(&mut self, lp: &Loop, at: At, mut u: DVector<f64>) -> Result<(), Error> {
        let options = self.loop_options;
        let t = match at {
            At::Point { t } => t.to_string(),
            At::Step { t, h } => format!("{} (on the step from {t})", t + h),
        };
        let fail = |what: String| Error::Loop(format!("algebraic loop {}: {what}", lp.cycle));
        let mut residual = f64::INFINITY;
        for iteration in 0..options.max_iterations {
            let g = self.evaluate(lp, &u, at)?;
            let r = &g - &u;
            residual = max_norm(&r);
            if !residual.is_finite() {
                return Err(fail(format!("the iteration diverged at t = {t} s (a residual of {residual} after {iteration} iterations)")));
            }
            if residual <= options.tolerance * (1.0 + max_norm(&u)) {
                return Ok(());
            }
            u = match options.solver {
                LoopSolver::FixedPoint => &u + options.relaxation * r,
                LoopSolver::Newton | LoopSolver::Refuse => {
                    let lu = self.jacobian(lp, &u, &g, at)?.lu();
                    // Singular to the precision of its finite differences (1e-7): a
                    // pivot below 1e-6 of the largest is no pivot.
                    let pivots = lu.u().diagonal().map(f64::abs);
                    let solved = (pivots.min() > 1e-6 * pivots.max())
                        .then(|| lu.solve(&(-&r)))
                        .flatten();
                    match solved {
                        Some(delta) => &u + delta,
                        None => return Err(fail(format!("no unique solution at t = {t} s (the loop's Jacobian is singular: a loop gain of 1)"))),
                    }
                }
            };
        }
        // The FMUs hold the last iterate's inputs, not a solution.
        Err(fail(format!(
            "did not converge at t = {t} s: residual {residual:e} after {} iterations (tolerance {:e}); try --loop-solver newton, more --loop-iterations, or break the loop with a component that does not feed through",
            options.max_iterations, options.tolerance
        )))
    }

    /// The Jacobian of `G(u) − u` by forward differences.
    fn jacobian(
        &mut self,
        lp: &Loop,
        u: &DVector<f64>,
        g: &DVector<f64>,
        at: At,
    ) -> Result<DMatrix<f64>, Error> {
        let n = u.len();
        let mut jacobian = DMatrix::zeros(n, n);
        for j in 0..n {
            let delta = 1e-7 * u[j].abs().max(1.0);
            let mut shifted = u.clone();
            shifted[j] += delta;
            let column = (self.evaluate(lp, &shifted, at)? - g) / delta;
            jacobian.set_column(j, &column);
            jacobian[(j, j)] -= 1.0;
        }
        Ok(jacobian)
    }

    /// Does every component of the loop answer a change of its loop inputs at the point,
    /// and has the loop one solution there? One that computes its outputs only in its
    /// step declares feedthrough it cannot deliver here: iterating would settle on its
    /// stale outputs, a silent wrong answer. Read off the finite-difference Jacobian of
    /// `G` at the start (the identity taken off again). `Some(v)`: unit `v` does not
    /// answer.
    fn check_answers(
        &mut self,
        lp: &Loop,
        u: &DVector<f64>,
        t: f64,
    ) -> Result<Option<usize>, Error> {
        let at = At::Point { t };
        let g = self.evaluate(lp, u, at)?;
        let mut jacobian = self.jacobian(lp, u, &g, at)?;
        for &v in &lp.units {
            let feeds = |k: &Unknown| self.units[k.unit].real_links[k.link].from == v;
            if !lp.unknowns.iter().any(feeds) || !lp.unknowns.iter().any(|k| k.unit == v) {
                continue;
            }
            // d(unknowns fed by v's outputs) / d(unknowns into v)
            let answers = lp.unknowns.iter().enumerate().any(|(i, out)| {
                self.units[out.unit].real_links[out.link].from == v
                    && lp.unknowns.iter().enumerate().any(|(j, into)| {
                        into.unit == v && jacobian[(i, j)] + (i == j) as u8 as f64 != 0.0
                    })
            });
            if !answers {
                // Back to the start: the inputs as they were.
                self.evaluate(lp, u, at)?;
                return Ok(Some(v));
            }
        }
        let pivots = std::mem::replace(&mut jacobian, DMatrix::zeros(0, 0))
            .lu()
            .u()
            .diagonal()
            .map(f64::abs);
        if !(pivots.min() > 1e-6 * pivots.max()) {
            return Err(Error::Loop("no unique solution (the loop's Jacobian is singular: a loop gain of 1, at the start values)".into()));
        }
        // Back to the start for the iteration.
        self.evaluate(lp, u, at)?;
        Ok(None)
    }
}
