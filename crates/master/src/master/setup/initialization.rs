//! Initialization mode: entered by every unit, left once the initial values have
//! travelled along the connections (FMI 2.0 §3.2.3), and the plan of what settles at each
//! communication point.

use super::{Components, Wiring};
use crate::master::parameters::system_error;
use crate::master::schedule::{self, Feedthrough};
use crate::master::{loops, Simulation, Unit};
use crate::ssp::SystemSpec;
use crate::Error;

/// Every unit into initialization mode.
pub(in crate::master) fn enter(units: &mut [Unit]) -> Result<(), Error> {
    for unit in units {
        unit.instance
            .enter_initialization_mode()
            .map_err(Error::refused_input)?;
    }
    Ok(())
}

impl Simulation {
    /// Direct feedthrough after each step ([`loops::Settle`] groups, upstream first), or
    /// why an algebraic loop cannot be iterated on.
    pub(in crate::master) fn plan_settling(
        &mut self,
        spec: &SystemSpec,
        components: &Components,
        wiring: &Wiring,
        feedthrough: &Feedthrough,
    ) -> Result<(), Error> {
        let groups = schedule::settle_groups(&components.names, &wiring.edges, feedthrough);
        self.settle = loops::plan(self, groups).map_err(|e| system_error(spec, e))?;
        Ok(())
    }

    /// Initial values, in initialization mode (FMI 2.0 §3.2.3: there the master sets the
    /// connected inputs and reads the outputs that depend on them, so every FMU leaves
    /// initialization consistent with its neighbours). Along the Gauss-Seidel order each
    /// unit gets its inputs from the outputs read so far and its outputs are read again.
    /// Components can feed each other without an algebraic loop (a.y → b.u and b.z → a.v,
    /// where z does not depend on u): one pass would then hand `a` the start values of
    /// outputs not read yet, so every output is read first and the pass repeats until
    /// nothing changes; without a loop that takes at most one pass per connection (each
    /// pass settles at least one more link of the longest chain), plus one to see it.
    /// libcosim and Ecos do the same with sweeps of Jacobi transfers and reach the same
    /// values: a sensor between the robot and the controller then hands the controller
    /// the robot's start pose at t0, not the sensor's start inputs.
    pub(in crate::master) fn propagate_initial_values(&mut self) -> Result<(), Error> {
        for unit in &mut self.units {
            unit.outputs.fetch(&mut unit.instance)?;
        }
        let links: usize = self
            .units
            .iter()
            .map(|u| u.real_links.len() + u.links.len())
            .sum();
        for _ in 0..=links {
            let mut changed = false;
            let before = self.outputs_snapshot();
            // A loop that cannot be solved at the start is the system's fault.
            self.solve_loops(self.start).map_err(|e| match e {
                Error::Loop(m) => Error::Invalid(format!("{m} (at initialization)")),
                e => e,
            })?;
            changed |= before != self.outputs_snapshot();
            for k in 0..self.order.len() {
                let u = self.order[k];
                if self.in_loop(u) {
                    continue;
                }
                self.gather(u);
                let unit = &mut self.units[u];
                unit.inputs.push(&mut unit.instance)?;
                let before = unit.outputs.values();
                unit.outputs.fetch(&mut unit.instance)?;
                changed |= before != unit.outputs.values();
            }
            if !changed {
                return Ok(());
            }
        }
        Ok(())
    }

    /// Every unit out of initialization mode (an FMI 3.0 FMU may ask to terminate there,
    /// which ends the run before its first step), then the outputs as initialization left
    /// them: the first step's inputs (an FMU may still change an output when it leaves
    /// initialization mode).
    pub(in crate::master) fn exit_initialization(&mut self) -> Result<(), Error> {
        for unit in &mut self.units {
            let goes_on = unit
                .instance
                .exit_initialization_mode()
                .map_err(Error::refused_input)?;
            if !goes_on {
                return Err(Error::Call {
                    instance: unit.name.clone(),
                    call: "fmi3UpdateDiscreteStates",
                    status: "fmi3OK",
                    messages: vec!["the FMU asked to terminate the simulation (terminateSimulation) in the event mode after initialization, before the first step".into()],
                });
            }
        }
        for unit in &mut self.units {
            unit.outputs.fetch(&mut unit.instance)?;
        }
        Ok(())
    }
}
